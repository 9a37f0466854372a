// texkit/core/pixel_stats.h: running per-channel statistics of an image fed in row
// strips, top to bottom. They answer maketx's questions about an image: its mean
// (oiio:AverageColor), whether every texel holds the same values (oiio:ConstantColor,
// --constant-color-detect), whether one channel holds one value everywhere
// (--opaque-detect: alpha 1 everywhere) and whether channels 0, 1, 2 are equal in every
// texel (--monochrome-detect).
//
// "Equal" is exact equality of the float values given, no tolerance (maketx's
// threshold 0): 8/16-bit data decoded to code / (2^bits - 1) is equal exactly when the
// codes are, so one 8-bit texel a code (1/255) off is not constant and alpha 254/255 is
// not opaque; half/float data must match to the bit (except +0 == -0). NaN equals
// nothing, so an image holding NaN is never constant.
//
// Sums are in double, per row, added in row order: the mean does not depend on the
// Executor's thread count. Cost: one pass over the texels, parallel by rows; memory: a
// few doubles per row of the largest strip.
#pragma once

#include <cstddef>
#include <vector>

#include "texkit/core/exec.h"
#include "texkit/core/export.h"
#include "texkit/core/image.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

class PixelStats {
public:
    explicit PixelStats(int channels);

    // Adds the next rows (rows.channels must be channels(); an empty view adds
    // nothing). Programmer error (debug assert) on a channel mismatch.
    void add(ConstImageView rows, const Executor& exec);

    int channels() const { return m_channels; }
    size_t count() const { return m_count; }  // texels added
    // Per channel, the mean of the texels added (empty before any).
    std::vector<double> mean() const;
    // The first texel added (empty before any).
    const std::vector<float>& first() const { return m_first; }
    // Channel c equals first()[c] in every texel added.
    bool constant_channel(int c) const { return m_count && m_constant[size_t(c)]; }
    // Every channel constant: the image is one colour.
    bool constant() const;
    // Three or more channels and channels 0, 1, 2 equal in every texel added.
    bool monochrome() const { return m_count && m_channels >= 3 && m_mono; }

private:
    // One row's sums and flags into out[0 .. 2C]: C sums, C constant flags, grey.
    void scan_row(const float* row, size_t width, bool check_same, bool check_grey,
                  double* out) const;
    int m_channels;
    size_t m_count = 0;
    std::vector<double> m_sum;
    std::vector<float> m_first;
    std::vector<char> m_constant;  // per channel
    bool m_mono = true;
};

}  // namespace texkit
TEXKIT_PUBLIC_END
