// Private helpers shared by the BC1-BC5 block codecs (bc1.cpp, bc4.cpp): little-endian
// loads/stores and the colour/alpha half-blocks that BC3 and BC5 reuse.
#pragma once

#include <cstdint>

#include "compress/block_codec.h"

namespace texkit::compress {

inline uint16_t load_u16(const uint8_t* p) {
    return uint16_t(p[0] | p[1] << 8);
}
inline uint32_t load_u32(const uint8_t* p) {
    return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 |
           uint32_t(p[3]) << 24;
}
inline void store_u16(uint8_t* p, uint16_t v) {
    p[0] = uint8_t(v), p[1] = uint8_t(v >> 8);
}
inline void store_u32(uint8_t* p, uint32_t v) {
    for (int k = 0; k < 4; ++k) p[k] = uint8_t(v >> (8 * k));
}

// The BC1 colour block (bc1.cpp). `force_four`: BC3 decodes its colour block in the
// 4-colour mode whatever the endpoint order (the encoder never relies on it).
void decode_colour_block(const uint8_t in[8], bool force_four, uint8_t rgba[16][4]);
void encode_colour_block(const uint8_t rgba[16][4], bool punchthrough, Effort effort,
                         uint8_t out[8]);

}  // namespace texkit::compress
