#include "texkit/core/filter.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <string>

#include "core/filter_rows.h"
#include "core/util.h"

namespace texkit {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct FilterName {
    FilterKind kind;
    const char* name;
};
constexpr FilterName kFilterNames[] = {
    {FilterKind::Box, "box"},           {FilterKind::Tent, "tent"},
    {FilterKind::Mitchell, "mitchell"}, {FilterKind::CatmullRom, "catmull-rom"},
    {FilterKind::BSpline, "bspline"},   {FilterKind::Lanczos3, "lanczos3"},
    {FilterKind::Kaiser, "kaiser"},
};

// Mitchell-Netravali family, radius 2 (Mitchell & Netravali 1988, eq. 8).
double mitchell_netravali(double x, double B, double C) {
    x = std::fabs(x);
    if (x < 1)
        return ((12 - 9 * B - 6 * C) * x * x * x + (-18 + 12 * B + 6 * C) * x * x +
                (6 - 2 * B)) /
               6;
    if (x < 2)
        return ((-B - 6 * C) * x * x * x + (6 * B + 30 * C) * x * x +
                (-12 * B - 48 * C) * x + (8 * B + 24 * C)) /
               6;
    return 0;
}

double sinc(double x) {
    if (std::fabs(x) < 1e-8) return 1;
    return std::sin(kPi * x) / (kPi * x);
}

// Modified Bessel function of the first kind, order 0 (power series; converges fast
// for the small arguments a Kaiser window uses).
double bessel_i0(double x) {
    double sum = 1, term = 1;
    const double q = x * x / 4;
    for (int k = 1; k < 50; ++k) {
        term *= q / (double(k) * k);
        sum += term;
        if (term < 1e-16 * sum) break;
    }
    return sum;
}

double eval_kernel(FilterKind kind, double x) {
    const double ax = std::fabs(x);
    switch (kind) {
    case FilterKind::Box: return ax <= 0.5 ? 1.0 : 0.0;
    case FilterKind::Tent: return ax < 1 ? 1 - ax : 0;
    case FilterKind::Mitchell: return mitchell_netravali(x, 1.0 / 3, 1.0 / 3);
    case FilterKind::CatmullRom: return mitchell_netravali(x, 0, 0.5);
    case FilterKind::BSpline: return mitchell_netravali(x, 1, 0);
    case FilterKind::Lanczos3: return ax < 3 ? sinc(x) * sinc(x / 3) : 0;
    case FilterKind::Kaiser: {
        // Kaiser-windowed sinc, radius 3, beta 4 (NVTT's default shape).
        constexpr double kBeta = 4.0;
        if (ax >= 3) return 0;
        const double t = x / 3;
        return sinc(x) * bessel_i0(kBeta * std::sqrt(1 - t * t)) / bessel_i0(kBeta);
    }
    }
    return 0;
}

}  // namespace

std::optional<FilterKind> parse_filter(std::string_view name) {
    const std::string n = detail::lower(name);
    for (const auto& f : kFilterNames)
        if (n == f.name) return f.kind;
    if (n == "catmullrom" || n == "catrom") return FilterKind::CatmullRom;
    if (n == "triangle" || n == "bilinear") return FilterKind::Tent;
    if (n == "lanczos") return FilterKind::Lanczos3;
    if (n == "b-spline" || n == "cubic-bspline") return FilterKind::BSpline;
    return std::nullopt;
}

std::string_view to_string(FilterKind kind) {
    for (const auto& f : kFilterNames)
        if (f.kind == kind) return f.name;
    return "box";
}

const std::vector<FilterKind>& all_filters() {
    static const std::vector<FilterKind> all = [] {
        std::vector<FilterKind> v;
        for (const auto& f : kFilterNames) v.push_back(f.kind);
        return v;
    }();
    return all;
}

float filter_radius(FilterKind kind) {
    switch (kind) {
    case FilterKind::Box: return 0.5f;
    case FilterKind::Tent: return 1.f;
    case FilterKind::Mitchell:
    case FilterKind::CatmullRom:
    case FilterKind::BSpline: return 2.f;
    case FilterKind::Lanczos3:
    case FilterKind::Kaiser: return 3.f;
    }
    return 0.5f;
}

float filter_eval(FilterKind kind, float x) {
    return float(eval_kernel(kind, x));
}

