// BC1 (with and without 1-bit alpha) and the colour half of BC3, written here from the
// Khronos Data Format Specification 1.3 section "BC1" and the Direct3D 11 functional
// specification (no Debian library encodes BCn at this quality; libsquish/NVTT 2.0.8
// are old and not used).
//
// Block (8 bytes, little-endian): u16 colour0, u16 colour1 (R5 G6 B5, red in the top
// bits), then u32 of 2-bit indices, texel i in bits 2i..2i+1.
// Decoding: endpoints expand to 8 bits by bit replication (r8 = r5 << 3 | r5 >> 2).
// colour0 > colour1 (as u16) or BC3: 4-colour mode, palette {c0, c1, (2 c0 + c1) / 3,
// (c0 + 2 c1) / 3}; otherwise 3-colour mode {c0, c1, (c0 + c1) / 2, transparent black}.
// The divisions truncate (the integer form NVTT's decoder uses; the specification lets
// decoders differ within 1/255, so truncation keeps us bit-exact with nvdecompress).
//
// Encoding (all efforts minimise the unweighted squared RGB error, the error PSNR sees;
// Max also tries BC1's 3-colour mode for opaque blocks, never its index 3):
//   - a block of one colour uses per-channel tables of the endpoint pair whose decoded
//     palette entry is closest to each 8-bit value (exact when representable);
//   - otherwise endpoints start at the extremes of the texels along the principal axis
//     (Fast stops there), then a least-squares refit, a total-ordering cluster fit
//     (every split of the texels sorted along the axis into consecutive runs of palette
//     entries; Normal only the splits an endpoint pair on the axis makes, and only on
//     blocks not already within squared error 8 per texel), least-squares refits and a
//     hill climb over +-1 steps of the six quantised components (see fit()).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <vector>

#include "compress/bc_common.h"
#include "compress/block_codec.h"

