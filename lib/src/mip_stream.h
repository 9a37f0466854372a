// Private: builds level 1 of a mip chain from level 0 rows that arrive top to bottom,
// holding only the rows some pending output row still needs.
//
// Each input row is filtered horizontally on arrival; an output row is summed
// vertically as soon as all of its (wrapped) input rows have arrived. With repeat or
// mirror wrap the top output rows need bottom input rows, so their input rows wait
// until the end: memory is O(taps + wrap margin) rows, never the whole image.
#pragma once

#include <memory>
#include <vector>

#include "texkit/exec.h"
#include "texkit/filter.h"
#include "texkit/image.h"

namespace texkit::detail {

class StreamingDownsampler {
public:
    StreamingDownsampler(int width, int height, int channels, int out_width, int out_height,
                         FilterKind filter, WrapMode wrap_s, WrapMode wrap_t);
    // Rows [next_row, next_row + rows.height) of the input.
    void push(ConstImageView rows, const Executor& exec);
    bool done() const { return m_next_row == m_height; }
    // The finished level (valid once every input row was pushed).
    Image take() { return std::move(m_out); }
    // Largest number of horizontally filtered rows held at once (for tests/reports).
    size_t peak_rows_held() const { return m_peak_held; }

private:
    int m_width, m_height, m_channels;
    AxisWeights m_wx, m_wy;
    std::vector<std::vector<int>> m_users;  // input row -> output rows that read it
    std::vector<int> m_missing;             // output row -> input rows not yet arrived
    std::vector<int> m_pending_users;       // input row -> output rows not yet emitted
    std::vector<std::unique_ptr<float[]>> m_rows;  // horizontally filtered input rows
    Image m_out;
    int m_next_row = 0;
    size_t m_held = 0, m_peak_held = 0;
};

}  // namespace texkit::detail
