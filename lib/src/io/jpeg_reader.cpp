// JPEG input through TurboJPEG (see jpeg_reader.h).
#include "io/jpeg_reader.h"

#include <array>
#include <cstdio>
#include <cstring>
#include <optional>
#include <vector>

#include "io/image_io_detail.h"
#include "io/jpeg_api.h"

namespace texkit::detail {
namespace {

using oiio_module::Attribute;

std::optional<std::vector<unsigned char>> slurp(const std::string& path) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return std::nullopt;
    std::vector<unsigned char> b;
    unsigned char buf[1 << 16];
    for (size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;)
        b.insert(b.end(), buf, buf + n);
    std::fclose(f);
    return b;
}

// The markers from SOI to SOS: true when every one is of the plain kind (see
// jpeg_reader.h); *units gets the JFIF density unit (1: per inch, 2: per cm).
bool plain_markers(const std::vector<unsigned char>& b, int* units) {
    size_t at = 2;
    while (at + 4 <= b.size()) {
        if (b[at] != 0xff) return false;
        const int m = b[at + 1];
        if (m == 0xda) return true;  // SOS
        const size_t len = size_t(b[at + 2]) << 8 | b[at + 3];
        if (len < 2 || at + 2 + len > b.size()) return false;
        const unsigned char* d = b.data() + at + 4;
        if (m == 0xe0) {
            if (len < 16 || std::memcmp(d, "JFIF\0", 5) != 0) return false;
            *units = d[7];
        } else if (!(m == 0xdb || m == 0xc4 || m == 0xdd || m == 0xcc || m == 0xc0 ||
                     m == 0xc1 || m == 0xc2)) {
            return false;
        }
        at += 2 + len;
    }
    return false;
}

class TurboJpegReader final : public ImageReader {
public:
    TurboJpegReader(ImageInfo info, std::vector<unsigned char> file)
        : m_info(std::move(info)), m_file(std::move(file)) {}

    const ImageInfo& info() const override { return m_info; }

    Status read_rows(int y0, int y1, ImageView dst) override {
        if (y0 < 0 || y1 > m_info.height || y0 > y1 || dst.width != m_info.width ||
            dst.channels != m_info.channels || dst.height < y1 - y0)
            return {ErrorCode::Internal, "read_rows: bad row range or destination"};
        if (Status s = decode(y0, y1); !s) return s;
        static const auto table = [] {
            std::array<float, 256> t{};
            for (int v = 0; v < 256; ++v) t[size_t(v)] = float(v) * (1.0f / 255.0f);
            return t;
        }();
        const size_t n = size_t(m_info.width) * size_t(m_info.channels);
        for (int y = y0; y < y1; ++y) {
            const unsigned char* row = m_pixels.data() + size_t(y) * n;
            float* out = dst.row(y - y0);
            for (size_t i = 0; i < n; ++i) out[i] = table[row[i]];
        }
        return {};
    }

    Status read_rows_native(int y0, int y1, PixelType type, void* dst) override {
        if (y0 < 0 || y1 > m_info.height || y0 > y1 || type == PixelType::Auto)
            return {ErrorCode::Internal, "read_rows_native: bad row range"};
        if (Status s = decode(y0, y1); !s) return s;
        const size_t n = size_t(m_info.width) * size_t(m_info.channels);
        if (type == PixelType::UInt8) {
            std::memcpy(dst, m_pixels.data() + size_t(y0) * n, size_t(y1 - y0) * n);
            return {};
        }
        std::vector<float> f(n);
        for (int y = y0; y < y1; ++y) {
            const unsigned char* row = m_pixels.data() + size_t(y) * n;
            for (size_t i = 0; i < n; ++i) f[i] = float(row[i]) * (1.0f / 255.0f);
            store_floats_as(
                type, f.data(), n,
                static_cast<char*>(dst) + size_t(y - y0) * n * pixel_type_size(type));
        }
        return {};
    }

