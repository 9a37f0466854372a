// texkit/compress/compress.h: block-compressed texture levels (BC1-BC7, BC6H) for
// engines. Encoders and decoders are written here from the Khronos Data Format
// Specification 1.3 and the Direct3D 11 functional specification (Debian has no
// BC7/BC6H encoder library, and libsquish/NVTT 2.0.8 are old); docs/containers.md.
//
// Conventions:
//   - a level is a ConstImageView of the values as they will be stored: for the LDR
//     formats values in [0, 1] in the format's transfer (sRGB-encoded colour for the
//     -srgb container formats; the caller converts), quantised to 8 bits as
//     round(clamp(v, 0, 1) * 255) before encoding; for BC6H linear light, converted
//     to half (nearest even);
//   - channel mapping into the format's channels, as the uncompressed containers do
//     (texkit/io/containers.h): RGB(A) formats take 1 (grey), 2 (grey + alpha), 3 (alpha
//     1) or 4 channels; BC4 takes channel 0 of any image, BC5 channels 0 and 1 (a
//     normal map's x and y: the engine rebuilds z = sqrt(1 - x^2 - y^2));
//   - blocks are 4x4 texels (ASTC: W x H), row-major, the first block at the top-left;
//     a level whose size is not a multiple of the block size is padded by repeating
//     its last column and row (the padding decodes to texels a sampler never reads);
//   - ASTC: LDR formats quantise to 8 bits as above; HDR takes linear light as float
//     (negative values and NaN are the caller's business, as for BC6H);
//   - work runs in parallel over rows of blocks on the Executor and the bytes are the
//     same for any thread count (each block depends on its own texels only).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "texkit/core/exec.h"
#include "texkit/core/export.h"
#include "texkit/core/image.h"
#include "texkit/core/result.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit::compress {

// Encoder effort: Fast for previews, Normal the default, Max the most exhaustive
// search each format allows. Cost grows roughly 3-10x per step (docs/performance.md).
enum class Effort { Fast, Normal, Max };
std::optional<Effort> parse_effort(std::string_view name);  // fast|normal|max
std::string_view to_string(Effort effort);

// The block formats. BC1: RGB, alpha ignored (decodes opaque). BC1A: RGB + 1-bit alpha
// (alpha < 0.5 -> transparent black). BC3: RGBA. BC4: one channel. BC5: two channels.
// BC6H / BC6H_SF: RGB half float, unsigned / signed. BC7: RGBA.
// ASTC (ARM's libastcenc, Debian libastcenc-dev; compress/astc.cpp): RGBA, 16 bytes a
// block of W x H texels for every 2D block size, three per size in this order: LDR
// (linear, astcenc profile LDR), LDR sRGB (LDR_SRGB: the values are sRGB-encoded, the
// decoder interpolates as an sRGB texture does) and HDR (profile HDR: linear light,
// values above 1 kept; decoded as half floats).
enum class BlockFormat {
    BC1,
    BC1A,
    BC3,
    BC4,
    BC5,
    BC6H,
    BC6H_SF,
    BC7,
    ASTC_4x4,
    ASTC_4x4_SRGB,
    ASTC_4x4_HDR,
    ASTC_5x4,
    ASTC_5x4_SRGB,
    ASTC_5x4_HDR,
    ASTC_5x5,
    ASTC_5x5_SRGB,
    ASTC_5x5_HDR,
    ASTC_6x5,
    ASTC_6x5_SRGB,
    ASTC_6x5_HDR,
    ASTC_6x6,
    ASTC_6x6_SRGB,
    ASTC_6x6_HDR,
    ASTC_8x5,
    ASTC_8x5_SRGB,
    ASTC_8x5_HDR,
    ASTC_8x6,
    ASTC_8x6_SRGB,
    ASTC_8x6_HDR,
    ASTC_8x8,
    ASTC_8x8_SRGB,
    ASTC_8x8_HDR,
    ASTC_10x5,
    ASTC_10x5_SRGB,
    ASTC_10x5_HDR,
    ASTC_10x6,
    ASTC_10x6_SRGB,
    ASTC_10x6_HDR,
    ASTC_10x8,
    ASTC_10x8_SRGB,
    ASTC_10x8_HDR,
    ASTC_10x10,
    ASTC_10x10_SRGB,
    ASTC_10x10_HDR,
    ASTC_12x10,
    ASTC_12x10_SRGB,
    ASTC_12x10_HDR,
    ASTC_12x12,
    ASTC_12x12_SRGB,
    ASTC_12x12_HDR
};
constexpr int kAstcBlockSizes = 14;  // ASTC_4x4 ... ASTC_12x12
// "bc1", "bc1a", ..., "bc6h-signed", "astc-4x4", "astc-4x4-srgb", "astc-4x4-hdr", ...
std::string_view to_string(BlockFormat format);
int block_bytes(BlockFormat format);     // 8 for BC1, BC1A and BC4; 16 otherwise
int block_channels(BlockFormat format);  // channels decoded: 4, 4, 4, 1, 2, 3, 3, 4; ASTC 4
bool block_is_float(BlockFormat format);  // BC6H, BC6H_SF and the ASTC HDR formats
bool block_is_astc(BlockFormat format);
bool block_is_srgb(BlockFormat format);  // the ASTC sRGB formats (BC: a container matter)
// Texels a block covers: 4 x 4 for BCn, W x H for ASTC.
int block_width(BlockFormat format);
int block_height(BlockFormat format);
// The ASTC format of block size `index` (0 = 4x4 ... 13 = 12x12) and profile
// (0 LDR, 1 sRGB, 2 HDR).
BlockFormat astc_format(int index, int profile);
// Bytes of a level: ceil(w / bw) * ceil(h / bh) * block_bytes.
size_t level_block_bytes(BlockFormat format, int width, int height);

