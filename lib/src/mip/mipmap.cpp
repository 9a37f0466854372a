// In-memory mip chains: each level is resampled from the previous one (premultiplied,
// unnormalised), then put into storage form by finish_level.
#include "texkit/mip/mipmap.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/util.h"
#include "mip/finish_level.h"
#include "texkit/core/color.h"

namespace texkit {

int mip_level_count(int width, int height) {
    int n = 1;
    int m = std::max(width, height);
    while (m > 1) {
        m >>= 1;
        ++n;
    }
    return n;
}

LevelSize mip_level_size(int width, int height, int level) {
    return {std::max(1, width >> level), std::max(1, height >> level)};
}

std::optional<NanPolicy> parse_nan_policy(std::string_view name) {
    const std::string n = detail::lower(name);
    if (n == "refuse" || n == "error") return NanPolicy::Refuse;
    if (n == "black" || n == "zero") return NanPolicy::Black;
    if (n == "neighbors" || n == "neighbours") return NanPolicy::Neighbors;
    return std::nullopt;
}

std::string_view to_string(NanPolicy p) {
    switch (p) {
    case NanPolicy::Refuse: return "refuse";
    case NanPolicy::Black: return "black";
    case NanPolicy::Neighbors: return "neighbors";
    }
    return "refuse";
}

NonFiniteStats find_nonfinite(ConstImageView image, const Executor& exec) {
    const size_t row_len = size_t(image.width) * size_t(image.channels);
    auto map = [&](size_t y0, size_t y1) {
        NonFiniteStats s;
        for (size_t y = y0; y < y1; ++y) {
            const float* r = image.row(int(y));
            for (size_t k = 0; k < row_len; ++k)
                if (!std::isfinite(r[k])) {
                    if (s.count++ == 0) {
                        s.first_x = int(k / size_t(image.channels));
                        s.first_y = int(y);
                        s.first_channel = int(k % size_t(image.channels));
                    }
                }
        }
        return s;
    };
    auto combine = [](NonFiniteStats a, const NonFiniteStats& b) {
        if (a.count == 0) {
            const size_t n = b.count;
            a = b;
            a.count = n;
            return a;
        }
        a.count += b.count;
        return a;
    };
    return exec.parallel_reduce(0, size_t(image.height), Executor::row_grain(row_len),
                                NonFiniteStats{}, map, combine);
}

void repair_nonfinite(ImageView image, NanPolicy policy, const Executor& exec) {
    if (policy == NanPolicy::Refuse) return;
    const int C = image.channels;
    if (policy == NanPolicy::Black) {
        exec.parallel_for(0, size_t(image.height), Executor::row_grain(size_t(image.width)),
                          [&](size_t y0, size_t y1) {
                              for (size_t y = y0; y < y1; ++y) {
                                  float* r = image.row(int(y));
                                  for (size_t k = 0; k < size_t(image.width) * C; ++k)
                                      if (!std::isfinite(r[k])) r[k] = 0.f;
                              }
                          });
        return;
    }
    // Neighbours: compute every replacement from the unrepaired image first, then
    // write them, so the result does not depend on the visiting order.
    struct Fix {
        int x, y, c;
        float v;
    };
    std::vector<Fix> fixes;
    for (int y = 0; y < image.height; ++y) {
        const float* r = image.row(y);
        for (int x = 0; x < image.width; ++x)
            for (int c = 0; c < C; ++c) {
                if (std::isfinite(r[size_t(x) * C + c])) continue;
                double sum = 0;
                int n = 0;
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        const int xx = x + dx, yy = y + dy;
                        if ((dx == 0 && dy == 0) || xx < 0 || yy < 0 || xx >= image.width ||
                            yy >= image.height)
                            continue;
                        const float v = image.at(xx, yy, c);
                        if (std::isfinite(v)) {
                            sum += v;
                            ++n;
                        }
                    }
                fixes.push_back({x, y, c, n ? float(sum / n) : 0.f});
            }
    }
    for (const auto& f : fixes) image.at(f.x, f.y, f.c) = f.v;
}

double alpha_coverage(ConstImageView image, int alpha_channel, float cutoff, float scale) {
    if (alpha_channel < 0 || alpha_channel >= image.channels || image.empty()) return 1.0;
    size_t above = 0;
    for (int y = 0; y < image.height; ++y) {
        const float* r = image.row(y);
        for (int x = 0; x < image.width; ++x)
            if (std::min(1.f, r[size_t(x) * image.channels + alpha_channel] * scale) >
                cutoff)
                ++above;
    }
    return double(above) / double(image.pixel_count());
}

