// Height -> normal maps: analytic truths (flat, planes, the sine field's documented
// errors), conventions, tileability, encodings and quantisation, channel selection.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <random>

#include "texkit/mip/mipmap.h"
#include "texkit/normal/normalmap.h"

namespace {

using namespace texkit;

constexpr double kPi = 3.14159265358979323846;

Image make_height(int w, int h, const std::function<double(int, int)>& f) {
    Image img(w, h, 1);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) img.at(x, y, 0) = float(f(x, y));
    return img;
}

NormalMapOptions opts(NormalKernel k, WrapMode wrap = WrapMode::Repeat,
                      NormalConvention c = NormalConvention::OpenGL, double scale = 1.0) {
    NormalMapOptions o;
    o.kernel = k;
    o.wrap = wrap;
    o.convention = c;
    o.height_scale = scale;
    return o;
}

struct ErrorStats {
    double max_deg = 0, mean_deg = 0;
};

// h = a sin(kx) sin(ky) on texel indices, a = amplitude_slope / k (so the steepest
// slope is amplitude_slope), a whole number of periods so that Repeat is exact.
ErrorStats sine_error(NormalKernel kernel, int wavelength, double max_slope = 1.0) {
    const int n = wavelength * 4;
    const double k = 2 * kPi / wavelength, a = max_slope / k;
    Image h = make_height(
        n, n, [&](int x, int y) { return a * std::sin(k * x) * std::sin(k * y); });
    Executor exec(1);
    auto nm = height_to_normals(h.cview(), opts(kernel), exec);
    EXPECT_TRUE(nm.ok());
    ErrorStats s;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const double gx = a * k * std::cos(k * x) * std::sin(k * y);
            const double gy = a * k * std::sin(k * x) * std::cos(k * y);
            const float truth[3] = {float(-gx), float(gy), 1.f};  // OpenGL
            const double e = angle_between_deg(nm->cview().pixel(x, y), truth);
            s.max_deg = std::max(s.max_deg, e);
            s.mean_deg += e;
        }
    s.mean_deg /= double(n) * n;
    return s;
}

TEST(NormalMap, FlatHeightGivesUpEverywhere) {
    Executor exec(2);
    for (NormalKernel k : all_normal_kernels())
        for (WrapMode w : {WrapMode::Clamp, WrapMode::Repeat, WrapMode::Mirror})
            for (auto [wd, ht] : {std::pair{1, 1}, std::pair{1, 7}, std::pair{13, 5}}) {
                Image h = make_height(wd, ht, [](int, int) { return 0.37; });
                auto nm = height_to_normals(h.cview(), opts(k, w), exec);
                ASSERT_TRUE(nm.ok());
                for (int y = 0; y < ht; ++y)
                    for (int x = 0; x < wd; ++x) {
                        const float* p = nm->cview().pixel(x, y);
                        EXPECT_EQ(p[0], 0.f);
                        EXPECT_EQ(p[1], 0.f);
                        EXPECT_EQ(p[2], 1.f);
                    }
            }
}

TEST(NormalMap, PlaneGivesExactNormalWithEveryKernel) {
    // h = 0.3 x - 0.7 y_row: OpenGL n = normalize(-0.3, -0.7, 1) (dh/dy_row = -0.7, so
    // the surface rises toward row 0 and the normal leans down the image: y < 0).
    const double ax = 0.3, ay = -0.7;
    Image h = make_height(24, 20, [&](int x, int y) { return ax * x + ay * y; });
    Executor exec(2);
    for (NormalKernel k : all_normal_kernels())
        for (auto conv : {NormalConvention::OpenGL, NormalConvention::DirectX}) {
            // Scale 2: the plane's slopes double.
            auto nm =
                height_to_normals(h.cview(), opts(k, WrapMode::Clamp, conv, 2.0), exec);
            ASSERT_TRUE(nm.ok());
            const float sign = conv == NormalConvention::OpenGL ? 1.f : -1.f;
            const float truth[3] = {float(-2 * ax), float(sign * 2 * ay), 1.f};
            // Stencils reach 2 texels; the border rows see the clamped (flattened) plane.
            for (int y = 2; y < 18; ++y)
                for (int x = 2; x < 22; ++x)
                    EXPECT_LT(angle_between_deg(nm->cview().pixel(x, y), truth), 1e-3)
                        << to_string(k) << " at " << x << "," << y;
        }
}

