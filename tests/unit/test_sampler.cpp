// The sampler: analytic expectations per method, level selection, and finite output for
// every degenerate input.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "support/test_util.h"
#include "texkit/sample/lookup.h"
#include "texkit/sample/sampler.h"

using namespace texkit;
using namespace texkit_test;

namespace {

const double kInf = std::numeric_limits<double>::infinity();
const double kNaN = std::numeric_limits<double>::quiet_NaN();

SamplerTexture prepared(Image img, WrapMode w = WrapMode::Clamp) {
    SamplerTexture t = SamplerTexture::from_image(std::move(img));
    MipmapOptions mo;
    mo.wrap_s = mo.wrap_t = w;
    for (SampleMethod m : all_sample_methods())
        EXPECT_TRUE(t.prepare(m, mo, Executor(1)).ok());
    return t;
}

Sampler make(const SamplerTexture& t, SampleMethod m, WrapMode w = WrapMode::Clamp,
             float max_aniso = 16) {
    SampleOptions o;
    o.method = m;
    o.wrap_s = o.wrap_t = w;
    o.max_aniso = max_aniso;
    auto s = Sampler::create(t, o);
    EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
    return s.value();
}

float sample1(const Sampler& s, double u, double v, Footprint fp = {}) {
    float out[4] = {0, 0, 0, 0};
    s.sample(u, v, fp, out);
    return out[0];
}

// A mip chain whose level l is the constant l: the sampler's level choice is its output.
SamplerTexture level_valued(int size) {
    std::vector<Image> levels;
    for (int l = 0; l < mip_level_count(size, size); ++l) {
        const LevelSize s = mip_level_size(size, size, l);
        Image img(s.width, s.height, 1);
        for (size_t k = 0; k < img.size(); ++k) img.data()[k] = float(l);
        levels.push_back(std::move(img));
    }
    auto t = SamplerTexture::from_mip_chain(std::move(levels));
    EXPECT_TRUE(t.ok());
    return std::move(t.value());
}

}  // namespace

TEST(Sampler, NamesRoundTrip) {
    EXPECT_EQ(all_sample_methods().size(), 12u);  // auto is the last
    for (SampleMethod m : all_sample_methods()) {
        auto p = parse_sample_method(to_string(m));
        ASSERT_TRUE(p.has_value()) << to_string(m);
        EXPECT_EQ(*p, m);
    }
    for (CubicKernel k : all_cubic_kernels())
        EXPECT_EQ(*parse_cubic_kernel(to_string(k)), k);
    EXPECT_FALSE(parse_sample_method("bogus").has_value());
    EXPECT_EQ(*parse_sample_method("MIP-NEAREST"), SampleMethod::MipNearest);
}

TEST(Sampler, ConstantTextureStaysConstantForEveryMethodFootprintAndWrap) {
    for (WrapMode w : {WrapMode::Clamp, WrapMode::Repeat, WrapMode::Mirror}) {
        Image img(37, 20, 2);
        for (size_t k = 0; k < img.size(); ++k) img.data()[k] = k % 2 ? 0.75f : -2.5f;
        const SamplerTexture t = prepared(std::move(img), w);
        const Footprint fps[] = {{},
                                 {0.01, 0, 0, 0.01},
                                 {0.3, 0.1, -0.02, 0.05},
                                 {2.0, 0, 0, 0.001},
                                 {0.001, 0.001, -0.001, 0.001}};
        for (SampleMethod m : all_sample_methods()) {
            const Sampler s = make(t, m, w);
            for (const Footprint& fp : fps)
                for (double u : {0.0, 0.013, 0.5, 0.97, 1.4}) {
                    float out[2];
                    s.sample(u, 0.31, fp, out);
                    ASSERT_NEAR(out[0], -2.5f, 2e-5) << to_string(m) << " u=" << u;
                    ASSERT_NEAR(out[1], 0.75f, 2e-5) << to_string(m) << " u=" << u;
                }
        }
    }
}

