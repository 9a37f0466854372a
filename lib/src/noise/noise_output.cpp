// From raw noise to stored values (texkit/noise/noise.h): the [0,1] remap, colour ramps and
// the dither for 8-bit output, and render_noise which ties them to the grid kernel.
// (The --ramp text syntax is texgen's: tools/common/noise_ramp.cpp.)
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include "core/util.h"
#include "noise/noise_pvt.h"
#include "texkit/noise/noise.h"

namespace texkit {
namespace {

// lowbias32 (Chris Wellons' integer hash): the dither's per-texel random numbers.
inline uint32_t hash32(uint32_t x) {
    x ^= x >> 16;
    x *= 0x7feb352dU;
    x ^= x >> 15;
    x *= 0x846ca68bU;
    x ^= x >> 16;
    return x;
}

}  // namespace

void finish_noise_image(const NoisePlan& plan, const NoiseOutputOptions& output,
                        ConstImageView raw, ImageView out, int slice, int first_row) {
    const bool ramp = !output.raw && !output.ramp.empty();
    const int oc = out.channels;
    const double lsb = output.dither_bits > 0 && !output.raw
                           ? 1.0 / double((1u << output.dither_bits) - 1)
                           : 0;
    const auto& stops = output.ramp;
    for (int y = 0; y < raw.height; ++y) {
        const float* src = raw.row(y);
        float* dst = out.row(y);
        for (int x = 0; x < raw.width; ++x) {
            const double r = src[size_t(x) * size_t(raw.channels)];
            double v = output.raw ? r : std::clamp(plan.remap(r), 0.0, 1.0);
            double rgb[3] = {v, v, v};
            if (ramp) {
                size_t k = 0;
                while (k + 1 < stops.size() && stops[k + 1].position < v) ++k;
                const RampStop& s0 = stops[k];
                const RampStop& s1 = stops[std::min(k + 1, stops.size() - 1)];
                const double span = s1.position - s0.position;
                double t = span > 0 ? (v - s0.position) / span : 0;
                t = std::clamp(t, 0.0, 1.0);
                if (v <= stops.front().position) t = 0;
                for (int c = 0; c < 3; ++c)
                    rgb[c] = s0.rgb[c] + t * (s1.rgb[c] - s0.rgb[c]);
            }
            for (int c = 0; c < oc; ++c) {
                double value = rgb[std::min(c, 2)];
                if (lsb > 0) {
                    // Triangular (TPDF) dither of +-1 LSB: two uniforms from a hash of
                    // (x, y, slice, channel), so the result is deterministic.
                    const uint32_t key =
                        hash32(uint32_t(x) * 0x9E3779B1u ^
                               hash32(uint32_t(y + first_row) * 0x85EBCA77u ^
                                      hash32(uint32_t(slice) * 4 + uint32_t(c))));
                    const double u1 = double(key & 0xFFFF) / 65536.0;
                    const double u2 = double(key >> 16) / 65536.0;
                    value = std::clamp(value + (u1 + u2 - 1.0) * lsb, 0.0, 1.0);
                }
                dst[size_t(x) * size_t(oc) + size_t(c)] = float(value);
            }
        }
    }
}

Result<std::vector<Image>> render_noise(const NoisePlan& plan, double z_texel,
                                        const NoiseOutputOptions& output,
                                        const Executor& exec) {
    const NoiseOptions& o = plan.options;
    if (o.width <= 0 || o.height <= 0 || o.depth <= 0)
        return Error{ErrorCode::InvalidArgument, "noise grid size is not set"};
    const unsigned __int128 texels = (unsigned __int128)o.width * o.height * o.depth;
    if (texels > (unsigned __int128)1 << 31)
        return Error{ErrorCode::ResourceLimit, "noise grid of " + std::to_string(o.width) +
                                                   "x" + std::to_string(o.height) + "x" +
                                                   std::to_string(o.depth) +
                                                   " texels is over the 2^31 limit"};
    if (o.depth == 1) {
        if (Status s = detail::check_slice_z(plan, z_texel); !s.ok()) return s;
    }
    const int slices = o.depth;
    std::vector<Image> raw;
    std::vector<ImageView> views;
    std::vector<double> zs;
    for (int k = 0; k < slices; ++k) {
        Result<Image> img = Image::create(o.width, o.height, 1);
        if (!img.ok()) return img.error();
        raw.push_back(std::move(img).value());
        views.push_back(raw.back().view());
        zs.push_back(slices == 1 ? z_texel : k + 0.5);
    }
    if (Status s = detail::render_noise_rows(plan, views, zs, exec); !s.ok()) return s;

    if (output.raw) return raw;  // nothing to remap, ramp or dither
    const bool ramp = !output.ramp.empty();
    std::vector<Image> result;
    for (int k = 0; k < slices; ++k) {
        Image out;
        if (ramp) {
            Result<Image> img = Image::create(o.width, o.height, 3);
            if (!img.ok()) return img.error();
            out = std::move(img).value();
        }
        // Remap/ramp/dither; without a ramp in place (one channel in, one out).
        ConstImageView src = raw[size_t(k)].cview();
        ImageView dst = ramp ? out.view() : raw[size_t(k)].view();
        exec.parallel_for(0, size_t(o.height), Executor::row_grain(size_t(o.width)),
                          [&](size_t y0, size_t y1) {
                              finish_noise_image(plan, output, src.rows(int(y0), int(y1)),
                                                 dst.rows(int(y0), int(y1)), k, int(y0));
                          });
        if (ramp) {
            raw[size_t(k)] = Image();
            result.push_back(std::move(out));
        } else {
            result.push_back(std::move(raw[size_t(k)]));
        }
    }
    return result;
}

}  // namespace texkit
