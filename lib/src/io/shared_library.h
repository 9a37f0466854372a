// Private: a Debian shared library opened by its soname on first use instead of linked
// (libtiff: tiff_api.h, libjpeg-turbo: jpeg_api.h, libastcenc: astc_api.h). glibc
// cannot defer a DT_NEEDED library: each linked one costs every process its load and
// relocation (0.5-2 ms here) whether or not the job uses it. The callers keep a table
// of the library's own functions (its own header's types, the header only included)
// and load it once (std::call_once).
#pragma once

#include <mutex>
#include <string>

namespace texkit::detail {

// dlopen(soname, RTLD_NOW | RTLD_LOCAL), never unloaded: the handle, or nullptr with
// *why = "cannot load WHAT (dlerror)".
void* open_shared_library(const char* soname, const char* what, std::string* why);

// Binds fn to the symbol `name` of h; the first missing name is kept in *missing (the
// caller then fails with missing_symbol_error).
void* find_symbol(void* h, const char* name);  // dlsym

template <class F>
void bind_symbol(void* h, const char* name, F& fn, std::string* missing) {
    fn = reinterpret_cast<F>(find_symbol(h, name));
    if (!fn && missing->empty()) *missing = name;
}

// "cannot load WHAT (SONAME has no SYMBOL)".
std::string missing_symbol_error(const char* soname, const char* what,
                                 const std::string& missing);

// A library's table as its loader fills it: ok, or why it could not be loaded.
template <class Api>
struct LoadedTable {
    Api api{};
    bool ok = false;
    std::string why;
};

// The end of a loader: r.ok, or r.why naming the first function `missing` (empty: none).
template <class Api>
void finish_binding(LoadedTable<Api>& r, const char* soname, const char* what,
                    const std::string& missing) {
    if (missing.empty())
        r.ok = true;
    else
        r.why = missing_symbol_error(soname, what, missing);
}

// The table of Api, loaded by `load` on the first call of the process (thread-safe;
// one table per Api type): &api, or nullptr with *why (when non-null) = load's reason.
template <class Api>
const Api* load_table_once(LoadedTable<Api> (*load)(), std::string* why) {
    static std::once_flag once;
    static LoadedTable<Api> loaded;
    std::call_once(once, [load] { loaded = load(); });
    if (!loaded.ok && why) *why = loaded.why;
    return loaded.ok ? &loaded.api : nullptr;
}

}  // namespace texkit::detail
