// BC6H (BPTC_FLOAT, unsigned and signed) block decoder and encoder, written from the
// format specification (ARB_texture_compression_bptc / Khronos Data Format Specification
// 1.3, "BC6H"); Debian has no BC6H encoder library. Conventions are those of
// block_codec.h: texels in and out are binary16 bit patterns.
//
// Working domain. A texel's half bits h read as an integer (the unsigned format) or as a
// sign-magnitude integer (the signed format) are what the decoder's last step produces
// from the interpolated value v: h = v * 31/64 (unsigned) or |h| = |v| * 31/32 (signed).
// The encoder fits endpoints in the v domain (targets h * 64/31 or h * 32/31), picks the
// indices against the exact decoded half integers, and scores squared error on those
// integers: roughly a logarithmic error, which is what tone-mapped quality rewards.
//
// Modes tried: the four one-region modes always; the ten two-region modes at Normal
// (on the two best-ranked of the 32 partitions) and Max (on the eight best).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <string_view>

#include "compress/bc_tables.h"
#include "compress/block_codec.h"

namespace texkit::compress {
namespace {

using namespace bptc;

// Table.MF and Table.F: mode number, transformed endpoints, partition bits, endpoint
// bits, delta bits per channel, and the bit layout of the header (LSB first).
struct ModeSpec {
    int mn, tr, pb, epb, db[3];
    const char* format;
};
constexpr ModeSpec kModes[14] = {
    {0,
     1,
     5,
     10,
     {5, 5, 5},
     "m[1:0],g2[4],b2[4],b3[4],r0[9:0],g0[9:0],b0[9:0],r1[4:0],g3[4],g2[3:0],g1[4:0],"
     "b3[0],g3[3:0],b1[4:0],b3[1],b2[3:0],r2[4:0],b3[2],r3[4:0],b3[3]"},
    {1,
     1,
     5,
     7,
     {6, 6, 6},
     "m[1:0],g2[5],g3[4],g3[5],r0[6:0],b3[0],b3[1],b2[4],g0[6:0],b2[5],b3[2],g2[4],"
     "b0[6:0],b3[3],b3[5],b3[4],r1[5:0],g2[3:0],g1[5:0],g3[3:0],b1[5:0],b2[3:0],"
     "r2[5:0],r3[5:0]"},
    {2,
     1,
     5,
     11,
     {5, 4, 4},
     "m[4:0],r0[9:0],g0[9:0],b0[9:0],r1[4:0],r0[10],g2[3:0],g1[3:0],g0[10],b3[0],"
     "g3[3:0],b1[3:0],b0[10],b3[1],b2[3:0],r2[4:0],b3[2],r3[4:0],b3[3]"},
    {6,
     1,
     5,
     11,
     {4, 5, 4},
     "m[4:0],r0[9:0],g0[9:0],b0[9:0],r1[3:0],r0[10],g3[4],g2[3:0],g1[4:0],g0[10],"
     "g3[3:0],b1[3:0],b0[10],b3[1],b2[3:0],r2[3:0],b3[0],b3[2],r3[3:0],g2[4],b3[3]"},
    {10,
     1,
     5,
     11,
     {4, 4, 5},
     "m[4:0],r0[9:0],g0[9:0],b0[9:0],r1[3:0],r0[10],b2[4],g2[3:0],g1[3:0],g0[10],"
     "b3[0],g3[3:0],b1[4:0],b0[10],b2[3:0],r2[3:0],b3[1],b3[2],r3[3:0],b3[4],b3[3]"},
    {14,
     1,
     5,
     9,
     {5, 5, 5},
     "m[4:0],r0[8:0],b2[4],g0[8:0],g2[4],b0[8:0],b3[4],r1[4:0],g3[4],g2[3:0],g1[4:0],"
     "b3[0],g3[3:0],b1[4:0],b3[1],b2[3:0],r2[4:0],b3[2],r3[4:0],b3[3]"},
    {18,
     1,
     5,
     8,
     {6, 5, 5},
     "m[4:0],r0[7:0],g3[4],b2[4],g0[7:0],b3[2],g2[4],b0[7:0],b3[3],b3[4],r1[5:0],"
     "g2[3:0],g1[4:0],b3[0],g3[3:0],b1[4:0],b3[1],b2[3:0],r2[5:0],r3[5:0]"},
    {22,
     1,
     5,
     8,
     {5, 6, 5},
     "m[4:0],r0[7:0],b3[0],b2[4],g0[7:0],g2[5],g2[4],b0[7:0],g3[5],b3[4],r1[4:0],"
     "g3[4],g2[3:0],g1[5:0],g3[3:0],b1[4:0],b3[1],b2[3:0],r2[4:0],b3[2],r3[4:0],b3[3]"},
    {26,
     1,
     5,
     8,
     {5, 5, 6},
     "m[4:0],r0[7:0],b3[1],b2[4],g0[7:0],b2[5],g2[4],b0[7:0],b3[5],b3[4],r1[4:0],"
     "g3[4],g2[3:0],g1[4:0],b3[0],g3[3:0],b1[5:0],b2[3:0],r2[4:0],b3[2],r3[4:0],b3[3]"},
    {30,
     0,
     5,
     6,
     {6, 6, 6},
     "m[4:0],r0[5:0],g3[4],b3[0],b3[1],b2[4],g0[5:0],g2[5],b2[5],b3[2],g2[4],b0[5:0],"
     "g3[5],b3[3],b3[5],b3[4],r1[5:0],g2[3:0],g1[5:0],g3[3:0],b1[5:0],b2[3:0],r2[5:0],"
     "r3[5:0]"},
    {3, 0, 0, 10, {10, 10, 10}, "m[4:0],r0[9:0],g0[9:0],b0[9:0],r1[9:0],g1[9:0],b1[9:0]"},
    {7,
     1,
     0,
     11,
     {9, 9, 9},
     "m[4:0],r0[9:0],g0[9:0],b0[9:0],r1[8:0],r0[10],g1[8:0],g0[10],b1[8:0],b0[10]"},
    {11,
     1,
     0,
     12,
     {8, 8, 8},
     "m[4:0],r0[9:0],g0[9:0],b0[9:0],r1[7:0],r0[10:11],g1[7:0],g0[10:11],b1[7:0],"
     "b0[10:11]"},
    {15,
     1,
     0,
     16,
     {4, 4, 4},
     "m[4:0],r0[9:0],g0[9:0],b0[9:0],r1[3:0],r0[10:15],g1[3:0],g0[10:15],b1[3:0],"
     "b0[10:15]"},
};

// A mode's header as a list of (endpoint*3 + channel, bit) per block bit, after the
// mode bits; parsed once from the format strings above.
struct Layout {
    int mode_bits = 0, count = 0;
    uint8_t field[82] = {}, bit[82] = {};
};

Layout parse_layout(std::string_view f) {
    Layout L;
    size_t pos = 0;
    while (pos < f.size()) {
        const size_t end = std::min(f.find(',', pos), f.size());
        const std::string_view tok = f.substr(pos, end - pos);
        pos = end + 1;
        const size_t lb = tok.find('['), colon = tok.find(':');
        auto num = [&](size_t a, size_t b) {
            int v = 0;
            for (size_t k = a; k < b; ++k) v = v * 10 + (tok[k] - '0');
            return v;
        };
        const size_t rb = tok.find(']');
        const int hi = num(lb + 1, colon == std::string_view::npos ? rb : colon);
        const int lo = colon == std::string_view::npos ? hi : num(colon + 1, rb);
        // v[a:b]: successive block bits fill v's bits from b towards a (a < b reverses).
        const int step = hi >= lo ? 1 : -1;
        for (int b = lo;; b += step) {
            if (tok[0] == 'm') {
                ++L.mode_bits;
            } else {
                const int ch = tok[0] == 'r' ? 0 : tok[0] == 'g' ? 1 : 2;
                L.field[L.count] = uint8_t((tok[1] - '0') * 3 + ch);
                L.bit[L.count++] = uint8_t(b);
            }
            if (b == hi) break;
        }
    }
    return L;
}

const Layout& layout(int m) {
    static const std::array<Layout, 14> layouts = [] {
        std::array<Layout, 14> a;
        for (int k = 0; k < 14; ++k) a[k] = parse_layout(kModes[k].format);
        return a;
    }();
    return layouts[m];
}

// The index in kModes of the block's mode, or -1 for a reserved mode.
int find_mode(const uint8_t in[16]) {
    const int low2 = in[0] & 3;
    const int mn = low2 < 2 ? low2 : in[0] & 31;
    for (int k = 0; k < 14; ++k)
        if (kModes[k].mn == mn) return k;
    return -1;
}

int sign_extend(int v, int bits) {
    const int m = 1 << (bits - 1);
    v &= (1 << bits) - 1;
    return (v ^ m) - m;
}

// The spec's unquantization of an EPB-bit endpoint into the interpolation domain.
int unquantize(int x, int epb, bool is_signed) {
    if (!is_signed) {
        if (epb >= 15) return x;
        if (x == 0) return 0;
        if (x == (1 << epb) - 1) return 0xFFFF;
        return ((x << 15) + 0x4000) >> (epb - 1);
    }
    if (epb >= 16) return x;
    const bool neg = x < 0;
    const int a = neg ? -x : x;
    int unq;
    if (a == 0)
        unq = 0;
    else if (a >= (1 << (epb - 1)) - 1)
        unq = 0x7FFF;
    else
        unq = ((a << 15) + 0x4000) >> (epb - 1);
    return neg ? -unq : unq;
}

// The final step: interpolated value -> half bits (31/64 unsigned; 31/32 signed, applied
// to the magnitude with the sign bit or'ed back in).
uint16_t finish(int v, bool is_signed) {
    if (!is_signed) return uint16_t((v * 31) >> 6);
    if (v < 0) return uint16_t((((-v) * 31) >> 5) | 0x8000);
    return uint16_t((v * 31) >> 5);
}

// A half bit pattern as the integer the encoder compares: sign-magnitude for the signed
// format, negatives clamped to 0 for the unsigned one; Inf/NaN magnitudes to 0x7BFF.
int half_to_int(uint16_t h, bool is_signed) {
    const int mag = std::min(int(h & 0x7FFF), 0x7BFF);
    if (h & 0x8000) return is_signed ? -mag : 0;
    return mag;
}

int half_int_from_bits(uint16_t h, bool is_signed) {
    return is_signed && (h & 0x8000) ? -int(h & 0x7FFF)
                                     : int(h & (is_signed ? 0x7FFF : 0xFFFF));
}

// The fields of one block: endpoints as absolute EPB-bit values (signed for the signed
// format), the partition and the indices.
struct Params {
    int mode = 10;  // kModes index (10 = mode number 3)
    int partition = 0;
    int q[4][3] = {};  // endpoints e0..e3
    uint8_t idx[16] = {};
};

// The decoded interpolation-domain endpoints of P.
void unquantized(const Params& P, bool is_signed, int u[4][3]) {
    const ModeSpec& m = kModes[P.mode];
    for (int e = 0; e < 4; ++e)
        for (int c = 0; c < 3; ++c) u[e][c] = unquantize(P.q[e][c], m.epb, is_signed);
}

void decode_params(const Params& P, bool is_signed, uint16_t out[16][3]) {
    const ModeSpec& m = kModes[P.mode];
    const int ns = m.pb ? 2 : 1, ib = m.pb ? 3 : 4;
    int u[4][3];
    unquantized(P, is_signed, u);
    for (int i = 0; i < 16; ++i) {
        const int s = subset_of(ns, P.partition, i);
        for (int c = 0; c < 3; ++c)
            out[i][c] =
                finish(interpolate(u[2 * s][c], u[2 * s + 1][c], weights(ib)[P.idx[i]]),
                       is_signed);
    }
}

bool unpack(const uint8_t in[16], bool is_signed, Params& P) {
    const int k = find_mode(in);
    if (k < 0) return false;
    const ModeSpec& m = kModes[k];
    const Layout& L = layout(k);
    BitReader r(in);
    r.read(L.mode_bits);
    int raw[4][3] = {};
    for (int j = 0; j < L.count; ++j)
        raw[L.field[j] / 3][L.field[j] % 3] |= int(r.read(1)) << L.bit[j];
    P.mode = k;
    P.partition = int(r.read(m.pb));
    const int ns = m.pb ? 2 : 1, ib = m.pb ? 3 : 4, ne = 2 * ns;
    for (int c = 0; c < 3; ++c) {
        int e0 = raw[0][c];
        if (is_signed) e0 = sign_extend(e0, m.epb);
        P.q[0][c] = e0;
        for (int e = 1; e < ne; ++e) {
            int v = raw[e][c];
            if (m.tr) {
                // Deltas are sign-extended, added to e0 and wrapped at EPB bits.
                v = (e0 + sign_extend(v, m.db[c])) & ((1 << m.epb) - 1);
                if (is_signed) v = sign_extend(v, m.epb);
            } else if (is_signed) {
                v = sign_extend(v, m.epb);
            }
            P.q[e][c] = v;
        }
    }
    for (int i = 0; i < 16; ++i)
        P.idx[i] = uint8_t(r.read(ib - (is_anchor(ns, P.partition, i) ? 1 : 0)));
    return true;
}

// Whether P's endpoints are storable in its mode (deltas within their signed range).
bool storable(const Params& P) {
    const ModeSpec& m = kModes[P.mode];
    if (!m.tr) return true;
    const int ne = m.pb ? 4 : 2;
    for (int e = 1; e < ne; ++e)
        for (int c = 0; c < 3; ++c) {
            const int d = P.q[e][c] - P.q[0][c], half = 1 << (m.db[c] - 1);
            if (d < -half || d >= half) return false;
        }
    return true;
}

void pack(const Params& P, uint8_t out[16]) {
    const ModeSpec& m = kModes[P.mode];
    const Layout& L = layout(P.mode);
    int stored[4][3];
    for (int e = 0; e < 4; ++e)
        for (int c = 0; c < 3; ++c)
            stored[e][c] = (m.tr && e > 0) ? P.q[e][c] - P.q[0][c] : P.q[e][c];
    BitWriter w(out);
    w.write(uint32_t(m.mn), L.mode_bits);
    for (int j = 0; j < L.count; ++j)
        w.write(uint32_t(stored[L.field[j] / 3][L.field[j] % 3] >> L.bit[j]) & 1u, 1);
    w.write(uint32_t(P.partition), m.pb);
    const int ns = m.pb ? 2 : 1, ib = m.pb ? 3 : 4;
    for (int i = 0; i < 16; ++i)
        w.write(P.idx[i], ib - (is_anchor(ns, P.partition, i) ? 1 : 0));
}

// ---------------------------------------------------------------------------------
// Encoder

struct Input {
    int x[16][3];    // texel values as half integers (see half_to_int)
    float t[16][3];  // the same in the interpolation domain
    bool is_signed;
};

// The stored endpoint whose unquantized value is nearest the interpolation-domain v.
int quantize(float v, int epb, bool is_signed) {
    const int lo = is_signed ? -((1 << (epb - 1)) - 1) : 0;
    const int hi = is_signed ? (1 << (epb - 1)) - 1 : (1 << epb) - 1;
    if (epb >= 16 || (is_signed && epb >= 16))
        return std::clamp(int(std::lround(v)), lo, hi);
    const float scale = float(1 << (epb - 1)) / 32768.0f;
    const int guess = int(std::lround(v * scale));
    int best = lo;
    float bd = 1e30f;
    for (int q = std::max(lo, guess - 1); q <= std::min(hi, guess + 1); ++q) {
        const float d = std::fabs(float(unquantize(q, epb, is_signed)) - v);
        if (d < bd) bd = d, best = q;
    }
    return best;
}

// Assigns every texel its best index for P's endpoints; returns the squared error.
long assign(const Input& in, Params& P) {
    const ModeSpec& m = kModes[P.mode];
    const int ns = m.pb ? 2 : 1, ib = m.pb ? 3 : 4, nw = 1 << ib;
    int u[4][3], pal[2][16][3];
    unquantized(P, in.is_signed, u);
    for (int s = 0; s < ns; ++s)
        for (int k = 0; k < nw; ++k)
            for (int c = 0; c < 3; ++c)
                pal[s][k][c] = half_int_from_bits(
                    finish(interpolate(u[2 * s][c], u[2 * s + 1][c], weights(ib)[k]),
                           in.is_signed),
                    in.is_signed);
    long total = 0;
    for (int i = 0; i < 16; ++i) {
        const int s = subset_of(ns, P.partition, i);
        long best = -1;
        for (int k = 0; k < nw; ++k) {
            long d = 0;
            for (int c = 0; c < 3; ++c) {
                const long e = pal[s][k][c] - in.x[i][c];
                d += e * e;
            }
            if (best < 0 || d < best) best = d, P.idx[i] = uint8_t(k);
        }
        total += best;
    }
    return total;
}

// Quantizes float endpoints f (interpolation domain) into P, keeping transformed-mode
// deltas in range by moving e1..e3 towards e0.
void set_endpoints(const Input& in, const float f[4][3], Params& P) {
    const ModeSpec& m = kModes[P.mode];
    const int ne = m.pb ? 4 : 2;
    for (int e = 0; e < ne; ++e)
        for (int c = 0; c < 3; ++c) {
            int q = quantize(f[e][c], m.epb, in.is_signed);
            if (m.tr && e > 0) {
                const int half = 1 << (m.db[c] - 1);
                q = std::clamp(q, P.q[0][c] - half, P.q[0][c] + half - 1);
            }
            P.q[e][c] = q;
        }
}

// Swaps a subset's endpoints when its anchor index has the top bit set; false when the
// swapped endpoints no longer fit the mode's deltas.
bool fix_anchors(Params& P) {
    const ModeSpec& m = kModes[P.mode];
    const int ns = m.pb ? 2 : 1, top = (1 << (m.pb ? 3 : 4)) - 1;
    for (int s = 0; s < ns; ++s) {
        if (P.idx[anchor_of(ns, P.partition, s)] <= top / 2) continue;
        for (int c = 0; c < 3; ++c) std::swap(P.q[2 * s][c], P.q[2 * s + 1][c]);
        for (int i = 0; i < 16; ++i)
            if (subset_of(ns, P.partition, i) == s) P.idx[i] = uint8_t(top - P.idx[i]);
    }
    return storable(P);
}

// Least-squares endpoints of each subset for the indices in P (interpolation domain).
void least_squares(const Input& in, const Params& P, float f[4][3]) {
    const ModeSpec& m = kModes[P.mode];
    const int ns = m.pb ? 2 : 1, ib = m.pb ? 3 : 4;
    for (int s = 0; s < ns; ++s) {
        float A = 0, B = 0, C = 0, r0[3] = {}, r1[3] = {};
        for (int i = 0; i < 16; ++i) {
            if (subset_of(ns, P.partition, i) != s) continue;
            const float a = weights(ib)[P.idx[i]] / 64.0f, b = 1.0f - a;
            A += b * b, B += a * b, C += a * a;
            for (int c = 0; c < 3; ++c) r0[c] += b * in.t[i][c], r1[c] += a * in.t[i][c];
        }
        const float det = A * C - B * B;
        if (std::fabs(det) < 1e-6f) continue;  // keep f as it is
        for (int c = 0; c < 3; ++c) {
            f[2 * s][c] = (C * r0[c] - B * r1[c]) / det;
            f[2 * s + 1][c] = (A * r1[c] - B * r0[c]) / det;
        }
    }
}

// Principal-axis extent of each subset's targets, as initial float endpoints.
void principal_endpoints(const Input& in, int ns, int partition, float f[4][3]) {
    for (int s = 0; s < ns; ++s) {
        float mean[3] = {}, cov[3][3] = {}, n = 0;
        for (int i = 0; i < 16; ++i)
            if (subset_of(ns, partition, i) == s) {
                n += 1;
                for (int c = 0; c < 3; ++c) mean[c] += in.t[i][c];
            }
        for (float& v : mean) v /= n;
        for (int i = 0; i < 16; ++i)
            if (subset_of(ns, partition, i) == s)
                for (int a = 0; a < 3; ++a)
                    for (int b = 0; b < 3; ++b)
                        cov[a][b] += (in.t[i][a] - mean[a]) * (in.t[i][b] - mean[b]);
        float axis[3] = {1, 1, 1};
        for (int it = 0; it < 8; ++it) {
            float nv[3] = {}, mx = 0;
            for (int a = 0; a < 3; ++a) {
                for (int b = 0; b < 3; ++b) nv[a] += cov[a][b] * axis[b];
                mx = std::max(mx, std::fabs(nv[a]));
            }
            if (mx < 1e-12f) break;
            for (int a = 0; a < 3; ++a) axis[a] = nv[a] / mx;
        }
        const float norm =
            std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
        float tmin = 0, tmax = 0;
        for (int i = 0; i < 16; ++i)
            if (subset_of(ns, partition, i) == s) {
                float d = 0;
                for (int c = 0; c < 3; ++c) d += (in.t[i][c] - mean[c]) * axis[c] / norm;
                tmin = std::min(tmin, d), tmax = std::max(tmax, d);
            }
        for (int c = 0; c < 3; ++c) {
            f[2 * s][c] = mean[c] + tmin * axis[c] / norm;
            f[2 * s + 1][c] = mean[c] + tmax * axis[c] / norm;
        }
    }
}

struct Candidate {
    Params P;
    long err = -1;
};

// Quantizes f into mode k / partition, assigns indices, orders the anchors; err < 0
// when the result is not storable.
Candidate evaluate(const Input& in, int k, int partition, const float f[4][3]) {
    Candidate c;
    c.P.mode = k;
    c.P.partition = partition;
    set_endpoints(in, f, c.P);
    c.err = assign(in, c.P);
    if (!fix_anchors(c.P)) c.err = -1;
    return c;
}

// Encodes in mode k (a kModes index) and partition: principal-axis endpoints, then
// least-squares refits while they lower the error.
Candidate encode_mode(const Input& in, int k, int partition, Effort effort) {
    const int ns = kModes[k].pb ? 2 : 1;
    float f[4][3] = {};
    principal_endpoints(in, ns, partition, f);
    Candidate best = evaluate(in, k, partition, f);
    const int rounds = effort == Effort::Fast ? 1 : effort == Effort::Normal ? 2 : 4;
    Params work = best.P;
    if (best.err < 0) {  // the anchors swapped out of range: refit from the raw indices
        work.mode = k, work.partition = partition;
        set_endpoints(in, f, work);
        assign(in, work);
    }
    for (int r = 0; r < rounds && best.err != 0; ++r) {
        least_squares(in, work, f);
        const Candidate c = evaluate(in, k, partition, f);
        if (c.err < 0 || (best.err >= 0 && c.err >= best.err)) break;
        best = c, work = c.P;
    }
    return best;
}

// Ranks the 32 two-region partitions by the summed line-fit residual of their subsets.
void rank_partitions(const Input& in, std::array<uint8_t, 32>& order) {
    float score[32];
    for (int p = 0; p < 32; ++p) {
        float total = 0;
        for (int s = 0; s < 2; ++s) {
            float sum[3] = {}, sq[3][3] = {}, n = 0;
            for (int i = 0; i < 16; ++i) {
                if (kPartition2[p][i] != s) continue;
                n += 1;
                for (int a = 0; a < 3; ++a) {
                    sum[a] += in.t[i][a];
                    for (int b = 0; b < 3; ++b) sq[a][b] += in.t[i][a] * in.t[i][b];
                }
            }
            float cov[3][3], trace = 0;
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 3; ++b) cov[a][b] = sq[a][b] - sum[a] * sum[b] / n;
            for (int a = 0; a < 3; ++a) trace += cov[a][a];
            float v[3] = {1, 1, 1}, lambda = 0;
            for (int it = 0; it < 4; ++it) {
                float nv[3] = {}, mx = 0, num = 0, den = 0;
                for (int a = 0; a < 3; ++a) {
                    for (int b = 0; b < 3; ++b) nv[a] += cov[a][b] * v[b];
                    num += nv[a] * v[a], den += v[a] * v[a];
                    mx = std::max(mx, std::fabs(nv[a]));
                }
                lambda = den > 0 ? num / den : 0;
                if (mx < 1e-12f) break;
                for (int a = 0; a < 3; ++a) v[a] = nv[a] / mx;
            }
            total += std::max(0.0f, trace - lambda);
        }
        score[p] = total;
    }
    for (int p = 0; p < 32; ++p) order[p] = uint8_t(p);
    std::sort(order.begin(), order.end(), [&](uint8_t a, uint8_t b) {
        return score[a] < score[b] || (score[a] == score[b] && a < b);
    });
}

void keep_best(Candidate& best, const Candidate& c) {
    if (c.err >= 0 && (best.err < 0 || c.err < best.err)) best = c;
}

}  // namespace

