// measure_level_error (texkit/compress/compress.h): the --report's PSNR, max error and
// normal-map angles of a decoded level against the values that were encoded.
#include <algorithm>
#include <cmath>
#include <limits>

#include "texkit/compress/compress.h"

namespace texkit::compress {
namespace {

struct Sums {
    double sq = 0, angle = 0;
    double max_err = 0, max_angle = 0;
    size_t values = 0, texels = 0;
};

Sums combine(Sums a, const Sums& b) {
    a.sq += b.sq, a.angle += b.angle, a.values += b.values, a.texels += b.texels;
    a.max_err = std::max(a.max_err, b.max_err);
    a.max_angle = std::max(a.max_angle, b.max_angle);
    return a;
}

// The reference texel in the format's channels (compress.h's channel mapping).
void reference_texel(const float* p, int C, BlockFormat f, float out[4]) {
    if (f == BlockFormat::BC4 || f == BlockFormat::BC5) {
        out[0] = p[0], out[1] = C > 1 ? p[1] : 0.f, out[2] = out[3] = 0.f;
    } else if (C >= 3) {
        out[0] = p[0], out[1] = p[1], out[2] = p[2], out[3] = C >= 4 ? p[3] : 1.f;
    } else {
        out[0] = out[1] = out[2] = p[0];
        out[3] = C == 2 ? p[1] : 1.f;
    }
}

// Channels that count: those the format stores and the input holds.
int compared_channels(BlockFormat f, int C) {
    switch (f) {
    case BlockFormat::BC4: return 1;
    case BlockFormat::BC5: return 2;
    case BlockFormat::BC1:
    case BlockFormat::BC6H:
    case BlockFormat::BC6H_SF: return 3;
    default: return C == 2 || C == 4 ? 4 : 3;
    }
}

float stored8(float v) {  // the 8-bit value the encoder saw, in 8-bit units
    if (!(v > 0.f)) return 0.f;
    return v >= 1.f ? 255.f : std::nearbyint(v * 255.f);
}
float tonemap(float v) {
    return v > 0.f ? v / (1.f + v) : 0.f;
}

// Angle in degrees between the normals encoded as 0.5 n + 0.5 in ref and dec.
double normal_angle(const float ref[4], const float dec[4], bool two_channel) {
    double a[3], b[3];
    for (int c = 0; c < 3; ++c) a[c] = 2.0 * ref[c] - 1.0, b[c] = 2.0 * dec[c] - 1.0;
    if (two_channel) b[2] = std::sqrt(std::max(0.0, 1.0 - b[0] * b[0] - b[1] * b[1]));
    const double na = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    const double nb = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
    if (na == 0 || nb == 0) return 0;
    const double d = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (na * nb);
    return std::acos(std::clamp(d, -1.0, 1.0)) * 180.0 / M_PI;
}

}  // namespace

LevelError measure_level_error(ConstImageView ref, ConstImageView dec, BlockFormat f,
                               bool normal_map, const Executor& exec) {
    LevelError e;
    if (ref.empty() || ref.width != dec.width || ref.height != dec.height) return e;
    const int K = compared_channels(f, ref.channels);
    const bool hdr = block_is_float(f);
    const Sums s = exec.parallel_reduce(
        0, size_t(ref.height), Executor::row_grain(size_t(ref.width)), Sums{},
        [&](size_t y0, size_t y1) {
            Sums a;
            for (size_t y = y0; y < y1; ++y)
                for (int x = 0; x < ref.width; ++x) {
                    float r[4], d[4] = {0, 0, 0, 1};
                    reference_texel(ref.pixel(x, int(y)), ref.channels, f, r);
                    std::copy(dec.pixel(x, int(y)), dec.pixel(x, int(y)) + dec.channels, d);
                    for (int c = 0; c < K; ++c) {
                        const double diff =
                            hdr ? tonemap(r[c]) - tonemap(d[c])
                                : stored8(r[c]) - std::nearbyint(d[c] * 255.f);
                        a.sq += diff * diff;
                        a.max_err = std::max(a.max_err, std::fabs(diff));
                    }
                    a.values += size_t(K);
                    if (normal_map && ref.channels >= 3) {
                        const float* n = ref.pixel(x, int(y));  // all of x, y, z
                        const float nr[4] = {n[0], n[1], n[2], 0.f};
                        const double ang = normal_angle(nr, d, f == BlockFormat::BC5);
                        a.angle += ang, a.max_angle = std::max(a.max_angle, ang);
                        ++a.texels;
                    }
                }
            return a;
        },
        combine);
    const double mse = s.values ? s.sq / double(s.values) : 0;
    const double peak = hdr ? 1.0 : 255.0;
    e.rmse = std::sqrt(mse);
    e.psnr = mse > 0 ? 10.0 * std::log10(peak * peak / mse)
                     : std::numeric_limits<double>::infinity();
    e.max_error = s.max_err;
    if (s.texels)
        e.mean_angle_deg = s.angle / double(s.texels), e.max_angle_deg = s.max_angle;
    return e;
}

}  // namespace texkit::compress
