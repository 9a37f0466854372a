// Prefiltered lighting against truth: white furnace, roughness 0 = the source, the
// closed-form irradiance of a linear map, brute-force GGX integration, SH round trips
// and the DFG table against direct quadrature (texkit/envmap/prefilter.h).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <random>

#include "texkit/envmap/prefilter.h"
#include "texkit/envmap/prefilter_reference.h"

using namespace texkit;

namespace {
constexpr double kPi = 3.14159265358979323846;
using Fn = std::function<double(Dir3)>;

double dot3(Dir3 a, Dir3 b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

// A lat-long map of w x w/2 with f at texel centres in every channel c scaled by (1+c).
EnvImage latlong_of(int w, const Fn& f, int channels = 1) {
    EnvImage e;
    e.projection = EnvProjection::LatLong;
    Image img(w, w / 2, channels);
    for (int y = 0; y < w / 2; ++y)
        for (int x = 0; x < w; ++x) {
            const double v = f(latlong_direction((x + 0.5) / w, (y + 0.5) / (w / 2)));
            for (int c = 0; c < channels; ++c) img.at(x, y, c) = float(v * (1 + c));
        }
    e.planes.push_back(std::move(img));
    return e;
}

double ggx_d(double noh, double alpha) {
    const double a2 = alpha * alpha, f = noh * noh * (a2 - 1) + 1;
    return a2 / (kPi * f * f);
}

// The defining integral by the library's brute-force quadrature
// (texkit/envmap/prefilter_reference.h), independent of the importance sampling tested.
double brute_radiance(const Fn& f, Dir3 R, double alpha) {
    double out = 0;
    radiance_reference([&](Dir3 l, double* v) { *v = f(l); }, 1, R, alpha, &out);
    return out;
}

// A smooth map with a bright lobe about 13 degrees wide.
double test_sky(Dir3 d) {
    const Dir3 c = normalize({0.3, 0.5, 0.8});
    return 0.6 + 0.3 * d.x + 0.2 * d.y + 1.5 * std::exp((dot3(d, c) - 1) / 0.05);
}

}  // namespace

TEST(Prefilter, RoughnessMaps) {
    EXPECT_EQ(level_roughness(RoughnessMap::Linear, 0, 5), 0.0);
    EXPECT_DOUBLE_EQ(level_roughness(RoughnessMap::Linear, 2, 5), 0.5);
    EXPECT_DOUBLE_EQ(level_roughness(RoughnessMap::Linear, 4, 5), 1.0);
    // Filament: the shader's lod = (L - 1) r (2 - r) recovers the level.
    for (int i = 0; i < 7; ++i) {
        const double r = level_roughness(RoughnessMap::Filament, i, 7);
        EXPECT_NEAR(6 * r * (2 - r), i, 1e-12);
    }
    EXPECT_EQ(parse_roughness_map("filament"), RoughnessMap::Filament);
    EXPECT_FALSE(parse_roughness_map("cmft"));
}

TEST(Prefilter, WhiteFurnaceRadiance) {
    const EnvImage white = latlong_of(
        128, [](Dir3) { return 1.0; }, 3);
    RadianceOptions o;
    o.face_size = 32;
    o.levels = 6;
    Executor exec(2);
    auto r = prefilter_radiance(white, o, exec);
    ASSERT_TRUE(r) << r.error().message;
    ASSERT_EQ(r->levels.size(), 6u);
    for (size_t l = 0; l < r->levels.size(); ++l) {
        EXPECT_EQ(r->levels[l].planes[0].width(), std::max(1, 32 >> l));
        for (const Image& p : r->levels[l].planes)
            for (int y = 0; y < p.height(); ++y)
                for (int x = 0; x < p.width(); ++x)
                    for (int c = 0; c < 3; ++c)
                        ASSERT_NEAR(p.at(x, y, c), 1.0 + c, 2e-6 * (1 + c))
                            << "level " << l;
    }
}

TEST(Prefilter, WhiteFurnaceIrradiance) {
    const EnvImage white = latlong_of(128, [](Dir3) { return 1.0; });
    auto irr = prefilter_irradiance(white, {16, 32}, Executor(2));
    ASSERT_TRUE(irr) << irr.error().message;
    for (const Image& p : irr->planes)
        for (int y = 0; y < 16; ++y)
            for (int x = 0; x < 16; ++x) ASSERT_NEAR(p.at(x, y, 0), 1.0, 1e-6);
}

TEST(Prefilter, RoughnessZeroIsTheSource) {
    const EnvImage sky = latlong_of(256, test_sky, 2);
    RadianceOptions o;
    o.face_size = 48;
    o.levels = 3;
    Executor exec(2);
    auto r = prefilter_radiance(sky, o, exec);
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(r->roughness[0], 0.0);
    auto src = convert_env(sky, EnvProjection::Cube, 48, {}, exec);
    ASSERT_TRUE(src);
    for (int f = 0; f < 6; ++f)
        for (int y = 0; y < 48; ++y)
            for (int x = 0; x < 48; ++x) {
                for (int c = 0; c < 2; ++c)
                    ASSERT_EQ(r->levels[0].planes[f].at(x, y, c),
                              src->planes[f].at(x, y, c));
                // ... which is the function itself up to the texel average.
                const Dir3 d = cube_direction(f, (x + 0.5) / 48, (y + 0.5) / 48);
                ASSERT_NEAR(r->levels[0].planes[f].at(x, y, 0), test_sky(d), 2e-2);
            }
}

// E/pi of L = a + b (w.d) is a + (2/3) b (n.d).
TEST(Prefilter, IrradianceOfALinearMapIsExact) {
    const Dir3 d = normalize({0.4, -0.7, 0.2});
    const double a = 0.8, b = 0.6;
    const EnvImage lin = latlong_of(256, [&](Dir3 w) { return a + b * dot3(w, d); });
    auto irr = prefilter_irradiance(lin, {}, Executor(2));
    ASSERT_TRUE(irr) << irr.error().message;
    double worst = 0;
    const int n = irr->planes[0].width();
    for (int f = 0; f < 6; ++f)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const Dir3 nd = cube_direction(f, (x + 0.5) / n, (y + 0.5) / n);
                const double want = a + (2.0 / 3.0) * b * dot3(nd, d);
                worst = std::max(worst, std::fabs(irr->planes[f].at(x, y, 0) - want));
            }
    EXPECT_LT(worst, 5e-4);
}

