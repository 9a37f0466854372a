// texkit/sample/method_select.h: the measured error/cost model of the sampling methods and
// the per-footprint choice behind SampleMethod::Auto ("no more model than the footprint
// needs").
//
// A footprint is described by its two axes in level-0 texels, as the sampler computes
// them: a = (du/dx W, dv/dx H), b = (du/dy W, dv/dy H), major = max(|a|, |b|),
// minor = min(|a|, |b|), anisotropy ratio R = major / minor.
//
// The model: for each candidate method, the expected RMS error of one sample against
// the exact box average over the footprint parallelogram, as a function of
// (log2 minor, log2 R) (or of log2 major when magnifying), tabulated in
// method_select.cpp from a sweep on a broadband texture (a sum of sinusoids with equal
// energy per octave from a 2.5-texel wavelength up to the texture size, standard
// deviation 0.15 around 0.5, whose box averages are known in closed form; see
// tools/texbench/engine/stability.h, measure_error_model). Errors are therefore in the
// value units of a full-contrast texture spanning about [0, 1]; a low-contrast texture has
// proportionally smaller errors, so the choice is conservative for it.
//
// Cost is texels read (the counter Sampler::sample returns): bilinear 4, bicubic 16,
// trilinear 8, P anisotropic probes 8 P, EWA the measured mean of its ellipse loop.
//
// Thread safety: a MethodSelector is immutable after construction; choose() is const,
// allocation-free and costs a few table look-ups: two log2 calls and ~30 flops when
// trilinear suffices, up to ~10 look-ups of 8 values each when it searches for the
// probe count.
#pragma once

#include <cstdint>

#include "texkit/core/export.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

enum class SampleMethod;  // texkit/sample/sampler.h

// What Auto does for one footprint.
struct MethodChoice {
    SampleMethod method;  // Bilinear, Bicubic, Trilinear, Aniso or Ewa
    int probes = 1;       // anisotropic probes when method is Aniso
    float error = 0;      // the model's expected RMS error for this footprint
    float texels = 0;     // the model's expected texels read
};

class MethodSelector {
public:
    // tolerance: the RMS error the caller accepts (value units, see above; >= 0).
    // max_aniso: the probe limit and EWA eccentricity bound of the sampler (>= 1).
    MethodSelector(float tolerance = 0.01f, float max_aniso = 16);

    // The cheapest candidate whose expected error meets the tolerance; if none does,
    // the one with the lowest expected error (ties to the cheaper). Rules, in order:
    // major <= 1 (magnifying): bilinear, or bicubic (Catmull-Rom in the model) when
    // bilinear misses the tolerance and bicubic's error is lower; trilinear when it
    // meets the tolerance; else P anisotropic probes with the smallest P that meets it,
    // or EWA when that is cheaper or only EWA meets it. Non-finite or negative axes
    // count as 0 (an infinite major axis as huge: the coarsest level).
    MethodChoice choose(double major, double minor) const;

    float tolerance() const { return m_tol; }
    float max_aniso() const { return m_max_aniso; }

private:
    float m_tol;
    float m_max_aniso;
    int m_max_probes;
};

// The model's expected RMS error of `method` on a footprint (texels), with P probes
// for Aniso (0: the method's own P = min(ceil(R), max_aniso)). Methods outside the
// model (nearest, point, supersample, ripmap, sat, mip-nearest, and auto: ask a
// MethodSelector) return -1. Used by the
// tests, by texbench plan and by the stability report.
double model_error(SampleMethod method, double major, double minor, int probes = 0,
                   float max_aniso = 16);
// The model's expected texels read for the same arguments (-1 outside the model).
double model_texels(SampleMethod method, double major, double minor, int probes = 0,
                    float max_aniso = 16);

}  // namespace texkit
TEXKIT_PUBLIC_END
