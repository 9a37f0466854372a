#include "mip/mip_stream.h"

#include <algorithm>

#include "core/filter_rows.h"

namespace texkit::detail {

StreamingDownsampler::StreamingDownsampler(int width, int height, int channels,
                                           int out_width, int out_height, FilterKind filter,
                                           WrapMode wrap_s, WrapMode wrap_t, RowSink sink)
    : m_width(width),
      m_height(height),
      m_channels(channels),
      m_wx(make_axis_weights(width, out_width, filter, wrap_s)),
      m_wy(make_axis_weights(height, out_height, filter, wrap_t)),
      m_sink(std::move(sink)),
      m_users(size_t(height)),
      m_missing(size_t(out_height)),
      m_pending_users(size_t(height), 0),
      m_rows(size_t(height)) {
    if (!m_sink) m_out = Image(out_width, out_height, channels);
    for (int k = 0; k < out_height; ++k) {
        const int f = m_wy.first[size_t(k)], n = m_wy.count[size_t(k)];
        m_missing[size_t(k)] = n;
        for (int t = 0; t < n; ++t) {
            const int j = m_wy.index[size_t(f + t)];
            m_users[size_t(j)].push_back(k);
            ++m_pending_users[size_t(j)];
        }
    }
}

void StreamingDownsampler::arrive(int j, std::vector<int>& ready) {
    ++m_arrived;
    if (m_rows[size_t(j)]) m_peak_held = std::max(m_peak_held, ++m_held);
    for (int k : m_users[size_t(j)])
        if (--m_missing[size_t(k)] == 0) ready.push_back(k);
}

void StreamingDownsampler::emit(const std::vector<int>& ready_in, const Executor* exec) {
    if (ready_in.empty()) return;
    std::vector<int> ready = ready_in;
    std::sort(ready.begin(), ready.end());
    const size_t out_len = size_t(m_wx.n_out) * size_t(m_channels);
    // With a sink the sums go to a scratch block first, then to the sink in order.
    if (m_sink && m_scratch_len < ready.size() * out_len) {
        m_scratch_len = ready.size() * out_len;
        m_scratch.reset(new float[m_scratch_len]);
    }
    float* const scratch = m_scratch.get();
    auto sum_rows = [&](size_t i0, size_t i1) {
        std::vector<const float*> taps;
        for (size_t i = i0; i < i1; ++i) {
            const int k = ready[i];
            const int f = m_wy.first[size_t(k)], c = m_wy.count[size_t(k)];
            taps.resize(size_t(c));
            for (int t = 0; t < c; ++t)
                taps[size_t(t)] = m_rows[size_t(m_wy.index[size_t(f + t)])].get();
            float* dst = m_sink ? scratch + i * out_len : m_out.view().row(k);
            weighted_row_sum(taps.data(), m_wy.weight.data() + f, c, dst, out_len);
        }
    };
    if (exec)
        exec->parallel_for(0, ready.size(),
                           std::max<size_t>(1, Executor::row_grain(out_len)), sum_rows);
    else
        sum_rows(0, ready.size());
    release(ready);
    if (m_sink)
        for (size_t i = 0; i < ready.size(); ++i) m_sink(ready[i], scratch + i * out_len);
}

void StreamingDownsampler::release(const std::vector<int>& ready) {
    for (int k : ready) {
        const int f = m_wy.first[size_t(k)], c = m_wy.count[size_t(k)];
        for (int t = 0; t < c; ++t) {
            const int j = m_wy.index[size_t(f + t)];
            if (--m_pending_users[size_t(j)] == 0 && m_rows[size_t(j)]) {
                m_free_rows.push_back(std::move(m_rows[size_t(j)]));
                --m_held;
            }
        }
    }
}

std::unique_ptr<float[]> StreamingDownsampler::take_row_buffer() {
    if (m_free_rows.empty())
        return std::unique_ptr<float[]>(new float[size_t(m_wx.n_out) * size_t(m_channels)]);
    std::unique_ptr<float[]> b = std::move(m_free_rows.back());
    m_free_rows.pop_back();
    return b;
}

void StreamingDownsampler::push(ConstImageView rows, const Executor& exec) {
    const int y0 = m_next_row;
    const int n = rows.height;
    // Horizontal pass on the new rows (only those some output row reads).
    for (int r = 0; r < n; ++r)
        if (m_pending_users[size_t(y0 + r)] > 0) m_rows[size_t(y0 + r)] = take_row_buffer();
    exec.parallel_for(0, size_t(n), Executor::row_grain(size_t(m_width)),
                      [&](size_t r0, size_t r1) {
                          for (size_t r = r0; r < r1; ++r) {
                              float* dst = m_rows[size_t(y0) + r].get();
                              if (dst)
                                  resample_row(rows.row(int(r)), dst, m_channels, m_wx);
                          }
                      });
    std::vector<int> ready;
    for (int r = 0; r < n; ++r) arrive(y0 + r, ready);
    m_next_row += n;
    emit(ready, &exec);
}

void StreamingDownsampler::push_row(int j, const float* row) {
    if (m_pending_users[size_t(j)] > 0) {
        m_rows[size_t(j)] = take_row_buffer();
        resample_row(row, m_rows[size_t(j)].get(), m_channels, m_wx);
    }
    std::vector<int> ready;
    arrive(j, ready);
    emit(ready, nullptr);
}

}  // namespace texkit::detail
