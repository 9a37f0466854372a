// Radiance RGBE input, hand-written (see hdr_reader.h for why and for the conventions).
#include "io/hdr_reader.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string_view>
#include <vector>

#include "io/image_io_detail.h"

namespace texkit::detail {
namespace {

// A file read forward through a 64 KiB buffer, with tell/seek by absolute offset.
class ByteFile {
public:
    explicit ByteFile(std::FILE* f) : m_f(f), m_buf(size_t(1) << 16) {}
    ByteFile(const ByteFile&) = delete;
    ByteFile& operator=(const ByteFile&) = delete;
    ~ByteFile() {
        if (m_f) std::fclose(m_f);
    }

    // n bytes into dst; false at the end of the file (dst then partly written).
    bool read(unsigned char* dst, size_t n) {
        while (n > 0) {
            if (m_at == m_end && !refill()) return false;
            const size_t k = std::min(n, m_end - m_at);
            std::memcpy(dst, m_buf.data() + m_at, k);
            m_at += k;
            dst += k;
            n -= k;
        }
        return true;
    }
    int64_t tell() const { return m_base + int64_t(m_at); }
    bool seek(int64_t offset) {
        m_at = m_end = 0;
        m_base = offset;
        return std::fseek(m_f, long(offset), SEEK_SET) == 0;
    }

private:
    bool refill() {
        m_base += int64_t(m_end);
        m_at = 0;
        m_end = std::fread(m_buf.data(), 1, m_buf.size(), m_f);
        return m_end > 0;
    }

