// Loading libtiff at run time (see tiff_api.h).
#include "io/tiff_api.h"

#include <dlfcn.h>

#include <mutex>

#ifndef TEXKIT_LIBTIFF_SONAME
#define TEXKIT_LIBTIFF_SONAME "libtiff.so.6"
#endif

namespace texkit::detail {
namespace {

struct Loaded {
    TiffApi api{};
    bool ok = false;
    std::string why;
};

template <class F>
bool bind(void* h, const char* name, F& fn, std::string& missing) {
    fn = reinterpret_cast<F>(::dlsym(h, name));
    if (!fn && missing.empty()) missing = name;
    return fn != nullptr;
}

Loaded load() {
    Loaded r;
    void* h = ::dlopen(TEXKIT_LIBTIFF_SONAME, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        const char* e = ::dlerror();
        r.why =
            std::string("cannot load libtiff (") + (e ? e : TEXKIT_LIBTIFF_SONAME) + ")";
        return r;
    }
    std::string missing;
    TiffApi& a = r.api;
    bind(h, "TIFFOpen", a.Open, missing);
    bind(h, "TIFFOpenExt", a.OpenExt, missing);
    bind(h, "TIFFOpenOptionsAlloc", a.OpenOptionsAlloc, missing);
    bind(h, "TIFFOpenOptionsFree", a.OpenOptionsFree, missing);
    bind(h, "TIFFOpenOptionsSetErrorHandlerExtR", a.OpenOptionsSetErrorHandlerExtR,
         missing);
    bind(h, "TIFFOpenOptionsSetWarningHandlerExtR", a.OpenOptionsSetWarningHandlerExtR,
         missing);
    bind(h, "TIFFClose", a.Close, missing);
    bind(h, "TIFFSetField", a.SetField, missing);
    bind(h, "TIFFGetField", a.GetField, missing);
    bind(h, "TIFFGetFieldDefaulted", a.GetFieldDefaulted, missing);
    bind(h, "TIFFNumberOfDirectories", a.NumberOfDirectories, missing);
    bind(h, "TIFFCreateDirectory", a.CreateDirectory, missing);
    bind(h, "TIFFCreateEXIFDirectory", a.CreateEXIFDirectory, missing);
    bind(h, "TIFFWriteCustomDirectory", a.WriteCustomDirectory, missing);
    bind(h, "TIFFWriteDirectory", a.WriteDirectory, missing);
    bind(h, "TIFFRewriteDirectory", a.RewriteDirectory, missing);
    bind(h, "TIFFWriteRawTile", a.WriteRawTile, missing);
    if (!missing.empty()) {
        r.why = std::string("cannot load libtiff (") + TEXKIT_LIBTIFF_SONAME + " has no " +
                missing + ")";
        return r;
    }
    r.ok = true;
    return r;
}

}  // namespace

const TiffApi* tiff_api(std::string* why) {
    static std::once_flag once;
    static Loaded loaded;
    std::call_once(once, [] { loaded = load(); });
    if (!loaded.ok && why) *why = loaded.why;
    return loaded.ok ? &loaded.api : nullptr;
}

}  // namespace texkit::detail
