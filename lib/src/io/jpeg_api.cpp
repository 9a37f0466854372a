// Loading libturbojpeg at run time (see jpeg_api.h).
#include "io/jpeg_api.h"

#include "io/shared_library.h"

#ifndef TEXKIT_TURBOJPEG_SONAME
#define TEXKIT_TURBOJPEG_SONAME "libturbojpeg.so.0"
#endif

namespace texkit::detail {
namespace {

LoadedTable<JpegApi> load() {
    LoadedTable<JpegApi> r;
    void* h = open_shared_library(TEXKIT_TURBOJPEG_SONAME, "libturbojpeg", &r.why);
    if (!h) return r;
    std::string missing;
    JpegApi& a = r.api;
    bind_symbol(h, "tjInitDecompress", a.InitDecompress, &missing);
    bind_symbol(h, "tjDecompressHeader3", a.DecompressHeader3, &missing);
    bind_symbol(h, "tjDecompress2", a.Decompress2, &missing);
    bind_symbol(h, "tjGetErrorStr2", a.GetErrorStr2, &missing);
    bind_symbol(h, "tjDestroy", a.Destroy, &missing);
    finish_binding(r, TEXKIT_TURBOJPEG_SONAME, "libturbojpeg", missing);
    return r;
}

}  // namespace

const JpegApi* jpeg_api(std::string* why) {
    return load_table_once<JpegApi>(load, why);
}

}  // namespace texkit::detail
