// All image file I/O that goes through OpenImageIO, and the readers' and writers'
// common checks. Every OIIO call itself is in the runtime-loaded module texkit_oiio
// (io/oiio_module.h), loaded on the first file that needs it (io/oiio_loader.h);
// PNG, JPEG and OpenEXR inputs are read natively (io/native_readers.h) and never load
// it. Pixels cross this boundary as float (or as the file's native integer type for
// pass-through); nothing of OIIO leaks into the public headers.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <type_traits>
#include <vector>

#include "core/util.h"
#include "io/exr_util.h"
#include "io/image_io_detail.h"
#include "io/oiio_loader.h"
#include "io/png_reader.h"
#include "io/tiff_tile_writer.h"
#include "texkit/core/color.h"
#include "texkit/io/interrupt.h"
#include "texkit/io/io.h"

namespace fs = std::filesystem;

namespace texkit {
namespace {

using oiio_module::Attribute;
using oiio_module::BaseType;
using OSpec = oiio_module::Spec;

// OIIO error text, first line only, so CLI errors stay one line.
using detail::first_line;

std::string oiio_global_error() {
    oiio_module::Module* m = detail::oiio_module_or_null();
    return m ? first_line(m->global_error()) : std::string();
}

BaseType to_oiio(PixelType t) {
    switch (t) {
    case PixelType::UInt8: return BaseType::UInt8;
    case PixelType::UInt16: return BaseType::UInt16;
    case PixelType::Half: return BaseType::Half;
    case PixelType::Float:
    case PixelType::Auto: return BaseType::Float;
    }
    return BaseType::Float;
}

size_t type_size(BaseType t) {
    switch (t) {
    case BaseType::UInt8:
    case BaseType::Int8: return 1;
    case BaseType::UInt16:
    case BaseType::Int16:
    case BaseType::Half: return 2;
    case BaseType::Double: return 8;
    default: return 4;
    }
}

PixelType from_oiio(BaseType t, int* bits) {
    switch (t) {
    case BaseType::UInt8:
    case BaseType::Int8: *bits = 8; return PixelType::UInt8;
    case BaseType::UInt16:
    case BaseType::Int16: *bits = 16; return PixelType::UInt16;
    case BaseType::Half: *bits = 16; return PixelType::Half;
    case BaseType::UInt32:
    case BaseType::Int32:
    case BaseType::Double: *bits = 32; return PixelType::Float;
    default: *bits = 32; return PixelType::Float;
    }
}

using detail::set_attr;  // (image_io_detail.h)
const Attribute* find_attr(const OSpec& s, std::string_view name, Attribute::Kind kind) {
    for (const Attribute& a : s.attributes)
        if (a.name == name && a.kind == kind) return &a;
    return nullptr;
}
std::string string_attr(const OSpec& s, std::string_view name, std::string dflt = {}) {
    const Attribute* a = find_attr(s, name, Attribute::Kind::String);
    return a ? a->s : dflt;
}
int int_attr(const OSpec& s, std::string_view name, int dflt) {
    const Attribute* a = find_attr(s, name, Attribute::Kind::Int);
    return a ? a->i : dflt;
}

// TIFF (as OIIO 2.4 writes it) keeps no string attribute of its own and, of the colour
// spaces, only sRGB (as Exif:ColorSpace 1): the texkit:* tags and oiio:ColorSpace of a
// TIFF output go into its ImageDescription instead, one "key=value" line each after
// any description the caller gave (maketx does the same with "oiio:SHA-1=..."), and
// the reader takes them back from there.
bool keeps_tags_in_description(const std::string& path) {
    return detail::ends_with_ci(path, ".tif") || detail::ends_with_ci(path, ".tiff") ||
           detail::ends_with_ci(path, ".tx");
}

bool is_described_tag(std::string_view key) {
    return key == "oiio:ColorSpace" || key.rfind("texkit:", 0) == 0;
}

void describe_tags(OSpec& spec, const std::string& path) {
    if (!keeps_tags_in_description(path)) return;
    std::vector<std::pair<std::string, std::string>> tags;
    for (const Attribute& a : spec.attributes)
        if (a.kind == Attribute::Kind::String && is_described_tag(a.name))
            tags.emplace_back(a.name, a.s);
    const std::string d =
        detail::tiff_description_with_tags(string_attr(spec, "ImageDescription"), tags);
    if (!d.empty()) set_attr(spec, "ImageDescription", d);
}

std::vector<std::pair<std::string, std::string>> parse_described_tags(
    const std::string& d) {
    std::vector<std::pair<std::string, std::string>> tags;
    size_t at = 0;
    while (at < d.size()) {
        size_t end = d.find('\n', at);
        if (end == std::string::npos) end = d.size();
        const std::string line = d.substr(at, end - at);
        const size_t eq = line.find('=');
        if (eq != std::string::npos && is_described_tag(line.substr(0, eq)))
            tags.emplace_back(line.substr(0, eq), line.substr(eq + 1));
        at = end + 1;
    }
    return tags;
}

}  // namespace

void detail::fill_image_info(const oiio_module::Spec& spec, const std::string& path,
                             const char* format, ImageInfo& info) {
    info.path = path;
    info.format = format;
    info.width = spec.width;
    info.height = spec.height;
    info.channels = spec.nchannels;
    info.type = from_oiio(spec.format, &info.bits_per_sample);
    const int bps = int_attr(spec, "oiio:BitsPerSample", 0);
    if (bps > 0) info.bits_per_sample = bps;
    info.is_float = spec.format == BaseType::Half || spec.format == BaseType::Float ||
                    spec.format == BaseType::Double;
    info.channel_names = spec.channel_names;
    info.alpha_channel = spec.alpha_channel;
    info.alpha_premultiplied =
        spec.alpha_channel >= 0 && !int_attr(spec, "oiio:UnassociatedAlpha", 0);
    info.colorspace_tag = string_attr(spec, "oiio:ColorSpace");
    info.tiled = spec.tile_width > 0;
    info.attributes.clear();
    for (const Attribute& a : spec.attributes)
        if (a.kind == Attribute::Kind::String) info.attributes.emplace_back(a.name, a.s);
    // Tags a format cannot hold as attributes, kept in its ImageDescription (see
    // describe_tags): they fill in what the file's own attributes do not say.
    for (const auto& [k, v] : parse_described_tags(string_attr(spec, "ImageDescription"))) {
        if (k == "oiio:ColorSpace") {
            if (info.colorspace_tag.empty() || info.colorspace_tag == "sRGB")
                info.colorspace_tag = v;
            continue;
        }
        const std::string& key = k;  // clang 14 cannot capture a structured binding
        auto same = [&key](const auto& a) { return a.first == key; };
        auto at = std::find_if(info.attributes.begin(), info.attributes.end(), same);
        if (at == info.attributes.end())
            info.attributes.emplace_back(k, v);
        else
            at->second = v;  // the last line wins
    }
}

namespace {

class OiioReader final : public ImageReader {
public:
    std::unique_ptr<oiio_module::Input> in;
    ImageInfo m_info;
    OSpec m_spec;  // of the current subimage / mip level
    std::vector<char> m_tile_rows;
    int subimage = 0, miplevel = 0;