// The figures of docs/normalmap.md ("Accuracy"), measured on a 64x64 periodic field,
// wavelength 16 texels, steepest slope 1 (45 degrees). Tolerance 0.01 degree.
TEST(NormalMap, SineFieldErrorsMatchDocumentedFigures) {
    struct Row {
        NormalKernel k;
        double max_deg, mean_deg;
    };
    const Row rows[] = {
        {NormalKernel::Forward, 15.330, 5.016}, {NormalKernel::Central, 0.740, 0.645},
        {NormalKernel::Sobel, 1.850, 1.603},    {NormalKernel::Scharr, 1.569, 1.362},
        {NormalKernel::Sobel5, 4.061, 3.477},
    };
    for (const Row& r : rows) {
        const ErrorStats s = sine_error(r.k, 16);
        std::printf("kernel %-8s wavelength 16: max %.3f deg, mean %.3f deg\n",
                    std::string(to_string(r.k)).c_str(), s.max_deg, s.mean_deg);
        EXPECT_NEAR(s.max_deg, r.max_deg, 0.01) << to_string(r.k);
        EXPECT_NEAR(s.mean_deg, r.mean_deg, 0.01) << to_string(r.k);
    }
    // Central differences scale the slope by sin(k)/k exactly, so the largest error is at
    // the steepest texel: atan(1) - atan(sin(k)/k), below 1 degree at wavelength 16.
    const double k = 2 * kPi / 16;
    const double analytic = (std::atan(1.0) - std::atan(std::sin(k) / k)) * 180 / kPi;
    const ErrorStats c = sine_error(NormalKernel::Central, 16);
    EXPECT_NEAR(c.max_deg, analytic, 1e-3);
    EXPECT_LT(c.max_deg, 1.0);
}

TEST(NormalMap, ErrorsShrinkWithWavelength) {
    for (NormalKernel k : all_normal_kernels()) {
        const double e8 = sine_error(k, 8).max_deg, e16 = sine_error(k, 16).max_deg,
                     e32 = sine_error(k, 32).max_deg;
        std::printf("kernel %-8s max error: wavelength 8 %.3f, 16 %.3f, 32 %.3f deg\n",
                    std::string(to_string(k)).c_str(), e8, e16, e32);
        EXPECT_GT(e8, e16) << to_string(k);
        EXPECT_GT(e16, e32) << to_string(k);
    }
}

TEST(NormalMap, OpenGLAndDirectXDifferOnlyInGreen) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.f, 4.f);
    Image h(17, 11, 1);
    for (size_t i = 0; i < h.size(); ++i) h.data()[i] = u(rng);
    Executor exec(2);
    for (NormalKernel k : all_normal_kernels()) {
        auto gl = height_to_normals(h.cview(), opts(k, WrapMode::Mirror), exec);
        auto dx = height_to_normals(
            h.cview(), opts(k, WrapMode::Mirror, NormalConvention::DirectX), exec);
        ASSERT_TRUE(gl.ok() && dx.ok());
        Image egl(17, 11, 3), edx(17, 11, 3);
        ASSERT_TRUE(encode_normals(gl->cview(), egl.view(), {}, exec).ok());
        ASSERT_TRUE(encode_normals(dx->cview(), edx.view(), {}, exec).ok());
        bool some_green = false;
        for (int y = 0; y < 11; ++y)
            for (int x = 0; x < 17; ++x) {
                EXPECT_EQ(egl.at(x, y, 0), edx.at(x, y, 0));
                EXPECT_EQ(egl.at(x, y, 2), edx.at(x, y, 2));
                EXPECT_NEAR(egl.at(x, y, 1), 1.f - edx.at(x, y, 1), 1e-6);
                some_green |= std::abs(egl.at(x, y, 1) - 0.5f) > 0.01f;
            }
        EXPECT_TRUE(some_green);
    }
}

