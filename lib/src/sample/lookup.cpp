#include "texkit/sample/lookup.h"

#include <cmath>

namespace texkit {
namespace {
// Texel-space coordinate to an integer index, safe for non-finite and huge values.
inline int safe_floor(double x) {
    if (!std::isfinite(x)) return 0;
    if (x < -1e9) return -1000000000;
    if (x > 1e9) return 1000000000;
    return int(std::floor(x));
}
inline void read_texel(ConstImageView img, int x, int y, WrapMode ws, WrapMode wt,
                       float weight, float* out) {
    const int xi = wrap_index(x, img.width, ws);
    const int yi = wrap_index(y, img.height, wt);
    if (xi < 0 || yi < 0) return;  // black
    const float* p = img.pixel(xi, yi);
    for (int c = 0; c < img.channels; ++c) out[c] += weight * p[c];
}
}  // namespace

void nearest_lookup(ConstImageView image, double x, double y, WrapMode wrap_s,
                    WrapMode wrap_t, float* out) {
    for (int c = 0; c < image.channels; ++c) out[c] = 0.f;
    read_texel(image, safe_floor(x), safe_floor(y), wrap_s, wrap_t, 1.f, out);
}

void bilinear_lookup(ConstImageView image, double x, double y, WrapMode wrap_s,
                     WrapMode wrap_t, float* out) {
    for (int c = 0; c < image.channels; ++c) out[c] = 0.f;
    if (!std::isfinite(x) || !std::isfinite(y)) {
        read_texel(image, 0, 0, wrap_s, wrap_t, 1.f, out);
        return;
    }
    // Texel centres sit at i + 0.5: shift so that integer positions are centres.
    const double fx = x - 0.5, fy = y - 0.5;
    const int x0 = safe_floor(fx), y0 = safe_floor(fy);
    const float tx = float(fx - x0), ty = float(fy - y0);
    read_texel(image, x0, y0, wrap_s, wrap_t, (1 - tx) * (1 - ty), out);
    read_texel(image, x0 + 1, y0, wrap_s, wrap_t, tx * (1 - ty), out);
    read_texel(image, x0, y0 + 1, wrap_s, wrap_t, (1 - tx) * ty, out);
    read_texel(image, x0 + 1, y0 + 1, wrap_s, wrap_t, tx * ty, out);
}

}  // namespace texkit
