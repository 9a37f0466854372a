// BC4 (unsigned), BC5 (two BC4 blocks) and BC3 (a BC4-style alpha block and a BC1
// colour block), written here from the Khronos Data Format Specification 1.3 ("BC4",
// "BC5", "BC3") and the Direct3D 11 functional specification.
//
// Block (8 bytes): u8 e0, u8 e1, then 48 bits of 3-bit indices, texel i at bit 3i
// (little-endian over bytes 2..7). Palette: e0 > e1: {e0, e1, (6 e0 + e1) / 7, ...,
// (e0 + 6 e1) / 7} (eight values); e0 <= e1: {e0, e1, (4 e0 + e1) / 5, ...,
// (e0 + 4 e1) / 5, 0, 255}. Divisions truncate (the integer form of NVTT's decoder).
//
// Encoding minimises the squared error over a window of endpoint pairs around the
// block's range, in both palette modes (the six-value mode wins when 0 or 255 are
// outliers): Fast tries only (max, min) in the eight-value mode, Normal a +-4 window
// around the range in both modes (162 pairs), Max +-8 (578 pairs); Normal and Max then
// a +-2 window around the least-squares endpoints of the best pair's indices (refit,
// 50 pairs). Each pair costs 16 x 8 comparisons.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "compress/bc_common.h"
#include "compress/block_codec.h"

