// texkit/noise/noise.h: Perlin's improved gradient noise (2002), fractal sums of it,
// exactly periodic variants, and fast batched evaluation over texel grids (docs/noise.md).
//
// Conventions
// - Noise space: the lattice has one cell per unit; noise is 0 at every integer point.
//   Seed 0 is Ken Perlin's reference implementation ("Improving Noise", SIGGRAPH 2002)
//   with his permutation, bit for bit: perlin_noise(3.14, 42, 7) == 0.13691995878400012.
//   Other seeds shuffle the permutation (Fisher-Yates driven by splitmix64(seed)).
//   Every seed has period 256 along each axis. The raw range is not [-1, 1]: with the
//   reference permutation it is [-1.02659, +1.03635] (exhaustive search over all 256^3
//   cells, docs/noise.md); kPerlinRawBound = 1.0365 bounds |n|.
// - Positions are double. Lattice indices are taken with floor (not truncation), so
//   negative coordinates are continuous across 0, and the fraction x - floor(x) is exact
//   in double, so far-away positions (1e6..1e7 and beyond) keep ~1e-9 accuracy.
//   |position| must stay below 2^52 (plan_noise checks the grid's range).
// - Grids: texel (i, j, k) of a W x H x D grid has its centre at texel-space position
//   (i + 0.5, j + 0.5, k + 0.5) (row 0 = top, slice 0 = front), the same texel-centre
//   rule as texkit/core/image.h. Octave o maps texel-space t to noise space by
//       p_o,a = origin_a * r_o,a + offset_o,a + t_a * step_o,a       (a = x, y, z)
//   with r_o,a = L^o (L the lacunarity) and step_o,a = frequency * L^o / W for every axis
//   (square cells; `frequency` counts lattice cells across the width). With tileable,
//   each axis instead gets an integer lattice period
//   P_o,a = max(1, round(frequency * L^o * N_a / W)) cells (N_a = W, H or D),
//   step_o,a = P_o,a / N_a, r_o,a = P_o,a / P_0,a, and the lattice indices wrap modulo
//   P_o,a: the texture tiles exactly (texel N_a continues into texel 0) for every type.
//   A 2D grid (depth 1) tiles in x and y only; its z keeps the non-tileable mapping.
//   A noise-space position x (of octave 0) maps to x_a * r_o,a + offset_o,a in octave o.
//   offset_o is a fixed per-octave shift (0 for octave 0) that keeps the lattices of
//   different octaves from coinciding (otherwise every octave is 0 at integer points).
// - Fractal types (a_o = gain^o, n_o = noise of octave o):
//       perlin      n_0                       raw range [-B, B], B = kPerlinRawBound
//       fbm         sum a_o n_o               raw range [-B S, B S], S = sum a_o
//       turbulence  sum a_o |n_o|             raw range [0, B S]
//       ridged      sum a_o (1 - |n_o|)^2     raw range [0, S]  (|n| <= B keeps it)
//   The [0,1] remap is the affine map of that guaranteed range onto [0,1] (so nothing
//   clips): perlin/fbm v = 0.5 + 0.5 n / (B S), turbulence v = t / (B S), ridged v = r/S.
//
// Thread safety: all functions are reentrant; the grid renderer parallelises rows
// through the Executor and gives bit-identical results for any thread count and, since
// no FMA is used, for either kernel (scalar SSE2 or AVX2).
#pragma once

#include <array>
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
namespace texkit {

// Upper bound of |perlin_noise| for the reference permutation (its maximum is
// 1.0363538, its minimum -1.0265926; other seeds are not searched exhaustively: values
// outside the bound would clip in the [0,1] remap, see docs/noise.md).
inline constexpr double kPerlinRawBound = 1.0365;

inline constexpr int kMaxNoiseOctaves = 32;

enum class NoiseType { Perlin, Fbm, Turbulence, Ridged };
std::optional<NoiseType> parse_noise_type(std::string_view name);  // "perlin", "fbm"...
std::string_view to_string(NoiseType type);

// Perlin's permutation of 0..255, stored twice (512 entries) so that p[p[x] + y] never
// needs a mask.
struct NoisePermutation {
    std::array<uint8_t, 512> p{};
    // Seed 0: Perlin's reference table. Other seeds: a deterministic shuffle.
    static NoisePermutation from_seed(uint32_t seed);
};

// Lattice period per axis in cells (>= 1). 256 is the natural period of the hash;
// any other value makes the noise wrap its lattice indices modulo the period.
struct NoisePeriod {
    int64_t x = 256, y = 256, z = 256;
};

// The reference improved noise at (x, y, z), seed 0. Cost ~35 ns (one core).
double perlin_noise(double x, double y, double z);
// Same with any permutation, and optionally periodic (period (256,256,256) is identical
// to the plain noise). Evaluated in Perlin's order of operations, so seed 0 with the
// default period reproduces the reference exactly.
double perlin_noise(double x, double y, double z, const NoisePermutation& perm,
                    const NoisePeriod& period = {});

struct NoiseOptions {
    NoiseType type = NoiseType::Perlin;
    double frequency = 4.0;   // lattice cells across the grid width (octave 0), > 0
    int octaves = 1;          // 1..32 for fractal types; 0 = auto (Nyquist-limited)
    double lacunarity = 2.0;  // frequency ratio between octaves, > 0
    double gain = 0.5;        // amplitude ratio between octaves
    uint32_t seed = 0;        // 0 = Perlin's reference permutation
    // Noise position of texel-space (0,0,0). The default z = 0.5 keeps 2D images
    // half-way between lattice planes: on an integer z plane 8 of the 12 gradients
    // project onto the x/y axes and the noise shows axis-aligned streaks.
    std::array<double, 3> origin{0, 0, 0.5};
    bool tileable = false;  // integer lattice periods per octave, see above
    // Grid the mapping refers to (needed for images, tileable and auto octaves).
    int width = 0, height = 0, depth = 1;
    // Kernel for the grid renderer: 0 auto (AVX2 when the CPU has it), 1 scalar only.
    int kernel = 0;
};

// One resolved octave.
struct NoiseOctave {
    double amplitude = 1;
    std::array<double, 3> ratio{1, 1, 1};  // r_o,a: octave-0 noise position -> octave o
    std::array<double, 3> offset{};        // offset_o,a (0 for octave 0)
    std::array<double, 3> base{};          // origin * ratio + offset (texel-space 0)
    std::array<double, 3> step{};          // noise units per texel along x, y, z
    NoisePeriod period;                    // lattice period (256 unless tileable)
    double texels_per_cell = 0;            // smallest over the grid's axes (1 / max step)
};

// The resolved field: what plan_noise decided, for evaluation and for reports.
struct NoisePlan {
    NoiseOptions options;
    NoisePermutation perm;
    std::vector<NoiseOctave> octaves;
    std::string octave_reason;  // why this many octaves (one line, for reports)
    bool aliasing = false;      // an octave has < 2 texels per cell (explicit --octaves)
    double raw_min = 0, raw_max = 0;  // guaranteed raw range (see the remap above)
    std::string kernel_name;          // "avx2" or "scalar"

