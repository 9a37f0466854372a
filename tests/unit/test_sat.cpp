// Summed-area tables: every rectangle's average equals brute force (double) within
// 1e-6 of the value range, for 8-bit and float data, up to 16384^2.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

#include "support/test_util.h"
#include "texkit/mip/sat.h"

using namespace texkit;
using namespace texkit_test;

namespace {

double brute_mean(ConstImageView img, int x0, int y0, int x1, int y1, int c) {
    double s = 0;
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) s += img.at(x, y, c);
    return s / (double(x1 - x0) * double(y1 - y0));
}

double channel_range(ConstImageView img, int c) {
    double lo = 1e300, hi = -1e300;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            lo = std::min(lo, double(img.at(x, y, c)));
            hi = std::max(hi, double(img.at(x, y, c)));
        }
    return hi - lo;
}

Image random_8bit(int w, int h, int c, unsigned seed) {
    Image img(w, h, c);
    std::mt19937 rng(seed);
    for (size_t i = 0; i < img.size(); ++i) img.data()[i] = float(rng() % 256) / 255.f;
    return img;
}

}  // namespace

TEST(Sat, EveryRectangleOfA8BitImageMatchesBruteForce) {
    // 37 x 29 crosses the 16-texel blocks in both directions; all 3 channels.
    const Image img = random_8bit(37, 29, 3, 7);
    Executor exec(2);
    auto sat = SummedAreaTable::build(img.cview(), exec);
    ASSERT_TRUE(sat.ok()) << sat.error().message;
    double worst = 0;
    double out[3];
    for (int y0 = 0; y0 < 29; ++y0)
        for (int y1 = y0 + 1; y1 <= 29; y1 += 3)
            for (int x0 = 0; x0 < 37; x0 += 2)
                for (int x1 = x0 + 1; x1 <= 37; ++x1) {
                    ASSERT_TRUE(sat->box_average(x0, y0, x1, y1, out).ok());
                    for (int c = 0; c < 3; ++c)
                        worst = std::max(
                            worst,
                            std::fabs(out[c] - brute_mean(img.cview(), x0, y0, x1, y1, c)));
                }
    EXPECT_LT(worst, 1e-6);  // range is <= 1
}

TEST(Sat, FloatHdrDataWithinRangeTolerance) {
    Image img = random_image(50, 41, 2, 3, -5.f, 1000.f);
    img.at(13, 17, 0) = 65504.f;  // a spike widens the range of channel 0
    Executor exec(1);
    auto sat = SummedAreaTable::build(img.cview(), exec);
    ASSERT_TRUE(sat.ok());
    std::mt19937 rng(5);
    double out[2];
    for (int k = 0; k < 3000; ++k) {
        int x0 = int(rng() % 50), x1 = int(rng() % 50), y0 = int(rng() % 41),
            y1 = int(rng() % 41);
        if (x0 > x1) std::swap(x0, x1);
        if (y0 > y1) std::swap(y0, y1);
        ++x1, ++y1;
        ASSERT_TRUE(sat->box_average(x0, y0, x1, y1, out).ok());
        for (int c = 0; c < 2; ++c)
            ASSERT_NEAR(out[c], brute_mean(img.cview(), x0, y0, x1, y1, c),
                        1e-6 * channel_range(img.cview(), c))
                << x0 << "," << y0 << "," << x1 << "," << y1 << " c" << c;
    }
}

TEST(Sat, ConstantImageIsExact) {
    Image img(33, 18, 1);
    for (size_t i = 0; i < img.size(); ++i) img.data()[i] = 0.3f;
    auto sat = SummedAreaTable::build(img.cview(), Executor(1));
    ASSERT_TRUE(sat.ok());
    double v;
    ASSERT_TRUE(sat->box_average(0, 0, 33, 18, &v).ok());
    EXPECT_EQ(v, double(0.3f));
    ASSERT_TRUE(sat->box_average(32, 17, 33, 18, &v).ok());
    EXPECT_EQ(v, double(0.3f));
}

TEST(Sat, ResultIsIndependentOfThreadCount) {
    const Image img = random_image(70, 90, 1, 11);
    auto a = SummedAreaTable::build(img.cview(), Executor(1));
    auto b = SummedAreaTable::build(img.cview(), Executor(2));
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_TRUE(std::equal(a->local(), a->local() + a->local_size(), b->local()));
    EXPECT_EQ(a->prefix(70, 90, 0), b->prefix(70, 90, 0));
}

