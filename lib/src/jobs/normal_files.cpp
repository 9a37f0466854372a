// File pipelines of `texgen normal` and `texgen ao` (texkit/normal/normalmap.h,
// texkit/normal/ambient_occlusion.h): read as data, validate, bake, encode, write
// atomically.
#include "texkit/jobs/normal_files.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "core/util.h"
#include "texkit/jobs/input.h"
#include "texkit/normal/ambient_occlusion.h"
#include "texkit/normal/normalmap.h"

namespace texkit {
namespace {

using Clock = std::chrono::steady_clock;

PixelType resolve_output_type(PixelType t, const std::string& path) {
    if (t != PixelType::Auto) return t;
    if (detail::ends_with_ci(path, ".exr")) return PixelType::Half;
    if (detail::ends_with_ci(path, ".tif") || detail::ends_with_ci(path, ".tiff"))
        return PixelType::UInt16;
    return PixelType::UInt8;
}

int quantize_bits_of(PixelType t) {
    return t == PixelType::UInt8 ? 8 : t == PixelType::UInt16 ? 16 : 0;
}

std::string format_double(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

// Reads `input` as data (no colour conversion, alpha left as stored) through the one
// input path (texkit/jobs/input.h), applying the NaN policy.
Result<Image> read_checked(const std::string& input, const ReadLimits& limits,
                           NanPolicy nan, const Executor& exec, ImageInfo* info,
                           size_t* repaired, std::vector<std::string>* warnings) {
    InputOptions io;
    io.colorspace = "data";
    io.nan = nan;
    io.limits = limits;
    io.premultiply = false;
    auto p = prepare_input(input, io, exec);
    if (!p) return p.status();
    *info = p->info;
    *repaired = p->nonfinite_repaired;
    if (*repaired) warnings->push_back(nonfinite_repaired_warning(*repaired, nan));
    return std::move(p->image);
}

using Attributes = std::vector<std::pair<std::string, std::string>>;

// Normal and AO outputs hold data: tagged Raw / "data" (texkit/io/texture_output.h).
OutputTags data_output_tags() {
    OutputTags t;
    t.colorspace = "data";
    return t;
}

std::string channel_used(HeightChannel requested, const ImageInfo& info) {
    if (requested != HeightChannel::Auto) return std::string(to_string(requested));
    if (!info.channel_names.empty()) return info.channel_names[0];
    return "0";
}

// Snap every value to k / (2^bits - 1) (round to nearest) so any writer stores them
// exactly.
void quantize(ImageView img, int bits, const Executor& exec) {
    if (!bits) return;
    const float m = float((1u << bits) - 1u);
    exec.parallel_for(0, size_t(img.height), Executor::row_grain(size_t(img.width)),
                      [&](size_t y0, size_t y1) {
                          for (size_t y = y0; y < y1; ++y) {
                              float* r = img.row(int(y));
                              for (size_t i = 0; i < size_t(img.width) * img.channels; ++i)
                                  r[i] = std::nearbyint(std::clamp(r[i], 0.f, 1.f) * m) / m;
                          }
                      });
}

}  // namespace

std::optional<NormalSource> parse_normal_source(std::string_view name) {
    const std::string n = detail::lower(name);
    if (n == "height") return NormalSource::Height;
    if (n == "normal") return NormalSource::Normal;
    return std::nullopt;
}

std::string_view to_string(NormalSource source) {
    return source == NormalSource::Height ? "height" : "normal";
}

namespace {

// Option checks: cheap, and before any output path is touched.
Status check_normal_map_options(const std::string& output, const NormalMapFileOptions& o) {
    if (o.normal.wrap == WrapMode::Black)
        return Error{ErrorCode::InvalidArgument,
                     "the black wrap mode is not supported for normal maps "
                     "(clamp|repeat|mirror)",
                     "wrap"};
    if (!(o.normal.height_scale > 0.0) || !std::isfinite(o.normal.height_scale))
        return Error{ErrorCode::InvalidArgument,
                     "the height scale must be a finite number > 0"};
    if (o.mip.variance != NormalVariance::None && !o.mipmap)
        return Error{
            ErrorCode::InvalidArgument,
            "a variance channel (toksvig/roughness) needs a mip-mapped output: level 0 has "
            "none",
            "mipmap"};
    if (o.mipmap && !format_supports_mipmaps(output))
        return Error{
            ErrorCode::InvalidArgument,
            output +
                ": a mip-mapped output needs a format that holds mip levels (.exr, .tif)",
            "mipmap"};
    return {};
}

// The input as decoded unit normals (3 channels): from a height channel, or a normal
// map re-decoded. The input image is freed as soon as it is no longer needed.
Result<Image> decoded_normals(const std::string& input, Image in, const ImageInfo& info,
                              const NormalMapFileOptions& o, const Executor& exec,
                              NormalMapFileReport* report) {
    if (o.source == NormalSource::Height) {
        auto h = extract_height(in.cview(), o.channel, info.alpha_channel, input, exec);
        if (!h) return h.error();
        report->height_channel = channel_used(o.channel, info);
        in = Image();  // free the input before allocating the normals
        return height_to_normals(h->cview(), o.normal, exec);
    }
    if (in.channels() < 2)
        return Error{ErrorCode::UnsupportedInput,
                     input +
                         ": re-encoding a normal map needs 2 or 3 channels, this one has " +
                         std::to_string(in.channels()),
                     "from"};
    auto n = decode_normals(in.cview(), o.input_convention, o.normal.convention, exec);
    report->height_channel = "normal map";
    return n;
}

// The attributes that say how the normals are stored (convention, encoding, channel
// layout, wrap, and for height input the kernel and scale), with a readable summary.
Attributes normal_map_attributes(const NormalMapFileOptions& o, const std::string& layout) {
    const std::string convention(to_string(o.normal.convention));
    const std::string origin =
        o.source == NormalSource::Height
            ? ", kernel " + std::string(to_string(o.normal.kernel)) + ", height scale " +
                  format_double(o.normal.height_scale) + " texels per unit"
            : ", re-encoded from a " + std::string(to_string(o.input_convention)) +
                  " normal map";
    Attributes attrs = {
        {"texkit:normal_convention", convention},
        {"texkit:normal_encoding", "0.5n+0.5"},
        {"texkit:normal_channels", layout},
        {"texkit:wrap", std::string(to_string(o.normal.wrap))},
        {"ImageDescription", "texkit normal map: tangent space, " + convention +
                                 " convention (green " +
                                 (o.normal.convention == NormalConvention::OpenGL
                                      ? "up, +y toward row 0"
                                      : "down, +y toward the last row") +
                                 "), stored 0.5n+0.5, channels " + layout + origin +
                                 ", wrap " + std::string(to_string(o.normal.wrap))},
    };
    if (o.source == NormalSource::Height) {
        attrs.push_back({"texkit:normal_kernel", std::string(to_string(o.normal.kernel))});
        attrs.push_back({"texkit:height_scale", format_double(o.normal.height_scale)});
    }
    return attrs;
}

// Decoded levels (3 channels, + a variance channel at index 3) into the stored channel
// layout: xy or xyz, then the variance channel (rounded to the output type, not
// dithered; a level without one gets `variance_fill`).
struct NormalLevelEncoder {
    NormalEncodeOptions eo;
    bool variance = false;
    bool two_channel = false;
    int channels = 3;
    const Executor& exec;