namespace texkit::compress {
namespace {

struct Rgb565 {
    int r = 0, g = 0, b = 0;  // 5, 6, 5 bits
    uint16_t packed() const { return uint16_t(r << 11 | g << 5 | b); }
};

int expand5(int v) {
    return v << 3 | v >> 2;
}
int expand6(int v) {
    return v << 2 | v >> 4;
}

Rgb565 unpack565(uint16_t v) {
    return {v >> 11 & 31, v >> 5 & 63, v & 31};
}

// The palette of a block; `four` selects the 4-colour mode. Entry 3 of the 3-colour
// mode is transparent black (alpha 0).
void palette(Rgb565 e0, Rgb565 e1, bool four, int pal[4][4]) {
    const int c0[3] = {expand5(e0.r), expand6(e0.g), expand5(e0.b)};
    const int c1[3] = {expand5(e1.r), expand6(e1.g), expand5(e1.b)};
    for (int c = 0; c < 3; ++c) {
        pal[0][c] = c0[c];
        pal[1][c] = c1[c];
        if (four) {
            pal[2][c] = (2 * c0[c] + c1[c]) / 3;
            pal[3][c] = (c0[c] + 2 * c1[c]) / 3;
        } else {
            pal[2][c] = (c0[c] + c1[c]) / 2;
            pal[3][c] = 0;
        }
    }
    for (int k = 0; k < 4; ++k) pal[k][3] = 255;
    if (!four) pal[3][3] = 0;
}

// Per-channel tables for one-colour blocks: for each 8-bit value, the endpoint pair
// (e0, e1) whose entry 2 of the 4-colour palette, (2 e0 + e1) / 3, is closest (entry 0
// when that is exact). Built once, 256 x 32 x 32 (x 64 for green) evaluations.
struct SingleColour {
    uint8_t e0, e1;
};
struct SingleTables {
    std::array<SingleColour, 256> r5, g6;
    SingleTables() {
        fill(r5, 5);
        fill(g6, 6);
    }
    static void fill(std::array<SingleColour, 256>& t, int bits) {
        const int n = 1 << bits;
        for (int v = 0; v < 256; ++v) {
            int best = 1 << 30;
            for (int a = 0; a < n; ++a)
                for (int b = 0; b < n; ++b) {
                    const int ea = bits == 5 ? expand5(a) : expand6(a);
                    const int eb = bits == 5 ? expand5(b) : expand6(b);
                    const int d = std::abs((2 * ea + eb) / 3 - v) * 2 + (a != b);
                    if (d < best) best = d, t[size_t(v)] = {uint8_t(a), uint8_t(b)};
                }
        }
    }
};
const SingleTables& single_tables() {
    static const SingleTables t;
    return t;
}

Rgb565 quantise(const float c[3]) {
    auto q = [](float v, int maxv) {
        return std::clamp(int(std::lrint(v / 255.f * float(maxv))), 0, maxv);
    };
    return {q(c[0], 31), q(c[1], 63), q(c[2], 31)};
}

// Texels to fit: the opaque ones (all, unless punch-through).
struct Texels {
    int n = 0;
    float p[16][3];
    float soa[3][16] = {};  // the same values channel by channel (for vectorised loops)
    int index_of[16];       // position in the block of texel k
};

// Best palette entry per texel and the total squared error. `entries` is 4 or 3.
// Float arithmetic on integer values (exact: sums stay below 2^24), texels innermost
// so that the compiler vectorises; ties keep the lower entry.
int assign(const Texels& t, const int pal[4][4], int entries, uint8_t idx[16]) {
    float best[16], bi[16];
    for (int e = 0; e < entries; ++e) {
        const float r = float(pal[e][0]), g = float(pal[e][1]), b = float(pal[e][2]);
        for (int k = 0; k < 16; ++k) {
            const float dr = t.soa[0][k] - r, dg = t.soa[1][k] - g, db = t.soa[2][k] - b;
            const float d = dr * dr + dg * dg + db * db;
            const bool take = e == 0 || d < best[k];
            best[k] = take ? d : best[k];
            bi[k] = take ? float(e) : bi[k];
        }
    }
    float total = 0.f;
    for (int k = 0; k < t.n; ++k) total += best[k], idx[k] = uint8_t(bi[k]);
    return int(total);
}

// Endpoints minimising sum |a_k e0 + b_k e1 - p_k|^2 for the weights of the given
// indices (least squares, 2x2 normal equations per channel). False when singular.
bool least_squares(const Texels& t, const uint8_t idx[16], bool four, float e0[3],
                   float e1[3]) {
    static const float w4[4] = {1.f, 0.f, 2.f / 3.f, 1.f / 3.f};
    static const float w3[3] = {1.f, 0.f, 0.5f};
    double aa = 0, ab = 0, bb = 0, ap[3] = {}, bp[3] = {};
    for (int k = 0; k < t.n; ++k) {
        const double a = four ? w4[idx[k]] : w3[idx[k]], b = 1.0 - a;
        aa += a * a, ab += a * b, bb += b * b;
        for (int c = 0; c < 3; ++c) ap[c] += a * t.p[k][c], bp[c] += b * t.p[k][c];
    }
    const double det = aa * bb - ab * ab;
    if (std::fabs(det) < 1e-9) return false;
    for (int c = 0; c < 3; ++c) {
        e0[c] = float((ap[c] * bb - bp[c] * ab) / det);
        e1[c] = float((bp[c] * aa - ap[c] * ab) / det);
    }
    return true;
}

// The texels' mean and principal axis (8 power iterations from the grey axis on the
// covariance; not normalised, zero for a one-colour set).
void principal_axis(const Texels& t, float mean[3], float axis[3]) {
    for (int c = 0; c < 3; ++c) mean[c] = 0.f, axis[c] = 1.f;
    for (int k = 0; k < t.n; ++k)
        for (int c = 0; c < 3; ++c) mean[c] += t.p[k][c] / float(t.n);
    float cov[6] = {};  // xx xy xz yy yz zz
    for (int k = 0; k < t.n; ++k) {
        const float d[3] = {t.p[k][0] - mean[0], t.p[k][1] - mean[1], t.p[k][2] - mean[2]};
        cov[0] += d[0] * d[0], cov[1] += d[0] * d[1], cov[2] += d[0] * d[2];
        cov[3] += d[1] * d[1], cov[4] += d[1] * d[2], cov[5] += d[2] * d[2];
    }
    for (int it = 0; it < 8; ++it) {
        const float v[3] = {cov[0] * axis[0] + cov[1] * axis[1] + cov[2] * axis[2],
                            cov[1] * axis[0] + cov[3] * axis[1] + cov[4] * axis[2],
                            cov[2] * axis[0] + cov[4] * axis[1] + cov[5] * axis[2]};
        const float m = std::max({std::fabs(v[0]), std::fabs(v[1]), std::fabs(v[2])});
        if (m < 1e-12f) {
            if (it == 0) axis[0] = axis[1] = axis[2] = 0.f;
            break;
        }
        for (int c = 0; c < 3; ++c) axis[c] = v[c] / m;
    }
}

// Extremes of the texels along the axis through the mean: the starting endpoints.
void principal_extremes(const Texels& t, const float mean[3], const float axis[3],
                        float e0[3], float e1[3]) {
    float lo = 0.f, hi = 0.f;
    for (int k = 0; k < t.n; ++k) {
        const float d = (t.p[k][0] - mean[0]) * axis[0] + (t.p[k][1] - mean[1]) * axis[1] +
                        (t.p[k][2] - mean[2]) * axis[2];
        lo = std::min(lo, d), hi = std::max(hi, d);
    }
    const float n2 =
        std::max(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2], 1e-12f);
    for (int c = 0; c < 3; ++c) {
        e0[c] = mean[c] + axis[c] * hi / n2;
        e1[c] = mean[c] + axis[c] * lo / n2;
    }
}

// Total-ordering cluster fit. The entries of a palette lie in order along its segment
// (4-colour: weights 1, 2/3, 1/3, 0 of e0; 3-colour: 1, 1/2, 0), so the indices of a
// good fit split the texels, sorted by their projection on the principal axis, into
// consecutive runs. For each split (i <= j <= k: runs [0,i), [i,j), [j,k), [k,n)) the
// least-squares endpoints come from prefix sums of the sorted texels; they are rounded
// to 5:6:5 and scored with the split's indices in closed form (error minus the constant
// sum |x|^2). Cost: (n+1)(n+2)(n+3)/6 splits (969 for 16 texels; 3-colour: 153), about
// 60 flops each. Returns false when no split has a solvable system (one-run blocks).
struct SortedSums {
    int n = 0;
    float px[17], py[17], pz[17];  // prefix sums of the texels in projection order
    float key[16];                 // the projections, ascending
};

SortedSums sorted_sums(const Texels& t, const float axis[3]) {
    float key[16];
    int order[16];
    for (int k = 0; k < t.n; ++k) {
        key[k] = t.p[k][0] * axis[0] + t.p[k][1] * axis[1] + t.p[k][2] * axis[2];
        order[k] = k;
    }
    std::sort(order, order + t.n,
              [&](int a, int b) { return key[a] < key[b] || (key[a] == key[b] && a < b); });
    SortedSums s;
    s.n = t.n;
    s.px[0] = s.py[0] = s.pz[0] = 0.f;
    for (int k = 0; k < t.n; ++k) {
        const float* p = t.p[order[k]];
        s.key[k] = key[order[k]];
        s.px[k + 1] = s.px[k] + p[0], s.py[k + 1] = s.py[k] + p[1];
        s.pz[k + 1] = s.pz[k] + p[2];
    }
    return s;
}

struct SplitFit {
    float score = 1e30f;
    float e0[3] = {}, e1[3] = {};
};

// The splits of n texels into runs for one mode, with the split-only terms of the
// 2x2 normal equations: the weight sums aa = sum a^2, ab = sum a b, bb = sum b^2 and
// 1 / (aa bb - ab^2). Splits with a singular system (every texel in one run) are left
// out. ax of split m is w * (P[i] + P[j] + P[k]) with P the prefix sums (P[17] = 0
// stands in for k in the 3-colour mode) and w = 1/3 or 1/2. Built once for every n and
// mode (about 200 KB in all, most of it the 4-colour (i, j, k) -> m lookups).
struct SplitTable {
    int count = 0;
    float w = 0.f;
    std::vector<uint8_t> i, j, k;
    std::vector<float> aa, ab, bb, inv;
    std::vector<int16_t> pos = std::vector<int16_t>(18 * 18 * 18, -1);  // (i,j,k) -> m
    void add(int ii, int jj, int kk, double a, double b_a, int n) {
        const double b = double(n) - a - 2.0 * b_a, det = a * b - b_a * b_a;
        if (det < 1e-6) return;
        pos[size_t((ii * 18 + jj) * 18 + kk)] = int16_t(count);
        i.push_back(uint8_t(ii)), j.push_back(uint8_t(jj)), k.push_back(uint8_t(kk));
        aa.push_back(float(a)), ab.push_back(float(b_a)), bb.push_back(float(b));
        inv.push_back(float(1.0 / det));
        ++count;
    }
};
struct SplitTables {
    SplitTable four[17], three[17];
    SplitTables() {
        for (int n = 1; n <= 16; ++n) {
            four[n].w = 1.f / 3.f, three[n].w = 0.5f;
            for (int i = 0; i <= n; ++i)
                for (int j = i; j <= n; ++j) {
                    // weights 1 (run 0), 1/2, 0
                    three[n].add(i, j, 17, i + (j - i) / 4.0, (j - i) / 4.0, n);
                    for (int k = j; k <= n; ++k)  // weights 1 (run 0), 2/3, 1/3, 0
                        four[n].add(i, j, k, i + (4 * (j - i) + (k - j)) / 9.0,
                                    2 * (k - i) / 9.0, n);
                }
            three[n].pos = {};  // only the 4-colour splits are looked up (pruning)
        }
    }
};
const SplitTables& split_tables() {
    static const SplitTables t;
    return t;
}

// 8-bit value of the 5- or 6-bit grid point nearest v (v clamped to [0, 255]).
inline float snap(float v, float scale, int bits) {
    const float c = v < 0.f ? 0.f : v > 255.f ? 255.f : v;  // branch-free: vectorises
    const int q = int(c * scale + 0.5f);
    return float(q << (8 - bits) | q >> (2 * bits - 8));
}

// The quantised least-squares endpoints of one channel of a split and their error with
// the split's weights, minus the constant sum x^2 (so it may be negative).
inline float channel_score(float a, float tot, float aa, float ab, float bb, float inv,
                           float scale, int bits, float* q0, float* q1) {
    const float b = tot - a;
    *q0 = snap((a * bb - b * ab) * inv, scale, bits);
    *q1 = snap((b * aa - a * ab) * inv, scale, bits);
    return *q0 * (aa * *q0 + 2.f * ab * *q1 - 2.f * a) + *q1 * (bb * *q1 - 2.f * b);
}

// The 4-colour splits that some endpoint pair along the axis makes exactly: with the
// endpoints' projections L < H, the runs end at the thresholds L + (H - L) {1/6, 1/2,
// 5/6}, so given the first and last boundaries (i, k) the middle one j can only be
// where the midpoint of the first and third thresholds falls. About 250 of the 969
// splits of 16 texels; on photographs the dropped splits rarely win. Appends positions
// in `tab` to `list` and returns their count.
int consistent_splits(const SortedSums& s, const SplitTable& tab, int16_t list[969]) {
    const int n = s.n;
    const float inf = 1e30f;
    int count = 0;
    for (int i = 0; i <= n; ++i) {
        const float lo1 = i > 0 ? s.key[i - 1] : -inf, hi1 = i < n ? s.key[i] : inf;
        for (int k = i; k <= n; ++k) {
            const float lo3 = k > 0 ? s.key[k - 1] : -inf, hi3 = k < n ? s.key[k] : inf;
            const float A = lo1 <= -inf || lo3 <= -inf ? -inf : (lo1 + lo3) / 2.f;
            const float B = hi1 >= inf || hi3 >= inf ? inf : (hi1 + hi3) / 2.f;
            int j = i;
            while (j < k && s.key[j] < A) ++j;
            for (; j <= k; ++j) {
                const int m = tab.pos[size_t((i * 18 + j) * 18 + k)];
                if (m >= 0) list[count++] = int16_t(m);
                if (j >= n || s.key[j] >= B) break;
            }
        }
    }
    return count;
}

// The best split of the sorted texels (see SortedSums) for the 4- or 3-colour mode:
// every split of `tab` (or, if `pruned`, only the consistent ones) scored in a flat loop
// that the compiler vectorises, the winner's endpoints recomputed.
SplitFit cluster_fit(const SortedSums& s, bool four, bool pruned) {
    const SplitTable& tab = four ? split_tables().four[s.n] : split_tables().three[s.n];
    SplitFit best;
    if (tab.count == 0) return best;
    alignas(32) int16_t list[969];
    int count = tab.count;
    if (pruned && four) {
        count = consistent_splits(s, tab, list);
    } else {
        for (int m = 0; m < count; ++m) list[m] = int16_t(m);
    }
    if (count == 0) return best;
    alignas(32) float ax[3][969], score[969], aa[969], ab[969], bb[969], inv[969];
    for (int l = 0; l < count; ++l) {
        const int m = list[l];
        aa[l] = tab.aa[size_t(m)], ab[l] = tab.ab[size_t(m)];
        bb[l] = tab.bb[size_t(m)], inv[l] = tab.inv[size_t(m)];
    }
    const float* P[3] = {s.px, s.py, s.pz};
    const float tot[3] = {s.px[s.n], s.py[s.n], s.pz[s.n]};
    for (int c = 0; c < 3; ++c) {
        float p[18];
        std::copy(P[c], P[c] + s.n + 1, p);
        p[17] = 0.f;
        for (int l = 0; l < count; ++l) {
            const size_t m = size_t(list[l]);
            ax[c][l] = tab.w * (p[tab.i[m]] + p[tab.j[m]] + p[tab.k[m]]);
        }
    }
    const float s5 = 31.f / 255.f, s6 = 63.f / 255.f;
    for (int l = 0; l < count; ++l) score[l] = 0.f;
    for (int c = 0; c < 3; ++c) {  // one pass per channel: each vectorises
        const float sc = c == 1 ? s6 : s5, t = tot[c];
        const int bits = c == 1 ? 6 : 5;
        const float* a = ax[c];
        for (int l = 0; l < count; ++l) {
            float q0, q1;
            score[l] +=
                channel_score(a[l], t, aa[l], ab[l], bb[l], inv[l], sc, bits, &q0, &q1);
        }
    }
    int bl = 0;
    for (int l = 1; l < count; ++l)
        if (score[l] < score[bl]) bl = l;
    best.score = score[bl];
    for (int c = 0; c < 3; ++c)
        channel_score(ax[c][bl], tot[c], aa[bl], ab[bl], bb[bl], inv[bl], c == 1 ? s6 : s5,
                      c == 1 ? 6 : 5, &best.e0[c], &best.e1[c]);
    return best;
}

struct Candidate {
    Rgb565 e0, e1;
    int error = 1 << 30;
    uint8_t idx[16] = {};
};

// Error of endpoints (e0, e1) in the given mode; the palette order is fixed later.
void evaluate(const Texels& t, Rgb565 e0, Rgb565 e1, bool four, Candidate* best) {
    int pal[4][4];
    palette(e0, e1, four, pal);
    Candidate c;
    c.e0 = e0, c.e1 = e1;
    c.error = assign(t, pal, four ? 4 : 3, c.idx);
    if (c.error < best->error) *best = c;
}

// Least-squares endpoints for the current indices, re-quantised, while that improves.
void refine(const Texels& t, bool four, int rounds, Candidate* best) {
    float f0[3], f1[3];
    for (int r = 0; r < rounds; ++r) {
        const int before = best->error;
        if (!least_squares(t, best->idx, four, f0, f1)) break;
        evaluate(t, quantise(f0), quantise(f1), four, best);
        if (best->error >= before) break;
    }
}

// +-1 steps of each of the six quantised components while one improves, at most
// `passes` sweeps.
// Per quantised component of (e0, e1), the direction (-1 or +1) in which the linear
// model of the error (texel k decoded as a_k e0 + (1 - a_k) e1 for its index) falls.
void descent_steps(const Texels& t, const Candidate& c, bool four, int step[6]) {
    static const float w4[4] = {1.f, 0.f, 2.f / 3.f, 1.f / 3.f};
    static const float w3[3] = {1.f, 0.f, 0.5f};
    const float e0[3] = {float(expand5(c.e0.r)), float(expand6(c.e0.g)),
                         float(expand5(c.e0.b))};
    const float e1[3] = {float(expand5(c.e1.r)), float(expand6(c.e1.g)),
                         float(expand5(c.e1.b))};
    float g[6] = {};
    for (int k = 0; k < t.n; ++k) {
        const float a = four ? w4[c.idx[k]] : w3[c.idx[k]];
        for (int ch = 0; ch < 3; ++ch) {
            const float r = a * e0[ch] + (1.f - a) * e1[ch] - t.p[k][ch];
            g[ch] += a * r, g[3 + ch] += (1.f - a) * r;
        }
    }
    for (int i = 0; i < 6; ++i) step[i] = g[i] > 0.f ? -1 : 1;
}

// +-1 steps of each of the six quantised components while one improves, at most
// `passes` sweeps. `both`: try both directions; otherwise only the descent direction
// of each component (descent_steps; half the evaluations).
void hill_climb(const Texels& t, bool four, int passes, bool both, Candidate* best) {
    for (bool improved = true; improved && best->error > 0 && passes-- > 0;) {
        improved = false;
        int dir[6];
        if (!both) descent_steps(t, *best, four, dir);
        for (int comp = 0; comp < 6; ++comp)
            for (int step : {-1, 1}) {
                if (!both && step != dir[comp]) continue;
                Rgb565 e[2] = {best->e0, best->e1};
                int* v[6] = {&e[0].r, &e[0].g, &e[0].b, &e[1].r, &e[1].g, &e[1].b};
                const int maxv = comp % 3 == 1 ? 63 : 31;
                *v[comp] += step;
                if (*v[comp] < 0 || *v[comp] > maxv) continue;
                const int before = best->error;
                evaluate(t, e[0], e[1], four, best);
                improved |= best->error < before;
            }
    }
}

// Fit the texels with 4 (or 3) palette entries at the given effort. Fast: principal-axis
// extremes, nothing else. Normal: one least-squares round; then, unless the block is
// already within squared error 8 per texel, the cluster fit over the consistent splits
// (consistent_splits); one more least-squares round and up to two hill-climb sweeps in
// each component's descent direction only (descent_steps). Max: the
// cluster fit over every split, repeated twice on the axis of its own endpoints,
// 8 least-squares rounds, hill climb to convergence.
Candidate fit(const Texels& t, bool four, Effort effort) {
    Candidate best;
    float mean[3], axis[3], f0[3], f1[3];
    principal_axis(t, mean, axis);
    principal_extremes(t, mean, axis, f0, f1);
    evaluate(t, quantise(f0), quantise(f1), four, &best);
    if (effort == Effort::Fast) return best;
    refine(t, four, 1, &best);
    const bool max = effort == Effort::Max;
    const int fits = max ? 3 : best.error > 8 * t.n ? 1 : 0;
    for (int f = 0; f < fits && best.error > 0; ++f) {
        const SplitFit c = cluster_fit(sorted_sums(t, axis), four, !max);
        if (c.score >= 1e30f) break;
        evaluate(t, quantise(c.e0), quantise(c.e1), four, &best);
        for (int ch = 0; ch < 3; ++ch) axis[ch] = c.e0[ch] - c.e1[ch];
    }
    refine(t, four, max ? 8 : 1, &best);
    hill_climb(t, four, max ? 1 << 20 : 2, max, &best);
    return best;
}

// Writes the block: orders endpoints for the mode and remaps indices accordingly.
// `transparent` marks texels that take index 3 of the 3-colour mode.
void write_block(Candidate c, bool four, const Texels& t, const bool transparent[16],
                 uint8_t out[8]) {
    uint16_t p0 = c.e0.packed(), p1 = c.e1.packed();
    uint8_t idx[16] = {};
    for (int k = 0; k < t.n; ++k) idx[t.index_of[k]] = c.idx[k];
    if (four) {
        if (p0 < p1) {  // 4-colour mode needs p0 > p1: swap, index 0<->1, 2<->3
            std::swap(p0, p1);
            for (uint8_t& i : idx) i ^= 1;
        } else if (p0 == p1) {
            for (uint8_t& i : idx) i = 0;  // every entry but 3 is the colour
        }
    } else if (p0 > p1) {  // 3-colour mode needs p0 <= p1: swap, index 0<->1
        std::swap(p0, p1);
        for (uint8_t& i : idx)
            if (i < 2) i ^= 1;
    }
    for (int i = 0; i < 16; ++i)
        if (transparent[i]) idx[i] = 3;
    uint32_t bits = 0;
    for (int i = 0; i < 16; ++i) bits |= uint32_t(idx[i]) << (2 * i);
    store_u16(out, p0);
    store_u16(out + 2, p1);
    store_u32(out + 4, bits);
}

bool one_colour(const Texels& t) {
    for (int k = 1; k < t.n; ++k)
        for (int c = 0; c < 3; ++c)
            if (t.p[k][c] != t.p[0][c]) return false;
    return true;
}

// The single-colour fit from the tables (entry 2 of the 4-colour mode).
Candidate single_colour_fit(const Texels& t) {
    const SingleTables& s = single_tables();
    const int r = int(t.p[0][0]), g = int(t.p[0][1]), b = int(t.p[0][2]);
    Candidate c;
    c.e0 = {s.r5[size_t(r)].e0, s.g6[size_t(g)].e0, s.r5[size_t(b)].e0};
    c.e1 = {s.r5[size_t(r)].e1, s.g6[size_t(g)].e1, s.r5[size_t(b)].e1};
    int pal[4][4];
    palette(c.e0, c.e1, true, pal);
    c.error = 0;
    for (int k = 0; k < t.n; ++k) c.idx[k] = 2;
    for (int ch = 0; ch < 3; ++ch) {
        const int d = pal[2][ch] - int(t.p[0][ch]);
        c.error += d * d * t.n;
    }
    return c;
}

// Shared by BC1 and BC3's colour block; `punchthrough`: alpha < 128 -> transparent;
// `allow_three`: the 3-colour mode may hold opaque blocks (BC1 only).
void encode_colour(const uint8_t rgba[16][4], bool punchthrough, bool allow_three,
                   Effort effort, uint8_t out[8]) {
    Texels t;
    bool transparent[16] = {};
    for (int i = 0; i < 16; ++i) {
        transparent[i] = punchthrough && rgba[i][3] < 128;
        if (transparent[i]) continue;
        for (int c = 0; c < 3; ++c) t.p[t.n][c] = t.soa[c][t.n] = rgba[i][c];
        t.index_of[t.n++] = i;
    }
    if (t.n == 0) {  // all transparent: c0 = c1 = 0, every index 3
        std::memset(out, 0, 4);
        store_u32(out + 4, 0xffffffffu);
        return;
    }
    bool four = t.n == 16;  // any transparent texel needs the 3-colour mode
    Candidate c = four && one_colour(t) ? single_colour_fit(t) : fit(t, four, effort);
    if (four && c.error > 0 && one_colour(t)) {
        Candidate f = fit(t, true, effort);  // the table is optimal for entry 2 only
        if (f.error < c.error) c = f;
    }
    // Opaque BC1 may also use the 3-colour mode without its transparent entry (the
    // block still decodes opaque): {c0, c1, (c0 + c1) / 2} fits some blocks better.
    // Not for BC3, whose colour half always decodes as 4-colour.
    if (four && allow_three && c.error > 0 && effort == Effort::Max) {
        Candidate f = fit(t, false, effort);
        if (f.error < c.error) c = f, four = false;
    }
    write_block(c, four, t, transparent, out);
}

}  // namespace

void decode_colour_block(const uint8_t in[8], bool force_four, uint8_t rgba[16][4]) {
    const uint16_t p0 = load_u16(in), p1 = load_u16(in + 2);
    const uint32_t bits = load_u32(in + 4);
    int pal[4][4];
    palette(unpack565(p0), unpack565(p1), force_four || p0 > p1, pal);
    for (int i = 0; i < 16; ++i) {
        const int e = int(bits >> (2 * i) & 3);
        for (int c = 0; c < 4; ++c) rgba[i][c] = uint8_t(pal[e][c]);
    }
}

void encode_colour_block(const uint8_t rgba[16][4], bool punchthrough, Effort effort,
                         uint8_t out[8]) {
    encode_colour(rgba, punchthrough, false, effort, out);  // BC3: 4-colour only
}

void encode_bc1_block(const uint8_t rgba[16][4], bool allow_punchthrough, Effort effort,
                      uint8_t out[8]) {
    encode_colour(rgba, allow_punchthrough, true, effort, out);
}

void decode_bc1_block(const uint8_t in[8], uint8_t rgba[16][4]) {
    decode_colour_block(in, false, rgba);
}

}  // namespace texkit::compress
