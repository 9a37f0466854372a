// StreamingMipWriter for OpenEXR (TIFF: tiff_tile_writer.cpp). Tiles of any level may be
// written in any order (line order RANDOM_Y), so no level is ever held whole.
//
// none / zip / zips: the Core C API (openexr.h) takes chunks we packed ourselves: each
// tile row's tiles are converted, laid out and deflated in parallel on the Executor
// (io/deflate.h), then written in tile order. The other codecs (piz, pxr24, b44, dwa,
// rle) go through the C++ API, which compresses a writeTiles call on OpenEXR's pool.
#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfCompression.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfThreading.h>
#include <OpenEXR/ImfTileDescription.h>
#include <OpenEXR/ImfTiledOutputFile.h>
#include <OpenEXR/openexr.h>

#include <algorithm>
#include <cstring>
#include <mutex>
#include <numeric>
#include <thread>
#include <vector>

#include "core/util.h"
#include "io/deflate.h"
#include "io/exr_util.h"
#include "io/streaming_writer.h"
#include "io/tiff_tile_writer.h"
#include "texkit/io/io.h"

namespace texkit {
namespace {

// A level with fewer rows written than it declares is an internal error: publishing it
// would give readers a file whose missing tiles fail or read as garbage.
Status check_level_complete(const std::string& path, int level, int rows, int height) {
    if (rows == height) return {};
    return {ErrorCode::Internal,
            path + ": level " + std::to_string(level) + " has " + std::to_string(rows) +
                " of " + std::to_string(height) +
                " rows; the file would declare a level it does not hold"};
}

class ImfStreamingMipWriter final : public StreamingMipWriter {
public:
    std::unique_ptr<AtomicFile> file;
    std::unique_ptr<Imf::TiledOutputFile> out;
    std::vector<std::string> names;
    std::string path;
    int channels = 0;
    bool half_channels = true;
    std::vector<Imath::half> halfbuf;
    std::vector<int> rows_written;  // per level: commit refuses a level left incomplete

    int levels() const override { return out->numLevels(); }

    Status write_rows(int level, int y0, ConstImageView rows) override {
        try {
            const int tw = int(out->tileXSize()), th = int(out->tileYSize());
            if (y0 % th != 0 || rows.width != out->levelWidth(level))
                return {ErrorCode::Internal, "write_rows: rows not tile-aligned"};
            // OpenEXR writes only slices of the channel's own type: convert to half
            // here when the file stores half (round to nearest even, Imath's rule).
            const char* data = reinterpret_cast<const char*>(rows.data);
            size_t elem = sizeof(float), ys = sizeof(float) * rows.row_stride;
            if (half_channels) {
                const size_t n = size_t(rows.width) * size_t(channels);
                halfbuf.resize(n * size_t(rows.height));
                for (int y = 0; y < rows.height; ++y) {
                    const float* src = rows.row(y);
                    Imath::half* dst = halfbuf.data() + size_t(y) * n;
                    for (size_t i = 0; i < n; ++i) dst[i] = Imath::half(src[i]);
                }
                data = reinterpret_cast<const char*>(halfbuf.data());
                elem = sizeof(Imath::half);
                ys = elem * n;
            }
            const size_t xs = elem * size_t(channels);
            // The slice addresses pixel (x, y) of the level at base + x*xs + y*ys.
            char* base = const_cast<char*>(data) - ptrdiff_t(size_t(y0) * ys);
            Imf::FrameBuffer fb;
            for (int c = 0; c < channels; ++c)
                fb.insert(names[size_t(c)],
                          Imf::Slice(half_channels ? Imf::HALF : Imf::FLOAT,
                                     base + size_t(c) * elem, xs, ys));
            out->setFrameBuffer(fb);
            const int tx1 = (rows.width + tw - 1) / tw - 1;
            const int ty = y0 / th;
            out->writeTiles(0, tx1, ty, ty, level);
            rows_written[size_t(level)] += rows.height;
        } catch (const std::exception& e) {
            return {ErrorCode::OutputError, path + ": write failed: " + e.what()};
        }
        return {};
    }

