// BC7 block codec (compress/block_codec.h): decoder vectors built by hand from the spec
// (ARB_texture_compression_bptc), bit-exact agreement with OpenImageIO's independent DDS
// decoder on random blocks of every mode, and encoder bounds (solid blocks exact,
// gradients and noise within an error bound, determinism, alpha handling).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>

#include "compress/bc_tables.h"
#include "compress/block_codec.h"
#include "support/bptc_test_util.h"

using namespace texkit::compress;
using bptc_test::Packer;
using bptc_test::Rng;

namespace {

long block_sse(const uint8_t a[16][4], const uint8_t b[16][4]) {
    long s = 0;
    for (int i = 0; i < 16; ++i)
        for (int c = 0; c < 4; ++c) s += long(a[i][c] - b[i][c]) * (a[i][c] - b[i][c]);
    return s;
}

int mode_of(const uint8_t blk[16]) {
    for (int m = 0; m < 8; ++m)
        if ((blk[0] >> m) & 1) return m;
    return -1;
}

const Effort kEfforts[] = {Effort::Fast, Effort::Normal, Effort::Max};

}  // namespace

TEST(Bc7Tables, AnchorsLieInTheirSubsets) {
    using namespace texkit::compress::bptc;
    for (int p = 0; p < 64; ++p) {
        EXPECT_EQ(kPartition2[p][0], 0);
        EXPECT_EQ(kPartition3[p][0], 0);
        EXPECT_EQ(kPartition2[p][kAnchor2[p]], 1) << "partition " << p;
        EXPECT_EQ(kPartition3[p][kAnchor3a[p]], 1) << "partition " << p;
        EXPECT_EQ(kPartition3[p][kAnchor3b[p]], 2) << "partition " << p;
    }
    // ARB spec revision 8: partition 35's second-subset anchor is texel 8.
    EXPECT_EQ(kAnchor2[35], 8);
}

TEST(Bc7Decode, ReservedModeIsAllZero) {
    uint8_t blk[16];
    std::memset(blk, 0xAB, 16);
    blk[0] = 0;
    uint8_t out[16][4];
    std::memset(out, 7, sizeof(out));
    decode_bc7_block(blk, out);
    for (int i = 0; i < 16; ++i)
        for (int c = 0; c < 4; ++c) EXPECT_EQ(out[i][c], 0);
}

// Mode 6: one subset, RGBA 7 bits + per-endpoint p-bit (8 bits, no replication), 4-bit
// indices. Endpoint 0 = (10,0,64,127 | p=1) -> (21,1,129,255); endpoint 1 = (100,127,
// 64,127 | p=0) -> (200,254,128,254). Texel i holds index i (texel 0, the anchor, 3 bits).
TEST(Bc7Decode, Mode6HandVector) {
    Packer p;
    p.put(1 << 6, 7);
    p.put(10, 7).put(100, 7).put(0, 7).put(127, 7).put(64, 7).put(64, 7).put(127, 7).put(
        127, 7);
    p.put(1, 1).put(0, 1);
    p.put(0, 3);
    for (int i = 1; i < 16; ++i) p.put(uint64_t(i), 4);
    ASSERT_EQ(p.pos, 128);
    uint8_t out[16][4];
    decode_bc7_block(p.b, out);
    const uint8_t t0[4] = {21, 1, 129, 255}, t15[4] = {200, 254, 128, 254};
    // Texel 8: weight 34: ((30 * e0 + 34 * e1 + 32) >> 6 per channel.
    const uint8_t t8[4] = {116, 135, 128, 254};
    for (int c = 0; c < 4; ++c) {
        EXPECT_EQ(out[0][c], t0[c]);
        EXPECT_EQ(out[15][c], t15[c]);
        EXPECT_EQ(out[8][c], t8[c]);
    }
}