namespace {
// The alpha scale whose coverage is closest to `target` (bisection on the scale;
// coverage is monotone in it). Cost: ~24 passes over the level's alpha.
float coverage_scale(ConstImageView level, int alpha, float cutoff, double target) {
    float lo = 0.f, hi = 1.f;
    while (alpha_coverage(level, alpha, cutoff, hi) < target && hi < 1024.f) hi *= 2;
    for (int it = 0; it < 24; ++it) {
        const float mid = 0.5f * (lo + hi);
        if (alpha_coverage(level, alpha, cutoff, mid) < target)
            lo = mid;
        else
            hi = mid;
    }
    // Coverage is a step function of the scale: take the side nearer the target.
    const double c_lo = alpha_coverage(level, alpha, cutoff, lo);
    const double c_hi = alpha_coverage(level, alpha, cutoff, hi);
    return std::fabs(c_lo - target) < std::fabs(c_hi - target) ? lo : hi;
}

int premult_channels(const MipmapOptions& o, int channels) {
    if (o.alpha_channel < 0 || o.alpha_channel >= channels || !o.premultiply) return 0;
    return color_channel_count(channels, o.alpha_channel);
}
}  // namespace

void finish_level(ConstImageView filtered, ImageView out, const MipmapOptions& o,
                  double coverage_target, const Executor& exec) {
    const int C = filtered.channels;
    const int pc = premult_channels(o, C);
    const size_t row_len = size_t(filtered.width) * size_t(C);
    exec.parallel_for(0, size_t(filtered.height), Executor::row_grain(row_len),
                      [&](size_t y0, size_t y1) {
                          for (size_t y = y0; y < y1; ++y) {
                              const float* src = filtered.row(int(y));
                              float* dst = out.row(int(y));
                              if (dst != src) std::copy(src, src + row_len, dst);
                              for (int x = 0; x < filtered.width; ++x) {
                                  float* p = dst + size_t(x) * C;
                                  if (pc > 0) {
                                      const float a = p[o.alpha_channel];
                                      const float inv = a > 0.f ? 1.f / a : 0.f;
                                      for (int c = 0; c < pc; ++c) p[c] *= inv;
                                  }
                                  if (o.normal_map && C >= 3) {
                                      const float len = std::sqrt(
                                          p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
                                      if (len > 0.f) {
                                          p[0] /= len;
                                          p[1] /= len;
                                          p[2] /= len;
                                      } else {
                                          p[0] = p[1] = 0.f;
                                          p[2] = 1.f;
                                      }
                                  }
                              }
                          }
                      });
    if (o.alpha_coverage_cutoff > 0.f && coverage_target >= 0.0 && o.alpha_channel >= 0 &&
        o.alpha_channel < C) {
        const float s =
            coverage_scale(out, o.alpha_channel, o.alpha_coverage_cutoff, coverage_target);
        for (int y = 0; y < out.height; ++y) {
            float* r = out.row(y);
            for (int x = 0; x < out.width; ++x) {
                float& a = r[size_t(x) * C + o.alpha_channel];
                a = std::min(1.f, a * s);
            }
        }
    }
}

Result<std::vector<Image>> build_mip_chain(ConstImageView level0, const MipmapOptions& o,
                                           const Executor& exec) {
    if (level0.empty()) return Error{ErrorCode::InvalidArgument, "empty image"};
    if (o.alpha_channel >= level0.channels)
        return Error{ErrorCode::InvalidArgument, "alpha channel index out of range"};
    const int C = level0.channels;
    const int pc = premult_channels(o, C);
    const double coverage =
        o.alpha_coverage_cutoff > 0.f
            ? alpha_coverage(level0, o.alpha_channel, o.alpha_coverage_cutoff)
            : -1.0;
    // Premultiplied copy of level 0 when needed; otherwise filter straight from it.
    Image prem;
    ConstImageView prev = level0;
    if (pc > 0) {
        prem = Image::copy_of(level0);
        ImageView v = prem.view();
        for (int y = 0; y < v.height; ++y) {
            float* r = v.row(y);
            for (int x = 0; x < v.width; ++x) {
                float* p = r + size_t(x) * C;
                for (int c = 0; c < pc; ++c) p[c] *= p[o.alpha_channel];
            }
        }
        prev = prem.cview();
    }
    int levels = mip_level_count(level0.width, level0.height);
    if (o.max_levels > 0) levels = std::min(levels, o.max_levels);
    std::vector<Image> out;
    out.reserve(size_t(std::max(0, levels - 1)));
    Image filtered_prev;
    for (int l = 1; l < levels; ++l) {
        const LevelSize sz = mip_level_size(level0.width, level0.height, l);
        Image filtered = Image::uninitialized(sz.width, sz.height, C);
        resample(prev, filtered.view(), o.filter, o.wrap_s, o.wrap_t, exec);
        if (pc == 0 && !o.normal_map && coverage < 0) {
            // Storage form equals the filtered level: keep one copy.
            out.push_back(std::move(filtered));
            prev = out.back().cview();
            continue;
        }
        Image finished = Image::uninitialized(sz.width, sz.height, C);
        finish_level(filtered.cview(), finished.view(), o, coverage, exec);
        out.push_back(std::move(finished));
        filtered_prev = std::move(filtered);
        prev = filtered_prev.cview();
    }
    return out;
}

}  // namespace texkit