    // The file declares every level of its chain (MIPMAP_LEVELS) or one (ONE_LEVEL):
    // each must be whole before the file is published.
    Status commit() override {
        for (int l = 0; l < out->numLevels(); ++l)
            if (Status s = check_level_complete(path, l, rows_written[size_t(l)],
                                                out->levelHeight(l));
                !s)
                return s;
        try {
            out.reset();  // closes the file, writing the tile offset table
        } catch (const std::exception& e) {
            return {ErrorCode::OutputError, path + ": write failed: " + e.what()};
        }
        return file->commit();
    }
};

// Captures the Core library's last error message for the one-line error.
void exr_error_handler(exr_const_context_t ctxt, exr_result_t code, const char* msg) {
    void* user = nullptr;
    if (exr_get_user_data(ctxt, &user) == EXR_ERR_SUCCESS && user)
        *static_cast<std::string*>(user) =
            std::string(exr_get_error_code_as_string(code)) + ": " + msg;
}

class CoreStreamingMipWriter final : public StreamingMipWriter {
public:
    CoreStreamingMipWriter(const Executor& exec) : m_exec(exec) {}
    ~CoreStreamingMipWriter() override {
        if (m_ctx) exr_finish(&m_ctx);  // an abandoned file: the AtomicFile removes it
    }

    Status open(const std::string& path, int width, int height,
                const std::vector<std::string>& names, bool half, bool zip,
                const TextureWriteOptions& opt) {
        m_path = path;
        m_half = half;
        m_zip = zip;
        m_channels = int(names.size());
        m_tw = opt.tile_width;
        m_th = opt.tile_height;
        m_height = height;
        // A chunk stores channels in name order: m_order[k] is the k-th stored channel.
        m_order.resize(names.size());
        std::iota(m_order.begin(), m_order.end(), 0);
        std::sort(m_order.begin(), m_order.end(),
                  [&](int a, int b) { return names[size_t(a)] < names[size_t(b)]; });
        m_file = std::make_unique<AtomicFile>(path);
        exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
        init.error_handler_fn = exr_error_handler;
        init.user_data = &m_error;
        int part = 0;
        const auto mode = opt.mipmapped ? EXR_TILE_MIPMAP_LEVELS : EXR_TILE_ONE_LEVEL;
        const auto ptype = half ? EXR_PIXEL_HALF : EXR_PIXEL_FLOAT;
        const auto comp = !zip                                       ? EXR_COMPRESSION_NONE
                          : detail::lower(opt.compression) == "zips" ? EXR_COMPRESSION_ZIPS
                                                                     : EXR_COMPRESSION_ZIP;
        bool ok = exr_start_write(&m_ctx, m_file->temp_path().c_str(),
                                  EXR_WRITE_FILE_DIRECTLY, &init) == EXR_ERR_SUCCESS &&
                  exr_add_part(m_ctx, nullptr, EXR_STORAGE_TILED, &part) == 0 &&
                  exr_initialize_required_attr_simple(m_ctx, 0, width, height, comp) == 0 &&
                  exr_set_tile_descriptor(m_ctx, 0, uint32_t(m_tw), uint32_t(m_th), mode,
                                          EXR_TILE_ROUND_DOWN) == 0 &&
                  exr_set_lineorder(m_ctx, 0, EXR_LINEORDER_RANDOM_Y) == 0;
        // pLinear = 0, as the C++ API's Channel() writes it.
        for (const auto& n : names)
            ok = ok && exr_add_channel(m_ctx, 0, n.c_str(), ptype,
                                       EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1) == 0;
        if (ok && opt.mipmapped)
            ok = exr_attr_set_string(m_ctx, 0, "textureformat", "Plain Texture") == 0;
        // oiio:ColorSpace too: OIIO reads it back from the header ("Raw" for data).
        for (const auto& [k, v] : opt.attributes)
            if (ok) ok = exr_attr_set_string(m_ctx, 0, k.c_str(), v.c_str()) == 0;
        ok = ok && exr_write_header(m_ctx) == 0 &&
             exr_get_tile_levels(m_ctx, 0, &m_levels, nullptr) == 0;
        m_rows_written.assign(size_t(std::max(m_levels, 0)), 0);
        if (!ok) return {ErrorCode::OutputError, path + ": cannot create: " + m_error};
        return {};
    }

    int levels() const override { return m_levels; }

