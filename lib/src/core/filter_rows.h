// Private: the two passes of resample(), for the library's streaming callers (the mip
// streamer, the rip-map builder). Not part of the installed API.
//
// Both passes give bit-identical results on every kernel level and thread count
// (filter_rows.cpp states the operation order they all keep).
#pragma once

#include <cstddef>

#include "texkit/core/filter.h"

namespace texkit {

// Filters one row horizontally: a src row of w.n_in texels into a dst row of w.n_out
// texels, `channels` interleaved. Cost: O(w.n_out * taps * channels); inside w's
// uniform run no index table is read (SIMD for 4 channels).
void resample_row(const float* src, float* dst, int channels, const AxisWeights& w);
// dst = sum_k weight_k * rows_k over `length` floats (the vertical pass), summed in
// registers over all taps (dst written once).
void weighted_row_sum(const float* const* rows, const float* weights, int taps, float* dst,
                      size_t length);

namespace detail {
// The row kernels' instruction set: 0 portable scalar, 1 SSE2, 2 AVX2. The default is
// the best the CPU runs (the one dispatch point). set_row_kernel_level caps it (tests
// and benchmarks compare the levels; -1 restores the default); not meant to be called
// while a resample runs.
int row_kernel_level();
void set_row_kernel_level(int level);
const char* row_kernel_name();  // "scalar", "sse2" or "avx2"
}  // namespace detail

}  // namespace texkit
