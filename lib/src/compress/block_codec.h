// Private: the per-block entry points of texkit's block-compression codecs (BCn), shared
// by the image-level encoder (compress/) and the tests. Written here from the format
// specifications (Khronos Data Format Specification 1.3, "BC1-BC7"; the Direct3D 11
// functional specification): Debian has no BC7/BC6H encoder library.
//
// Conventions for every function below:
//   - a block is 4x4 texels, row-major: texel (x, y) of the block is index 4*y + x;
//     blocks at the right/bottom edge of an image are padded by the caller (edge texels
//     repeated) before encoding, and the decoded padding is ignored;
//   - LDR formats (BC1, BC3, BC4, BC5, BC7) take 8-bit values as they will be stored
//     (sRGB-encoded for the -srgb formats; the format's transfer is the caller's
//     business), and decode to 8-bit values with the exact interpolation of the spec;
//   - BC6H takes linear RGB as binary16 half bit patterns (the texel values that an
//     RGBA16F texture would hold) and decodes to half bit patterns;
//   - the output is the block's bytes in file order (little-endian, as stored in DDS
//     and KTX2): 8 bytes for BC1 and BC4, 16 for BC3, BC5, BC6H and BC7.
// Encoders are deterministic (no randomness, no dependence on threads) and
// single-threaded; the image-level encoder runs blocks in parallel on the Executor.
// Cost grows with Effort: Fast is for previews, Normal the default, Max an exhaustive
// search of what the format allows (modes, partitions, endpoint refinements).
#pragma once

#include <cstdint>
#include <vector>

#include "texkit/compress/compress.h"  // Effort

namespace texkit::compress {

// The 8-bit value the LDR encoders see: round(clamp(v, 0, 1) * 255), NaN -> 0.
uint8_t unorm8(float v);
// The RGBA of texel p of a C-channel image (the channel mapping of compress.h).
void map_rgba(const float* p, int C, float out[4]);

// ASTC (compress/astc.cpp, through libastcenc): a whole level at a time, since
// libastcenc works on images. encode appends the blocks of `level` (file order) to
// *out; decode fills `out` (4 channels, the level's size) from the level's blocks
// (level_block_bytes of them, checked by the caller). normal_map: astcenc -normal's
// coding (compress.h, encode_level). Errors: InvalidArgument with astcenc's message (it
// refuses a configuration or the data).
bool block_is_astc_hdr(BlockFormat format);
Status encode_astc_level(ConstImageView level, BlockFormat format, Effort effort,
                         bool normal_map, const Executor& exec, std::vector<uint8_t>* out);
Status decode_astc_level(const uint8_t* blocks, BlockFormat format, bool normal_map,
                         const Executor& exec, ImageView out);

// BC1: RGB 5:6:5 endpoints, 2-bit indices. With `allow_punchthrough`, texels whose
// alpha < 128 become the transparent index (BC1 with 1-bit alpha, "bc1a"); otherwise
// alpha is ignored and every texel decodes opaque (the 3-colour mode may be used
// without its transparent entry).
void encode_bc1_block(const uint8_t rgba[16][4], bool allow_punchthrough, Effort effort,
                      uint8_t out[8]);
void decode_bc1_block(const uint8_t in[8], uint8_t rgba[16][4]);

// BC3: a BC4-style alpha block followed by a BC1 colour block (always 4-colour mode).
void encode_bc3_block(const uint8_t rgba[16][4], Effort effort, uint8_t out[16]);
void decode_bc3_block(const uint8_t in[16], uint8_t rgba[16][4]);

// BC4 (unsigned): one channel, 8-bit endpoints, 3-bit indices.
void encode_bc4_block(const uint8_t values[16], Effort effort, uint8_t out[8]);
void decode_bc4_block(const uint8_t in[8], uint8_t values[16]);

// BC5 (unsigned): two independent BC4 blocks, red then green.
void encode_bc5_block(const uint8_t rg[16][2], Effort effort, uint8_t out[16]);
void decode_bc5_block(const uint8_t in[16], uint8_t rg[16][2]);

// BC7: RGBA, all eight modes (0-7) as the effort allows.
void encode_bc7_block(const uint8_t rgba[16][4], Effort effort, uint8_t out[16]);
void decode_bc7_block(const uint8_t in[16], uint8_t rgba[16][4]);

// BC6H: RGB half floats, unsigned (BC6H_UF16) or signed (BC6H_SF16), all 14 modes as the
// effort allows. Negative inputs to the unsigned format are clamped to 0; NaN/Inf
// inputs must be replaced by the caller (the texture path refuses or repairs them).
void encode_bc6h_block(const uint16_t rgb_half[16][3], bool is_signed, Effort effort,
                       uint8_t out[16]);
void decode_bc6h_block(const uint8_t in[16], bool is_signed, uint16_t rgb_half[16][3]);

}  // namespace texkit::compress