    std::FILE* m_f;
    std::vector<unsigned char> m_buf;
    size_t m_at = 0, m_end = 0;  // the unread bytes are m_buf[m_at, m_end)
    int64_t m_base = 0;          // file offset of m_buf[0]
};

struct HdrHeader {
    int width = 0, height = 0, orientation = 1;
    std::optional<float> gamma, exposure;  // as OIIO stores them (oiio:Gamma rounded)
    int64_t data_offset = 0;               // first byte of scanline 0
};

// OIIO's fgets on the header: at most 128 bytes, up to and including the first '\n'.
// nullopt when there is no '\n' in them (a longer line, or the end of the file: OIIO
// would then split the line or fail).
std::optional<std::string_view> next_line(std::string_view buf, size_t& at) {
    const std::string_view rest = buf.substr(std::min(at, buf.size()), 128);
    const size_t nl = rest.find('\n');
    if (nl == std::string_view::npos) return std::nullopt;
    at += nl + 1;
    return rest.substr(0, nl + 1);
}

// A plain decimal number ("2.2", ".5", "3") followed by the line's '\n', as float.
std::optional<float> plain_number(std::string_view s) {
    size_t digits = 0, i = 0, dots = 0;
    for (; i < s.size() && (std::isdigit((unsigned char)s[i]) || s[i] == '.'); ++i)
        (s[i] == '.' ? dots : digits) += 1;
    if (digits == 0 || dots > 1 || i > 32 || s.substr(i) != "\n") return std::nullopt;
    return std::strtof(std::string(s.substr(0, i)).c_str(), nullptr);
}

// One header line between the magic and the blank line: FORMAT, GAMMA and EXPOSURE as
// OIIO reads them (parse_prefix skips leading white space). False: a GAMMA/EXPOSURE
// line that is not a plain number (left to OIIO's own parser).
bool header_line(std::string_view line, bool& format, HdrHeader& h) {
    if (line == "FORMAT=32-bit_rle_rgbe\n") {
        format = true;
        return true;
    }
    while (!line.empty() && std::isspace((unsigned char)line.front()))
        line.remove_prefix(1);
    if (line.starts_with("GAMMA=")) {
        const auto v = plain_number(line.substr(6));
        if (!v || *v <= 0) return false;
        // OIIO 2.4: g = 1 / GAMMA rounded to hundredths (2.2, not 2.19998).
        float g = float(1.0 / double(*v));
        g = std::round(float(100.0 * g)) / 100.0f;
        if (!(g >= 0.01f && g < 9.9f)) return false;  // "Gamma%.2g" stays a plain number
        h.gamma = g;
    } else if (line.starts_with("EXPOSURE=")) {
        const auto v = plain_number(line.substr(9));
        if (!v) return false;
        h.exposure = *v;
    }
    return true;
}

// The resolution line "SA N SA N" (S a sign, A an axis): OIIO's eight orders, height =
// the first number, width = the second. False for anything else.
bool resolution_line(std::string_view s, HdrHeader& h) {
    auto blank = [&s] {
        while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    };
    auto axis = [&s](std::string& out) {
        if (s.size() < 2 || (s[0] != '-' && s[0] != '+') || (s[1] != 'X' && s[1] != 'Y'))
            return false;
        out += s.substr(0, 2);
        s.remove_prefix(2);
        return true;
    };
    auto number = [&s](int& out) {
        size_t i = 0;
        while (i < s.size() && std::isdigit((unsigned char)s[i])) ++i;
        if (i == 0 || i > 9) return false;
        out = std::atoi(std::string(s.substr(0, i)).c_str());
        s.remove_prefix(i);
        return true;
    };
    std::string axes;
    blank();
    if (!axis(axes)) return false;
    blank();
    if (!number(h.height)) return false;
    blank();
    if (!axis(axes)) return false;
    blank();
    if (!number(h.width)) return false;
    blank();
    if (s != "\n") return false;
    static const char* kOrders[8] = {"-Y+X", "-Y-X", "+Y-X", "+Y+X",
                                     "+X-Y", "+X+Y", "-X+Y", "-X-Y"};
    for (int i = 0; i < 8; ++i)
        if (axes == kOrders[i]) {
            h.orientation = i + 1;
            return true;
        }
    return false;
}

// The header as OIIO 2.4 reads it (its 100-line safety limit included); nullopt for
// what this reader leaves to OIIO (hdr_reader.h). `buf`: the file's first bytes.
std::optional<HdrHeader> parse_header(std::string_view buf) {
    HdrHeader h;
    size_t at = 0;
    auto line = next_line(buf, at);
    if (!line || !line->starts_with("#?")) return std::nullopt;
    bool format = false;
    for (int n = 0;; ++n) {
        if (n == 100 || !(line = next_line(buf, at))) return std::nullopt;
        if (*line == "\n") break;
        if (!header_line(*line, format, h)) return std::nullopt;
    }
    if (!format || !(line = next_line(buf, at)) || !resolution_line(*line, h))
        return std::nullopt;
    h.data_offset = int64_t(at);
    return h;
}

// The fewest bytes a scanline of width w can take: flat 4 w, or RLE 4 + four planes of
// 2-byte runs of at most 127.
int64_t min_scanline_bytes(int w) {
    const int64_t flat = 4 * int64_t(w);
    if (w < 8 || w > 0x7fff) return flat;
    return std::min(flat, 4 + 4 * 2 * ((int64_t(w) + 126) / 127));
}

// m * 2^(e - 136) for e = 0..255 (e = 0: black): powers of two, so every m * table[e]
// is exact in float, as OIIO's own table gives.
const std::array<float, 256>& exponent_table() {
    static const std::array<float, 256> t = [] {
        std::array<float, 256> v{};
        for (int e = 1; e < 256; ++e) v[size_t(e)] = std::ldexp(1.0f, e - 136);
        return v;
    }();
    return t;
}

class HdrReader final : public ImageReader {
public:
    HdrReader(ImageInfo info, std::FILE* f, int64_t data_offset)
        : m_info(std::move(info)),
          m_file(f),
          m_offsets{data_offset},
          m_planes(4 * size_t(m_info.width)) {
        m_file.seek(data_offset);
    }

    const ImageInfo& info() const override { return m_info; }