TEST(Sat, FromLocalRebuildsTheSameTableAndTexels) {
    const Image img = random_image(45, 20, 3, 2, -1.f, 4.f);
    auto a = SummedAreaTable::build(img.cview(), Executor(1));
    ASSERT_TRUE(a.ok());
    const std::vector<uint32_t> loc(a->local(), a->local() + a->local_size());
    auto b = SummedAreaTable::from_local(45, 20, 3, loc, a->offsets(), a->scales());
    ASSERT_TRUE(b.ok()) << b.error().message;
    for (int y = 0; y <= 20; ++y)
        for (int x = 0; x <= 45; ++x)
            for (int c = 0; c < 3; ++c) ASSERT_EQ(a->prefix(x, y, c), b->prefix(x, y, c));
    const Image t = b->texels();
    for (size_t i = 0; i < t.size(); ++i) EXPECT_NEAR(t.data()[i], img.data()[i], 5e-7 * 5);
    // Sizes that disagree, or a local value no block can hold, are refused.
    EXPECT_FALSE(
        SummedAreaTable::from_local(44, 20, 3, loc, a->offsets(), a->scales()).ok());
    std::vector<uint32_t> bad = loc;
    bad[0] = 0xffffffffu;
    EXPECT_FALSE(
        SummedAreaTable::from_local(45, 20, 3, bad, a->offsets(), a->scales()).ok());
}

TEST(Sat, RefusesNonFiniteTexelsAndBadBoxes) {
    Image img = random_image(8, 8, 1, 1);
    img.at(3, 4, 0) = std::nanf("");
    auto sat = SummedAreaTable::build(img.cview(), Executor(1));
    ASSERT_FALSE(sat.ok());
    EXPECT_EQ(sat.error().code, ErrorCode::NonFiniteData);
    img.at(3, 4, 0) = 0.5f;
    auto ok = SummedAreaTable::build(img.cview(), Executor(1));
    ASSERT_TRUE(ok.ok());
    double v;
    EXPECT_EQ(ok->box_average(2, 2, 2, 5, &v).code(), ErrorCode::InvalidArgument);  // empty
    EXPECT_EQ(ok->box_average(0, 0, 9, 8, &v).code(),
              ErrorCode::InvalidArgument);  // outside
    EXPECT_EQ(ok->box_average(-1, 0, 3, 3, &v).code(), ErrorCode::InvalidArgument);
}

// The hard case of REFERENCE.md: 1 x 1 boxes at the far corner of 16384^2 random 8-bit
// data (float32 prefix sums are off by ~0.5 there), and large boxes checked against
// double brute force. One channel to keep it to ~1 GiB and a few seconds.
TEST(Sat, Exact16384SquaredSmallAndLargeBoxes) {
    constexpr int N = 16384;
    Image img(N, N, 1);
    Executor exec(2);
    exec.parallel_for(0, N, 64, [&](size_t y0, size_t y1) {
        for (size_t y = y0; y < y1; ++y) {
            uint32_t h = uint32_t(y) * 2654435761u + 12345u;
            float* r = img.view().row(int(y));
            for (int x = 0; x < N; ++x) {
                h ^= h << 13, h ^= h >> 17, h ^= h << 5;
                r[x] = float(h & 255u) / 255.f;
            }
        }
    });
    auto sat = SummedAreaTable::build(img.cview(), exec);
    ASSERT_TRUE(sat.ok()) << sat.error().message;
    const double range = 1.0;
    struct Box {
        int x0, y0, x1, y1;
    };
    const Box small[] = {{N - 1, N - 1, N, N},         {N - 2, N - 1, N - 1, N},
                         {N - 3, N - 5, N, N},         {N - 33, N - 17, N - 1, N - 2},
                         {N - 100, N - 77, N - 13, N}, {8191, 8190, 8193, 8193}};
    double v;
    for (const Box& b : small) {
        ASSERT_TRUE(sat->box_average(b.x0, b.y0, b.x1, b.y1, &v).ok());
        EXPECT_NEAR(v, brute_mean(img.cview(), b.x0, b.y0, b.x1, b.y1, 0), 1e-6 * range)
            << b.x0 << "," << b.y0;
    }
    const Box large[] = {{0, 0, N, N}, {1, 3, N - 1, N}, {5000, 17, N, 12000}};
    for (const Box& b : large) {
        // Brute force in double, rows in parallel, combined in order.
        const double sum = exec.parallel_reduce(
            size_t(b.y0), size_t(b.y1), 256, 0.0,
            [&](size_t y0, size_t y1) {
                double s = 0;
                for (size_t y = y0; y < y1; ++y) {
                    const float* r = img.cview().row(int(y));
                    double rs = 0;
                    for (int x = b.x0; x < b.x1; ++x) rs += r[x];
                    s += rs;
                }
                return s;
            },
            [](double a, double c) { return a + c; });
        ASSERT_TRUE(sat->box_average(b.x0, b.y0, b.x1, b.y1, &v).ok());
        EXPECT_NEAR(v, sum / (double(b.x1 - b.x0) * double(b.y1 - b.y0)), 1e-6 * range);
    }
}
