// Streaming tiled, mip-mapped TIFF through libtiff's raw-tile writes: the file OIIO's
// TIFF writer makes (one directory per level, level 0 first, maketx's "Plain Texture"
// and wrap-mode tags, the predictor OIIO uses with deflate: 2 for integers, 3 for
// floats), but the tiles are converted, predicted and deflated by us, in parallel on the
// Executor, and handed to libtiff already compressed.
//
// TIFF needs each directory's tiles while that directory is current, and levels
// 1.. arrive interleaved with level 0. Level 0 tiles go straight into the file; the
// compressed tiles of levels 1.. are appended to a spill file beside the output (a
// temporary in the interrupt-cleanup registry, removed when the writer dies) and
// copied into their directories at commit. Memory: one tile row of compressed tiles,
// whatever the image size; disk: the spill holds about a third of the output.
#include "io/tiff_tile_writer.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <vector>

#include "core/util.h"
#include "io/deflate.h"
#include "io/tiff_api.h"
#include "texkit/mip/mipmap.h"

namespace texkit::detail {
namespace {

int tiff_error_handler(TIFF*, void* user, const char* module, const char* fmt, va_list ap) {
    char buf[512];
    std::vsnprintf(buf, sizeof buf, fmt, ap);
    *static_cast<std::string*>(user) =
        std::string(module ? module : "libtiff") + ": " + buf;
    return 1;  // handled: libtiff prints nothing
}
int tiff_warning_handler(TIFF*, void*, const char*, const char*, va_list) {
    return 1;
}

struct SpilledTile {
    uint64_t offset = 0, size = 0;
    bool written = false;
};

class TiffMipWriter final : public StreamingMipWriter {
public:
    explicit TiffMipWriter(const Executor& exec) : m_exec(exec) {}
    ~TiffMipWriter() override {
        if (m_tif) m_api->Close(m_tif);
        if (m_spill) std::fclose(m_spill);
    }

    Status open(const std::string& path, int width, int height, int channels,
                const TextureWriteOptions& opt);
    int levels() const override { return int(m_sizes.size()); }
    Status write_rows(int level, int y0, ConstImageView rows) override;
    Status commit() override;

private:
    void pack_tile(ConstImageView rows, int tx, std::vector<uint8_t>& raw,
                   std::vector<uint8_t>& scratch, std::vector<uint8_t>& out) const;
    bool set_tags(int level);
    Status fail(const std::string& what) const {
        return {ErrorCode::OutputError,
                m_path + ": " + what + (m_error.empty() ? "" : ": " + m_error)};
    }