void decode_bc6h_block(const uint8_t in[16], bool is_signed, uint16_t rgb_half[16][3]) {
    Params P;
    if (!unpack(in, is_signed, P)) {
        std::memset(rgb_half, 0, 16 * 3 * sizeof(uint16_t));  // reserved mode: zero
        return;
    }
    decode_params(P, is_signed, rgb_half);
}

void encode_bc6h_block(const uint16_t rgb_half[16][3], bool is_signed, Effort effort,
                       uint8_t out[16]) {
    Input in;
    in.is_signed = is_signed;
    const float to_domain = is_signed ? 32.0f / 31.0f : 64.0f / 31.0f;
    for (int i = 0; i < 16; ++i)
        for (int c = 0; c < 3; ++c) {
            in.x[i][c] = half_to_int(rgb_half[i][c], is_signed);
            in.t[i][c] = float(in.x[i][c]) * to_domain;
        }
    Candidate best;
    for (int k = 10; k < 14; ++k)  // one-region modes 3, 7, 11, 15
        keep_best(best, encode_mode(in, k, 0, effort));
    if (effort != Effort::Fast && best.err != 0) {
        std::array<uint8_t, 32> order{};
        rank_partitions(in, order);
        const int tries = effort == Effort::Max ? 8 : 2;
        for (int j = 0; j < tries && best.err != 0; ++j)
            for (int k = 0; k < 10; ++k)
                keep_best(best, encode_mode(in, k, order[j], effort));
    }
    if (best.err < 0) {
        // Unreachable in practice (mode 3 stores absolute endpoints, always storable);
        // kept so that every path writes a valid block.
        best.P = Params{};
        best.P.mode = 10;
    }
    pack(best.P, out);
}

}  // namespace texkit::compress
