// The resampler's row kernels (core/filter_rows.h): every kernel level (scalar, SSE2,
// AVX2) and every thread count must give exactly the sums a plain loop over the
// AxisWeights table gives (acc = 0, then acc + w * p per tap in tap order for the
// horizontal pass; w0 * r0, then + w * r per tap for the vertical pass), bit for bit.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <cstring>
#include <vector>

#include "core/filter_rows.h"
#include "mip/mip_stream.h"
#include "support/test_util.h"

using namespace texkit;
using texkit_test::random_image;

namespace {

// The separable resample written out from the weight tables, one texel at a time.
Image reference_resample(ConstImageView src, int out_w, int out_h, FilterKind f,
                         WrapMode wrap) {
    const AxisWeights wx = make_axis_weights(src.width, out_w, f, wrap);
    const AxisWeights wy = make_axis_weights(src.height, out_h, f, wrap);
    const int C = src.channels;
    Image tmp(out_w, src.height, C), out(out_w, out_h, C);
    for (int y = 0; y < src.height; ++y)
        for (int i = 0; i < out_w; ++i)
            for (int c = 0; c < C; ++c) {
                float acc = 0.f;
                for (int k = 0; k < wx.count[size_t(i)]; ++k) {
                    const size_t t = size_t(wx.first[size_t(i)] + k);
                    acc += wx.weight[t] * src.at(wx.index[t], y, c);
                }
                tmp.view().at(i, y, c) = acc;
            }
    for (int y = 0; y < out_h; ++y)
        for (int i = 0; i < out_w; ++i)
            for (int c = 0; c < C; ++c) {
                const int f0 = wy.first[size_t(y)], n = wy.count[size_t(y)];
                float acc = 0.f;
                for (int k = 0; k < n; ++k) {
                    const float p = tmp.cview().at(i, wy.index[size_t(f0 + k)], c);
                    acc = k == 0 ? wy.weight[size_t(f0)] * p
                                 : acc + wy.weight[size_t(f0 + k)] * p;
                }
                out.view().at(i, y, c) = acc;
            }
    return out;
}

// Bit-for-bit equality (so -0 against +0 and NaN payloads would count as different).
::testing::AssertionResult same_bits(const Image& a, const Image& b) {
    if (a.size() != b.size()) return ::testing::AssertionFailure() << "sizes differ";
    for (size_t i = 0; i < a.size(); ++i)
        if (std::bit_cast<uint32_t>(a.data()[i]) != std::bit_cast<uint32_t>(b.data()[i]))
            return ::testing::AssertionFailure()
                   << "float " << i << ": " << a.data()[i] << " vs " << b.data()[i];
    return ::testing::AssertionSuccess();
}

// Restores the default kernel level when a test ends.
struct KernelLevelGuard {
    ~KernelLevelGuard() { detail::set_row_kernel_level(-1); }
};

}  // namespace

TEST(FilterKernels, EveryLevelAndThreadCountGivesTheReferenceSums) {
    KernelLevelGuard guard;
    const std::pair<int, int> sizes[][2] = {
        {{64, 40}, {32, 20}}, {{33, 17}, {16, 8}}, {{2, 2}, {1, 1}},     {{1, 9}, {1, 4}},
        {{10, 6}, {3, 2}},    {{4, 3}, {7, 5}},    {{48, 48}, {24, 24}}, {{6, 6}, {3, 3}}};
    for (int channels : {1, 3, 4, 5})
        for (const auto& [in, out] : sizes) {
            Image src = random_image(in.first, in.second, channels,
                                     unsigned(in.first * 7 + channels), -1.f, 2.f);
            for (auto f : all_filters())
                for (auto wrap : {WrapMode::Clamp, WrapMode::Repeat, WrapMode::Mirror,
                                  WrapMode::Black}) {
                    const Image ref =
                        reference_resample(src.cview(), out.first, out.second, f, wrap);
                    for (int level : {0, 1, 2}) {
                        detail::set_row_kernel_level(level);
                        for (int threads : {1, 2, 3}) {
                            Image got(out.first, out.second, channels);
                            resample(src.cview(), got.view(), f, wrap, wrap,
                                     Executor(threads));
                            ASSERT_TRUE(same_bits(got, ref))
                                << to_string(f) << " " << to_string(wrap) << " " << in.first
                                << "x" << in.second << "x" << channels << " level " << level
                                << " threads " << threads;
                        }
                    }
                }
        }
}

