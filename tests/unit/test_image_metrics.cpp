// Image metrics on hand-made images: RMSE, PSNR, max error by hand, SSIM's closed form
// on constant images, masks, non-finite values and the heat map.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "engine/image_metrics.h"
#include "support/test_util.h"

using namespace texkit;
using texkit_test::from_ascii;

namespace {

Image constant(int w, int h, int c, float v) {
    Image img(w, h, c);
    for (size_t i = 0; i < img.size(); ++i) img.data()[i] = v;
    return img;
}

Image noisy_copy(const Image& src, float amplitude, unsigned seed) {
    Image out = Image::copy_of(src.cview());
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> d(-amplitude, amplitude);
    for (size_t i = 0; i < out.size(); ++i) out.data()[i] += d(rng);
    return out;
}

}  // namespace

TEST(ImageMetrics, RmsePsnrMaxByHand) {
    // One texel off by 1 out of four: RMSE = sqrt(1/4) = 1/2, PSNR = 20 log10 2.
    const Image ref = from_ascii("00 00");
    const Image test = from_ascii("90 00");
    auto m = compare_images(test.cview(), ref.cview());
    ASSERT_TRUE(m.ok());
    EXPECT_DOUBLE_EQ(m->rmse, 0.5);
    EXPECT_NEAR(m->psnr, 20 * std::log10(2.0), 1e-12);
    EXPECT_DOUBLE_EQ(m->max_abs, 1.0);
    EXPECT_EQ(m->pixels, 4u);

    // Three channels, errors 0.3 and 0.4 in one pixel of two: mean square over 6
    // values = (0.09 + 0.16) / 6.
    Image a(2, 1, 3), b(2, 1, 3);
    a.at(0, 0, 0) = 0.3f;
    a.at(1, 0, 2) = -0.4f;
    m = compare_images(a.cview(), b.cview());
    ASSERT_TRUE(m.ok());
    EXPECT_NEAR(m->rmse, std::sqrt(0.25 / 6), 1e-7);
    EXPECT_NEAR(m->max_abs, 0.4, 1e-7);
}

TEST(ImageMetrics, MaskSelectsPixels) {
    const Image ref = from_ascii("00 00");
    const Image test = from_ascii("90 03");
    // Only the pixel with error 3/9 counted.
    auto m = compare_images(test.cview(), ref.cview(), {0, 0, 0, 1});
    ASSERT_TRUE(m.ok());
    EXPECT_EQ(m->pixels, 1u);
    EXPECT_NEAR(m->rmse, 3.0 / 9, 1e-7);
    EXPECT_NEAR(m->max_abs, 3.0 / 9, 1e-7);
    // No counted pixel, a wrong-sized mask, different sizes: errors.
    EXPECT_FALSE(compare_images(test.cview(), ref.cview(), {0, 0, 0, 0}).ok());
    EXPECT_FALSE(compare_images(test.cview(), ref.cview(), {1, 1}).ok());
    const Image other = from_ascii("000 000");
    auto bad = compare_images(test.cview(), other.cview());
    ASSERT_FALSE(bad.ok());
    EXPECT_EQ(bad.error().code, ErrorCode::InvalidArgument);
}

TEST(ImageMetrics, IdenticalImages) {
    const Image a = texkit_test::random_image(37, 23, 3, 5);
    auto m = compare_images(a.cview(), a.cview());
    ASSERT_TRUE(m.ok());
    EXPECT_EQ(m->rmse, 0.0);
    EXPECT_TRUE(std::isinf(m->psnr));
    EXPECT_EQ(m->max_abs, 0.0);
    EXPECT_EQ(m->ssim, 1.0);
}

TEST(ImageMetrics, SsimFallsWithNoise) {
    const Image a = texkit_test::random_image(64, 64, 3, 9);
    const Image small = noisy_copy(a, 0.05f, 1), large = noisy_copy(a, 0.3f, 2);
    auto ms = compare_images(small.cview(), a.cview());
    auto ml = compare_images(large.cview(), a.cview());
    ASSERT_TRUE(ms.ok() && ml.ok());
    EXPECT_LT(ms->ssim, 1.0);
    EXPECT_GT(ms->ssim, 0.5);
    EXPECT_LT(ml->ssim, ms->ssim);
    EXPECT_LT(ms->rmse, ml->rmse);
}