// Mode 1: two subsets, partition 13 (rows 0-1 subset 0, rows 2-3 subset 1), RGB 6 bits
// + one shared p-bit per subset -> 7 bits replicated to 8, 3-bit indices, alpha 255.
// Subset 0: endpoints R 63/0, G 0/63, B 32/32, p=1 -> R 255/2, G 2/255, B 131/131
// (B: 65 = 1000001b -> 10000011b).
// Subset 1: all endpoints 0 with p=0 -> 0. Anchors: texel 0 and texel 15 (A2[13]).
TEST(Bc7Decode, Mode1HandVector) {
    Packer p;
    p.put(1 << 1, 2).put(13, 6);
    const int r[4] = {63, 0, 0, 0}, g[4] = {0, 63, 0, 0}, b[4] = {32, 32, 0, 0};
    for (int v : r) p.put(uint64_t(v), 6);
    for (int v : g) p.put(uint64_t(v), 6);
    for (int v : b) p.put(uint64_t(v), 6);
    p.put(1, 1).put(0, 1);  // shared p-bits of subsets 0 and 1
    // Indices: texel 1 = 7 (all endpoint 1), texel 2 = 4 (weight 37), others 0.
    for (int i = 0; i < 16; ++i) {
        const int bits = (i == 0 || i == 15) ? 2 : 3;
        p.put(i == 1 ? 7 : i == 2 ? 4 : 0, bits);
    }
    ASSERT_EQ(p.pos, 128);
    uint8_t out[16][4];
    decode_bc7_block(p.b, out);
    EXPECT_EQ(out[0][0], 255);
    EXPECT_EQ(out[0][1], 2);
    EXPECT_EQ(out[0][2], 131);
    EXPECT_EQ(out[0][3], 255);
    EXPECT_EQ(out[1][0], 2);
    EXPECT_EQ(out[1][1], 255);
    // Weight 37: R (27*255 + 37*2 + 32) >> 6 = 109, G (27*2 + 37*255 + 32) >> 6 = 148.
    EXPECT_EQ(out[2][0], 109);
    EXPECT_EQ(out[2][1], 148);
    EXPECT_EQ(out[2][2], 131);
    for (int i = 8; i < 16; ++i) {
        EXPECT_EQ(out[i][0], 0);
        EXPECT_EQ(out[i][3], 255);
    }
}

// Mode 4: rotation 1 (swap R and A after interpolation), index selection 1 (colour uses
// the 3-bit secondary indices, alpha the 2-bit primary ones). Colour 5 bits replicated,
// alpha 6 bits replicated; no p-bits.
TEST(Bc7Decode, Mode4RotationAndIndexSelection) {
    Packer p;
    p.put(1 << 4, 5).put(1, 2).put(1, 1);
    p.put(31, 5).put(0, 5);   // R: 255 / 0
    p.put(16, 5).put(16, 5);  // G: 132 / 132
    p.put(0, 5).put(31, 5);   // B: 0 / 255
    p.put(63, 6).put(0, 6);   // A: 255 / 0
    // Primary (2-bit, alpha here): texel 0 = 0 (1 bit), texel 1 = 3. Secondary (3-bit,
    // colour): texel 0 = 0 (2 bits), texel 1 = 7.
    p.put(0, 1);
    for (int i = 1; i < 16; ++i) p.put(i == 1 ? 3 : 0, 2);
    p.put(0, 2);
    for (int i = 1; i < 16; ++i) p.put(i == 1 ? 7 : 0, 3);
    ASSERT_EQ(p.pos, 128);
    uint8_t out[16][4];
    decode_bc7_block(p.b, out);
    // Texel 0 before rotation: RGBA (255, 132, 0, 255); after swap(A, R): same.
    EXPECT_EQ(out[0][0], 255);
    EXPECT_EQ(out[0][1], 132);
    EXPECT_EQ(out[0][2], 0);
    EXPECT_EQ(out[0][3], 255);
    // Texel 1 before rotation: colour index 7 -> (0, 132, 255), alpha index 3 -> 0;
    // after swap(A, R): R = 0, A = 0.
    EXPECT_EQ(out[1][0], 0);
    EXPECT_EQ(out[1][1], 132);
    EXPECT_EQ(out[1][2], 255);
    EXPECT_EQ(out[1][3], 0);
}

