// texkit/sample/sampler.h: one sampler interface over every filtering method texkit knows.
//
// Conventions (docs/sampling.md, ../shared REFERENCE.md):
// - (u, v) in [0, 1]^2, u to the right, v down; texel (i, j) of level 0 has its centre at
//   ((i + 0.5) / W, (j + 0.5) / H). Outside [0, 1] the wrap modes apply per axis.
// - The footprint is given by the screen-space derivatives (du/dx, dv/dx), (du/dy, dv/dy)
//   in uv units per pixel. They are converted to level-0 texels: a = (du/dx W, dv/dx H),
//   b = (du/dy W, dv/dy H); L = max(|a|, |b|), D = log2 L (Williams; D <= 0 magnifies).
//   The pixel footprint is the parallelogram centre + s a + t b, s, t in [-1/2, 1/2].
// - Robustness, for every method: NaN derivative components count as 0, infinite ones as
//   +-1e12 texels (so they select the coarsest level); non-finite (u, v) read as 0;
//   |x|, |y| beyond 1e15 texels are clamped there. Output is finite for every finite
//   texture. What each method does with zero, huge and degenerate footprints is listed
//   with the enum below and in docs/sampling.md.
//
// Thread safety: a SamplerTexture is immutable once prepared; Sampler::sample is const
// and may be called from any number of threads at once.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include "texkit/core/exec.h"
#include "texkit/core/export.h"
#include "texkit/core/image.h"
#include "texkit/core/result.h"
#include "texkit/core/wrap.h"
#include "texkit/mip/mipmap.h"
#include "texkit/mip/ripmap.h"
#include "texkit/mip/sat.h"
#include "texkit/sample/method_select.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

// Texels read per sample in brackets (N = supersample count, P = probe count).
enum class SampleMethod {
    Nearest,      // level 0, the texel containing (u, v) [1]; ignores the footprint
    Bilinear,     // level 0, 2x2 [4]; ignores the footprint (a ramp is reproduced exactly)
    Bicubic,      // level 0, 4x4 separable cubic [16]; ignores the footprint
    Point,        // minification baseline: the texel under (u, v) [1], same value as
                  // nearest (aliases under minification: that is what it shows)
    Supersample,  // N x N stratified jittered bilinear samples over the parallelogram
                  // [4 N^2]; zero footprint -> bilinear; the ground truth at large N
    MipNearest,   // bilinear in level round(D) [4]
    Trilinear,    // bilinear in floor(D) and floor(D) + 1, blended by frac(D) [8]
    Aniso,        // GPU-style: P = min(ceil(|major| / |minor|), max_aniso) trilinear
                  // probes along the major axis at D = log2(|major| / P) [8 P]
    Ripmap,       // the axis-aligned bounds wx x wy of the footprint: bilinear in rip
                  // levels (log2 wx, log2 wy) blended in both axes [16]; anisotropy
                  // beyond the rip-map's band is blurred (the finer axis is coarsened)
    Sat,          // the exact average over the footprint's axis-aligned bounding box
                  // (at least 1 x 1 texel: bilinear when magnifying) [<= 64 table reads]
    Ewa,          // Greene-Heckbert elliptical weighted average, Gaussian weights, on
                  // the two mip levels around log2(minor axis); eccentricity bounded by
                  // max_aniso by growing the minor axis (pbrt), 1 added to A and C so the
                  // ellipse never covers less than a texel [~(2 minor+2)(2 major+2)]
    Auto,         // per sample, of bilinear (magnifying), trilinear and P aniso probes,
                  // the one with the least expected squared error (the measured model
                  // of texkit/sample/method_select.h) plus a price per texel set by
                  // SampleOptions::tolerance, from a precomputed table; reads what the
                  // chosen method reads
};
std::optional<SampleMethod> parse_sample_method(std::string_view name);
std::string_view to_string(SampleMethod method);  // "nearest", "mip-nearest", "ewa"...
const std::vector<SampleMethod>& all_sample_methods();  // stable order (enum order)

enum class CubicKernel { CatmullRom, Mitchell, BSpline };  // Mitchell: B = C = 1/3
std::optional<CubicKernel> parse_cubic_kernel(std::string_view name);
std::string_view to_string(CubicKernel kernel);  // "catmull-rom", "mitchell", "bspline"
const std::vector<CubicKernel>& all_cubic_kernels();