TEST(ImageMetrics, SsimOfConstantImagesIsTheLuminanceTerm) {
    // Constant images have zero (co)variance: SSIM = (2 a b + C1) / (a^2 + b^2 + C1).
    const Image a = constant(20, 20, 1, 0.5f), b = constant(20, 20, 1, 0.25f);
    auto m = compare_images(a.cview(), b.cview());
    ASSERT_TRUE(m.ok());
    const double C1 = 1e-4;
    EXPECT_NEAR(m->ssim, (2 * 0.5 * 0.25 + C1) / (0.25 + 0.0625 + C1), 1e-12);
    // Colour: luminance 0.2126 R + 0.7152 G + 0.0722 B.
    Image c(8, 8, 3), d(8, 8, 3);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) {
            c.at(x, y, 1) = 1.0f;  // Y = 0.7152
            d.at(x, y, 0) = 1.0f;  // Y = 0.2126
        }
    auto mc = compare_images(c.cview(), d.cview());
    ASSERT_TRUE(mc.ok());
    const double ya = 0.7152, yb = 0.2126;
    EXPECT_NEAR(mc->ssim, (2 * ya * yb + C1) / (ya * ya + yb * yb + C1), 1e-9);
}

TEST(ImageMetrics, NonFiniteValuesCannotLookAccurate) {
    Image a = constant(4, 4, 1, 0.5f);
    const Image b = constant(4, 4, 1, 0.5f);
    a.at(2, 1, 0) = std::nanf("");
    auto m = compare_images(a.cview(), b.cview());
    ASSERT_TRUE(m.ok());
    EXPECT_TRUE(std::isinf(m->rmse));
    EXPECT_TRUE(std::isinf(m->max_abs));
    EXPECT_LT(m->ssim, 1.0);
    EXPECT_TRUE(std::isfinite(m->ssim));
}

TEST(ImageMetrics, DeterministicResult) {
    const Image a = texkit_test::random_image(50, 40, 3, 1);
    const Image b = noisy_copy(a, 0.1f, 3);
    auto m1 = compare_images(a.cview(), b.cview());
    auto m2 = compare_images(a.cview(), b.cview());
    ASSERT_TRUE(m1.ok() && m2.ok());
    EXPECT_EQ(m1->rmse, m2->rmse);
    EXPECT_EQ(m1->ssim, m2->ssim);
}

TEST(ImageMetrics, HeatMap) {
    const Image ref = from_ascii("000 000");
    Image test = from_ascii("900 300");
    test.at(2, 1, 0) = std::nanf("");
    const std::vector<uint8_t> mask{1, 1, 0, 1, 1, 1};
    auto hm = error_heatmap(test.cview(), ref.cview(), mask, 1.0);
    ASSERT_TRUE(hm.ok());
    EXPECT_EQ(hm->width(), 3);
    EXPECT_EQ(hm->height(), 2);
    EXPECT_EQ(hm->channels(), 3);
    float lo[3], hi[3], mid[3];
    false_colour(0, lo);
    false_colour(1, hi);
    false_colour(3.0 / 9, mid);
    for (int c = 0; c < 3; ++c) {
        EXPECT_FLOAT_EQ(hm->at(1, 0, c), lo[c]);  // zero error
        EXPECT_FLOAT_EQ(hm->at(0, 0, c), hi[c]);  // error = max_error
        EXPECT_NEAR(hm->at(0, 1, c), mid[c], 1e-6);
        EXPECT_FLOAT_EQ(hm->at(2, 0, c), 0.5f);  // not counted: grey
    }
    EXPECT_FLOAT_EQ(hm->at(2, 1, 1), 1.0f);  // NaN: green
    EXPECT_FLOAT_EQ(hm->at(2, 1, 0), 0.0f);
    // The ramp gets brighter monotonically (sum of channels).
    float prev[3];
    false_colour(0, prev);
    for (int i = 1; i <= 50; ++i) {
        float cur[3];
        false_colour(i / 50.0, cur);
        EXPECT_GT(cur[0] + cur[1] + cur[2], prev[0] + prev[1] + prev[2] - 1e-6f);
        std::copy(cur, cur + 3, prev);
    }
    EXPECT_FALSE(error_heatmap(test.cview(), ref.cview(), mask, 0).ok());
}
