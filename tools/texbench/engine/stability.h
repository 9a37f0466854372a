// tools/texbench/engine/stability.h: sweeps of every sampling method into the regimes where
// sampling methods are known to fail (../shared REFERENCE.md section 2), the broadband test
// texture with exact box averages they are measured on, and the sweep that produced
// the error model of SampleMethod::Auto (texkit/sample/method_select.h).
//
// Conventions: footprints and positions in level-0 texels unless a name says uv; errors
// are RMS and max |sampled - truth| in the texture's value units; cost is texels read
// per sample (Sampler::sample's counter) and single-thread wall-clock ns per sample.
// Everything is deterministic (fixed seeds) except the ns figures.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "texkit/core/exec.h"
#include "texkit/core/image.h"
#include "texkit/core/result.h"

namespace texkit {

// A periodic, broadband 1-channel texture: f(x, y) = 0.5 + sum_k A cos(k . (x, y) + phi_k)
// over `components` waves whose wave vectors are integer multiples of 2 pi / size (so
// the texture tiles exactly with WrapMode::Repeat), |k| log-uniform between the period
// `size` and a 2.5-texel wavelength (equal energy per octave), random directions and
// phases from `seed`, A set so the standard deviation is 0.15 (range about [0, 1]).
// Its average over any parallelogram c + s a + t b, s, t in [-1/2, 1/2], is exact:
// cos(k . c + phi) sinc(k . a / 2) sinc(k . b / 2) per wave.
class BroadbandTexture {
public:
    explicit BroadbandTexture(int size, uint32_t seed = 1, int components = 160);

    int size() const { return m_size; }
    // f at texel coordinates (x, y) (texel (i, j) has its centre at (i + 0.5, j + 0.5)).
    double value(double x, double y) const;
    // The exact average of f over the parallelogram (c, a, b in texels; a or b may be 0).
    double box_average(double cx, double cy, double ax, double ay, double bx,
                       double by) const;
    // size x size x 1 image of f at the texel centres. Cost: size^2 * components cos().
    Image image(const Executor& exec) const;

private:
    struct Wave {
        double kx, ky, phase;
    };
    int m_size;
    double m_amp;
    std::vector<Wave> m_waves;
};

// The sweep behind method_select.cpp's tables: RMS error of trilinear, aniso with
// 1..R probes and EWA against BroadbandTexture's exact averages on footprints with minor
// axis 2^(i - 2) texels (i = 0..7) and anisotropy 2^j (j = 0..7), random position and
// orientation; bilinear and Catmull-Rom bicubic on isotropic magnified footprints of
// 2^(i - 4) texels (i = 0..4); EWA's and aniso's mean texels read.
struct ErrorModelOptions {
    int texture_size = 256;
    int samples_per_cell = 2000;
    uint32_t seed = 7;
};
struct ErrorModelTable {
    static constexpr int kMinor = 8, kRatio = 8, kMag = 5;
    float trilinear[kMinor][kRatio];
    // P = 2^(j - e) probes (excess blur 2^e: each probe is 2^e x the minor axis);
    // e > j is a single probe, i.e. trilinear.
    float aniso[kMinor][kRatio][kRatio];
    float ewa[kMinor][kRatio];  // eccentricity unbounded (max_aniso = 1e4)
    float ewa_texels[kMinor][kRatio];
    float bilinear[kMag];
    float bicubic[kMag];
};
Result<ErrorModelTable> measure_error_model(const ErrorModelOptions& options,
                                            const Executor& exec);
// The table as the C++ initialisers method_select.cpp holds.
std::string error_model_cpp(const ErrorModelTable& table);

// One method (or method variant, e.g. "bicubic/bspline") in one case of one regime.
struct StabilityRow {
    std::string regime;  // "angle", "anisotropy", "magnification", "derivatives",
                         // "size", "nan-texel", "hdr-spike", "sat-precision"
    std::string param;   // the case, e.g. "89.9 deg", "R=1e4", "16384^2", "NaN"
    std::string method;  // to_string(SampleMethod) or a variant name
    uint64_t samples = 0;
    uint64_t nonfinite = 0;  // outputs that were NaN or Inf
    double rms_error = -1;   // against the truth; -1 when the regime has none
    double max_error = -1;
    double min_value = 0, max_value = 0;  // over the finite outputs
    double variance_ratio = -1;           // var(output) / var(truth); -1 when undefined
    double texels_per_sample = 0;
    double ns_per_sample = 0;
    std::string breaks;  // one-line classification: "ok", "blurs: ...", "aliases: ...",
                         // "rings: min ...", "propagates NaN: ...", "refuses: ..."
    bool finite() const { return nonfinite == 0; }
};

struct StabilityOptions {
    // Test-suite size: smaller textures and sample counts, no 16384^2 cases.
    bool quick = false;
    // The "ok" threshold: an RMS error at most this much above the best method's in
    // the same case, or below it outright, counts as ok (value units).
    double ok_error = 0.02;
    float tolerance = 0.01f;  // SampleOptions::tolerance for auto
    float max_aniso = 16;
    // Called with the fraction done; returning false cancels (ErrorCode::Cancelled).
    std::function<bool(float)> progress;
};

struct StabilityReport {
    std::vector<StabilityRow> rows;
    bool quick = false;
    std::string notes;  // how the truth of each regime is defined (for the docs)
};

// Runs every regime for every method of all_sample_methods() (Auto included). Cost:
// about 3 s with quick, about a minute and ~3 GiB of memory for the full run
// (16384^2 one-channel float level 0, its mip chain and SAT; the 4 GiB rip-map is
// skipped there and says so). Timing runs on one thread; `exec` builds the pyramids.
Result<StabilityReport> run_stability(const StabilityOptions& options,
                                      const Executor& exec);

// The table as Markdown (one table per regime, the command line that made it first).
std::string stability_markdown(const StabilityReport& report, const std::string& command);

}  // namespace texkit
