// texkit/core/filter.h: 1-D reconstruction/antialiasing kernels and the separable
// resampler.
//
// Kernels are defined in units of the output texel spacing; when resampling by a
// factor s = in/out > 1 (minifying) the kernel is stretched by s in input texels.
// Radii: box 0.5, tent 1, mitchell 2, catmull-rom 2, bspline 2, lanczos3 3, kaiser 3.
// Box is integrated exactly over each input texel (so odd sizes get the exact
// polyphase area weights, e.g. 5 -> 2 uses 1, 1, 0.5 / 2.5); the others are
// evaluated at input texel centres and normalised to sum to one.
#pragma once

#include <optional>
#include <string_view>
#include <vector>

#include "texkit/core/exec.h"
#include "texkit/core/export.h"
#include "texkit/core/image.h"
#include "texkit/core/wrap.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

enum class FilterKind { Box, Tent, Mitchell, CatmullRom, BSpline, Lanczos3, Kaiser };

std::optional<FilterKind> parse_filter(std::string_view name);
std::string_view to_string(FilterKind kind);  // "box", "tent", "mitchell", ...
// All kinds in a stable order, for --help texts and sweeps.
const std::vector<FilterKind>& all_filters();

float filter_radius(FilterKind kind);         // support half-width in output texels
float filter_eval(FilterKind kind, float x);  // un-normalised kernel value at x

// Precomputed weights for resampling one axis from n_in to n_out texels. Output texel
// i is centred at input coordinate (i + 0.5) * n_in / n_out (texel-centred: no
// half-texel shift). Taps outside [0, n_in) are folded by the wrap mode; with Black
// they are dropped without renormalising (the outside reads as zero).
struct AxisWeights {
    int n_in = 0, n_out = 0;
    std::vector<int> first;  // per output: offset into taps
    std::vector<int> count;  // per output: number of taps
    std::vector<int> index;  // input texel index of each tap, in [0, n_in)
    std::vector<float> weight;
    // Outputs [run_begin, run_end) share one tap pattern (the polyphase case): output i
    // reads input texels run_step * i + run_offset + k for k < count[run_begin], with
    // weights bit-identical to output run_begin's. make_axis_weights finds the run for
    // integer ratios (every interior texel of an even 2:1 reduction); the row kernels
    // then skip the index table there. Empty (run_begin == run_end) otherwise.
    int run_begin = 0, run_end = 0, run_step = 0, run_offset = 0;
};
AxisWeights make_axis_weights(int n_in, int n_out, FilterKind kind, WrapMode wrap);

// Separable resize of src into dst (dst's size is the target size, same channel count).
// Cost: O(W*H*C*(taps_x + taps_y)); temporary memory of one horizontally filtered image
// (dst.width x src.height). Deterministic for any thread count.
void resample(ConstImageView src, ImageView dst, FilterKind kind, WrapMode wrap_s,
              WrapMode wrap_t, const Executor& exec);

}  // namespace texkit
TEXKIT_PUBLIC_END