    // Packs the tiles of one tile row in parallel, then writes them left to right.
    // Cost: one pass over the rows plus deflate (~30-60 MB/s of raw data per core).
    Status write_rows(int level, int y0, ConstImageView rows) override {
        if (y0 % m_th != 0 || rows.channels != m_channels)
            return {ErrorCode::Internal, "write_rows: rows not tile-aligned"};
        const int ntx = (rows.width + m_tw - 1) / m_tw;
        m_packed.resize(size_t(ntx));
        m_exec.parallel_for(0, size_t(ntx), 1, [&](size_t t0, size_t t1) {
            std::vector<uint8_t> raw, scratch;
            for (size_t t = t0; t < t1; ++t) pack_tile(rows, int(t), raw, scratch);
        });
        for (int tx = 0; tx < ntx; ++tx) {
            const auto& b = m_packed[size_t(tx)];
            if (exr_write_tile_chunk(m_ctx, 0, tx, y0 / m_th, level, level, b.data(),
                                     b.size()) != EXR_ERR_SUCCESS)
                return {ErrorCode::OutputError, m_path + ": write failed: " + m_error};
        }
        m_rows_written[size_t(level)] += rows.height;
        return {};
    }

    Status commit() override {
        for (int l = 0; l < m_levels; ++l)
            if (Status s = check_level_complete(m_path, l, m_rows_written[size_t(l)],
                                                std::max(1, m_height >> l));
                !s)
                return s;
        const exr_result_t rv = exr_finish(&m_ctx);  // writes the chunk offset table
        m_ctx = nullptr;
        if (rv != EXR_ERR_SUCCESS)
            return {ErrorCode::OutputError, m_path + ": write failed: " + m_error};
        return m_file->commit();
    }

private:
    // Tile tx of the row in OpenEXR's chunk layout (per scanline, each channel's run of
    // little-endian samples in name order; halfs round to nearest even), then packed.
    void pack_tile(ConstImageView rows, int tx, std::vector<uint8_t>& raw,
                   std::vector<uint8_t>& scratch) {
        const int x0 = tx * m_tw, w = std::min(m_tw, rows.width - x0);
        const size_t elem = m_half ? 2 : 4, run = size_t(w) * elem;
        raw.resize(run * size_t(m_channels) * size_t(rows.height));
        uint8_t* dst = raw.data();
        for (int y = 0; y < rows.height; ++y) {
            const float* src = rows.row(y) + size_t(x0) * size_t(m_channels);
            for (int c : m_order) {
                if (m_half) {
                    for (int x = 0; x < w; ++x) {
                        const uint16_t h =
                            Imath::half(src[size_t(x) * m_channels + c]).bits();
                        std::memcpy(dst + size_t(x) * 2, &h, 2);
                    }
                } else {
                    for (int x = 0; x < w; ++x)
                        std::memcpy(dst + size_t(x) * 4, &src[size_t(x) * m_channels + c],
                                    4);
                }
                dst += run;
            }
        }
        auto& out = m_packed[size_t(tx)];
        if (m_zip)
            detail::exr_zip_pack(raw.data(), raw.size(), detail::kDeflateLevel, out,
                                 scratch);
        else
            out = raw;
    }

