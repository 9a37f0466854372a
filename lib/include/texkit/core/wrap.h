// texkit/core/wrap.h: what a filter or sampler sees outside the image.
//
// The names match OIIO's TextureSystem ("black", "clamp", "periodic", "mirror"); texkit's
// CLI spells periodic as "repeat" and accepts both. Mirror reflects about the edge and
// repeats the edge texel (-1 -> 0, W -> W-1), like GL_MIRRORED_REPEAT and OIIO.
#pragma once

#include <optional>
#include <string_view>

#include "texkit/core/export.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

enum class WrapMode { Black, Clamp, Repeat, Mirror };

std::optional<WrapMode> parse_wrap_mode(std::string_view name);
std::string_view to_string(WrapMode mode);     // "black", "clamp", "repeat", "mirror"
std::string_view to_oiio_name(WrapMode mode);  // "black", "clamp", "periodic", "mirror"

// Maps texel index i onto [0, n). Returns -1 for Black outside the image (the texel
// reads as zero). n must be >= 1.
inline int wrap_index(int i, int n, WrapMode mode) {
    if (i >= 0 && i < n) return i;
    switch (mode) {
    case WrapMode::Black: return -1;
    case WrapMode::Clamp: return i < 0 ? 0 : n - 1;
    case WrapMode::Repeat: {
        int r = i % n;
        return r < 0 ? r + n : r;
    }
    case WrapMode::Mirror: {
        // Period 2n: [0, n) forwards, [n, 2n) backwards.
        int r = i % (2 * n);
        if (r < 0) r += 2 * n;
        return r < n ? r : 2 * n - 1 - r;
    }
    }
    return -1;
}

}  // namespace texkit
TEXKIT_PUBLIC_END
