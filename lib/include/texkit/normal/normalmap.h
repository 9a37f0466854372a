// texkit/normal/normalmap.h: tangent-space normal maps from height maps, their encodings
// and conventions, normal-map mip chains with a variance channel, and re-encoding.
//
// Conventions (REFERENCE.md section 1, docs/normalmap.md):
// - Heights are data: no colour conversion. A height value v (as stored, integer files
//   read as [0, 1]) is h = v * height_scale texel units, i.e. one texel of horizontal
//   distance equals one unit of h. With real units, height_scale = H / T where H is the
//   world height of v = 1 and T the world size of one texel (height_scale_from_range).
// - Tangent space: x along +u (to the right), the normal's y is "up in the image"
//   (toward row 0) in the OpenGL convention, z out of the surface:
//       OpenGL:  n = normalize(-dh/dx, +dh/dy_row, 1)
//       DirectX: n = normalize(-dh/dx, -dh/dy_row, 1)   (green flipped)
//   where dh/dy_row is the derivative along increasing row index (downward).
// - Encoded normals are e = 0.5 * n + 0.5 per component, in [0, 1].
// - Borders: every stencil tap outside the image is mapped with wrap_index (Repeat,
//   Clamp, Mirror; Black is refused because a zero border is a cliff). A tileable height
//   map with Repeat gives a tileable normal map (the stencil is shift-invariant).
//
// Every function is deterministic for any thread count (work split by rows, no
// reductions across rows except in index order). No function prints or exits.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "texkit/core/exec.h"
#include "texkit/core/export.h"
#include "texkit/core/filter.h"
#include "texkit/core/image.h"
#include "texkit/core/result.h"
#include "texkit/core/wrap.h"
#include "texkit/mip/mipmap.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

// Derivative stencils (weights in docs/normalmap.md). Each is exact on a plane.
//   Forward: h(x+1) - h(x)                      2 taps, biased by half a texel
//   Central: (h(x+1) - h(x-1)) / 2              2 taps
//   Sobel:   3x3, smoothing [1 2 1] across, /8
//   Scharr:  3x3, smoothing [3 10 3] across, /32
//   Sobel5:  5x5, derivative [-1 -2 0 2 1] x smoothing [1 4 6 4 1], /128: the wide,
//            noise-suppressing option for scanned heights
enum class NormalKernel { Forward, Central, Sobel, Scharr, Sobel5 };
std::optional<NormalKernel> parse_normal_kernel(std::string_view name);  // "central"...
std::string_view to_string(NormalKernel kernel);
const std::vector<NormalKernel>& all_normal_kernels();

enum class NormalConvention { OpenGL, DirectX };
std::optional<NormalConvention> parse_normal_convention(std::string_view name);
std::string_view to_string(NormalConvention convention);  // "opengl", "directx"

// Which channel of the input holds the height. Auto: channel 0 of a 1- or 2-channel
// (grey, grey+alpha) image; for 3+ channels only when R, G and B are identical at
// every texel (a grey image stored as RGB), else an UnsupportedInput error: texkit does
// not guess. Luminance = 0.2126 R + 0.7152 G + 0.0722 B of the stored values (no
// linearisation: the input is data).
enum class HeightChannel { Auto, R, G, B, A, Luminance };
std::optional<HeightChannel> parse_height_channel(
    std::string_view name);  // "r", "luminance"
std::string_view to_string(HeightChannel channel);

// height_scale for world units: range = world height of a stored value of 1,
// texel_size = world size of one texel. Both must be > 0.
inline double height_scale_from_range(double range, double texel_size) {
    return range / texel_size;
}

// Extracts the height channel as a one-channel image (values as stored).
// alpha_channel: the file's alpha channel index (-1 none), used by HeightChannel::A.
// Errors: InvalidArgument (channel absent, e.g. A without alpha, B of a grey image),
// UnsupportedInput (Auto on a colour image with differing channels). `source` names
// the file in messages. Cost: one pass over the image.
Result<Image> extract_height(ConstImageView image, HeightChannel channel, int alpha_channel,
                             std::string_view source, const Executor& exec);

struct NormalMapOptions {
    NormalKernel kernel = NormalKernel::Central;
    NormalConvention convention = NormalConvention::OpenGL;
    WrapMode wrap = WrapMode::Clamp;  // Repeat for tileable inputs
    double height_scale = 1.0;        // texel units of height per stored unit, > 0
};

