// texkit/envmap/prefilter.h: prefiltered image-based lighting from an environment map:
// the GGX radiance cube mip chain of the split-sum approximation, the diffuse
// irradiance cube, order-2 spherical harmonics (SH9) and the DFG (BRDF) lookup table
// (docs/envmap.md, "Prefiltered lighting").
//
// Conventions: directions and cube faces as texkit/envmap/envmap.h (+Y up, faces +X,
// -X, +Y, -Y, +Z, -Z, (s, t) = (0, 0) top-left). Inputs are linear light with colour
// premultiplied by alpha; outputs are linear light (the same channels as the input).
// Every function is deterministic: the sample sets are low-discrepancy (Hammersley),
// never random, and the results are bit-identical for any Executor thread count.
#pragma once

#include <array>
#include <optional>
#include <string_view>
#include <vector>

#include "texkit/core/exec.h"
#include "texkit/core/export.h"
#include "texkit/core/image.h"
#include "texkit/core/result.h"
#include "texkit/envmap/envmap.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

// How mip level i of L levels maps to perceptual roughness r (alpha = r^2):
//   Linear:   r_i = i / (L - 1)   (L == 1: r_0 = 0)
//   Filament: cmgen's mapping, r_i = 1 - sqrt(1 - i / (L - 1)), the inverse of the
//             shader-side lod = (L - 1) * r (2 - r) (Filament's perceptualRoughnessToLod).
enum class RoughnessMap { Linear, Filament };
std::optional<RoughnessMap> parse_roughness_map(std::string_view name);  // linear|filament
std::string_view to_string(RoughnessMap m);
double level_roughness(RoughnessMap m, int level, int levels);

struct RadianceOptions {
    int face_size = 0;  // of level 0; 0: auto_env_size(input, Cube), at most 512
    int levels = 0;     // 0: down to faces of 4 (log2(face_size) - 1 levels, at least 1)
    RoughnessMap roughness_map = RoughnessMap::Linear;
    // Samples per output texel: 0 picks, per level, the fewest the error model says
    // meet target_error, the relative RMS error against the defining integral: the
    // smallest power of two (32 ... 4096) >= 192 (1 + 7 r^2) (0.005 /
    // target_error)^(1/0.85), from RMS ~ K^-0.85 measured against brute force
    // (tests/unit/test_prefilter.cpp), larger at high roughness. The default 0.005 gives
    // 256 samples at r = 0.2 and 2048 at r = 1; the 4096 cap bounds what a smaller target
    // can buy (about 0.2% at r = 1). A positive `samples` fixes K for every level
    // (benchmarks, tests).
    int samples = 0;
    double target_error = 0.005;
    // Filtered importance sampling (Krivanek & Colbert 2008): each sample reads the
    // source mip whose texel solid angle matches 1 / (K pdf). false: every sample reads
    // level 0 (plain importance sampling; for the comparison chart).
    bool filtered = true;
};

struct RadianceCube {
    std::vector<EnvImage> levels;   // levels[i]: six faces of max(1, face_size >> i)
    std::vector<double> roughness;  // r_i per level
    std::vector<int> samples;       // K per level (0 for level 0: the resampled source)
};

// The split-sum radiance chain: level 0 is the source resampled to face_size
// (convert_env, roughness 0); level i > 0 holds, at each texel-centre direction R,
//   integral L(l) D(h) max(0, R.l) dl / integral D(h) max(0, R.l) dl,
// h = normalize(R + l), D = GGX (Trowbridge-Reitz) with alpha = r_i^2, n = v = R.
// Estimated with K Hammersley samples of D(h)(n.h) (the same set, rotated into each
// texel's frame): sum L(l_k) (n.l_k) / sum (n.l_k), each L read trilinearly from a
// seam-padded box mip pyramid of level 0 (filtered importance sampling). A constant
// map gives that constant at every level (white furnace). Errors: InvalidArgument (bad
// sizes, invalid input), ResourceLimit. Cost: sum over levels of 6 n_i^2 K_i trilinear
// lookups, about 30 M for 6 x 256^2 with 7 levels.
Result<RadianceCube> prefilter_radiance(const EnvImage& input,
                                        const RadianceOptions& options,
                                        const Executor& exec);

