// Rip-map and summed-area-table files through the OpenEXR API (texkit/jobs/texture_files.h,
// docs/sat-format.md, docs/sampling.md).
#include "texkit/jobs/texture_files.h"

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfCompression.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfTestFile.h>
#include <OpenEXR/ImfTiledInputFile.h>
#include <OpenEXR/ImfTiledOutputFile.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <new>
#include <sstream>
#include <thread>

#include "core/util.h"
#include "io/exr_core.h"
#include "io/exr_util.h"
#include "texkit/core/color.h"
#include "texkit/io/texture_output.h"

namespace texkit {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> default_names(int channels) {
    switch (channels) {
    case 1: return {"Y"};
    case 2: return {"Y", "A"};
    case 3: return {"R", "G", "B"};
    case 4: return {"R", "G", "B", "A"};
    default: break;
    }
    std::vector<std::string> v;
    for (int c = 0; c < channels; ++c) v.push_back("channel" + std::to_string(c));
    return v;
}

std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (size_t i = 0; i < v.size(); ++i) {
        if (i) s += ',';
        s += v[i];
    }
    return s;
}

std::vector<std::string> split(const std::string& s, char sep) {
    std::vector<std::string> v;
    std::string cur;
    for (char ch : s) {
        if (ch == sep) {
            v.push_back(cur);
            cur.clear();
        } else {
            cur += ch;
        }
    }
    v.push_back(cur);
    return v;
}

// The channel order to read: the file's texkit:channels attribute (or null), else the
// usual R, G, B, A / Y, A order, else the file's (alphabetical) order `names`.
std::vector<std::string> channel_order(const std::vector<std::string>& names,
                                       const char* texkit_channels) {
    if (const char* a = texkit_channels) {
        std::vector<std::string> want = split(a, ',');
        bool all = want.size() == names.size();
        for (const auto& w : want)
            all = all && std::find(names.begin(), names.end(), w) != names.end();
        if (all) return want;
    }
    static const char* kOrder[] = {"R", "G", "B", "Y", "A"};
    std::vector<std::string> out;
    for (const char* o : kOrder)
        if (std::find(names.begin(), names.end(), o) != names.end()) out.push_back(o);
    for (const auto& n : names)
        if (std::find(out.begin(), out.end(), n) == out.end()) out.push_back(n);
    return out;
}

std::vector<std::string> channel_order(const detail::ExrCoreReader& in) {
    return channel_order(in.channel_names(), in.string_attr("texkit:channels"));
}

std::vector<std::string> channel_order(const Imf::Header& h) {
    std::vector<std::string> names;
    for (auto it = h.channels().begin(); it != h.channels().end(); ++it)
        names.push_back(it.name());
    const auto* a = h.findTypedAttribute<Imf::StringAttribute>("texkit:channels");
    return channel_order(names, a ? a->value().c_str() : nullptr);
}

using detail::first_line;

}  // namespace

// ------------------------------------------------------------------------ rip-maps

