// File pipelines of `texgen normal` and `texgen ao` (texkit/normal/normalmap.h,
// texkit/normal/ambient_occlusion.h): read as data, validate, bake, encode, write
// atomically.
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
                           size_t* repaired) {
    InputOptions io;
    io.colorspace = "data";
    io.nan = nan;
    io.limits = limits;
    io.premultiply = false;
    auto p = prepare_input(input, io, exec);
    if (!p) return p.status();
    *info = p->info;
    *repaired = p->nonfinite_repaired;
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

Result<NormalMapFileReport> make_normal_map_file(const std::string& input,
                                                 const std::string& output,
                                                 const NormalMapFileOptions& o,
                                                 const Executor& exec) {
    const auto t0 = Clock::now();
    NormalMapFileReport report;
    // Option checks first: cheap, and before any output path is touched.
    if (o.normal.wrap == WrapMode::Black)
        return Error{ErrorCode::InvalidArgument,
                     "--wrap black is not supported for normal maps (clamp|repeat|mirror)"};
    if (!(o.normal.height_scale > 0.0) || !std::isfinite(o.normal.height_scale))
        return Error{ErrorCode::InvalidArgument,
                     "the height scale must be a finite number > 0"};
    if (o.mip.variance != NormalVariance::None && !o.mipmap)
        return Error{
            ErrorCode::InvalidArgument,
            "a variance channel (toksvig/roughness) needs --mipmap: level 0 has none"};
    if (o.mipmap && !format_supports_mipmaps(output))
        return Error{
            ErrorCode::InvalidArgument,
            output + ": --mipmap needs a format that holds mip levels (.exr, .tif)"};
    if (Status s = check_output_path(output, input); !s) return s;
    report.type = resolve_output_type(o.type, output);

    ImageInfo info;
    auto in = read_checked(input, o.limits, o.nan, exec, &info, &report.nonfinite_repaired);
    if (!in) return in.error();
    if (report.nonfinite_repaired)
        report.warnings.push_back(
            nonfinite_repaired_warning(report.nonfinite_repaired, o.nan));
    report.width = in->width();
    report.height = in->height();

    // Decoded unit normals, 3 channels.
    Image normals;
    if (o.source == NormalSource::Height) {
        auto h = extract_height(in->cview(), o.channel, info.alpha_channel, input, exec);
        if (!h) return h.error();
        report.height_channel = channel_used(o.channel, info);
        in = Image();  // free the input before allocating the normals
        auto n = height_to_normals(h->cview(), o.normal, exec);
        if (!n) return n.error();
        normals = std::move(*n);
    } else {
        if (in->channels() < 2)
            return Error{ErrorCode::UnsupportedInput,
                         input +
                             ": --from normal needs a normal map with 2 or 3 channels, "
                             "this one has " +
                             std::to_string(in->channels())};
        auto n = decode_normals(in->cview(), o.input_convention, o.normal.convention, exec);
        if (!n) return n.error();
        report.height_channel = "normal map";
        in = Image();
        normals = std::move(*n);
    }

    std::vector<Image> chain;
    NormalMipOptions mip = o.mip;
    mip.wrap = o.normal.wrap;
    if (o.mipmap) {
        auto c = build_normal_mip_chain(normals.cview(), mip, exec);
        if (!c) return c.error();
        chain = std::move(*c);
    }
    const bool variance = o.mip.variance != NormalVariance::None;
    const int vec_channels = o.two_channel ? 2 : 3;
    const int channels = vec_channels + (variance ? 1 : 0);
    report.channels = channels;
    report.levels = 1 + int(chain.size());

    NormalEncodeOptions eo;
    eo.two_channel = o.two_channel;
    eo.quantize_bits = quantize_bits_of(report.type);
    eo.dither = o.dither && eo.quantize_bits > 0;
    if (o.dither && !eo.dither)
        report.warnings.push_back("--dither ignored: the output type " +
                                  std::string(to_string(report.type)) + " is not 8/16-bit");
    // Encodes a decoded level (3 channels, + a variance channel at index 3) into the
    // stored channel layout. In place when the layouts match.
    // Encodes decoded rows (3 channels, + a variance channel at index 3) into `out`, the
    // stored channel layout; without a variance in `level`, the variance channel gets
    // `variance_fill`. The variance channel is rounded to the output type, not dithered.
    auto encode_into = [&](ConstImageView level, ImageView out, float variance_fill,
                           uint32_t seed) -> Status {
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
    };
    // A whole level; in place when the layouts match.
    auto encode_level = [&](Image& level, float variance_fill,
                            uint32_t seed) -> Result<Image> {
        if (!variance && !o.two_channel) {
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
    };

    std::string layout = o.two_channel ? "xy" : "xyz";
    if (variance) layout += "," + std::string(to_string(o.mip.variance));
    Attributes attrs = {
        {"texkit:normal_convention", std::string(to_string(o.normal.convention))},
        {"texkit:normal_encoding", "0.5n+0.5"},
        {"texkit:normal_channels", layout},
        {"texkit:wrap", std::string(to_string(o.normal.wrap))},
        {"ImageDescription",
         "texkit normal map: tangent space, " +
             std::string(to_string(o.normal.convention)) + " convention (green " +
             (o.normal.convention == NormalConvention::OpenGL
                  ? "up, +y toward row 0"
                  : "down, +y toward the last row") +
             "), stored 0.5n+0.5, channels " + layout +
             (o.source == NormalSource::Height
                  ? ", kernel " + std::string(to_string(o.normal.kernel)) +
                        ", height scale " + format_double(o.normal.height_scale) +
                        " texels per unit"
                  : ", re-encoded from a " + std::string(to_string(o.input_convention)) +
                        " normal map") +
             ", wrap " + std::string(to_string(o.normal.wrap))},
    };
    if (o.source == NormalSource::Height) {
        attrs.push_back({"texkit:normal_kernel", std::string(to_string(o.normal.kernel))});
        attrs.push_back({"texkit:height_scale", format_double(o.normal.height_scale)});
    }
    std::vector<std::string> names = {"R", "G", "B", "A"};
    names.resize(size_t(channels));

    const float var0 = variance ? variance_at_level0(mip) : 0.f;
    if (!o.mipmap) {
        auto enc = encode_level(normals, var0, 0);
        if (!enc) return enc.error();
        TextureOutputOptions to;
        to.tags = data_output_tags();
        to.write.type = report.type;
        to.write.compression = o.compression;
        to.write.channel_names = names;
        to.write.alpha_channel = -1;
        to.write.attributes = attrs;
        auto w = write_texture(output, {enc->cview()}, to);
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
        // Level 0 is streamed in strips, so the chain goes to a temporary of the one
        // atomic writer, checked (texkit/io/texture_output.h) before the rename.
        AtomicFile file(output);
        auto writer = TiledTextureWriter::create(file.temp_path(), report.width,
                                                 report.height, channels, to);
        if (!writer) return writer.error();
        {
            // Level 0 in strips of one tile row: no second full-size image.
            auto strip =
                Image::create(report.width, std::min(o.tile, report.height), channels);
            if (!strip) return strip.error();
            for (int y0 = 0; y0 < report.height; y0 += o.tile) {
                const int y1 = std::min(report.height, y0 + o.tile);
                ImageView sv = strip->view().rows(0, y1 - y0);
                if (Status s = encode_into(normals.cview().rows(y0, y1), sv, var0,
                                           0x100000u + uint32_t(y0 / o.tile));
                    !s)
                    return s;
                if (Status s = (*writer)->write_level0_rows(y0, sv); !s) return s;
            }
            normals = Image();
        }
        for (size_t l = 0; l < chain.size(); ++l) {
            auto enc = encode_level(chain[l], var0, uint32_t(l + 1));
            if (!enc) return enc.error();
            if (Status s = (*writer)->append_level(enc->cview()); !s) return s;
        }
        if (Status s = (*writer)->commit(); !s) return s;
        auto written = check_written_texture(file.temp_path(), int(chain.size()) + 1,
                                             report.width, report.height);
        if (!written) return written.status();
        if (Status s = file.commit(); !s) return s;
        report.type = written->type;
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
    if (Status s = check_output_path(output, input); !s) return s;
    report.type = resolve_output_type(o.type, output);
    ImageInfo info;
    auto in = read_checked(input, o.limits, o.nan, exec, &info, &report.nonfinite_repaired);
    if (!in) return in.error();
    if (report.nonfinite_repaired)
        report.warnings.push_back(
            nonfinite_repaired_warning(report.nonfinite_repaired, o.nan));
    report.width = in->width();
    report.height = in->height();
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
