#include "texkit/mip/sat.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <new>
#include <string>

namespace texkit {
namespace {

struct Range {
    std::vector<double> lo, hi;
    size_t nonfinite = 0;
};

constexpr int kMaxC = 64;  // channels handled by the fixed-size per-row state
constexpr float kInfF = std::numeric_limits<float>::infinity();

// Per-channel min/max of one row and the count of non-finite values. Branch-free so
// the compiler vectorises it; NaN/Inf are excluded from the range by the finite test.
template <int C>
size_t row_range(const float* p, int W, float* lo, float* hi) {
    float l[C], h[C];
    size_t bad = 0;
    for (int c = 0; c < C; ++c) l[c] = lo[c], h[c] = hi[c];
    for (int x = 0; x < W; ++x, p += C)
        for (int c = 0; c < C; ++c) {
            const float v = p[c];
            const bool fin = std::fabs(v) <= std::numeric_limits<float>::max();
            bad += !fin;
            const float vl = fin ? v : l[c], vh = fin ? v : h[c];
            l[c] = vl < l[c] ? vl : l[c];
            h[c] = vh > h[c] ? vh : h[c];
        }
    for (int c = 0; c < C; ++c) lo[c] = l[c], hi[c] = h[c];
    return bad;
}
size_t row_range_n(const float* p, int W, int C, float* lo, float* hi) {
    size_t bad = 0;
    for (int x = 0; x < W; ++x, p += C)
        for (int c = 0; c < C; ++c) {
            const float v = p[c];
            if (!(std::fabs(v) <= std::numeric_limits<float>::max())) {
                ++bad;
                continue;
            }
            lo[c] = std::min(lo[c], v);
            hi[c] = std::max(hi[c], v);
        }
    return bad;
}

// Quantises one row and adds the block-local inclusive prefix: within each 16-texel
// block run[c] is the row prefix; local = run + local of the row above (same block).
template <int C>
void quantise_row(const float* src, uint32_t* dst, const uint32_t* above, int W,
                  const double* off, const double* sc) {
    uint32_t run[C];
    for (int x0 = 0; x0 < W; x0 += SummedAreaTable::kBlock) {
        for (int c = 0; c < C; ++c) run[c] = 0;
        const int x1 = std::min(W, x0 + SummedAreaTable::kBlock);
        for (int x = x0; x < x1; ++x)
            for (int c = 0; c < C; ++c) {
                const size_t i = size_t(x) * C + size_t(c);
                double q = (double(src[i]) - off[c]) * sc[c];
                q = q < 0 ? 0 : q;
                q = q > double(SummedAreaTable::kQuantMax)
                        ? double(SummedAreaTable::kQuantMax)
                        : q;
                run[c] += uint32_t(q + 0.5);  // round half up (q >= 0)
                dst[i] = run[c] + (above ? above[i] : 0u);
            }
    }
}
void quantise_row_n(const float* src, uint32_t* dst, const uint32_t* above, int W, int C,
                    const double* off, const double* sc) {
    uint32_t run[kMaxC];
    for (int x = 0; x < W; ++x) {
        if (x % SummedAreaTable::kBlock == 0)
            for (int c = 0; c < C; ++c) run[c] = 0;
        for (int c = 0; c < C; ++c) {
            const size_t i = size_t(x) * size_t(C) + size_t(c);
            double q = (double(src[i]) - off[c]) * sc[c];
            q = std::clamp(q, 0.0, double(SummedAreaTable::kQuantMax));
            run[c] += uint32_t(q + 0.5);
            dst[i] = run[c] + (above ? above[i] : 0u);
        }
    }
}

// Per-channel value range (and a count of non-finite values), reduced per fixed row
// chunk so the result does not depend on the thread count.
Range value_range(ConstImageView image, const Executor& exec) {
    const int W = image.width, H = image.height, C = image.channels;
    Range init;
    init.lo.assign(size_t(C), std::numeric_limits<double>::infinity());
    init.hi.assign(size_t(C), -std::numeric_limits<double>::infinity());
    const size_t grain = Executor::row_grain(size_t(W) * size_t(C), 1 << 18);
    return exec.parallel_reduce(
        0, size_t(H), grain, init,
        [&](size_t y0, size_t y1) {
            Range r = init;
            float lo[kMaxC], hi[kMaxC];
            size_t bad = 0;
            for (int c = 0; c < C; ++c) lo[c] = kInfF, hi[c] = -kInfF;
            for (size_t y = y0; y < y1; ++y) {
                const float* p = image.row(int(y));
                switch (C) {
                case 1: bad += row_range<1>(p, W, lo, hi); break;
                case 2: bad += row_range<2>(p, W, lo, hi); break;
                case 3: bad += row_range<3>(p, W, lo, hi); break;
                case 4: bad += row_range<4>(p, W, lo, hi); break;
                default: bad += row_range_n(p, W, C, lo, hi); break;
                }
            }
            for (int c = 0; c < C; ++c) {
                r.lo[size_t(c)] = lo[c];
                r.hi[size_t(c)] = hi[c];
            }
            r.nonfinite = bad;
            return r;
        },
        [](Range a, const Range& b) {
            for (size_t c = 0; c < a.lo.size(); ++c) {
                a.lo[c] = std::min(a.lo[c], b.lo[c]);
                a.hi[c] = std::max(a.hi[c], b.hi[c]);
            }
            a.nonfinite += b.nonfinite;
            return a;
        });
}

// Quantise and form the block-local inclusive prefix sums into `local` (W * H * C
// values), one block row per task. Within a block row, running column sums per texel
// make each row one pass: local(x, y) = rowprefix_in_block(x, y) + local(x, y - 1).
void quantise_blocks(ConstImageView image, uint32_t* local, const double* off,
                     const double* sc, const Executor& exec) {
    const int W = image.width, H = image.height, C = image.channels;
    constexpr int kBlock = SummedAreaTable::kBlock;
    const int nby = (H + kBlock - 1) / kBlock;
    exec.parallel_for(0, size_t(nby), 1, [&](size_t b0, size_t b1) {
        for (size_t by = b0; by < b1; ++by) {
            const int y0 = int(by) * kBlock, y1 = std::min(H, y0 + kBlock);
            for (int y = y0; y < y1; ++y) {
                const float* src = image.row(y);
                uint32_t* dst = local + size_t(y) * size_t(W) * size_t(C);
                const uint32_t* above = y > y0 ? dst - size_t(W) * size_t(C) : nullptr;
                switch (C) {
                case 1: quantise_row<1>(src, dst, above, W, off, sc); break;
                case 2: quantise_row<2>(src, dst, above, W, off, sc); break;
                case 3: quantise_row<3>(src, dst, above, W, off, sc); break;
                case 4: quantise_row<4>(src, dst, above, W, off, sc); break;
                default: quantise_row_n(src, dst, above, W, C, off, sc); break;
                }
            }
        }
    });
}

}  // namespace

Result<SummedAreaTable> SummedAreaTable::build(ConstImageView image, const Executor& exec) {
    if (image.empty())
        return Error{ErrorCode::InvalidArgument, "summed-area table of an empty image"};
    const int W = image.width, H = image.height, C = image.channels;
    const Range range = value_range(image, exec);
    if (range.nonfinite)
        return Error{ErrorCode::NonFiniteData,
                     std::to_string(range.nonfinite) +
                         " NaN/Inf values: a summed-area table needs finite texels "
                         "(a NaN policy of black or neighbors repairs them)",
                     "nan"};

    SummedAreaTable t;
    t.m_width = W;
    t.m_height = H;
    t.m_channels = C;
    t.m_offset.resize(size_t(C));
    t.m_scale.resize(size_t(C));
    for (int c = 0; c < C; ++c) {
        const double lo = range.lo[size_t(c)], hi = range.hi[size_t(c)];
        t.m_offset[size_t(c)] = lo;
        t.m_scale[size_t(c)] = hi > lo ? double(kQuantMax) / (hi - lo) : 1.0;
        // A range so wide that the scale underflows/overflows cannot be represented.
        if (!std::isfinite(t.m_scale[size_t(c)]) || t.m_scale[size_t(c)] <= 0)
            return Error{ErrorCode::UnsupportedInput,
                         "value range of channel " + std::to_string(c) +
                             " is too wide for a summed-area table"};
    }
    try {
        // Uninitialised: every value is written by the quantisation pass.
        t.m_local.reset(new uint32_t[image.pixel_count() * size_t(C)]);
    } catch (const std::bad_alloc&) {
        return Error{ErrorCode::ResourceLimit,
                     "not enough memory for the summed-area table"};
    }
    quantise_blocks(image, t.m_local.get(), t.m_offset.data(), t.m_scale.data(), exec);
    Status s = t.build_lines(exec);
    if (!s) return s;
    return t;
}

Result<SummedAreaTable> SummedAreaTable::from_local(int width, int height, int channels,
                                                    std::vector<uint32_t> local,
                                                    std::vector<double> offsets,
                                                    std::vector<double> scales) {
    if (width <= 0 || height <= 0 || channels <= 0 ||
        local.size() != size_t(width) * size_t(height) * size_t(channels) ||
        offsets.size() != size_t(channels) || scales.size() != size_t(channels))
        return Error{ErrorCode::InvalidArgument, "summed-area table sizes disagree"};
    for (double s : scales)
        if (!(s > 0) || !std::isfinite(s))
            return Error{ErrorCode::InvalidArgument,
                         "summed-area table scale is not positive"};
    SummedAreaTable t;
    t.m_width = width;
    t.m_height = height;
    t.m_channels = channels;
    try {
        t.m_local.reset(new uint32_t[local.size()]);
    } catch (const std::bad_alloc&) {
        return Error{ErrorCode::ResourceLimit,
                     "not enough memory for the summed-area table"};
    }
    std::copy(local.begin(), local.end(), t.m_local.get());
    local = {};
    t.m_offset = std::move(offsets);
    t.m_scale = std::move(scales);
    // A local value can never exceed a full block of maximal texels.
    const uint64_t cap = uint64_t(kQuantMax) * kBlock * kBlock;
    for (size_t i = 0, n = t.local_size(); i < n; ++i)
        if (t.m_local[i] > cap)
            return Error{ErrorCode::InvalidArgument,
                         "summed-area table value out of range"};
    Status s = t.build_lines(Executor(1));
    if (!s) return s;
    return t;
}

Status SummedAreaTable::build_lines(const Executor& exec) {
    const int W = m_width, H = m_height, C = m_channels;
    const size_t nrow = size_t(H / kBlock) + 1, ncol = size_t(W / kBlock) + 1;
    const size_t rlen = (size_t(W) + 1) * size_t(C), clen = (size_t(H) + 1) * size_t(C);
    try {
        m_rows.assign(nrow * rlen, 0);
        m_cols.assign(ncol * clen, 0);
    } catch (const std::bad_alloc&) {
        return Status(ErrorCode::ResourceLimit,
                      "not enough memory for the summed-area table");
    }
    // Row line k+1 = row line k + band k, where band k(x) is the sum of block row k over
    // columns [0, x): the last row of block row k holds the block-local column prefix,
    // so band k(x) = (complete blocks left of x) + local(x - 1, last row). Bands are
    // independent (parallel), then summed down in order (exact integers).
    exec.parallel_for(0, nrow - 1, 1, [&](size_t k0, size_t k1) {
        for (size_t k = k0; k < k1; ++k) {
            const int ylast = int(k + 1) * kBlock - 1;
            const uint32_t* L = m_local.get() + size_t(ylast) * size_t(W) * size_t(C);
            int64_t* band = m_rows.data() + (k + 1) * rlen;
            for (int c = 0; c < C; ++c) {
                int64_t done = 0;  // complete blocks left of the current block
                for (int x = 1; x <= W; ++x) {
                    const int64_t v = L[size_t(x - 1) * size_t(C) + size_t(c)];
                    band[size_t(x) * size_t(C) + size_t(c)] = done + v;
                    if (x % kBlock == 0) done += v;
                }
            }
        }
    });
    for (size_t k = 1; k < nrow; ++k) {
        const int64_t* prev = m_rows.data() + (k - 1) * rlen;
        int64_t* next = m_rows.data() + k * rlen;
        for (size_t i = 0; i < rlen; ++i) next[i] += prev[i];
    }
    // Column line k at row y: P(16k, y) = P(16k, 16by) (a row line) + the sum over the
    // block columns left of 16k of local(last column, y - 1) (rows [16by, y) of them;
    // nothing when y is a multiple of 16). Rows are independent: parallel over y.
    exec.parallel_for(0, size_t(H) + 1, 256, [&](size_t ya, size_t yb) {
        std::vector<int64_t> acc(static_cast<size_t>(C));
        for (size_t y = ya; y < yb; ++y) {
            const size_t by = y / kBlock;
            const int64_t* rl = m_rows.data() + by * rlen;
            const uint32_t* L =
                y % kBlock ? m_local.get() + (y - 1) * size_t(W) * size_t(C) : nullptr;
            std::fill(acc.begin(), acc.end(), 0);
            for (size_t k = 0; k < ncol; ++k) {
                int64_t* dst = m_cols.data() + k * clen + y * size_t(C);
                const int64_t* base = rl + k * kBlock * size_t(C);
                for (int c = 0; c < C; ++c) dst[c] = base[c] + acc[size_t(c)];
                if (L && k + 1 < ncol) {
                    const uint32_t* l = L + ((k + 1) * kBlock - 1) * size_t(C);
                    for (int c = 0; c < C; ++c) acc[size_t(c)] += l[c];
                }
            }
        }
    });
    return {};
}

Status SummedAreaTable::box_average(int x0, int y0, int x1, int y1, double* out) const {
    if (!(0 <= x0 && x0 < x1 && x1 <= m_width && 0 <= y0 && y0 < y1 && y1 <= m_height))
        return Status(ErrorCode::InvalidArgument,
                      "box " + std::to_string(x0) + "," + std::to_string(y0) + "," +
                          std::to_string(x1) + "," + std::to_string(y1) +
                          " is empty or outside the " + std::to_string(m_width) + "x" +
                          std::to_string(m_height) + " image");
    const double n = double(x1 - x0) * double(y1 - y0);
    for (int c = 0; c < m_channels; ++c)
        out[c] = mean_from_sum(double(rect_sum(x0, y0, x1, y1, c)), n, c);
    return {};
}

}  // namespace texkit

namespace texkit {
Image SummedAreaTable::texels() const {
    // q(x, y) is the 2x2 difference of the block-local table (terms outside the block
    // are 0): one pass, no line reads.
    Image img(m_width, m_height, m_channels);
    const size_t C = size_t(m_channels), W = size_t(m_width);
    for (int y = 0; y < m_height; ++y) {
        const uint32_t* row = m_local.get() + size_t(y) * W * C;
        const uint32_t* up = y % kBlock ? row - W * C : nullptr;
        float* out = img.data() + size_t(y) * W * C;
        for (size_t x = 0; x < W; ++x) {
            const bool left = x % kBlock != 0;
            for (size_t c = 0; c < C; ++c) {
                int64_t q = row[x * C + c];
                if (left) q -= row[(x - 1) * C + c];
                if (up) {
                    q -= up[x * C + c];
                    if (left) q += up[(x - 1) * C + c];
                }
                out[x * C + c] = float(mean_from_sum(double(q), 1.0, int(c)));
            }
        }
    }
    return img;
}
}  // namespace texkit
