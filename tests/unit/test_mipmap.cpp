// Mip chains: floor-rule sizes, mean preservation, symmetry (no half-texel shift),
// alpha handling, normal renormalisation, NaN detection/repair, and the streaming
// level-1 builder against the in-memory resampler.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "mip/mip_stream.h"
#include "support/test_util.h"
#include "texkit/mip/mipmap.h"

using namespace texkit;
using texkit_test::image_mean;
using texkit_test::random_image;

TEST(Mipmap, LevelSizesFollowTheFloorRule) {
    EXPECT_EQ(mip_level_count(1, 1), 1);
    EXPECT_EQ(mip_level_count(57, 43), 6);
    EXPECT_EQ(mip_level_count(1, 9), 4);
    EXPECT_EQ(mip_level_count(16384, 16384), 15);
    const int expect[][2] = {{57, 43}, {28, 21}, {14, 10}, {7, 5}, {3, 2}, {1, 1}};
    for (int l = 0; l < 6; ++l) {
        EXPECT_EQ(mip_level_size(57, 43, l).width, expect[l][0]);
        EXPECT_EQ(mip_level_size(57, 43, l).height, expect[l][1]);
    }
    EXPECT_EQ(mip_level_size(1, 9, 3).width, 1);
    EXPECT_EQ(mip_level_size(1, 9, 3).height, 1);
}

TEST(Mipmap, BoxChainKeepsTheMeanAtEveryLevelForOddSizes) {
    for (auto [w, h] : {std::pair{57, 43}, {1, 13}, {13, 1}, {2, 2}, {3, 3}, {64, 31}}) {
        Image img = random_image(w, h, 2, unsigned(w * 100 + h));
        const double m0 = image_mean(img.cview(), 0), m1 = image_mean(img.cview(), 1);
        MipmapOptions o;
        for (auto wrap : {WrapMode::Clamp, WrapMode::Repeat, WrapMode::Black}) {
            o.wrap_s = o.wrap_t = wrap;
            auto chain = build_mip_chain(img.cview(), o, Executor(2));
            ASSERT_TRUE(chain);
            ASSERT_EQ(int(chain->size()) + 1, mip_level_count(w, h));
            for (const auto& lvl : chain.value()) {
                EXPECT_NEAR(image_mean(lvl.cview(), 0), m0, 1e-6) << w << "x" << h;
                EXPECT_NEAR(image_mean(lvl.cview(), 1), m1, 1e-6) << w << "x" << h;
            }
        }
    }
}

TEST(Mipmap, SymmetricImageStaysSymmetricNoHalfTexelShift) {
    // Mirror-symmetric left-right and top-bottom: any shift would break the symmetry.
    const int w = 45, h = 27;
    Image img(w, h, 1);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double dx = x + 0.5 - w / 2.0, dy = y + 0.5 - h / 2.0;
            img.at(x, y, 0) =
                float(std::cos(dx * 0.4) * std::cos(dy * 0.3) + 0.01 * dx * dx);
        }
    for (auto f : all_filters()) {
        MipmapOptions o;
        o.filter = f;
        auto chain = build_mip_chain(img.cview(), o, Executor(1));
        ASSERT_TRUE(chain);
        for (const auto& lvl : chain.value())
            for (int y = 0; y < lvl.height(); ++y)
                for (int x = 0; x < lvl.width(); ++x) {
                    EXPECT_NEAR(lvl.at(x, y, 0), lvl.at(lvl.width() - 1 - x, y, 0), 1e-5)
                        << to_string(f) << " level " << lvl.width();
                    EXPECT_NEAR(lvl.at(x, y, 0), lvl.at(x, lvl.height() - 1 - y, 0), 1e-5)
                        << to_string(f);
                }
    }
}

TEST(Mipmap, StraightAlphaIsPremultipliedSoHiddenColourDoesNotBleed) {
    // Left column opaque red, right column fully transparent green: the level-1 texel
    // must be pure red at alpha 0.5 (a straight average would give yellow).
    Image img(2, 2, 4);
    for (int y = 0; y < 2; ++y) {
        float* l = img.view().pixel(0, y);
        float* r = img.view().pixel(1, y);
        l[0] = 1, l[1] = 0, l[2] = 0, l[3] = 1;
        r[0] = 0, r[1] = 1, r[2] = 0, r[3] = 0;
    }
    MipmapOptions o;
    o.alpha_channel = 3;
    auto chain = build_mip_chain(img.cview(), o, Executor(1));
    ASSERT_TRUE(chain);
    const Image& l1 = chain.value()[0];
    EXPECT_NEAR(l1.at(0, 0, 0), 1.f, 1e-6);
    EXPECT_NEAR(l1.at(0, 0, 1), 0.f, 1e-6);
    EXPECT_NEAR(l1.at(0, 0, 3), 0.5f, 1e-6);
    // Without premultiplication the hidden green leaks in.
    o.premultiply = false;
    auto naive = build_mip_chain(img.cview(), o, Executor(1));
    EXPECT_NEAR(naive.value()[0].at(0, 0, 1), 0.5f, 1e-6);
}