namespace {

// Level (i, j)'s slices: the rip-map's own level, converted to half into *hbuf when
// the file stores half (OpenEXR writes only slices of the channel's own type).
Imf::FrameBuffer ripmap_level_slices(const Ripmap& rip, int i, int j,
                                     const Imath::Box2i& dw,
                                     const std::vector<std::string>& names, bool is_half,
                                     std::vector<Imath::half>* hbuf) {
    const ConstImageView l = rip.level(i, j);
    const size_t C = size_t(rip.channels());
    const char* base = reinterpret_cast<const char*>(l.data);
    size_t es = sizeof(float), ys = sizeof(float) * l.row_stride;
    if (is_half) {
        hbuf->resize(l.pixel_count() * C);
        for (int y = 0; y < l.height; ++y) {
            const float* r = l.row(y);
            Imath::half* d = hbuf->data() + size_t(y) * size_t(l.width) * C;
            for (size_t k = 0; k < size_t(l.width) * C; ++k) d[k] = r[k];
        }
        base = reinterpret_cast<const char*>(hbuf->data());
        es = sizeof(Imath::half);
        ys = es * C * size_t(l.width);
    }
    Imf::FrameBuffer fb;
    for (size_t c = 0; c < C; ++c)
        fb.insert(names[c], Imf::Slice::Make(is_half ? Imf::HALF : Imf::FLOAT,
                                             base + es * c, dw, es * C, ys));
    return fb;
}

// Every level the file declares: the rip-map's own (converted level by level: one
// level's worth of memory at a time), zeros for those outside its band. Throws what
// OpenEXR throws.
void write_ripmap_levels(Imf::TiledOutputFile& out, const Ripmap& rip,
                         const std::vector<std::string>& names, bool is_half) {
    const size_t C = size_t(rip.channels());
    const std::vector<float> zero_f(is_half ? 0 : size_t(rip.width()) * C, 0.f);
    const std::vector<Imath::half> zero_h(is_half ? size_t(rip.width()) * C : 0,
                                          Imath::half(0.f));
    const Imf::PixelType type = is_half ? Imf::HALF : Imf::FLOAT;
    std::vector<Imath::half> hbuf;
    for (int j = 0; j < out.numYLevels(); ++j)
        for (int i = 0; i < out.numXLevels(); ++i) {
            Imf::FrameBuffer fb;
            if (rip.has_level(i, j)) {
                fb = ripmap_level_slices(rip, i, j, out.dataWindowForLevel(i, j), names,
                                         is_half, &hbuf);
            } else {
                // Not in the band: every row reads the same zero row (y stride 0;
                // OpenEXR needs a non-zero x stride).
                const size_t es = is_half ? sizeof(Imath::half) : sizeof(float);
                const char* z = is_half ? reinterpret_cast<const char*>(zero_h.data())
                                        : reinterpret_cast<const char*>(zero_f.data());
                for (size_t c = 0; c < C; ++c)
                    fb.insert(names[c],
                              Imf::Slice(type, const_cast<char*>(z) + es * c, es * C, 0));
            }
            out.setFrameBuffer(fb);
            out.writeTiles(0, out.numXTiles(i) - 1, 0, out.numYTiles(j) - 1, i, j);
        }
}

}  // namespace

Status write_ripmap_exr(const std::string& path, const Ripmap& rip,
                        const RipmapWriteOptions& opt) {
    if (rip.empty()) return {ErrorCode::InvalidArgument, path + ": empty rip-map"};
    const auto comp = detail::exr_compression(opt.compression);
    if (!comp)
        return {ErrorCode::InvalidArgument,
                "unknown OpenEXR compression '" + opt.compression + "'"};
    Imf::PixelType type;
    if (opt.type == PixelType::Half || opt.type == PixelType::Auto)
        type = Imf::HALF;
    else if (opt.type == PixelType::Float)
        type = Imf::FLOAT;
    else
        return Error{ErrorCode::InvalidArgument,
                     "rip-maps are OpenEXR files: the output type must be half or float",
                     "type"};
    if (opt.tile < 1 || opt.tile > 4096)
        return {ErrorCode::InvalidArgument, "tile size must be 1..4096"};
    const int C = rip.channels();
    const std::vector<std::string> names =
        opt.channel_names.empty() ? default_names(C) : opt.channel_names;
    if (int(names.size()) != C)
        return {ErrorCode::InvalidArgument, "channel name count does not match channels"};
    if (Status s = check_output_path(path); !s) return s;

    AtomicFile file(path);
    try {
        Imf::Header h(rip.width(), rip.height());
        h.compression() = Imf::Compression(*comp);  // the Core enum has the same values
        h.setTileDescription(
            Imf::TileDescription(opt.tile, opt.tile, Imf::RIPMAP_LEVELS, Imf::ROUND_DOWN));
        for (const auto& n : names) h.channels().insert(n, Imf::Channel(type));
        h.insert("texkit:channels", Imf::StringAttribute(join(names)));
        h.insert("texkit:kind", Imf::StringAttribute("ripmap"));
        if (rip.max_delta() < (1 << 29))
            h.insert("texkit:ripmapMaxDelta", Imf::IntAttribute(rip.max_delta()));
        for (const auto& [k, v] : opt.attributes) h.insert(k, Imf::StringAttribute(v));
        Imf::TiledOutputFile out(file.temp_path().c_str(), h,
                                 detail::exr_threads(opt.threads));
        write_ripmap_levels(out, rip, names, type == Imf::HALF);
    } catch (const std::bad_alloc&) {
        return {ErrorCode::ResourceLimit, path + ": out of memory while writing"};
    } catch (const std::exception& e) {
        return {ErrorCode::OutputError, path + ": cannot write: " + first_line(e.what())};
    }
    // The one output path's header check (texkit/io/texture_output.h) before the rename;
    // OIIO maps rip levels its own way, so level 0's size is what is compared.
    if (auto w = check_written_texture(file.temp_path(), 0, rip.width(), rip.height()); !w)
        return {w.error().code, path + ": " + w.error().message};
    return file.commit();
}

