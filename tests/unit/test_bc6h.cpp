// BC6H block codec (compress/block_codec.h): decoder vectors built by hand from the spec
// (ARB_texture_compression_bptc: Table.MF/Table.F, unquantize, the 31/64 and 31/32 final
// scaling), agreement with OpenImageIO's independent DDS decoder on random blocks of
// every mode, reserved modes, and encoder bounds (solid and gradient blocks, signed
// negatives, unsigned clamping, determinism).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>

#include "compress/block_codec.h"
#include "support/bptc_test_util.h"

using namespace texkit::compress;
using bptc_test::Packer;
using bptc_test::Rng;

namespace {

float half_to_float(uint16_t h) {
    const int e = (h >> 10) & 31, m = h & 1023;
    const float v =
        e == 0 ? std::ldexp(float(m), -24) : std::ldexp(float(m | 1024), e - 25);
    return (h & 0x8000) ? -v : v;
}

uint16_t float_to_half(float f) {  // truncating is enough for test inputs
    if (f == 0) return 0;
    const uint16_t sign = f < 0 ? 0x8000 : 0;
    f = std::fabs(f);
    int e;
    const float m = std::frexp(f, &e);  // f = m * 2^e, m in [0.5, 1)
    if (e - 1 < -14) return uint16_t(sign | uint16_t(std::lround(f * 16777216.0f)));
    return uint16_t(sign | ((e - 1 + 15) << 10) |
                    (uint16_t(std::lround((m * 2 - 1) * 1024)) & 1023));
}

// Relative error of a decoded half against the input, with an absolute floor.
double rel_err(uint16_t in, uint16_t out) {
    const double a = half_to_float(in), b = half_to_float(out);
    return std::fabs(a - b) / std::max(std::fabs(a), 1e-3);
}

const Effort kEfforts[] = {Effort::Fast, Effort::Normal, Effort::Max};

// The mode numbers of Table.MF and how many low bits encode them.
const int kModeNumbers[14] = {0, 1, 2, 6, 10, 14, 18, 22, 26, 30, 3, 7, 11, 15};

}  // namespace

TEST(Bc6hDecode, ReservedModesAreZero) {
    for (int mn : {19, 23, 27, 31}) {
        Packer p;
        p.put(uint64_t(mn), 5).put(0x3FF, 10).put(0x155, 10);
        for (bool is_signed : {false, true}) {
            uint16_t out[16][3];
            std::memset(out, 0x55, sizeof(out));
            decode_bc6h_block(p.b, is_signed, out);
            for (int i = 0; i < 16; ++i)
                for (int c = 0; c < 3; ++c) EXPECT_EQ(out[i][c], 0) << "mode " << mn;
        }
    }
}

// Mode 3 (5-bit mode 00011): one region, 10-bit endpoints stored as they are, 4-bit
// indices. Unsigned unquantize of x (10 bits): 0 -> 0, 1023 -> 0xFFFF, else
// ((x << 15) + 0x4000) >> 9; then interpolation and * 31 / 64.
TEST(Bc6hDecode, Mode3UnsignedHandVector) {
    Packer p;
    p.put(3, 5);
    p.put(0, 10).put(512, 10).put(1023, 10);  // r0 g0 b0
    p.put(1023, 10).put(512, 10).put(0, 10);  // r1 g1 b1
    p.put(0, 3);                              // texel 0 (anchor): index 0
    for (int i = 1; i < 16; ++i) p.put(i == 5 ? 15 : i == 6 ? 8 : 0, 4);
    ASSERT_EQ(p.pos, 128);
    uint16_t out[16][3];
    decode_bc6h_block(p.b, false, out);
    // g: 512 -> ((512 << 15) + 0x4000) >> 9 = 32800; 32800 * 31 >> 6 = 15887.
    // r/b ends: 0 -> 0 and 0xFFFF -> 65535 * 31 >> 6 = 31743 (0x7BFF, the largest half).
    EXPECT_EQ(out[0][0], 0);
    EXPECT_EQ(out[0][1], 15887);
    EXPECT_EQ(out[0][2], 0x7BFF);
    EXPECT_EQ(out[5][0], 0x7BFF);
    EXPECT_EQ(out[5][2], 0);
    // Texel 6, weight 34: r = (30 * 0 + 34 * 65535 + 32) >> 6 = 34815; * 31 >> 6 = 16863.
    EXPECT_EQ(out[6][0], 16863);
    EXPECT_EQ(out[6][1], 15887);
}

