// StreamingMipWriter over the OpenEXR API (OIIO's EXR writer wants levels in order,
// which forces a whole level to be held; OpenEXR itself takes tiles of any level in
// any order with RANDOM_Y line order).
#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfCompression.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfThreading.h>
#include <OpenEXR/ImfTileDescription.h>
#include <OpenEXR/ImfTiledOutputFile.h>

#include <algorithm>
#include <mutex>
#include <thread>
#include <vector>

#include "core/util.h"
#include "io/exr_util.h"
#include "texkit/io/io.h"

namespace texkit {
namespace {

class ExrStreamingMipWriter final : public StreamingMipWriter {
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
            if (rows_written[size_t(l)] != out->levelHeight(l))
                return {ErrorCode::Internal,
                        path + ": level " + std::to_string(l) + " has " +
                            std::to_string(rows_written[size_t(l)]) + " of " +
                            std::to_string(out->levelHeight(l)) +
                            " rows; the file would declare a level it does not hold"};
        try {
            out.reset();  // closes the file, writing the tile offset table
        } catch (const std::exception& e) {
            return {ErrorCode::OutputError, path + ": write failed: " + e.what()};
        }
        return file->commit();
    }
};

}  // namespace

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
    if (Status s = check_output_path(path); !s) return s;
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
    auto w = std::make_unique<ExrStreamingMipWriter>();
    w->path = path;
    w->channels = channels;
    w->half_channels = pt == Imf::HALF;
    static const char* rgba[] = {"R", "G", "B", "A"};
    for (int c = 0; c < channels; ++c) {
        std::string n;
        if (opt.channel_names.size() == size_t(channels))
            n = opt.channel_names[size_t(c)];
        else if (channels == 1)
            n = "Y";
        else if (channels == 2)
            n = c == 0 ? "Y" : "A";
        else
            n = c < 4 ? rgba[c] : "channel" + std::to_string(c);
        w->names.push_back(n);
    }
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
