// The automatic format choice (texkit/compress/compress.h: bits_per_texel,
// auto_candidates, choose_block_format): it meets its bound, picks a cheaper format
// when the bound is loose and a dearer one when it is tight, BC4 for grey, BC5 for
// normal maps, and is deterministic (also across thread counts).
#include <algorithm>
#include <cmath>

#include "support/test_util.h"
#include "texkit/compress/compress.h"

namespace {

using namespace texkit::compress;

// A photograph-like level: smooth colour with a fine texture, values in [0, 1].
texkit::Image textured(int w, int h, int c) {
    texkit::Image img(w, h, c);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int k = 0; k < c; ++k)
                img.view().at(x, y, k) =
                    0.5f + 0.3f * std::sin(0.13f * float(x) + 0.09f * float(y) + float(k)) +
                    0.05f * std::sin(0.9f * float(x) + 1.3f * float(y * (k + 1)));
    return img;
}

texkit::Result<FormatChoice> choose(const texkit::Image& img, FormatFamily fam,
                                    ErrorBound b, bool normal = false, int threads = 1) {
    texkit::Executor exec(threads);
    const auto cands = auto_candidates(fam, img.channels(), false, false, normal);
    return choose_block_format({img.cview()}, cands, b, Effort::Fast, normal, exec);
}

TEST(AutoFormat, BitsPerTexelAndCandidateOrder) {
    EXPECT_EQ(bits_per_texel(BlockFormat::BC1), 4.0);
    EXPECT_EQ(bits_per_texel(BlockFormat::BC4), 4.0);
    EXPECT_EQ(bits_per_texel(BlockFormat::BC7), 8.0);
    EXPECT_EQ(bits_per_texel(BlockFormat::ASTC_4x4), 8.0);
    EXPECT_NEAR(bits_per_texel(BlockFormat::ASTC_12x12_SRGB), 128.0 / 144.0, 1e-12);
    const auto astc = auto_candidates(FormatFamily::ASTC, 3, true, false, false);
    ASSERT_EQ(astc.size(), size_t(kAstcBlockSizes));
    EXPECT_EQ(astc.front(), BlockFormat::ASTC_12x12_SRGB);
    EXPECT_EQ(astc.back(), BlockFormat::ASTC_4x4_SRGB);
    for (size_t i = 1; i < astc.size(); ++i) {
        EXPECT_LT(bits_per_texel(astc[i - 1]), bits_per_texel(astc[i]));
        EXPECT_TRUE(block_is_srgb(astc[i]));
    }
    const auto hdr = auto_candidates(FormatFamily::ASTC, 4, false, true, false);
    EXPECT_EQ(hdr.front(), BlockFormat::ASTC_12x12_HDR);
    using V = std::vector<BlockFormat>;
    EXPECT_EQ(auto_candidates(FormatFamily::BC, 1, false, false, false),
              V{BlockFormat::BC4});
    EXPECT_EQ(auto_candidates(FormatFamily::BC, 3, false, false, true),
              V{BlockFormat::BC5});
    EXPECT_EQ(auto_candidates(FormatFamily::BC, 3, false, true, false),
              V{BlockFormat::BC6H});
    EXPECT_TRUE(auto_candidates(FormatFamily::BC, 4, false, true, false).empty());
    const V rgba = auto_candidates(FormatFamily::BC, 4, false, false, false);
    ASSERT_GE(rgba.size(), 2u);
    EXPECT_EQ(rgba[0], BlockFormat::BC1A);
    EXPECT_EQ(rgba[1], BlockFormat::BC3);
}

TEST(AutoFormat, LooseBoundCheaperTightBoundDearerAndMeetsIt) {
    const texkit::Image img = textured(48, 40, 3);
    for (FormatFamily fam : {FormatFamily::BC, FormatFamily::ASTC}) {
        SCOPED_TRACE(fam == FormatFamily::BC ? "bc" : "astc");
        auto loose = choose(img, fam, {0, 40.0, 0});  // RMSE 40 of 255: anything meets
        auto tight = choose(img, fam, {0, 6.0, 0});
        ASSERT_TRUE(loose.ok() && tight.ok());
        ASSERT_TRUE(loose->format && tight->format);
        const auto cands = auto_candidates(fam, 3, false, false, false);
        EXPECT_EQ(*loose->format, cands.front());  // the cheapest candidate
        EXPECT_GT(bits_per_texel(*tight->format), bits_per_texel(*loose->format));
        for (const auto* c : {&loose.value(), &tight.value()}) {
            // The chosen trial meets the bound; the next cheaper candidate was tried
            // and does not.
            const FormatTrial* chosen = nullptr;
            for (const FormatTrial& t : c->trials) {
                EXPECT_EQ(t.meets, t.error.rmse <= (c == &tight.value() ? 6.0 : 40.0));
                if (t.format == *c->format) chosen = &t;
            }
            ASSERT_NE(chosen, nullptr);
            EXPECT_TRUE(chosen->meets);
            const auto at = std::find(cands.begin(), cands.end(), *c->format);
            if (at != cands.begin()) {
                bool tried_cheaper = false;
                for (const FormatTrial& t : c->trials)
                    if (t.format == *(at - 1)) tried_cheaper = !t.meets;
                EXPECT_TRUE(tried_cheaper);
            }
        }
        // The blocks handed back are those encode_level writes for the choice.
        std::vector<uint8_t> again;
        texkit::Executor exec(1);
        ASSERT_TRUE(encode_level(img.cview(), *tight->format, Effort::Fast, exec, &again));
        ASSERT_EQ(tight->blocks.size(), 1u);
        EXPECT_EQ(tight->blocks[0], again);
    }
}