    const ImageInfo& info() const override { return m_info; }

    Status read_rows(int y0, int y1, ImageView dst) override {
        if (y0 < 0 || y1 > m_info.height || y0 > y1 || dst.width != m_info.width ||
            dst.channels != m_info.channels || dst.height < y1 - y0)
            return {ErrorCode::Internal, "read_rows: bad row range or destination"};
        if (y0 == y1) return {};
        const int64_t xs = int64_t(dst.channels) * 4;
        const int64_t ys = int64_t(dst.row_stride) * 4;
        if (m_spec.tile_width > 0)
            return read_tiled_rows(y0, y1, BaseType::Float, dst.data, ys);
        if (!in->read_scanlines(subimage, miplevel, m_spec.y + y0, m_spec.y + y1,
                                m_info.channels, BaseType::Float, dst.data, xs, ys) ||
            in->has_error())
            return read_error(y0, y1);
        return {};
    }

    // OIIO 2.4's read_scanlines dies with SIGFPE on tiled files, so tiled inputs are
    // read a tile row at a time (read_tiles wants tile-aligned bounds) and the wanted
    // rows copied out.
    // A read that "succeeds" with an error pending is a damaged file: libjpeg reports
    // a truncated JPEG only as a warning ("Premature end of JPEG file") and fills the
    // rest grey, which OIIO records as an error but does not fail the read for.
    Status read_tiled_rows(int y0, int y1, BaseType type, void* dst, int64_t dst_ystride) {
        const int th = m_spec.tile_height;
        const size_t px = size_t(m_info.channels) * type_size(type);
        const size_t row_bytes = size_t(m_spec.width) * px;
        for (int ty = (y0 / th) * th; ty < y1; ty += th) {
            const int te = std::min(m_spec.height, ty + th);
            m_tile_rows.resize(size_t(te - ty) * row_bytes);
            if (!in->read_tiles(subimage, miplevel, m_spec.x, m_spec.x + m_spec.width,
                                m_spec.y + ty, m_spec.y + te, m_spec.z, m_spec.z + 1,
                                m_info.channels, type, m_tile_rows.data()) ||
                in->has_error())
                return read_error(y0, y1);
            for (int y = std::max(y0, ty); y < std::min(y1, te); ++y)
                std::memcpy(static_cast<char*>(dst) + ptrdiff_t(y - y0) * dst_ystride,
                            m_tile_rows.data() + size_t(y - ty) * row_bytes, row_bytes);
        }
        return {};
    }

    Status read_rows_native(int y0, int y1, PixelType type, void* dst) override {
        if (y0 < 0 || y1 > m_info.height || y0 > y1)
            return {ErrorCode::Internal, "read_rows_native: bad row range"};
        if (y0 == y1) return {};
        const BaseType t = to_oiio(type);
        if (m_spec.tile_width > 0)
            return read_tiled_rows(y0, y1, t, dst,
                                   int64_t(m_spec.width) * m_info.channels * type_size(t));
        const int64_t xs = int64_t(m_info.channels) * int64_t(type_size(t));
        if (!in->read_scanlines(subimage, miplevel, m_spec.y + y0, m_spec.y + y1,
                                m_info.channels, t, dst, xs, xs * m_spec.width) ||
            in->has_error())
            return read_error(y0, y1);
        return {};
    }