    const Executor& m_exec;
    const TiffApi* m_api = nullptr;  // set by open()
    std::string m_path, m_error;
    std::unique_ptr<AtomicFile> m_file, m_spill_file;
    TIFF* m_tif = nullptr;
    std::FILE* m_spill = nullptr;
    uint64_t m_spill_size = 0;
    TextureWriteOptions m_opt;
    int m_channels = 0, m_tw = 64, m_th = 64;
    int m_bytes = 1;  // per sample: 1, 2 (uint16) or 4 (float; half is stored as float)
    bool m_float = false, m_zip = true, m_srgb = false;
    std::vector<LevelSize> m_sizes;
    std::vector<std::vector<SpilledTile>> m_tiles;  // per level, tile index ty*ntx+tx
    std::vector<std::vector<uint8_t>> m_packed;     // per tile of the current tile row
};

Status TiffMipWriter::open(const std::string& path, int width, int height, int channels,
                           const TextureWriteOptions& opt) {
    m_path = path;
    m_opt = opt;
    std::string why;
    m_api = tiff_api(&why);
    if (!m_api) return {ErrorCode::OutputError, path + ": " + why};
    m_channels = channels;
    m_tw = opt.tile_width;
    m_th = opt.tile_height;
    const PixelType t = opt.type == PixelType::Auto ? PixelType::Float : opt.type;
    m_bytes = t == PixelType::UInt8 ? 1 : t == PixelType::UInt16 ? 2 : 4;
    m_float = m_bytes == 4;
    m_zip = lower(opt.compression) != "none";
    for (const auto& [k, v] : opt.attributes)
        if (k == "oiio:ColorSpace") m_srgb = lower(v) == "srgb";
    const int nlev = opt.mipmapped ? mip_level_count(width, height) : 1;
    for (int l = 0; l < nlev; ++l) {
        const LevelSize s = mip_level_size(width, height, l);
        m_sizes.push_back(s);
        const size_t n =
            size_t((s.width + m_tw - 1) / m_tw) * ((s.height + m_th - 1) / m_th);
        m_tiles.emplace_back(n);
    }
    m_file = std::make_unique<AtomicFile>(path);
    m_spill_file = std::make_unique<AtomicFile>(path + ".levels");
    m_spill = std::fopen(m_spill_file->temp_path().c_str(), "w+b");
    if (!m_spill) return fail("cannot create the temporary level file");
    TIFFOpenOptions* o = m_api->OpenOptionsAlloc();
    m_api->OpenOptionsSetErrorHandlerExtR(o, tiff_error_handler, &m_error);
    m_api->OpenOptionsSetWarningHandlerExtR(o, tiff_warning_handler, nullptr);
    // Classic TIFF below 4 GiB of raw pixels, BigTIFF above (as OIIO decides).
    const double raw = double(width) * height * channels * m_bytes * 4.0 / 3.0;
    m_tif = m_api->OpenExt(m_file->temp_path().c_str(), raw > 4.0e9 ? "w8" : "w", o);
    m_api->OpenOptionsFree(o);
    if (!m_tif) return fail("cannot create");
    if (m_srgb) {
        // OIIO's sRGB tag: an EXIF directory with ColorSpace = 1, written before the
        // first image directory, which points at it.
        uint64_t exif = 0;
        // (TIFFCreate*Directory return 0 on success, the other calls 1.)
        if (m_api->CreateEXIFDirectory(m_tif) != 0 ||
            !m_api->SetField(m_tif, EXIFTAG_COLORSPACE, 1) ||
            !m_api->WriteCustomDirectory(m_tif, &exif) ||
            m_api->CreateDirectory(m_tif) != 0 ||
            !m_api->SetField(m_tif, TIFFTAG_EXIFIFD, exif))
            return fail("cannot create (EXIF directory)");
    }
    if (!set_tags(0)) return fail("cannot create (tags)");
    return {};
}

// The tags of one directory, as OIIO writes them for a tiled texture level.
bool TiffMipWriter::set_tags(int level) {
    const LevelSize s = m_sizes[size_t(level)];
    const int color = m_channels >= 3 ? 3 : 1;
    bool ok = m_api->SetField(m_tif, TIFFTAG_IMAGEWIDTH, uint32_t(s.width)) &&
              m_api->SetField(m_tif, TIFFTAG_IMAGELENGTH, uint32_t(s.height)) &&
              m_api->SetField(m_tif, TIFFTAG_TILEWIDTH, uint32_t(m_tw)) &&
              m_api->SetField(m_tif, TIFFTAG_TILELENGTH, uint32_t(m_th)) &&
              m_api->SetField(m_tif, TIFFTAG_BITSPERSAMPLE, uint16_t(m_bytes * 8)) &&
              m_api->SetField(m_tif, TIFFTAG_SAMPLESPERPIXEL, uint16_t(m_channels)) &&
              m_api->SetField(m_tif, TIFFTAG_SAMPLEFORMAT,
                              m_float ? SAMPLEFORMAT_IEEEFP : SAMPLEFORMAT_UINT) &&
              m_api->SetField(m_tif, TIFFTAG_PHOTOMETRIC,
                              color == 3 ? PHOTOMETRIC_RGB : PHOTOMETRIC_MINISBLACK) &&
              m_api->SetField(m_tif, TIFFTAG_ORIENTATION, ORIENTATION_TOPLEFT) &&
              m_api->SetField(m_tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG) &&
              m_api->SetField(m_tif, TIFFTAG_COMPRESSION,
                              m_zip ? COMPRESSION_ADOBE_DEFLATE : COMPRESSION_NONE);
    if (ok && m_zip)
        ok = m_api->SetField(m_tif, TIFFTAG_PREDICTOR,
                             m_float ? PREDICTOR_FLOATINGPOINT : PREDICTOR_HORIZONTAL);
    if (ok && m_channels > color) {
        std::vector<uint16_t> extra(size_t(m_channels - color), EXTRASAMPLE_UNSPECIFIED);
        const int a = m_opt.alpha_channel - color;
        if (a >= 0 && a < int(extra.size()))
            extra[size_t(a)] =
                m_opt.alpha_premultiplied ? EXTRASAMPLE_ASSOCALPHA : EXTRASAMPLE_UNASSALPHA;
        ok = m_api->SetField(m_tif, TIFFTAG_EXTRASAMPLES, uint16_t(extra.size()),
                             extra.data());
    }
    // The caller's "DateTime" (as OIIO takes it), else now, local time (OIIO's form).
    char date[20];
    const std::time_t now = std::time(nullptr);
    std::tm tm{};
    localtime_r(&now, &tm);
    std::strftime(date, sizeof date, "%Y:%m:%d %H:%M:%S", &tm);
    std::string datetime = date;
    for (const auto& [k, v] : m_opt.attributes)
        if (k == "DateTime") datetime = v;
    ok = ok && m_api->SetField(m_tif, TIFFTAG_DATETIME, datetime.c_str());
    std::string description;
    for (const auto& [k, v] : m_opt.attributes)
        if (k == "ImageDescription") description = v;
    description = tiff_description_with_tags(description, m_opt.attributes);
    if (ok && !description.empty())
        ok = m_api->SetField(m_tif, TIFFTAG_IMAGEDESCRIPTION, description.c_str());
    for (const auto& [k, v] : m_opt.attributes) {
        if (!ok) break;
        if (k == "Software") ok = m_api->SetField(m_tif, TIFFTAG_SOFTWARE, v.c_str());
        if (k == "wrapmodes")
            ok = m_api->SetField(m_tif, TIFFTAG_PIXAR_WRAPMODES, v.c_str());
        // Carried-over input metadata (the tags OIIO's TIFF writer maps the same way).
        if (k == "Artist") ok = m_api->SetField(m_tif, TIFFTAG_ARTIST, v.c_str());
        if (k == "Copyright") ok = m_api->SetField(m_tif, TIFFTAG_COPYRIGHT, v.c_str());
        if (k == "DocumentName")
            ok = m_api->SetField(m_tif, TIFFTAG_DOCUMENTNAME, v.c_str());
    }
    if (ok && m_opt.mipmapped)
        ok = m_api->SetField(m_tif, TIFFTAG_PIXAR_TEXTUREFORMAT, "Plain Texture");
    return ok;
}

// One tile in TIFF's layout: a full tw x th tile (the part past the image edge is
// zero), samples interleaved, converted as OIIO converts float to integers
// (clamp to [0,1], scale, round half up); then the predictor and deflate.
void TiffMipWriter::pack_tile(ConstImageView rows, int tx, std::vector<uint8_t>& raw,
                              std::vector<uint8_t>& scratch,
                              std::vector<uint8_t>& out) const {
    const int x0 = tx * m_tw, w = std::min(m_tw, rows.width - x0);
    const size_t rowbytes = size_t(m_tw) * size_t(m_channels) * size_t(m_bytes);
    raw.assign(rowbytes * size_t(m_th), 0);
    const size_t n = size_t(w) * size_t(m_channels);
    for (int y = 0; y < rows.height; ++y) {
        const float* src = rows.row(y) + size_t(x0) * size_t(m_channels);
        uint8_t* dst = raw.data() + size_t(y) * rowbytes;
        if (m_bytes == 4) {
            std::memcpy(dst, src, n * 4);
        } else if (m_bytes == 2) {
            for (size_t i = 0; i < n; ++i) {
                const float v = std::clamp(src[i], 0.f, 1.f) * 65535.f + 0.5f;
                const uint16_t q = uint16_t(v == v ? v : 0.f);  // NaN -> 0
                std::memcpy(dst + 2 * i, &q, 2);
            }
        } else {
            for (size_t i = 0; i < n; ++i) {
                const float v = std::clamp(src[i], 0.f, 1.f) * 255.f + 0.5f;
                dst[i] = uint8_t(v == v ? v : 0.f);
            }
        }
    }
    if (!m_zip) {
        out = raw;
        return;
    }
    if (m_float) {
        scratch.resize(raw.size());
        tiff_float_predict(raw.data(), m_tw, m_th, m_channels, 4, scratch.data());
        zlib_compress(scratch.data(), scratch.size(), kDeflateLevel, out);
    } else {
        tiff_horizontal_predict(raw.data(), m_tw, m_th, m_channels, m_bytes);
        zlib_compress(raw.data(), raw.size(), kDeflateLevel, out);
    }
}

Status TiffMipWriter::write_rows(int level, int y0, ConstImageView rows) {
    if (level >= levels() || y0 % m_th != 0 || rows.channels != m_channels ||
        rows.width != m_sizes[size_t(level)].width)
        return {ErrorCode::Internal, "write_rows: rows not tile-aligned"};
    const int ntx = (rows.width + m_tw - 1) / m_tw, ty = y0 / m_th;
    m_packed.resize(size_t(ntx));
    m_exec.parallel_for(0, size_t(ntx), 1, [&](size_t t0, size_t t1) {
        std::vector<uint8_t> raw, scratch;
        for (size_t t = t0; t < t1; ++t) pack_tile(rows, int(t), raw, scratch, m_packed[t]);
    });
    for (int tx = 0; tx < ntx; ++tx) {
        auto& b = m_packed[size_t(tx)];
        const uint32_t index = uint32_t(ty * ntx + tx);
        SpilledTile& st = m_tiles[size_t(level)][index];
        st.written = true;
        if (level == 0) {
            if (m_api->WriteRawTile(m_tif, index, b.data(), tmsize_t(b.size())) < 0)
                return fail("write failed");
            continue;
        }
        st.offset = m_spill_size;
        st.size = b.size();
        if (std::fwrite(b.data(), 1, b.size(), m_spill) != b.size())
            return fail("write failed (temporary level file)");
        m_spill_size += b.size();
    }
    return {};
}

// Level 0's directory, then each level's tiles copied from the spill file in index
// order and its directory; then the file is closed and renamed into place.
Status TiffMipWriter::commit() {
    int last = 0;
    for (int l = 0; l < levels(); ++l) {
        const auto& t = m_tiles[size_t(l)];
        const size_t done = size_t(std::count_if(
            t.begin(), t.end(), [](const SpilledTile& s) { return s.written; }));
        if (done == 0 && l > 0) break;
        if (done != t.size())
            return {ErrorCode::Internal,
                    m_path + ": level " + std::to_string(l) + " incomplete"};
        last = l;
    }
    if (std::fflush(m_spill) != 0) return fail("write failed (temporary level file)");
    std::vector<uint8_t> buf;
    for (int l = 0; l <= last; ++l) {
        if (l > 0 && !set_tags(l)) return fail("write failed");
        for (size_t i = 0; l > 0 && i < m_tiles[size_t(l)].size(); ++i) {
            const SpilledTile& st = m_tiles[size_t(l)][i];
            buf.resize(st.size);
            if (::fseeko(m_spill, off_t(st.offset), SEEK_SET) != 0 ||
                std::fread(buf.data(), 1, buf.size(), m_spill) != buf.size())
                return fail("read failed (temporary level file)");
            if (m_api->WriteRawTile(m_tif, uint32_t(i), buf.data(), tmsize_t(buf.size())) <
                0)
                return fail("write failed");
        }
        if (!m_api->WriteDirectory(m_tif)) return fail("write failed");
    }
    m_api->Close(m_tif);
    m_tif = nullptr;
    std::fclose(m_spill);
    m_spill = nullptr;
    return m_file->commit();
}

}  // namespace

bool tiff_streaming_supported(const TextureWriteOptions& o) {
    const std::string c = lower(o.compression);
    return (c.empty() || c == "zip" || c == "deflate" || c == "none") &&
           o.tile_width % 16 == 0 && o.tile_height % 16 == 0;
}

Result<std::unique_ptr<StreamingMipWriter>> create_tiff_mip_writer(
    const std::string& path, int width, int height, int channels,
    const TextureWriteOptions& options, const Executor& exec) {
    auto w = std::make_unique<TiffMipWriter>(exec);
    if (Status s = w->open(path, width, height, channels, options); !s) return s;
    return std::unique_ptr<StreamingMipWriter>(std::move(w));
}

std::string tiff_description_with_tags(
    std::string description, const std::vector<std::pair<std::string, std::string>>& tags) {
    for (const auto& [k, v] : tags)
        if (k == "oiio:ColorSpace" || k.rfind("texkit:", 0) == 0)
            description += (description.empty() ? "" : "\n") + k + "=" + v;
    return description;
}

}  // namespace texkit::detail
