// Filter kernels and the separable resampler.
#include <gtest/gtest.h>

#include <cmath>

#include "support/test_util.h"
#include "texkit/core/filter.h"

using namespace texkit;

TEST(Filter, NamesRoundTrip) {
    for (auto f : all_filters()) EXPECT_EQ(parse_filter(to_string(f)), f);
    EXPECT_EQ(parse_filter("catrom"), FilterKind::CatmullRom);
    EXPECT_FALSE(parse_filter("gaussian-ish").has_value());
}

TEST(Filter, KernelsAreOneAtZeroAndVanishAtTheirRadius) {
    for (auto f : all_filters()) {
        const float r = filter_radius(f);
        EXPECT_EQ(filter_eval(f, r + 1e-3f), 0.f) << to_string(f);
        EXPECT_EQ(filter_eval(f, -r - 1e-3f), 0.f) << to_string(f);
        EXPECT_GT(filter_eval(f, 0.f), 0.f) << to_string(f);
    }
    // Interpolating kernels are 1 at 0 and 0 at the other integers.
    for (auto f : {FilterKind::CatmullRom, FilterKind::Lanczos3, FilterKind::Tent}) {
        EXPECT_NEAR(filter_eval(f, 0.f), 1.f, 1e-6) << to_string(f);
        EXPECT_NEAR(filter_eval(f, 1.f), 0.f, 1e-6) << to_string(f);
        EXPECT_NEAR(filter_eval(f, 2.f), 0.f, 1e-6) << to_string(f);
    }
    EXPECT_NEAR(filter_eval(FilterKind::Mitchell, 0.f), 8.f / 9.f, 1e-6);
    EXPECT_NEAR(filter_eval(FilterKind::BSpline, 0.f), 2.f / 3.f, 1e-6);
}

TEST(Filter, WeightsSumToOneAndStayInRange) {
    for (auto f : all_filters())
        for (auto w : {WrapMode::Clamp, WrapMode::Repeat, WrapMode::Mirror})
            for (auto [in, out] :
                 {std::pair{8, 4}, {5, 2}, {57, 28}, {3, 1}, {1, 1}, {4, 7}}) {
                AxisWeights aw = make_axis_weights(in, out, f, w);
                for (int i = 0; i < out; ++i) {
                    double s = 0;
                    for (int k = 0; k < aw.count[i]; ++k) {
                        const int idx = aw.index[aw.first[i] + k];
                        EXPECT_GE(idx, 0);
                        EXPECT_LT(idx, in);
                        s += aw.weight[aw.first[i] + k];
                    }
                    EXPECT_NEAR(s, 1.0, 1e-6) << to_string(f) << " " << in << "->" << out;
                }
            }
}

TEST(Filter, BoxOddSizeUsesExactAreaWeights) {
    // 5 -> 2: output 0 covers input [0, 2.5): weights 1, 1, 0.5 over 2.5.
    AxisWeights w = make_axis_weights(5, 2, FilterKind::Box, WrapMode::Clamp);
    ASSERT_EQ(w.count[0], 3);
    EXPECT_FLOAT_EQ(w.weight[w.first[0] + 0], 0.4f);
    EXPECT_FLOAT_EQ(w.weight[w.first[0] + 1], 0.4f);
    EXPECT_FLOAT_EQ(w.weight[w.first[0] + 2], 0.2f);
    ASSERT_EQ(w.count[1], 3);
    EXPECT_EQ(w.index[w.first[1]], 2);
    EXPECT_FLOAT_EQ(w.weight[w.first[1]], 0.2f);
    // Every input texel contributes in total exactly n_out / n_in (mean preserved).
    std::vector<double> total(5, 0.0);
    for (int i = 0; i < 2; ++i)
        for (int k = 0; k < w.count[i]; ++k)
            total[w.index[w.first[i] + k]] += w.weight[w.first[i] + k];
    for (double t : total) EXPECT_NEAR(t, 0.4, 1e-7);
}

TEST(Filter, TentTwoToOneIsTheClassicFourTap) {
    AxisWeights w = make_axis_weights(8, 4, FilterKind::Tent, WrapMode::Repeat);
    ASSERT_EQ(w.count[1], 4);
    const float expect[4] = {0.125f, 0.375f, 0.375f, 0.125f};
    for (int k = 0; k < 4; ++k) {
        EXPECT_EQ(w.index[w.first[1] + k], 1 + k);
        EXPECT_FLOAT_EQ(w.weight[w.first[1] + k], expect[k]);
    }
    // Repeat folds the left tap of output 0 onto the last texel.
    EXPECT_EQ(w.index[w.first[0]], 7);
}