    Status seek(int s, int m) override {
        if (!in->seek_subimage(s, m)) return detail::no_subimage_error(m_info.path, s, m);
        subimage = s;
        miplevel = m;
        const int subimages = m_info.subimages;
        m_spec = in->spec();
        detail::fill_image_info(m_spec, m_info.path, in->format_name(), m_info);
        m_info.subimages = subimages;
        int levels = 0;
        while (in->seek_subimage(s, levels)) ++levels;
        m_info.miplevels = std::max(1, levels);
        in->seek_subimage(s, m);
        (void)in->geterror();  // as in open(): not an error of the file
        return {};
    }

private:
    Status read_error(int y0, int y1) {
        std::string e = first_line(in->geterror());
        if (e.empty()) e = oiio_global_error();
        return detail::rows_error(m_info.path, y0, y1, e);
    }
};

bool is_exr(const std::string& path) {
    return detail::ends_with_ci(path, ".exr") || detail::ends_with_ci(path, ".sxr") ||
           detail::ends_with_ci(path, ".mxr");
}

std::vector<std::string> default_channel_names(int channels, int alpha) {
    std::vector<std::string> n;
    if (channels == 1) return {"Y"};
    if (channels == 2 && alpha == 1) return {"Y", "A"};
    static const char* rgba[] = {"R", "G", "B", "A"};
    for (int c = 0; c < channels; ++c)
        n.push_back(c < 4 ? rgba[c] : "channel" + std::to_string(c));
    return n;
}

PixelType resolve_type(PixelType t, const std::string& path) {
    if (t != PixelType::Auto) return t;
    if (is_exr(path) || detail::ends_with_ci(path, ".hdr")) return PixelType::Half;
    if (detail::ends_with_ci(path, ".tif") || detail::ends_with_ci(path, ".tiff"))
        return PixelType::Float;
    return PixelType::UInt8;
}

OSpec make_spec(int w, int h, int channels, PixelType type, const std::string& path,
                const std::string& compression, const std::vector<std::string>& names,
                int alpha, bool alpha_premultiplied) {
    OSpec spec;
    spec.width = w;
    spec.height = h;
    spec.nchannels = channels;
    spec.format = to_oiio(resolve_type(type, path));
    spec.channel_names =
        names.size() == size_t(channels) ? names : default_channel_names(channels, alpha);
    spec.alpha_channel = alpha;
    if (alpha >= 0 && !alpha_premultiplied) set_attr(spec, "oiio:UnassociatedAlpha", 1);
    if (!compression.empty())
        set_attr(spec, "compression", compression);
    else if (is_exr(path) || detail::ends_with_ci(path, ".tif") ||
             detail::ends_with_ci(path, ".tiff"))
        set_attr(spec, "compression", std::string("zip"));
    return spec;
}

std::string kib(uint64_t bytes) {
    return std::to_string((bytes + 1023) / 1024);
}

Status output_error(const std::string& path, const std::string& what) {
    return {ErrorCode::OutputError, path + ": " + what};
}

}  // namespace

std::optional<PixelType> parse_pixel_type(std::string_view name) {
    const std::string n = detail::lower(name);
    if (n == "auto") return PixelType::Auto;
    if (n == "uint8" || n == "u8" || n == "8") return PixelType::UInt8;
    if (n == "uint16" || n == "u16" || n == "16") return PixelType::UInt16;
    if (n == "half" || n == "f16") return PixelType::Half;
    if (n == "float" || n == "f32" || n == "32") return PixelType::Float;
    return std::nullopt;
}

std::string_view to_string(PixelType type) {
    switch (type) {
    case PixelType::Auto: return "auto";
    case PixelType::UInt8: return "uint8";
    case PixelType::UInt16: return "uint16";
    case PixelType::Half: return "half";
    case PixelType::Float: return "float";
    }
    return "auto";
}

std::string ImageInfo::attribute(std::string_view name) const {
    for (const auto& [k, v] : attributes)
        if (k == name) return v;
    return {};
}

std::string default_colorspace(const ImageInfo& info) {
    const std::string tag = canonical_colorspace(info.colorspace_tag);
    if (!tag.empty()) {
        if (tag == "linear" || tag == "srgb" || tag == "data" || tag.rfind("gamma", 0) == 0)
            return tag;
        // "Rec709" etc.: keep the file's own name for OCIO only if it can resolve it.
        if (!info.is_float && (tag == "rec709" || tag == "Rec709")) return "srgb";
    }
    return info.is_float ? "linear" : "srgb";
}

Status check_input_path(const std::string& path) {
    std::error_code ec;
    const auto st = fs::status(path, ec);
    if (ec || !fs::exists(st)) return {ErrorCode::InputNotFound, path + ": no such file"};
    if (fs::is_directory(st))
        return {ErrorCode::InputNotFound, path + ": is a directory, not an image"};
    if (fs::is_regular_file(st) && fs::file_size(path, ec) == 0)
        return {ErrorCode::InputUnreadable, path + ": empty file"};
    if (::access(path.c_str(), R_OK) != 0)
        return {ErrorCode::InputUnreadable, path + ": " + std::strerror(errno)};
    return {};
}

namespace {

// The width and height an OpenEXR (first part's dataWindow) or baseline TIFF (first
// IFD) header declares, read from the file's first 64 KiB without any codec: OpenEXR
// and libtiff allocate line-offset and strip tables from these numbers while OIIO opens
// the file, before texkit sees the spec, so a bomb is refused here first. Returns false
// when the file is neither format or the header is not in the first 64 KiB (then the
// checks after OIIO's open apply as usual).
// The image size a TIFF or OpenEXR header declares, read from the file's first 64 KiB
// (false when it cannot be told). For OpenEXR also *corrupt: an attribute that declares
// more bytes than the file holds (OpenEXR's C++ reader allocates and clears what a
// header declares: a 784-byte fuzzed file declaring a 1.7 GB string took 13 s).
bool declared_size(const std::string& path, int64_t* w, int64_t* h, std::string* corrupt) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return false;
    std::vector<unsigned char> b(65536);
    b.resize(std::fread(b.data(), 1, b.size(), f));
    std::fclose(f);
    const size_t n = b.size();
    std::error_code ec;
    const uint64_t file_size = std::filesystem::file_size(path, ec);
    auto u32le = [&](size_t at) {
        return uint32_t(b[at]) | uint32_t(b[at + 1]) << 8 | uint32_t(b[at + 2]) << 16 |
               uint32_t(b[at + 3]) << 24;
    };
    if (n >= 8 && b[0] == 0x76 && b[1] == 0x2f && b[2] == 0x31 && b[3] == 0x01) {
        // OpenEXR: attributes "name\0type\0" int32 size, value; an empty name ends them.
        bool found = false;
        int64_t tile_w = 0, tile_h = 0;
        size_t at = 8;
        while (at < n && b[at] != 0) {
            const size_t name_end = std::find(b.begin() + long(at), b.end(), 0) - b.begin();
            if (name_end >= n) break;  // beyond what was read
            const size_t type_end =
                std::find(b.begin() + long(name_end) + 1, b.end(), 0) - b.begin();
            if (type_end + 4 >= n) break;
            const uint32_t size = u32le(type_end + 1);
            const size_t value = type_end + 5;
            const std::string name(b.begin() + long(at), b.begin() + long(name_end));
            if (!ec && (int32_t(size) < 0 || uint64_t(value) + size > file_size)) {
                *corrupt = "attribute '" + name + "' declares " +
                           std::to_string(int32_t(size)) +
                           " bytes, past the end of file (" + std::to_string(file_size) +
                           " bytes)";
                return false;
            }
            if (value + size > n) break;
            if (name == "dataWindow" && size == 16) {
                const auto i32 = [&](size_t k) {
                    return int64_t(int32_t(u32le(value + k)));
                };
                *w = i32(8) - i32(0) + 1;  // xMax - xMin + 1
                *h = i32(12) - i32(4) + 1;
                found = true;
            }
            if (name == "tiles" && size == 9) {  // tiledesc: xSize, ySize, mode
                tile_w = int64_t(u32le(value));
                tile_h = int64_t(u32le(value + 4));
            }
            at = value + size;
        }
        // OpenEXR's C++ reader allocates a buffer of one whole tile per thread: a tile
        // far larger than the image it tiles (found by fuzz_texture_files: 64 x 2097216
        // tiles on an 8 x 6 image, 0.8 GB and seconds to clear) is a corrupt header.
        // Files written by any tool tile with at most the image's extent, or small tiles.
        if (found && (tile_w > kMaxImageDimension || tile_h > kMaxImageDimension ||
                      uint64_t(tile_w) * uint64_t(tile_h) >
                          std::max<uint64_t>(uint64_t(std::max<int64_t>(*w, 1)) *
                                                 uint64_t(std::max<int64_t>(*h, 1)),
                                             uint64_t(1) << 20))) {
            *corrupt = "tiles of " + std::to_string(tile_w) + "x" + std::to_string(tile_h) +
                       " for a " + std::to_string(*w) + "x" + std::to_string(*h) + " image";
            return false;
        }
        return found;
    }
    const bool le = n >= 8 && b[0] == 'I' && b[1] == 'I' && b[2] == 42 && b[3] == 0;
    const bool be = n >= 8 && b[0] == 'M' && b[1] == 'M' && b[2] == 0 && b[3] == 42;
    if (!le && !be) return false;  // (BigTIFF is left to libtiff)
    auto u16 = [&](size_t at) {
        return le ? uint32_t(b[at]) | uint32_t(b[at + 1]) << 8
                  : uint32_t(b[at]) << 8 | uint32_t(b[at + 1]);
    };
    auto u32 = [&](size_t at) {
        return le ? u32le(at)
                  : uint32_t(b[at]) << 24 | uint32_t(b[at + 1]) << 16 |
                        uint32_t(b[at + 2]) << 8 | uint32_t(b[at + 3]);
    };
    const size_t ifd = u32(4);
    if (ifd + 2 > n) return false;
    const size_t count = u16(ifd);
    int64_t got_w = -1, got_h = -1;
    for (size_t i = 0; i < count && ifd + 2 + 12 * (i + 1) <= n; ++i) {
        const size_t e = ifd + 2 + 12 * i;
        const uint32_t tag = u16(e), type = u16(e + 2);
        const int64_t v = type == 3 ? int64_t(u16(e + 8)) : int64_t(u32(e + 8));
        if (tag == 256) got_w = v;
        if (tag == 257) got_h = v;
    }
    if (got_w < 0 || got_h < 0) return false;
    *w = got_w;
    *h = got_h;
    return true;
}

// The image formats texkit hands to OpenImageIO, by OIIO plugin name: the texture and
// picture formats a pipeline meets. OIIO 2.4 in Debian also has plugins for video
// (ffmpeg), camera raw (libraw), DICOM, OpenVDB volumes, HEIF, FITS, zfile and "null"
// (synthetic images from parameters in the file name); texkit never gives a file to
// those, because OIIO's ImageInput::open, when the reader the extension names refuses
// a file, tries every plugin in turn: one malformed file would reach all of those
// libraries (a large attack surface) at about 0.1 s per try.
constexpr const char* kReadableFormats[] = {
    "png",    "jpeg", "tiff",     "openexr", "hdr", "pnm",      "bmp",
    "targa",  "dds",  "psd",      "webp",    "gif", "sgi",      "dpx",
    "cineon", "iff",  "jpeg2000", "ico",     "rla", "softimage"};

// The format of a file by its magic number and by its extension ("" where either
// names no readable format). The magic number wins (so a misnamed file is read by the
// right plugin); the extension serves TGA and RLA (no magic number) and a file whose
// signature is damaged (the extension's plugin then gives its own error, "Not a PNG
// file"). Reads the first 16 bytes.
struct SniffedFormat {
    std::string by_magic, by_extension;
    const std::string& chosen() const { return by_magic.empty() ? by_extension : by_magic; }
};

std::string format_by_magic(const std::string& path) {
    unsigned char b[16] = {};
    size_t n = 0;
    if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
        n = std::fread(b, 1, sizeof b, f);
        std::fclose(f);
    }
    auto is = [&](const char* magic, size_t len, size_t at = 0) {
        return n >= at + len && std::memcmp(b + at, magic, len) == 0;
    };
    if (is("\x89PNG", 4)) return "png";
    if (is("\xff\xd8\xff", 3)) return "jpeg";
    if (is("II*\0", 4) || is("MM\0*", 4) || is("II+\0", 4) || is("MM\0+", 4)) return "tiff";
    if (is("v/1\x01", 4)) return "openexr";
    if (is("#?", 2)) return "hdr";
    if (n >= 3 && b[0] == 'P' &&
        ((b[1] >= '1' && b[1] <= '6') || b[1] == 'F' || b[1] == 'f') && std::isspace(b[2]))
        return "pnm";
    if (is("BM", 2)) return "bmp";
    if (is("DDS ", 4)) return "dds";
    if (is("8BPS", 4)) return "psd";
    if (is("RIFF", 4) && is("WEBP", 4, 8)) return "webp";
    if (is("GIF8", 4)) return "gif";
    if (is("\x01\xda", 2)) return "sgi";
    if (is("SDPX", 4) || is("XPDS", 4)) return "dpx";
    if (is("\x80\x2a\x5f\xd7", 4) || is("\xd7\x5f\x2a\x80", 4)) return "cineon";
    if (is("FORM", 4)) return "iff";
    if (is("\0\0\0\x0cjP  ", 8) || is("\xff\x4f\xff\x51", 4)) return "jpeg2000";
    if (is("\x53\x80\xf6\x34", 4)) return "softimage";
    return "";
}