// The RMS relative error of every level > 0 against brute-force quadrature of the
// defining integral at 200 texel centres (a fixed seed).
std::vector<double> level_errors_against_brute_force(const RadianceCube& r) {
    std::mt19937 rng(7);
    std::vector<double> out;
    for (size_t l = 1; l < r.levels.size(); ++l) {
        const int n = r.levels[l].planes[0].width();
        const double alpha = r.roughness[l] * r.roughness[l];
        double se = 0;
        const int count = 200;
        for (int k = 0; k < count; ++k) {
            const int f = int(rng() % 6), x = int(rng() % unsigned(n)),
                      y = int(rng() % unsigned(n));
            const Dir3 R = cube_direction(f, (x + 0.5) / n, (y + 0.5) / n);
            const double want = brute_radiance(test_sky, R, alpha);
            const double e = (r.levels[l].planes[f].at(x, y, 0) - want) / want;
            se += e * e;
        }
        out.push_back(std::sqrt(se / count));
    }
    return out;
}

// Each level against brute force: RMS relative error below 1% at the default target
// (0.5%), and within its target of 1% when asked for it, with fewer samples.
TEST(Prefilter, RadianceMatchesBruteForceAtItsTargetError) {
    const EnvImage sky = latlong_of(512, test_sky);
    for (double target : {0.005, 0.01}) {
        RadianceOptions o;
        o.face_size = 64;
        o.levels = 6;
        o.target_error = target;
        auto r = prefilter_radiance(sky, o, Executor(2));
        ASSERT_TRUE(r) << r.error().message;
        const auto errors = level_errors_against_brute_force(r.value());
        for (size_t l = 0; l < errors.size(); ++l) {
            EXPECT_LT(errors[l], std::max(0.01, target))
                << "target " << target << " level " << l + 1 << " roughness "
                << r->roughness[l + 1] << " samples " << r->samples[l + 1];
            std::printf("target %.3f level %zu r %.3f K %d: RMS relative error %.2e\n",
                        target, l + 1, r->roughness[l + 1], r->samples[l + 1], errors[l]);
        }
        if (target > 0.005) {  // the looser target takes at most half the samples
            for (size_t l = 1; l < r->samples.size(); ++l) {
                const double r2 = r->roughness[l] * r->roughness[l];
                EXPECT_LE(r->samples[l], std::max(32, int(192 * (1 + 7 * r2)))) << l;
            }
        }
    }
    RadianceOptions bad;
    bad.target_error = 0;
    EXPECT_EQ(prefilter_radiance(sky, bad, Executor(1)).error().code,
              ErrorCode::InvalidArgument);
}