TEST(NormalMap, TileableInTileableOut) {
    // Random (hence not smooth across the seam unless wrapped) heights; with Repeat the
    // normal map of a circularly shifted height is the shifted normal map, bit for bit:
    // the seam is treated exactly like the interior.
    const int w = 19, hgt = 14, sx = 7, sy = 5;
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-3.f, 3.f);
    Image h(w, hgt, 1), hs(w, hgt, 1);
    for (size_t i = 0; i < h.size(); ++i) h.data()[i] = u(rng);
    for (int y = 0; y < hgt; ++y)
        for (int x = 0; x < w; ++x) hs.at((x + sx) % w, (y + sy) % hgt, 0) = h.at(x, y, 0);
    Executor exec(2);
    for (NormalKernel k : all_normal_kernels()) {
        auto a = height_to_normals(h.cview(), opts(k, WrapMode::Repeat), exec);
        auto b = height_to_normals(hs.cview(), opts(k, WrapMode::Repeat), exec);
        ASSERT_TRUE(a.ok() && b.ok());
        for (int y = 0; y < hgt; ++y)
            for (int x = 0; x < w; ++x)
                for (int c = 0; c < 3; ++c)
                    ASSERT_EQ(a->at(x, y, c), b->at((x + sx) % w, (y + sy) % hgt, c))
                        << to_string(k) << " " << x << "," << y;
        // With clamp the shifted map differs (the seam is now a cliff): the test can fail.
        auto ac = height_to_normals(h.cview(), opts(k, WrapMode::Clamp), exec);
        auto bc = height_to_normals(hs.cview(), opts(k, WrapMode::Clamp), exec);
        bool differs = false;
        for (int y = 0; y < hgt; ++y)
            for (int x = 0; x < w; ++x)
                differs |= ac->at(x, y, 0) != bc->at((x + sx) % w, (y + sy) % hgt, 0);
        EXPECT_TRUE(differs);
    }
}

TEST(NormalMap, ResultIndependentOfThreadCount) {
    const int n = 300;
    Image h = make_height(
        n, n, [](int x, int y) { return std::sin(0.1 * x) * std::cos(0.07 * y) * 5; });
    Executor one(1), two(2), three(3);
    for (NormalKernel k : all_normal_kernels()) {
        auto a = height_to_normals(h.cview(), opts(k), one);
        auto b = height_to_normals(h.cview(), opts(k), two);
        auto c = height_to_normals(h.cview(), opts(k), three);
        ASSERT_TRUE(a.ok() && b.ok() && c.ok());
        EXPECT_EQ(0, std::memcmp(a->data(), b->data(), a->size() * sizeof(float)));
        EXPECT_EQ(0, std::memcmp(a->data(), c->data(), a->size() * sizeof(float)));
    }
}

TEST(NormalMap, EightBitDecodesWithinOneStep) {
    const int n = 64;
    Image h = make_height(
        n, n, [](int x, int y) { return 3 * std::sin(0.2 * x + 0.05 * y * y); });
    Executor exec(2);
    auto nm = height_to_normals(h.cview(), opts(NormalKernel::Central), exec);
    ASSERT_TRUE(nm.ok());
    for (bool dither : {false, true}) {
        NormalEncodeOptions eo;
        eo.quantize_bits = 8;
        eo.dither = dither;
        Image enc(n, n, 3);
        ASSERT_TRUE(encode_normals(nm->cview(), enc.view(), eo, exec).ok());
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x)
                for (int c = 0; c < 3; ++c) {
                    const float e = enc.at(x, y, c);
                    const float code = e * 255.f;
                    EXPECT_NEAR(code, std::round(code), 1e-3);  // an exact 8-bit code
                    const float decoded = 2.f * e - 1.f, truth = nm->at(x, y, c);
                    // One code is 2/255 in n; rounding is within half of it.
                    EXPECT_LE(std::abs(decoded - truth),
                              (dither ? 2.f : 1.f) / 255.f + 1e-6f);
                }
    }
}

TEST(NormalMap, DitherIsUnbiasedWhereRoundingBands) {
    // A constant normal whose x code is k + 0.3: rounding always gives k; the dithered
    // codes average to k + 0.3.
    const int n = 64;
    const float target = (100.3f / 255.f) * 2.f - 1.f;
    Image nm(n, n, 3);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            nm.at(x, y, 0) = target;
            nm.at(x, y, 1) = 0.f;
            nm.at(x, y, 2) = std::sqrt(1.f - target * target);
        }
    Executor exec(2);
    NormalEncodeOptions eo;
    eo.quantize_bits = 8;
    Image plain(n, n, 3), dith(n, n, 3);
    ASSERT_TRUE(encode_normals(nm.cview(), plain.view(), eo, exec).ok());
    eo.dither = true;
    ASSERT_TRUE(encode_normals(nm.cview(), dith.view(), eo, exec).ok());
    double mean_plain = 0, mean_dith = 0;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            mean_plain += plain.at(x, y, 0) * 255.0;
            mean_dith += dith.at(x, y, 0) * 255.0;
        }
    mean_plain /= n * n;
    mean_dith /= n * n;
    EXPECT_NEAR(mean_plain, 100.0, 1e-3);
    EXPECT_NEAR(mean_dith, 100.3, 0.03);
}