// The same block read as signed: r1 = 1023 sign-extends to -1 (unquantized -64 ... with
// 10 bits: ((1 << 15) + 0x4000) >> 9 = 96, negated), g 512 -> -512 -> -0x7FFF (|x| >=
// 511 saturates), and the final step maps magnitudes by 31/32 with the sign bit set.
TEST(Bc6hDecode, Mode3SignedHandVector) {
    Packer p;
    p.put(3, 5);
    p.put(1, 10).put(512, 10).put(300, 10);  // r0 = 1, g0 = -512, b0 = 300
    p.put(1023, 10).put(0, 10).put(0, 10);   // r1 = -1, g1 = 0, b1 = 0
    p.put(0, 3);
    for (int i = 1; i < 16; ++i) p.put(i == 1 ? 15 : 0, 4);
    ASSERT_EQ(p.pos, 128);
    uint16_t out[16][3];
    decode_bc6h_block(p.b, true, out);
    // r0 = 1: ((1 << 15) + 0x4000) >> 9 = 96; 96 * 31 >> 5 = 93.
    EXPECT_EQ(out[0][0], 93);
    // g0 = -512: saturates to -0x7FFF; 0x7FFF * 31 >> 5 = 31743 -> 0x8000 | 31743.
    EXPECT_EQ(out[0][1], 0x8000 | 31743);
    // b0 = 300: ((300 << 15) + 0x4000) >> 9 = 19232; * 31 >> 5 = 18631.
    EXPECT_EQ(out[0][2], 18631);
    // Texel 1 (index 15): r1 = -1 -> -96 -> 0x8000 | 93.
    EXPECT_EQ(out[1][0], 0x8000 | 93);
    EXPECT_EQ(out[1][1], 0);
}

// Mode 15 (00001111 in 5 bits: 01111): 16-bit base whose bits 10..15 are stored
// reversed (r0[10:15]), 4-bit signed deltas, transformed. With 16 bits unquantize is the
// identity, so unsigned texel 0 = r0 * 31 >> 6.
TEST(Bc6hDecode, Mode15ReversedBitsAndDeltas) {
    const int r0 = 0xA5C3, g0 = 0x1234, b0 = 0x8001;
    auto reversed6 = [](int v) {  // bits 15..10 of v in the order 15, 14, ..., 10
        uint64_t out = 0;
        for (int k = 0; k < 6; ++k) out |= uint64_t((v >> (15 - k)) & 1) << k;
        return out;
    };
    Packer p;
    p.put(15, 5);
    p.put(uint64_t(r0 & 1023), 10)
        .put(uint64_t(g0 & 1023), 10)
        .put(uint64_t(b0 & 1023), 10);
    p.put(0xF, 4).put(reversed6(r0), 6);  // r1 delta -1
    p.put(0x7, 4).put(reversed6(g0), 6);  // g1 delta +7
    p.put(0x8, 4).put(reversed6(b0), 6);  // b1 delta -8
    p.put(0, 3);
    for (int i = 1; i < 16; ++i) p.put(i == 1 ? 15 : 0, 4);
    ASSERT_EQ(p.pos, 128);
    uint16_t out[16][3];
    decode_bc6h_block(p.b, false, out);
    EXPECT_EQ(out[0][0], (r0 * 31) >> 6);
    EXPECT_EQ(out[0][1], (g0 * 31) >> 6);
    EXPECT_EQ(out[0][2], (b0 * 31) >> 6);
    EXPECT_EQ(out[1][0], ((r0 - 1) * 31) >> 6);
    EXPECT_EQ(out[1][1], ((g0 + 7) * 31) >> 6);
    EXPECT_EQ(out[1][2], ((b0 - 8) * 31) >> 6);
}

// Mode 1 (2-bit mode 01): two regions, 7-bit base, 6-bit transformed deltas. Unsigned:
// endpoint e = (e0 + sext6(d)) & 127, then unquantize at 7 bits.
TEST(Bc6hDecode, Mode1TwoRegionsTransformed) {
    // All fields zero except r0 = 64 and r2's delta = -2 (0b111110), partition 0.
    // Table.F mode 1 field order: m[1:0], g2[5], g3[4], g3[5], r0[6:0], ... r2[5:0] at
    // bits 65..70.
    Packer p;
    p.put(1, 2).put(0, 3).put(64, 7);
    p.pos = 65;
    p.put(0x3E, 6);  // r2 = -2
    p.pos = 77;
    p.put(0, 5);  // partition 0: columns 0-1 subset 0, columns 2-3 subset 1
    ASSERT_EQ(p.pos, 82);
    uint16_t out[16][3];
    decode_bc6h_block(p.b, false, out);
    // r0 = 64 -> ((64 << 15) + 0x4000) >> 6 = 33024; * 31 >> 6 = 15996. r1 = 64 + 0.
    // r2 = 62 -> ((62 << 15) + 0x4000) >> 6 = 32000; * 31 >> 6 = 15500.
    EXPECT_EQ(out[0][0], 15996);
    EXPECT_EQ(out[1][0], 15996);
    EXPECT_EQ(out[2][0], 15500);
    EXPECT_EQ(out[3][0], 15500);
    // g and b: e0 = 0, deltas 0 -> 0.
    EXPECT_EQ(out[2][1], 0);
}