struct IrradianceOptions {
    int face_size = 32;    // of the output cube
    int source_size = 64;  // the input is first resampled to a cube of this face size
};
// The diffuse irradiance cube storing E(n) / pi (what a white Lambertian surface
// reflects): at each texel-centre direction n,
//   sum_k L_k omega_k max(0, n.l_k) / sum_k omega_k max(0, n.l_k)
// over every texel k of the source cube (exact texel solid angles omega_k); the
// denominator is pi up to quadrature error, so a white environment gives exactly 1.
// Brute force: cost 6 face_size^2 x 6 source_size^2 multiply-adds per channel.
Result<EnvImage> prefilter_irradiance(const EnvImage& input,
                                      const IrradianceOptions& options,
                                      const Executor& exec);

// Order-2 real spherical harmonics, orthonormal over the sphere, in the order
// (l, m) = (0,0), (1,-1), (1,0), (1,1), (2,-2), (2,-1), (2,0), (2,1), (2,2):
//   0.282095, 0.488603 y, 0.488603 z, 0.488603 x, 1.092548 xy, 1.092548 yz,
//   0.315392 (3 z^2 - 1), 1.092548 xz, 0.546274 (x^2 - y^2)
// of the direction (x, y, z) in texkit's frame (+Y up).
std::array<double, 9> sh9_basis(Dir3 d);
// Ramamoorthi & Hanrahan (2001): irradiance E(n) = sum_lm A_l c_lm Y_lm(n) with
// A_0 = pi, A_1 = 2 pi / 3, A_2 = pi / 4 (divide by pi for what texkit's irradiance
// cube stores).
inline constexpr std::array<double, 3> kShIrradianceBand = {
    3.14159265358979323846, 2.09439510239319549231, 0.78539816339744830962};

struct Sh9 {
    int channels = 0;
    // coefficients[k][c]: basis function k (order above), channel c.
    std::vector<std::array<double, 4>> coefficients;  // 9 entries, channels <= 4 used
};
// Projection of L onto sh9_basis: c_k = integral L(w) Y_k(w) dw, a solid-angle-weighted
// sum over a cube resampling of the input (face `face_size`, exact texel solid angles).
// The first min(4, channels) channels. A function that is a combination of the nine
// basis functions comes back to within the quadrature error (~1e-4 at face 128).
Result<Sh9> project_sh9(const EnvImage& input, const Executor& exec, int face_size = 128);

// The DFG lookup table of the split-sum approximation (Karis 2013): for n.v and
// perceptual roughness r (alpha = r^2), with Fc = (1 - v.h)^5,
//   R = scale = integral (1 - Fc) f(l) (n.l) dl,   G = bias = integral Fc f(l) (n.l) dl
// where f is the specular GGX BRDF with F = 1, so that specular = F0 * R + G.
// Visibility: Schlick-GGX G1(x) = x / (x (1 - k) + k), k = alpha / 2 (Karis's IBL
// choice); with height_correlated, Filament's height-correlated Smith
// V = 0.5 / (n.l sqrt(n.v^2 (1 - a2) + a2) + n.v sqrt(n.l^2 (1 - a2) + a2)), a2 = alpha^2
// (for multiple-scattering energy compensation, R + G is the single-scattering albedo).
// Column x at n.v = (x + 0.5) / size, row y (0 = the first row of the image/file) at
// r = (y + 0.5) / size. Two channels (R, G). Cost: size^2 x samples GGX samples.
struct BrdfLutOptions {
    int size = 128;
    bool height_correlated = false;
    int samples = 16384;  // per texel: a sqrt(samples)^2 midpoint grid (prefilter.cpp)
};
Result<Image> brdf_lut(const BrdfLutOptions& options, const Executor& exec);

}  // namespace texkit
TEXKIT_PUBLIC_END