TEST(Prefilter, RadianceIsIndependentOfThreadCount) {
    const EnvImage sky = latlong_of(128, test_sky, 3);
    RadianceOptions o;
    o.face_size = 16;
    auto a = prefilter_radiance(sky, o, Executor(1));
    auto b = prefilter_radiance(sky, o, Executor(2));
    ASSERT_TRUE(a && b);
    ASSERT_EQ(a->levels.size(), b->levels.size());
    for (size_t l = 0; l < a->levels.size(); ++l)
        for (int f = 0; f < 6; ++f)
            ASSERT_EQ(0, std::memcmp(a->levels[l].planes[f].cview().data,
                                     b->levels[l].planes[f].cview().data,
                                     a->levels[l].planes[f].size() * sizeof(float)));
}

TEST(Prefilter, LevelsAreChecked) {
    const EnvImage sky = latlong_of(64, test_sky);
    RadianceOptions o;
    o.face_size = 8;
    o.levels = 5;  // 8, 4, 2, 1: at most 4
    auto r = prefilter_radiance(sky, o, Executor(1));
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, ErrorCode::InvalidArgument);
    o.levels = 0;  // default: down to faces of 4
    auto d = prefilter_radiance(sky, o, Executor(1));
    ASSERT_TRUE(d);
    EXPECT_EQ(d->levels.size(), 2u);
}

TEST(Prefilter, Sh9RoundTrip) {
    const double c[9] = {1.2, -0.4, 0.3, 0.5, 0.2, -0.15, 0.1, 0.25, -0.3};
    const EnvImage e = latlong_of(512, [&](Dir3 d) {
        const auto y = sh9_basis(d);
        double v = 0;
        for (int i = 0; i < 9; ++i) v += c[i] * y[size_t(i)];
        return v;
    });
    auto sh = project_sh9(e, Executor(2));
    ASSERT_TRUE(sh) << sh.error().message;
    EXPECT_EQ(sh->channels, 1);
    for (int i = 0; i < 9; ++i)
        EXPECT_NEAR(sh->coefficients[size_t(i)][0], c[i], 1e-3) << i;
    // A white environment: c_00 = 4 pi Y_00 = 2 sqrt(pi), the rest 0; E = pi.
    auto w = project_sh9(latlong_of(128, [](Dir3) { return 1.0; }), Executor(1));
    ASSERT_TRUE(w);
    EXPECT_NEAR(w->coefficients[0][0], 2 * std::sqrt(kPi), 1e-5);
    EXPECT_NEAR(kShIrradianceBand[0] * w->coefficients[0][0] * sh9_basis({0, 1, 0})[0], kPi,
                1e-5);
    for (int i = 1; i < 9; ++i) EXPECT_NEAR(w->coefficients[size_t(i)][0], 0.0, 1e-6);
}

// SH irradiance (Ramamoorthi-Hanrahan factors) agrees with the brute-force irradiance
// cube on a map that is itself band-limited to l <= 2.
TEST(Prefilter, Sh9IrradianceMatchesTheCube) {
    const Fn f = [](Dir3 d) { return 1.0 + 0.5 * d.x - 0.3 * d.y * d.z + 0.2 * d.y * d.y; };
    const EnvImage e = latlong_of(256, f);
    Executor exec(2);
    auto sh = project_sh9(e, exec);
    auto irr = prefilter_irradiance(e, {16, 64}, exec);
    ASSERT_TRUE(sh && irr);
    for (int face = 0; face < 6; ++face)
        for (int y = 0; y < 16; y += 3)
            for (int x = 0; x < 16; x += 3) {
                const Dir3 n = cube_direction(face, (x + 0.5) / 16, (y + 0.5) / 16);
                const auto yb = sh9_basis(n);
                double e_sh = 0;
                for (int i = 0; i < 9; ++i) {
                    const int band = i == 0 ? 0 : i < 4 ? 1 : 2;
                    e_sh += kShIrradianceBand[size_t(band)] *
                            sh->coefficients[size_t(i)][0] * yb[size_t(i)];
                }
                EXPECT_NEAR(irr->planes[face].at(x, y, 0), e_sh / kPi, 1e-3);
            }
}

