// Loading libtiff at run time (see tiff_api.h).
#include "io/tiff_api.h"

#include "io/shared_library.h"

#ifndef TEXKIT_LIBTIFF_SONAME
#define TEXKIT_LIBTIFF_SONAME "libtiff.so.6"
#endif

namespace texkit::detail {
namespace {

LoadedTable<TiffApi> load() {
    LoadedTable<TiffApi> r;
    void* h = open_shared_library(TEXKIT_LIBTIFF_SONAME, "libtiff", &r.why);
    if (!h) return r;
    std::string missing;
    TiffApi& a = r.api;
    bind_symbol(h, "TIFFOpen", a.Open, &missing);
    bind_symbol(h, "TIFFOpenExt", a.OpenExt, &missing);
    bind_symbol(h, "TIFFOpenOptionsAlloc", a.OpenOptionsAlloc, &missing);
    bind_symbol(h, "TIFFOpenOptionsFree", a.OpenOptionsFree, &missing);
    bind_symbol(h, "TIFFOpenOptionsSetErrorHandlerExtR", a.OpenOptionsSetErrorHandlerExtR,
                &missing);
    bind_symbol(h, "TIFFOpenOptionsSetWarningHandlerExtR",
                a.OpenOptionsSetWarningHandlerExtR, &missing);
    bind_symbol(h, "TIFFClose", a.Close, &missing);
    bind_symbol(h, "TIFFSetField", a.SetField, &missing);
    bind_symbol(h, "TIFFGetField", a.GetField, &missing);
    bind_symbol(h, "TIFFGetFieldDefaulted", a.GetFieldDefaulted, &missing);
    bind_symbol(h, "TIFFNumberOfDirectories", a.NumberOfDirectories, &missing);
    bind_symbol(h, "TIFFCreateDirectory", a.CreateDirectory, &missing);
    bind_symbol(h, "TIFFCreateEXIFDirectory", a.CreateEXIFDirectory, &missing);
    bind_symbol(h, "TIFFWriteCustomDirectory", a.WriteCustomDirectory, &missing);
    bind_symbol(h, "TIFFWriteDirectory", a.WriteDirectory, &missing);
    bind_symbol(h, "TIFFRewriteDirectory", a.RewriteDirectory, &missing);
    bind_symbol(h, "TIFFWriteRawTile", a.WriteRawTile, &missing);
    finish_binding(r, TEXKIT_LIBTIFF_SONAME, "libtiff", missing);
    return r;
}

}  // namespace

const TiffApi* tiff_api(std::string* why) {
    return load_table_once<TiffApi>(load, why);
}

}  // namespace texkit::detail
