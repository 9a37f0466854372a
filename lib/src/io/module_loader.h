// Private: finding and dlopen()ing one of texkit's runtime-loaded modules (texkit_oiio,
// oiio_loader.h; texkit_ocio, ocio_bridge.h): libraries whose dependencies are too
// costly to link into every process (glibc cannot defer a DT_NEEDED library), opened
// on first use instead. One search order for all of them, so docs/io.md states it once.
#pragma once

#include <string>

namespace texkit::detail {

struct ModuleSpec {
    const char* file;        // "libtexkit_oiio.so"
    const char* env;         // "TEXKIT_OIIO_MODULE": when set, the only path tried
    const char* build_path;  // the build tree's module (compiled in), or nullptr
    const char* entry;       // the module's one extern "C" function
};

// dlopen()s the first of: $ENV alone when set; else, next to the binary that holds
// libtexkit (found by dladdr), DIR/texkit/FILE (installed) then DIR/FILE (build tree);
// then build_path (tests and tools linking the static texkit_private). RTLD_NOW (a
// missing symbol fails here, not inside a job) and RTLD_LOCAL (the module's libraries
// stay out of the global namespace); never unloaded. Returns the entry function's
// address (and *path = the file it came from), or nullptr with *why = "tried P1, P2:
// <the loader's last error>". Not cached: callers load once (std::call_once) and keep
// the result.
void* load_module_entry(const ModuleSpec& spec, std::string* why,
                        std::string* path = nullptr);

// load_module_entry, then the entry called and the module's interface version checked:
// the module, or nullptr with *why set ("... is not texkit's WHAT module (interface
// version N expected)" for a stale one). Module has `int abi_version() const`.
template <class Module>
Module* load_module(const ModuleSpec& spec, int abi_version, const char* what,
                    std::string* why) {
    std::string path;
    void* entry = load_module_entry(spec, why, &path);
    if (!entry) return nullptr;
    Module* m = reinterpret_cast<Module* (*)()>(entry)();
    if (m && m->abi_version() == abi_version) return m;
    *why = path + " is not texkit's " + what + " module (interface version " +
           std::to_string(abi_version) + " expected)";
    return nullptr;
}

}  // namespace texkit::detail
