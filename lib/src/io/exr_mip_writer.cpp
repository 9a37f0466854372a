// StreamingMipWriter for OpenEXR (TIFF: tiff_tile_writer.cpp). Tiles of any level may be
// written in any order (line order RANDOM_Y), so no level is ever held whole.
//
// none / zip / zips / rle / piz / pxr24: OpenEXR's Core C API (io/exr_core.h): each tile
// row's tiles are converted, laid out and compressed in parallel on the Executor, then
// written in tile order. zip / zips are deflated by us (io/deflate.h, libdeflate,
// decoded by OpenEXR as ordinary ZIP); rle, piz and pxr24 by the Core API's own
// compressors (exr_encoding_run). b44 and dwa: the C++ API (ImfStreamingMipWriter).
#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfCompression.h>
#include <OpenEXR/ImfEnvmapAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfThreading.h>
#include <OpenEXR/ImfTileDescription.h>
#include <OpenEXR/ImfTiledOutputFile.h>

#include <algorithm>
#include <mutex>
#include <thread>
#include <vector>

#include "core/util.h"
#include "io/deflate.h"
#include "io/exr_core.h"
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

// b44, b44a, dwaa, dwab: OpenEXR's C++ library, which compresses a writeTiles call on
// its own pool. OpenEXR 3.1.5's Core API has no DWA compressor and its B44 one writes
// wrong pixels (measured: every texel of a 200x120 chain off by up to 1.0).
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

class CoreStreamingMipWriter final : public StreamingMipWriter {
public:
    CoreStreamingMipWriter(const Executor& exec) : m_exec(exec) {}

    Status open(const std::string& path, int width, int height,
                const std::vector<std::string>& names, exr_pixel_type_t type,
                exr_compression_t comp, const TextureWriteOptions& opt) {
        m_path = path;
        m_zip = comp == EXR_COMPRESSION_ZIP || comp == EXR_COMPRESSION_ZIPS;
        m_height = height;
        m_file = std::make_unique<AtomicFile>(path);
        detail::ExrCoreWriter::Layout L;
        L.width = width;
        L.height = height;
        L.tiled = true;
        L.tile_w = opt.tile_width;
        L.tile_h = opt.tile_height;
        L.levels = opt.mipmapped ? EXR_TILE_MIPMAP_LEVELS : EXR_TILE_ONE_LEVEL;
        L.order = EXR_LINEORDER_RANDOM_Y;
        L.compression = comp;
        L.type = type;
        if (Status s = m_w.open(m_file->temp_path(), path, L, names); !s) return s;
        if (opt.mipmapped)
            if (Status s = m_w.set_string("textureformat", "Plain Texture"); !s) return s;
        // oiio:ColorSpace too: OIIO reads it back from the header ("Raw" for data).
        for (const auto& [k, v] : opt.attributes)
            if (Status s = m_w.set_string(k.c_str(), v); !s) return s;
        if (Status s = m_w.write_header(); !s) return s;
        m_rows_written.assign(size_t(m_w.levels_x()), 0);
        return {};
    }

    int levels() const override { return m_w.levels_x(); }

    // Packs the tiles of one tile row in parallel, then writes them left to right.
    // Cost: one pass over the rows plus the codec (deflate: ~30-60 MB/s of raw data
    // per core).
    Status write_rows(int level, int y0, ConstImageView rows) override {
        const auto& L = m_w.layout();
        if (y0 % L.tile_h != 0 || rows.channels != m_w.channels())
            return {ErrorCode::Internal, "write_rows: rows not tile-aligned"};
        const int ntx = (rows.width + L.tile_w - 1) / L.tile_w, ty = y0 / L.tile_h;
        m_packed.resize(size_t(ntx));
        m_status.assign(size_t(ntx), Status{});
        m_exec.parallel_for(0, size_t(ntx), 1, [&](size_t t0, size_t t1) {
            std::vector<uint8_t> raw, scratch;
            for (size_t t = t0; t < t1; ++t) {
                const int x0 = int(t) * L.tile_w, w = std::min(L.tile_w, rows.width - x0);
                detail::pack_rows(rows.row(0) + size_t(x0) * size_t(rows.channels),
                                  rows.row_stride, w, rows.height, m_w.order(), L.type,
                                  &raw);
                if (m_zip)
                    detail::exr_zip_pack(raw.data(), raw.size(), detail::kDeflateLevel,
                                         m_packed[t], scratch);
                else
                    m_status[t] =
                        m_w.encode_tile(int(t), ty, level, level, raw, &m_packed[t]);
            }
        });
        for (int tx = 0; tx < ntx; ++tx) {
            if (!m_status[size_t(tx)]) return m_status[size_t(tx)];
            if (Status s = m_w.write_tile(tx, ty, level, level, m_packed[size_t(tx)]); !s)
                return s;
        }
        m_rows_written[size_t(level)] += rows.height;
        return {};
    }

