// texkit/envmap/prefilter_reference.h: the radiance prefilter's defining integral by
// brute-force quadrature, the truth `prefilter_radiance` is measured against (the unit
// tests and `texbench prefilter`). Slow by design: about 30,000 lookups of L per call.
#pragma once

#include <functional>
#include <vector>

#include "texkit/core/export.h"
#include "texkit/envmap/envmap.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

// The environment as a function of direction: writes `channels` values of L(d) to out.
using EnvFunction = std::function<void(Dir3 d, double* out)>;

// At direction R (unit) and GGX alpha = r^2 (> 0), with n = v = R and h = normalize(R + l):
//   integral L(l) D(h) max(0, R.l) dl / integral D(h) max(0, R.l) dl,
// D the Trowbridge-Reitz distribution. Quadrature over the hemisphere about R: composite
// Gauss-Legendre (40 nodes per interval) in the polar angle theta of l, split at 2, 6
// and 20 alpha where D falls off (n.h = cos(theta/2)), times `azimuths` midpoint azimuths.
// Writes `channels` values to out. Converges to ~1e-6 relative on smooth maps; a map
// with detail finer than the lobe needs more azimuths. Cost: about 120 x azimuths
// evaluations of L.
void radiance_reference(const EnvFunction& L, int channels, Dir3 R, double alpha,
                        double* out, int azimuths = 256);

// Appends the n-point Gauss-Legendre nodes and weights of [a, b] to x and w (exact for
// polynomials of degree 2n - 1; nodes to 1e-15).
void gauss_legendre_rule(int n, double a, double b, std::vector<double>* x,
                         std::vector<double>* w);
// A composite rule over [0, hi]: 40 Gauss-Legendre nodes on each interval between the
// breakpoints (those at or past hi are dropped).
void composite_gauss_legendre_rule(std::vector<double> breaks, double hi,
                                   std::vector<double>* x, std::vector<double>* w);

}  // namespace texkit
TEXKIT_PUBLIC_END