Result<Ripmap> read_ripmap_exr(const std::string& path, const ReadLimits& limits) {
    if (Status s = check_input_path(path); !s) return s;
    if (Status s = detail::check_declared_size(path, limits); !s) return s;
    try {
        bool tiled = false;
        if (!Imf::isOpenExrFile(path.c_str(), tiled))
            return Error{ErrorCode::UnsupportedInput, path + ": not an OpenEXR rip-map"};
        if (!tiled)
            return Error{ErrorCode::UnsupportedInput,
                         path + ": not a rip-map (a scanline OpenEXR file)"};
        Imf::TiledInputFile in(path.c_str());
        const Imf::TileDescription td = in.header().tileDescription();
        if (td.mode != Imf::RIPMAP_LEVELS)
            return Error{
                ErrorCode::UnsupportedInput,
                path + ": not a rip-map (OpenEXR level mode is not RIPMAP_LEVELS)"};
        if (td.roundingMode != Imf::ROUND_DOWN)
            return Error{ErrorCode::UnsupportedInput,
                         path + ": rip-map levels round up; texkit needs ROUND_DOWN"};
        const Imath::Box2i dw = in.header().dataWindow();
        const int W = dw.max.x - dw.min.x + 1, H = dw.max.y - dw.min.y + 1;
        const std::vector<std::string> names = channel_order(in.header());
        const int C = int(names.size());
        if (C < 1 || C > limits.max_channels)
            return Error{ErrorCode::ResourceLimit,
                         path + ": " + std::to_string(C) + " channels is over the limit"};
        if (uint64_t(W) * uint64_t(H) > limits.max_pixels)
            return Error{ErrorCode::ResourceLimit, path + ": " + std::to_string(W) + "x" +
                                                       std::to_string(H) +
                                                       " is over the pixel limit"};
        int delta = 1 << 30;
        if (const auto* a =
                in.header().findTypedAttribute<Imf::IntAttribute>("texkit:ripmapMaxDelta"))
            delta = std::max(0, a->value());
        const int nx = in.numXLevels(), ny = in.numYLevels();
        std::vector<Image> levels(size_t(nx) * size_t(ny));
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                if (!ripmap_level_kept(i, j, nx, ny, delta)) continue;
                const Imath::Box2i ldw = in.dataWindowForLevel(i, j);
                auto img =
                    Image::create(ldw.max.x - ldw.min.x + 1, ldw.max.y - ldw.min.y + 1, C);
                if (!img) return img.status();
                Imf::FrameBuffer fb;
                for (int c = 0; c < C; ++c)
                    fb.insert(names[size_t(c)],
                              Imf::Slice::Make(Imf::FLOAT, img->data() + c, ldw,
                                               sizeof(float) * size_t(C),
                                               sizeof(float) * size_t(C) * img->width()));
                in.setFrameBuffer(fb);
                in.readTiles(0, in.numXTiles(i) - 1, 0, in.numYTiles(j) - 1, i, j);
                levels[size_t(i) + size_t(j) * size_t(nx)] = std::move(img.value());
            }
        auto r = Ripmap::from_levels(W, H, C, delta, std::move(levels));
        if (!r) return Error{ErrorCode::InputUnreadable, path + ": " + r.error().message};
        return r;
    } catch (const std::bad_alloc&) {
        return Error{ErrorCode::ResourceLimit, path + ": out of memory while reading"};
    } catch (const std::exception& e) {
        return Error{ErrorCode::InputUnreadable,
                     path + ": cannot read rip-map: " + first_line(e.what())};
    }
}

// ------------------------------------------------------------- summed-area tables