std::string format_by_extension(const std::string& path) {
    static const std::pair<const char*, const char*> kByExtension[] = {
        {"png", "png"},     {"jpg", "jpeg"},     {"jpeg", "jpeg"},    {"jpe", "jpeg"},
        {"jfif", "jpeg"},   {"tif", "tiff"},     {"tiff", "tiff"},    {"tx", "tiff"},
        {"exr", "openexr"}, {"sxr", "openexr"},  {"mxr", "openexr"},  {"hdr", "hdr"},
        {"rgbe", "hdr"},    {"ppm", "pnm"},      {"pgm", "pnm"},      {"pbm", "pnm"},
        {"pnm", "pnm"},     {"pfm", "pnm"},      {"bmp", "bmp"},      {"dib", "bmp"},
        {"tga", "targa"},   {"tpic", "targa"},   {"dds", "dds"},      {"psd", "psd"},
        {"webp", "webp"},   {"gif", "gif"},      {"sgi", "sgi"},      {"rgb", "sgi"},
        {"rgba", "sgi"},    {"bw", "sgi"},       {"dpx", "dpx"},      {"cin", "cineon"},
        {"iff", "iff"},     {"jp2", "jpeg2000"}, {"j2k", "jpeg2000"}, {"ico", "ico"},
        {"rla", "rla"},     {"pic", "softimage"}};
    std::string ext = fs::path(path).extension().string();
    if (!ext.empty()) ext = detail::lower(ext.substr(1));
    for (const auto& [e, format] : kByExtension)
        if (ext == e) return format;
    return "";
}