TEST(Sampler, BilinearReproducesALinearRampExactly) {
    Image img(16, 12, 1);
    for (int y = 0; y < 12; ++y)
        for (int x = 0; x < 16; ++x) img.at(x, y, 0) = 0.25f * x - 0.5f * y + 3;
    const SamplerTexture t = prepared(std::move(img));
    const Sampler s = make(t, SampleMethod::Bilinear);
    for (double x = 0.5; x <= 15.5; x += 0.37)
        for (double y = 0.5; y <= 11.5; y += 0.41)
            ASSERT_NEAR(sample1(s, x / 16, y / 12), 0.25 * (x - 0.5) - 0.5 * (y - 0.5) + 3,
                        1e-5);
    // Catmull-Rom and the B-spline reproduce linear functions too (away from edges).
    for (CubicKernel k : all_cubic_kernels()) {
        SampleOptions o;
        o.method = SampleMethod::Bicubic;
        o.cubic = k;
        auto b = Sampler::create(t, o);
        ASSERT_TRUE(b.ok());
        EXPECT_NEAR(sample1(b.value(), 7.3 / 16, 5.6 / 12), 0.25 * 6.8 - 0.5 * 5.1 + 3,
                    1e-4)
            << to_string(k);
    }
}

TEST(Sampler, BicubicInterpolatesAtTexelCentresExceptSmoothingKernels) {
    const Image img = random_image(9, 9, 1, 3);
    Image copy = Image::copy_of(img.cview());
    const SamplerTexture t = prepared(std::move(copy));
    SampleOptions o;
    o.method = SampleMethod::Bicubic;
    o.cubic = CubicKernel::CatmullRom;
    auto cr = Sampler::create(t, o);
    o.cubic = CubicKernel::BSpline;
    auto bs = Sampler::create(t, o);
    ASSERT_TRUE(cr.ok() && bs.ok());
    double bs_diff = 0;
    for (int y = 0; y < 9; ++y)
        for (int x = 0; x < 9; ++x) {
            const double u = (x + 0.5) / 9, v = (y + 0.5) / 9;
            EXPECT_NEAR(sample1(cr.value(), u, v), img.at(x, y, 0), 1e-5);
            bs_diff = std::max<double>(
                bs_diff, std::fabs(sample1(bs.value(), u, v) - img.at(x, y, 0)));
        }
    EXPECT_GT(bs_diff, 0.01);  // the B-spline smooths: it does not interpolate
}

TEST(Sampler, BicubicOvershootAndClamp) {
    // Unit step: Catmull-Rom overshoots (~7.4% peak), Mitchell less, B-spline not at all.
    Image step(16, 4, 1);
    for (int y = 0; y < 4; ++y)
        for (int x = 8; x < 16; ++x) step.at(x, y, 0) = 1;
    const SamplerTexture t = prepared(std::move(step));
    auto peak = [&](CubicKernel k, bool clamp) {
        SampleOptions o;
        o.method = SampleMethod::Bicubic;
        o.cubic = k;
        o.cubic_clamp = clamp;
        auto s = Sampler::create(t, o);
        double hi = -1, lo = 2;
        for (double x = 4; x < 12; x += 0.01) {
            const double v = sample1(s.value(), x / 16, 0.5);
            hi = std::max(hi, v);
            lo = std::min(lo, v);
        }
        return std::pair{lo, hi};
    };
    EXPECT_NEAR(peak(CubicKernel::CatmullRom, false).second, 1.074, 0.003);
    EXPECT_NEAR(peak(CubicKernel::Mitchell, false).second, 1.036, 0.005);
    EXPECT_LE(peak(CubicKernel::BSpline, false).second, 1.0 + 1e-6);
    EXPECT_LT(peak(CubicKernel::CatmullRom, false).first, -0.05);
    EXPECT_LE(peak(CubicKernel::CatmullRom, true).second, 1.0);
    EXPECT_GE(peak(CubicKernel::CatmullRom, true).first, 0.0);
    // HDR spike: no negative values once clamped.
    Image spike(9, 9, 1);
    spike.at(4, 4, 0) = 1000;
    const SamplerTexture ts = prepared(std::move(spike));
    SampleOptions o;
    o.method = SampleMethod::Bicubic;
    auto raw = Sampler::create(ts, o);
    o.cubic_clamp = true;
    auto clamped = Sampler::create(ts, o);
    double rmin = 0, cmin = 0;
    for (double x = 2; x < 7; x += 0.05) {
        rmin = std::min<double>(rmin, sample1(raw.value(), x / 9, 4.5 / 9));
        cmin = std::min<double>(cmin, sample1(clamped.value(), x / 9, 4.5 / 9));
    }
    EXPECT_LT(rmin, -10);
    EXPECT_EQ(cmin, 0);
}