namespace {
std::string doubles_to_string(const std::vector<double>& v) {
    std::string s;
    char buf[64];
    for (size_t i = 0; i < v.size(); ++i) {
        std::snprintf(buf, sizeof buf, "%.17g", v[i]);
        if (i) s += ',';
        s += buf;
    }
    return s;
}
bool parse_doubles(const std::string& s, size_t n, std::vector<double>& out) {
    out.clear();
    for (const auto& p : split(s, ',')) {
        char* end = nullptr;
        const double d = std::strtod(p.c_str(), &end);
        if (p.empty() || *end != 0 || !std::isfinite(d)) return false;
        out.push_back(d);
    }
    return out.size() == n;
}
}  // namespace

namespace {

// The table's header: scanline, UINT channels, the texkit:sat* attributes read back by
// read_sat_exr, the caller's string attributes.
Status open_sat_file(detail::ExrCoreWriter& w, const std::string& temp,
                     const std::string& path, const SummedAreaTable& sat,
                     exr_compression_t comp, const SatWriteOptions& opt,
                     const std::vector<std::string>& names) {
    detail::ExrCoreWriter::Layout L;
    L.width = sat.width();
    L.height = sat.height();
    L.compression = comp;
    L.type = EXR_PIXEL_UINT;
    if (Status s = w.open(temp, path, L, names); !s) return s;
    Status s = w.set_string("texkit:kind", "sat");
    if (s) s = w.set_int("texkit:satVersion", 1);
    if (s) s = w.set_int("texkit:satBlock", SummedAreaTable::kBlock);
    if (s) s = w.set_int("texkit:satQuantBits", 24);
    if (s) s = w.set_string("texkit:channels", join(names));
    if (s) s = w.set_string("texkit:satOffsets", doubles_to_string(sat.offsets()));
    if (s) s = w.set_string("texkit:satScales", doubles_to_string(sat.scales()));
    for (const auto& [k, v] : opt.attributes)
        if (s) s = w.set_string(k.c_str(), v);
    return s ? w.write_header() : s;
}

}  // namespace

Status write_sat_exr(const std::string& path, const SummedAreaTable& sat,
                     const SatWriteOptions& opt) {
    if (sat.empty())
        return {ErrorCode::InvalidArgument, path + ": empty summed-area table"};
    const auto comp = detail::exr_compression(opt.compression);
    if (!comp || *comp == EXR_COMPRESSION_PXR24 || *comp == EXR_COMPRESSION_B44 ||
        *comp == EXR_COMPRESSION_B44A || *comp == EXR_COMPRESSION_DWAA ||
        *comp == EXR_COMPRESSION_DWAB)
        return {ErrorCode::InvalidArgument,
                "summed-area tables need lossless compression (none, rle, zips, zip, piz), "
                "not '" +
                    opt.compression + "'"};
    const int C = sat.channels();
    const std::vector<std::string> names =
        opt.channel_names.empty() ? default_names(C) : opt.channel_names;
    if (int(names.size()) != C)
        return {ErrorCode::InvalidArgument, "channel name count does not match channels"};
    if (Status s = check_output_path(path); !s) return s;
    AtomicFile file(path);
    {
        detail::ExrCoreWriter w;
        const Executor exec(opt.threads);
        Status s = open_sat_file(w, file.temp_path(), path, sat, *comp, opt, names);
        if (s)
            s = detail::write_uint_image(w, sat.local(), sat.width(), sat.height(), exec);
        if (s) s = w.finish();
        if (!s) return s;
    }
    // The one output path's header check (texkit/io/texture_output.h) before the rename;
    // one level of the table's size.
    if (auto w = check_written_texture(file.temp_path(), 1, sat.width(), sat.height()); !w)
        return {w.error().code, path + ": " + w.error().message};
    return file.commit();
}