// OpenImageIO's DDS reader (its own BC6H decoder) must agree bit for bit with ours on
// random blocks of every mode, signed and unsigned.
TEST(Bc6hDecode, MatchesOpenImageIoOnRandomBlocksOfEveryMode) {
    for (bool is_signed : {false, true}) {
        const int per_mode = 32, bw = 16, bh = 14 * per_mode / bw;
        Rng rng(is_signed ? 13 : 17);
        std::vector<uint8_t> blocks(size_t(bw) * bh * 16);
        for (int k = 0; k < bw * bh; ++k) {
            uint8_t* b = &blocks[size_t(k) * 16];
            for (int j = 0; j < 16; ++j) b[j] = uint8_t(rng.next());
            const int mn = kModeNumbers[k / per_mode];
            if (mn < 2)
                b[0] = uint8_t((b[0] & ~3) | mn);
            else
                b[0] = uint8_t((b[0] & ~31) | mn);
        }
        const std::string path = bptc_test::temp_path(is_signed ? "sf16.dds" : "uf16.dds");
        ASSERT_TRUE(bptc_test::write_dds(path, is_signed ? 96 : 95, bw, bh, blocks));
        int ch = 0;
        auto px = bptc_test::oiio_read<uint16_t>(path, OIIO::TypeDesc::HALF, &ch);
        std::filesystem::remove(path);
        ASSERT_GE(ch, 3);
        ASSERT_EQ(px.size(), size_t(bw) * bh * 16 * ch);
        int mismatches = 0;
        for (int k = 0; k < bw * bh; ++k) {
            uint16_t out[16][3];
            decode_bc6h_block(&blocks[size_t(k) * 16], is_signed, out);
            const int bx = k % bw, by = k / bw;
            for (int i = 0; i < 16; ++i)
                for (int c = 0; c < 3; ++c) {
                    const size_t at =
                        ((size_t(by) * 4 + i / 4) * bw * 4 + bx * 4 + i % 4) * ch + c;
                    if (px[at] != out[i][c] && mismatches++ < 8)
                        ADD_FAILURE()
                            << (is_signed ? "signed" : "unsigned") << " mode "
                            << kModeNumbers[k / per_mode] << " texel " << i << " channel "
                            << c << ": ours " << out[i][c] << ", OIIO " << px[at];
                }
        }
        EXPECT_EQ(mismatches, 0);
    }
}

TEST(Bc6hEncode, SolidColoursWithinHalfPrecisionSteps) {
    Rng rng(3);
    for (int k = 0; k < 200; ++k) {
        const bool is_signed = k % 2;
        uint16_t in[16][3];
        float v[3];
        for (int c = 0; c < 3; ++c) {
            v[c] = float(rng.next() % 100000) / 1000.0f;  // 0 .. 100
            if (is_signed && rng.next() % 2) v[c] = -v[c];
        }
        for (int i = 0; i < 16; ++i)
            for (int c = 0; c < 3; ++c) in[i][c] = float_to_half(v[c]);
        for (Effort e : kEfforts) {
            uint8_t blk[16];
            uint16_t out[16][3];
            encode_bc6h_block(in, is_signed, e, blk);
            decode_bc6h_block(blk, is_signed, out);
            // Mode 15 stores 16-bit endpoints: a solid block lands within a few half ulps.
            for (int i = 0; i < 16; ++i)
                for (int c = 0; c < 3; ++c)
                    ASSERT_LE(std::abs(int(in[i][c] & 0x7FFF) - int(out[i][c] & 0x7FFF)), 2)
                        << "block " << k << " channel " << c;
        }
    }
}