// Mode 5: rotation 3 (swap B and A), colour 7 bits, alpha 8 bits, 2-bit indices for both.
TEST(Bc7Decode, Mode5Rotation) {
    Packer p;
    p.put(1 << 5, 6).put(3, 2);
    p.put(127, 7).put(0, 7).put(64, 7).put(64, 7).put(1, 7).put(1, 7);
    p.put(200, 8).put(10, 8);
    p.put(0, 1);
    for (int i = 1; i < 16; ++i) p.put(i == 5 ? 2 : 0, 2);  // colour indices
    p.put(0, 1);
    for (int i = 1; i < 16; ++i) p.put(i == 5 ? 1 : 0, 2);  // alpha indices
    ASSERT_EQ(p.pos, 128);
    uint8_t out[16][4];
    decode_bc7_block(p.b, out);
    // Texel 0: (255, 129, 2, 200) -> swap(B, A) -> (255, 129, 200, 2).
    EXPECT_EQ(out[0][0], 255);
    EXPECT_EQ(out[0][1], 129);
    EXPECT_EQ(out[0][2], 200);
    EXPECT_EQ(out[0][3], 2);
    // Texel 5: colour weight 43: R (21*255 + 43*0 + 32) >> 6 = 84; alpha weight 21:
    // (43*200 + 21*10 + 32) >> 6 = 138, which lands in B.
    EXPECT_EQ(out[5][0], 84);
    EXPECT_EQ(out[5][2], 138);
    EXPECT_EQ(out[5][3], 2);
}

// OpenImageIO's DDS reader (its own BC7 decoder) must agree bit for bit with ours on
// random blocks of every mode.
TEST(Bc7Decode, MatchesOpenImageIoOnRandomBlocksOfEveryMode) {
    const int per_mode = 64, bw = 16, bh = 8 * per_mode / bw;
    Rng rng(7);
    std::vector<uint8_t> blocks(size_t(bw) * bh * 16);
    for (int k = 0; k < bw * bh; ++k) {
        uint8_t* b = &blocks[size_t(k) * 16];
        for (int j = 0; j < 16; ++j) b[j] = uint8_t(rng.next());
        const int mode = k / per_mode;
        b[0] = uint8_t((b[0] & ~((2 << mode) - 1)) | (1 << mode));
    }
    const std::string path = bptc_test::temp_path("bc7.dds");
    ASSERT_TRUE(bptc_test::write_dds(path, 98, bw, bh, blocks));
    int ch = 0;
    auto px = bptc_test::oiio_read<uint8_t>(path, OIIO::TypeDesc::UINT8, &ch);
    std::filesystem::remove(path);
    ASSERT_EQ(ch, 4);
    ASSERT_EQ(px.size(), size_t(bw) * bh * 64);
    int mismatches = 0;
    for (int k = 0; k < bw * bh; ++k) {
        uint8_t out[16][4];
        decode_bc7_block(&blocks[size_t(k) * 16], out);
        const int bx = k % bw, by = k / bw;
        for (int i = 0; i < 16; ++i)
            for (int c = 0; c < 4; ++c) {
                const size_t at =
                    ((size_t(by) * 4 + i / 4) * bw * 4 + bx * 4 + i % 4) * 4 + c;
                if (px[at] != out[i][c] && mismatches++ < 8)
                    ADD_FAILURE() << "mode " << k / per_mode << " block " << k << " texel "
                                  << i << " channel " << c << ": ours " << int(out[i][c])
                                  << ", OIIO " << int(px[at]);
            }
    }
    EXPECT_EQ(mismatches, 0);
}

TEST(Bc7Encode, SolidBlocksAreExact) {
    Rng rng(3);
    for (int k = 0; k < 200; ++k) {
        uint8_t in[16][4];
        const uint64_t v = rng.next();
        for (int i = 0; i < 16; ++i)
            for (int c = 0; c < 4; ++c) in[i][c] = uint8_t(v >> (8 * c));
        if (k % 2)
            for (int i = 0; i < 16; ++i) in[i][3] = 255;
        for (Effort e : kEfforts) {
            uint8_t blk[16], out[16][4];
            encode_bc7_block(in, e, blk);
            decode_bc7_block(blk, out);
            ASSERT_EQ(block_sse(in, out), 0) << "colour " << k;
        }
    }
}

