// maketx's detection flags (input_detect.h).
#include "jobs/input_detect.h"

#include <algorithm>

#include "texkit/core/pixel_stats.h"

namespace texkit::detail {
namespace {

// The input with its last channels cut (keep < inner channels), or a constant image
// (constant non-empty, the value of each kept channel).
class ReducedReader final : public ImageReader {
public:
    ReducedReader(std::unique_ptr<ImageReader> inner, ImageInfo info,
                  std::vector<float> constant)
        : m_inner(std::move(inner)),
          m_info(std::move(info)),
          m_constant(std::move(constant)) {}
    const ImageInfo& info() const override { return m_info; }

    Status read_rows(int y0, int y1, ImageView dst) override {
        const int K = m_info.channels, W = m_info.width;
        if (y0 < 0 || y1 > m_info.height || y0 >= y1 || dst.width != W ||
            dst.height < y1 - y0 || dst.channels != K)
            return {ErrorCode::Internal, "read_rows: bad row range or destination"};
        if (!m_constant.empty()) {
            for (int y = 0; y < y1 - y0; ++y)
                for (int x = 0; x < W; ++x)
                    std::copy(m_constant.begin(), m_constant.end(), dst.pixel(x, y));
            return {};
        }
        const int C = m_inner->info().channels;
        m_rows.resize(size_t(W) * size_t(y1 - y0) * size_t(C));
        ImageView all{m_rows.data(), W, y1 - y0, C, size_t(W) * size_t(C)};
        if (Status s = m_inner->read_rows(y0, y1, all); !s) return s;
        for (int y = 0; y < y1 - y0; ++y)
            for (int x = 0; x < W; ++x)
                std::copy(all.pixel(x, y), all.pixel(x, y) + K, dst.pixel(x, y));
        return {};
    }
    Status read_rows_native(int, int, PixelType, void*) override {
        return {ErrorCode::Internal, "a reduced input reads as float only"};
    }
    Status seek(int, int) override {
        return {ErrorCode::Internal, "a reduced input has one image"};
    }

private:
    std::unique_ptr<ImageReader> m_inner;
    ImageInfo m_info;
    std::vector<float> m_constant;
    std::vector<float> m_rows;
};

// Whether what was asked for can still hold after the rows seen so far.
bool still_possible(const PixelStats& s, const DetectRequest& r) {
    const bool opaque =
        r.alpha >= 0 && s.constant_channel(r.alpha) && s.first()[size_t(r.alpha)] == 1.f;
    return (r.constant && s.constant()) || (r.opaque && opaque) ||
           (r.monochrome && s.monochrome());
}

}  // namespace

Result<std::unique_ptr<ImageReader>> detect_reductions(std::unique_ptr<ImageReader> reader,
                                                       const DetectRequest& request,
                                                       const Executor& exec,
                                                       Detection* found) {
    *found = {};
    if (!request.any()) return reader;
    const ImageInfo& in = reader->info();
    const int W = in.width, H = in.height, C = in.channels;
    PixelStats stats(C);
    const int strip = std::max(1, std::min(H, 64));
    Image rows(W, strip, C);
    for (int y0 = 0; y0 < H; y0 += strip) {
        const int y1 = std::min(H, y0 + strip);
        ImageView v = rows.view().rows(0, y1 - y0);
        if (Status s = reader->read_rows(y0, y1, v); !s) return s.error();
        stats.add(v, exec);
        if (!still_possible(stats, request)) return reader;
    }
    ImageInfo info = in;
    found->constant = request.constant && stats.constant();
    // maketx: the alpha must be the last channel, and only then is it dropped.
    found->opaque = request.opaque && request.alpha == C - 1 &&
                    stats.constant_channel(request.alpha) &&
                    stats.first()[size_t(C - 1)] == 1.f;
    int keep = found->opaque ? C - 1 : C;
    found->monochrome = request.monochrome && keep == 3 &&
                        (found->opaque || request.alpha < 0) && stats.monochrome();
    if (found->monochrome) keep = 1;
    if (!found->any()) return reader;
    info.channels = keep;
    info.channel_names.resize(size_t(std::min(keep, int(info.channel_names.size()))));
    if (found->monochrome) info.channel_names = {"Y"};
    if (found->opaque) {
        info.alpha_channel = -1;
        info.alpha_premultiplied = false;
    }
    std::vector<float> constant;
    if (found->constant) {
        constant.assign(stats.first().begin(), stats.first().begin() + keep);
        info.width = std::min(request.tile_width, W);
        info.height = std::min(request.tile_height, H);
    }
    return std::unique_ptr<ImageReader>(
        new ReducedReader(std::move(reader), std::move(info), std::move(constant)));
}

}  // namespace texkit::detail
