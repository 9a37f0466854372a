// make_ocio_processor over the runtime-loaded module texkit_ocio (ocio_bridge.h).
#include "io/ocio_bridge.h"

#include <cstdlib>
#include <mutex>

#include "io/module_loader.h"

namespace texkit::detail {
namespace {

#ifndef TEXKIT_OCIO_MODULE_BUILD_PATH
#define TEXKIT_OCIO_MODULE_BUILD_PATH ""
#endif

constexpr const char* kBuiltin = "built-in spaces are srgb, linear, data, gammaN";

struct Loaded {
    ocio_module::Module* module = nullptr;
    std::string why;
};

// The module, loaded once per process; null with `why` set when it cannot be.
const Loaded& loaded_module() {
    static std::once_flag once;
    static Loaded loaded;
    std::call_once(once, [] {
        const ModuleSpec spec{"libtexkit_ocio.so", "TEXKIT_OCIO_MODULE",
                              TEXKIT_OCIO_MODULE_BUILD_PATH, "texkit_ocio_module"};
        std::string why;
        loaded.module =
            load_module<ocio_module::Module>(spec, ocio_module::kAbiVersion, "OCIO", &why);
        if (!loaded.module)
            loaded.why = "cannot load texkit's OpenColorIO module (" + why + "); the " +
                         kBuiltin + " and still work without it";
    });
    return loaded;
}

}  // namespace

Result<std::shared_ptr<const OcioProcessor>> make_ocio_processor(const std::string& from,
                                                                 const std::string& to) {
    const std::string unknown = from == "linear" ? to : from;
    const char* env = std::getenv("OCIO");
    const std::string config = env ? env : "";
    if (config.empty())
        return Error{ErrorCode::InvalidArgument, "unknown colour space '" + unknown +
                                                     "' (no $OCIO config is set; " +
                                                     kBuiltin + ")"};
    const Loaded& l = loaded_module();
    if (!l.module)
        return Error{ErrorCode::InvalidArgument,
                     "colour space '" + unknown + "' needs OpenColorIO: " + l.why};
    std::string why;
    if (!l.module->load_config(config, &why))
        return Error{ErrorCode::InvalidArgument, "unknown colour space '" + unknown +
                                                     "' (" + why + "; " + kBuiltin + ")"};
    auto p = l.module->make_processor(config, from, to, &why);
    if (!p)
        return Error{ErrorCode::InvalidArgument,
                     "OpenColorIO cannot convert '" + from + "' to '" + to + "': " + why};
    return p;
}

}  // namespace texkit::detail
