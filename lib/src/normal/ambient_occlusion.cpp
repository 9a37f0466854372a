// Horizon-based ambient occlusion of a height field, and its brute-force reference.
//
// Both work on a copy of the height, scaled to texel units and padded on every side by
// ceil(radius) + 2 texels with the wrap mode, so that the per-texel loops never test a
// border. A sample at p + t*d (p a texel centre, d a unit direction) has the same
// fractional offset for every p, so its 4 bilinear weights and its offset into the
// padded buffer are computed once per (direction, step).
#include "texkit/normal/ambient_occlusion.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace texkit {

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Padded {
    std::vector<float> data;
    int pad = 0;
    size_t stride = 0;  // floats per padded row
    const float* at(int x, int y) const {
        return data.data() + size_t(y + pad) * stride + size_t(x + pad);
    }
};

Padded make_padded(ConstImageView h, int pad, WrapMode wrap, float scale,
                   const Executor& exec) {
    Padded p;
    p.pad = pad;
    p.stride = size_t(h.width) + 2 * size_t(pad);
    const size_t rows = size_t(h.height) + 2 * size_t(pad);
    p.data.resize(p.stride * rows);
    exec.parallel_for(0, rows, Executor::row_grain(p.stride), [&](size_t r0, size_t r1) {
        for (size_t r = r0; r < r1; ++r) {
            const float* src = h.row(wrap_index(int(r) - pad, h.height, wrap));
            float* dst = p.data.data() + r * p.stride;
            for (size_t i = 0; i < p.stride; ++i)
                dst[i] = scale * src[size_t(wrap_index(int(i) - pad, h.width, wrap)) *
                                     size_t(h.channels)];
        }
    });
    return p;
}

// One bilinear sample at offset (dx, dy) texels from every texel centre.
struct Tap {
    ptrdiff_t offset;  // of the top-left of the 4 texels, in floats
    float w00, w10, w01, w11;
    float inv_t;  // 1 / horizontal distance
};

Tap make_tap(double dx, double dy, double t, size_t stride) {
    const double fx0 = std::floor(dx), fy0 = std::floor(dy);
    const float fx = float(dx - fx0), fy = float(dy - fy0);
    Tap tap;
    tap.offset = ptrdiff_t(fy0) * ptrdiff_t(stride) + ptrdiff_t(fx0);
    tap.w00 = (1 - fx) * (1 - fy);
    tap.w10 = fx * (1 - fy);
    tap.w01 = (1 - fx) * fy;
    tap.w11 = fx * fy;
    tap.inv_t = float(1.0 / t);
    return tap;
}

// max(0, max over taps of (h(p + t d) - h(p)) / t): the tangent of the horizon.
inline float horizon_tan(const float* p, const Tap* taps, int n, size_t stride) {
    const float h0 = p[0];
    float best = 0.f;
    for (int i = 0; i < n; ++i) {
        const Tap& t = taps[i];
        const float* q = p + t.offset;
        const float hs =
            t.w00 * q[0] + t.w10 * q[1] + t.w01 * q[stride] + t.w11 * q[stride + 1];
        best = std::max(best, (hs - h0) * t.inv_t);
    }
    return best;
}

Status check(ConstImageView height, const AmbientOcclusionOptions& o) {
    if (height.empty())
        return {ErrorCode::InvalidArgument, "ambient_occlusion: empty height image"};
    if (o.directions < 1 || o.directions > 1024)
        return {ErrorCode::InvalidArgument,
                "ambient_occlusion: directions must be 1..1024"};
    if (!(o.radius > 0.f) || o.radius > 4096.f)
        return {ErrorCode::InvalidArgument,
                "ambient_occlusion: the radius must be > 0 and <= 4096 texels"};
    if (o.steps < 0 || o.steps > 4096)
        return {ErrorCode::InvalidArgument, "ambient_occlusion: steps must be 0..4096"};
    if (o.wrap == WrapMode::Black)
        return {ErrorCode::InvalidArgument,
                "ambient_occlusion: wrap 'black' is not supported (use clamp, repeat or "
                "mirror)"};
    if (!(o.height_scale > 0.0) || !std::isfinite(o.height_scale))
        return {ErrorCode::InvalidArgument,
                "ambient_occlusion: the height scale must be a finite number > 0"};
    return {};
}

}  // namespace

