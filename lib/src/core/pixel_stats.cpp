// PixelStats (texkit/core/pixel_stats.h).
#include "texkit/core/pixel_stats.h"

#include <cassert>

namespace texkit {

PixelStats::PixelStats(int channels)
    : m_channels(channels), m_sum(size_t(channels), 0.0), m_constant(size_t(channels), 1) {}

void PixelStats::add(ConstImageView rows, const Executor& exec) {
    assert(rows.channels == m_channels);
    if (rows.empty()) return;
    const size_t C = size_t(m_channels), W = size_t(rows.width);
    if (m_first.empty()) m_first.assign(rows.pixel(0, 0), rows.pixel(0, 0) + C);
    // Per row: C sums, C "still constant" flags, one "still grey" flag; then combined in
    // row order (the sums' rounding does not depend on how rows were shared out).
    const size_t stride = 2 * C + 1;
    std::vector<double> per_row(size_t(rows.height) * stride);
    exec.parallel_for(0, size_t(rows.height), Executor::row_grain(W),
                      [&](size_t y0, size_t y1) {
                          for (size_t y = y0; y < y1; ++y) {
                              const float* r = rows.row(int(y));
                              double* out = per_row.data() + y * stride;
                              std::vector<char> same(C, 1);
                              bool grey = C >= 3;
                              for (size_t x = 0; x < W; ++x) {
                                  const float* p = r + x * C;
                                  for (size_t c = 0; c < C; ++c) {
                                      out[c] += p[c];
                                      same[c] = same[c] && p[c] == m_first[c];
                                  }
                                  grey = grey && p[0] == p[1] && p[1] == p[2];
                              }
                              for (size_t c = 0; c < C; ++c) out[C + c] = same[c];
                              out[2 * C] = grey;
                          }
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