SniffedFormat sniff_image_format(const std::string& path) {
    return {format_by_magic(path), format_by_extension(path)};
}

}  // namespace

namespace {
std::string readable_format_list() {
    std::string s;
    for (const char* f : kReadableFormats) s += (s.empty() ? "" : ", ") + std::string(f);
    return s;
}
}  // namespace

const std::vector<std::string>& readable_image_formats() {
    static const std::vector<std::string> v(std::begin(kReadableFormats),
                                            std::end(kReadableFormats));
    return v;
}

Status detail::check_declared_size(const std::string& path, const ReadLimits& limits) {
    int64_t dw = 0, dh = 0;
    std::string corrupt;
    const bool declared = declared_size(path, &dw, &dh, &corrupt);
    if (!corrupt.empty())
        return Error{ErrorCode::InputUnreadable,
                     path + ": truncated or corrupt OpenEXR header: " + corrupt};
    if (declared && dw > 0 && dh > 0 &&
        (uint64_t(dw) * uint64_t(dh) > limits.max_pixels || dw > kMaxImageDimension ||
         dh > kMaxImageDimension))
        return Error{ErrorCode::ResourceLimit,
                     path + ": header declares " + std::to_string(dw) + "x" +
                         std::to_string(dh) + ", over the limit of " +
                         std::to_string(limits.max_pixels) + " pixels"};
    return {};
}

Status detail::check_spec_limits(const std::string& path, const oiio_module::Spec& spec,
                                 const ReadLimits& limits) {
    if (spec.deep)
        return Error{ErrorCode::UnsupportedInput, path + ": deep images are not supported"};
    if (spec.width <= 0 || spec.height <= 0)
        return Error{ErrorCode::InputUnreadable, path + ": image has no pixels (" +
                                                     std::to_string(spec.width) + "x" +
                                                     std::to_string(spec.height) + ")"};
    if (spec.depth > 1)
        return Error{ErrorCode::UnsupportedInput,
                     path + ": volume images are not supported"};
    if (spec.nchannels <= 0 || spec.nchannels > limits.max_channels)
        return Error{ErrorCode::UnsupportedInput,
                     path + ": " + std::to_string(spec.nchannels) + " channels (1 to " +
                         std::to_string(limits.max_channels) + " are supported)"};
    const uint64_t pixels = uint64_t(spec.width) * uint64_t(spec.height);
    if (pixels > limits.max_pixels || spec.width > kMaxImageDimension ||
        spec.height > kMaxImageDimension)
        return Error{ErrorCode::ResourceLimit,
                     path + ": " + std::to_string(spec.width) + "x" +
                         std::to_string(spec.height) + " is over the limit of " +
                         std::to_string(limits.max_pixels) + " pixels"};
    // The decoded float image is the reader's first and largest allocation.
    const uint64_t bytes = pixels * uint64_t(spec.nchannels) * sizeof(float);
    if (limits.max_bytes > 0 && bytes > limits.max_bytes)
        return Error{ErrorCode::ResourceLimit,
                     path + ": " + std::to_string(spec.width) + "x" +
                         std::to_string(spec.height) + "x" +
                         std::to_string(spec.nchannels) + " needs " + kib(bytes) +
                         " KiB as float, over the limit of " + kib(limits.max_bytes) +
                         " KiB (half the memory limit)",
                     "max_memory"};
    return {};
}