TEST(Sampler, LevelSelectionFollowsDEqualsLog2L) {
    const SamplerTexture t = level_valued(256);
    const double px = 1.0 / 256;  // one level-0 texel in uv
    const Sampler tri = make(t, SampleMethod::Trilinear);
    const Sampler mn = make(t, SampleMethod::MipNearest);
    const double L = std::pow(2.0, 2.3);
    EXPECT_NEAR(sample1(tri, 0.4, 0.6, {L * px, 0, 0, 0.5 * px}), 2.3, 1e-5);
    EXPECT_NEAR(sample1(mn, 0.4, 0.6, {L * px, 0, 0, 0.5 * px}), 2.0, 1e-6);
    // L is the longer derivative, in texels (rotations do not matter).
    EXPECT_NEAR(
        sample1(tri, 0.4, 0.6, {0, 0, L * px / std::sqrt(2.0), L * px / std::sqrt(2.0)}),
        2.3, 1e-5);
    EXPECT_NEAR(sample1(tri, 0.4, 0.6, {}), 0, 1e-6);                       // zero: level 0
    EXPECT_NEAR(sample1(tri, 0.4, 0.6, {0.5 * px, 0, 0, 0.5 * px}), 0, 0);  // magnified
    EXPECT_NEAR(sample1(tri, 0.4, 0.6, {100, 0, 0, 0}), 8, 1e-6);           // coarsest
    // GPU aniso: N = min(ceil(major/minor), max) probes at log2(major / N).
    const Sampler an16 = make(t, SampleMethod::Aniso, WrapMode::Clamp, 16);
    const Sampler an2 = make(t, SampleMethod::Aniso, WrapMode::Clamp, 2);
    EXPECT_NEAR(sample1(an16, 0.5, 0.5, {8 * px, 0, 0, 1 * px}), 0, 1e-6);
    EXPECT_NEAR(sample1(an2, 0.5, 0.5, {8 * px, 0, 0, 1 * px}), 2, 1e-6);
    EXPECT_NEAR(sample1(an16, 0.5, 0.5, {32 * px, 0, 0, 1 * px}), 1, 1e-6);
}

TEST(Sampler, EwaWithACircularFootprintAgreesWithTrilinear) {
    const SamplerTexture t = level_valued(256);
    const Sampler ewa = make(t, SampleMethod::Ewa);
    const Sampler tri = make(t, SampleMethod::Trilinear);
    for (double r : {1.0, 1.7, 3.0, 6.5, 20.0}) {
        const Footprint fp{r / 256, 0, 0, r / 256};
        EXPECT_NEAR(sample1(ewa, 0.5, 0.5, fp), sample1(tri, 0.5, 0.5, fp), 1e-5) << r;
    }
    // On real content: EWA and trilinear agree on a smooth texture for an isotropic
    // footprint, and EWA is far sharper than trilinear along the minor axis.
    Image smooth(128, 128, 1);
    for (int y = 0; y < 128; ++y)
        for (int x = 0; x < 128; ++x)
            smooth.at(x, y, 0) = float(0.5 + 0.5 * std::sin(x * 0.05) * std::cos(y * 0.07));
    const SamplerTexture ts = prepared(std::move(smooth));
    const Sampler e2 = make(ts, SampleMethod::Ewa), t2 = make(ts, SampleMethod::Trilinear);
    for (double u = 0.2; u < 0.8; u += 0.1)
        EXPECT_NEAR(sample1(e2, u, 0.4, {3.0 / 128, 0, 0, 3.0 / 128}),
                    sample1(t2, u, 0.4, {3.0 / 128, 0, 0, 3.0 / 128}), 0.02);
}