TEST(Filter, SameSizeIsIdentityForEveryKernel) {
    Image src = texkit_test::random_image(6, 5, 2, 3);
    Executor exec(1);
    for (auto f : all_filters()) {
        Image dst(6, 5, 2);
        resample(src.cview(), dst.view(), f, WrapMode::Black, WrapMode::Black, exec);
        for (size_t i = 0; i < src.size(); ++i) ASSERT_EQ(dst.data()[i], src.data()[i]);
    }
}

TEST(Filter, ConstantStaysConstantUnderEveryFilterAndWrap) {
    Image src(37, 23, 3);
    for (size_t i = 0; i < src.size(); ++i) src.data()[i] = 0.7f;
    Executor exec(2);
    for (auto f : all_filters())
        for (auto w :
             {WrapMode::Clamp, WrapMode::Repeat, WrapMode::Mirror, WrapMode::Black}) {
            Image dst(18, 11, 3);
            resample(src.cview(), dst.view(), f, w, w, exec);
            for (int y = 0; y < dst.height(); ++y)
                for (int x = 0; x < dst.width(); ++x) {
                    // Black reads zero outside, so only taps inside count: box (whose
                    // footprints tile the input) stays exact everywhere, wider kernels
                    // only away from the border.
                    const int m = int(std::ceil(filter_radius(f)));
                    const bool border =
                        x < m || y < m || x >= dst.width() - m || y >= dst.height() - m;
                    if (w == WrapMode::Black && f != FilterKind::Box && border) continue;
                    ASSERT_NEAR(dst.at(x, y, 1), 0.7f, 2e-6)
                        << to_string(f) << " " << to_string(w) << " at " << x << "," << y;
                }
        }
}

TEST(Filter, BlackWrapDarkensOnlyTheBorder) {
    Image src(8, 8, 1);
    for (size_t i = 0; i < src.size(); ++i) src.data()[i] = 1.f;
    Image dst(4, 4, 1);
    Executor exec(1);
    resample(src.cview(), dst.view(), FilterKind::Tent, WrapMode::Black, WrapMode::Black,
             exec);
    EXPECT_NEAR(dst.at(1, 1, 0), 1.f, 1e-6);
    EXPECT_NEAR(dst.at(0, 1, 0), 0.875f, 1e-6);  // the 1/8 tap outside reads black
    EXPECT_NEAR(dst.at(0, 0, 0), 0.875f * 0.875f, 1e-6);
}

TEST(Filter, ResultsDoNotDependOnThreadCount) {
    Image src = texkit_test::random_image(301, 157, 4, 11);
    Image a(150, 78, 4), b(150, 78, 4);
    resample(src.cview(), a.view(), FilterKind::Lanczos3, WrapMode::Repeat,
             WrapMode::Mirror, Executor(1));
    resample(src.cview(), b.view(), FilterKind::Lanczos3, WrapMode::Repeat,
             WrapMode::Mirror, Executor(2));
    for (size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a.data()[i], b.data()[i]);
}

TEST(Filter, UpsamplingInterpolatesTexelCentres) {
    // 2 -> 4 with tent: output centres at input coordinates 0.5, 1.5 ... -> 0.25, 0.75,
    // 1.25, 1.75: a ramp 0, 1 becomes 0, 0.25, 0.75, 1 (clamped at the ends).
    Image src(2, 1, 1);
    src.at(0, 0, 0) = 0.f;
    src.at(1, 0, 0) = 1.f;
    Image dst(4, 1, 1);
    resample(src.cview(), dst.view(), FilterKind::Tent, WrapMode::Clamp, WrapMode::Clamp,
             Executor(1));
    EXPECT_NEAR(dst.at(0, 0, 0), 0.f, 1e-6);
    EXPECT_NEAR(dst.at(1, 0, 0), 0.25f, 1e-6);
    EXPECT_NEAR(dst.at(2, 0, 0), 0.75f, 1e-6);
    EXPECT_NEAR(dst.at(3, 0, 0), 1.f, 1e-6);
}
