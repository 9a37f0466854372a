// texkit/mip/sat.h: summed-area tables (Crow 1984) that stay exact at any size.
//
// Representation (docs/sat-format.md). Each channel c is quantised to 24-bit fixed
// point relative to its own value range:
//   q = round((v - offset_c) * scale_c),  scale_c = (2^24 - 1) / (max_c - min_c),
//   offset_c = min_c   (scale_c = 1 when the channel is constant),
// so the quantisation error of any average is at most 0.5 / scale_c, i.e. 3e-8 of the
// value range. Integer sums of q are exact: a 16 x 16 block of q fits in uint32, the whole
// image (up to 2^28 texels per 2^24 range, i.e. 16384^2, and far beyond: 2^39 texels)
// fits in int64. The table keeps
//   local(x, y)   uint32, the inclusive sum of q over the part of x's and y's 16 x 16
//                 block up to and including (x, y)  (one value per texel and channel);
//   row line k    int64 P(x, 16k) for x in [0, W]   (one line every 16 rows);
//   column line k int64 P(16k, y) for y in [0, H]   (one line every 16 columns);
// where P(x, y) is the sum of q over texels [0, x) x [0, y). Then
//   P(x, y) = P(16bx, y) + P(x, 16by) - P(16bx, 16by) + local(x - 1, y - 1)
// with bx = x / 16, by = y / 16 (the local term is 0 when x or y is a multiple of 16).
// Memory: 4 bytes per texel and channel plus 16 bytes per 16 texels on the lines, i.e.
// the same as the float image. Every rectangle sum is exact in integers, so the average
// over ANY rectangle, 1 x 1 boxes at the far corner of a 16384^2 image included, is
// within 3e-8 of the value range of the brute-force average (float32 prefix sums are off
// by 0.5 for a 1 x 1 box at 4096^2; see ../../docs/sampling.md).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "texkit/core/exec.h"
#include "texkit/core/export.h"
#include "texkit/core/image.h"
#include "texkit/core/result.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

class SummedAreaTable {
public:
    static constexpr int kBlock = 16;                       // local block size
    static constexpr uint32_t kQuantMax = (1u << 24) - 1u;  // q in [0, kQuantMax]

    SummedAreaTable() = default;
    SummedAreaTable(SummedAreaTable&&) noexcept = default;
    SummedAreaTable& operator=(SummedAreaTable&&) noexcept = default;

    // Builds the table of `image` (all channels). Errors: InvalidArgument (empty view),
    // NonFiniteData (a NaN/Inf texel: repair it first, see mipmap.h), ResourceLimit
    // (allocation failed). Cost: two passes over the image, O(W*H*C); deterministic for
    // any thread count.
    static Result<SummedAreaTable> build(ConstImageView image, const Executor& exec);

    // Rebuilds the lines from the local table and the quantisation parameters (what a
    // file holds). `local` has width*height*channels values, row-major, interleaved.
    // Errors: InvalidArgument when sizes disagree or a local value is impossible.
    static Result<SummedAreaTable> from_local(int width, int height, int channels,
                                              std::vector<uint32_t> local,
                                              std::vector<double> offsets,
                                              std::vector<double> scales);

    bool empty() const { return m_width == 0; }
    int width() const { return m_width; }
    int height() const { return m_height; }
    int channels() const { return m_channels; }
    double offset(int c) const { return m_offset[size_t(c)]; }
    double scale(int c) const { return m_scale[size_t(c)]; }
    // The local table: width * height * channels values, row-major, interleaved.
    const uint32_t* local() const { return m_local.get(); }
    size_t local_size() const {
        return size_t(m_width) * size_t(m_height) * size_t(m_channels);
    }
    const std::vector<double>& offsets() const { return m_offset; }
    const std::vector<double>& scales() const { return m_scale; }

    // P(x, y): exact sum of quantised values over texels [0, x) x [0, y);
    // 0 <= x <= width, 0 <= y <= height (asserted). Reads 4 values.
    int64_t prefix(int x, int y, int c) const {
        const int bx = x / kBlock, by = y / kBlock;
        const int64_t* rl =
            m_rows.data() + (size_t(by) * (size_t(m_width) + 1)) * m_channels;
        const int64_t* cl =
            m_cols.data() + (size_t(bx) * (size_t(m_height) + 1)) * m_channels;
        int64_t p = cl[size_t(y) * m_channels + c] + rl[size_t(x) * m_channels + c] -
                    cl[size_t(by) * kBlock * m_channels + c];
        if (x % kBlock && y % kBlock)
            p +=
                m_local[(size_t(y - 1) * size_t(m_width) + size_t(x - 1)) * m_channels + c];
        return p;
    }
    // Exact quantised sum over [x0, x1) x [y0, y1) (0 <= x0 <= x1 <= width, same for y).
    int64_t rect_sum(int x0, int y0, int x1, int y1, int c) const {
        return prefix(x1, y1, c) - prefix(x0, y1, c) - prefix(x1, y0, c) +
               prefix(x0, y0, c);
    }
    // Converts a quantised sum over n texels back to a mean value of channel c.
    double mean_from_sum(double sum, double n, int c) const {
        return m_offset[size_t(c)] + sum / (n * m_scale[size_t(c)]);
    }

    // The dequantised texels (offset + q / scale), i.e. level 0 to 3e-8 of the range.
    Image texels() const;

    // Average of every channel over texels x0 <= x < x1, y0 <= y < y1 (row 0 at the
    // top) into out[0..channels). Error: InvalidArgument for an empty rectangle or one
    // outside the image. O(1): 16 reads per channel.
    Status box_average(int x0, int y0, int x1, int y1, double* out) const;

private:
    Status build_lines(const Executor& exec);

    int m_width = 0, m_height = 0, m_channels = 0;
    std::vector<double> m_offset, m_scale;
    std::unique_ptr<uint32_t[]> m_local;  // W * H * C, allocated uninitialised
    std::vector<int64_t> m_rows;          // (H / 16 + 1) lines of (W + 1) * C
    std::vector<int64_t> m_cols;          // (W / 16 + 1) lines of (H + 1) * C
};

}  // namespace texkit
TEXKIT_PUBLIC_END
