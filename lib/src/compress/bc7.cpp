// BC7 (BPTC UNORM) block decoder and encoder, written from the format specification
// (ARB_texture_compression_bptc / Khronos Data Format Specification 1.3, "BC7"); Debian
// has no BC7 encoder library. Conventions are those of block_codec.h.
//
// Encoder outline (per block, single-threaded, deterministic):
//   1. candidate modes by effort (opaque blocks skip the alpha-only work);
//   2. for partitioned modes, every partition of the mode is ranked by the residual of a
//      least-squares line fit per subset (trace minus the largest eigenvalue of the
//      subset's covariance: the error of the best unquantized line; all 64 partitions
//      at once, vectorized), and only the best few are encoded in full (below Max,
//      none whose residual already reaches the best error so far);
//   3. per subset: endpoints from the principal axis, then rounds (1 below Max, 4 at
//      Max) of "assign each texel its index; least-squares endpoints for those indices;
//      quantize with the nearest p-bits (all p-bit combinations at Max)", keeping the
//      best; +-1 steps on the quantized endpoint channels follow (every fit at Max, the
//      winner at Normal). Below Max a texel gets the index nearest its projection on
//      the endpoint segment; Max also scores the neighbouring indices, then all;
//   4. the candidate with the least squared RGBA error is packed.
// Error metric: sum of squared differences of the four 8-bit channels (alpha counts as
// much as a colour channel; opaque-only modes pay for the alpha they cannot store).
#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <cstring>

#include "compress/bc_tables.h"
#include "compress/block_codec.h"