namespace {
// True when output i's taps are input texels step * i + offset + k with the weights of
// output `ref` (compared bit for bit, so the shared-weights kernel is exact).
bool follows_run(const AxisWeights& w, int i, int ref, int step, int offset) {
    const int n = w.count[size_t(ref)];
    if (w.count[size_t(i)] != n) return false;
    const int fi = w.first[size_t(i)], fr = w.first[size_t(ref)];
    for (int k = 0; k < n; ++k) {
        if (w.index[size_t(fi + k)] != step * i + offset + k) return false;
        if (std::bit_cast<uint32_t>(w.weight[size_t(fi + k)]) !=
            std::bit_cast<uint32_t>(w.weight[size_t(fr + k)]))
            return false;
    }
    return true;
}

// The longest run of outputs around the middle one that share one tap pattern, for
// integer ratios n_in = step * n_out (see AxisWeights::run_begin). Cost O(n_out * taps).
void find_uniform_run(AxisWeights& w) {
    if (w.n_out <= 0 || w.n_in % w.n_out != 0) return;
    const int step = w.n_in / w.n_out, m = w.n_out / 2;
    if (w.count[size_t(m)] == 0) return;
    const int offset = w.index[size_t(w.first[size_t(m)])] - step * m;
    if (!follows_run(w, m, m, step, offset)) return;  // taps not contiguous
    int b = m, e = m + 1;
    while (b > 0 && follows_run(w, b - 1, m, step, offset)) --b;
    while (e < w.n_out && follows_run(w, e, m, step, offset)) ++e;
    // The row kernels read the run's weights from output run_begin.
    w.run_begin = b;
    w.run_end = e;
    w.run_step = step;
    w.run_offset = offset;
}
}  // namespace

AxisWeights make_axis_weights(int n_in, int n_out, FilterKind kind, WrapMode wrap) {
    AxisWeights w;
    w.n_in = n_in;
    w.n_out = n_out;
    w.first.resize(size_t(n_out));
    w.count.resize(size_t(n_out));
    const double s = double(n_in) / double(n_out);  // input texels per output texel
    const double scale = std::max(1.0, s);          // kernel stretch (minification)
    const double radius = double(filter_radius(kind)) * scale;
    std::vector<std::pair<int, double>> taps;
    for (int i = 0; i < n_out; ++i) {
        taps.clear();
        if (n_in == n_out) {
            taps.emplace_back(i, 1.0);  // same size: identity, whatever the kernel
        } else {
            const double c = (i + 0.5) * s;  // centre in input texel coordinates
            if (kind == FilterKind::Box) {
                // Exact area weights: overlap of [j, j+1] with [c - r, c + r].
                const double lo = c - radius, hi = c + radius;
                for (int j = int(std::floor(lo)); j < int(std::ceil(hi)); ++j) {
                    const double ov = std::min(hi, j + 1.0) - std::max(lo, double(j));
                    if (ov > 1e-12) taps.emplace_back(j, ov);
                }
            } else {
                const int j0 = int(std::ceil(c - radius - 0.5));
                const int j1 = int(std::floor(c + radius - 0.5));
                for (int j = j0; j <= j1; ++j) {
                    const double v = eval_kernel(kind, (j + 0.5 - c) / scale);
                    if (v != 0) taps.emplace_back(j, v);
                }
            }
        }
        double sum = 0;
        for (auto& t : taps) sum += t.second;
        if (sum == 0) sum = 1;
        w.first[size_t(i)] = int(w.index.size());
        int count = 0;
        for (auto& [j, v] : taps) {
            const int idx = wrap_index(j, n_in, wrap);
            if (idx < 0) continue;  // black outside: dropped, not renormalised
            // Merge repeated indices (clamp folds many taps onto the edge texel).
            bool merged = false;
            for (int k = w.first[size_t(i)]; k < int(w.index.size()); ++k)
                if (w.index[size_t(k)] == idx) {
                    w.weight[size_t(k)] += float(v / sum);
                    merged = true;
                    break;
                }
            if (merged) continue;
            w.index.push_back(idx);
            w.weight.push_back(float(v / sum));
            ++count;
        }
        w.count[size_t(i)] = count;
    }
    find_uniform_run(w);
    return w;
}

namespace {
// Box filter, exactly 2:1 on both axes: each output texel is the mean of a 2x2 block.
// The operations (0.5a + 0.5b per row, then 0.5 of each row sum) are the ones the
// general separable path performs with its exact 0.5 weights, in the same order, so
// the result is bit-identical to it; only the tap bookkeeping is gone.
template <int C>  // C <= 0: channel count at run time
void box_2x2_rows(ConstImageView src, ImageView dst, size_t y0, size_t y1) {
    const int ch = C > 0 ? C : src.channels;
    for (size_t y = y0; y < y1; ++y) {
        const float* a = src.row(int(2 * y));
        const float* b = src.row(int(2 * y + 1));
        float* o = dst.row(int(y));
        for (int x = 0; x < dst.width; ++x) {
            const float* a0 = a + size_t(2 * x) * ch;
            const float* b0 = b + size_t(2 * x) * ch;
            for (int c = 0; c < ch; ++c) {
                const float h0 = 0.5f * a0[c] + 0.5f * a0[ch + c];
                const float h1 = 0.5f * b0[c] + 0.5f * b0[ch + c];
                o[size_t(x) * ch + c] = 0.5f * h0 + 0.5f * h1;
            }
        }
    }
}

void box_2x2(ConstImageView src, ImageView dst, const Executor& exec) {
    const size_t out_len = size_t(dst.width) * size_t(src.channels);
    exec.parallel_for(0, size_t(dst.height), Executor::row_grain(out_len),
                      [&](size_t y0, size_t y1) {
                          switch (src.channels) {
                          case 1: return box_2x2_rows<1>(src, dst, y0, y1);
                          case 2: return box_2x2_rows<2>(src, dst, y0, y1);
                          case 3: return box_2x2_rows<3>(src, dst, y0, y1);
                          case 4: return box_2x2_rows<4>(src, dst, y0, y1);
                          default: return box_2x2_rows<0>(src, dst, y0, y1);
                          }
                      });
}
}  // namespace

