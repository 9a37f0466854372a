// Loading libastcenc at run time (see astc_api.h).
#include "io/astc_api.h"

#include "io/shared_library.h"

#ifndef TEXKIT_ASTCENC_SONAME
#define TEXKIT_ASTCENC_SONAME "libastcenc.so.3d"
#endif

namespace texkit::detail {
namespace {

LoadedTable<AstcApi> load() {
    LoadedTable<AstcApi> r;
    void* h = open_shared_library(TEXKIT_ASTCENC_SONAME, "libastcenc", &r.why);
    if (!h) return r;
    std::string missing;
    AstcApi& a = r.api;
    bind_symbol(h, "astcenc_config_init", a.config_init, &missing);
    bind_symbol(h, "astcenc_context_alloc", a.context_alloc, &missing);
    bind_symbol(h, "astcenc_context_free", a.context_free, &missing);
    bind_symbol(h, "astcenc_compress_image", a.compress_image, &missing);
    bind_symbol(h, "astcenc_compress_reset", a.compress_reset, &missing);
    bind_symbol(h, "astcenc_decompress_image", a.decompress_image, &missing);
    bind_symbol(h, "astcenc_decompress_reset", a.decompress_reset, &missing);
    bind_symbol(h, "astcenc_get_error_string", a.get_error_string, &missing);
    finish_binding(r, TEXKIT_ASTCENC_SONAME, "libastcenc", missing);
    return r;
}

}  // namespace

const AstcApi* astc_api(std::string* why) {
    return load_table_once<AstcApi>(load, why);
}

}  // namespace texkit::detail
