// The one output path of texkit/io/texture_output.h: tags, the atomic writer, the
// header check before the rename, the stored type.
#include "texkit/io/texture_output.h"

#include <charconv>
#include <exception>

#include "core/util.h"
#include "io/exr_core.h"
#include "io/tiff_api.h"
#include "texkit/mip/mipmap.h"
#include "texkit/version.h"

namespace texkit {

std::string oiio_colorspace_name(const std::string& cs) {
    if (cs == "srgb") return "sRGB";
    if (cs == "linear") return "Linear";
    if (cs == "data") return "Raw";
    if (cs.rfind("gamma", 0) == 0) return "Gamma" + cs.substr(5);
    return cs;
}

std::vector<std::pair<std::string, std::string>> output_attributes(const OutputTags& t) {
    std::vector<std::pair<std::string, std::string>> a;
    if (!t.wrapmodes.empty()) a.emplace_back("wrapmodes", t.wrapmodes);
    a.emplace_back("oiio:ColorSpace", oiio_colorspace_name(t.colorspace));
    a.emplace_back("Software", std::string("texkit ") + TEXKIT_VERSION_STRING);
    if (!t.filter.empty()) a.emplace_back("texkit:filter", t.filter);
    if (!t.hash.empty()) a.emplace_back("texkit:hash", t.hash);
    a.emplace_back("texkit:colorspace", t.colorspace);
    if (t.normal_map) a.emplace_back("texkit:normalmap", "1");
    return a;
}

size_t count_clipped(ConstImageView v, const Executor& exec) {
    const size_t n = size_t(v.width) * size_t(v.channels);
    return exec.parallel_reduce(
        size_t(0), size_t(v.height), Executor::row_grain(size_t(v.width)), size_t(0),
        [&](size_t y0, size_t y1) {
            size_t c = 0;
            for (size_t y = y0; y < y1; ++y) {
                const float* r = v.row(int(y));
                for (size_t i = 0; i < n; ++i) c += !(r[i] >= 0.f && r[i] <= 1.f);
            }
            return c;
        },
        [](size_t a, size_t b) { return a + b; });
}

std::string clipped_warning(size_t count, PixelType stored) {
    return std::to_string(count) +
           " values of level 0 are outside [0, 1] and were clipped to fit " +
           std::string(to_string(stored)) +
           " (write .exr, or a half or float output type, to keep them)";
}

namespace {

// The header of an OpenEXR file through OpenEXR's Core API (part 0): what OIIO would
// report, without loading the OpenImageIO module for a format libtexkit writes natively.
Result<WrittenTexture> exr_header(const std::string& path) {
    detail::ExrCoreReader in;
    if (!in.open(path))
        return Error{ErrorCode::InputUnreadable,
                     path + ": " + detail::first_line(in.error())};
    int width = 0, height = 0;
    in.level_size(0, 0, &width, &height);
    WrittenTexture w{path, PixelType::Float, 1, width, height, 0};
    for (const std::string& n : in.channel_names())
        if (w.channels++ == 0 && in.channel_type(n) == EXR_PIXEL_HALF)
            w.type = PixelType::Half;
    exr_tile_level_mode_t mode{};
    exr_tile_round_mode_t round{};
    if (in.tile_mode(&mode, &round) && mode != EXR_TILE_ONE_LEVEL) w.levels = in.levels_x();
    return w;
}

// The same for a TIFF through libtiff: first directory's size and samples; every
// directory is a level (texkit's TIFF writers store nothing else).
Result<WrittenTexture> tiff_header(const std::string& path) {
    std::string why;
    const detail::TiffApi* api = detail::tiff_api(&why);
    if (!api) return Error{ErrorCode::InputUnreadable, path + ": " + why};
    TIFF* tif = api->Open(path.c_str(), "r");
    if (!tif) return Error{ErrorCode::InputUnreadable, path + ": libtiff cannot open it"};
    uint32_t w = 0, h = 0;
    uint16_t spp = 1, bps = 8, fmt = SAMPLEFORMAT_UINT;
    api->GetField(tif, TIFFTAG_IMAGEWIDTH, &w);
    api->GetField(tif, TIFFTAG_IMAGELENGTH, &h);
    api->GetFieldDefaulted(tif, TIFFTAG_SAMPLESPERPIXEL, &spp);
    api->GetFieldDefaulted(tif, TIFFTAG_BITSPERSAMPLE, &bps);
    api->GetFieldDefaulted(tif, TIFFTAG_SAMPLEFORMAT, &fmt);
    WrittenTexture out{path,   PixelType::Float, int(api->NumberOfDirectories(tif)),
                       int(w), int(h),           int(spp)};
    api->Close(tif);
    if (bps == 8) out.type = PixelType::UInt8;
    if (bps == 16)
        out.type = fmt == SAMPLEFORMAT_IEEEFP ? PixelType::Half : PixelType::UInt16;
    return out;
}

// The written file's header: natively for OpenEXR and TIFF, else through ImageReader.
Result<WrittenTexture> written_header(const std::string& path) {
    if (detail::ends_with_ci(path, ".exr")) return exr_header(path);
    if (detail::ends_with_ci(path, ".tif") || detail::ends_with_ci(path, ".tiff"))
        return tiff_header(path);
    auto r = ImageReader::open(path);
    if (!r) return r.error();
    const ImageInfo& i = r.value()->info();
    return WrittenTexture{path, i.type, i.miplevels, i.width, i.height, i.channels};
}

}  // namespace

Result<WrittenTexture> check_written_texture(const std::string& path, int levels, int width,
                                             int height) {
    auto header = written_header(path);
    if (!header)
        return Error{
            ErrorCode::InputUnreadable,
            path + ": the file just written does not reopen: " + header.error().message};
    const WrittenTexture& w = header.value();
    if (levels > 0 && w.levels != levels)
        return Error{ErrorCode::Internal,
                     path + ": the file declares " + std::to_string(w.levels) +
                         " mip levels but " + std::to_string(levels) + " were written"};
    if (w.width != width || w.height != height)
        return Error{ErrorCode::Internal,
                     path + ": the file declares " + std::to_string(w.width) + "x" +
                         std::to_string(w.height) + " but " + std::to_string(width) + "x" +
                         std::to_string(height) + " was written"};
    return w;
}

namespace {

// A writer's message names the temporary; the user knows the final name.
Error name_final(const Status& s, const std::string& temp, const std::string& path) {
    std::string msg = s.message();
    for (size_t at = msg.find(temp); at != std::string::npos; at = msg.find(temp))
        msg.replace(at, temp.size(), path);
    return Error{s.code(), msg};
}

Status check_floor_rule(const std::string& path,
                        const std::vector<ConstImageView>& levels) {
    for (size_t l = 0; l < levels.size(); ++l) {
        const LevelSize sz = mip_level_size(levels[0].width, levels[0].height, int(l));
        if (levels[l].empty() || levels[l].width != sz.width ||
            levels[l].height != sz.height || levels[l].channels != levels[0].channels)
            return {ErrorCode::InvalidArgument,
                    path + ": level " + std::to_string(l) +
                        " is not the floor-rule size of level 0 (" +
                        std::to_string(sz.width) + "x" + std::to_string(sz.height) + ")"};
    }
    return {};
}

// maketx's float list: every channel, comma-separated, shortest round-trip text.
std::string float_list(const std::vector<double>& v) {
    std::string s;
    for (double d : v) {
        char buf[32];
        const auto r = std::to_chars(buf, buf + sizeof buf, float(d));
        if (!s.empty()) s += ',';
        s.append(buf, r.ptr);
    }
    return s;
}

// TIFF keeps no string attribute of its own: there, as maketx does, the statistics go
// into the ImageDescription as "oiio:AverageColor=..." lines, which OIIO's TIFF reader
// turns back into the attributes.
void add_color_stats(const std::string& path, ConstImageView level0,
                     std::vector<std::pair<std::string, std::string>>& attrs) {
    PixelStats ps(level0.channels);
    ps.add(level0, Executor(1));
    auto stats = color_stat_attributes(ps);
    const bool tiff = detail::ends_with_ci(path, ".tif") ||
                      detail::ends_with_ci(path, ".tiff") ||
                      detail::ends_with_ci(path, ".tx");
    if (!tiff) {
        attrs.insert(attrs.end(), stats.begin(), stats.end());
        return;
    }
    std::string lines;
    for (const auto& [k, v] : stats) {
        if (!lines.empty()) lines += '\n';
        lines.append(k).append("=").append(v);
    }
    for (auto& [k, v] : attrs)
        if (k == "ImageDescription") {
            if (!v.empty()) v += '\n';
            v += lines;
            return;
        }
    attrs.emplace_back("ImageDescription", lines);
}

// Several levels: one tiled mip-mapped file through TiledTextureWriter.
Status write_chain(const std::string& temp, const std::vector<ConstImageView>& levels,
                   const TextureOutputOptions& o,
                   const std::vector<std::pair<std::string, std::string>>& attrs) {
    TextureWriteOptions to;
    // Auto: half in OpenEXR (no 8/16-bit integers there), 8-bit elsewhere.
    to.type = o.write.type != PixelType::Auto      ? o.write.type
              : detail::ends_with_ci(temp, ".exr") ? PixelType::Half
                                                   : PixelType::UInt8;
    if (!o.write.compression.empty()) to.compression = o.write.compression;
    to.tile_width = to.tile_height = o.tile > 0 ? o.tile : 64;
    to.channel_names = o.write.channel_names;
    to.alpha_channel = o.write.alpha_channel;
    to.alpha_premultiplied = o.write.alpha_premultiplied;
    to.attributes = attrs;
    to.threads = o.threads;
    const ConstImageView& l0 = levels[0];
    auto w = TiledTextureWriter::create(temp, l0.width, l0.height, l0.channels, to);
    if (!w) return w.status();
    if (Status s = w.value()->write_level0_rows(0, l0); !s) return s;
    for (size_t l = 1; l < levels.size(); ++l)
        if (Status s = w.value()->append_level(levels[l]); !s) return s;
    return w.value()->commit();
}

}  // namespace

std::vector<std::pair<std::string, std::string>> color_stat_attributes(
    const PixelStats& stats) {
    std::vector<std::pair<std::string, std::string>> a;
    if (!stats.count()) return a;
    if (stats.constant())
        a.emplace_back("oiio:ConstantColor",
                       float_list({stats.first().begin(), stats.first().end()}));
    a.emplace_back("oiio:AverageColor", float_list(stats.mean()));
    return a;
}

Result<WrittenTexture> write_texture(const std::string& path,
                                     const std::vector<ConstImageView>& levels,
                                     const TextureOutputOptions& o) {
    if (levels.empty() || levels[0].empty())
        return Error{ErrorCode::InvalidArgument, path + ": nothing to write (empty image)"};
    if (o.tags.colorspace.empty())
        return Error{ErrorCode::InvalidArgument,
                     path + ": an output needs the colour space of its values"};
    if (Status s = check_output_path(path); !s) return s.error();
    if (levels.size() > 1) {
        if (!format_supports_mipmaps(path))
            return Error{ErrorCode::InvalidArgument,
                         path + ": this format cannot hold a mip chain (use .exr or .tif)"};
        if (Status s = check_floor_rule(path, levels); !s) return s.error();
    }
    auto attrs = output_attributes(o.tags);
    attrs.insert(attrs.end(), o.write.attributes.begin(), o.write.attributes.end());
    add_color_stats(path, levels[0], attrs);
    // The writer fills a temporary of the one atomic writer; it is checked, then renamed.
    AtomicFile file(path);
    const std::string& temp = file.temp_path();
    Status s;
    if (levels.size() == 1) {
        WriteOptions wo = o.write;
        wo.attributes = attrs;
        wo.tile = o.tile;
        s = write_image(temp, levels[0], wo);
    } else {
        s = write_chain(temp, levels, o, attrs);
    }
    if (!s) return name_final(s, temp, path);
    auto w =
        check_written_texture(temp, int(levels.size()), levels[0].width, levels[0].height);
    if (!w) return name_final(w.status(), temp, path);
    if (Status c = file.commit(); !c) return c.error();
    w->path = path;
    return w;
}

}  // namespace texkit