// True when this build has the codec (BC7/BC6H come from their own source files; a
// build without them encodes and decodes every other format).
bool block_format_available(BlockFormat format);

// Encodes one level (see the conventions above) and appends its blocks in file order
// (block rows top first) to *out. Errors: InvalidArgument (empty image, a channel
// count the format cannot take, a codec missing from this build). Cost: one block
// search per 16 texels (Effort), parallel over block rows.
Status encode_level(ConstImageView level, BlockFormat format, Effort effort,
                    const Executor& exec, std::vector<uint8_t>* out);

// Decodes level_block_bytes(format, width, height) bytes at `blocks` into an image of
// block_channels(format) channels: LDR values v / 255, BC6H and ASTC HDR the half
// values as float.
// Errors: InvalidArgument (size mismatch, codec missing).
Result<Image> decode_level(const uint8_t* blocks, size_t size, int width, int height,
                           BlockFormat format, const Executor& exec);

// The same for a normal map (0.5 n + 0.5 in channels 0..2) when normal_map is true.
// Only the LDR ASTC formats code it differently, as `astcenc -normal` does: x and y
// become the block's luminance and alpha (swizzle rrrg) under libastcenc's normal-map
// error metric, so an engine samples x from .r and y from .a and rebuilds z; decoding
// returns x, y, z = sqrt(1 - x^2 - y^2) rebuilt (in 0.5 n + 0.5 units) and 1. Every
// other format ignores the flag (BC5 holds x and y in its two channels). The blocks of
// an ASTC level must be decoded with the flag they were encoded with.
Status encode_level(ConstImageView level, BlockFormat format, Effort effort,
                    bool normal_map, const Executor& exec, std::vector<uint8_t>* out);
Result<Image> decode_level(const uint8_t* blocks, size_t size, int width, int height,
                           BlockFormat format, bool normal_map, const Executor& exec);

