// Loading texkit_oiio at run time (see oiio_loader.h; the search is module_loader.h's).
#include "io/oiio_loader.h"

#include <mutex>

#include "io/module_loader.h"

namespace texkit::detail {
namespace {

// What the loader's error line ends with: the formats that need no module.
constexpr const char* kNativeFormats =
    "PNG and plain JFIF JPEG input, and OpenEXR, TIFF, KTX2 and DDS mip-chain output, "
    "still work without it";

#ifndef TEXKIT_OIIO_MODULE_BUILD_PATH
#define TEXKIT_OIIO_MODULE_BUILD_PATH ""
#endif

struct Loaded {
    oiio_module::Module* module = nullptr;
    std::string why;
};

Loaded load() {
    Loaded r;
    const ModuleSpec spec{"libtexkit_oiio.so", "TEXKIT_OIIO_MODULE",
                          TEXKIT_OIIO_MODULE_BUILD_PATH, "texkit_oiio_module"};
    std::string why;
    r.module =
        load_module<oiio_module::Module>(spec, oiio_module::kAbiVersion, "OIIO", &why);
    if (!r.module)
        r.why = "cannot load texkit's OpenImageIO module (" + why + "); " + kNativeFormats;
    return r;
}

}  // namespace

oiio_module::Module* oiio_module_or_null(std::string* why) {
    static std::once_flag once;
    static Loaded loaded;
    std::call_once(once, [] { loaded = load(); });
    if (!loaded.module && why) *why = loaded.why;
    return loaded.module;
}

Result<oiio_module::Module*> need_oiio_module(const std::string& path, ErrorCode code) {
    std::string why;
    if (oiio_module::Module* m = oiio_module_or_null(&why)) return m;
    return Error{code, path + ": " + why};
}

}  // namespace texkit::detail