// What a method reads (a texture may hold several).
enum class TextureStructure { Level0, MipChain, Ripmap, Sat };
TextureStructure structure_for(SampleMethod method);

struct SampleOptions {
    SampleMethod method = SampleMethod::Trilinear;
    WrapMode wrap_s = WrapMode::Clamp;  // use the wraps the levels were built with
    WrapMode wrap_t = WrapMode::Clamp;
    CubicKernel cubic = CubicKernel::CatmullRom;
    bool cubic_clamp = false;  // clamp bicubic output to the range of its 16 taps
    int supersample = 8;       // N: N x N samples per footprint (1..256)
    uint32_t seed = 0;         // jitter seed for supersample (deterministic)
    float max_aniso = 16;      // aniso probe limit, EWA eccentricity bound (>= 1)
    // Auto: the RMS error per sample the caller accepts, in the texture's value units
    // for a full-contrast texture spanning about [0, 1] (the model's broadband texture
    // has standard deviation 0.15). 0.01 (~2.5 8-bit steps) by default; 0 asks for the
    // most accurate candidate everywhere. Must be finite and >= 0.
    float tolerance = 0.01f;
};

// Screen-space derivatives in uv units per pixel.
struct Footprint {
    double dudx = 0, dvdx = 0, dudy = 0, dvdy = 0;
};

// A loaded texture: level 0 plus whichever of mip chain, rip-map and SAT it has.
class SamplerTexture {
public:
    SamplerTexture() = default;
    SamplerTexture(SamplerTexture&&) noexcept = default;
    SamplerTexture& operator=(SamplerTexture&&) noexcept = default;

    // Level 0 only (the other structures are built by prepare() or set_*()).
    static SamplerTexture from_image(Image level0);
    // A full mip chain, levels[0] = level 0 (floor-rule sizes; InvalidArgument if not).
    static Result<SamplerTexture> from_mip_chain(std::vector<Image> levels);
    // A rip-map: level 0 is rip level (0, 0), the mip chain is its clamped diagonal.
    static SamplerTexture from_ripmap(Ripmap ripmap);
    // A SAT alone: level 0 is reconstructed from it (24-bit quantised texels).
    static SamplerTexture from_sat(SummedAreaTable sat);

    // Builds what `method` needs and the texture lacks: a mip chain or rip-map with
    // `options` (its wraps should be the sampler's), or the SAT. No-op if present.
    Status prepare(SampleMethod method, const MipmapOptions& options, const Executor& exec);

    bool empty() const { return m_chain.empty(); }
    int width() const { return m_chain.empty() ? 0 : m_chain[0].width; }
    int height() const { return m_chain.empty() ? 0 : m_chain[0].height; }
    int channels() const { return m_chain.empty() ? 0 : m_chain[0].channels; }
    bool has(TextureStructure s) const;
    int mip_levels() const { return int(m_chain.size()); }  // 1 when only level 0
    ConstImageView mip(int level) const { return m_chain[size_t(level)]; }
    const Ripmap* ripmap() const { return m_ripmap.empty() ? nullptr : &m_ripmap; }
    const SummedAreaTable* sat() const { return m_sat.empty() ? nullptr : &m_sat; }

private:
    std::vector<Image> m_owned;           // level 0 and mip levels we own
    std::vector<ConstImageView> m_chain;  // mip chain views (into m_owned or m_ripmap)
    bool m_full_chain = false;
    Ripmap m_ripmap;
    SummedAreaTable m_sat;
};

// Filters a SamplerTexture with one method. The texture must outlive the sampler.
class Sampler {
public:
    // Errors: UnsupportedInput when the texture lacks the structure the method reads
    // (call SamplerTexture::prepare first), InvalidArgument for options out of range or
    // more than 64 channels.
    static Result<Sampler> create(const SamplerTexture& texture,
                                  const SampleOptions& options);

    const SampleOptions& options() const { return m_opt; }
    int channels() const { return m_tex->channels(); }

    // Filters the texture over the footprint at (u, v) into out[0..channels). Returns
    // the number of texels (or SAT entries) read: the cost counter texbench reports.
    uint32_t sample(double u, double v, const Footprint& fp, float* out) const;

private:
    const SamplerTexture* m_tex = nullptr;
    SampleOptions m_opt;
    // Auto's precomputed choices (MethodSelector::shared); null for every other method.
    std::shared_ptr<const MethodSelector> m_auto;
};

}  // namespace texkit
TEXKIT_PUBLIC_END
