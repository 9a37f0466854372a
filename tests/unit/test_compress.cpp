// BC1/BC1A/BC3/BC4/BC5 block codecs (compress/block_codec.h) on tiny hand-made blocks,
// decoders against palette values computed by hand from the Khronos Data Format
// Specification 1.3, and the image-level API (texkit/compress/compress.h).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "compress/block_codec.h"
#include "support/test_util.h"
#include "texkit/compress/compress.h"

namespace {

using namespace texkit::compress;

uint16_t texkit_test_load_u16(const uint8_t* p) {
    return uint16_t(p[0] | p[1] << 8);
}

int expand5(int v) {
    return v << 3 | v >> 2;
}
int expand6(int v) {
    return v << 2 | v >> 4;
}

void solid(uint8_t px[16][4], int r, int g, int b, int a = 255) {
    for (int i = 0; i < 16; ++i)
        px[i][0] = uint8_t(r), px[i][1] = uint8_t(g), px[i][2] = uint8_t(b),
        px[i][3] = uint8_t(a);
}

int sq_error_rgb(const uint8_t a[16][4], const uint8_t b[16][4]) {
    int e = 0;
    for (int i = 0; i < 16; ++i)
        for (int c = 0; c < 3; ++c) e += (a[i][c] - b[i][c]) * (a[i][c] - b[i][c]);
    return e;
}

TEST(CompressBc1, DecoderMatchesHandComputedPalettes) {
    // 4-colour mode: c0 = pure red 0xF800 > c1 = pure blue 0x001F; indices 0,1,2,3,...
    const uint8_t four[8] = {0x00, 0xF8, 0x1F, 0x00, 0xE4, 0xE4, 0xE4, 0xE4};
    uint8_t px[16][4];
    decode_bc1_block(four, px);
    const int expect4[4][4] = {{255, 0, 0, 255},
                               {0, 0, 255, 255},
                               {170, 0, 85, 255},  // (2*255 + 0) / 3, (0 + 255) / 3
                               {85, 0, 170, 255}};
    for (int i = 0; i < 16; ++i)
        for (int c = 0; c < 4; ++c) EXPECT_EQ(px[i][c], expect4[i % 4][c]) << i << " " << c;
    // 3-colour mode: c0 = blue < c1 = red: entry 2 = (c0 + c1) / 2, entry 3 transparent.
    const uint8_t three[8] = {0x1F, 0x00, 0x00, 0xF8, 0xE4, 0xE4, 0xE4, 0xE4};
    decode_bc1_block(three, px);
    const int expect3[4][4] = {
        {0, 0, 255, 255}, {255, 0, 0, 255}, {127, 0, 127, 255}, {0, 0, 0, 0}};
    for (int i = 0; i < 16; ++i)
        for (int c = 0; c < 4; ++c) EXPECT_EQ(px[i][c], expect3[i % 4][c]) << i << " " << c;
    // BC3's colour half is always 4-colour: the same bytes decode to interpolants.
    uint8_t bc3[16] = {255, 255, 0, 0, 0, 0, 0, 0};
    std::memcpy(bc3 + 8, three, 8);
    decode_bc3_block(bc3, px);
    EXPECT_EQ(px[3][0], (255 * 2 + 0) / 3);  // entry 3 = (c0 + 2 c1) / 3 with c1 red
    EXPECT_EQ(px[3][2], (255 + 0) / 3);
    EXPECT_EQ(px[3][3], 255);
}

TEST(CompressBc1, RepresentableSolidColoursRoundTripExactly) {
    for (int r = 0; r < 32; r += 3)
        for (int g = 0; g < 64; g += 5)
            for (int b = 0; b < 32; b += 7)
                for (Effort e : {Effort::Fast, Effort::Normal, Effort::Max}) {
                    uint8_t px[16][4], dec[16][4], blk[8];
                    solid(px, expand5(r), expand6(g), expand5(b));
                    encode_bc1_block(px, false, e, blk);
                    decode_bc1_block(blk, dec);
                    for (int i = 0; i < 16; ++i)
                        for (int c = 0; c < 4; ++c) ASSERT_EQ(dec[i][c], px[i][c]);
                }
}

TEST(CompressBc1, AnySolidColourIsWithinTheInterpolantStep) {
    // Entry 2 of the palette reaches every 8-bit value within 2 steps (5-bit channels:
    // expanded endpoints are ~8 apart, thirds of that are < 3).
    for (int v = 0; v < 256; ++v) {
        uint8_t px[16][4], dec[16][4], blk[8];
        solid(px, v, 255 - v, (v * 7) & 255);
        encode_bc1_block(px, false, Effort::Normal, blk);
        decode_bc1_block(blk, dec);
        for (int c = 0; c < 3; ++c) EXPECT_LE(std::abs(dec[5][c] - px[5][c]), 2) << v;
        EXPECT_EQ(dec[5][3], 255);
    }
}

TEST(CompressBc1, PunchThroughAlphaHoles) {
    uint8_t px[16][4], dec[16][4], blk[8];
    for (int i = 0; i < 16; ++i) {
        px[i][0] = uint8_t(16 * i), px[i][1] = uint8_t(255 - 16 * i), px[i][2] = 40;
        px[i][3] = (i % 5 == 0) ? 0 : (i % 7 == 0 ? 127 : 255);  // 127 < 128: a hole too
    }
    encode_bc1_block(px, true, Effort::Normal, blk);
    decode_bc1_block(blk, dec);
    EXPECT_LE(texkit_test_load_u16(blk), texkit_test_load_u16(blk + 2)) << "3-colour mode";
    for (int i = 0; i < 16; ++i) {
        const bool hole = px[i][3] < 128;
        EXPECT_EQ(dec[i][3], hole ? 0 : 255) << i;
        if (hole) {
            EXPECT_EQ(dec[i][0] + dec[i][1] + dec[i][2], 0);
        }
    }
    // All transparent, and no holes: the 4-colour mode and opaque output.
    solid(px, 10, 20, 30, 0);
    encode_bc1_block(px, true, Effort::Fast, blk);
    decode_bc1_block(blk, dec);
    for (int i = 0; i < 16; ++i) EXPECT_EQ(dec[i][3], 0);
    // Without punch-through, alpha is ignored and the block decodes opaque.
    encode_bc1_block(px, false, Effort::Fast, blk);
    decode_bc1_block(blk, dec);
    for (int i = 0; i < 16; ++i) EXPECT_EQ(dec[i][3], 255);
}

TEST(CompressBc1, GradientErrorBoundAndEffortOrder) {
    // A two-colour ramp along a line lies on the palette's line: small error.
    uint8_t px[16][4], dec[16][4], blk[8];
    for (int i = 0; i < 16; ++i) {
        const int t = i * 17;  // 0..255
        px[i][0] = uint8_t(t), px[i][1] = uint8_t(t / 2 + 64), px[i][2] = uint8_t(255 - t);
        px[i][3] = 255;
    }
    int err[3];
    for (int e = 0; e < 3; ++e) {
        encode_bc1_block(px, false, Effort(e), blk);
        decode_bc1_block(blk, dec);
        err[e] = sq_error_rgb(px, dec);
    }
    EXPECT_LE(err[2], err[1]);
    EXPECT_LE(err[1], err[0]);
    // 4 palette entries for 16 ramp steps: each texel is within ~1/6 of the range of
    // an entry, the RMS per channel well under 30 / 255.
    EXPECT_LT(std::sqrt(err[1] / 48.0), 30.0);
    // Summed over random blocks, more effort never does worse.
    std::mt19937 rng(7);
    long total[3] = {};
    for (int n = 0; n < 200; ++n) {
        for (auto& p : px)
            for (int c = 0; c < 4; ++c) p[c] = uint8_t(rng() & 255);
        for (int e = 0; e < 3; ++e) {
            encode_bc1_block(px, false, Effort(e), blk);
            decode_bc1_block(blk, dec);
            total[e] += sq_error_rgb(px, dec);
        }
    }
    EXPECT_LE(total[2], total[1]);
    EXPECT_LE(total[1], total[0]);
}

TEST(CompressBc1, BlocksOfOnePalettesEntriesAreFoundExactly) {
    // Texels that are the decoded 4-colour palette of some endpoint pair, in any
    // arrangement and with any entries missing except both ends' neighbours: the
    // cluster fit's split (texels sorted along the axis) recovers the endpoints, so Max
    // (every split) reproduces the block exactly. Normal skips the fit on blocks already
    // within squared error 8 per texel and scores fewer splits: nearly always exact
    // (at least 85%); Fast (extremes only) about half the time.
    std::mt19937 rng(5);
    int exact[3] = {}, blocks = 0;
    for (int n = 0; n < 300; ++n) {
        uint16_t p0 = uint16_t(rng()), p1 = uint16_t(rng());
        if (p0 == p1) continue;
        if (p0 < p1) std::swap(p0, p1);
        uint8_t src[8] = {uint8_t(p0), uint8_t(p0 >> 8), uint8_t(p1), uint8_t(p1 >> 8)};
        // indices 2 and 3 (the inner entries) always present, 0 and 1 only sometimes
        uint32_t bits = 0;
        for (int i = 0; i < 16; ++i) {
            uint32_t e = i < 2 ? 2 + uint32_t(i) : rng() % 4;
            if (n % 2 && e < 2) e = 2;  // half the blocks: inner entries only
            bits |= e << (2 * i);
        }
        for (int k = 0; k < 4; ++k) src[4 + k] = uint8_t(bits >> (8 * k));
        uint8_t px[16][4], dec[16][4], blk[8];
        decode_bc1_block(src, px);
        ++blocks;
        for (int e = 0; e < 3; ++e) {
            encode_bc1_block(px, false, Effort(e), blk);
            decode_bc1_block(blk, dec);
            exact[e] += sq_error_rgb(px, dec) == 0;
        }
    }
    EXPECT_EQ(exact[2], blocks);
    EXPECT_GE(exact[1], blocks * 85 / 100);
    EXPECT_LT(exact[0], blocks * 2 / 3);  // the case needs the cluster fit
}

TEST(CompressBc1, OpaqueBlocksNeverDecodeTransparent) {
    // Max may pick the 3-colour mode for opaque BC1 (Normal does not), never its index 3.
    std::mt19937 rng(11);
    int three_colour = 0;
    for (int n = 0; n < 500; ++n) {
        uint8_t px[16][4], dec[16][4], blk[8];
        const int base = int(rng() & 255);
        for (auto& p : px) {
            for (int c = 0; c < 3; ++c)
                p[c] = uint8_t(std::clamp(base + int(rng() % 90) - 45, 0, 255));
            p[3] = uint8_t(rng() & 255);  // ignored by bc1
        }
        for (Effort e : {Effort::Normal, Effort::Max}) {
            encode_bc1_block(px, false, e, blk);
            three_colour += texkit_test_load_u16(blk) <= texkit_test_load_u16(blk + 2);
            decode_bc1_block(blk, dec);
            for (int i = 0; i < 16; ++i) ASSERT_EQ(dec[i][3], 255) << n;
        }
    }
    EXPECT_GT(three_colour, 0);  // the mode is in use, so the check above means something
}

TEST(CompressBc4, DecoderMatchesHandComputedPalettes) {
    // e0 = 200 > e1 = 100: eight values; indices 0..7 then 0..7 (3 bits each).
    uint64_t bits = 0;
    for (int i = 0; i < 16; ++i) bits |= uint64_t(i % 8) << (3 * i);
    uint8_t blk[8] = {200, 100};
    for (int k = 0; k < 6; ++k) blk[2 + k] = uint8_t(bits >> (8 * k));
    uint8_t v[16];
    decode_bc4_block(blk, v);
    const int eight[8] = {200,      100,      1300 / 7, 1200 / 7,
                          1100 / 7, 1000 / 7, 900 / 7,  800 / 7};
    for (int i = 0; i < 16; ++i) EXPECT_EQ(v[i], eight[i % 8]) << i;
    blk[0] = 100, blk[1] = 200;  // six values, then 0 and 255
    decode_bc4_block(blk, v);
    const int six[8] = {100, 200, 600 / 5, 700 / 5, 800 / 5, 900 / 5, 0, 255};
    for (int i = 0; i < 16; ++i) EXPECT_EQ(v[i], six[i % 8]) << i;
}

TEST(CompressBc4, SolidValuesAndExtremesRoundTripExactly) {
    for (int x = 0; x < 256; ++x)
        for (Effort e : {Effort::Fast, Effort::Normal, Effort::Max}) {
            uint8_t in[16], out[16], blk[8];
            std::memset(in, x, 16);
            encode_bc4_block(in, e, blk);
            decode_bc4_block(blk, out);
            for (int i = 0; i < 16; ++i) ASSERT_EQ(out[i], x);
        }
    // 0, 255 and two mid values: the six-value mode holds all four exactly (Normal).
    uint8_t in[16], out[16], blk[8];
    for (int i = 0; i < 16; ++i)
        in[i] = uint8_t(i % 4 == 0 ? 0 : i % 4 == 1 ? 255 : i % 4 == 2 ? 100 : 140);
    encode_bc4_block(in, Effort::Normal, blk);
    decode_bc4_block(blk, out);
    for (int i = 0; i < 16; ++i) EXPECT_EQ(out[i], in[i]) << i;
}

TEST(CompressBc4, RampErrorBoundAndEffortOrder) {
    uint8_t in[16], out[16], blk[8];
    for (int i = 0; i < 16; ++i) in[i] = uint8_t(50 + 7 * i);  // 50..155
    long err[3];
    for (int e = 0; e < 3; ++e) {
        encode_bc4_block(in, Effort(e), blk);
        decode_bc4_block(blk, out);
        err[e] = 0;
        for (int i = 0; i < 16; ++i) err[e] += (out[i] - in[i]) * (out[i] - in[i]);
        // 8 entries over a range of 105: every texel within half a step (~7.5) + 1.
        for (int i = 0; i < 16; ++i)
            EXPECT_LE(std::abs(out[i] - in[i]), 9) << e << " " << i;
    }
    EXPECT_LE(err[2], err[1]);
    EXPECT_LE(err[1], err[0]);
}

TEST(CompressBc5, ChannelsAreIndependentBc4Blocks) {
    uint8_t rg[16][2], out[16][2], blk[16];
    for (int i = 0; i < 16; ++i) rg[i][0] = uint8_t(i * 16), rg[i][1] = 77;
    encode_bc5_block(rg, Effort::Normal, blk);
    decode_bc5_block(blk, out);
    uint8_t r[16], rb[8], rd[16];
    for (int i = 0; i < 16; ++i) r[i] = rg[i][0];
    encode_bc4_block(r, Effort::Normal, rb);
    EXPECT_EQ(std::memcmp(blk, rb, 8), 0);
    decode_bc4_block(rb, rd);
    for (int i = 0; i < 16; ++i) {
        EXPECT_EQ(out[i][0], rd[i]);
        EXPECT_EQ(out[i][1], 77);  // solid green: exact
    }
}

TEST(CompressBc3, AlphaAndColourHalves) {
    uint8_t px[16][4], dec[16][4], blk[16];
    for (int i = 0; i < 16; ++i)
        px[i][0] = 200, px[i][1] = 100, px[i][2] = 8, px[i][3] = uint8_t(i * 17);
    encode_bc3_block(px, Effort::Normal, blk);
    decode_bc3_block(blk, dec);
    for (int i = 0; i < 16; ++i) {
        // 8 entries over 0..255 are 255 / 7 = 36.4 apart: within half of that + 1.
        EXPECT_LE(std::abs(dec[i][3] - px[i][3]), 19) << i;
        for (int c = 0; c < 3; ++c) EXPECT_LE(std::abs(dec[i][c] - px[i][c]), 2);
    }
    // Solid representable colour and solid alpha: exact.
    solid(px, expand5(9), expand6(40), expand5(30), 123);
    encode_bc3_block(px, Effort::Fast, blk);
    decode_bc3_block(blk, dec);
    for (int i = 0; i < 16; ++i)
        for (int c = 0; c < 4; ++c) EXPECT_EQ(dec[i][c], px[i][c]);
}

TEST(CompressImage, OddSizesPadAndRoundTripSolid) {
    texkit::Executor exec(1);
    for (auto [w, h] : {std::pair{1, 1}, {5, 3}, {4, 4}, {9, 1}, {1, 7}}) {
        texkit::Image img(w, h, 3);
        for (size_t i = 0; i < img.size(); i += 3)
            img.data()[i] = 1.f, img.data()[i + 1] = 0.f, img.data()[i + 2] = 1.f;
        for (BlockFormat f : {BlockFormat::BC1, BlockFormat::BC1A, BlockFormat::BC3}) {
            std::vector<uint8_t> blocks;
            ASSERT_TRUE(encode_level(img.cview(), f, Effort::Normal, exec, &blocks));
            ASSERT_EQ(blocks.size(), level_block_bytes(f, w, h));
            EXPECT_EQ(blocks.size(), size_t((w + 3) / 4 * ((h + 3) / 4) * block_bytes(f)));
            auto dec = decode_level(blocks.data(), blocks.size(), w, h, f, exec);
            ASSERT_TRUE(dec);
            ASSERT_EQ(dec->channels(), 4);
            for (size_t i = 0; i < dec->size(); i += 4) {
                EXPECT_EQ(dec->data()[i], 1.f);
                EXPECT_EQ(dec->data()[i + 1], 0.f);
                EXPECT_EQ(dec->data()[i + 3], 1.f);
            }
            const LevelError e =
                measure_level_error(img.cview(), dec->cview(), f, false, exec);
            EXPECT_TRUE(std::isinf(e.psnr));
            EXPECT_EQ(e.max_error, 0.0);
        }
    }
}

TEST(CompressImage, SameBytesForAnyThreadCount) {
    const texkit::Image img = texkit_test::random_image(37, 29, 4, 3);
    for (BlockFormat f : {BlockFormat::BC1, BlockFormat::BC1A, BlockFormat::BC3,
                          BlockFormat::BC4, BlockFormat::BC5}) {
        std::vector<uint8_t> a, b;
        texkit::Executor one(1), two(2);
        ASSERT_TRUE(encode_level(img.cview(), f, Effort::Normal, one, &a));
        ASSERT_TRUE(encode_level(img.cview(), f, Effort::Normal, two, &b));
        EXPECT_EQ(a, b) << to_string(f);
    }
}

TEST(CompressImage, ErrorMetricsOnAKnownDifference) {
    texkit::Executor exec(1);
    texkit::Image ref(4, 4, 1), dec(4, 4, 1);
    for (size_t i = 0; i < 16; ++i)
        ref.data()[i] = 100.f / 255.f, dec.data()[i] = 100.f / 255.f;
    dec.data()[5] = 104.f / 255.f;  // one value off by 4 steps: mse = 16 / 16 = 1
    const LevelError e =
        measure_level_error(ref.cview(), dec.cview(), BlockFormat::BC4, false, exec);
    EXPECT_NEAR(e.psnr, 20.0 * std::log10(255.0), 1e-9);
    EXPECT_DOUBLE_EQ(e.max_error, 4.0);
    EXPECT_DOUBLE_EQ(e.rmse, 1.0);
    // Normal map: +Z against a normal tilted by 90 degrees in one texel of 16.
    texkit::Image n(4, 4, 3), m(4, 4, 2);
    for (int i = 0; i < 16; ++i) {
        n.data()[3 * i] = 0.5f, n.data()[3 * i + 1] = 0.5f, n.data()[3 * i + 2] = 1.f;
        m.data()[2 * i] = 0.5f, m.data()[2 * i + 1] = 0.5f;
    }
    m.data()[0] = 1.f;  // x = 1, y = 0 -> z = 0: 90 degrees from +Z
    const LevelError a =
        measure_level_error(n.cview(), m.cview(), BlockFormat::BC5, true, exec);
    EXPECT_NEAR(a.max_angle_deg, 90.0, 1e-6);
    EXPECT_NEAR(a.mean_angle_deg, 90.0 / 16.0, 1e-6);
}

TEST(CompressImage, BadInputIsInvalidArgument) {
    texkit::Executor exec(1);
    texkit::Image img(4, 4, 1);
    std::vector<uint8_t> out;
    EXPECT_EQ(
        encode_level(img.cview(), BlockFormat::BC5, Effort::Normal, exec, &out).code(),
        texkit::ErrorCode::InvalidArgument);
    EXPECT_TRUE(out.empty());
    texkit::Image five(4, 4, 5);
    EXPECT_FALSE(encode_level(five.cview(), BlockFormat::BC1, Effort::Normal, exec, &out));
    const uint8_t bytes[8] = {};
    auto d = decode_level(bytes, 8, 5, 4, BlockFormat::BC1, exec);  // needs 16 bytes
    ASSERT_FALSE(d);
    EXPECT_EQ(d.error().code, texkit::ErrorCode::InvalidArgument);
    if (!block_format_available(BlockFormat::BC7)) {
        const texkit::Image rgba(4, 4, 4);
        const texkit::Status s =
            encode_level(rgba.cview(), BlockFormat::BC7, Effort::Normal, exec, &out);
        EXPECT_EQ(s.code(), texkit::ErrorCode::InvalidArgument);
        EXPECT_NE(s.message().find("not implemented"), std::string::npos);
    }
}

TEST(CompressImage, Bc7AndBc6hThroughTheImageApi) {
    // The BC7/BC6H block codecs (compress/bc7.cpp, bc6h.cpp) behind encode_level and
    // decode_level: a smooth level comes back close, and BC6H keeps HDR values.
    texkit::Executor exec(2);
    texkit::Image img(9, 6, 4);
    for (int y = 0; y < 6; ++y)
        for (int x = 0; x < 9; ++x)
            for (int c = 0; c < 4; ++c)
                img.view().at(x, y, c) = 0.2f + 0.05f * float(x + c) + 0.02f * float(y);
    std::vector<uint8_t> b;
    ASSERT_TRUE(encode_level(img.cview(), BlockFormat::BC7, Effort::Normal, exec, &b));
    auto d = decode_level(b.data(), b.size(), 9, 6, BlockFormat::BC7, exec);
    ASSERT_TRUE(d);
    const LevelError e =
        measure_level_error(img.cview(), d->cview(), BlockFormat::BC7, false, exec);
    EXPECT_GT(e.psnr, 40.0);
    texkit::Image hdr(8, 4, 3);
    // Grey texels 4..5.5 (on one line in RGB: what one BC6H subset holds well).
    for (size_t i = 0; i < hdr.size(); ++i) hdr.data()[i] = 4.f + 0.25f * float(i / 3 % 7);
    b.clear();
    ASSERT_TRUE(encode_level(hdr.cview(), BlockFormat::BC6H, Effort::Normal, exec, &b));
    EXPECT_EQ(b.size(), level_block_bytes(BlockFormat::BC6H, 8, 4));
    d = decode_level(b.data(), b.size(), 8, 4, BlockFormat::BC6H, exec);
    ASSERT_TRUE(d);
    for (size_t i = 0; i < d->size(); ++i)
        EXPECT_NEAR(d->data()[i], hdr.data()[i], 0.1f) << i;  // 16 index steps over 1.5
}

TEST(CompressImage, EffortNames) {
    for (Effort e : {Effort::Fast, Effort::Normal, Effort::Max})
        EXPECT_EQ(parse_effort(to_string(e)), e);
    EXPECT_FALSE(parse_effort("best"));
}

TEST(CompressFormats, SrgbIsTheAstcSrgbProfileOnly) {
    for (int i = 0; i < kAstcBlockSizes; ++i) {
        EXPECT_FALSE(block_is_srgb(astc_format(i, 0))) << i;
        EXPECT_TRUE(block_is_srgb(astc_format(i, 1))) << i;
        EXPECT_FALSE(block_is_srgb(astc_format(i, 2))) << i;
        const std::string name(to_string(astc_format(i, 1)));
        EXPECT_EQ(name.substr(name.size() - 5), "-srgb") << name;
    }
    // BC formats carry their transfer in the container format, not the block format.
    for (BlockFormat f :
         {BlockFormat::BC1, BlockFormat::BC1A, BlockFormat::BC3, BlockFormat::BC4,
          BlockFormat::BC5, BlockFormat::BC6H, BlockFormat::BC6H_SF, BlockFormat::BC7})
        EXPECT_FALSE(block_is_srgb(f)) << to_string(f);
}

}  // namespace