    // The file declares every level of its chain (MIPMAP_LEVELS) or one (ONE_LEVEL):
    // each must be whole before the file is published.
    Status commit() override {
        for (int l = 0; l < m_w.levels_x(); ++l)
            if (Status s = check_level_complete(m_path, l, m_rows_written[size_t(l)],
                                                std::max(1, m_height >> l));
                !s)
                return s;
        if (Status s = m_w.finish(); !s) return s;
        return m_file->commit();
    }

private:
    const Executor& m_exec;
    std::unique_ptr<AtomicFile> m_file;
    detail::ExrCoreWriter m_w;  // declared after m_file: closed before it is removed
    std::string m_path;
    bool m_zip = true;
    int m_height = 0;
    std::vector<int> m_rows_written;  // per level: commit refuses a level left incomplete
    std::vector<std::vector<uint8_t>> m_packed;  // per tile of the current tile row
    std::vector<Status> m_status;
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
Status detail::write_latlong_exr_cpp(
    const std::string& file, ConstImageView img, const std::vector<std::string>& names,
    bool full, exr_compression_t compression,
    const std::vector<std::pair<std::string, std::string>>& attrs) {
    try {
        Imf::Header header(img.width, img.height);
        header.compression() = Imf::Compression(int(compression));
        const Imf::PixelType pt = full ? Imf::FLOAT : Imf::HALF;
        for (const auto& n : names) header.channels().insert(n, Imf::Channel(pt));
        header.insert("envmap", Imf::EnvmapAttribute(Imf::ENVMAP_LATLONG));
        for (const auto& [k, v] : attrs) header.insert(k, Imf::StringAttribute(v));
        std::vector<Imath::half> halfbuf;
        Imf::FrameBuffer fb;
        const size_t C = size_t(img.channels);
        if (full) {
            for (size_t c = 0; c < C; ++c)
                fb.insert(names[c],
                          Imf::Slice(Imf::FLOAT, (char*)(img.data + c), sizeof(float) * C,
                                     sizeof(float) * img.row_stride));
        } else {
            halfbuf.resize(img.pixel_count() * C);
            for (int y = 0; y < img.height; ++y) {
                const float* r = img.row(y);
                Imath::half* d = halfbuf.data() + size_t(y) * size_t(img.width) * C;
                for (size_t i = 0; i < size_t(img.width) * C; ++i) d[i] = Imath::half(r[i]);
            }
            for (size_t c = 0; c < C; ++c)
                fb.insert(names[c],
                          Imf::Slice(Imf::HALF, (char*)(halfbuf.data() + c),
                                     sizeof(Imath::half) * C,
                                     sizeof(Imath::half) * C * size_t(img.width)));
        }
        Imf::OutputFile out(file.c_str(), header);
        out.setFrameBuffer(fb);
        out.writePixels(img.height);
    } catch (const std::exception& e) {
        return {ErrorCode::OutputError, "write failed: " + std::string(e.what())};
    }
    return {};
}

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
        return Error{ErrorCode::InvalidArgument, "unknown OpenEXR compression '" +
                                                     opt.compression + "' (" +
                                                     detail::exr_compression_names() + ")"};
    exr_pixel_type_t pt;
    switch (opt.type) {
    case PixelType::Float: pt = EXR_PIXEL_FLOAT; break;
    case PixelType::Half:
    case PixelType::Auto: pt = EXR_PIXEL_HALF; break;
    default:
        return Error{ErrorCode::InvalidArgument,
                     path + ": OpenEXR stores half or float, not " +
                         std::string(to_string(opt.type))};
    }
    if (*comp != EXR_COMPRESSION_B44 && *comp != EXR_COMPRESSION_B44A &&
        *comp != EXR_COMPRESSION_DWAA && *comp != EXR_COMPRESSION_DWAB) {
        auto w = std::make_unique<CoreStreamingMipWriter>(exec);
        if (Status s = w->open(path, width, height, exr_channel_names(channels, opt), pt,
                               *comp, opt);
            !s)
            return s;
        return std::unique_ptr<StreamingMipWriter>(std::move(w));
    }
    auto w = std::make_unique<ImfStreamingMipWriter>();
    w->path = path;
    w->channels = channels;
    w->half_channels = pt == EXR_PIXEL_HALF;
    w->names = exr_channel_names(channels, opt);
    try {
        Imf::Header header(width, height);
        header.compression() = Imf::Compression(*comp);  // the same values as the Core enum
        header.lineOrder() = Imf::RANDOM_Y;
        header.setTileDescription(Imf::TileDescription(
            unsigned(opt.tile_width), unsigned(opt.tile_height),
            opt.mipmapped ? Imf::MIPMAP_LEVELS : Imf::ONE_LEVEL, Imf::ROUND_DOWN));
        for (const auto& n : w->names)
            header.channels().insert(n, Imf::Channel(Imf::PixelType(pt)));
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
