// radiance_reference (texkit/envmap/prefilter_reference.h): composite Gauss-Legendre
// quadrature of the GGX radiance integral. Gauss-Legendre nodes are computed here by
// Newton's method on the Legendre polynomial (a dozen lines; no Debian library is
// needed for it).
#include "texkit/envmap/prefilter_reference.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace texkit {
namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

// Newton on P_n from the usual cosine guess; converges to 1e-15 in a few steps.
void gauss_legendre_rule(int n, double a, double b, std::vector<double>* x,
                         std::vector<double>* w) {
    for (int i = 0; i < n; ++i) {
        double z = std::cos(kPi * (i + 0.75) / (n + 0.5)), dp = 0;
        for (int it = 0; it < 100; ++it) {
            double p0 = 1, p1 = z;
            for (int k = 2; k <= n; ++k) {
                const double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
                p0 = p1;
                p1 = p2;
            }
            dp = n * (z * p1 - p0) / (z * z - 1);
            const double dz = p1 / dp;
            z -= dz;
            if (std::fabs(dz) < 1e-15) break;
        }
        x->push_back(a + (b - a) * (z + 1) / 2);
        w->push_back((b - a) / ((1 - z * z) * dp * dp));
    }
}

void composite_gauss_legendre_rule(std::vector<double> breaks, double hi,
                                   std::vector<double>* x, std::vector<double>* w) {
    double lo = 0;
    breaks.push_back(hi);
    for (double b : breaks) {
        b = std::min(b, hi);
        if (b <= lo) continue;
        gauss_legendre_rule(40, lo, b, x, w);
        lo = b;
    }
}

namespace {

double ggx_d(double noh, double alpha) {
    const double a2 = alpha * alpha, f = noh * noh * (a2 - 1) + 1;
    return a2 / (kPi * f * f);
}

}  // namespace

void radiance_reference(const EnvFunction& L, int channels, Dir3 R, double alpha,
                        double* out, int azimuths) {
    const Dir3 up = std::fabs(R.y) < 0.9 ? Dir3{0, 1, 0} : Dir3{1, 0, 0};
    const Dir3 t = normalize(
        Dir3{up.y * R.z - up.z * R.y, up.z * R.x - up.x * R.z, up.x * R.y - up.y * R.x});
    const Dir3 b = {R.y * t.z - R.z * t.y, R.z * t.x - R.x * t.z, R.x * t.y - R.y * t.x};
    std::vector<double> th, tw;
    composite_gauss_legendre_rule({2 * alpha, 6 * alpha, 20 * alpha}, kPi / 2, &th, &tw);
    std::vector<double> num(size_t(channels), 0.0);
    std::vector<double> value(size_t(channels), 0.0);
    double den = 0;
    for (size_t i = 0; i < th.size(); ++i) {
        const double st = std::sin(th[i]), ct = std::cos(th[i]);
        // dl = sin(theta) dtheta dphi; the integrand's D(h) (R.l).
        const double w = tw[i] * ggx_d(std::cos(th[i] / 2), alpha) * ct * st;
        for (int j = 0; j < azimuths; ++j) {
            const double phi = 2 * kPi * (j + 0.5) / azimuths;
            const double cp = std::cos(phi) * st, sp = std::sin(phi) * st;
            const Dir3 l = {cp * t.x + sp * b.x + ct * R.x, cp * t.y + sp * b.y + ct * R.y,
                            cp * t.z + sp * b.z + ct * R.z};
            L(l, value.data());
            for (int c = 0; c < channels; ++c) num[size_t(c)] += w * value[size_t(c)];
            den += w;
        }
    }
    for (int c = 0; c < channels; ++c) out[c] = num[size_t(c)] / den;
}

}  // namespace texkit