// The error of a decoded level against the values that were encoded (the `--report`).
// LDR: both sides in 8-bit units, over the channels the input holds and the format
// stores (alpha counted only when the input has alpha and the format stores it):
// psnr = 10 log10(255^2 / mse), max_error in 8-bit steps. BC6H: over RGB after the
// tone map x / (1 + x) (negative values -> 0), psnr against a peak of 1, max_error in
// tone-mapped units. normal_map: the reference holds encoded normals 0.5 n + 0.5 in
// channels 0..2 and the decoded ones are rebuilt from x, y (and z unless the format
// holds two channels); mean and max angle in degrees. PSNR of an exact level is inf.
struct LevelError {
    double psnr = 0, rmse = 0, max_error = 0;
    double mean_angle_deg = 0, max_angle_deg = 0;  // normal maps only
};
LevelError measure_level_error(ConstImageView reference, ConstImageView decoded,
                               BlockFormat format, bool normal_map, const Executor& exec);

// ---- "No more than the asset needs" (--format auto; docs/containers.md) ----
// Bits a texel costs: block_bytes * 8 / (block_width * block_height): 4 for BC1, BC1A
// and BC4, 8 for the other BC formats, 128 / (W * H) for ASTC (8 at 4x4 ... 0.89 at
// 12x12).
double bits_per_texel(BlockFormat format);

// The bound a chosen format must meet on level 0 (every bound given, > 0, must hold;
// 0 leaves it open): PSNR in dB and RMSE in the units of LevelError (8-bit steps for
// LDR formats, tone-mapped x / (1 + x) units for BC6H and ASTC HDR), the mean angle
// in degrees for normal maps.
struct ErrorBound {
    double min_psnr = 0, max_rmse = 0, max_angle_deg = 0;
    bool empty() const {
        return !(min_psnr > 0) && !(max_rmse > 0) && !(max_angle_deg > 0);
    }
    bool met_by(const LevelError& e) const;
};

// Which engines the automatic choice writes for: BC (desktop and consoles: BC1, BC1A,
// BC3, BC4, BC5, BC6H, BC7) or ASTC (mobile, Apple: the 14 2D block sizes). The two
// are not mixed: an engine reads one family or the other.
enum class FormatFamily { BC, ASTC };

// The candidates for an image of `channels` channels, cheapest (fewest bits per
// texel) first, ties in this order. BC: normal maps BC5; 1 channel BC4; 2 channels
// BC5 (sRGB grey + alpha: BC3); 3 channels BC1, BC7; 4 channels BC1A, BC3, BC7; HDR
// (float data) BC6H for 1 or 3 channels, none with alpha. ASTC: every block size from
// 12x12 to 4x4 by bits per texel, in the LDR, sRGB (srgb) or HDR (hdr) profile.
// BC7 only when this build has it. The caller falls back to an uncompressed format.
std::vector<BlockFormat> auto_candidates(FormatFamily family, int channels, bool srgb,
                                         bool hdr, bool normal_map);

// One candidate tried: its level-0 error (faces pooled) and whether it met the bound.
struct FormatTrial {
    BlockFormat format{};
    LevelError error;
    bool meets = false;
};
struct FormatChoice {
    std::optional<BlockFormat> format;  // nullopt: no candidate meets the bound
    std::vector<FormatTrial> trials;    // in the order tried
    // The chosen format's encoded faces (blocks[f] for faces[f]), to be stored as they
    // are rather than encoded again.
    std::vector<std::vector<uint8_t>> blocks;
};
// Encodes `faces` (level 0: one image, or a cube's six) in the candidates, decodes
// them and measures the pooled error (measure_level_error over all faces: mean of the
// faces' squared error, max of the max), and returns the cheapest candidate that meets
// `bound`. The search bisects the list (at most ceil(log2(n + 1)) encodes: 4 of the 14
// ASTC sizes) on the premise that error grows as bits fall; a premise true of most
// images measured, not a theorem, so the guarantee is: the chosen format meets the bound
// and the next cheaper candidate, when there is one, was tried and does not. Deterministic.
// Errors: those of encode_level; InvalidArgument for an empty bound or no faces.
Result<FormatChoice> choose_block_format(const std::vector<ConstImageView>& faces,
                                         const std::vector<BlockFormat>& candidates,
                                         const ErrorBound& bound, Effort effort,
                                         bool normal_map, const Executor& exec);

}  // namespace texkit::compress
TEXKIT_PUBLIC_END
