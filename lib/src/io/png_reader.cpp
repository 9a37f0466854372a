// PNG input through libspng (see png_reader.h). libspng inflates and unfilters a row
// at a time (progressive decoding), so a strip costs one row buffer; interlaced files
// (rare for textures) are decoded whole at the first read. Rows are decoded in order;
// a request for an earlier row restarts the decoder. Truncated or corrupt data
// (including a bad CRC on IDAT) is InputUnreadable naming the rows, never a partly
// grey image.
#include "io/png_reader.h"

#include <libdeflate.h>
#include <spng.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "core/util.h"
#include "io/image_io_detail.h"

namespace texkit::detail {
namespace {

using oiio_module::Attribute;

// How libspng is asked to decode a file so that the samples are what OIIO's libpng
// settings (png_set_expand, host byte order) give.
struct DecodeFormat {
    int fmt = SPNG_FMT_PNG;
    int flags = 0;
    int channels = 0;
    int bytes = 1;  // per sample
};

std::optional<DecodeFormat> decode_format(const spng_ihdr& h, bool trns) {
    DecodeFormat d;
    const bool b16 = h.bit_depth == 16;
    d.bytes = b16 ? 2 : 1;
    switch (h.color_type) {
    case SPNG_COLOR_TYPE_GRAYSCALE:
        d.channels = trns ? 2 : 1;
        d.fmt = trns ? (b16 ? SPNG_FMT_GA16 : SPNG_FMT_GA8)
                     : (b16 ? SPNG_FMT_PNG : SPNG_FMT_G8);
        break;
    case SPNG_COLOR_TYPE_TRUECOLOR:
        d.channels = trns ? 4 : 3;
        d.fmt = trns ? (b16 ? SPNG_FMT_RGBA16 : SPNG_FMT_RGBA8) : SPNG_FMT_PNG;
        break;
    case SPNG_COLOR_TYPE_INDEXED:
        d.channels = trns ? 4 : 3;
        d.bytes = 1;
        d.fmt = trns ? SPNG_FMT_RGBA8 : SPNG_FMT_RGB8;
        break;
    case SPNG_COLOR_TYPE_GRAYSCALE_ALPHA: d.channels = 2; break;
    case SPNG_COLOR_TYPE_TRUECOLOR_ALPHA: d.channels = 4; break;
    default: return std::nullopt;
    }
    if (trns) d.flags = SPNG_DECODE_TRNS;
    return d;
}

class SpngReader final : public ImageReader {
public:
    SpngReader(ImageInfo info, DecodeFormat d, std::unique_ptr<ImageReader> oiio)
        : m_info(std::move(info)), m_d(d), m_oiio(std::move(oiio)) {}
    ~SpngReader() override { close(); }

    // Opens the decoder at row 0; false when the file is not what open() saw.
    bool start() {
        close();
        m_file = std::fopen(m_info.path.c_str(), "rb");
        m_ctx = spng_ctx_new(0);
        if (!m_file || !m_ctx || spng_set_png_file(m_ctx, m_file) != 0) return false;
        spng_ihdr h{};
        if (spng_get_ihdr(m_ctx, &h) != 0 || int(h.width) != m_info.width ||
            int(h.height) != m_info.height)
            return false;
        m_interlaced = h.interlace_method != 0;
        m_row.resize(size_t(m_info.width) * size_t(m_d.channels) * size_t(m_d.bytes));
        m_next = 0;
        if (m_interlaced) return true;  // decoded whole by the first read_rows
        return spng_decode_image(m_ctx, nullptr, 0, m_d.fmt,
                                 m_d.flags | SPNG_DECODE_PROGRESSIVE) == 0;
    }

    const ImageInfo& info() const override { return m_info; }

    Status read_rows(int y0, int y1, ImageView dst) override {
        if (y0 < 0 || y1 > m_info.height || y0 > y1 || dst.width != m_info.width ||
            dst.channels != m_info.channels || dst.height < y1 - y0)
            return {ErrorCode::Internal, "read_rows: bad row range or destination"};
        return decode_rows(y0, y1, [&](int y) { to_float(dst.row(y - y0)); });
    }

