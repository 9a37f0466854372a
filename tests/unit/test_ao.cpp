// Height-field ambient occlusion: flat = 1, the tilted plane's closed form, agreement
// with the brute-force ray-cast reference on a small analytic field, tileability.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <random>

#include "texkit/normal/ambient_occlusion.h"

namespace {

using namespace texkit;

constexpr double kPi = 3.14159265358979323846;

Image make_height(int w, int h, const std::function<double(int, int)>& f) {
    Image img(w, h, 1);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) img.at(x, y, 0) = float(f(x, y));
    return img;
}

AmbientOcclusionOptions ao_opts(int dirs, float radius, WrapMode wrap = WrapMode::Repeat) {
    AmbientOcclusionOptions o;
    o.directions = dirs;
    o.radius = radius;
    o.wrap = wrap;
    return o;
}

TEST(AmbientOcclusion, FlatFieldIsOne) {
    Executor exec(2);
    for (WrapMode w : {WrapMode::Clamp, WrapMode::Repeat, WrapMode::Mirror})
        for (int dirs : {1, 7, 16}) {
            Image h = make_height(9, 5, [](int, int) { return 0.8; });
            auto ao = ambient_occlusion(h.cview(), ao_opts(dirs, 6.f, w), exec);
            ASSERT_TRUE(ao.ok());
            for (size_t i = 0; i < ao->size(); ++i) EXPECT_NEAR(ao->data()[i], 1.f, 1e-6f);
            auto ref = ambient_occlusion_reference(h.cview(), ao_opts(dirs, 6.f, w), 8, 8,
                                                   0.5, exec);
            ASSERT_TRUE(ref.ok());
            for (size_t i = 0; i < ref->size(); ++i) EXPECT_EQ(ref->data()[i], 1.f);
        }
    Image one = make_height(1, 1, [](int, int) { return 3.0; });
    auto ao = ambient_occlusion(one.cview(), ao_opts(16, 4.f, WrapMode::Clamp), exec);
    ASSERT_TRUE(ao.ok());
    EXPECT_EQ(ao->at(0, 0, 0), 1.f);
}

TEST(AmbientOcclusion, TiltedPlaneMatchesClosedForm) {
    // An infinite plane of slope s occludes the uphill half: horizon(phi) =
    // atan(s cos phi) for cos phi > 0, so AO = 1/2 + 1 / (2 sqrt(1 + s^2)).
    // Bilinear sampling is exact on a plane; stay radius + 1 texels away from the
    // clamped border.
    const double s = 0.75;  // along the direction (0.6, 0.8)
    Image h = make_height(48, 48, [&](int x, int y) { return s * (0.6 * x + 0.8 * y); });
    Executor exec(2);
    AmbientOcclusionOptions o = ao_opts(32, 6.f, WrapMode::Clamp);
    auto ao = ambient_occlusion(h.cview(), o, exec);
    ASSERT_TRUE(ao.ok());
    const double expected = 0.5 + 0.5 / std::sqrt(1 + s * s);
    for (int y = 8; y < 40; ++y)
        for (int x = 8; x < 40; ++x)
            EXPECT_NEAR(ao->at(x, y, 0), expected, 2e-3) << x << "," << y;
    // The same plane twice as steep through the height scale.
    o.height_scale = 2.0;
    auto ao2 = ambient_occlusion(h.cview(), o, exec);
    ASSERT_TRUE(ao2.ok());
    EXPECT_NEAR(ao2->at(24, 24, 0), 0.5 + 0.5 / std::sqrt(1 + 4 * s * s), 2e-3);
}