TEST(Sampler, EwaAndAnisoApproachSupersampleOnAnisotropicFootprints) {
    // Stripes along v, footprint 16 texels along v, 1 along u: the true average keeps the
    // stripes (minor axis), which trilinear blurs away.
    Image img(64, 64, 1);
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) img.at(x, y, 0) = (x / 4) % 2 ? 1.f : 0.f;
    const SamplerTexture t = prepared(std::move(img), WrapMode::Repeat);
    SampleOptions o;
    o.method = SampleMethod::Supersample;
    o.wrap_s = o.wrap_t = WrapMode::Repeat;
    o.supersample = 32;
    auto ref = Sampler::create(t, o);
    const Sampler ewa = make(t, SampleMethod::Ewa, WrapMode::Repeat);
    const Sampler an = make(t, SampleMethod::Aniso, WrapMode::Repeat);
    const Sampler tri = make(t, SampleMethod::Trilinear, WrapMode::Repeat);
    const Sampler sat = make(t, SampleMethod::Sat, WrapMode::Repeat);
    const Sampler rip = make(t, SampleMethod::Ripmap, WrapMode::Repeat);
    const Footprint fp{1.0 / 64, 0, 0, 16.0 / 64};
    double e_ewa = 0, e_an = 0, e_tri = 0, e_sat = 0, e_rip = 0;
    for (double x = 1; x < 15; x += 0.25) {
        const double u = x / 64, v = 0.5;
        const double r = sample1(ref.value(), u, v, fp);
        e_ewa = std::max(e_ewa, std::fabs(sample1(ewa, u, v, fp) - r));
        e_an = std::max(e_an, std::fabs(sample1(an, u, v, fp) - r));
        e_tri = std::max(e_tri, std::fabs(sample1(tri, u, v, fp) - r));
        e_sat = std::max(e_sat, std::fabs(sample1(sat, u, v, fp) - r));
        e_rip = std::max(e_rip, std::fabs(sample1(rip, u, v, fp) - r));
    }
    EXPECT_GT(e_tri, 0.3);  // trilinear at D = 4 washes the 8-texel stripes out
    EXPECT_LT(e_ewa, 0.2);
    EXPECT_LT(e_an, 0.15);  // point probes vs the 1-texel box of the reference
    EXPECT_LT(e_sat, 0.3);  // the box differs from the supersampled parallelogram a little
    EXPECT_LT(e_rip, 0.2);
}

TEST(Sampler, SatBoxesMatchBruteForceWithWrap) {
    const Image img = random_image(13, 11, 1, 21);
    Image copy = Image::copy_of(img.cview());
    for (WrapMode w :
         {WrapMode::Black, WrapMode::Clamp, WrapMode::Repeat, WrapMode::Mirror}) {
        const SamplerTexture t = prepared(Image::copy_of(img.cview()), w);
        const Sampler s = make(t, SampleMethod::Sat, w);
        // Box centre (x, y), half-widths (hx, hy) in texels; straddles edges and periods.
        const double boxes[][4] = {{6.2, 5.1, 2.3, 1.7},
                                   {0.4, 0.7, 1.9, 3.2},
                                   {12.8, 10.9, 4.1, 2.2},
                                   {-3.3, 14.0, 6.0, 9.5},
                                   {6.5, 5.5, 20.0, 15.0}};
        for (const auto& b : boxes) {
            const double x0 = b[0] - b[2], x1 = b[0] + b[2], y0 = b[1] - b[3],
                         y1 = b[1] + b[3];
            // Brute force: integrate the wrapped piecewise-constant texture.
            double sum = 0;
            for (int j = int(std::floor(y0)); j < int(std::ceil(y1)); ++j)
                for (int i = int(std::floor(x0)); i < int(std::ceil(x1)); ++i) {
                    const double ox = std::min(x1, i + 1.0) - std::max(x0, double(i));
                    const double oy = std::min(y1, j + 1.0) - std::max(y0, double(j));
                    const int wi = wrap_index(i, 13, w), wj = wrap_index(j, 11, w);
                    if (wi < 0 || wj < 0) continue;
                    sum += ox * oy * img.at(wi, wj, 0);
                }
            const double expect = sum / ((x1 - x0) * (y1 - y0));
            const Footprint fp{2 * b[2] / 13, 0, 0, 2 * b[3] / 11};
            EXPECT_NEAR(sample1(s, b[0] / 13, b[1] / 11, fp), expect, 1e-5)
                << to_string(w) << " box at " << b[0] << "," << b[1];
        }
    }
}