    Status read_rows_native(int y0, int y1, PixelType type, void* dst) override {
        if (m_oiio) return m_oiio->read_rows_native(y0, y1, type, dst);
        if (y0 < 0 || y1 > m_info.height || y0 > y1 || type == PixelType::Auto)
            return {ErrorCode::Internal, "read_rows_native: bad row range"};
        const size_t n = size_t(m_info.width) * size_t(m_d.channels);
        std::vector<float> f(n);
        return decode_rows(y0, y1, [&](int y) {
            char* out =
                static_cast<char*>(dst) + size_t(y - y0) * n * pixel_type_size(type);
            store_native(type, out, f);
        });
    }

    Status seek(int subimage, int miplevel) override {
        if (m_oiio) return m_oiio->seek(subimage, miplevel);
        return seek_single_image(m_info.path, subimage, miplevel);
    }

    // The wrapped OIIO reader back (after a failed start()).
    std::unique_ptr<ImageReader> release() {
        close();
        return std::move(m_oiio);
    }

private:
    // Decodes rows up to y1, calling emit(y) with m_row holding row y for y >= y0.
    template <class Emit>
    Status decode_rows(int y0, int y1, Emit emit) {
        if (y0 == y1) return {};
        if (y0 < m_next && !start()) return error(y0, y1, "cannot restart the decoder");
        if (m_interlaced) {
            if (Status s = decode_whole(y0, y1); !s) return s;
            for (int y = y0; y < y1; ++y) {
                std::memcpy(m_row.data(), m_whole.data() + size_t(y) * m_row.size(),
                            m_row.size());
                emit(y);
            }
            return {};
        }
        for (; m_next < y1; ++m_next) {
            const int rv = spng_decode_row(m_ctx, m_row.data(), m_row.size());
            if (rv != 0 && !(rv == SPNG_EOI && m_next == m_info.height - 1))
                return error(y0, y1, spng_strerror(rv));
            if (m_next >= y0) emit(m_next);
        }
        return {};
    }

    Status decode_whole(int y0, int y1) {
        if (!m_whole.empty()) return {};
        m_whole.resize(m_row.size() * size_t(m_info.height));
        const int rv =
            spng_decode_image(m_ctx, m_whole.data(), m_whole.size(), m_d.fmt, m_d.flags);
        if (rv != 0) {
            m_whole.clear();
            return error(y0, y1, spng_strerror(rv));
        }
        return {};
    }

    void to_float(float* out) const {
        static const auto table = [] {
            std::array<float, 256> t{};
            for (int v = 0; v < 256; ++v) t[size_t(v)] = float(v) * (1.0f / 255.0f);
            return t;
        }();
        const size_t n = size_t(m_info.width) * size_t(m_d.channels);
        if (m_d.bytes == 1) {
            for (size_t i = 0; i < n; ++i) out[i] = table[m_row[i]];
            return;
        }
        for (size_t i = 0; i < n; ++i) {
            uint16_t v;
            std::memcpy(&v, m_row.data() + 2 * i, 2);  // host order (libspng)
            out[i] = float(v) * (1.0f / 65535.0f);
        }
    }

    // m_row in `type`: the stored integers as they are, others from float
    // (store_floats_as).
    void store_native(PixelType type, char* out, std::vector<float>& f) const {
        const size_t n = f.size();
        if ((type == PixelType::UInt8 && m_d.bytes == 1) ||
            (type == PixelType::UInt16 && m_d.bytes == 2)) {
            std::memcpy(out, m_row.data(), n * size_t(m_d.bytes));
            return;
        }
        to_float(f.data());
        store_floats_as(type, f.data(), n, out);
    }

    void close() {
        if (m_ctx) spng_ctx_free(m_ctx);
        if (m_file) std::fclose(m_file);
        m_ctx = nullptr;
        m_file = nullptr;
        m_whole.clear();
    }
    Status error(int y0, int y1, const char* what) const {
        return rows_error(m_info.path, y0, y1, what);
    }