namespace {

// The header checks of an open summed-area table file: "" or why it is refused
// (*code set).
std::string check_sat_header(const detail::ExrCoreReader& in, ErrorCode* code) {
    const char* kind = in.string_attr("texkit:kind");
    *code = ErrorCode::UnsupportedInput;
    if (!kind || std::string(kind) != "sat")
        return "not a summed-area table (no texkit:kind=sat)";
    int ver = 0, blk = 0;
    if (!in.int_attr("texkit:satVersion", &ver) || ver != 1 ||
        !in.int_attr("texkit:satBlock", &blk) || blk != SummedAreaTable::kBlock)
        return "unsupported summed-area table version or block size";
    *code = ErrorCode::InputUnreadable;
    for (const auto& n : in.channel_names())
        if (in.channel_type(n) != EXR_PIXEL_UINT)
            return "summed-area channel " + n + " is not UINT";
    return {};
}

}  // namespace

Result<SummedAreaTable> read_sat_exr(const std::string& path, const ReadLimits& limits) {
    if (Status s = check_input_path(path); !s) return s;
    if (Status s = detail::check_declared_size(path, limits); !s) return s;
    try {
        if (!detail::has_exr_magic(path))
            return Error{ErrorCode::UnsupportedInput,
                         path + ": not a summed-area table (not an OpenEXR file)"};
        detail::ExrCoreReader in;
        if (!in.open(path))
            return Error{
                ErrorCode::InputUnreadable,
                path + ": cannot read summed-area table: " + first_line(in.error())};
        ErrorCode code{};
        if (std::string why = check_sat_header(in, &code); !why.empty())
            return Error{code, path + ": " + why};
        int W = 0, H = 0;
        in.level_size(0, 0, &W, &H);
        const std::vector<std::string> names = channel_order(in);
        const int C = int(names.size());
        if (C < 1 || C > limits.max_channels)
            return Error{ErrorCode::ResourceLimit, path + ": too many channels"};
        if (uint64_t(W) * uint64_t(H) > limits.max_pixels)
            return Error{ErrorCode::ResourceLimit, path + ": over the pixel limit"};
        std::vector<double> offsets, scales;
        const char* so = in.string_attr("texkit:satOffsets");
        const char* ss = in.string_attr("texkit:satScales");
        if (!so || !ss || !parse_doubles(so, size_t(C), offsets) ||
            !parse_doubles(ss, size_t(C), scales))
            return Error{ErrorCode::InputUnreadable,
                         path + ": missing or malformed texkit:satOffsets/satScales"};
        std::vector<uint32_t> local(size_t(W) * size_t(H) * size_t(C));
        if (!in.read_level(0, 0, names, local.data(), Executor(1)))
            return Error{
                ErrorCode::InputUnreadable,
                path + ": cannot read summed-area table: " + first_line(in.error())};
        auto t = SummedAreaTable::from_local(W, H, C, std::move(local), std::move(offsets),
                                             std::move(scales));
        if (!t) return Error{ErrorCode::InputUnreadable, path + ": " + t.error().message};
        return t;
    } catch (const std::bad_alloc&) {
        return Error{ErrorCode::ResourceLimit, path + ": out of memory while reading"};
    }
}

// ------------------------------------------------------------------------ loading

std::string_view to_string(TextureFileKind kind) {
    switch (kind) {
    case TextureFileKind::Image: return "image";
    case TextureFileKind::MipMapped: return "mipmap";
    case TextureFileKind::Ripmap: return "ripmap";
    case TextureFileKind::Sat: return "sat";
    }
    return "image";
}

Result<TextureFileKind> probe_texture_file(const std::string& path,
                                           const ReadLimits& limits) {
    if (Status s = check_input_path(path); !s) return s;
    if (Status s = detail::check_declared_size(path, limits); !s) return s;
    if (detail::has_exr_magic(path)) {
        detail::ExrCoreReader in;
        if (!in.open(path))
            return Error{ErrorCode::InputUnreadable, path + ": " + first_line(in.error())};
        const char* kind = in.string_attr("texkit:kind");
        if (kind && std::string(kind) == "sat") return TextureFileKind::Sat;
        exr_tile_level_mode_t mode{};
        exr_tile_round_mode_t round{};
        if (in.tile_mode(&mode, &round) && mode == EXR_TILE_RIPMAP_LEVELS)
            return TextureFileKind::Ripmap;
    }
    auto r = ImageReader::open(path, limits);
    if (!r) return r.status();
    return r.value()->info().miplevels > 1 ? TextureFileKind::MipMapped
                                           : TextureFileKind::Image;
}

}  // namespace texkit