// h = a sin(kx) sin(ky), wavelength 16, a = 3 texels (steepest slope 1.18), 32x32
// periodic. Figures in docs/normalmap.md ("Ambient occlusion accuracy").
TEST(AmbientOcclusion, AgreesWithRayCastReference) {
    const int n = 32;
    const double k = 2 * kPi / 16, a = 3.0;
    Image h = make_height(
        n, n, [&](int x, int y) { return a * std::sin(k * x) * std::sin(k * y); });
    Executor exec(2);
    AmbientOcclusionOptions o = ao_opts(16, 8.f);
    auto ref = ambient_occlusion_reference(h.cview(), o, 128, 64, 0.1, exec);
    ASSERT_TRUE(ref.ok());
    double min_ref = 1;
    for (size_t i = 0; i < ref->size(); ++i)
        min_ref = std::min(min_ref, double(ref->data()[i]));
    EXPECT_LT(min_ref, 0.8);  // the field really occludes: the comparison means something
    struct Row {
        int dirs, steps;
        double max_err, mean_err;  // bounds (measured figures in the docs, plus margin)
    };
    // steps 0 = 2 per texel of radius = 16 here.
    for (const Row& r :
         {Row{4, 0, 0.08, 0.025}, Row{8, 0, 0.015, 0.006}, Row{16, 0, 0.015, 0.006},
          Row{16, 8, 0.03, 0.011}, Row{16, 32, 0.007, 0.003}}) {
        o.directions = r.dirs;
        o.steps = r.steps;
        auto ao = ambient_occlusion(h.cview(), o, exec);
        ASSERT_TRUE(ao.ok());
        double max_err = 0, mean_err = 0;
        for (size_t i = 0; i < ao->size(); ++i) {
            const double e = std::abs(double(ao->data()[i]) - ref->data()[i]);
            max_err = std::max(max_err, e);
            mean_err += e;
            EXPECT_GE(ao->data()[i], 0.f);
            EXPECT_LE(ao->data()[i], 1.f);
        }
        mean_err /= double(ao->size());
        std::printf(
            "AO directions %2d steps %2d vs reference: max %.4f mean %.4f (min ref %.3f)\n",
            r.dirs, r.steps, max_err, mean_err, min_ref);
        EXPECT_LT(max_err, r.max_err);
        EXPECT_LT(mean_err, r.mean_err);
    }
}

TEST(AmbientOcclusion, PitIsDarkerThanRim) {
    Image h = make_height(21, 21, [](int x, int y) {
        const double r2 = (x - 10) * (x - 10) + (y - 10) * (y - 10);
        return -4.0 * std::exp(-r2 / 8.0);
    });
    Executor exec(1);
    auto ao = ambient_occlusion(h.cview(), ao_opts(16, 8.f, WrapMode::Clamp), exec);
    ASSERT_TRUE(ao.ok());
    EXPECT_LT(ao->at(10, 10, 0), 0.6f);
    EXPECT_GT(ao->at(0, 0, 0), 0.99f);
    EXPECT_LT(ao->at(10, 10, 0), ao->at(10, 13, 0));
}

TEST(AmbientOcclusion, TileableAndThreadIndependent) {
    const int w = 23, hgt = 17, sx = 9, sy = 4;
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0.f, 3.f);
    Image h(w, hgt, 1), hs(w, hgt, 1);
    for (size_t i = 0; i < h.size(); ++i) h.data()[i] = u(rng);
    for (int y = 0; y < hgt; ++y)
        for (int x = 0; x < w; ++x) hs.at((x + sx) % w, (y + sy) % hgt, 0) = h.at(x, y, 0);
    Executor one(1), two(2);
    auto a = ambient_occlusion(h.cview(), ao_opts(8, 5.f), one);
    auto b = ambient_occlusion(hs.cview(), ao_opts(8, 5.f), two);
    auto a2 = ambient_occlusion(h.cview(), ao_opts(8, 5.f), two);
    ASSERT_TRUE(a.ok() && b.ok() && a2.ok());
    EXPECT_EQ(0, std::memcmp(a->data(), a2->data(), a->size() * sizeof(float)));
    for (int y = 0; y < hgt; ++y)
        for (int x = 0; x < w; ++x)
            ASSERT_EQ(a->at(x, y, 0), b->at((x + sx) % w, (y + sy) % hgt, 0))
                << x << "," << y;
}

TEST(AmbientOcclusion, BadOptionsAreErrors) {
    Executor exec(1);
    Image h(4, 4, 1);
    EXPECT_FALSE(ambient_occlusion(h.cview(), ao_opts(0, 4.f), exec).ok());
    EXPECT_FALSE(ambient_occlusion(h.cview(), ao_opts(8, 0.f), exec).ok());
    EXPECT_FALSE(ambient_occlusion(h.cview(), ao_opts(8, std::nanf("")), exec).ok());
    EXPECT_FALSE(ambient_occlusion(h.cview(), ao_opts(8, 4.f, WrapMode::Black), exec).ok());
    AmbientOcclusionOptions o = ao_opts(8, 4.f);
    o.height_scale = -1;
    EXPECT_FALSE(ambient_occlusion(h.cview(), o, exec).ok());
    EXPECT_FALSE(ambient_occlusion(ConstImageView(), ao_opts(8, 4.f), exec).ok());
}

}  // namespace