namespace {
// Horizontally filtered input rows for one chunk of output rows: a small cache of
// slots (at least as many as an output row's taps), refilled oldest first. Output rows
// are visited in ascending order, so for the interior of a 2:1 reduction each input
// row is filtered once per chunk and stays in cache while its taps use it.
class FilteredRows {
public:
    FilteredRows(ConstImageView src, const AxisWeights& wx, int slots)
        : m_src(src),
          m_wx(wx),
          m_len(size_t(wx.n_out) * size_t(src.channels)),
          m_tag(size_t(slots), -1),
          m_used_by(size_t(slots), -1) {
        // Per-thread scratch reused across chunks and calls (no page faults per chunk;
        // kept while the thread lives: 13 rows of level 1, 1.7 MiB at 16384^2 RGBA).
        thread_local std::vector<float> storage;
        if (storage.size() < m_len * size_t(slots)) storage.resize(m_len * size_t(slots));
        m_data = storage.data();
    }
    // Filtered input row j for output row y; the rows returned for one y stay valid
    // until the next y.
    const float* get(int j, int y) {
        const int n = int(m_tag.size());
        for (int s = 0; s < n; ++s)
            if (m_tag[size_t(s)] == j) {
                m_used_by[size_t(s)] = y;
                return slot(s);
            }
        while (m_used_by[size_t(m_next)] == y) m_next = (m_next + 1) % n;
        const int s = m_next;
        m_next = (m_next + 1) % n;
        m_tag[size_t(s)] = j;
        m_used_by[size_t(s)] = y;
        resample_row(m_src.row(j), slot(s), m_src.channels, m_wx);
        return slot(s);
    }

private:
    float* slot(int s) { return m_data + size_t(s) * m_len; }
    ConstImageView m_src;
    const AxisWeights& m_wx;
    size_t m_len;
    std::vector<int> m_tag, m_used_by;  // input row held; last output row using it
    float* m_data = nullptr;
    int m_next = 0;
};
}  // namespace

void resample(ConstImageView src, ImageView dst, FilterKind kind, WrapMode wrap_s,
              WrapMode wrap_t, const Executor& exec) {
    assert(src.channels == dst.channels);
    if (dst.empty()) return;
    if (kind == FilterKind::Box && src.width == 2 * dst.width &&
        src.height == 2 * dst.height)
        return box_2x2(src, dst, exec);
    const AxisWeights wx = make_axis_weights(src.width, dst.width, kind, wrap_s);
    const AxisWeights wy = make_axis_weights(src.height, dst.height, kind, wrap_t);
    const int max_taps = std::max(1, *std::max_element(wy.count.begin(), wy.count.end()));
    const size_t row_len = size_t(dst.width) * size_t(dst.channels);
    // Both passes fused per chunk of output rows: the horizontally filtered rows live in
    // a per-thread ring of max_taps + 1 rows (cache-sized), not in a whole temporary
    // image. Chunks of at least 8 * max_taps rows keep the rows filtered twice (the
    // taps overlapping a chunk boundary) near 5% of a 2:1 chunk's (lanczos3: 10/192). Each
    // output row is the same sum whatever the chunking, so any thread count gives the same.
    const size_t grain = std::max(Executor::row_grain(row_len), size_t(8 * max_taps));
    exec.parallel_for(0, size_t(dst.height), grain, [&](size_t y0, size_t y1) {
        FilteredRows cache(src, wx, max_taps + 1);
        std::vector<const float*> rows;
        for (size_t y = y0; y < y1; ++y) {
            const int f = wy.first[y], n = wy.count[y];
            rows.resize(size_t(n));
            for (int k = 0; k < n; ++k)
                rows[size_t(k)] = cache.get(wy.index[size_t(f + k)], int(y));
            weighted_row_sum(rows.data(), wy.weight.data() + f, n, dst.row(int(y)),
                             row_len);
        }
    });
}

}  // namespace texkit