namespace texkit::compress {
namespace {

void palette(int e0, int e1, int pal[8]) {
    pal[0] = e0, pal[1] = e1;
    if (e0 > e1) {
        for (int k = 1; k <= 6; ++k) pal[k + 1] = ((7 - k) * e0 + k * e1) / 7;
    } else {
        for (int k = 1; k <= 4; ++k) pal[k + 1] = ((5 - k) * e0 + k * e1) / 5;
        pal[6] = 0, pal[7] = 255;
    }
}

// Squared error of the pair and (when idx is given) the nearest palette entries.
int evaluate(const uint8_t v[16], int e0, int e1, uint8_t* idx) {
    int pal[8];
    palette(e0, e1, pal);
    int total = 0;
    for (int i = 0; i < 16; ++i) {
        int best = 1 << 30, bi = 0;
        for (int k = 0; k < 8; ++k) {
            const int d = (pal[k] - v[i]) * (pal[k] - v[i]);
            if (d < best) best = d, bi = k;
        }
        if (idx) idx[i] = uint8_t(bi);
        total += best;
    }
    return total;
}

struct Pair {
    int e0 = 0, e1 = 0, error = 1 << 30;
};

// Tries e0 in [hi - w, hi + w] and e1 in [lo - w, lo + w] (clamped) for the mode that
// `eight` selects (e0 > e1 eight values, e0 <= e1 six; the pair is ordered to match).
void search(const uint8_t v[16], int hi, int lo, int w, bool eight, Pair* best) {
    for (int a = std::max(0, hi - w); a <= std::min(255, hi + w); ++a)
        for (int b = std::max(0, lo - w); b <= std::min(255, lo + w); ++b) {
            int e0 = eight ? a : b, e1 = eight ? b : a;
            if (eight ? e0 <= e1 : e0 > e1) continue;
            const int err = evaluate(v, e0, e1, nullptr);
            if (err < best->error) *best = {e0, e1, err};
        }
}

// Least-squares endpoints for the indices that (e0, e1) gives the texels (weights of
// e0: 1, 0, then 6/7 ... 1/7, or 4/5 ... 1/5 with the constants 0 and 255 left out),
// rounded and ordered high, low: the centre of a second search window. False when
// fewer than two distinct weights are in use (the system is singular).
bool refit(const uint8_t v[16], const Pair& p, int* hi, int* lo) {
    uint8_t idx[16];
    evaluate(v, p.e0, p.e1, idx);
    const bool eight = p.e0 > p.e1;
    double aa = 0, ab = 0, bb = 0, av = 0, bv = 0;
    for (int i = 0; i < 16; ++i) {
        const int k = idx[i];
        if (!eight && k >= 6) continue;
        const double a = k == 0   ? 1.0
                         : k == 1 ? 0.0
                         : eight  ? (8 - k) / 7.0
                                  : (6 - k) / 5.0;
        const double b = 1.0 - a;
        aa += a * a, ab += a * b, bb += b * b, av += a * v[i], bv += b * v[i];
    }
    const double det = aa * bb - ab * ab;
    if (det < 1e-9) return false;
    const int e0 = std::clamp(int(std::lround((av * bb - bv * ab) / det)), 0, 255);
    const int e1 = std::clamp(int(std::lround((bv * aa - av * ab) / det)), 0, 255);
    *hi = std::max(e0, e1), *lo = std::min(e0, e1);
    return true;
}

}  // namespace

void encode_bc4_block(const uint8_t values[16], Effort effort, uint8_t out[8]) {
    const auto [mn, mx] = std::minmax_element(values, values + 16);
    Pair best;
    if (*mn == *mx) {
        best = {*mn, *mn, 0};  // one value: six-value mode, entry 0 is exact
    } else {
        best = {*mx, *mn, evaluate(values, *mx, *mn, nullptr)};
        if (effort != Effort::Fast) {
            const int w = effort == Effort::Normal ? 4 : 8;
            search(values, *mx, *mn, w, true, &best);
            // Six-value mode: the range of the texels that 0 and 255 do not cover.
            int lo = 255, hi = 0;
            for (int i = 0; i < 16; ++i)
                if (values[i] != 0 && values[i] != 255)
                    lo = std::min(lo, int(values[i])), hi = std::max(hi, int(values[i]));
            if (lo > hi) lo = hi = values[0];
            search(values, hi, lo, w, false, &best);
            // Then a +-2 window (both modes) around the least-squares endpoints of the
            // winner's indices: they may lie outside the texels' range.
            if (best.error > 0 && refit(values, best, &hi, &lo))
                for (bool eight : {true, false}) search(values, hi, lo, 2, eight, &best);
        }
    }
    uint8_t idx[16];
    evaluate(values, best.e0, best.e1, idx);
    uint64_t bits = 0;
    for (int i = 0; i < 16; ++i) bits |= uint64_t(idx[i]) << (3 * i);
    out[0] = uint8_t(best.e0), out[1] = uint8_t(best.e1);
    for (int k = 0; k < 6; ++k) out[2 + k] = uint8_t(bits >> (8 * k));
}

void decode_bc4_block(const uint8_t in[8], uint8_t values[16]) {
    int pal[8];
    palette(in[0], in[1], pal);
    uint64_t bits = 0;
    for (int k = 0; k < 6; ++k) bits |= uint64_t(in[2 + k]) << (8 * k);
    for (int i = 0; i < 16; ++i) values[i] = uint8_t(pal[bits >> (3 * i) & 7]);
}

void encode_bc5_block(const uint8_t rg[16][2], Effort effort, uint8_t out[16]) {
    uint8_t ch[16];
    for (int c = 0; c < 2; ++c) {
        for (int i = 0; i < 16; ++i) ch[i] = rg[i][c];
        encode_bc4_block(ch, effort, out + 8 * c);
    }
}

void decode_bc5_block(const uint8_t in[16], uint8_t rg[16][2]) {
    uint8_t ch[16];
    for (int c = 0; c < 2; ++c) {
        decode_bc4_block(in + 8 * c, ch);
        for (int i = 0; i < 16; ++i) rg[i][c] = ch[i];
    }
}

void encode_bc3_block(const uint8_t rgba[16][4], Effort effort, uint8_t out[16]) {
    uint8_t a[16];
    for (int i = 0; i < 16; ++i) a[i] = rgba[i][3];
    encode_bc4_block(a, effort, out);
    encode_colour_block(rgba, false, effort, out + 8);
}

void decode_bc3_block(const uint8_t in[16], uint8_t rgba[16][4]) {
    uint8_t a[16];
    decode_bc4_block(in, a);
    decode_colour_block(in + 8, true, rgba);
    for (int i = 0; i < 16; ++i) rgba[i][3] = a[i];
}

}  // namespace texkit::compress