Result<Image> ambient_occlusion(ConstImageView height,
                                const AmbientOcclusionOptions& options,
                                const Executor& exec) {
    if (Status s = check(height, options); !s) return s;
    const int pad = int(std::ceil(options.radius)) + 2;
    const Padded p =
        make_padded(height, pad, options.wrap, float(options.height_scale), exec);
    // Default: two samples per texel of radius (docs/normalmap.md: error halves from one).
    const int steps =
        options.steps > 0 ? options.steps : int(std::ceil(2.0 * options.radius));
    const int dirs = options.directions;
    std::vector<Tap> taps(size_t(dirs) * size_t(steps));
    for (int k = 0; k < dirs; ++k) {
        const double phi = 2.0 * kPi * (k + 0.5) / dirs;
        for (int i = 0; i < steps; ++i) {
            const double t = double(options.radius) * (i + 1) / steps;
            taps[size_t(k) * steps + i] =
                make_tap(t * std::cos(phi), t * std::sin(phi), t, p.stride);
        }
    }
    auto out = Image::create(height.width, height.height, 1);
    if (!out) return out.error();
    ImageView ov = out->view();
    const float inv_dirs = 1.f / float(dirs);
    // Row-wise: for one (direction, step) tap every texel of the row reads the same
    // offsets, so the loop over x is a contiguous, vectorisable sweep. The arithmetic per
    // texel (taps in order, directions summed in order) is that of horizon_tan().
    exec.parallel_for(
        0, size_t(height.height), Executor::row_grain(size_t(height.width), 2048),
        [&](size_t y0, size_t y1) {
            const int w = height.width;
            std::vector<float> best(static_cast<size_t>(w)), sum(static_cast<size_t>(w));
            for (size_t y = y0; y < y1; ++y) {
                const float* base = p.at(0, int(y));
                std::fill(sum.begin(), sum.end(), 0.f);
                for (int k = 0; k < dirs; ++k) {
                    std::fill(best.begin(), best.end(), 0.f);
                    const Tap* tk = taps.data() + size_t(k) * steps;
                    for (int i = 0; i < steps; ++i) {
                        const Tap t = tk[i];
                        const float* q0 = base + t.offset;
                        const float* q1 = q0 + p.stride;
                        float* bp = best.data();
                        for (int x = 0; x < w; ++x) {
                            const float hs = t.w00 * q0[x] + t.w10 * q0[x + 1] +
                                             t.w01 * q1[x] + t.w11 * q1[x + 1];
                            bp[x] = std::max(bp[x], (hs - base[x]) * t.inv_t);
                        }
                    }
                    // AO = mean over azimuths of cos^2(horizon) = mean of 1 / (1 + tan^2).
                    for (int x = 0; x < w; ++x) sum[x] += 1.f / (1.f + best[x] * best[x]);
                }
                float* o = ov.row(int(y));
                for (int x = 0; x < w; ++x) o[x] = sum[x] * inv_dirs;
            }
        });
    return out;
}

Result<Image> ambient_occlusion_reference(ConstImageView height,
                                          const AmbientOcclusionOptions& options,
                                          int azimuths, int elevations, double step,
                                          const Executor& exec) {
    if (Status s = check(height, options); !s) return s;
    if (azimuths < 1 || elevations < 1 || !(step > 0.0))
        return Error{
            ErrorCode::InvalidArgument,
            "ambient_occlusion_reference: azimuths, elevations and step must be > 0"};
    const int pad = int(std::ceil(options.radius)) + 2;
    const Padded p =
        make_padded(height, pad, options.wrap, float(options.height_scale), exec);
    // March points t = step, 2 step, ... and t = R exactly.
    std::vector<double> ts;
    for (double t = step; t < options.radius; t += step) ts.push_back(t);
    ts.push_back(options.radius);
    const int n = int(ts.size());
    std::vector<Tap> taps(size_t(azimuths) * size_t(n));
    for (int a = 0; a < azimuths; ++a) {
        // Azimuths offset by a quarter stratum from ambient_occlusion's, so the reference
        // does not share its sample directions.
        const double phi = 2.0 * kPi * (a + 0.25) / azimuths;
        for (int i = 0; i < n; ++i)
            taps[size_t(a) * n + i] =
                make_tap(ts[i] * std::cos(phi), ts[i] * std::sin(phi), ts[i], p.stride);
    }
    // Cosine-weighted strata: zenith angle z_j with sin^2 z_j = (j + 0.5) / E, so every
    // ray carries the same weight 1 / (A E). The ray at elevation e = pi/2 - z is blocked
    // iff some march point lies above it: h(p + t d) - h(p) > t tan(e).
    std::vector<float> tan_e(static_cast<size_t>(elevations));
    for (int j = 0; j < elevations; ++j) {
        const double s2 = (j + 0.5) / elevations;
        const double z = std::asin(std::sqrt(s2));
        tan_e[j] = float(std::tan(kPi / 2 - z));
    }
    auto out = Image::create(height.width, height.height, 1);
    if (!out) return out.error();
    ImageView ov = out->view();
    exec.parallel_for(0, size_t(height.height), 1, [&](size_t y0, size_t y1) {
        for (size_t y = y0; y < y1; ++y) {
            for (int x = 0; x < height.width; ++x) {
                const float* c = p.at(x, int(y));
                long visible = 0;
                for (int a = 0; a < azimuths; ++a) {
                    // Each ray is tested against every march point; testing the largest
                    // (h - h0) / t once is the same test for all rays of this azimuth.
                    const float tn =
                        horizon_tan(c, taps.data() + size_t(a) * n, n, p.stride);
                    for (int j = 0; j < elevations; ++j) visible += tan_e[j] >= tn ? 1 : 0;
                }
                ov.row(int(y))[x] =
                    float(double(visible) / (double(azimuths) * elevations));
            }
        }
    });
    return out;
}

}  // namespace texkit