    Status read_rows(int y0, int y1, ImageView dst) override {
        if (y0 < 0 || y1 > m_info.height || y0 > y1 || dst.width != m_info.width ||
            dst.channels != 3 || dst.height < y1 - y0)
            return {ErrorCode::Internal, "read_rows: bad row range or destination"};
        if (Status s = position(y0, y1); !s) return s;
        for (int y = y0; y < y1; ++y)
            if (Status s = next_scanline(y1, dst.row(y - y0)); !s) return s;
        return {};
    }

    // The rows as float (read_rows), then converted to `type` in one pass.
    Status read_rows_native(int y0, int y1, PixelType type, void* dst) override {
        if (y0 < 0 || y1 > m_info.height || y0 > y1 || type == PixelType::Auto)
            return {ErrorCode::Internal, "read_rows_native: bad row range"};
        std::vector<float> rows(size_t(y1 - y0) * 3 * size_t(m_info.width));
        if (Status s = read_rows(y0, y1, ImageView(rows.data(), m_info.width, y1 - y0, 3));
            !s)
            return s;
        store_floats_as(type, rows.data(), rows.size(), dst);
        return {};
    }

    Status seek(int subimage, int miplevel) override {
        return seek_single_image(m_info.path, subimage, miplevel);
    }

private:
    // Makes scanline y0 the next one decoded: from the nearest remembered scanline
    // offset at or before it (RLE scanlines can only be found by decoding).
    Status position(int y0, int y1) {
        if (m_next == y0) return {};
        m_next = std::min(y0, int(m_offsets.size()) - 1);
        if (!m_file.seek(m_offsets[size_t(m_next)])) return error(y0, y1, "cannot seek");
        std::vector<float> skip(3 * size_t(m_info.width));
        while (m_next < y0)
            if (Status s = next_scanline(y1, skip.data()); !s) return s;
        return {};
    }

    // Decodes scanline m_next into out (3 floats a pixel) and advances.
    Status next_scanline(int y1, float* out) {
        const int y = m_next;
        if (const char* why = decode(out))
            return error(y, y1, "scanline " + std::to_string(y) + ": " + why);
        ++m_next;
        if (size_t(m_next) == m_offsets.size()) m_offsets.push_back(m_file.tell());
        return {};
    }

    // One scanline as OIIO's RGBE_ReadPixels_RLE decides it; nullptr or what failed.
    const char* decode(float* out) {
        const int w = m_info.width;
        unsigned char* p = m_planes.data();
        if (w < 8 || w > 0x7fff) return flat(p, 0, w, out);
        if (!m_file.read(p, 4)) return "unexpected end of file";
        if (p[0] != 2 || p[1] != 2 || (p[2] & 0x80)) return flat(p, 1, w, out);
        if ((int(p[2]) << 8 | p[3]) != w) return "wrong scanline width in its RLE header";
        for (int c = 0; c < 4; ++c)
            if (const char* why = rle_plane(p + size_t(c) * size_t(w), w)) return why;
        const auto& t = exponent_table();
        for (int x = 0; x < w; ++x) {
            const float f = t[p[3 * w + x]];
            out[3 * x + 0] = float(p[x]) * f;
            out[3 * x + 1] = float(p[w + x]) * f;
            out[3 * x + 2] = float(p[2 * w + x]) * f;
        }
        return nullptr;
    }

    // A flat scanline whose first `have` pixels are already in p (4 bytes each).
    const char* flat(unsigned char* p, int have, int w, float* out) {
        if (!m_file.read(p + 4 * have, 4 * size_t(w - have)))
            return "unexpected end of file";
        const auto& t = exponent_table();
        for (int x = 0; x < w; ++x) {
            const unsigned char* q = p + 4 * x;
            const float f = t[q[3]];
            out[3 * x + 0] = float(q[0]) * f;
            out[3 * x + 1] = float(q[1]) * f;
            out[3 * x + 2] = float(q[2]) * f;
        }
        return nullptr;
    }