namespace {
// The DFG integrals by quadrature over the half vector h: composite Gauss-Legendre in
// theta_h (split at multiples of alpha) and Gauss-Legendre in phi_h over the arc where
// v.h > 0 and n.l > 0 (cos phi_h > c_min): integral over l of f (n.l) = integral over h
// of f (n.l) 4 (v.h) dh, dh = sin theta_h dtheta_h dphi_h.
void brute_dfg(double nov, double r, bool correlated, double* scale, double* bias) {
    const double alpha = r * r;
    const double sv = std::sqrt(1 - nov * nov), cv = nov;
    const Dir3 v = {sv, 0, cv};
    std::vector<double> th, tw;
    composite_gauss_legendre_rule({alpha, 4 * alpha, 16 * alpha}, kPi / 2, &th, &tw);
    double a = 0, b = 0;
    for (size_t i = 0; i < th.size(); ++i) {
        const double st = std::sin(th[i]), ct = std::cos(th[i]);
        const double cmin =
            std::max(cv * (1 - 2 * ct * ct) / (2 * sv * st * ct), -cv * ct / (sv * st));
        if (cmin >= 1) continue;
        std::vector<double> ph, pw;
        gauss_legendre_rule(48, 0, std::acos(std::max(-1.0, cmin)), &ph, &pw);
        for (size_t j = 0; j < ph.size(); ++j) {
            const Dir3 h = {st * std::cos(ph[j]), st * std::sin(ph[j]), ct};
            const double voh = dot3(v, h);
            const double nol = 2 * voh * ct - cv;
            if (voh <= 0 || nol <= 0) continue;
            double vis;
            if (correlated) {
                const double a2 = alpha * alpha;
                vis = 0.5 / (nol * std::sqrt(nov * nov * (1 - a2) + a2) +
                             nov * std::sqrt(nol * nol * (1 - a2) + a2));
            } else {
                const double k = alpha / 2;
                vis = (nov / (nov * (1 - k) + k)) * (nol / (nol * (1 - k) + k)) /
                      (4 * nol * nov);
            }
            // Both halves of the symmetric arc: factor 2.
            const double g =
                ggx_d(ct, alpha) * vis * nol * 4 * voh * st * tw[i] * pw[j] * 2;
            const double fc = std::pow(1 - voh, 5);
            a += (1 - fc) * g;
            b += fc * g;
        }
    }
    *scale = a;
    *bias = b;
}
}  // namespace

TEST(Prefilter, BrdfLutMatchesQuadrature) {
    for (bool correlated : {false, true}) {
        BrdfLutOptions o;
        o.size = 16;
        o.height_correlated = correlated;
        auto lut = brdf_lut(o, Executor(2));
        ASSERT_TRUE(lut) << lut.error().message;
        ASSERT_EQ(lut->channels(), 2);
        double worst = 0;
        for (int y = 0; y < 16; ++y)
            for (int x = 0; x < 16; ++x) {
                double s, b;
                brute_dfg((x + 0.5) / 16, (y + 0.5) / 16, correlated, &s, &b);
                worst = std::max({worst, std::fabs(lut->at(x, y, 0) - s),
                                  std::fabs(lut->at(x, y, 1) - b)});
            }
        EXPECT_LT(worst, 2e-3) << (correlated ? "height-correlated" : "Schlick-GGX");
        std::printf("DFG (%s): max error %.2e\n", correlated ? "correlated" : "schlick",
                    worst);
    }
}

TEST(Prefilter, BrdfLutRejectsBadSizes) {
    BrdfLutOptions o;
    o.size = 0;
    auto lut = brdf_lut(o, Executor(1));
    ASSERT_FALSE(lut);
    EXPECT_EQ(lut.error().code, ErrorCode::InvalidArgument);
}
