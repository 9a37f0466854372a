// Private: ARM's libastcenc, opened with dlopen() on the first ASTC encode or decode
// (compress/astc.cpp), not linked: linking it cost every process ~0.5 ms of start-up,
// and only ASTC outputs use it. The calls go through this table of astcenc's own
// functions and types (astcenc.h is only included).
#pragma once

// The shared libastcenc exports C symbols; the header declares them extern "C" only
// with ASTCENC_DYNAMIC_LIBRARY defined.
#define ASTCENC_DYNAMIC_LIBRARY 1
#include <astcenc.h>

#include <string>

namespace texkit::detail {

struct AstcApi {
    decltype(&::astcenc_config_init) config_init;
    decltype(&::astcenc_context_alloc) context_alloc;
    decltype(&::astcenc_context_free) context_free;
    decltype(&::astcenc_compress_image) compress_image;
    decltype(&::astcenc_compress_reset) compress_reset;
    decltype(&::astcenc_decompress_image) decompress_image;
    decltype(&::astcenc_decompress_reset) decompress_reset;
    decltype(&::astcenc_get_error_string) get_error_string;
};

// The table, loaded once per process (shared_library.h): TEXKIT_ASTCENC_SONAME
// (libastcenc.so.3d on Debian 12). nullptr with *why = "cannot load libastcenc
// (dlerror)" when it cannot be loaded or lacks a function.
const AstcApi* astc_api(std::string* why);

}  // namespace texkit::detail