namespace {

// Opens `path` through OpenImageIO (the module), with the plugin of `sniffed` only.
Result<std::unique_ptr<ImageReader>> open_with_oiio(const std::string& path,
                                                    const SniffedFormat& sniffed,
                                                    const ReadLimits& limits) {
    const std::string& format = sniffed.chosen();
    auto module = detail::need_oiio_module(path, ErrorCode::InputUnreadable);
    if (!module) return module.error();
    std::string e;
    auto in = module.value()->open_input(path, format, &e);
    if (!in) {
        e = first_line(e);
        if (!sniffed.by_extension.empty() && sniffed.by_extension != format)
            e = "it starts like a " + format + " file, not " + sniffed.by_extension +
                (e.empty() ? "" : ": " + e);
        return Error{ErrorCode::InputUnreadable,
                     path + ": not a readable image" + (e.empty() ? "" : " (" + e + ")")};
    }
    const OSpec spec = in->spec();
    if (Status s = detail::check_spec_limits(path, spec, limits); !s) return s;
    auto r = std::make_unique<OiioReader>();
    detail::fill_image_info(spec, path, in->format_name(), r->m_info);
    int subimages = 0;
    while (in->seek_subimage(subimages, 0)) ++subimages;
    r->m_info.subimages = std::max(1, subimages);
    int levels = 0;
    while (in->seek_subimage(0, levels)) ++levels;
    r->m_info.miplevels = std::max(1, levels);
    in->seek_subimage(0, 0);
    (void)in->geterror();  // the probing seeks past the last level leave an error behind
    r->m_spec = spec;
    r->in = std::move(in);
    // Plain 8-bit PNG rows through libspng (io/png_reader.h); OIIO keeps the rest.
    if (format == "png") return detail::with_fast_png_rows(std::move(r));
    return std::unique_ptr<ImageReader>(std::move(r));
}

}  // namespace

Result<std::unique_ptr<ImageReader>> detail::open_oiio_reader(const std::string& path,
                                                              const ReadLimits& limits) {
    if (Status s = check_input_path(path); !s) return s;
    const SniffedFormat sniffed = sniff_image_format(path);
    if (sniffed.chosen().empty())
        return Error{ErrorCode::UnsupportedInput, path + ": not a readable format"};
    return open_with_oiio(path, sniffed, limits);
}

Result<std::unique_ptr<ImageReader>> ImageReader::open(const std::string& path,
                                                       const ReadLimits& limits) {
    return detail::open_image_reader(path, limits, nullptr);
}

Result<std::unique_ptr<ImageReader>> detail::open_image_reader(const std::string& path,
                                                               const ReadLimits& limits,
                                                               const Executor* exec) {
    if (Status s = check_input_path(path); !s) return s;
    if (Status s = detail::check_declared_size(path, limits); !s) return s;

    const SniffedFormat sniffed = sniff_image_format(path);
    const std::string& format = sniffed.chosen();
    if (format.empty())
        return Error{ErrorCode::UnsupportedInput,
                     path + ": not an image in a format texkit reads (" +
                         readable_format_list() + ")"};
    // The native readers first (io/native_readers.h); a null reader without an error
    // means "a file of this format they do not cover": OIIO reads it then.
    auto native = detail::open_native_reader(path, format, limits, exec);
    if (!native) return native.error();
    if (native.value()) return std::move(native.value());
    return open_with_oiio(path, sniffed, limits);
}

Result<Image> read_image(const std::string& path, ImageInfo* info, const ReadLimits& limits,
                         int subimage, int miplevel) {
    auto reader = ImageReader::open(path, limits);
    if (!reader) return reader.error();
    auto& rd = *reader.value();
    if (subimage != 0 || miplevel != 0)
        if (Status s = rd.seek(subimage, miplevel); !s) return s;
    const ImageInfo& in = rd.info();
    // Every texel is read into it below (or the image is dropped with the error).
    auto img = Image::create_uninitialized(in.width, in.height, in.channels);
    if (!img)
        return Error{img.error().code, path + ": " + img.error().message,
                     img.error().option};
    if (Status s = rd.read_rows(0, in.height, img->view()); !s) return s;
    if (info) *info = in;
    return img;
}

// ---------------------------------------------------------------------------------
// Output

// The formats OpenImageIO 2.4 (Debian 12) writes, by extension or plugin name (what
// ImageOutput::create accepts: a file name without extension is taken as the
// extension), with what its writer supports: answered from this table so that checking
// an output path never loads the OIIO module. Taken from OIIO's own "extension_list"
// and each writer's supports(); test_io's OutputFormatTable compares it with OIIO.
namespace {
constexpr detail::OutputFormat kOutputFormats[] = {
    {"openexr", "exr sxr mxr", true, true, true},
    {"tiff", "tif tiff tx env sm vsm", true, false, true},
    {"jpeg", "jpg jpe jpeg jif jfif jfi", false, false, false},
    {"bmp", "bmp", false, false, false},
    {"dpx", "dpx", false, false, true},
    {"fits", "fits", false, false, true},
    {"gif", "gif", false, false, true},
    {"heif", "heic heif heics avif", false, false, false},
    {"hdr", "hdr rgbe", false, false, false},
    {"ico", "ico", false, false, true},
    {"iff", "iff z", true, false, false},
    {"jpeg2000", "jp2 j2k", false, false, false},
    {"null", "null nul", true, true, true},
    {"png", "png", false, false, false},
    {"pnm", "ppm pgm pbm pnm", false, false, false},
    {"rla", "rla", false, false, false},
    {"sgi", "sgi rgb rgba bw int inta", false, false, false},
    {"targa", "tga tpic", false, false, false},
    {"term", "term", true, false, false},
    {"webp", "webp", true, false, false},
    {"zfile", "zfile", false, false, false},
};
}  // namespace