namespace texkit::compress {
namespace {

using namespace bptc;

// Table.M: subsets, partition bits, rotation bits, index-selection bits, colour bits,
// alpha bits, per-endpoint p-bits, shared p-bits, index bits, secondary index bits.
struct ModeInfo {
    int ns, pb, rb, isb, cb, ab, epb, spb, ib, ib2;
};
constexpr ModeInfo kModes[8] = {
    {3, 4, 0, 0, 4, 0, 1, 0, 3, 0}, {2, 6, 0, 0, 6, 0, 0, 1, 3, 0},
    {3, 6, 0, 0, 5, 0, 0, 0, 2, 0}, {2, 6, 0, 0, 7, 0, 1, 0, 2, 0},
    {1, 0, 2, 1, 5, 6, 0, 0, 2, 3}, {1, 0, 2, 0, 7, 8, 0, 0, 2, 2},
    {1, 0, 0, 0, 7, 7, 1, 0, 4, 0}, {2, 6, 0, 0, 5, 5, 1, 0, 2, 0}};

// The fields of one block, as stored (endpoints without their p-bit).
struct Params {
    int mode = 0, partition = 0, rotation = 0, isb = 0;
    int ep[3][2][4] = {};  // [subset][endpoint][channel], colour then alpha bits
    int pbit[3][2] = {};   // per endpoint; a shared p-bit is stored in both
    uint8_t idx[16] = {}, idx2[16] = {};
};

// An n-bit value (n = bits + p-bit) widened to 8 bits by replicating its top bits.
int expand(int q, int p, int bits) {
    int n = bits, v = q;
    if (p >= 0) v = (v << 1) | p, ++n;
    v <<= 8 - n;
    return v | (v >> n);
}

void pack(const Params& P, uint8_t out[16]) {
    const ModeInfo& m = kModes[P.mode];
    BitWriter w(out);
    w.write(1u << P.mode, P.mode + 1);
    w.write(uint32_t(P.partition), m.pb);
    w.write(uint32_t(P.rotation), m.rb);
    w.write(uint32_t(P.isb), m.isb);
    for (int c = 0; c < 4; ++c)
        for (int s = 0; s < m.ns; ++s)
            for (int e = 0; e < 2; ++e)
                w.write(uint32_t(P.ep[s][e][c]), c < 3 ? m.cb : m.ab);
    for (int s = 0; s < m.ns; ++s)
        for (int e = 0; e < 2; ++e)
            if (m.epb) w.write(uint32_t(P.pbit[s][e]), 1);
    for (int s = 0; s < m.ns; ++s)
        if (m.spb) w.write(uint32_t(P.pbit[s][0]), 1);
    for (int i = 0; i < 16; ++i)
        w.write(P.idx[i], m.ib - (is_anchor(m.ns, P.partition, i) ? 1 : 0));
    for (int i = 0; i < 16 && m.ib2; ++i) w.write(P.idx2[i], m.ib2 - (i == 0 ? 1 : 0));
}

// Returns false for the reserved mode (low byte 0).
bool unpack(const uint8_t in[16], Params& P) {
    if (in[0] == 0) return false;
    int mode = 0;
    while (!((in[0] >> mode) & 1)) ++mode;
    const ModeInfo& m = kModes[mode];
    BitReader r(in);
    r.read(mode + 1);
    P.mode = mode;
    P.partition = int(r.read(m.pb));
    P.rotation = int(r.read(m.rb));
    P.isb = int(r.read(m.isb));
    for (int c = 0; c < 4; ++c)
        for (int s = 0; s < m.ns; ++s)
            for (int e = 0; e < 2; ++e) P.ep[s][e][c] = int(r.read(c < 3 ? m.cb : m.ab));
    for (int s = 0; s < m.ns; ++s)
        for (int e = 0; e < 2; ++e) P.pbit[s][e] = m.epb ? int(r.read(1)) : 0;
    for (int s = 0; s < m.ns; ++s)
        if (m.spb) P.pbit[s][0] = P.pbit[s][1] = int(r.read(1));
    for (int i = 0; i < 16; ++i)
        P.idx[i] = uint8_t(r.read(m.ib - (is_anchor(m.ns, P.partition, i) ? 1 : 0)));
    for (int i = 0; i < 16 && m.ib2; ++i) P.idx2[i] = uint8_t(r.read(m.ib2 - (i == 0)));
    return true;
}

// The 8-bit endpoint channel c of subset s, endpoint e (alpha 255 in modes without it).
int endpoint8(const Params& P, int s, int e, int c) {
    const ModeInfo& m = kModes[P.mode];
    const int bits = c < 3 ? m.cb : m.ab;
    if (bits == 0) return 255;
    return expand(P.ep[s][e][c], (m.epb || m.spb) ? P.pbit[s][e] : -1, bits);
}

void decode(const Params& P, uint8_t rgba[16][4]) {
    const ModeInfo& m = kModes[P.mode];
    for (int i = 0; i < 16; ++i) {
        const int s = subset_of(m.ns, P.partition, i);
        // Colour takes the secondary indices when the selection bit is 1; alpha takes
        // the secondary indices when there are any and the bit is 0.
        int ci = P.idx[i], cbits = m.ib, ai = P.idx[i], abits = m.ib;
        if (m.ib2) {
            if (P.isb)
                ci = P.idx2[i], cbits = m.ib2;
            else
                ai = P.idx2[i], abits = m.ib2;
        }
        for (int c = 0; c < 4; ++c) {
            const int w = c < 3 ? weights(cbits)[ci] : weights(abits)[ai];
            rgba[i][c] =
                uint8_t(interpolate(endpoint8(P, s, 0, c), endpoint8(P, s, 1, c), w));
        }
        if (P.rotation) std::swap(rgba[i][3], rgba[i][P.rotation - 1]);
    }
}

// ---------------------------------------------------------------------------------
// Encoder

// How one subset's endpoints are stored: channels [c0, c1), `bits` per channel, p-bits
// none (0), one per endpoint (1) or one shared by both (2), and the index width; and how
// many palette entries each side of a texel's projected index the assignment scores.
struct FitSpec {
    int c0, c1, bits, pbits, index_bits, neighbours;
};

// How hard one candidate is fitted: `effort` sets the least-squares rounds, the p-bit
// search (all combinations above Fast) and the exact final assignment (Max); `passes`
// the +-1 endpoint sweeps; `neighbours` the index search width (FitSpec).
struct Search {
    Effort effort;
    int passes, neighbours;
};

struct SubsetFit {
    int q[2][4] = {};
    int p[2] = {0, 0};
    uint8_t idx[16] = {};
    long err = -1;
};

struct Texels {
    int px[16][4];
    uint8_t list[16];  // the texel numbers of the subset
    int n;
};

// For each position 0..kNearSteps along the endpoint segment (in kNearSteps-ths), the
// nearest weight index of a 2-, 3- or 4-bit index set. The weights are in 64ths; a
// position in 64ths would misplace texels that lie between two midpoints (costing
// about 0.1 dB when only the projected index is scored), so the table is 16x finer.
constexpr int kNearSteps = 1024;
const uint8_t* nearest_index(int index_bits) {
    static const auto tables = [] {
        std::array<std::array<uint8_t, kNearSteps + 1>, 5> t{};
        for (int bits = 2; bits <= 4; ++bits)
            for (int pos = 0; pos <= kNearSteps; ++pos) {
                int best = 0;
                const int scale = kNearSteps / 64;
                for (int k = 1; k < (1 << bits); ++k)
                    if (std::abs(weights(bits)[k] * scale - pos) <
                        std::abs(weights(bits)[best] * scale - pos))
                        best = k;
                t[bits][pos] = uint8_t(best);
            }
        return t;
    }();
    return tables[index_bits].data();
}

// Assigns each texel of the subset its best index for the decoded endpoints e8 and
// returns the squared error over the spec's channels. The projection on the endpoint
// segment gives a first index; it and `neighbours` entries each side of it are scored
// exactly (the palette is not exactly uniform and the error is per channel), or all
// indices when `exhaustive`. Scoring the projected index alone (neighbours 0) costs a
// third and loses about 0.01 dB on photographs.
// The channel range is a template parameter so the per-channel loops unroll.
// Stops as soon as the running error exceeds `limit` (the caller then rejects the
// candidate: the returned error is > limit, the indices are incomplete).
template <int C0, int C1>
long assign_channels(const Texels& t, int index_bits, int neighbours, const int e8[2][4],
                     uint8_t idx[16], bool exhaustive, long limit) {
    const int nw = 1 << index_bits;
    const uint8_t* w = weights(index_bits);
    const uint8_t* near = nearest_index(index_bits);
    int pal[16][4], dir[4] = {}, len2 = 0;
    for (int c = C0; c < C1; ++c) {
        dir[c] = e8[1][c] - e8[0][c];
        len2 += dir[c] * dir[c];
    }
    const float scale = len2 > 0 ? float(kNearSteps) / float(len2) : 0.0f;
    for (int k = 0; k < nw; ++k)
        for (int c = C0; c < C1; ++c) pal[k][c] = interpolate(e8[0][c], e8[1][c], w[k]);
    long total = 0;
    for (int j = 0; j < t.n; ++j) {
        const int* x = t.px[t.list[j]];
        int lo = 0, hi = nw - 1;
        if (!exhaustive) {
            int dot = 0;
            for (int c = C0; c < C1; ++c) dot += (x[c] - e8[0][c]) * dir[c];
            const int pos = std::clamp(int(float(dot) * scale + 0.5f), 0, kNearSteps);
            const int k0 = near[pos];
            lo = std::max(0, k0 - neighbours), hi = std::min(nw - 1, k0 + neighbours);
        }
        int best = 1 << 30, bk = lo;
        for (int k = lo; k <= hi; ++k) {
            int d = 0;
            for (int c = C0; c < C1; ++c) d += (pal[k][c] - x[c]) * (pal[k][c] - x[c]);
            if (d < best) best = d, bk = k;
        }
        idx[j] = uint8_t(bk);
        total += best;
        if (total > limit) return total;
    }
    return total;
}

long assign(const Texels& t, const FitSpec& f, const int e8[2][4], uint8_t idx[16],
            bool exhaustive = false, long limit = LONG_MAX) {
    if (f.c0 == 0 && f.c1 == 4)
        return assign_channels<0, 4>(t, f.index_bits, f.neighbours, e8, idx, exhaustive,
                                     limit);
    if (f.c0 == 0 && f.c1 == 3)
        return assign_channels<0, 3>(t, f.index_bits, f.neighbours, e8, idx, exhaustive,
                                     limit);
    return assign_channels<3, 4>(t, f.index_bits, f.neighbours, e8, idx, exhaustive, limit);
}

// The stored value (and the decoded 8-bit value) nearest to v (in [0, 255]) for p-bit p
// (-1: none) at `bits` (4..8) bits: a table per (bits, p) over the rounded value,
// built once.
int quantize(float v, int p, int bits, int& q) {
    static const auto tables = [] {
        std::array<std::array<std::array<uint8_t, 256>, 3>, 9> t{};
        for (int b = 4; b <= 8; ++b)
            for (int pp = -1; pp <= 1; ++pp) {
                if (b == 8 && pp >= 0) continue;  // no mode has 8 bits and a p-bit
                for (int target = 0; target < 256; ++target) {
                    int best = 0;
                    for (int c = 1; c < (1 << b); ++c)
                        if (std::abs(expand(c, pp, b) - target) <
                            std::abs(expand(best, pp, b) - target))
                            best = c;
                    t[b][pp + 1][target] = uint8_t(best);
                }
            }
        return t;
    }();
    q = tables[bits][p + 1][int(v + 0.5f)];
    return expand(q, p, bits);
}

// Quantizes float endpoints with p-bit choice `pc` (bit 0: endpoint 0, bit 1: endpoint
// 1; shared p-bits use bit 0 for both) into `fit`, returning its decoded 8-bit values.
void quantize_endpoints(const float e[2][4], const FitSpec& f, int pc, SubsetFit& fit,
                        int e8[2][4]) {
    for (int k = 0; k < 2; ++k) {
        const int p = f.pbits == 0 ? -1 : f.pbits == 2 ? (pc & 1) : ((pc >> k) & 1);
        fit.p[k] = std::max(p, 0);
        for (int c = f.c0; c < f.c1; ++c)
            e8[k][c] = quantize(std::clamp(e[k][c], 0.0f, 255.0f), p, f.bits, fit.q[k][c]);
    }
}

// The squared distance between a float endpoint and its quantization with p-bit p.
float quantized_distance(const float e[4], const FitSpec& f, int p) {
    float d = 0;
    for (int c = f.c0; c < f.c1; ++c) {
        int q;
        const float diff =
            float(quantize(std::clamp(e[c], 0.0f, 255.0f), p, f.bits, q)) - e[c];
        d += diff * diff;
    }
    return d;
}

void decoded_endpoints(const SubsetFit& fit, const FitSpec& f, int e8[2][4]) {
    for (int k = 0; k < 2; ++k)
        for (int c = f.c0; c < f.c1; ++c)
            e8[k][c] = expand(fit.q[k][c], f.pbits ? fit.p[k] : -1, f.bits);
}

// Tries every p-bit combination for the float endpoints (or the one nearest when
// `all_pbits` is false), keeping the best in `best`.
void try_endpoints(const Texels& t, const FitSpec& f, const float e[2][4], bool all_pbits,
                   SubsetFit& best) {
    const int combos = f.pbits == 0 ? 1 : f.pbits == 2 ? 2 : 4;
    int best_pc = 0;
    if (!all_pbits && combos > 1) {
        // The p-bits whose quantized endpoints lie nearest the float ones (the distance
        // is a sum over the endpoints, so each endpoint's p-bit is chosen alone).
        float d[2][2];
        for (int k = 0; k < 2; ++k)
            for (int p = 0; p < 2; ++p) d[k][p] = quantized_distance(e[k], f, p);
        if (f.pbits == 2)
            best_pc = d[0][1] + d[1][1] < d[0][0] + d[1][0] ? 1 : 0;
        else
            best_pc = (d[0][1] < d[0][0] ? 1 : 0) | (d[1][1] < d[1][0] ? 2 : 0);
    }
    for (int pc = all_pbits ? 0 : best_pc; pc < (all_pbits ? combos : best_pc + 1); ++pc) {
        SubsetFit cand;
        int e8[2][4];
        quantize_endpoints(e, f, pc, cand, e8);
        // Only a strictly lower error is kept, so an early-stopped assignment is safe.
        cand.err = assign(t, f, e8, cand.idx, false, best.err < 0 ? LONG_MAX : best.err);
        if (best.err < 0 || cand.err < best.err) best = cand;
    }
}

// Least-squares endpoints for the indices in `fit` (the 2x2 normal equations shared by
// all channels); false when every texel has the same weight.
bool least_squares(const Texels& t, const FitSpec& f, const uint8_t idx[16],
                   float e[2][4]) {
    const uint8_t* w = weights(f.index_bits);
    float A = 0, B = 0, C = 0, r0[4] = {}, r1[4] = {};
    for (int j = 0; j < t.n; ++j) {
        const float a = w[idx[j]] / 64.0f, b = 1.0f - a;
        A += b * b, B += a * b, C += a * a;
        for (int c = f.c0; c < f.c1; ++c)
            r0[c] += b * float(t.px[t.list[j]][c]), r1[c] += a * float(t.px[t.list[j]][c]);
    }
    const float det = A * C - B * B;
    if (std::fabs(det) < 1e-6f) return false;
    for (int c = f.c0; c < f.c1; ++c) {
        e[0][c] = (C * r0[c] - B * r1[c]) / det;
        e[1][c] = (A * r1[c] - B * r0[c]) / det;
    }
    return true;
}

// Initial endpoints: the extent of the texels along their principal axis.
// Channels [C0, C1) as template parameters so the loops unroll; sums are exact in int.
template <int C0, int C1>
void principal_endpoints_channels(const Texels& t, float e[2][4]) {
    int sum[4] = {}, sq[4][4] = {};
    for (int j = 0; j < t.n; ++j) {
        const int* x = t.px[t.list[j]];
        for (int a = C0; a < C1; ++a) {
            sum[a] += x[a];
            for (int b = C0; b < C1; ++b) sq[a][b] += x[a] * x[b];
        }
    }
    const float inv_n = 1.0f / float(t.n);
    float mean[4] = {}, cov[4][4] = {};
    for (int a = C0; a < C1; ++a) mean[a] = float(sum[a]) * inv_n;
    for (int a = C0; a < C1; ++a)
        for (int b = C0; b < C1; ++b)
            cov[a][b] = float(sq[a][b]) - float(sum[a]) * float(sum[b]) * inv_n;
    float axis[4] = {1, 1, 1, 1};
    for (int it = 0; it < 4; ++it) {  // power iteration: converges to the top eigenvector
        float nv[4] = {}, len = 0;
        for (int a = C0; a < C1; ++a) {
            for (int b = C0; b < C1; ++b) nv[a] += cov[a][b] * axis[b];
            len = std::max(len, std::fabs(nv[a]));
        }
        if (len < 1e-9f) break;
        const float inv = 1.0f / len;
        for (int a = C0; a < C1; ++a) axis[a] = nv[a] * inv;
    }
    float norm2 = 0;
    for (int c = C0; c < C1; ++c) norm2 += axis[c] * axis[c];
    float tmin = 0, tmax = 0;  // extent along the (unnormalized) axis
    for (int j = 0; j < t.n; ++j) {
        const int* x = t.px[t.list[j]];
        float d = 0;
        for (int c = C0; c < C1; ++c) d += (float(x[c]) - mean[c]) * axis[c];
        tmin = std::min(tmin, d), tmax = std::max(tmax, d);
    }
    const float inv2 = 1.0f / norm2;
    for (int c = C0; c < C1; ++c) {
        e[0][c] = mean[c] + tmin * inv2 * axis[c];
        e[1][c] = mean[c] + tmax * inv2 * axis[c];
    }
}

void principal_endpoints(const Texels& t, const FitSpec& f, float e[2][4]) {
    if (f.c0 == 0 && f.c1 == 4) return principal_endpoints_channels<0, 4>(t, e);
    if (f.c0 == 0 && f.c1 == 3) return principal_endpoints_channels<0, 3>(t, e);
    principal_endpoints_channels<3, 4>(t, e);
}

// +-1 steps on every stored endpoint channel, kept when they lower the error; `passes`
// sweeps at most (each costs 16 index assignments), stopping early when one gains
// nothing.
void refine_steps(const Texels& t, const FitSpec& f, int passes, SubsetFit& best) {
    const int qmax = (1 << f.bits) - 1;
    for (bool improved = true; improved && passes-- > 0;) {
        improved = false;
        for (int k = 0; k < 2; ++k)
            for (int c = f.c0; c < f.c1; ++c)
                for (int step : {-1, 1}) {
                    SubsetFit cand = best;
                    cand.q[k][c] += step;
                    if (cand.q[k][c] < 0 || cand.q[k][c] > qmax) continue;
                    int e8[2][4];
                    decoded_endpoints(cand, f, e8);
                    cand.err = assign(t, f, e8, cand.idx, false, best.err);
                    if (cand.err < best.err) best = cand, improved = true;
                }
    }
}

// Fits one subset: principal-axis endpoints, then `rounds` of index assignment and
// least-squares refit.
SubsetFit fit_subset(const Texels& t, const FitSpec& f, const Search& search) {
    const Effort effort = search.effort;
    const int refine_passes = search.passes;
    SubsetFit best;
    float e[2][4] = {};
    principal_endpoints(t, f, e);
    const bool all_pbits = effort == Effort::Max;
    try_endpoints(t, f, e, all_pbits, best);
    const int rounds = effort == Effort::Max ? 4 : 1;
    for (int r = 0; r < rounds && best.err > 0; ++r) {
        const long before = best.err;
        if (!least_squares(t, f, best.idx, e)) break;
        try_endpoints(t, f, e, all_pbits, best);
        if (best.err >= before) break;
    }
    if (refine_passes > 0 && best.err > 0) refine_steps(t, f, refine_passes, best);
    if (effort == Effort::Max && best.err > 0) {  // the exact best index of every texel
        int e8[2][4];
        decoded_endpoints(best, f, e8);
        best.err = assign(t, f, e8, best.idx, true);
    }
    return best;
}

// Orders the endpoints so the anchor texel's index has its top bit clear, as the
// format requires (the anchor is list[anchor_pos]).
void fix_anchor(SubsetFit& fit, const FitSpec& f, int anchor_pos) {
    const int top = (1 << f.index_bits) - 1;
    if (fit.idx[anchor_pos] <= top / 2) return;
    for (int c = 0; c < 4; ++c) std::swap(fit.q[0][c], fit.q[1][c]);
    std::swap(fit.p[0], fit.p[1]);
    for (int j = 0; j < 16; ++j) fit.idx[j] = uint8_t(top - fit.idx[j]);
}

struct Candidate {
    Params params;
    long err = -1;
};

// Encodes the block in a partitioned or single-subset colour+alpha mode (0-3, 6, 7).
// Stops early, returning a candidate whose error exceeds `bound` (and whose fields are
// incomplete), once the subsets fitted so far already exceed it.
Candidate encode_joint(const int px[16][4], int mode, int partition, const Search& search,
                       long bound = LONG_MAX) {
    const ModeInfo& m = kModes[mode];
    const FitSpec f{0,    m.ab ? 4 : 3,     m.cb, m.epb ? 1 : m.spb ? 2 : 0,
                    m.ib, search.neighbours};
    Candidate cand;
    cand.params.mode = mode;
    cand.params.partition = partition;
    cand.err = 0;
    if (!m.ab)  // modes without alpha decode it as 255
        for (int i = 0; i < 16; ++i) cand.err += long(255 - px[i][3]) * (255 - px[i][3]);
    for (int s = 0; s < m.ns && cand.err <= bound; ++s) {
        Texels t;
        std::memcpy(t.px, px, sizeof(t.px));
        t.n = 0;
        int anchor_pos = 0;
        for (int i = 0; i < 16; ++i)
            if (subset_of(m.ns, partition, i) == s) {
                if (i == anchor_of(m.ns, partition, s)) anchor_pos = t.n;
                t.list[t.n++] = uint8_t(i);
            }
        SubsetFit fit = fit_subset(t, f, search);
        fix_anchor(fit, f, anchor_pos);
        cand.err += fit.err;
        for (int e = 0; e < 2; ++e) {
            for (int c = 0; c < f.c1; ++c) cand.params.ep[s][e][c] = fit.q[e][c];
            cand.params.pbit[s][e] = f.pbits == 2 ? fit.p[0] : fit.p[e];
        }
        for (int j = 0; j < t.n; ++j) cand.params.idx[t.list[j]] = fit.idx[j];
    }
    return cand;
}

// Encodes in mode 4 or 5: colour and alpha fitted apart, each with its own indices,
// after swapping alpha with channel rotation-1.
// Like encode_joint, returns early (error > bound, fields incomplete) when the colour
// fit alone exceeds `bound`.
Candidate encode_separate(const int px[16][4], int mode, int rotation, int isb,
                          const Search& search, long bound = LONG_MAX) {
    const ModeInfo& m = kModes[mode];
    Texels t;
    std::memcpy(t.px, px, sizeof(t.px));
    for (int i = 0; i < 16; ++i) {
        t.list[i] = uint8_t(i);
        if (rotation) std::swap(t.px[i][3], t.px[i][rotation - 1]);
    }
    t.n = 16;
    // Primary indices (m.ib bits) go with colour unless the selection bit is set.
    const int color_bits = isb ? m.ib2 : m.ib, alpha_bits = isb ? m.ib : m.ib2;
    const FitSpec fc{0, 3, m.cb, 0, color_bits, search.neighbours},
        fa{3, 4, m.ab, 0, alpha_bits, search.neighbours};
    Candidate cand;
    SubsetFit col = fit_subset(t, fc, search);
    if (col.err > bound) {
        cand.err = col.err;
        return cand;
    }
    SubsetFit alp = fit_subset(t, fa, search);
    fix_anchor(col, fc, 0);
    fix_anchor(alp, fa, 0);
    Params& P = cand.params;
    P.mode = mode, P.rotation = rotation, P.isb = isb;
    for (int e = 0; e < 2; ++e) {
        for (int c = 0; c < 3; ++c) P.ep[0][e][c] = col.q[e][c];
        P.ep[0][e][3] = alp.q[e][3];
    }
    for (int i = 0; i < 16; ++i) {
        P.idx[i] = isb ? alp.idx[i] : col.idx[i];
        P.idx2[i] = isb ? col.idx[i] : alp.idx[i];
    }
    cand.err = col.err + alp.err;
    return cand;
}

// Adds to score[p] the line-fit residual of one subset of every partition p (trace of
// its covariance minus the largest eigenvalue from three power iterations), given the
// subset's moment sums sum[j][p] (j as in score_partitions; sq_at maps a channel pair
// to its second moment). Subsets of fewer than 2 texels add 0.
template <int NM, int NC>
void add_line_residuals(const int (&sum)[NM][64], const int sq_at[4][4], float score[64]) {
    alignas(16) float n[64], inv_n[64], cov[NC][NC][64], v[NC][64], nv[NC][64], res[64],
        lambda[64], inv[64];
    for (int p = 0; p < 64; ++p) n[p] = float(sum[0][p]);
    for (int p = 0; p < 64; ++p) inv_n[p] = 1.0f / float(std::max(sum[0][p], 1));
    for (int a = 0; a < NC; ++a)
        for (int b = 0; b < NC; ++b)
            for (int p = 0; p < 64; ++p)
                cov[a][b][p] = float(sum[sq_at[a][b]][p]) -
                               float(sum[1 + a][p]) * float(sum[1 + b][p]) * inv_n[p];
    for (int p = 0; p < 64; ++p) res[p] = 0;
    for (int a = 0; a < NC; ++a)
        for (int p = 0; p < 64; ++p) res[p] += cov[a][a][p], v[a][p] = 1;
    for (int it = 0; it < 3; ++it) {
        // mx and vv start at tiny values: a zero matrix gives v = 0 and lambda = 0.
        alignas(16) float num[64], vv[64], mx[64];
        for (int p = 0; p < 64; ++p) num[p] = 0, vv[p] = 1e-30f, mx[p] = 1e-9f;
        for (int a = 0; a < NC; ++a) {
            for (int p = 0; p < 64; ++p) nv[a][p] = 0;
            for (int b = 0; b < NC; ++b)
                for (int p = 0; p < 64; ++p) nv[a][p] += cov[a][b][p] * v[b][p];
            for (int p = 0; p < 64; ++p) {
                num[p] += nv[a][p] * v[a][p], vv[p] += v[a][p] * v[a][p];
                mx[p] = std::max(mx[p], std::fabs(nv[a][p]));
            }
        }
        // The Rayleigh quotient is the eigenvalue estimate; v is renormalized to a
        // largest entry of 1.
        for (int p = 0; p < 64; ++p) lambda[p] = num[p] / vv[p];
        for (int p = 0; p < 64; ++p) inv[p] = 1.0f / mx[p];
        for (int a = 0; a < NC; ++a)
            for (int p = 0; p < 64; ++p) v[a][p] = nv[a][p] * inv[p];
    }
    for (int p = 0; p < 64; ++p) {
        const float r = std::max(0.0f, res[p] - lambda[p]);
        score[p] += n[p] < 2.0f ? 0.0f : r;
    }
}

// Scores all 64 partitions of the 2- or 3-subset table by the summed line-fit residual of
// their subsets (trace of the subset's covariance minus its largest eigenvalue: the
// squared error of the best unquantized line) over the first NC channels; lower is
// better. Cost: per partition, masked sums of the 16 texels' moments {1, x_a, x_a x_b}
// (exact in int) and three power iterations per subset. Every loop runs over the 64
// partitions innermost (structure of arrays), so the compiler vectorizes it; the
// arithmetic per partition is fixed, so scores do not depend on threads or lanes.
template <int NS, int NC>
void score_partitions(const int px[16][4], float score[64]) {
    constexpr int NM = 1 + NC + NC * (NC + 1) / 2;
    // sel[i][s][p]: all ones when texel i is in subset s of partition p.
    static const auto sel = [] {
        std::array<std::array<std::array<int, 64>, NS>, 16> t{};
        for (int p = 0; p < 64; ++p)
            for (int i = 0; i < 16; ++i) t[i][subset_of(NS, p, i)][p] = -1;
        return t;
    }();
    int mom[NM][16];  // per-texel moments: 1, x_a, then x_a x_b for a <= b
    int sq_at[4][4] = {};
    for (int i = 0; i < 16; ++i) mom[0][i] = 1;
    for (int a = 0; a < NC; ++a)
        for (int i = 0; i < 16; ++i) mom[1 + a][i] = px[i][a];
    for (int a = 0, j = 1 + NC; a < NC; ++a)
        for (int b = a; b < NC; ++b, ++j) {
            sq_at[a][b] = sq_at[b][a] = j;
            for (int i = 0; i < 16; ++i) mom[j][i] = px[i][a] * px[i][b];
        }
    // sum[s][j][p]: moment j summed over subset s of partition p; the last subset's are
    // the block's minus the others'.
    alignas(16) int sum[NS][NM][64];
    for (int s = 0; s + 1 < NS; ++s)
        for (int j = 0; j < NM; ++j)
            for (int p = 0; p < 64; ++p) sum[s][j][p] = 0;
    for (int i = 0; i < 16; ++i)
        for (int s = 0; s + 1 < NS; ++s)
            for (int j = 0; j < NM; ++j) {
                const int m = mom[j][i];
                const int* msk = sel[i][s].data();
                for (int p = 0; p < 64; ++p) sum[s][j][p] += msk[p] & m;
            }
    for (int j = 0; j < NM; ++j) {
        int whole = 0;
        for (int i = 0; i < 16; ++i) whole += mom[j][i];
        for (int p = 0; p < 64; ++p) {
            int rest = whole;
            for (int s = 0; s + 1 < NS; ++s) rest -= sum[s][j][p];
            sum[NS - 1][j][p] = rest;
        }
    }
    for (int p = 0; p < 64; ++p) score[p] = 0;
    for (int s = 0; s < NS; ++s) add_line_residuals<NM, NC>(sum[s], sq_at, score);
}

void score_partitions(const int px[16][4], int subsets, int nc, float score[64]) {
    if (subsets == 2 && nc == 3) return score_partitions<2, 3>(px, score);
    if (subsets == 2) return score_partitions<2, 4>(px, score);
    score_partitions<3, 3>(px, score);
}

// Puts the `need` best of the first `count` partitions by `score` first in `order`.
void rank_partitions(const float score[64], int count, int need,
                     std::array<uint8_t, 64>& order) {
    for (int p = 0; p < count; ++p) order[p] = uint8_t(p);
    std::partial_sort(order.begin(), order.begin() + std::min(need, count),
                      order.begin() + count, [&](uint8_t a, uint8_t b) {
                          return score[a] < score[b] || (score[a] == score[b] && a < b);
                      });
}

void keep_best(Candidate& best, const Candidate& cand) {
    if (best.err < 0 || cand.err < best.err) best = cand;
}

// The partitioned modes. Each mode's `scan` best-ranked partitions are encoded with the
// Fast fit; the `refit` best of all those (over every mode) are then refitted with
// `search`. At Normal the scan is 4 partitions of mode 1 and the best one of modes 3, 0
// and 2 (each of these single tries gains about 0.1 dB on photographs; more of them
// cost more than they gain), and the best of those is refitted.
void try_partitioned(const int px[16][4], bool has_alpha, const Search& search,
                     Candidate& best) {
    const Effort effort = search.effort;
    const int nc = has_alpha ? 4 : 3;
    const bool fast = effort == Effort::Fast, max = effort == Effort::Max;
    std::array<uint8_t, 64> order2{}, order3{}, order3_16{};
    float score2[64], score3[64];
    struct Plan {
        int mode, scan;
        const std::array<uint8_t, 64>* order;
        const float* score;
    };
    // Partitions scanned per mode at Fast / Normal / Max.
    auto scan = [&](int f, int n, int m) { return fast ? f : max ? m : n; };
    const Plan plans[] = {{1, scan(1, 4, 64), &order2, score2},
                          {3, scan(0, 1, 64), &order2, score2},
                          {7, has_alpha ? scan(1, 8, 64) : 0, &order2, score2},
                          {0, scan(0, 1, 16), &order3_16, score3},
                          {2, scan(0, 1, 64), &order3, score3}};
    // Only the ranks scanned are ordered.
    const int need2 = std::max({plans[0].scan, plans[1].scan, plans[2].scan});
    score_partitions(px, 2, nc, score2);
    rank_partitions(score2, 64, need2, order2);
    if (!fast) {
        score_partitions(px, 3, 3, score3);
        rank_partitions(score3, 64, plans[4].scan, order3);
        // Mode 0 reaches only partitions 0-15: the same ranking over those.
        rank_partitions(score3, 16, plans[3].scan, order3_16);
    }
    // The `refit` best Fast fits, in order of error (insertion into a short list).
    constexpr int kMaxRefit = 8;
    const int refit = fast ? 0 : max ? kMaxRefit : 1;
    struct Ranked {
        int mode, partition;
        long err;
    };
    std::array<Ranked, kMaxRefit> top;
    int kept = 0;
    for (const Plan& pl : plans) {
        if (pl.mode != 7 && has_alpha && !max) continue;  // opaque-only modes
        for (int k = 0; k < pl.scan && best.err != 0; ++k) {
            // Below Max, a partition whose unquantized line-fit residual already
            // reaches the best error so far is not encoded (nor the worse-ranked ones).
            if (!max && pl.score[(*pl.order)[k]] >= float(best.err)) break;
            // A fit above both the best so far and the last of a full list is dropped
            // unused, so it may stop early.
            const long bound = refit == 0     ? best.err  // no refit list to fill
                               : kept < refit ? LONG_MAX
                                              : std::max(best.err, top[refit - 1].err);
            const Candidate c = encode_joint(px, pl.mode, (*pl.order)[k],
                                             {Effort::Fast, 0, search.neighbours}, bound);
            keep_best(best, c);
            int at = kept;
            while (at > 0 && c.err < top[at - 1].err) --at;
            if (at >= refit) continue;
            for (int j = std::min(kept, refit - 1); j > at; --j) top[j] = top[j - 1];
            top[at] = {pl.mode, (*pl.order)[k], c.err};
            kept = std::min(kept + 1, refit);
        }
    }
    for (int k = 0; k < kept && best.err != 0; ++k)
        keep_best(best, encode_joint(px, top[k].mode, top[k].partition, search, best.err));
}

// A solid colour, exactly: mode 5 with every colour index 1 (weight 21) and per-channel
// 7-bit endpoint pairs chosen so ((43 * e0 + 21 * e1 + 32) >> 6) hits each 8-bit value
// (every value has such a pair); alpha is stored in 8 bits.
Candidate encode_solid(const int px[16][4]) {
    static const std::array<std::array<uint8_t, 2>, 256> pairs = [] {
        std::array<std::array<uint8_t, 2>, 256> t{};
        std::array<int, 256> gap;
        gap.fill(1 << 20);
        for (int a = 0; a < 128; ++a)
            for (int b = 0; b < 128; ++b) {
                const int v = interpolate(expand(a, -1, 7), expand(b, -1, 7), kWeights2[1]);
                if (std::abs(a - b) < gap[v])
                    gap[v] = std::abs(a - b), t[v] = {uint8_t(a), uint8_t(b)};
            }
        return t;
    }();
    Candidate cand;
    Params& P = cand.params;
    P.mode = 5;
    for (int c = 0; c < 3; ++c)
        P.ep[0][0][c] = pairs[px[0][c]][0], P.ep[0][1][c] = pairs[px[0][c]][1];
    P.ep[0][0][3] = P.ep[0][1][3] = px[0][3];
    for (int i = 0; i < 16; ++i) P.idx[i] = 1, P.idx2[i] = 0;
    cand.err = 0;
    return cand;
}

}  // namespace

void decode_bc7_block(const uint8_t in[16], uint8_t rgba[16][4]) {
    Params P;
    if (!unpack(in, P)) {
        std::memset(rgba, 0, 64);  // reserved mode: every channel 0
        return;
    }
    decode(P, rgba);
}

void encode_bc7_block(const uint8_t rgba[16][4], Effort effort, uint8_t out[16]) {
    int px[16][4];
    bool has_alpha = false;
    for (int i = 0; i < 16; ++i)
        for (int c = 0; c < 4; ++c) px[i][c] = rgba[i][c];
    bool solid = true;
    for (int i = 0; i < 16; ++i) {
        has_alpha = has_alpha || rgba[i][3] != 255;
        solid = solid && std::memcmp(rgba[i], rgba[0], 4) == 0;
    }
    if (solid) {
        pack(encode_solid(px).params, out);
        return;
    }

    // +-1 endpoint sweeps per subset fit: to convergence at Max; at Normal, two on the
    // winner (below); none at Fast. The index search scores the projected index alone
    // below Max (assign_channels).
    const bool fast = effort == Effort::Fast, max = effort == Effort::Max;
    const Search search{effort, max ? 64 : 0, max ? 1 : 0};
    Candidate best = encode_joint(px, 6, 0, search);
    // Modes 5 and 4: alpha (or, rotated, one colour channel) gets its own indices (the
    // rotations pay on opaque blocks too: +0.2 dB on the earth photograph).
    const int rotations = fast ? 1 : 4;
    for (int rot = 0; rot < rotations && best.err != 0; ++rot) {
        keep_best(best, encode_separate(px, 5, rot, 0, search, best.err));
        if (max || (has_alpha && !fast))
            for (int isb = 0; isb < 2; ++isb)
                keep_best(best, encode_separate(px, 4, rot, isb, search, best.err));
    }
    // Below Max, a block that one subset already fits to about one level per channel
    // (squared error 4 over the block) gains too little from partitions to pay for them.
    const long good_enough = max ? 0 : 4;
    if (best.err > good_enough) try_partitioned(px, has_alpha, search, best);
    // At Normal the +-1 endpoint search (up to 2 sweeps) runs on the winner only.
    if (effort == Effort::Normal && best.err > 0) {
        const Params& P = best.params;
        const Search refine{effort, 2, search.neighbours};
        keep_best(best,
                  P.mode == 4 || P.mode == 5
                      ? encode_separate(px, P.mode, P.rotation, P.isb, refine, best.err)
                      : encode_joint(px, P.mode, P.partition, refine, best.err));
    }
    pack(best.params, out);
}

}  // namespace texkit::compress