    Status seek(int subimage, int miplevel) override {
        return seek_single_image(m_info.path, subimage, miplevel);
    }

private:
    Status decode(int y0, int y1) {
        if (!m_pixels.empty()) return {};
        const JpegApi& tjapi = *jpeg_api(nullptr);  // loaded by open_native_jpeg
        tjhandle tj = tjapi.InitDecompress();
        if (!tj) return error(y0, y1, "cannot start libjpeg-turbo");
        const int n = m_info.channels;
        m_pixels.resize(size_t(m_info.width) * size_t(m_info.height) * size_t(n));
        const int rv = tjapi.Decompress2(
            tj, m_file.data(), (unsigned long)m_file.size(), m_pixels.data(), m_info.width,
            0, m_info.height, n == 1 ? TJPF_GRAY : TJPF_RGB, TJFLAG_STOPONWARNING);
        const std::string why = rv != 0 ? tjapi.GetErrorStr2(tj) : "";
        tjapi.Destroy(tj);
        if (rv != 0) {
            m_pixels.clear();
            return error(y0, y1, why.c_str());
        }
        m_file = {};  // the compressed bytes are no longer needed
        return {};
    }

    Status error(int y0, int y1, const char* what) const {
        return rows_error(m_info.path, y0, y1, what);
    }

    ImageInfo m_info;
    std::vector<unsigned char> m_file, m_pixels;
};

}  // namespace

Result<std::unique_ptr<ImageReader>> open_native_jpeg(const std::string& path,
                                                      const ReadLimits& limits) {
    auto file = slurp(path);
    int units = 0;
    if (!file || !plain_markers(*file, &units)) return std::unique_ptr<ImageReader>();
    std::string why;
    const JpegApi* tjapi = jpeg_api(&why);
    if (!tjapi) return Error{ErrorCode::UnsupportedInput, path + ": " + why};
    tjhandle tj = tjapi->InitDecompress();
    if (!tj) return std::unique_ptr<ImageReader>();
    int w = 0, h = 0, sub = 0, cs = 0;
    const int rv = tjapi->DecompressHeader3(tj, file->data(), (unsigned long)file->size(),
                                            &w, &h, &sub, &cs);
    tjapi->Destroy(tj);
    // CMYK/YCCK (OIIO converts those itself) and what the header check refuses: OIIO.
    if (rv != 0 || !(cs == TJCS_GRAY || cs == TJCS_YCbCr || cs == TJCS_RGB))
        return std::unique_ptr<ImageReader>();
    oiio_module::Spec spec;
    spec.width = w;
    spec.height = h;
    spec.nchannels = cs == TJCS_GRAY ? 1 : 3;
    spec.format = oiio_module::BaseType::UInt8;
    spec.channel_names = spec.nchannels == 1 ? std::vector<std::string>{"Y"}
                                             : std::vector<std::string>{"R", "G", "B"};
    auto str = [&spec](const char* name, std::string v) {
        spec.attributes.push_back(Attribute{Attribute::Kind::String, name, std::move(v)});
    };
    str("oiio:ColorSpace", "sRGB");
    if (spec.nchannels == 3) {
        // OIIO names 4:2:0, 4:2:2, 4:4:4 and 4:1:1 (luma sampling 2x2, 2x1, 1x1, 4x1).
        const char* s = sub == TJSAMP_420   ? "4:2:0"
                        : sub == TJSAMP_422 ? "4:2:2"
                        : sub == TJSAMP_444 ? "4:4:4"
                        : sub == TJSAMP_411 ? "4:1:1"
                                            : nullptr;
        if (!s) return std::unique_ptr<ImageReader>();
        str("jpeg:subsampling", s);
    }
    if (units == 1) {  // dots per inch; OIIO adds X/YResolution (floats) and "in"
        str("ResolutionUnit", "in");
    } else if (units != 0) {
        return std::unique_ptr<ImageReader>();  // per cm: OIIO's naming not matched here
    }
    if (Status s = check_spec_limits(path, spec, limits); !s) return s;
    ImageInfo info;
    fill_image_info(spec, path, "jpeg", info);
    return std::unique_ptr<ImageReader>(
        std::make_unique<TurboJpegReader>(std::move(info), std::move(*file)));
}

}  // namespace texkit::detail