// Decoded unit normals (3 channels, x y z, z > 0) of a one-channel height field, into
// `out` (same size, 3 channels). Non-finite heights give non-finite normals near them;
// callers check the input first (find_nonfinite). Errors: InvalidArgument (sizes,
// channels, Black wrap, scale <= 0 or not finite). Cost: O(W*H*taps), memory-bound;
// no temporary image.
Status height_to_normals(ConstImageView height, ImageView out,
                         const NormalMapOptions& options, const Executor& exec);
Result<Image> height_to_normals(ConstImageView height, const NormalMapOptions& options,
                                const Executor& exec);

// Turns decoded normals (channels 0..2) into the stored form e = 0.5 n + 0.5.
struct NormalEncodeOptions {
    bool two_channel = false;  // write only x, y (BC5-style; z = sqrt(1 - x^2 - y^2))
    // 0: keep floats. 8 or 16: snap every value to k / (2^bits - 1) so that any writer
    // stores exactly these codes (no rounding ambiguity).
    int quantize_bits = 0;
    // With quantize_bits: stochastic rounding floor(e * M + u), u uniform in [0, 1) from
    // a hash of (x, y, channel, seed), so smooth slopes do not band: unbiased on
    // average, error < 1 code (plain rounding: <= 0.5 code). Deterministic.
    bool dither = false;
    uint32_t seed = 0;
};
// out has 2 or 3 channels (as options.two_channel) plus any extra channels, which are
// left untouched (e.g. a variance channel the caller fills). Errors: InvalidArgument.
Status encode_normals(ConstImageView normals, ImageView out,
                      const NormalEncodeOptions& options, const Executor& exec);

// Decodes a stored normal map (e = 0.5 n + 0.5 in channels 0..1 or 0..2) into unit
// normals, converting from convention `from` to `to` (flips y when they differ). A
// 2-channel map gets z = sqrt(max(0, 1 - x^2 - y^2)). Zero-length vectors become
// (0, 0, 1). Errors: InvalidArgument (fewer than 2 channels).
Result<Image> decode_normals(ConstImageView encoded, NormalConvention from,
                             NormalConvention to, const Executor& exec);

// Angle between two vectors in degrees (not necessarily unit length), in double.
double angle_between_deg(const float* a, const float* b);

// What the optional 4th channel of a normal-map mip chain keeps of the normal variance
// that averaging loses. With |Na| the length of the unnormalised mean of the level-0
// unit normals under a texel (1 at level 0, < 1 where normals diverge):
//   Toksvig:   the Toksvig factor |Na| itself (Toksvig 2005: a Blinn-Phong exponent s
//              becomes s' = |Na| s / (|Na| + s (1 - |Na|))).
//   Roughness: alpha' = min(1, sqrt(alpha0^2 + (1 - |Na|) / |Na|)), the Toksvig variance
//              added to a base roughness alpha0 (the usual "specular AA" roughness).
enum class NormalVariance { None, Toksvig, Roughness };
std::optional<NormalVariance> parse_normal_variance(std::string_view name);
std::string_view to_string(NormalVariance variance);

struct NormalMipOptions {
    FilterKind filter = FilterKind::Box;
    WrapMode wrap = WrapMode::Clamp;
    NormalVariance variance = NormalVariance::None;
    float base_roughness = 0.f;  // alpha0 for Roughness
    int max_levels = 0;          // 0: down to 1x1
};

// A normal-map mip chain from decoded unit normals (3 channels): levels 1.. as
// build_mip_chain returns them with MipmapOptions::normal_map = true (renormalised,
// decoded), each with a 4th variance channel when options.variance != None. Level 0's
// variance value is variance_at_level0(options). Cost: one build_mip_chain over 3
// channels; a variance channel adds a second one without renormalisation (to measure
// |Na|). No copy of level 0 when `normals` has exactly 3 channels. Errors:
// InvalidArgument.
Result<std::vector<Image>> build_normal_mip_chain(ConstImageView normals,
                                                  const NormalMipOptions& options,
                                                  const Executor& exec);
float variance_at_level0(const NormalMipOptions& options);
// The variance-channel value for a mean-normal length |Na| in [0, 1].
float variance_value(double mean_length, const NormalMipOptions& options);

}  // namespace texkit
TEXKIT_PUBLIC_END
