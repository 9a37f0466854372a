// Opening a shared library on first use (see shared_library.h).
#include "io/shared_library.h"

#include <dlfcn.h>

namespace texkit::detail {

void* open_shared_library(const char* soname, const char* what, std::string* why) {
    void* h = ::dlopen(soname, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        const char* e = ::dlerror();
        *why = std::string("cannot load ") + what + " (" + (e ? e : soname) + ")";
    }
    return h;
}

void* find_symbol(void* h, const char* name) {
    return ::dlsym(h, name);
}

std::string missing_symbol_error(const char* soname, const char* what,
                                 const std::string& missing) {
    return std::string("cannot load ") + what + " (" + soname + " has no " + missing + ")";
}

}  // namespace texkit::detail
