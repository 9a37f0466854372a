// Private helpers shared by noise.cpp and noise_grid.cpp.
#pragma once

#include <cstdint>
#include <vector>

#include "texkit/noise/noise.h"

namespace texkit::detail {

// Hash index (0..255) of lattice coordinate i on an axis of period `period` cells:
// m = i mod period (floor modulo, in [0, period)), then folded into 0..255. For m < 256
// the fold is the identity, so period 256 is exactly Perlin's `i & 255`; periods above
// 256 add 97 per block of 256 so that blocks do not repeat the same hash sequence.
inline int fold_hash_index(int64_t m) {
    return int((m + 97 * (m >> 8)) & 255);
}
inline int64_t floor_mod(int64_t i, int64_t period) {
    int64_t m = i % period;
    return m < 0 ? m + period : m;
}
inline int lattice_hash_index(int64_t i, int64_t period) {
    return period == 256 ? int(i & 255) : fold_hash_index(floor_mod(i, period));
}

// Gradient vectors of Perlin's 16 hash values (components -1, 0, 1).
void gradient_table(double gx[16], double gy[16], double gz[16]);

// "avx2" or "scalar": the kernel render_noise_slice uses for option `kernel`
// (0 auto, 1 scalar).
const char* grid_kernel_name(int kernel);

// Raw values of every row of every slice (views[k] at texel depth z_texel[k]) into
// channel 0; rows of all slices are one parallel range (noise_grid.cpp).
Status render_noise_rows(const NoisePlan& plan, const std::vector<ImageView>& views,
                         const std::vector<double>& z_texel, const Executor& exec);

// Checks that texel depth z keeps every octave's position below 2^40.
Status check_slice_z(const NoisePlan& plan, double z_texel);

}  // namespace texkit::detail
