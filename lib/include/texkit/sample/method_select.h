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
// The choice itself is precomputed: the constructor runs the model's search (below) once
// per cell of a small table over (log2 minor, log2 ratio) in quarter-octave steps
// (29 x 33 cells, minor 1/4 .. 32 texels, ratio 1 .. 256) plus 16 magnification cells
// (log2 major -4 .. 0), about 1 ms for a selector; choose() reads one cell, so a
// lookup costs a division, two float-bit shifts and a load (bench/bench_sampler.cpp,
// BM_AutoChoose; docs/sampling.md gives the measured figure). Within a cell the choice is
// that of the cell's midpoint (a quarter octave: the model's error moves by a few
// per cent there).
//
// Thread safety: a MethodSelector is immutable after construction (copies share the
// table); choose() is const and allocation-free.
#pragma once

#include <cstdint>
#include <memory>

#include "texkit/core/export.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

enum class SampleMethod;  // texkit/sample/sampler.h

// What Auto does for one footprint.
struct MethodChoice {
    SampleMethod method;  // Bilinear, Trilinear or Aniso
    int probes = 1;       // anisotropic probes when method is Aniso
    float error = 0;      // the model's expected RMS error for this footprint
    float texels = 0;     // the model's expected texels read
};

class MethodSelector {
public:
    // tolerance: the RMS error the caller accepts (value units, see above; >= 0).
    // max_aniso: the sampler's probe limit (>= 1).
    MethodSelector(float tolerance = 0.01f, float max_aniso = 16);

    // The selector for (tolerance, max_aniso), built on the first call with these exact
    // values and kept for the process (a small cache: at most 64 entries, the oldest
    // dropped first; a dropped selector lives on in the samplers that hold it).
    // Sampler::create takes its Auto table from here, so samplers of one tolerance share
    // one table and only Auto samplers pay for it. Thread-safe (one mutex around the
    // lookup; a miss builds the table, ~1 ms, under it).
    static std::shared_ptr<const MethodSelector> shared(float tolerance, float max_aniso);

    // The candidate minimising e^2 + lambda * texels, e its expected RMS error and
    // lambda = 0.0515 * tolerance^2 (a Lagrangian choice: texels go where they remove the
    // most squared error, so a scene's RMS error lands near the tolerance at the least
    // total cost; tolerance 0: the most accurate candidate; ties to the cheaper).
    // Candidates: major <= 1 (magnifying) bilinear only (bicubic loses to it on every
    // bundled scene: method_select.cpp); else trilinear and P = 2 .. min(ceil(R),
    // max_aniso) anisotropic probes. EWA is not a candidate (against box-filtered
    // references aniso dominates it on every bundled scene; docs/sampling.md). Non-finite
    // or negative axes count as 0 (an infinite major axis as huge: the coarsest level).
    // (The rule is search()'s, evaluated once per table cell; choose() reads the
    // footprint's cell.)
    MethodChoice choose(double major, double minor) const;
    // The rule above evaluated at this exact footprint (no table): what the table
    // holds at its cells' midpoints. Cost: ~0.1-0.3 us (the probe search).
    MethodChoice search(double major, double minor) const;

    float tolerance() const { return m_tol; }
    float max_aniso() const { return m_max_aniso; }

private:
    struct Table;
    float m_tol;
    float m_max_aniso;
    int m_max_probes;
    std::shared_ptr<const Table> m_table;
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