TEST(AutoFormat, PsnrBoundAndNoneMet) {
    const texkit::Image img = textured(32, 32, 4);
    auto c = choose(img, FormatFamily::BC, {25.0, 0, 0});
    ASSERT_TRUE(c.ok());
    ASSERT_TRUE(c->format);
    for (const FormatTrial& t : c->trials)
        if (t.format == *c->format) {
            EXPECT_GE(t.error.psnr, 25.0);
        }
    // 90 dB is out of reach of every block format: none chosen, no blocks.
    c = choose(img, FormatFamily::BC, {90.0, 0, 0});
    ASSERT_TRUE(c.ok());
    EXPECT_FALSE(c->format);
    EXPECT_TRUE(c->blocks.empty());
    EXPECT_FALSE(c->trials.empty());
    // Both bounds must hold: a loose PSNR with an impossible RMSE meets nothing.
    c = choose(img, FormatFamily::BC, {10.0, 0.01, 0});
    ASSERT_TRUE(c.ok());
    EXPECT_FALSE(c->format);
    // No bound at all is refused.
    EXPECT_EQ(choose(img, FormatFamily::BC, {}).status().code(),
              texkit::ErrorCode::InvalidArgument);
}

TEST(AutoFormat, GreyBc4NormalMapsBc5ByAngle) {
    texkit::Image grey = textured(24, 24, 1);
    auto g = choose(grey, FormatFamily::BC, {30.0, 0, 0});
    ASSERT_TRUE(g.ok() && g->format);
    EXPECT_EQ(*g->format, BlockFormat::BC4);
    texkit::Image n(24, 24, 3);
    for (int y = 0; y < 24; ++y)
        for (int x = 0; x < 24; ++x) {
            const float nx = 0.4f * std::sin(0.4f * float(x)),
                        ny = 0.3f * std::cos(0.5f * float(y));
            const float nz = std::sqrt(1.f - nx * nx - ny * ny);
            n.view().at(x, y, 0) = 0.5f * nx + 0.5f;
            n.view().at(x, y, 1) = 0.5f * ny + 0.5f;
            n.view().at(x, y, 2) = 0.5f * nz + 0.5f;
        }
    auto nm = choose(n, FormatFamily::BC, {0, 0, 3.0}, true);
    ASSERT_TRUE(nm.ok() && nm->format);
    EXPECT_EQ(*nm->format, BlockFormat::BC5);
    EXPECT_LE(nm->trials.back().error.mean_angle_deg, 3.0);
    EXPECT_GT(nm->trials.back().error.mean_angle_deg, 0.0);
    // ASTC normal maps are measured by angle too, and a tighter angle costs more bits.
    auto a1 = choose(n, FormatFamily::ASTC, {0, 0, 3.0}, true);
    auto a2 = choose(n, FormatFamily::ASTC, {0, 0, 1.5}, true);
    ASSERT_TRUE(a1.ok() && a2.ok() && a1->format && a2->format);
    EXPECT_LE(bits_per_texel(*a1->format), bits_per_texel(*a2->format));
}

TEST(AutoFormat, DeterministicForAnyThreadCount) {
    const texkit::Image img = textured(40, 36, 3);
    auto a = choose(img, FormatFamily::ASTC, {32.0, 0, 0}, false, 1);
    auto b = choose(img, FormatFamily::ASTC, {32.0, 0, 0}, false, 2);
    ASSERT_TRUE(a.ok() && b.ok());
    ASSERT_EQ(a->format.has_value(), b->format.has_value());
    if (a->format) {
        EXPECT_EQ(*a->format, *b->format);
    }
    ASSERT_EQ(a->trials.size(), b->trials.size());
    for (size_t i = 0; i < a->trials.size(); ++i) {
        EXPECT_EQ(a->trials[i].format, b->trials[i].format);
        EXPECT_EQ(a->trials[i].error.rmse, b->trials[i].error.rmse);
    }
    EXPECT_EQ(a->blocks, b->blocks);
}

TEST(AutoFormat, CubeFacesArePooled) {
    // Six faces, one of them much harder: the pooled RMSE is the root of the mean
    // squared error, so it lies between the easy faces' and the hard face's.
    std::vector<texkit::Image> faces;
    for (int f = 0; f < 6; ++f) {
        texkit::Image img(16, 16, 3);
        for (size_t i = 0; i < img.size(); ++i) img.data()[i] = 1.f;  // exact in BC1
        faces.push_back(std::move(img));
    }
    faces[2] = textured(16, 16, 3);
    std::vector<texkit::ConstImageView> views;
    for (const auto& f : faces) views.push_back(f.cview());
    texkit::Executor exec(1);
    auto c = choose_block_format(views, {BlockFormat::BC1}, {0, 1000.0, 0}, Effort::Fast,
                                 false, exec);
    ASSERT_TRUE(c.ok() && c->format);
    ASSERT_EQ(c->blocks.size(), 6u);
    std::vector<uint8_t> bytes;
    ASSERT_TRUE(encode_level(views[2], BlockFormat::BC1, Effort::Fast, exec, &bytes));
    auto dec = decode_level(bytes.data(), bytes.size(), 16, 16, BlockFormat::BC1, exec);
    ASSERT_TRUE(dec.ok());
    const LevelError hard =
        measure_level_error(views[2], dec->cview(), BlockFormat::BC1, false, exec);
    ASSERT_GT(hard.rmse, 0.0);
    EXPECT_NEAR(c->trials[0].error.rmse, hard.rmse / std::sqrt(6.0), 1e-9);
    EXPECT_EQ(c->trials[0].error.max_error, hard.max_error);
}

}  // namespace
