// PixelStats (texkit/core/pixel_stats.h).
#include "texkit/core/pixel_stats.h"

#include <cassert>

namespace texkit {

PixelStats::PixelStats(int channels)
    : m_channels(channels), m_sum(size_t(channels), 0.0), m_constant(size_t(channels), 1) {}

void PixelStats::scan_row(const float* r, size_t W, bool check_same, bool check_grey,
                          double* out) const {
    const size_t C = size_t(m_channels);
    for (size_t x = 0; x < W; ++x)
        for (size_t c = 0; c < C; ++c) out[c] += r[x * C + c];
    for (size_t c = 0; c < C; ++c) {
        bool same = check_same && m_constant[c];
        for (size_t x = 0; same && x < W; ++x) same = r[x * C + c] == m_first[c];
        out[C + c] = same;
    }
    bool grey = check_grey;
    for (size_t x = 0; grey && x < W; ++x)
        grey = r[x * C] == r[x * C + 1] && r[x * C + 1] == r[x * C + 2];
    out[2 * C] = grey;
}

void PixelStats::add(ConstImageView rows, const Executor& exec) {
    assert(rows.channels == m_channels);
    if (rows.empty()) return;
    const size_t C = size_t(m_channels), W = size_t(rows.width);
    if (m_first.empty()) m_first.assign(rows.pixel(0, 0), rows.pixel(0, 0) + C);
    // Per row: C sums, C "still constant" flags, one "still grey" flag; then combined in
    // row order (the sums' rounding does not depend on how rows were shared out). The
    // comparisons run only for properties still possible, and stop at the row's first
    // texel that rules them out: a typical image costs the sums alone.
    const size_t stride = 2 * C + 1;
    std::vector<double> per_row(size_t(rows.height) * stride);
    bool check_same = false;
    for (char c : m_constant) check_same = check_same || c;
    const bool check_grey = m_mono && C >= 3;
    exec.parallel_for(0, size_t(rows.height), Executor::row_grain(W),
                      [&](size_t y0, size_t y1) {
                          for (size_t y = y0; y < y1; ++y)
                              scan_row(rows.row(int(y)), W, check_same, check_grey,
                                       per_row.data() + y * stride);
                      });
    for (size_t y = 0; y < size_t(rows.height); ++y) {
        const double* in = per_row.data() + y * stride;
        for (size_t c = 0; c < C; ++c) {
            m_sum[c] += in[c];
            m_constant[c] = m_constant[c] && in[C + c] != 0;
        }
        m_mono = m_mono && in[2 * C] != 0;
    }
    m_count += W * size_t(rows.height);
}

std::vector<double> PixelStats::mean() const {
    if (!m_count) return {};
    std::vector<double> m(m_sum);
    for (double& v : m) v /= double(m_count);
    return m;
}

bool PixelStats::constant() const {
    if (!m_count) return false;
    for (char c : m_constant)
        if (!c) return false;
    return true;
}

}  // namespace texkit
