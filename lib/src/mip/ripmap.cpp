#include "texkit/mip/ripmap.h"

#include <algorithm>
#include <cmath>
#include <new>
#include <string>

#include "core/filter_rows.h"
#include "mip/finish_level.h"
#include "texkit/core/filter.h"

namespace texkit {

int ripmap_max_delta(int max_aniso) {
    if (max_aniso <= 0) return 1 << 30;
    int d = 0;
    while ((2 << d) <= max_aniso) ++d;  // floor(log2 N)
    return d;
}

bool ripmap_level_kept(int i, int j, int levels_x, int levels_y, int max_delta) {
    if (i < 0 || j < 0 || i >= levels_x || j >= levels_y) return false;
    if (std::abs(i - j) <= max_delta) return true;
    // The floor rule stops one axis early on non-square images: keep the clamped
    // diagonal (and the band around it) along the last row / column.
    if (j == levels_y - 1 && i >= j) return true;
    if (i == levels_x - 1 && j >= i) return true;
    return false;
}

LevelSize ripmap_level_size(int width, int height, int i, int j) {
    return {std::max(1, width >> i), std::max(1, height >> j)};
}

namespace {

int level_count(int n) {
    int l = 1;
    while ((n >> l) >= 1) ++l;
    return l;  // floor(log2 n) + 1
}

// Halves horizontally: every row resampled with the 2:1 axis weights.
Image halve_x(const Image& src, const RipmapOptions& o, const Executor& exec) {
    const int wo = std::max(1, src.width() / 2);
    Image dst(wo, src.height(), src.channels());
    const AxisWeights w = make_axis_weights(src.width(), wo, o.mip.filter, o.mip.wrap_s);
    const ConstImageView s = src.cview();
    const ImageView d = dst.view();
    exec.parallel_for(0, size_t(src.height()), Executor::row_grain(size_t(src.width())),
                      [&](size_t y0, size_t y1) {
                          for (size_t y = y0; y < y1; ++y)
                              resample_row(s.row(int(y)), d.row(int(y)), s.channels, w);
                      });
    return dst;
}

// Halves vertically: every output row a weighted sum of input rows.
Image halve_y(const Image& src, const RipmapOptions& o, const Executor& exec) {
    const int ho = std::max(1, src.height() / 2);
    Image dst(src.width(), ho, src.channels());
    const AxisWeights w = make_axis_weights(src.height(), ho, o.mip.filter, o.mip.wrap_t);
    const ConstImageView s = src.cview();
    const ImageView d = dst.view();
    const size_t len = size_t(src.width()) * size_t(src.channels());
    exec.parallel_for(
        0, size_t(ho), Executor::row_grain(size_t(src.width())), [&](size_t y0, size_t y1) {
            std::vector<const float*> rows;
            for (size_t y = y0; y < y1; ++y) {
                const int f = w.first[y], n = w.count[y];
                rows.resize(size_t(n));
                for (int k = 0; k < n; ++k) rows[size_t(k)] = s.row(w.index[size_t(f + k)]);
                weighted_row_sum(rows.data(), w.weight.data() + f, n, d.row(int(y)), len);
            }
        });
    return dst;
}

}  // namespace

Result<Ripmap> Ripmap::build(ConstImageView level0, const RipmapOptions& options,
                             const Executor& exec) {
    if (level0.empty())
        return Error{ErrorCode::InvalidArgument, "rip-map of an empty image"};
    const int C = level0.channels;
    const int alpha = options.mip.alpha_channel;
    if (alpha >= C)
        return Error{ErrorCode::InvalidArgument,
                     "alpha channel " + std::to_string(alpha) + " does not exist"};
    Ripmap r;
    r.m_width = level0.width;
    r.m_height = level0.height;
    r.m_channels = C;
    r.m_nx = level_count(level0.width);
    r.m_ny = level_count(level0.height);
    r.m_max_delta = ripmap_max_delta(options.max_aniso);
    const size_t n = size_t(r.m_nx) * size_t(r.m_ny);
    try {
        // Working (filtering) form: premultiplied colour when the input has straight
        // alpha; storage forms are produced by finish_level at the end.
        std::vector<Image> work(n);
        work[0] = Image::copy_of(level0);
        if (alpha >= 0 && options.mip.premultiply) {
            ImageView v = work[0].view();
            for (int y = 0; y < v.height; ++y) {
                float* p = v.row(y);
                for (int x = 0; x < v.width; ++x, p += C)
                    for (int c = 0; c < C; ++c)
                        if (c != alpha) p[c] *= p[alpha];
            }
        }
        auto idx = [&](int i, int j) { return size_t(i) + size_t(j) * size_t(r.m_nx); };
        for (int j = 0; j < r.m_ny; ++j)
            for (int i = 0; i < r.m_nx; ++i) {
                if ((i == 0 && j == 0) ||
                    !ripmap_level_kept(i, j, r.m_nx, r.m_ny, r.m_max_delta))
                    continue;
                if (i > 0 && !work[idx(i - 1, j)].empty())
                    work[idx(i, j)] = halve_x(work[idx(i - 1, j)], options, exec);
                else if (j > 0 && !work[idx(i, j - 1)].empty())
                    work[idx(i, j)] = halve_y(work[idx(i, j - 1)], options, exec);
                else  // max_aniso 1: the diagonal through a temporary (i, j-1) level
                    work[idx(i, j)] = halve_y(
                        halve_x(work[idx(i - 1, j - 1)], options, exec), options, exec);
            }
        const bool coverage = alpha >= 0 && options.mip.alpha_coverage_cutoff > 0;
        const double target =
            coverage ? alpha_coverage(level0, alpha, options.mip.alpha_coverage_cutoff)
                     : -1;
        r.m_levels.resize(n);
        r.m_levels[0] = Image::copy_of(level0);
        // Nothing to undo (no straight alpha, coverage or renormalisation): the working
        // levels are the storage form; keep them without a copy.
        const bool identity =
            (alpha < 0 || !options.mip.premultiply) && !coverage && !options.mip.normal_map;
        for (size_t k = 1; k < n; ++k) {
            if (identity) {
                r.m_levels[k] = std::move(work[k]);
                continue;
            }
            if (work[k].empty()) continue;
            Image out(work[k].width(), work[k].height(), C);
            finish_level(work[k].cview(), out.view(), options.mip, target, exec);
            r.m_levels[k] = std::move(out);
            work[k] = Image();
        }
    } catch (const std::bad_alloc&) {
        return Error{ErrorCode::ResourceLimit, "not enough memory for the rip-map"};
    }
    return r;
}

Result<Ripmap> Ripmap::from_levels(int width, int height, int channels, int max_delta,
                                   std::vector<Image> levels) {
    Ripmap r;
    r.m_width = width;
    r.m_height = height;
    r.m_channels = channels;
    r.m_nx = level_count(width);
    r.m_ny = level_count(height);
    r.m_max_delta = max_delta;
    if (width <= 0 || height <= 0 || levels.size() != size_t(r.m_nx) * size_t(r.m_ny))
        return Error{ErrorCode::InvalidArgument,
                     "rip-map level count does not match its size"};
    for (int j = 0; j < r.m_ny; ++j)
        for (int i = 0; i < r.m_nx; ++i) {
            const Image& l = levels[size_t(i) + size_t(j) * size_t(r.m_nx)];
            const bool kept = ripmap_level_kept(i, j, r.m_nx, r.m_ny, max_delta);
            const LevelSize s = ripmap_level_size(width, height, i, j);
            if (kept && (l.empty() || l.width() != s.width || l.height() != s.height ||
                         l.channels() != channels))
                return Error{ErrorCode::InvalidArgument,
                             "rip-map level (" + std::to_string(i) + "," +
                                 std::to_string(j) + ") is missing or has the wrong size"};
        }
    r.m_levels = std::move(levels);
    return r;
}

void Ripmap::nearest_kept(int& i, int& j) const {
    i = std::clamp(i, 0, m_nx - 1);
    j = std::clamp(j, 0, m_ny - 1);
    // Too anisotropic: refine the coarser axis (blur the other one), as GPUs do.
    while (!has_level(i, j)) {
        if (i > j)
            --i;
        else
            --j;
    }
}

size_t Ripmap::texel_count() const {
    size_t n = 0;
    for (const Image& l : m_levels) n += l.empty() ? 0 : size_t(l.width()) * l.height();
    return n;
}

Status Ripmap::box_average(int x0, int y0, int x1, int y1, double* out, int* level_i,
                           int* level_j) const {
    if (!(0 <= x0 && x0 < x1 && x1 <= m_width && 0 <= y0 && y0 < y1 && y1 <= m_height))
        return Status(ErrorCode::InvalidArgument,
                      "box " + std::to_string(x0) + "," + std::to_string(y0) + "," +
                          std::to_string(x1) + "," + std::to_string(y1) +
                          " is empty or outside the " + std::to_string(m_width) + "x" +
                          std::to_string(m_height) + " image");
    int i = int(std::floor(std::log2(double(x1 - x0))));
    int j = int(std::floor(std::log2(double(y1 - y0))));
    nearest_kept(i, j);
    const ConstImageView l = level(i, j);
    // Level texel a covers level-0 columns [a * W / w, (a + 1) * W / w).
    const double sx = double(l.width) / m_width, sy = double(l.height) / m_height;
    const double X0 = x0 * sx, X1 = x1 * sx, Y0 = y0 * sy, Y1 = y1 * sy;
    for (int c = 0; c < m_channels; ++c) out[c] = 0;
    double wsum = 0;
    for (int b = int(std::floor(Y0)); b < int(std::ceil(Y1)) && b < l.height; ++b) {
        const double wy = std::min(Y1, b + 1.0) - std::max(Y0, double(b));
        if (wy <= 0) continue;
        for (int a = int(std::floor(X0)); a < int(std::ceil(X1)) && a < l.width; ++a) {
            const double wx = std::min(X1, a + 1.0) - std::max(X0, double(a));
            if (wx <= 0) continue;
            const float* p = l.pixel(a, b);
            for (int c = 0; c < m_channels; ++c) out[c] += wx * wy * p[c];
            wsum += wx * wy;
        }
    }
    for (int c = 0; c < m_channels; ++c) out[c] /= wsum;
    if (level_i) *level_i = i;
    if (level_j) *level_j = j;
    return {};
}

}  // namespace texkit