TEST(Mipmap, AlphaCoverageIsPreservedPerLevel) {
    // A cutout with soft edges (alpha a smooth field, 25-35% above the cutoff): plain
    // filtering changes the coverage at cutoff 0.7 in small mips; coverage mode keeps it.
    Image img(64, 64, 4);
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            img.at(x, y, 0) = 1.f;
            const double a = 0.5 + 0.5 * std::sin(0.9 * x) * std::sin(0.7 * y);
            img.at(x, y, 3) = float(a * a);
        }
    const double c0 = alpha_coverage(img.cview(), 3, 0.7f);
    MipmapOptions o;
    o.alpha_channel = 3;
    auto plain = build_mip_chain(img.cview(), o, Executor(1));
    o.alpha_coverage_cutoff = 0.7f;
    auto kept = build_mip_chain(img.cview(), o, Executor(1));
    ASSERT_TRUE(plain && kept);
    for (size_t l = 0; l + 2 < kept->size(); ++l) {  // levels with >= 4x4 texels
        const Image& k = kept.value()[l];
        const double tol = 1.5 / double(k.cview().pixel_count()) + 0.02;
        EXPECT_NEAR(alpha_coverage(k.cview(), 3, 0.7f), c0, tol) << "level " << l + 1;
    }
    EXPECT_LT(alpha_coverage(plain.value()[2].cview(), 3, 0.7f), 0.5 * c0);
}

TEST(Mipmap, NormalMapLevelsAreRenormalised) {
    Image img(16, 16, 3);
    std::mt19937 rng(2);
    std::normal_distribution<float> d(0.f, 0.5f);
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) {
            float n[3] = {d(rng), d(rng), 1.f};
            const float len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            for (int c = 0; c < 3; ++c) img.at(x, y, c) = n[c] / len;
        }
    MipmapOptions o;
    o.normal_map = true;
    auto chain = build_mip_chain(img.cview(), o, Executor(1));
    ASSERT_TRUE(chain);
    for (const auto& lvl : chain.value())
        for (int y = 0; y < lvl.height(); ++y)
            for (int x = 0; x < lvl.width(); ++x) {
                const float* p = lvl.cview().pixel(x, y);
                EXPECT_NEAR(p[0] * p[0] + p[1] * p[1] + p[2] * p[2], 1.f, 1e-5);
            }
}

TEST(Mipmap, NonFiniteValuesAreFoundAndRepaired) {
    Image img(5, 4, 2);
    for (size_t i = 0; i < img.size(); ++i) img.data()[i] = 1.f;
    img.at(3, 1, 1) = std::numeric_limits<float>::quiet_NaN();
    img.at(0, 2, 0) = std::numeric_limits<float>::infinity();
    const NonFiniteStats s = find_nonfinite(img.cview(), Executor(2));
    EXPECT_EQ(s.count, 2u);
    EXPECT_EQ(s.first_x, 3);
    EXPECT_EQ(s.first_y, 1);
    EXPECT_EQ(s.first_channel, 1);
    Image nb = Image::copy_of(img.cview());
    repair_nonfinite(nb.view(), NanPolicy::Neighbors, Executor(1));
    EXPECT_EQ(nb.at(3, 1, 1), 1.f);
    EXPECT_EQ(nb.at(0, 2, 0), 1.f);
    repair_nonfinite(img.view(), NanPolicy::Black, Executor(1));
    EXPECT_EQ(img.at(3, 1, 1), 0.f);
    EXPECT_EQ(find_nonfinite(img.cview(), Executor(1)).count, 0u);
}

TEST(Mipmap, StreamingLevelOneEqualsInMemoryResample) {
    // The file pipeline builds level 1 from strips of rows; it must match resample()
    // exactly for every filter, wrap and odd size, whatever the strip height.
    for (auto f : all_filters())
        for (auto wrap :
             {WrapMode::Clamp, WrapMode::Repeat, WrapMode::Mirror, WrapMode::Black})
            for (auto [w, h] : {std::pair{37, 29}, {8, 3}, {5, 1}, {16, 12}}) {
                Image src = random_image(w, h, 3, unsigned(w + h));
                const LevelSize l1 = mip_level_size(w, h, 1);
                Image ref(l1.width, l1.height, 3);
                resample(src.cview(), ref.view(), f, wrap, wrap, Executor(1));
                for (int strip : {1, 4, 64}) {
                    detail::StreamingDownsampler down(w, h, 3, l1.width, l1.height, f, wrap,
                                                      wrap);
                    for (int y = 0; y < h; y += strip)
                        down.push(src.cview().rows(y, std::min(h, y + strip)), Executor(2));
                    ASSERT_TRUE(down.done());
                    if (h > 20 && strip < 8) {
                        EXPECT_LT(down.peak_rows_held(), size_t(h));
                    }
                    Image got = down.take();
                    for (size_t i = 0; i < ref.size(); ++i)
                        ASSERT_EQ(got.data()[i], ref.data()[i])
                            << to_string(f) << " " << to_string(wrap) << " " << w << "x"
                            << h << " strip " << strip;
                }
            }
}