TEST(Sampler, RipmapLevelChoiceAndBand) {
    // Level (i, j) holds i + 10 j.
    const int W = 64, H = 64;
    std::vector<Image> levels;
    for (int j = 0; j < 7; ++j)
        for (int i = 0; i < 7; ++i) {
            Image l(std::max(1, W >> i), std::max(1, H >> j), 1);
            for (size_t k = 0; k < l.size(); ++k) l.data()[k] = float(i + 10 * j);
            levels.push_back(std::move(l));
        }
    // Reorder to i + j * nx (the loop above already is).
    auto r = Ripmap::from_levels(W, H, 1, 1 << 30, std::move(levels));
    ASSERT_TRUE(r.ok());
    const SamplerTexture t = SamplerTexture::from_ripmap(std::move(r.value()));
    const Sampler s = make(t, SampleMethod::Ripmap);
    EXPECT_NEAR(sample1(s, 0.5, 0.5, {4.0 / W, 0, 0, 1.0 / H}), 2, 1e-5);
    EXPECT_NEAR(sample1(s, 0.5, 0.5, {1.0 / W, 0, 0, 8.0 / H}), 30, 1e-5);
    EXPECT_NEAR(sample1(s, 0.5, 0.5, {std::pow(2, 1.5) / W, 0, 0, 1.0 / H}), 1.5, 1e-5);
    // The diagonal of the rip-map is the texture's mip chain.
    EXPECT_EQ(t.mip_levels(), 7);
    EXPECT_EQ(t.mip(3).at(0, 0, 0), 33.f);
}

TEST(Sampler, SupersampleConvergesToTheBoxAverage) {
    const Image img = random_image(32, 32, 1, 5);
    const SamplerTexture t = prepared(Image::copy_of(img.cview()));
    SampleOptions o;
    o.method = SampleMethod::Supersample;
    o.supersample = 64;
    auto ss = Sampler::create(t, o);
    // The footprint: texels [8, 16) x [4, 12) of the bilinear reconstruction, whose
    // average is close to the texel average of that box.
    const Footprint fp{8.0 / 32, 0, 0, 8.0 / 32};
    double sum = 0;
    for (int y = 4; y < 12; ++y)
        for (int x = 8; x < 16; ++x) sum += img.at(x, y, 0);
    EXPECT_NEAR(sample1(ss.value(), 12.0 / 32, 8.0 / 32, fp), sum / 64, 0.02);
    // Deterministic: same inputs, same output.
    EXPECT_EQ(sample1(ss.value(), 0.3, 0.3, fp), sample1(ss.value(), 0.3, 0.3, fp));
}

TEST(Sampler, DegenerateInputsGiveFiniteOutputForEveryMethod) {
    const SamplerTexture t = prepared(random_image(64, 32, 3, 2, 0.f, 10.f));
    const Footprint fps[] = {
        {},                           // zero
        {1e30, 0, 0, 1e30},           // huge
        {kNaN, 0, 0, 0.01},           // NaN
        {kNaN, kNaN, kNaN, kNaN},     // all NaN
        {kInf, 0, 0, -kInf},          // infinite
        {0.1, 0, 0, 0},               // minor axis zero (degenerate ellipse)
        {0.5, 0.5, 0.5, 0.5},         // parallel axes
        {0.3, 0, 0, 0.3e-4},          // anisotropy 1e4
        {1e-300, 0, 0, 1e-300},       // denormal-small
        {-0.02, 0.01, 0.005, -0.03},  // negative
    };
    const double uvs[][2] = {
        {0.5, 0.5}, {kNaN, 0.2}, {1e20, -1e20}, {-3.7, 12.2}, {kInf, 0}};
    for (WrapMode w :
         {WrapMode::Black, WrapMode::Clamp, WrapMode::Repeat, WrapMode::Mirror})
        for (SampleMethod m : all_sample_methods()) {
            const Sampler s = make(t, m, w);
            for (const Footprint& fp : fps)
                for (const auto& uv : uvs) {
                    float out[3] = {float(kNaN), float(kNaN), float(kNaN)};
                    const uint32_t reads = s.sample(uv[0], uv[1], fp, out);
                    for (int c = 0; c < 3; ++c)
                        ASSERT_TRUE(std::isfinite(out[c]))
                            << to_string(m) << " " << to_string(w) << " dudx=" << fp.dudx;
                    ASSERT_LE(reads, 100000u) << to_string(m);
                    ASSERT_GE(out[0], -1e-3);  // a texture in [0, 10] stays in [0, 10]
                    ASSERT_LE(out[0], 10.001);
                }
        }
}

