// texkit/core/color.h: colour-space conversion, so that filtering happens in linear light.
//
// Names understood everywhere (case-insensitive):
//   "linear"  scene-linear, no transfer function (aliases: "lin", "scene_linear", "Linear")
//   "srgb"    IEC 61966-2-1 sRGB transfer function with Rec.709 primaries ("sRGB")
//   "data"    not colour: never converted (normals, heights, masks; alias "raw")
//   "gammaG"  a pure power law, e.g. "gamma2.2" (OIIO tags PNGs with gAMA this way)
// texkit evaluates these four itself in double precision (exact, and fast through
// tables for 8/16-bit data). Any other name is a colour space of the OpenColorIO config
// named by $OCIO, converted to that config's scene_linear role; with no $OCIO set such
// names are an error. Only colour channels are converted (RGB, or channel 0 of a
// one- or two-channel grey image); alpha and extra channels pass through.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "texkit/core/exec.h"
#include "texkit/core/export.h"
#include "texkit/core/image.h"
#include "texkit/core/result.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

// Lower-case canonical name for the built-in spaces ("sRGB" -> "srgb",
// "scene_linear" -> "linear", "raw" -> "data", "Gamma2.2" -> "gamma2.2"); other names
// are returned unchanged.
std::string canonical_colorspace(std::string_view name);

// True for "data" (never converted).
bool is_data_colorspace(std::string_view name);

// Scalar sRGB transfer functions (exact IEC 61966-2-1 formulas).
double srgb_to_linear(double v);
double linear_to_srgb(double v);

// Converts pixels from one colour space to another. Thread-safe after creation.
class ColorConverter {
public:
    // Fails with InvalidArgument for an unknown space (or an OCIO space without $OCIO).
    static Result<ColorConverter> create(std::string_view from, std::string_view to);

    ColorConverter();
    ~ColorConverter();
    ColorConverter(ColorConverter&&) noexcept;
    ColorConverter& operator=(ColorConverter&&) noexcept;

    bool is_identity() const;
    const std::string& from() const;
    const std::string& to() const;

    // Converts the colour channels of `count` interleaved pixels in place.
    // color_channels is 1 (grey) or 3 (RGB); the other channels are left alone.
    void apply(float* pixels, size_t count, int channels, int color_channels) const;
    // Whole image, rows in parallel.
    void apply(ImageView image, int color_channels, const Executor& exec) const;
    // apply(image, ...) followed by the rounding of texkit's 8-bit writers (clamp to
    // [0, 1], times 255, round half up: code k), the colour channels stored as k / 255,
    // the float every writer turns into code k again; other channels are left alone.
    // So an 8-bit file written from the result is byte-identical to one written from
    // apply()'s, but the transfer function is not evaluated per texel: for per-channel
    // conversions the 255 code thresholds are found once (bisection over floats, ~8000
    // evaluations, on the first call) and each texel costs a table lookup. Conversions
    // that are not per channel (OCIO) run apply() and round. NaN gives code 0, as in
    // the writers. Thread-safe.
    void apply_8bit(ImageView image, int color_channels, const Executor& exec) const;
    // The conversion of i / (levels - 1) for i in [0, levels): a decode table for
    // 8-bit (levels = 256) or 16-bit (65536) data. Empty when the conversion is not
    // per-channel (an OCIO transform that mixes channels).
    std::vector<float> table(int levels) const;

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

// How many leading channels are colour for an image with this many channels and this
// alpha channel index (-1 for none): 3 for RGB(A...), 1 for grey (+alpha).
int color_channel_count(int channels, int alpha_channel);

}  // namespace texkit
TEXKIT_PUBLIC_END