    ImageInfo m_info;
    DecodeFormat m_d;
    std::unique_ptr<ImageReader> m_oiio;  // the OIIO reader wrapped, or null (native)
    std::FILE* m_file = nullptr;
    spng_ctx* m_ctx = nullptr;
    bool m_interlaced = false;
    std::vector<uint8_t> m_row, m_whole;
    int m_next = 0;  // the next row the decoder returns
};

// ---------------------------------------------------------------------------------
// The header chunks, before the first IDAT, as OIIO's plugin describes them.

uint32_t be32(const unsigned char* p) {
    return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3];
}

struct PngHeader {
    spng_ihdr ihdr{};
    bool trns = false, srgb = false, gama = false, phys = false;
    uint32_t gamma = 0;                                     // gAMA: gamma * 100000
    int phys_unit = 0;                                      // pHYs unit: 1 metre, 0 none
    std::string date_time;                                  // tIME, as OIIO formats it
    std::vector<std::pair<std::string, std::string>> text;  // tEXt, in file order
};

// Chunks OIIO's description does not depend on beyond what PngHeader holds.
bool is_plain_chunk(const char* t) {
    static const char* kPlain[] = {"PLTE", "cHRM", "iCCP", "oFFs", "bKGD", "sBIT"};
    for (const char* p : kPlain)
        if (std::memcmp(t, p, 4) == 0) return true;
    return false;
}

// Reads the chunks up to the first IDAT; nullopt when the file is anything the
// native path does not describe exactly like OIIO (then OIIO reads it).
std::optional<PngHeader> scan_header(const std::string& path) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return std::nullopt;
    PngHeader h;
    std::optional<PngHeader> result;
    unsigned char sig[8];
    bool ok =
        std::fread(sig, 1, 8, f) == 8 && std::memcmp(sig, "\x89PNG\r\n\x1a\n", 8) == 0;
    bool seen_ihdr = false;
    std::vector<unsigned char> data;
    while (ok) {
        unsigned char hd[8];
        if (std::fread(hd, 1, 8, f) != 8) break;
        const uint32_t len = be32(hd);
        const char* type = reinterpret_cast<const char*>(hd + 4);
        if (std::memcmp(type, "IDAT", 4) == 0) {
            if (seen_ihdr) result = h;
            break;
        }
        if (len > (1u << 20)) break;  // an oversized header chunk: OIIO's call
        data.resize(len + 4);
        if (std::fread(data.data(), 1, data.size(), f) != data.size()) break;
        const uint32_t crc = be32(data.data() + len);
        const std::string chunk(type, 4);
        // Chunks whose contents count must be intact (libpng would drop or refuse them).
        if (crc != libdeflate_crc32(libdeflate_crc32(0, hd + 4, 4), data.data(), len))
            break;
        const unsigned char* d = data.data();
        if (chunk == "IHDR" && len == 13 && !seen_ihdr) {
            seen_ihdr = true;
            h.ihdr.width = be32(d);
            h.ihdr.height = be32(d + 4);
            h.ihdr.bit_depth = d[8];
            h.ihdr.color_type = d[9];
            h.ihdr.interlace_method = d[12];
        } else if (chunk == "tRNS") {
            h.trns = true;
        } else if (chunk == "sRGB" && len == 1) {
            h.srgb = true;
        } else if (chunk == "gAMA" && len == 4) {
            h.gama = true;
            h.gamma = be32(d);
        } else if (chunk == "pHYs" && len == 9) {
            h.phys = true;
            h.phys_unit = d[8];
        } else if (chunk == "tIME" && len == 7) {
            char s[40];
            std::snprintf(s, sizeof s, "%4d:%02d:%02d %02d:%02d:%02d",
                          int(d[0]) << 8 | d[1], d[2], d[3], d[4], d[5], d[6]);
            h.date_time = s;
        } else if (chunk == "tEXt") {
            const auto* nul = static_cast<const unsigned char*>(std::memchr(d, 0, len));
            if (!nul || nul == d) break;
            h.text.emplace_back(std::string(d, nul), std::string(nul + 1, d + len));
        } else if (!is_plain_chunk(type)) {
            break;  // zTXt, iTXt, eXIf, unknown: OIIO's description
        }
    }
    std::fclose(f);
    return result;
}

