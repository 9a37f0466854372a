// texkit/mip/ripmap.h: rip-maps (anisotropic mip maps, Larson & Shah / OpenEXR
// RIPMAP_LEVELS).
//
// Level (i, j) of a W x H image is max(1, floor(W / 2^i)) x max(1, floor(H / 2^j)), for
// i < levels_x = floor(log2 W) + 1 and j < levels_y = floor(log2 H) + 1: every
// combination of horizontal and vertical halvings. Level (i+1, j) is filtered from
// (i, j) horizontally only and (i, j+1) from (i, j) vertically only, with the separable
// kernels of texkit/core/filter.h and the same options as a mip chain
// (texkit/mip/mipmap.h): filter, wrap per axis, premultiplied alpha, alpha coverage, normal
// renormalisation. The diagonal (i, i) is therefore a mip chain.
//
// A full rip-map stores about 4x the texels of level 0 (a mip chain 4/3x). With
// max_aniso = N only the levels with |i - j| <= floor(log2 N) are built ("in the band"),
// plus the last row/column that the floor rule forces for non-square images (level
// (i, levels_y - 1) for i >= levels_y - 1 and its transpose), so that every footprint up
// to anisotropy N has a level and the clamped diagonal is always present.
#pragma once

#include <vector>

#include "texkit/core/exec.h"
#include "texkit/core/export.h"
#include "texkit/core/image.h"
#include "texkit/core/result.h"
#include "texkit/mip/mipmap.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

struct RipmapOptions {
    MipmapOptions mip;  // filter, wraps, alpha, coverage, normal map (max_levels ignored)
    int max_aniso = 0;  // 0: every level; N >= 1: only |i - j| <= floor(log2 N)
};

// floor(log2 N) for N >= 1, or a delta that keeps every level for N <= 0.
int ripmap_max_delta(int max_aniso);
// Whether level (i, j) of a rip-map with levels_x x levels_y levels is kept.
bool ripmap_level_kept(int i, int j, int levels_x, int levels_y, int max_delta);
LevelSize ripmap_level_size(int width, int height, int i, int j);

class Ripmap {
public:
    Ripmap() = default;
    Ripmap(Ripmap&&) noexcept = default;
    Ripmap& operator=(Ripmap&&) noexcept = default;

    // Builds every kept level from `level0` (copied into level (0, 0)). Values are in
    // storage form like build_mip_chain's (straight alpha, unit normals). Errors:
    // InvalidArgument (empty image, bad alpha channel), ResourceLimit (allocation).
    // Cost: about 3x (full) the work of a mip chain; O(4 W H C taps) time and memory.
    static Result<Ripmap> build(ConstImageView level0, const RipmapOptions& options,
                                const Executor& exec);

    // Assembles a rip-map from levels read from a file: levels[i + j * levels_x], an
    // empty Image for a level that is not kept. Errors: InvalidArgument when a kept
    // level is missing or has the wrong size.
    static Result<Ripmap> from_levels(int width, int height, int channels, int max_delta,
                                      std::vector<Image> levels);

    bool empty() const { return m_levels.empty(); }
    int width() const { return m_width; }
    int height() const { return m_height; }
    int channels() const { return m_channels; }
    int levels_x() const { return m_nx; }
    int levels_y() const { return m_ny; }
    int max_delta() const { return m_max_delta; }
    bool has_level(int i, int j) const {
        return i >= 0 && j >= 0 && i < m_nx && j < m_ny &&
               !m_levels[size_t(i) + size_t(j) * size_t(m_nx)].empty();
    }
    // The level's texels; an empty view when the level is not kept.
    ConstImageView level(int i, int j) const {
        return m_levels[size_t(i) + size_t(j) * size_t(m_nx)].cview();
    }
    // Writable access for in-place post-processing (e.g. re-encoding); empty if absent.
    ImageView mutable_level(int i, int j) {
        return m_levels[size_t(i) + size_t(j) * size_t(m_nx)].view();
    }
    // Clamps (i, j) to the level counts, then, while the level is not kept, lowers the
    // larger index (a finer level along that axis: more texels, no extra blur). Level
    // (0, 0) always exists. The sampler instead raises the smaller index (blurs).
    void nearest_kept(int& i, int& j) const;

    // The best average the rip-map offers over texels [x0, x1) x [y0, y1) of level 0:
    // level i = floor(log2(x1 - x0)), j = floor(log2(y1 - y0)) (then nearest_kept),
    // the rectangle mapped into that level and its texels weighted by their exact
    // overlap. Exact (up to the file's precision) for rectangles aligned to their
    // power-of-two size on power-of-two images with the box filter; otherwise the
    // level's filter blurs the edges by up to one level texel. Returns the level used.
    // Errors: InvalidArgument for an empty or out-of-image rectangle.
    Status box_average(int x0, int y0, int x1, int y1, double* out, int* level_i = nullptr,
                       int* level_j = nullptr) const;

    // Total texels stored (kept levels only).
    size_t texel_count() const;

private:
    int m_width = 0, m_height = 0, m_channels = 0, m_nx = 0, m_ny = 0, m_max_delta = 0;
    std::vector<Image> m_levels;  // i + j * m_nx
};

}  // namespace texkit
TEXKIT_PUBLIC_END