    // Remap of a raw value to [0, 1] (affine map of [raw_min, raw_max]).
    double remap(double raw) const { return (raw - raw_min) / (raw_max - raw_min); }
};

// Validates the options and resolves the octaves. Auto octaves keep octave o only while
// its lattice cells are at least 2 texels wide along every axis of the grid (one cell is
// one cycle of the lattice, so that is the Nyquist limit 0.5 cycles/texel), capped at 32.
// Errors (InvalidArgument): non-positive or non-finite frequency/lacunarity, octaves out
// of range, auto octaves or tileable without a grid size, auto with lacunarity <= 1,
// a first octave already above the Nyquist limit with auto, positions beyond 2^52.
Result<NoisePlan> plan_noise(const NoiseOptions& options);

// The raw fractal value at a noise-space position of octave 0 (p_o = position * r_o +
// offset_o, periods as planned). Scalar, Perlin's order of operations: for type perlin
// this is perlin_noise(x, y, z, perm, period) exactly.
double evaluate_noise(const NoisePlan& plan, double x, double y, double z);
// The raw value at a texel-space position (texel centre i + 0.5), with the grid
// mapping p_o = base_o + t * step_o that render_noise_slice uses.
double evaluate_noise_texel(const NoisePlan& plan, double tx, double ty, double tz);

// Raw values of one grid slice at texel-space depth z_texel (slice k: k + 0.5) into
// channel 0 of every pixel of `out` (out.width/height must equal the plan's grid).
// Rows run in parallel. Agrees with evaluate_noise_texel within 1e-12 (different, exact-
// in-maths operation order; see docs/noise.md). Cost (one core, docs/noise.md): ~3 ns per
// texel and octave for cells of 8+ texels, ~8 ns at 2 texels per cell.
Status render_noise_slice(const NoisePlan& plan, double z_texel, ImageView out,
                          const Executor& exec);

// One grid row in double precision: `plan.options.width` raw values of row `row`
// (texel-space y = row + 0.5) at texel depth z_texel, same kernel as above. Single-
// threaded; for tests, benchmarks and callers with their own row loop.
Status render_noise_row(const NoisePlan& plan, int row, double z_texel, double* out);

// Colour ramp: stops at positions in [0,1] (increasing), linear RGB interpolation,
// clamped outside the first and last stop.
struct RampStop {
    double position = 0;
    std::array<float, 3> rgb{};
};
// (texgen parses its --ramp text into these stops.)

struct NoiseOutputOptions {
    bool raw = false;            // keep raw values (no remap, no ramp, no dither)
    std::vector<RampStop> ramp;  // empty: one grey channel
    int dither_bits = 0;         // 8: add +-0.5 LSB hash dither for 8-bit output
};

// Renders the whole grid: depth == 1 gives one image (slice at z_texel), depth > 1
// gives `depth` slices (z_texel ignored). Values remapped to [0,1] (unless raw), then
// ramped and dithered. Errors: those of plan_noise, ResourceLimit when the grid has more
// than 2^31 texels or cannot be allocated.
Result<std::vector<Image>> render_noise(const NoisePlan& plan, double z_texel,
                                        const NoiseOutputOptions& output,
                                        const Executor& exec);

// Remaps channel 0 of raw values, expands them through the ramp and dithers, into `out`
// (same size; 1 channel without a ramp, 3 with one; may be `raw` itself). `slice` and
// `first_row` (the row of the grid that raw's row 0 is) key the deterministic dither.
// Used by render_noise.
void finish_noise_image(const NoisePlan& plan, const NoiseOutputOptions& output,
                        ConstImageView raw, ImageView out, int slice, int first_row = 0);

}  // namespace texkit
TEXKIT_PUBLIC_END