TEST(FilterKernels, UniformRunCoversTheInteriorOfA2to1Reduction) {
    for (auto f : all_filters()) {
        const AxisWeights w = make_axis_weights(256, 128, f, WrapMode::Clamp);
        const int taps = w.count[size_t(w.run_begin)];
        // Only outputs whose taps reach past an edge (radius * 2 input texels) differ.
        const int edge = int(filter_radius(f) + 1);
        EXPECT_LE(w.run_begin, edge) << to_string(f);
        EXPECT_GE(w.run_end, 128 - edge) << to_string(f);
        EXPECT_EQ(w.run_step, 2);
        for (int i = w.run_begin; i < w.run_end; ++i) {
            ASSERT_EQ(w.count[size_t(i)], taps);
            for (int k = 0; k < taps; ++k) {
                const size_t t = size_t(w.first[size_t(i)] + k);
                ASSERT_EQ(w.index[t], 2 * i + w.run_offset + k);
                ASSERT_EQ(w.weight[t], w.weight[size_t(w.first[size_t(w.run_begin)] + k)]);
            }
        }
    }
    // Lanczos3 at 2:1 reads 12 input texels per output.
    EXPECT_EQ(make_axis_weights(64, 32, FilterKind::Lanczos3, WrapMode::Clamp).count[16],
              12);
    // Odd sizes have per-texel weights: no run.
    const AxisWeights odd =
        make_axis_weights(33, 16, FilterKind::Lanczos3, WrapMode::Clamp);
    EXPECT_EQ(odd.run_begin, odd.run_end);
}

TEST(FilterKernels, RowSumTailsAndZeroTapsAtEveryLevel) {
    KernelLevelGuard guard;
    std::vector<float> a(77), b(77), c(77);
    for (size_t k = 0; k < a.size(); ++k) {
        a[k] = float(k) * 0.37f - 3.f;
        b[k] = 1.f / float(k + 1);
        c[k] = float(k % 5) - 2.f;
    }
    const float* rows[] = {a.data(), b.data(), c.data()};
    const float weights[] = {0.3f, -0.45f, 1.15f};
    for (int level : {0, 1, 2}) {
        detail::set_row_kernel_level(level);
        for (size_t len : {size_t(0), size_t(5), size_t(16), size_t(39), size_t(77)}) {
            std::vector<float> got(len + 1, 42.f);
            weighted_row_sum(rows, weights, 3, got.data(), len);
            for (size_t k = 0; k < len; ++k) {
                const float want =
                    weights[0] * a[k] + weights[1] * b[k] + weights[2] * c[k];
                ASSERT_EQ(std::bit_cast<uint32_t>(got[k]), std::bit_cast<uint32_t>(want))
                    << "level " << level << " length " << len << " at " << k;
            }
            EXPECT_EQ(got[len], 42.f) << "wrote past the row";
            weighted_row_sum(rows, weights, 0, got.data(), len);
            for (size_t k = 0; k < len; ++k) ASSERT_EQ(got[k], 0.f);
        }
    }
}

TEST(FilterKernels, StreamingDownsamplerMatchesResampleOnEveryLevel) {
    KernelLevelGuard guard;
    Image src = random_image(70, 46, 4, 9);
    for (auto f :
         {FilterKind::Lanczos3, FilterKind::Kaiser, FilterKind::Box, FilterKind::Mitchell})
        for (auto wrap : {WrapMode::Clamp, WrapMode::Repeat}) {
            const Image ref = reference_resample(src.cview(), 35, 23, f, wrap);
            for (int level : {0, 2}) {
                detail::set_row_kernel_level(level);
                detail::StreamingDownsampler down(70, 46, 4, 35, 23, f, wrap, wrap);
                for (int y = 0; y < 46; y += 5)
                    down.push(src.cview().rows(y, std::min(46, y + 5)), Executor(2));
                ASSERT_TRUE(down.done());
                EXPECT_TRUE(same_bits(down.take(), ref))
                    << to_string(f) << " " << to_string(wrap) << " level " << level;
            }
        }
}

TEST(FilterKernels, LevelNamesFollowTheCap) {
    KernelLevelGuard guard;
    detail::set_row_kernel_level(0);
    EXPECT_STREQ(detail::row_kernel_name(), "scalar");
    detail::set_row_kernel_level(-1);
    const std::string best = detail::row_kernel_name();
    EXPECT_TRUE(best == "scalar" || best == "sse2" || best == "avx2") << best;
}
