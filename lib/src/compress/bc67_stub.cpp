// Stand-ins for the BC7 and BC6H block codecs (compress/block_codec.h) in a build
// without compress/bc7.cpp and compress/bc6h.cpp (lib/CMakeLists.txt picks this file
// only then). They are never called: block_format_available() reports BC7/BC6H as
// missing and the image-level API refuses them with InvalidArgument.
#include <cstring>

#include "compress/block_codec.h"

namespace texkit::compress {

void encode_bc7_block(const uint8_t[16][4], Effort, uint8_t out[16]) {
    std::memset(out, 0, 16);
}
void decode_bc7_block(const uint8_t[16], uint8_t rgba[16][4]) {
    std::memset(rgba, 0, 64);
}
void encode_bc6h_block(const uint16_t[16][3], bool, Effort, uint8_t out[16]) {
    std::memset(out, 0, 16);
}
void decode_bc6h_block(const uint8_t[16], bool, uint16_t rgb_half[16][3]) {
    std::memset(rgb_half, 0, 96);
}

}  // namespace texkit::compress