// A smooth HDR ramp over half a stop per block (a sky-like gradient, at levels from
// 0.05 to 50) decodes within 3% relative per texel. (BC6H interpolates the half bit
// patterns, roughly log2 of the value: 16 levels over one stop are 4.4% apart, so the
// bound scales with the span; sky blocks span much less than a stop.)
TEST(Bc6hEncode, GradientsWithinBound) {
    for (int k = 0; k < 16; ++k) {
        const float level = 0.05f * std::pow(1.6f, float(k));
        uint16_t in[16][3];
        for (int i = 0; i < 16; ++i) {
            const float t = float(i % 4 + (k % 2 ? i / 4 : 0)) / 6.0f;
            in[i][0] = float_to_half(level * (1.0f + 0.4f * t));
            in[i][1] = float_to_half(level * (1.2f + 0.3f * t));
            in[i][2] = float_to_half(level * (2.0f - 0.5f * t));
        }
        for (Effort e : kEfforts) {
            uint8_t blk[16];
            uint16_t out[16][3];
            encode_bc6h_block(in, false, e, blk);
            decode_bc6h_block(blk, false, out);
            for (int i = 0; i < 16; ++i)
                for (int c = 0; c < 3; ++c)
                    ASSERT_LE(rel_err(in[i][c], out[i][c]), 0.03) << "level " << level;
        }
    }
}

TEST(Bc6hEncode, UnsignedClampsNegativesToZero) {
    uint16_t in[16][3];
    for (int i = 0; i < 16; ++i) {
        in[i][0] = float_to_half(-1.0f - i);  // all negative: decodes to 0
        in[i][1] = float_to_half(i % 2 ? -0.5f : 0.5f);
        in[i][2] = float_to_half(2.0f);
    }
    for (Effort e : kEfforts) {
        uint8_t blk[16];
        uint16_t out[16][3];
        encode_bc6h_block(in, false, e, blk);
        decode_bc6h_block(blk, false, out);
        for (int i = 0; i < 16; ++i) {
            EXPECT_EQ(out[i][0], 0);
            EXPECT_EQ(out[i][0] & 0x8000, 0);
            if (i % 2)
                EXPECT_LE(half_to_float(out[i][1]), 0.02f);
            else
                EXPECT_NEAR(half_to_float(out[i][1]), 0.5f, 0.03f);
            EXPECT_NEAR(half_to_float(out[i][2]), 2.0f, 0.01f);
        }
    }
}

// Signed: negative values keep their sign and land within 3% relative (endpoints of
// 10-11 bits step by about 2% of the value).
TEST(Bc6hEncode, SignedKeepsNegatives) {
    uint16_t in[16][3];
    for (int i = 0; i < 16; ++i) {
        const float t = float(i) / 15.0f;
        in[i][0] = float_to_half(-4.0f + 2.0f * t);
        in[i][1] = float_to_half(-0.25f - 0.2f * t);
        in[i][2] = float_to_half(1.5f);
    }
    for (Effort e : kEfforts) {
        uint8_t blk[16];
        uint16_t out[16][3];
        encode_bc6h_block(in, true, e, blk);
        decode_bc6h_block(blk, true, out);
        for (int i = 0; i < 16; ++i) {
            for (int c = 0; c < 3; ++c) EXPECT_LE(rel_err(in[i][c], out[i][c]), 0.03) << i;
            EXPECT_LT(half_to_float(out[i][0]), 0.0f);
            EXPECT_LT(half_to_float(out[i][1]), 0.0f);
        }
    }
}

// Three HDR colours, not on one line: columns 0-1 hold a, columns 2-3 alternate b and c
// (partition 0's two subsets). One region cannot represent them; Normal and Max must
// find a two-region mode and beat Fast (one region only) by a wide margin.
TEST(Bc6hEncode, TwoRegionsPayOffAndEncodingIsDeterministic) {
    Rng rng(23);
    double err[3] = {};
    for (int k = 0; k < 32; ++k) {
        uint16_t in[16][3];
        const float a[3] = {0.1f, 5.0f, 0.3f}, b[3] = {6.0f, 0.2f, 1.0f + 0.1f * k},
                    c3[3] = {3.0f, 2.0f, 0.2f};
        for (int i = 0; i < 16; ++i)
            for (int c = 0; c < 3; ++c) {
                const float jitter = 1.0f + float(rng.next() % 100) / 5000.0f;
                const float* src = i % 4 < 2 ? a : (i / 4) % 2 ? b : c3;
                in[i][c] = float_to_half(src[c] * jitter);
            }
        for (int e = 0; e < 3; ++e) {
            uint8_t blk[16], again[16];
            uint16_t out[16][3];
            encode_bc6h_block(in, false, kEfforts[e], blk);
            encode_bc6h_block(in, false, kEfforts[e], again);
            ASSERT_EQ(std::memcmp(blk, again, 16), 0);
            decode_bc6h_block(blk, false, out);
            for (int i = 0; i < 16; ++i)
                for (int c = 0; c < 3; ++c) err[e] += rel_err(in[i][c], out[i][c]);
        }
    }
    EXPECT_LT(err[1], 0.5 * err[0]);
    EXPECT_LE(err[2], err[1] * 1.05);
    EXPECT_LT(err[1] / (32 * 48), 0.05);  // mean relative error under 5%
}
