// The one input path and output tag set of the file jobs (texkit/jobs/input.h).
#include "texkit/jobs/input.h"

#include <xxhash.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include "core/util.h"
#include "texkit/core/color.h"

namespace texkit {

Result<InputDecision> decide_input(const ImageInfo& info, const InputOptions& o) {
    if (o.alpha_channel >= info.channels)
        return Error{ErrorCode::InvalidArgument,
                     info.path + ": alpha channel " + std::to_string(o.alpha_channel) +
                         " does not exist (" + std::to_string(info.channels) +
                         " channels)"};
    if (o.normal_map && info.channels < 3)
        return Error{ErrorCode::UnsupportedInput,
                     info.path + ": a normal map needs 3 or more channels, the file has " +
                         std::to_string(info.channels),
                     "normal_map"};
    InputDecision d;
    d.alpha_channel = o.alpha_channel == -2 ? info.alpha_channel : o.alpha_channel;
    d.premultiplied = d.alpha_channel >= 0 && info.alpha_premultiplied;
    d.colorspace = o.normal_map           ? "data"
                   : o.colorspace.empty() ? default_colorspace(info)
                                          : canonical_colorspace(o.colorspace);
    return d;
}

Error nonfinite_error(const std::string& path, const NonFiniteStats& s, int level) {
    return Error{ErrorCode::NonFiniteData,
                 path + ": " + std::to_string(s.count) + " non-finite values (NaN/Inf)" +
                     (level >= 0 ? " in level " + std::to_string(level) : "") +
                     ", the first at x=" + std::to_string(s.first_x) +
                     " y=" + std::to_string(s.first_y) + " channel " +
                     std::to_string(s.first_channel) +
                     "; a NaN policy of black or neighbors repairs them",
                 "nan"};
}

std::string nonfinite_repaired_warning(size_t count, NanPolicy policy) {
    return "repaired " + std::to_string(count) + " non-finite values (" +
           std::string(to_string(policy)) + ")";
}

Result<size_t> apply_nan_policy(ImageView image, NanPolicy policy, const std::string& path,
                                const Executor& exec, int level) {
    const NonFiniteStats s = find_nonfinite(image, exec);
    if (!s.count) return size_t(0);
    if (policy == NanPolicy::Refuse) return nonfinite_error(path, s, level);
    repair_nonfinite(image, policy, exec);
    return s.count;
}

Result<std::string> hash_file(const std::string& path, std::string_view key) {
    std::ifstream f(path, std::ios::binary);
    if (!f) return Error{ErrorCode::InputUnreadable, path + ": cannot open for hashing"};
    XXH3_state_t* st = XXH3_createState();
    XXH3_64bits_reset(st);
    // Up to 1 MiB at a time, uninitialised: zeroing a 1 MiB buffer (page faults) cost a
    // small job more than hashing its input.
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    const size_t n = ec ? size_t(1) << 20 : std::clamp<size_t>(size_t(size), 1, 1 << 20);
    std::unique_ptr<char[]> buf(new char[n]);
    while (f) {
        f.read(buf.get(), std::streamsize(n));
        const auto got = f.gcount();
        if (got > 0) XXH3_64bits_update(st, buf.get(), size_t(got));
    }
    XXH3_64bits_update(st, key.data(), key.size());
    const uint64_t h = XXH3_64bits_digest(st);
    XXH3_freeState(st);
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", (unsigned long long)h);
    return std::string(hex);
}

namespace {
// 0.5 n + 0.5 -> n in channels 0..2.
void decode_normals(ImageView v, const Executor& exec) {
    exec.parallel_for(0, size_t(v.height), Executor::row_grain(size_t(v.width)),
                      [&](size_t y0, size_t y1) {
                          for (size_t y = y0; y < y1; ++y) {
                              float* r = v.row(int(y));
                              for (int x = 0; x < v.width; ++x)
                                  for (int c = 0; c < 3; ++c) {
                                      float& e = r[size_t(x) * size_t(v.channels) + c];
                                      e = e * 2 - 1;
                                  }
                          }
                      });
}

// Straight -> premultiplied: every channel but alpha times alpha.
void premultiply_all(ImageView v, int alpha, const Executor& exec) {
    exec.parallel_for(0, size_t(v.height), Executor::row_grain(size_t(v.width)),
                      [&](size_t y0, size_t y1) {
                          for (size_t y = y0; y < y1; ++y)
                              for (int x = 0; x < v.width; ++x) {
                                  float* px = v.pixel(x, int(y));
                                  for (int c = 0; c < v.channels; ++c)
                                      if (c != alpha) px[c] *= px[alpha];
                              }
                      });
}
}  // namespace

Result<PreparedInput> prepare_input(const std::string& path, const InputOptions& o,
                                    const Executor& exec) {
    PreparedInput p;
    auto img = read_image(path, &p.info, o.limits);
    if (!img) return img.status();
    p.image = std::move(img.value());
    auto d = decide_input(p.info, o);
    if (!d) return d.status();
    p.decision = d.value();
    auto nan = apply_nan_policy(p.image.view(), o.nan, path, exec);
    if (!nan) return nan.status();
    p.nonfinite_repaired = nan.value();
    const int alpha = p.decision.alpha_channel;
    if (!is_data_colorspace(p.decision.colorspace)) {
        auto conv = ColorConverter::create(p.decision.colorspace, "linear");
        if (!conv) return conv.status();
        if (!conv->is_identity())
            conv->apply(p.image.view(), color_channel_count(p.image.channels(), alpha),
                        exec);
    }
    if (o.normal_map) decode_normals(p.image.view(), exec);
    if (o.premultiply && alpha >= 0 && !p.decision.premultiplied)
        premultiply_all(p.image.view(), alpha, exec);
    return p;
}

bool is_linear_format(const std::string& path) {
    return detail::ends_with_ci(path, ".exr") || detail::ends_with_ci(path, ".sxr") ||
           detail::ends_with_ci(path, ".mxr") || detail::ends_with_ci(path, ".hdr") ||
           detail::ends_with_ci(path, ".rgbe");
}

}  // namespace texkit