std::span<const detail::OutputFormat> detail::output_formats() {
    return kOutputFormats;
}

const detail::OutputFormat* detail::output_format_of(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    ext = detail::lower(ext.empty() ? path : ext.substr(1));
    for (const OutputFormat& f : kOutputFormats) {
        if (ext == f.name) return &f;
        std::string_view list(f.extensions);
        while (!list.empty()) {
            const size_t sp = list.find(' ');
            if (list.substr(0, sp) == ext) return &f;
            list = sp == std::string_view::npos ? std::string_view() : list.substr(sp + 1);
        }
    }
    return nullptr;
}

Status check_output_path(const std::string& output, const std::string& input) {
    if (output.empty()) return {ErrorCode::InvalidArgument, "no output file given"};
    std::error_code ec;
    const fs::path out(output);
    if (fs::is_directory(out, ec)) return output_error(output, "is a directory");
    fs::path dir = out.parent_path();
    if (dir.empty()) dir = ".";
    if (!fs::is_directory(dir, ec))
        return output_error(output, "directory '" + dir.string() + "' does not exist");
    if (::access(dir.c_str(), W_OK) != 0)
        return output_error(output, "directory '" + dir.string() + "' is not writable");
    if (fs::exists(out, ec) && ::access(output.c_str(), W_OK) != 0)
        return output_error(output, "existing file is not writable");
    if (!input.empty() && fs::exists(out, ec) && fs::equivalent(out, fs::path(input), ec))
        return output_error(output, "output is the same file as the input");
    // KTX2 and DDS are written by texkit itself (texkit/io/containers.h), not by OIIO;
    // so are JSON outputs (SH9 coefficients, texkit/jobs/envmap_prefilter.h).
    if (detail::ends_with_ci(output, ".ktx2") || detail::ends_with_ci(output, ".dds") ||
        detail::ends_with_ci(output, ".json"))
        return {};
    if (!detail::output_format_of(output))
        return {ErrorCode::InvalidArgument,
                output + ": unknown output format (by extension)"};  // usage: exit 2
    return {};
}

AtomicFile::AtomicFile(std::string path) : m_path(std::move(path)) {
    static std::atomic<unsigned> counter{0};
    std::random_device rd;
    const fs::path p(m_path);
    fs::path dir = p.parent_path();
    // ".NAME.EXT.texkit-tmp-PID-N-R.EXT": hidden, recognisable, and still ending in the
    // extension, so a writer that picks its format from the name (OIIO) can write the
    // temporary of a file set committed together (the six faces of a cube map).
    const std::string name = "." + p.filename().string() + ".texkit-tmp-" +
                             std::to_string(::getpid()) + "-" + std::to_string(counter++) +
                             "-" + std::to_string(rd() & 0xffff) + p.extension().string();
    m_temp = (dir.empty() ? fs::path(name) : dir / name).string();
    m_slot = register_temp_file(m_temp.c_str());
}

AtomicFile::~AtomicFile() {
    if (!m_committed) ::unlink(m_temp.c_str());
    unregister_temp_file(m_slot);
}

Status AtomicFile::commit() {
    // Flush the temporary to disk before the rename makes it visible.
    const int fd = ::open(m_temp.c_str(), O_RDONLY);
    if (fd < 0) return output_error(m_path, "temporary output vanished before rename");
    ::fsync(fd);
    ::close(fd);
    // Keep the permissions a newly created file would get (mkstemp-style temps are 0600).
    const mode_t mask = ::umask(0);
    ::umask(mask);
    ::chmod(m_temp.c_str(), 0666 & ~mask);
    if (interrupt_signal() != 0)
        return {ErrorCode::Cancelled, m_path + ": interrupted, output left unchanged"};
    if (::rename(m_temp.c_str(), m_path.c_str()) != 0)
        return output_error(
            m_path, std::string("cannot rename into place: ") + std::strerror(errno));
    m_committed = true;
    return {};
}

namespace {
// The OIIO writer of `path` (through the module), or OutputError.
Result<std::unique_ptr<oiio_module::Output>> create_oiio_output(const std::string& path) {
    auto module = detail::need_oiio_module(path, ErrorCode::OutputError);
    if (!module) return module.error();
    auto out = module.value()->create_output(path);
    if (!out) return output_error(path, "unknown output format (by extension)");
    return out;
}

Status write_views(const std::string& path, const std::vector<ConstImageView>& images,
                   const WriteOptions& opt) {
    using Mode = oiio_module::Output::Mode;
    if (images.empty() || images[0].empty())
        return {ErrorCode::InvalidArgument, path + ": nothing to write (empty image)"};
    if (Status s = check_output_path(path); !s) return s;
    AtomicFile file(path);
    auto created = create_oiio_output(path);
    if (!created) return created.error();
    auto& out = created.value();
    if (images.size() > 1 && !out->supports("multiimage"))
        return output_error(path, std::string("format '") + out->format_name() +
                                      "' cannot hold several subimages");
    std::vector<OSpec> specs;
    for (const auto& img : images) {
        OSpec spec =
            make_spec(img.width, img.height, img.channels, opt.type, path, opt.compression,
                      opt.channel_names, opt.alpha_channel, opt.alpha_premultiplied);
        if (opt.tile > 0 && out->supports("tiles"))
            spec.tile_width = spec.tile_height = opt.tile;
        for (const auto& [k, v] : opt.attributes) set_attr(spec, k, v);
        for (const auto& [k, v] : opt.float_attributes) set_attr(spec, k, v);
        for (const auto& [k, v] : opt.int_attributes) set_attr(spec, k, v);
        describe_tags(spec, path);
        specs.push_back(spec);
    }
    if (!out->open(file.temp_path(), specs, Mode::Create))
        return output_error(path, "cannot create: " + first_line(out->geterror()));
    for (size_t i = 0; i < images.size(); ++i) {
        const auto& img = images[i];
        if (i > 0 && !out->open(file.temp_path(), {specs[i]}, Mode::AppendSubimage))
            return output_error(path,
                                "cannot add subimage: " + first_line(out->geterror()));
        const int64_t xs = int64_t(img.channels) * 4;
        const int64_t ys = int64_t(img.row_stride) * 4;
        if (!out->write_image(img.data, xs, ys))
            return output_error(path, "write failed: " + first_line(out->geterror()));
    }
    if (!out->close())
        return output_error(path, "write failed: " + first_line(out->geterror()));
    out.reset();
    return file.commit();
}
}  // namespace