// OIIO's colour-space tag for the header: sRGB unless a gAMA without sRGB says
// otherwise (1/gamma rounded to hundredths: "linear" at 1, else "Gamma%.2g");
// nullopt for a gamma whose %.2g form might not be OIIO's (not a tenth).
std::optional<std::string> colorspace_tag(const PngHeader& h) {
    if (h.srgb || !h.gama) return std::string("sRGB");
    if (h.gamma == 0) return std::nullopt;
    const float g = std::round(100.0f * float(100000.0 / h.gamma)) / 100.0f;
    if (g == 1.0f) return std::string("linear");
    const float tenths = g * 10.0f;
    if (g <= 0.0f || g >= 10.0f || tenths != std::round(tenths)) return std::nullopt;
    char s[32];
    std::snprintf(s, sizeof s, "Gamma%.2g", double(g));
    return std::string(s);
}

// The spec OIIO 2.4's PNG plugin gives this header (see png_reader.h).
std::optional<oiio_module::Spec> oiio_spec(const PngHeader& h, const DecodeFormat& d) {
    oiio_module::Spec s;
    s.width = int(h.ihdr.width);
    s.height = int(h.ihdr.height);
    s.nchannels = d.channels;
    s.format = d.bytes == 2 ? oiio_module::BaseType::UInt16 : oiio_module::BaseType::UInt8;
    static const char* kNames[4][4] = {
        {"Y"}, {"Y", "A"}, {"R", "G", "B"}, {"R", "G", "B", "A"}};
    s.channel_names.assign(kNames[d.channels - 1], kNames[d.channels - 1] + d.channels);
    s.alpha_channel = d.channels == 2 ? 1 : d.channels == 4 ? 3 : -1;
    const auto cs = colorspace_tag(h);
    if (!cs) return std::nullopt;
    auto set = [&s](const std::string& name, const std::string& v) {
        for (Attribute& a : s.attributes)
            if (a.name == name) {
                a = Attribute{Attribute::Kind::String, name, v};
                return;
            }
        s.attributes.push_back(Attribute{Attribute::Kind::String, name, v});
    };
    set("oiio:ColorSpace", *cs);
    if (!h.date_time.empty()) set("DateTime", h.date_time);
    for (const auto& [key, value] : h.text) {
        const std::string k = lower(key);
        set(k == "description" ? "ImageDescription"
            : k == "author"    ? "Artist"
            : k == "title"     ? "DocumentName"
                               : key,
            value);
    }
    if (h.phys) set("ResolutionUnit", h.phys_unit == 1 ? "inch" : "none");
    s.attributes.push_back(
        Attribute{Attribute::Kind::Int, "oiio:UnassociatedAlpha", {}, 1});
    return s;
}

}  // namespace

Result<std::unique_ptr<ImageReader>> open_native_png(const std::string& path,
                                                     const ReadLimits& limits) {
    const auto header = scan_header(path);
    if (!header) return std::unique_ptr<ImageReader>();
    const auto d = decode_format(header->ihdr, header->trns);
    if (!d) return std::unique_ptr<ImageReader>();
    const auto spec = oiio_spec(*header, *d);
    if (!spec) return std::unique_ptr<ImageReader>();
    if (Status s = check_spec_limits(path, *spec, limits); !s) return s;
    ImageInfo info;
    fill_image_info(*spec, path, "png", info);
    auto r = std::make_unique<SpngReader>(std::move(info), *d, nullptr);
    // libspng checks the header itself (bit depth against colour type, sizes, ...);
    // what it refuses is left to OIIO, for OIIO's error message.
    if (!r->start()) return std::unique_ptr<ImageReader>();
    return std::unique_ptr<ImageReader>(std::move(r));
}

std::unique_ptr<ImageReader> with_fast_png_rows(std::unique_ptr<ImageReader> oiio) {
    const ImageInfo& info = oiio->info();
    if (info.format != "png" || info.bits_per_sample != 8 || info.is_float) return oiio;
    const auto header = scan_header(info.path);
    if (!header || header->ihdr.bit_depth != 8 || header->ihdr.interlace_method != 0 ||
        header->ihdr.color_type == SPNG_COLOR_TYPE_INDEXED || header->trns)
        return oiio;
    const auto d = decode_format(header->ihdr, false);
    if (!d || d->channels != info.channels) return oiio;
    ImageInfo copy = info;
    auto fast = std::make_unique<SpngReader>(std::move(copy), *d, std::move(oiio));
    if (fast->start()) return fast;
    return fast->release();
}

}  // namespace texkit::detail
