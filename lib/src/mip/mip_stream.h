// Private: builds the next mip level from rows of the previous one as they arrive,
// holding only the rows some pending output row still needs.
//
// Each input row is filtered horizontally on arrival; an output row is summed
// vertically as soon as all of its (wrapped) input rows have arrived. With repeat or
// mirror wrap the top output rows need bottom input rows, so those input rows wait
// until the end: memory is O(taps + wrap margin) rows, never the whole level.
// Finished rows go to a sink (in ascending order within one push) or, without one,
// into an image returned by take().
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "texkit/core/exec.h"
#include "texkit/core/filter.h"
#include "texkit/core/image.h"

namespace texkit::detail {

class StreamingDownsampler {
public:
    // sink(k, row): output row k (out_width * channels floats), valid during the call.
    using RowSink = std::function<void(int, const float*)>;

    StreamingDownsampler(int width, int height, int channels, int out_width, int out_height,
                         FilterKind filter, WrapMode wrap_s, WrapMode wrap_t,
                         RowSink sink = {});
    // Rows [next_row, next_row + rows.height) of the input, in order.
    void push(ConstImageView rows, const Executor& exec);
    // Input row j in any order (each row once), single-threaded.
    void push_row(int j, const float* row);
    bool done() const { return m_arrived == m_height; }
    // The finished level (without a sink; valid once every input row was pushed).
    Image take() { return std::move(m_out); }
    // Largest number of horizontally filtered rows held at once (for tests/reports).
    size_t peak_rows_held() const { return m_peak_held; }
    int out_width() const { return m_wx.n_out; }
    int out_height() const { return m_wy.n_out; }

private:
    void arrive(int j, std::vector<int>& ready);
    void emit(const std::vector<int>& ready, const Executor* exec);
    void release(const std::vector<int>& ready);
    // A row buffer (out_width * channels floats): a released one when there is one.
    // Allocating and freeing one per row (and the emit scratch per call) made the
    // allocator return and refetch pages from the kernel: 7% of a 4096^2 mip job in
    // page faults.
    std::unique_ptr<float[]> take_row_buffer();

    int m_width, m_height, m_channels;
    AxisWeights m_wx, m_wy;
    RowSink m_sink;
    std::vector<std::vector<int>> m_users;  // input row -> output rows that read it
    std::vector<int> m_missing;             // output row -> input rows not yet arrived
    std::vector<int> m_pending_users;       // input row -> output rows not yet emitted
    std::vector<std::unique_ptr<float[]>> m_rows;       // horizontally filtered input rows
    std::vector<std::unique_ptr<float[]>> m_free_rows;  // released row buffers
    std::unique_ptr<float[]> m_scratch;                 // emit's sums, with a sink
    size_t m_scratch_len = 0;
    Image m_out;
    int m_next_row = 0, m_arrived = 0;
    size_t m_held = 0, m_peak_held = 0;
};

}  // namespace texkit::detail
