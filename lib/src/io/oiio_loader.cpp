// Loading texkit_oiio at run time (see oiio_loader.h). dlopen with RTLD_NOW (a missing
// symbol fails here, not later inside a job) and RTLD_LOCAL (OIIO's symbols stay out
// of the global namespace). The module is never unloaded.
#include "io/oiio_loader.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <vector>

namespace texkit::detail {
namespace {

namespace fs = std::filesystem;

// What the loader's error line ends with: the formats that need no module.
constexpr const char* kNativeFormats =
    "PNG and plain JFIF JPEG input, and OpenEXR, TIFF, KTX2 and DDS mip-chain output, "
    "still work without it";

std::vector<std::string> candidate_paths() {
    if (const char* env = std::getenv("TEXKIT_OIIO_MODULE"); env && *env) return {env};
    std::vector<std::string> paths;
    Dl_info dl{};
    // Any function of libtexkit: dladdr names the file it was loaded from (libtexkit.so,
    // or the executable when texkit_private is linked statically).
    if (dladdr(reinterpret_cast<void*>(&oiio_module_or_null), &dl) && dl.dli_fname) {
        const fs::path dir = fs::path(dl.dli_fname).parent_path();
        paths.push_back((dir / "texkit" / "libtexkit_oiio.so").string());
        paths.push_back((dir / "libtexkit_oiio.so").string());
    }
#ifdef TEXKIT_OIIO_MODULE_BUILD_PATH
    paths.emplace_back(TEXKIT_OIIO_MODULE_BUILD_PATH);
#endif
    return paths;
}

struct Loaded {
    oiio_module::Module* module = nullptr;
    std::string why;
};

Loaded load() {
    Loaded r;
    std::string tried, last_error;
    for (const std::string& p : candidate_paths()) {
        tried += (tried.empty() ? "" : ", ") + p;
        std::error_code ec;
        if (!fs::exists(p, ec)) {
            last_error = "no such file";
            continue;
        }
        void* h = ::dlopen(p.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (!h) {
            const char* e = ::dlerror();
            last_error = e ? e : "dlopen failed";
            continue;
        }
        auto entry =
            reinterpret_cast<texkit_oiio_module_fn>(::dlsym(h, "texkit_oiio_module"));
        oiio_module::Module* m = entry ? entry() : nullptr;
        if (!m || m->abi_version() != oiio_module::kAbiVersion) {
            last_error = p + " is not texkit's OIIO module (interface version " +
                         std::to_string(oiio_module::kAbiVersion) + " expected)";
            continue;  // (the handle stays open: harmless, and rare)
        }
        r.module = m;
        return r;
    }
    r.why = "cannot load texkit's OpenImageIO module (tried " + tried + ": " + last_error +
            "); " + kNativeFormats;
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
