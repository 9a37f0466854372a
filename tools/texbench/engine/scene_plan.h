// tools/texbench/engine/scene_plan.h: the least texture a scene needs (texbench plan): the
// finest mip level it ever reads, the anisotropy it meets, and the cheapest sampling method
// whose error meets a tolerance, with the figures behind each answer.
//
// Definitions, over the hit pixels of trace_scene (tools/texbench/engine/scene.h), with the
// footprint axes in level-0 texels a, b (sampler.h), major = max(|a|, |b|), minor =
// min(|a|, |b|):
// - D = log2(major) (trilinear's level; D <= 0 magnifies). Trilinear reads levels
//   floor(D) and floor(D) + 1, so level 0 is read exactly when some D < 1 (or D <= 0).
// - The anisotropic methods read finer levels: aniso at log2(major / P) with
//   P = min(ceil(major / minor), max_aniso), EWA at log2(max(minor, major / max_aniso));
//   auto per pixel at the level of the method it chooses.
// - If the finest level a method reads is k >= 1, every pixel reads the same data from
//   a texture shipped at max(1, W >> k) x max(1, H >> k) (its level 0 is level k of the
//   original, with the same box-filtered chain), so that is the recommended size.
// - Anisotropy R = major / minor (minor 0 counts as 1e6).
// - Method errors: each method renders the scene (render_scene) and is compared with
//   the reference: the analytic box-filtered checkerboard where it exists, else the
//   supersampled reference (reference_spp sub-rays per pixel). RMS over hit pixels
//   and the first min(3, channels) channels, in the texture's value units.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "engine/scene.h"
#include "texkit/core/exec.h"
#include "texkit/core/result.h"
#include "texkit/sample/sampler.h"

namespace texkit {

struct ScenePlanOptions {
    float tolerance = 0.01f;  // RMS error accepted, also auto's SampleOptions::tolerance
    float max_aniso = 16;     // aniso / EWA / auto
    int reference_spp = 256;  // supersampled reference (scenes without an analytic one)
    // Methods to render and compare; empty: every method except supersample (whose
    // cost grows with its sample count: it is the reference, not a candidate).
    std::vector<SampleMethod> methods;
    // When no method meets the tolerance and most of the error is in magnified pixels:
    // textures 2x, 4x ... up to max_upscale times larger (at most 8192 a side) are tried.
    int max_upscale = 8;
    // Called with the fraction done; returning false cancels (ErrorCode::Cancelled).
    std::function<bool(float)> progress;
};

struct MethodMeasurement {
    SampleMethod method;
    double rms_error = 0;  // rendered vs reference
    double max_error = 0;
    double model_rms_error = -1;  // the error model's prediction (-1: not modelled)
    double texels_per_pixel = 0;  // hit pixels only
    double ns_per_pixel = 0;      // wall time of render_scene / hit pixels
    int finest_level = 0;         // the finest mip level it reads (0 for level-0 methods)
    bool meets_tolerance = false;
};

// One larger texture (max_aniso 0), or a higher probe limit at the scene's size
// (max_aniso > 0), tried because the tolerance was missed.
struct SizeTrial {
    int width = 0, height = 0;
    float max_aniso = 0;
    std::vector<MethodMeasurement> methods;  // the mip-chain and level-0 methods
    MethodMeasurement best;                  // cheapest meeting it, else most accurate
    bool meets_tolerance = false;
};

struct ScenePlan {
    int texture_width = 0, texture_height = 0, mip_levels = 0;
    uint64_t hit_pixels = 0;
    std::string reference;  // "analytic" or "supersampled N spp"
    // Pixels per integer level of trilinear's D: [0] D < 1 (including magnified),
    // [l] D in [l, l + 1), the last bin everything coarser.
    std::vector<uint64_t> level_histogram;
    uint64_t magnified_pixels = 0;  // D <= 0
    double min_D = 0, max_D = 0;    // trilinear's continuous D over hit pixels
    int trilinear_finest_level = 0;
    int aniso_finest_level = 0;  // aniso/EWA at max_aniso
    // Anisotropy percentiles over hit pixels.
    double aniso_p50 = 1, aniso_p90 = 1, aniso_p99 = 1, aniso_p999 = 1, aniso_max = 1;
    int recommended_max_aniso = 1;  // power of two >= p99 (texgen ripmap --max-aniso)
    std::vector<MethodMeasurement> methods;
    bool tolerance_met = false;                                 // some method meets it
    SampleMethod recommended_method = SampleMethod::Trilinear;  // cheapest that meets it
                                                                // (else the most accurate)
    int recommended_width = 0, recommended_height = 0;  // for the recommended method
    // The answer always names a method and a size: the scene's texture shrunk to the
    // finest level the method reads (tolerance met at the scene's size), or the first
    // larger texture that meets it (upsized, verified by rendering: size_trials), or,
    // when nothing meets it, the most accurate method at the scene's size with the floor.
    // when the error is in minified pixels more anisotropic than max_aniso, aniso/auto
    // with 2x, 4x the probe limit (up to 64) at the scene's size (size_trials with
    // max_aniso > 0; the answer's limit in recommended_method_max_aniso).
    bool upsized = false;
    float recommended_method_max_aniso = 16;
    std::vector<SizeTrial> size_trials;
    double floor_rms_error = 0;        // the lowest rms error measured at any size
    double magnified_error_share = 0;  // the best method's squared error in D <= 0 pixels
    std::string verdict;               // the answer in one sentence
};

// Traces the scene, loads its texture, renders it with each method and measures.
// Errors: load_scene_texture's, trace_scene's, render_scene's, Cancelled, and
// InvalidArgument when no pixel hits the scene's object. Cost: one render per method
// plus the reference (reference_spp traced sub-rays per pixel when not analytic).
Result<ScenePlan> plan_scene(const Scene& scene, const ScenePlanOptions& options,
                             const Executor& exec);

}  // namespace texkit