    const Executor& m_exec;
    std::unique_ptr<AtomicFile> m_file;
    exr_context_t m_ctx = nullptr;
    std::string m_path, m_error;
    bool m_half = true, m_zip = true;
    int m_channels = 0, m_tw = 64, m_th = 64, m_levels = 1, m_height = 0;
    std::vector<int> m_rows_written;  // per level: commit refuses a level left incomplete
    std::vector<int> m_order;
    std::vector<std::vector<uint8_t>> m_packed;  // per tile of the current tile row
};

std::vector<std::string> exr_channel_names(int channels, const TextureWriteOptions& opt) {
    static const char* rgba[] = {"R", "G", "B", "A"};
    std::vector<std::string> names;
    for (int c = 0; c < channels; ++c) {
        if (opt.channel_names.size() == size_t(channels))
            names.push_back(opt.channel_names[size_t(c)]);
        else if (channels == 1)
            names.push_back("Y");
        else if (channels == 2)
            names.push_back(c == 0 ? "Y" : "A");
        else
            names.push_back(c < 4 ? rgba[c] : "channel" + std::to_string(c));
    }
    return names;
}

}  // namespace

bool detail::streaming_mips_supported(const std::string& path,
                                      const TextureWriteOptions& options) {
    if (detail::ends_with_ci(path, ".tif") || detail::ends_with_ci(path, ".tiff"))
        return detail::tiff_streaming_supported(options);
    return detail::ends_with_ci(path, ".exr");
}

// The public interface stays OpenEXR only, compressing on one thread (texkit/io/io.h);
// make_texture uses detail::create_streaming_mip_writer for TIFF and parallel codecs.
int detail::exr_threads(int threads) {
    const int n =
        threads <= 0 ? int(std::max(1u, std::thread::hardware_concurrency())) : threads;
    if (n <= 1) return 0;
    static std::mutex m;  // setGlobalThreadCount is not safe against itself
    std::lock_guard<std::mutex> lock(m);
    if (Imf::globalThreadCount() < n) Imf::setGlobalThreadCount(n);
    return n;
}

bool supports_streaming_mips(const std::string& path) {
    return detail::ends_with_ci(path, ".exr");
}

Result<std::unique_ptr<StreamingMipWriter>> StreamingMipWriter::create(
    const std::string& path, int width, int height, int channels,
    const TextureWriteOptions& opt) {
    if (!supports_streaming_mips(path))
        return Error{ErrorCode::InvalidArgument,
                     path + ": streaming mip output is OpenEXR only"};
    static const Executor serial(1);  // one thread: runs inline, holds no pool
    return detail::create_streaming_mip_writer(path, width, height, channels, opt, serial);
}

Result<std::unique_ptr<StreamingMipWriter>> detail::create_streaming_mip_writer(
    const std::string& path, int width, int height, int channels,
    const TextureWriteOptions& opt, const Executor& exec) {
    if (!detail::streaming_mips_supported(path, opt))
        return Error{ErrorCode::InvalidArgument,
                     path + ": streaming mip output is OpenEXR or zip/uncompressed TIFF"};
    if (Status s = check_output_path(path); !s) return s;
    if (!detail::ends_with_ci(path, ".exr"))
        return detail::create_tiff_mip_writer(path, width, height, channels, opt, exec);
    auto comp = detail::exr_compression(opt.compression);
    if (!comp)
        return Error{ErrorCode::InvalidArgument,
                     "unknown OpenEXR compression '" + opt.compression +
                         "' (none, rle, zips, zip, piz, pxr24, b44, b44a, dwaa, dwab)"};
    Imf::PixelType pt;
    switch (opt.type) {
    case PixelType::Float: pt = Imf::FLOAT; break;
    case PixelType::Half:
    case PixelType::Auto: pt = Imf::HALF; break;
    default:
        return Error{ErrorCode::InvalidArgument,
                     path + ": OpenEXR stores half or float, not " +
                         std::string(to_string(opt.type))};
    }
    const std::vector<std::string> names = exr_channel_names(channels, opt);
    if (*comp == Imf::NO_COMPRESSION || *comp == Imf::ZIP_COMPRESSION ||
        *comp == Imf::ZIPS_COMPRESSION) {
        auto w = std::make_unique<CoreStreamingMipWriter>(exec);
        if (Status s = w->open(path, width, height, names, pt == Imf::HALF,
                               *comp != Imf::NO_COMPRESSION, opt);
            !s)
            return s;
        return std::unique_ptr<StreamingMipWriter>(std::move(w));
    }
    auto w = std::make_unique<ImfStreamingMipWriter>();
    w->path = path;
    w->channels = channels;
    w->half_channels = pt == Imf::HALF;
    w->names = names;
    try {
        Imf::Header header(width, height);
        header.compression() = *comp;
        header.lineOrder() = Imf::RANDOM_Y;
        header.setTileDescription(Imf::TileDescription(
            unsigned(opt.tile_width), unsigned(opt.tile_height),
            opt.mipmapped ? Imf::MIPMAP_LEVELS : Imf::ONE_LEVEL, Imf::ROUND_DOWN));
        for (const auto& n : w->names) header.channels().insert(n, Imf::Channel(pt));
        if (opt.mipmapped)
            header.insert("textureformat", Imf::StringAttribute("Plain Texture"));
        // oiio:ColorSpace too: OIIO reads it back from the header ("Raw" for data).
        for (const auto& [k, v] : opt.attributes) header.insert(k, Imf::StringAttribute(v));
        w->file = std::make_unique<AtomicFile>(path);
        // OpenEXR compresses the tiles of one writeTiles call on its own thread pool,
        // as many threads as the job's Executor has (opt.threads).
        w->out = std::make_unique<Imf::TiledOutputFile>(
            w->file->temp_path().c_str(), header, detail::exr_threads(opt.threads));
        w->rows_written.assign(size_t(w->out->numLevels()), 0);
    } catch (const std::exception& e) {
        return Error{ErrorCode::OutputError, path + ": cannot create: " + e.what()};
    }
    return std::unique_ptr<StreamingMipWriter>(std::move(w));
}

}  // namespace texkit