TEST(NormalMap, TwoChannelRoundTripAndConventionReencode) {
    const int n = 20;
    Image h =
        make_height(n, n, [](int x, int y) { return 0.5 * std::sin(0.5 * x) + 0.2 * y; });
    Executor exec(2);
    auto gl =
        height_to_normals(h.cview(), opts(NormalKernel::Sobel, WrapMode::Clamp), exec);
    auto dx = height_to_normals(
        h.cview(), opts(NormalKernel::Sobel, WrapMode::Clamp, NormalConvention::DirectX),
        exec);
    ASSERT_TRUE(gl.ok() && dx.ok());
    NormalEncodeOptions two;
    two.two_channel = true;
    Image enc2(n, n, 2), enc3(n, n, 3);
    ASSERT_TRUE(encode_normals(gl->cview(), enc2.view(), two, exec).ok());
    ASSERT_TRUE(encode_normals(gl->cview(), enc3.view(), {}, exec).ok());
    // Two channels: z reconstructed; three channels: opengl -> directx re-encode equals
    // the directx bake.
    auto from2 = decode_normals(enc2.cview(), NormalConvention::OpenGL,
                                NormalConvention::OpenGL, exec);
    auto to_dx = decode_normals(enc3.cview(), NormalConvention::OpenGL,
                                NormalConvention::DirectX, exec);
    ASSERT_TRUE(from2.ok() && to_dx.ok());
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            EXPECT_LT(
                angle_between_deg(from2->cview().pixel(x, y), gl->cview().pixel(x, y)),
                1e-3);
            EXPECT_LT(
                angle_between_deg(to_dx->cview().pixel(x, y), dx->cview().pixel(x, y)),
                1e-3);
        }
    // A zero-length stored vector decodes to (0, 0, 1) rather than NaN.
    Image bad(1, 1, 3);
    for (int c = 0; c < 3; ++c) bad.at(0, 0, c) = 0.5f;
    auto d = decode_normals(bad.cview(), NormalConvention::OpenGL, NormalConvention::OpenGL,
                            exec);
    ASSERT_TRUE(d.ok());
    EXPECT_EQ(d->at(0, 0, 2), 1.f);
}

TEST(NormalMap, ExtractHeightRefusesToGuessOnColour) {
    Executor exec(1);
    Image grey_rgb(4, 3, 3), colour(4, 3, 3);
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 4; ++x)
            for (int c = 0; c < 3; ++c) {
                grey_rgb.at(x, y, c) = 0.1f * (x + y);
                colour.at(x, y, c) = 0.1f * (x + y) + 0.05f * c;
            }
    auto g = extract_height(grey_rgb.cview(), HeightChannel::Auto, -1, "grey.png", exec);
    ASSERT_TRUE(g.ok());
    EXPECT_FLOAT_EQ(g->at(3, 2, 0), 0.5f);

    auto c = extract_height(colour.cview(), HeightChannel::Auto, -1, "photo.png", exec);
    ASSERT_FALSE(c.ok());
    EXPECT_EQ(c.error().code, ErrorCode::UnsupportedInput);
    EXPECT_NE(c.error().message.find("photo.png"), std::string::npos);
    // The library names its own field, never a CLI flag (the CLI adds --channel).
    EXPECT_EQ(c.error().option, "height_channel");
    EXPECT_EQ(c.error().message.find("--"), std::string::npos);

    auto b = extract_height(colour.cview(), HeightChannel::B, -1, "photo.png", exec);
    ASSERT_TRUE(b.ok());
    EXPECT_FLOAT_EQ(b->at(1, 1, 0), 0.3f);
    auto l =
        extract_height(colour.cview(), HeightChannel::Luminance, -1, "photo.png", exec);
    ASSERT_TRUE(l.ok());
    EXPECT_NEAR(l->at(1, 1, 0), 0.2126 * 0.2 + 0.7152 * 0.25 + 0.0722 * 0.3, 1e-6);

    auto a = extract_height(colour.cview(), HeightChannel::A, -1, "photo.png", exec);
    ASSERT_FALSE(a.ok());
    EXPECT_EQ(a.error().code, ErrorCode::InvalidArgument);
    Image one(2, 2, 1);
    auto gb = extract_height(one.cview(), HeightChannel::G, -1, "h.exr", exec);
    EXPECT_FALSE(gb.ok());
}

