// Private: the two passes of resample(), for the library's streaming callers (the mip
// streamer, the rip-map builder). Not part of the installed API.
#pragma once

#include <cstddef>

#include "texkit/core/filter.h"

namespace texkit {

// Filters one row horizontally: a src row of w.n_in texels into a dst row of w.n_out
// texels, `channels` interleaved. Cost: O(w.n_out * taps * channels).
void resample_row(const float* src, float* dst, int channels, const AxisWeights& w);
// dst = sum_k weight_k * rows_k over `length` floats (the vertical pass).
void weighted_row_sum(const float* const* rows, const float* weights, int taps, float* dst,
                      size_t length);

}  // namespace texkit
