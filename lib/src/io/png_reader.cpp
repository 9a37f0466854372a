// Plain 8-bit PNG rows through libspng (see png_reader.h). libspng inflates and
// unfilters a row at a time (progressive decoding), so a strip costs one row buffer.
// Rows are decoded in order; a request for an earlier row restarts the decoder.
// Truncated or corrupt data (including a bad CRC on IDAT) is InputUnreadable naming
// the rows, never a partly grey image.
#include "io/png_reader.h"

#include <spng.h>

#include <array>
#include <cstdio>
#include <string>
#include <vector>

namespace texkit::detail {
namespace {

class SpngRows final : public ImageReader {
public:
    explicit SpngRows(std::unique_ptr<ImageReader> oiio) : m_oiio(std::move(oiio)) {}
    ~SpngRows() override { close(); }

    // Opens the decoder at row 0; false when the file is not a plain 8-bit PNG.
    bool start() {
        close();
        const ImageInfo& info = m_oiio->info();
        m_file = std::fopen(info.path.c_str(), "rb");
        m_ctx = spng_ctx_new(0);
        if (!m_file || !m_ctx || spng_set_png_file(m_ctx, m_file) != 0) return false;
        spng_ihdr h{};
        if (spng_get_ihdr(m_ctx, &h) != 0 || h.bit_depth != 8 || h.interlace_method != 0)
            return false;
        const int n = h.color_type == SPNG_COLOR_TYPE_GRAYSCALE         ? 1
                      : h.color_type == SPNG_COLOR_TYPE_GRAYSCALE_ALPHA ? 2
                      : h.color_type == SPNG_COLOR_TYPE_TRUECOLOR       ? 3
                      : h.color_type == SPNG_COLOR_TYPE_TRUECOLOR_ALPHA ? 4
                                                                        : 0;
        if (n == 0 || n != info.channels || int(h.width) != info.width ||
            int(h.height) != info.height)
            return false;
        // SPNG_FMT_PNG: the stored samples as they are (no tRNS expansion, no gamma).
        if (spng_decode_image(m_ctx, nullptr, 0, SPNG_FMT_PNG, SPNG_DECODE_PROGRESSIVE) !=
            0)
            return false;
        m_row.resize(size_t(info.width) * size_t(n));
        m_next = 0;
        return true;
    }

    const ImageInfo& info() const override { return m_oiio->info(); }

    Status read_rows(int y0, int y1, ImageView dst) override {
        const ImageInfo& info = m_oiio->info();
        if (y0 < 0 || y1 > info.height || y0 > y1 || dst.width != info.width ||
            dst.channels != info.channels || dst.height < y1 - y0)
            return {ErrorCode::Internal, "read_rows: bad row range or destination"};
        if (y0 < m_next && !start()) return error(y0, y1, "cannot restart the decoder");
        static const auto table = [] {
            std::array<float, 256> t{};
            for (int v = 0; v < 256; ++v) t[size_t(v)] = float(v) * (1.0f / 255.0f);
            return t;
        }();
        for (; m_next < y1; ++m_next) {
            const int rv = spng_decode_row(m_ctx, m_row.data(), m_row.size());
            if (rv != 0 && !(rv == SPNG_EOI && m_next == info.height - 1))
                return error(y0, y1, spng_strerror(rv));
            if (m_next < y0) continue;
            float* out = dst.row(m_next - y0);
            for (size_t i = 0; i < m_row.size(); ++i) out[i] = table[m_row[i]];
        }
        return {};
    }

    Status read_rows_native(int y0, int y1, PixelType type, void* dst) override {
        return m_oiio->read_rows_native(y0, y1, type, dst);
    }
    Status seek(int subimage, int miplevel) override {
        return m_oiio->seek(subimage, miplevel);  // a PNG has one; OIIO reports the error
    }

    // The OIIO reader back (after a failed start()).
    std::unique_ptr<ImageReader> release() {
        close();
        return std::move(m_oiio);
    }

private:
    void close() {
        if (m_ctx) spng_ctx_free(m_ctx);
        if (m_file) std::fclose(m_file);
        m_ctx = nullptr;
        m_file = nullptr;
    }
    Status error(int y0, int y1, const char* what) const {
        return {ErrorCode::InputUnreadable,
                m_oiio->info().path + ": cannot read rows " + std::to_string(y0) + "-" +
                    std::to_string(y1 - 1) + " (truncated or corrupt file?): " + what};
    }

    std::unique_ptr<ImageReader> m_oiio;
    std::FILE* m_file = nullptr;
    spng_ctx* m_ctx = nullptr;
    std::vector<uint8_t> m_row;
    int m_next = 0;  // the next row the decoder returns
};

}  // namespace

std::unique_ptr<ImageReader> with_fast_png_rows(std::unique_ptr<ImageReader> oiio) {
    const ImageInfo& info = oiio->info();
    if (info.format != "png" || info.bits_per_sample != 8 || info.is_float) return oiio;
    auto fast = std::make_unique<SpngRows>(std::move(oiio));
    if (fast->start()) return fast;
    return fast->release();
}

}  // namespace texkit::detail