TEST(Bc7Encode, OpaqueBlocksStayOpaque) {
    Rng rng(11);
    for (int k = 0; k < 100; ++k) {
        uint8_t in[16][4];
        for (int i = 0; i < 16; ++i) {
            for (int c = 0; c < 3; ++c) in[i][c] = uint8_t(rng.next());
            in[i][3] = 255;
        }
        for (Effort e : kEfforts) {
            uint8_t blk[16], out[16][4];
            encode_bc7_block(in, e, blk);
            decode_bc7_block(blk, out);
            for (int i = 0; i < 16; ++i) ASSERT_EQ(out[i][3], 255);
        }
    }
}

// A linear ramp along one colour-space line is what BC7 represents best: the error is
// endpoint and weight rounding (4-bit weights are within 0.5/64 of uniform steps).
TEST(Bc7Encode, GradientsWithinBound) {
    Rng rng(21);
    for (int k = 0; k < 64; ++k) {
        int e0[4], e1[4];
        for (int c = 0; c < 4; ++c)
            e0[c] = int(rng.next() % 256), e1[c] = int(rng.next() % 256);
        if (k % 2) e0[3] = e1[3] = 255;
        uint8_t in[16][4];
        for (int i = 0; i < 16; ++i) {
            const int t = (k % 4 < 2) ? i : (i % 4) * 5;  // along rows, or along x only
            for (int c = 0; c < 4; ++c)
                in[i][c] = uint8_t(std::lround(e0[c] + (e1[c] - e0[c]) * t / 15.0));
        }
        for (Effort e : kEfforts) {
            uint8_t blk[16], out[16][4];
            encode_bc7_block(in, e, blk);
            decode_bc7_block(blk, out);
            for (int i = 0; i < 16; ++i)
                for (int c = 0; c < 4; ++c)
                    ASSERT_LE(std::abs(in[i][c] - out[i][c]), 3) << "ramp " << k;
        }
    }
}

// Uniform noise in [0, 255]: no format does well, but the mean squared error per channel
// must stay below that of the best constant (the variance, ~5400) by a wide margin, and
// effort must not make it worse.
TEST(Bc7Encode, NoiseWithinBoundAndEffortHelps) {
    Rng rng(5);
    long total[3] = {};
    for (int k = 0; k < 64; ++k) {
        uint8_t in[16][4];
        for (int i = 0; i < 16; ++i)
            for (int c = 0; c < 4; ++c) in[i][c] = uint8_t(rng.next());
        for (int e = 0; e < 3; ++e) {
            uint8_t blk[16], out[16][4];
            encode_bc7_block(in, kEfforts[e], blk);
            decode_bc7_block(blk, out);
            total[e] += block_sse(in, out);
        }
    }
    const double mse_fast = double(total[0]) / (64 * 64),
                 mse_max = double(total[2]) / (64 * 64);
    EXPECT_LT(mse_fast, 2500.0);
    EXPECT_LE(total[1], total[0]);
    EXPECT_LE(total[2], total[1]);
    EXPECT_LT(mse_max, mse_fast);
}

TEST(Bc7Encode, DeterministicAndEveryModeReachable) {
    Rng rng(9);
    bool seen[8] = {};
    for (int k = 0; k < 800; ++k) {
        uint8_t in[16][4];
        const uint64_t a = rng.next(), b = rng.next(), c3 = rng.next();
        const int kind = k % 4;
        for (int i = 0; i < 16; ++i) {
            if (kind == 0) {  // a smooth ramp with a little noise
                for (int c = 0; c < 4; ++c)
                    in[i][c] = uint8_t(((a >> (8 * c)) & 127) + i * 7 + rng.next() % 5);
            } else {  // two or three flat colours with noise
                const uint64_t pick = (kind == 3 && i % 4 == 3) ? a : (i / 4 < 2 ? b : c3);
                for (int c = 0; c < 4; ++c)
                    in[i][c] = uint8_t((pick >> (8 * c)) + rng.next() % 9);
            }
            if (k % 3 == 0) in[i][3] = 255;
            if (k % 3 == 1) in[i][3] = uint8_t(255 - i * (a % 8));
        }
        uint8_t b1[16], b2[16];
        encode_bc7_block(in, Effort::Max, b1);
        encode_bc7_block(in, Effort::Max, b2);
        ASSERT_EQ(std::memcmp(b1, b2, 16), 0);
        seen[mode_of(b1)] = true;
    }
    for (int m = 0; m < 8; ++m) EXPECT_TRUE(seen[m]) << "mode " << m << " never chosen";
}