    Status encode_into(ConstImageView level, ImageView out, float variance_fill,
                       uint32_t seed) {
        eo.seed = seed;
        if (Status s = encode_normals(level, out, eo, exec); !s) return s;
        if (!variance) return {};
        const bool has_var = level.channels == 4;
        const float m = eo.quantize_bits ? float((1u << eo.quantize_bits) - 1u) : 0.f;
        for (int y = 0; y < out.height; ++y)
            for (int x = 0; x < out.width; ++x) {
                float v = has_var ? level.at(x, y, 3) : variance_fill;
                if (eo.quantize_bits) v = std::nearbyint(std::clamp(v, 0.f, 1.f) * m) / m;
                out.at(x, y, channels - 1) = v;
            }
        return {};
    }

    // A whole level; in place when the layouts match.
    Result<Image> encode_level(Image& level, float variance_fill, uint32_t seed) {
        if (!variance && !two_channel) {
            if (Status s = encode_into(level.cview(), level.view(), variance_fill, seed);
                !s)
                return s;
            return std::move(level);
        }
        auto out = Image::create(level.width(), level.height(), channels);
        if (!out) return out.error();
        if (Status s = encode_into(level.cview(), out->view(), variance_fill, seed); !s)
            return s;
        return out;
    }
};

// Level 0 streamed in strips of one tile row (no second full-size image), then the
// chain, into a temporary of the one atomic writer, checked (texkit/io/texture_output.h)
// before the rename. Returns the type stored.
Result<PixelType> write_normal_mip_chain(const std::string& output, Image& normals,
                                         std::vector<Image>& chain, float var0,
                                         const TextureWriteOptions& to, int tile,
                                         NormalLevelEncoder& enc) {
    const int W = normals.width(), H = normals.height();
    AtomicFile file(output);
    auto writer = TiledTextureWriter::create(file.temp_path(), W, H, enc.channels, to);
    if (!writer) return writer.error();
    {
        auto strip = Image::create(W, std::min(tile, H), enc.channels);
        if (!strip) return strip.error();
        for (int y0 = 0; y0 < H; y0 += tile) {
            const int y1 = std::min(H, y0 + tile);
            ImageView sv = strip->view().rows(0, y1 - y0);
            if (Status s = enc.encode_into(normals.cview().rows(y0, y1), sv, var0,
                                           0x100000u + uint32_t(y0 / tile));
                !s)
                return s;
            if (Status s = (*writer)->write_level0_rows(y0, sv); !s) return s;
        }
        normals = Image();
    }
    for (size_t l = 0; l < chain.size(); ++l) {
        auto level = enc.encode_level(chain[l], var0, uint32_t(l + 1));
        if (!level) return level.error();
        if (Status s = (*writer)->append_level(level->cview()); !s) return s;
    }
    if (Status s = (*writer)->commit(); !s) return s;
    auto written = check_written_texture(file.temp_path(), int(chain.size()) + 1, W, H);
    if (!written) return written.status();
    if (Status s = file.commit(); !s) return s;
    return written->type;
}

// The start both jobs share, once their own options are checked: the output path
// checked, the stored type resolved and the input read (read_checked) into the
// report's type, size, repaired count and warnings.
template <class Report>
Result<Image> start_height_job(const std::string& input, const std::string& output,
                               PixelType type, const ReadLimits& limits, NanPolicy nan,
                               const Executor& exec, ImageInfo* info, Report* report) {
    if (Status s = check_output_path(output, input); !s) return s;
    report->type = resolve_output_type(type, output);
    auto in = read_checked(input, limits, nan, exec, info, &report->nonfinite_repaired,
                           &report->warnings);
    if (!in) return in.error();
    report->width = in->width();
    report->height = in->height();
    return in;
}

}  // namespace

Result<NormalMapFileReport> make_normal_map_file(const std::string& input,
                                                 const std::string& output,
                                                 const NormalMapFileOptions& o,
                                                 const Executor& exec) {
    const auto t0 = Clock::now();
    NormalMapFileReport report;
    if (Status s = check_normal_map_options(output, o); !s) return s;
    ImageInfo info;
    auto in =
        start_height_job(input, output, o.type, o.limits, o.nan, exec, &info, &report);
    if (!in) return in.error();
    auto decoded = decoded_normals(input, std::move(in.value()), info, o, exec, &report);
    if (!decoded) return decoded.error();
    Image normals = std::move(decoded.value());

    std::vector<Image> chain;
    NormalMipOptions mip = o.mip;
    mip.wrap = o.normal.wrap;
    if (o.mipmap) {
        auto c = build_normal_mip_chain(normals.cview(), mip, exec);
        if (!c) return c.error();
        chain = std::move(*c);
    }
    NormalLevelEncoder enc{
        {}, o.mip.variance != NormalVariance::None, o.two_channel, 3, exec};
    enc.channels = (o.two_channel ? 2 : 3) + (enc.variance ? 1 : 0);
    report.channels = enc.channels;
    report.levels = 1 + int(chain.size());
    enc.eo.two_channel = o.two_channel;
    enc.eo.quantize_bits = quantize_bits_of(report.type);
    enc.eo.dither = o.dither && enc.eo.quantize_bits > 0;
    if (o.dither && !enc.eo.dither)
        report.warnings.push_back("dithering ignored: the output type " +
                                  std::string(to_string(report.type)) + " is not 8/16-bit");

    std::string layout = o.two_channel ? "xy" : "xyz";
    if (enc.variance) layout += "," + std::string(to_string(o.mip.variance));
    const Attributes attrs = normal_map_attributes(o, layout);
    std::vector<std::string> names = {"R", "G", "B", "A"};
    names.resize(size_t(enc.channels));

    const float var0 = enc.variance ? variance_at_level0(mip) : 0.f;
    if (!o.mipmap) {
        auto level = enc.encode_level(normals, var0, 0);
        if (!level) return level.error();
        TextureOutputOptions to;
        to.tags = data_output_tags();
        to.write.type = report.type;
        to.write.compression = o.compression;
        to.write.channel_names = names;
        to.write.alpha_channel = -1;
        to.write.attributes = attrs;
        auto w = write_texture(output, {level->cview()}, to);
        if (!w) return w.status();
        report.type = w->type;
    } else {
        TextureWriteOptions to;
        to.type = report.type;
        if (!o.compression.empty()) to.compression = o.compression;
        to.tile_width = to.tile_height = o.tile;
        to.channel_names = names;
        to.alpha_channel = -1;
        OutputTags tags = data_output_tags();
        const std::string w = std::string(to_oiio_name(o.normal.wrap));
        tags.wrapmodes = w + "," + w;
        to.attributes = output_attributes(tags);
        to.attributes.insert(to.attributes.end(), attrs.begin(), attrs.end());
        auto type = write_normal_mip_chain(output, normals, chain, var0, to, o.tile, enc);
        if (!type) return type.error();
        report.type = type.value();
    }
    report.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return report;
}

Result<AmbientOcclusionFileReport> make_ambient_occlusion_file(
    const std::string& input, const std::string& output,
    const AmbientOcclusionFileOptions& o, const Executor& exec) {
    const auto t0 = Clock::now();
    AmbientOcclusionFileReport report;
    {
        // Validate the AO options on a 1x1 field before touching any file.
        Image probe(1, 1, 1);
        auto r = ambient_occlusion(probe.cview(), o.ao, exec);
        if (!r) return r.error();
    }
    ImageInfo info;
    auto in =
        start_height_job(input, output, o.type, o.limits, o.nan, exec, &info, &report);
    if (!in) return in.error();
    auto h = extract_height(in->cview(), o.channel, info.alpha_channel, input, exec);
    if (!h) return h.error();
    report.height_channel = channel_used(o.channel, info);
    in = Image();
    auto ao = ambient_occlusion(h->cview(), o.ao, exec);
    if (!ao) return ao.error();
    double mn = 1, sum = 0;
    for (size_t i = 0; i < ao->size(); ++i) {
        mn = std::min(mn, double(ao->data()[i]));
        sum += ao->data()[i];
    }
    report.min_ao = mn;
    report.mean_ao = sum / double(ao->size());
    quantize(ao->view(), quantize_bits_of(report.type), exec);
    const int steps = o.ao.steps > 0 ? o.ao.steps : int(std::ceil(2.0 * o.ao.radius));
    TextureOutputOptions wo;
    wo.tags = data_output_tags();
    wo.write.type = report.type;
    wo.write.compression = o.compression;
    wo.write.channel_names = {"Y"};
    wo.write.attributes = Attributes{
        {"texkit:ao_directions", std::to_string(o.ao.directions)},
        {"texkit:ao_radius", format_double(o.ao.radius)},
        {"texkit:ao_steps", std::to_string(steps)},
        {"texkit:height_scale", format_double(o.ao.height_scale)},
        {"texkit:wrap", std::string(to_string(o.ao.wrap))},
        {"ImageDescription",
         "texkit ambient occlusion: horizon-based, cosine-weighted about +z, " +
             std::to_string(o.ao.directions) + " directions, radius " +
             format_double(o.ao.radius) + " texels, " + std::to_string(steps) +
             " steps, height scale " + format_double(o.ao.height_scale) + ", wrap " +
             std::string(to_string(o.ao.wrap))},
    };
    auto written = write_texture(output, {ao->cview()}, wo);
    if (!written) return written.status();
    report.type = written->type;
    report.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return report;
}

}  // namespace texkit