    // One channel plane of w bytes: runs (count > 128: count - 128 copies of the next
    // byte) and literals (count bytes); a count of 0 or past the plane's end is corrupt.
    const char* rle_plane(unsigned char* p, int w) {
        for (int x = 0; x < w;) {
            unsigned char b[2];
            if (!m_file.read(b, 2)) return "unexpected end of file";
            const bool run = b[0] > 128;
            const int count = run ? b[0] - 128 : b[0];
            if (count == 0 || count > w - x) return "bad run length (corrupt file?)";
            if (run) {
                std::memset(p + x, b[1], size_t(count));
            } else {
                p[x] = b[1];
                if (count > 1 && !m_file.read(p + x + 1, size_t(count - 1)))
                    return "unexpected end of file";
            }
            x += count;
        }
        return nullptr;
    }

    Status error(int y0, int y1, const std::string& what) const {
        return rows_error(m_info.path, y0, y1, what);
    }

    ImageInfo m_info;
    ByteFile m_file;
    int m_next = 0;                  // the scanline the file is positioned at
    std::vector<int64_t> m_offsets;  // file offsets of scanlines 0..m_next (decoded so far)
    std::vector<unsigned char> m_planes;  // one scanline's RGBE bytes
};

// The Spec OIIO 2.4's hdr plugin gives the header.
oiio_module::Spec hdr_spec(const HdrHeader& h) {
    oiio_module::Spec spec;
    spec.width = h.width;
    spec.height = h.height;
    spec.nchannels = 3;
    spec.format = oiio_module::BaseType::Float;
    spec.channel_names = {"R", "G", "B"};
    std::string cs = "linear";
    if (h.gamma && *h.gamma != 1.0f) {
        char b[32];
        std::snprintf(b, sizeof b, "Gamma%.2g", double(*h.gamma));
        cs = b;
    }
    set_attr(spec, "oiio:ColorSpace", cs);
    if (h.gamma) set_attr(spec, "oiio:Gamma", *h.gamma);
    if (h.exposure) set_attr(spec, "hdr:exposure", *h.exposure);
    set_attr(spec, "Orientation", h.orientation);
    return spec;
}

}  // namespace

Result<std::unique_ptr<ImageReader>> open_native_hdr(const std::string& path,
                                                     const ReadLimits& limits) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return std::unique_ptr<ImageReader>();  // OIIO names the error
    // 101 lines of at most 128 bytes: the most of the file OIIO's header parser reads.
    std::string head(16384, '\0');
    head.resize(std::fread(head.data(), 1, head.size(), f));
    const auto h = parse_header(head);
    const oiio_module::Spec spec = h ? hdr_spec(*h) : oiio_module::Spec{};
    Status limit = h ? check_spec_limits(path, spec, limits) : Status{};
    if (!h || !limit) {
        std::fclose(f);
        if (!limit) return limit.error();
        return std::unique_ptr<ImageReader>();
    }
    // A file too short for its header's size is truncated (and would otherwise make a
    // caller allocate for pixels the file cannot hold).
    std::fseek(f, 0, SEEK_END);
    const int64_t have = int64_t(std::ftell(f)) - h->data_offset;
    const int64_t need = int64_t(h->height) * min_scanline_bytes(h->width);
    if (have < need) {
        std::fclose(f);
        return Error{ErrorCode::InputUnreadable,
                     path + ": truncated Radiance HDR file (" + std::to_string(h->width) +
                         "x" + std::to_string(h->height) + " needs at least " +
                         std::to_string(need) + " bytes of pixels, it has " +
                         std::to_string(std::max<int64_t>(have, 0)) + ")"};
    }
    ImageInfo info;
    fill_image_info(spec, path, "hdr", info);
    auto r = std::make_unique<HdrReader>(std::move(info), f, h->data_offset);
    return std::unique_ptr<ImageReader>(std::move(r));
}

}  // namespace texkit::detail