TEST(NormalMap, BadOptionsAreErrors) {
    Executor exec(1);
    Image h(4, 4, 1);
    EXPECT_FALSE(
        height_to_normals(h.cview(), opts(NormalKernel::Central, WrapMode::Black), exec)
            .ok());
    EXPECT_FALSE(height_to_normals(h.cview(),
                                   opts(NormalKernel::Central, WrapMode::Clamp,
                                        NormalConvention::OpenGL, 0.0),
                                   exec)
                     .ok());
    EXPECT_FALSE(height_to_normals(h.cview(),
                                   opts(NormalKernel::Central, WrapMode::Clamp,
                                        NormalConvention::OpenGL, std::nan("")),
                                   exec)
                     .ok());
    Image out(3, 4, 3);
    EXPECT_FALSE(
        height_to_normals(h.cview(), out.view(), opts(NormalKernel::Central), exec).ok());
    EXPECT_FALSE(parse_normal_kernel("laplace").has_value());
    for (NormalKernel k : all_normal_kernels())
        EXPECT_EQ(parse_normal_kernel(to_string(k)), k);
    EXPECT_EQ(parse_normal_convention("DirectX"), NormalConvention::DirectX);
    EXPECT_EQ(parse_height_channel("luminance"), HeightChannel::Luminance);
}

TEST(NormalMap, MipChainRenormalisesAndKeepsVariance) {
    // Checkerboard of two normals tilted by +-theta around y: a 2x2 box average is
    // (0, 0, cos theta), so level 1 is (0, 0, 1) with |Na| = cos theta.
    const int n = 16;
    const double theta = 0.6;
    Image nm(n, n, 3);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const double s = ((x + y) & 1) ? 1 : -1;
            nm.at(x, y, 0) = float(s * std::sin(theta));
            nm.at(x, y, 1) = 0.f;
            nm.at(x, y, 2) = float(std::cos(theta));
        }
    Executor exec(2);
    for (NormalVariance v :
         {NormalVariance::None, NormalVariance::Toksvig, NormalVariance::Roughness}) {
        NormalMipOptions mo;
        mo.variance = v;
        mo.base_roughness = 0.1f;
        auto chain = build_normal_mip_chain(nm.cview(), mo, exec);
        ASSERT_TRUE(chain.ok()) << chain.error().message;
        ASSERT_EQ(chain->size(), 4u);  // 8, 4, 2, 1
        for (size_t l = 0; l < chain->size(); ++l) {
            const Image& lvl = (*chain)[l];
            EXPECT_EQ(lvl.width(), n >> (l + 1));
            EXPECT_EQ(lvl.channels(), v == NormalVariance::None ? 3 : 4);
            for (int y = 0; y < lvl.height(); ++y)
                for (int x = 0; x < lvl.width(); ++x) {
                    EXPECT_NEAR(lvl.at(x, y, 2), 1.f, 1e-5);
                    if (v == NormalVariance::Toksvig) {
                        EXPECT_NEAR(lvl.at(x, y, 3), std::cos(theta), 1e-5);
                    }
                    if (v == NormalVariance::Roughness) {
                        const double c = std::cos(theta);
                        EXPECT_NEAR(lvl.at(x, y, 3),
                                    std::min(1.0, std::sqrt(0.01 + (1 - c) / c)), 1e-5);
                    }
                }
        }
    }
    NormalMipOptions mo;
    mo.variance = NormalVariance::Toksvig;
    EXPECT_EQ(variance_at_level0(mo), 1.f);
    mo.variance = NormalVariance::Roughness;
    mo.base_roughness = 0.25f;
    EXPECT_FLOAT_EQ(variance_at_level0(mo), 0.25f);
}

}  // namespace