Status write_image(const std::string& path, ConstImageView image,
                   const WriteOptions& options) {
    return write_views(path, {image}, options);
}

Status write_subimages(const std::string& path, const std::vector<ConstImageView>& images,
                       const WriteOptions& options) {
    return write_views(path, images, options);
}

// OpenEXR holds mip levels natively; TIFF holds them as successive subimages, which
// OIIO reads back as mip levels of a "Plain Texture" (maketx's convention).
bool format_supports_mipmaps(const std::string& path) {
    const detail::OutputFormat* f = detail::output_format_of(path);
    return f && f->tiles && (f->mipmap || f->multiimage);
}

namespace {
class OiioTiledWriter final : public TiledTextureWriter {
public:
    std::unique_ptr<oiio_module::Output> out;
    std::unique_ptr<AtomicFile> file;
    OSpec spec;
    std::string path;
    int levels_written = 0;   // after level 0
    int levels_declared = 1;  // OpenEXR MIPMAP_LEVELS: the whole chain

    Status write_level0_rows(int y0, ConstImageView rows) override {
        const int y1 = y0 + rows.height;
        if (y0 % spec.tile_height != 0 || (y1 % spec.tile_height != 0 && y1 != spec.height))
            return {ErrorCode::Internal, "write_level0_rows: rows not tile-aligned"};
        const int64_t xs = int64_t(rows.channels) * 4;
        const int64_t ys = int64_t(rows.row_stride) * 4;
        if (!out->write_tiles(0, spec.width, y0, y1, rows.data, xs, ys))
            return output_error(path, "write failed: " + first_line(out->geterror()));
        return {};
    }

    Status append_level(ConstImageView level) override {
        using Mode = oiio_module::Output::Mode;
        OSpec s = spec;
        s.width = level.width;  // (the module sets the full size to the same)
        s.height = level.height;
        const Mode mode =
            out->supports("mipmap") ? Mode::AppendMIPLevel : Mode::AppendSubimage;
        if (!out->open(file->temp_path(), {s}, mode))
            return output_error(path,
                                "cannot add mip level: " + first_line(out->geterror()));
        const int64_t xs = int64_t(level.channels) * 4;
        const int64_t ys = int64_t(level.row_stride) * 4;
        if (!out->write_image(level.data, xs, ys))
            return output_error(path, "write failed: " + first_line(out->geterror()));
        ++levels_written;
        return {};
    }

    Status commit() override {
        if (levels_written + 1 < levels_declared)
            return {ErrorCode::Internal,
                    path + ": " + std::to_string(levels_written + 1) + " of " +
                        std::to_string(levels_declared) +
                        " levels written; the file would declare levels it does not hold"};
        if (!out->close())
            return output_error(path, "write failed: " + first_line(out->geterror()));
        out.reset();
        return file->commit();
    }
};
}  // namespace

Result<std::unique_ptr<TiledTextureWriter>> TiledTextureWriter::create(
    const std::string& path, int width, int height, int channels,
    const TextureWriteOptions& opt) {
    if (Status s = check_output_path(path); !s) return s;
    auto w = std::make_unique<OiioTiledWriter>();
    w->path = path;
    auto created = create_oiio_output(path);
    if (!created) return created.error();
    w->out = std::move(created.value());
    if (!w->out->supports("tiles"))
        return output_error(path, std::string("format '") + w->out->format_name() +
                                      "' cannot be tiled (use .exr or .tif)");
    if (opt.mipmapped && !w->out->supports("mipmap") && !w->out->supports("multiimage"))
        return output_error(path, std::string("format '") + w->out->format_name() +
                                      "' cannot hold mip levels (use .exr or .tif)");
    w->spec = make_spec(width, height, channels, opt.type, path, opt.compression,
                        opt.channel_names, opt.alpha_channel, opt.alpha_premultiplied);
    w->spec.tile_width = opt.tile_width;
    w->spec.tile_height = opt.tile_height;
    if (opt.mipmapped) {
        set_attr(w->spec, "textureformat", std::string("Plain Texture"));
        if (is_exr(path)) {
            set_attr(w->spec, "openexr:roundingmode", 0);  // floor rule
            // floor(log2(max(w, h))) + 1 levels, down to 1x1
            for (int m = std::max(width, height); m > 1; m /= 2) ++w->levels_declared;
        }
    } else if (is_exr(path)) {
        set_attr(w->spec, "openexr:levelmode", 0);  // ONE_LEVEL
    }
    for (const auto& [k, v] : opt.attributes) set_attr(w->spec, k, v);
    describe_tags(w->spec, path);
    w->file = std::make_unique<AtomicFile>(path);
    if (!w->out->open(w->file->temp_path(), {w->spec}, oiio_module::Output::Mode::Create))
        return output_error(path, "cannot create: " + first_line(w->out->geterror()));
    return std::unique_ptr<TiledTextureWriter>(std::move(w));
}

}  // namespace texkit