TEST(Sampler, CreateChecksStructuresAndOptions) {
    const SamplerTexture plain = SamplerTexture::from_image(random_image(8, 8, 1, 1));
    SampleOptions o;
    o.method = SampleMethod::Trilinear;
    auto s = Sampler::create(plain, o);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().code, ErrorCode::UnsupportedInput);
    o.method = SampleMethod::Bilinear;
    EXPECT_TRUE(Sampler::create(plain, o).ok());
    o.max_aniso = 0.5f;
    EXPECT_EQ(Sampler::create(plain, o).error().code, ErrorCode::InvalidArgument);
    o.max_aniso = 16;
    o.supersample = 0;
    EXPECT_EQ(Sampler::create(plain, o).error().code, ErrorCode::InvalidArgument);
    // Wrong mip chains are refused.
    std::vector<Image> bad;
    bad.emplace_back(8, 8, 1);
    bad.emplace_back(3, 4, 1);
    EXPECT_FALSE(SamplerTexture::from_mip_chain(std::move(bad)).ok());
}

TEST(Sampler, TexelsReadCounter) {
    const SamplerTexture t = prepared(random_image(64, 64, 1, 2));
    const Footprint iso{4.0 / 64, 0, 0, 4.0 / 64};
    float out[1];
    EXPECT_EQ(make(t, SampleMethod::Nearest).sample(0.5, 0.5, iso, out), 1u);
    EXPECT_EQ(make(t, SampleMethod::Bilinear).sample(0.5, 0.5, iso, out), 4u);
    EXPECT_EQ(make(t, SampleMethod::Bicubic).sample(0.5, 0.5, iso, out), 16u);
    EXPECT_EQ(make(t, SampleMethod::MipNearest).sample(0.5, 0.5, iso, out), 4u);
    const Footprint mid{std::pow(2, 1.5) / 64, 0, 0, 0};
    EXPECT_EQ(make(t, SampleMethod::Trilinear).sample(0.5, 0.5, mid, out), 8u);
    EXPECT_EQ(
        make(t, SampleMethod::Aniso).sample(0.5, 0.5, {8.0 / 64, 0, 0, 1.0 / 64}, out),
        8u * 4u);  // 8 probes at D = 0: bilinear each
    // EWA at log2(minor) = 2 reads the 2x2 texels inside its ellipse; an 8:1 footprint
    // at level 0 reads the texels under the long ellipse.
    EXPECT_EQ(make(t, SampleMethod::Ewa).sample(0.5, 0.5, iso, out), 4u);
    EXPECT_GT(make(t, SampleMethod::Ewa).sample(0.5, 0.5, {8.0 / 64, 0, 0, 1.0 / 64}, out),
              16u);
}

TEST(Lookup, NearestReadsTheTexelContainingThePointUnderEveryWrap) {
    // 3x2, value = 10 * row + column.
    Image img(3, 2, 1);
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 3; ++x) img.view().at(x, y, 0) = float(10 * y + x);
    const ConstImageView v = img.cview();
    auto at = [&](double x, double y, WrapMode ws, WrapMode wt) {
        float out = -1;
        nearest_lookup(v, x, y, ws, wt, &out);
        return out;
    };
    // Texel (i, j) covers [i, i + 1) x [j, j + 1).
    EXPECT_EQ(at(0.0, 0.0, WrapMode::Clamp, WrapMode::Clamp), 0);
    EXPECT_EQ(at(2.99, 1.5, WrapMode::Clamp, WrapMode::Clamp), 12);
    EXPECT_EQ(at(1.0, 1.0, WrapMode::Clamp, WrapMode::Clamp), 11);
    // Outside: clamp to the edge, repeat modulo the size, mirror reflects, black is 0.
    EXPECT_EQ(at(-5.0, 7.0, WrapMode::Clamp, WrapMode::Clamp), 10);
    EXPECT_EQ(at(3.5, -0.5, WrapMode::Repeat, WrapMode::Repeat), 10);
    EXPECT_EQ(at(-0.5, 2.5, WrapMode::Mirror, WrapMode::Mirror), 10);
    EXPECT_EQ(at(3.5, 0.5, WrapMode::Black, WrapMode::Clamp), 0);
    EXPECT_EQ(at(1.5, -0.5, WrapMode::Clamp, WrapMode::Black), 0);
    // A non-finite coordinate reads index 0 along its axis, never NaN.
    EXPECT_EQ(at(std::nan(""), 1.5, WrapMode::Repeat, WrapMode::Repeat), 10);
    EXPECT_EQ(at(2.5, INFINITY, WrapMode::Clamp, WrapMode::Clamp), 2);
    EXPECT_EQ(at(std::nan(""), std::nan(""), WrapMode::Mirror, WrapMode::Mirror), 0);
}
