// Loading a texkit module at run time (see module_loader.h).
#include "io/module_loader.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <vector>

namespace texkit::detail {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> candidate_paths(const ModuleSpec& spec) {
    if (const char* env = std::getenv(spec.env); env && *env) return {env};
    std::vector<std::string> paths;
    Dl_info dl{};
    // Any function of libtexkit: dladdr names the file it was loaded from (libtexkit.so,
    // or the executable when texkit_private is linked statically).
    if (dladdr(reinterpret_cast<void*>(&load_module_entry), &dl) && dl.dli_fname) {
        const fs::path dir = fs::path(dl.dli_fname).parent_path();
        paths.push_back((dir / "texkit" / spec.file).string());
        paths.push_back((dir / spec.file).string());
    }
    if (spec.build_path && *spec.build_path) paths.emplace_back(spec.build_path);
    return paths;
}

}  // namespace

void* load_module_entry(const ModuleSpec& spec, std::string* why, std::string* path) {
    std::string tried, last_error;
    for (const std::string& p : candidate_paths(spec)) {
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
        if (void* entry = ::dlsym(h, spec.entry)) {
            if (path) *path = p;
            return entry;
        }
        last_error = p + " has no " + spec.entry + "()";  // (the handle stays open)
    }
    if (why) *why = "tried " + tried + ": " + last_error;
    return nullptr;
}

}  // namespace texkit::detail
