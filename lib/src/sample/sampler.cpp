// The sampling engine: one dispatch over every method (texkit/sample/sampler.h). All maths
// in double for coordinates, float accumulation for texel values (texels are float32).
#include "texkit/sample/sampler.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "core/util.h"

namespace texkit {

namespace {

constexpr int kMaxChannels = 64;
constexpr double kMaxCoord = 1e15;  // texel coordinates are clamped to +-this
constexpr double kMaxDeriv = 1e12;  // texel-space derivatives are clamped to +-this

struct MethodName {
    SampleMethod method;
    const char* name;
};
constexpr MethodName kMethodNames[] = {
    {SampleMethod::Nearest, "nearest"},
    {SampleMethod::Bilinear, "bilinear"},
    {SampleMethod::Bicubic, "bicubic"},
    {SampleMethod::Point, "point"},
    {SampleMethod::Supersample, "supersample"},
    {SampleMethod::MipNearest, "mip-nearest"},
    {SampleMethod::Trilinear, "trilinear"},
    {SampleMethod::Aniso, "aniso"},
    {SampleMethod::Ripmap, "ripmap"},
    {SampleMethod::Sat, "sat"},
    {SampleMethod::Ewa, "ewa"},
    {SampleMethod::Auto, "auto"},
};

struct CubicName {
    CubicKernel kernel;
    const char* name;
};
constexpr CubicName kCubicNames[] = {
    {CubicKernel::CatmullRom, "catmull-rom"},
    {CubicKernel::Mitchell, "mitchell"},
    {CubicKernel::BSpline, "bspline"},
};

double finite_or(double v, double fallback) {
    return std::isfinite(v) ? v : fallback;
}

// NaN -> 0, +-Inf -> +-kMaxDeriv, then clamped to +-kMaxDeriv.
double sanitize_deriv(double d) {
    if (std::isnan(d)) return 0;
    return std::clamp(d, -kMaxDeriv, kMaxDeriv);
}

double sanitize_coord(double x) {
    if (!std::isfinite(x)) return 0;
    return std::clamp(x, -kMaxCoord, kMaxCoord);
}

// wrap_index for 64-bit indices (coordinates up to 1e15 texels).
inline int wrap64(int64_t i, int n, WrapMode mode) {
    if (i >= 0 && i < n) return int(i);
    switch (mode) {
    case WrapMode::Black: return -1;
    case WrapMode::Clamp: return i < 0 ? 0 : n - 1;
    case WrapMode::Repeat: {
        int64_t r = i % n;
        return int(r < 0 ? r + n : r);
    }
    case WrapMode::Mirror: {
        const int64_t p = 2 * int64_t(n);
        int64_t r = i % p;
        if (r < 0) r += p;
        return int(r < n ? r : p - 1 - r);
    }
    }
    return -1;
}

struct Ctx {
    WrapMode ws, wt;
    int C;
};

// acc += w * texel(ix, iy) (black outside for WrapMode::Black).
inline void add_texel(const ConstImageView& L, int64_t ix, int64_t iy, const Ctx& k,
                      float w, float* acc) {
    const int x = wrap64(ix, L.width, k.ws), y = wrap64(iy, L.height, k.wt);
    if (x < 0 || y < 0) return;
    const float* p = L.data + size_t(y) * L.row_stride + size_t(x) * size_t(k.C);
    for (int c = 0; c < k.C; ++c) acc[c] += w * p[c];
}

// acc += w * bilinear(L, x, y), (x, y) in L's texel coordinates. Reads 4 texels.
inline void add_bilinear(const ConstImageView& L, double x, double y, const Ctx& k, float w,
                         float* acc) {
    x = sanitize_coord(x);
    y = sanitize_coord(y);
    // Repeat: bring the position into the first period so the interior path applies.
    if (k.ws == WrapMode::Repeat && (x < 0 || x >= L.width))
        x -= std::floor(x / L.width) * L.width;
    if (k.wt == WrapMode::Repeat && (y < 0 || y >= L.height))
        y -= std::floor(y / L.height) * L.height;
    x -= 0.5;
    y -= 0.5;
    const double fx = std::floor(x), fy = std::floor(y);
    const float tx = float(x - fx), ty = float(y - fy);
    const int64_t x0 = int64_t(fx), y0 = int64_t(fy);
    const float w00 = w * (1 - tx) * (1 - ty), w10 = w * tx * (1 - ty),
                w01 = w * (1 - tx) * ty, w11 = w * tx * ty;
    if (x0 >= 0 && y0 >= 0 && x0 + 1 < L.width && y0 + 1 < L.height) {
        // Interior fast path: no wrapping.
        const float* p0 = L.data + size_t(y0) * L.row_stride + size_t(x0) * size_t(k.C);
        const float* p1 = p0 + L.row_stride;
        const int C = k.C;
        for (int c = 0; c < C; ++c)
            acc[c] += w00 * p0[c] + w10 * p0[C + c] + w01 * p1[c] + w11 * p1[C + c];
        return;
    }
    add_texel(L, x0, y0, k, w00, acc);
    add_texel(L, x0 + 1, y0, k, w10, acc);
    add_texel(L, x0, y0 + 1, k, w01, acc);
    add_texel(L, x0 + 1, y0 + 1, k, w11, acc);
}

// Mitchell-Netravali cubic (B, C), radius 2.
inline double mn_cubic(double x, double B, double C) {
    x = std::fabs(x);
    if (x < 1)
        return ((12 - 9 * B - 6 * C) * x * x * x + (-18 + 12 * B + 6 * C) * x * x +
                (6 - 2 * B)) /
               6;
    if (x < 2)
        return ((-B - 6 * C) * x * x * x + (6 * B + 30 * C) * x * x +
                (-12 * B - 48 * C) * x + (8 * B + 24 * C)) /
               6;
    return 0;
}

// Gaussian EWA weights exp(-alpha r^2) - exp(-alpha) for r^2 in [0, 1) (pbrt, alpha 2).
constexpr int kGaussTable = 128;
const std::array<float, kGaussTable>& gauss_table() {
    static const std::array<float, kGaussTable> t = [] {
        std::array<float, kGaussTable> a{};
        const double alpha = 2;
        for (int i = 0; i < kGaussTable; ++i) {
            const double r2 = double(i) / (kGaussTable - 1);
            a[size_t(i)] = float(std::exp(-alpha * r2) - std::exp(-alpha));
        }
        return a;
    }();
    return t;
}

// One stratified-jitter offset in [0, 1) from a hash (splitmix64 finaliser).
inline double hash01(uint64_t h) {
    h += 0x9e3779b97f4a7c15ull;
    h = (h ^ (h >> 30)) * 0xbf58476d1ce4e5b9ull;
    h = (h ^ (h >> 27)) * 0x94d049bb133111ebull;
    h ^= h >> 31;
    return double(h >> 11) * (1.0 / 9007199254740992.0);
}

inline uint64_t bits_of(double d) {
    uint64_t b;
    std::memcpy(&b, &d, sizeof b);
    return b;
}

// A 1-D linear functional: the wrapped, signed prefix F(X) = integral over [0, X) of
// the wrapped piecewise-constant texture row, as sum coef * Pbase(index), index in
// [0, n]. At most 8 terms after merging (difference of two real positions).
struct Terms {
    int n = 0;
    int idx[16];
    double coef[16];
    void add(int i, double c) {
        for (int k = 0; k < n; ++k)
            if (idx[k] == i) {
                coef[k] += c;
                return;
            }
        idx[n] = i;
        coef[n] = c;
        ++n;
    }
};

// Prefix at integer position m (signed: negative m integrates backwards).
void prefix_terms_int(int64_t m, int n, WrapMode mode, double scale, Terms& t) {
    switch (mode) {
    case WrapMode::Black: t.add(int(std::clamp<int64_t>(m, 0, n)), scale); return;
    case WrapMode::Clamp:
        if (m < 0) {  // the edge texel repeated: m * texel(0) = m * P(1)
            t.add(1, scale * double(m));
        } else if (m > n) {  // P(n) + (m - n) * texel(n - 1)
            t.add(n, scale * (1 + double(m - n)));
            t.add(n - 1, -scale * double(m - n));
        } else {
            t.add(int(m), scale);
        }
        return;
    case WrapMode::Repeat: {
        int64_t q = m / n, r = m % n;
        if (r < 0) r += n, --q;
        t.add(n, scale * double(q));
        t.add(int(r), scale);
        return;
    }
    case WrapMode::Mirror: {
        const int64_t p = 2 * int64_t(n);
        int64_t q = m / p, r = m % p;
        if (r < 0) r += p, --q;
        t.add(n, scale * 2 * double(q));
        if (r <= n) {
            t.add(int(r), scale);
        } else {  // the mirrored half: P(n) + (P(n) - P(2n - r))
            t.add(n, 2 * scale);
            t.add(int(p - r), -scale);
        }
        return;
    }
    }
}

// Prefix at a real position X: linear between the integer prefixes around it.
void prefix_terms(double X, int n, WrapMode mode, double scale, Terms& t) {
    const double f = std::floor(X);
    const double a = X - f;
    const int64_t m = int64_t(f);
    prefix_terms_int(m, n, mode, scale * (1 - a), t);
    if (a > 0) prefix_terms_int(m + 1, n, mode, scale * a, t);
}

}  // namespace

std::optional<SampleMethod> parse_sample_method(std::string_view name) {
    const std::string n = detail::lower(name);
    for (const auto& m : kMethodNames)
        if (n == m.name) return m.method;
    if (n == "mipnearest" || n == "mip_nearest") return SampleMethod::MipNearest;
    if (n == "anisotropic") return SampleMethod::Aniso;
    if (n == "summed-area" || n == "summed-area-table") return SampleMethod::Sat;
    return std::nullopt;
}

std::string_view to_string(SampleMethod method) {
    for (const auto& m : kMethodNames)
        if (m.method == method) return m.name;
    return "trilinear";
}

const std::vector<SampleMethod>& all_sample_methods() {
    static const std::vector<SampleMethod> all = [] {
        std::vector<SampleMethod> v;
        for (const auto& m : kMethodNames) v.push_back(m.method);
        return v;
    }();
    return all;
}

std::optional<CubicKernel> parse_cubic_kernel(std::string_view name) {
    const std::string n = detail::lower(name);
    for (const auto& k : kCubicNames)
        if (n == k.name) return k.kernel;
    if (n == "catmullrom" || n == "catrom") return CubicKernel::CatmullRom;
    if (n == "b-spline" || n == "cubic-bspline") return CubicKernel::BSpline;
    return std::nullopt;
}

std::string_view to_string(CubicKernel kernel) {
    for (const auto& k : kCubicNames)
        if (k.kernel == kernel) return k.name;
    return "catmull-rom";
}

const std::vector<CubicKernel>& all_cubic_kernels() {
    static const std::vector<CubicKernel> all = {
        CubicKernel::CatmullRom, CubicKernel::Mitchell, CubicKernel::BSpline};
    return all;
}

TextureStructure structure_for(SampleMethod method) {
    switch (method) {
    case SampleMethod::Nearest:
    case SampleMethod::Bilinear:
    case SampleMethod::Bicubic:
    case SampleMethod::Point:
    case SampleMethod::Supersample: return TextureStructure::Level0;
    case SampleMethod::MipNearest:
    case SampleMethod::Trilinear:
    case SampleMethod::Aniso:
    case SampleMethod::Ewa:
    case SampleMethod::Auto: return TextureStructure::MipChain;
    case SampleMethod::Ripmap: return TextureStructure::Ripmap;
    case SampleMethod::Sat: return TextureStructure::Sat;
    }
    return TextureStructure::Level0;
}

// ---------------------------------------------------------------------------------------

SamplerTexture SamplerTexture::from_image(Image level0) {
    SamplerTexture t;
    t.m_owned.push_back(std::move(level0));
    t.m_chain.push_back(t.m_owned.back().cview());
    t.m_full_chain = t.m_chain[0].width == 1 && t.m_chain[0].height == 1;
    return t;
}

Result<SamplerTexture> SamplerTexture::from_mip_chain(std::vector<Image> levels) {
    if (levels.empty() || levels[0].empty())
        return Error{ErrorCode::InvalidArgument, "empty mip chain"};
    const int W = levels[0].width(), H = levels[0].height(), C = levels[0].channels();
    if (int(levels.size()) != mip_level_count(W, H))
        return Error{ErrorCode::InvalidArgument,
                     "mip chain has " + std::to_string(levels.size()) + " levels, " +
                         std::to_string(mip_level_count(W, H)) + " expected"};
    for (size_t l = 0; l < levels.size(); ++l) {
        const LevelSize s = mip_level_size(W, H, int(l));
        if (levels[l].width() != s.width || levels[l].height() != s.height ||
            levels[l].channels() != C)
            return Error{ErrorCode::InvalidArgument,
                         "mip level " + std::to_string(l) + " has the wrong size"};
    }
    SamplerTexture t;
    t.m_owned = std::move(levels);
    for (const Image& l : t.m_owned) t.m_chain.push_back(l.cview());
    t.m_full_chain = true;
    return t;
}

SamplerTexture SamplerTexture::from_ripmap(Ripmap ripmap) {
    SamplerTexture t;
    t.m_ripmap = std::move(ripmap);
    const int n = mip_level_count(t.m_ripmap.width(), t.m_ripmap.height());
    for (int l = 0; l < n; ++l) {
        int i = std::min(l, t.m_ripmap.levels_x() - 1),
            j = std::min(l, t.m_ripmap.levels_y() - 1);
        t.m_chain.push_back(t.m_ripmap.level(i, j));  // the clamped diagonal is always kept
    }
    t.m_full_chain = true;
    return t;
}

SamplerTexture SamplerTexture::from_sat(SummedAreaTable sat) {
    SamplerTexture t = from_image(sat.texels());
    t.m_sat = std::move(sat);
    return t;
}

bool SamplerTexture::has(TextureStructure s) const {
    switch (s) {
    case TextureStructure::Level0: return !m_chain.empty();
    case TextureStructure::MipChain: return m_full_chain;
    case TextureStructure::Ripmap: return !m_ripmap.empty();
    case TextureStructure::Sat: return !m_sat.empty();
    }
    return false;
}

Status SamplerTexture::prepare(SampleMethod method, const MipmapOptions& options,
                               const Executor& exec) {
    if (empty()) return Status(ErrorCode::InvalidArgument, "empty texture");
    const TextureStructure s = structure_for(method);
    if (has(s)) return {};
    switch (s) {
    case TextureStructure::Level0: return {};
    case TextureStructure::MipChain: {
        auto chain = build_mip_chain(m_chain[0], options, exec);
        if (!chain) return chain.status();
        // m_owned may reallocate: rebuild the views afterwards (Image data never moves).
        for (Image& l : chain.value()) m_owned.push_back(std::move(l));
        const ConstImageView l0 = m_chain[0];
        m_chain.assign(1, l0);
        for (size_t k = m_owned.size() - chain.value().size(); k < m_owned.size(); ++k)
            m_chain.push_back(m_owned[k].cview());
        m_full_chain = true;
        return {};
    }
    case TextureStructure::Ripmap: {
        RipmapOptions ro;
        ro.mip = options;
        auto r = Ripmap::build(m_chain[0], ro, exec);
        if (!r) return r.status();
        m_ripmap = std::move(r.value());
        return {};
    }
    case TextureStructure::Sat: {
        auto t = SummedAreaTable::build(m_chain[0], exec);
        if (!t) return t.status();
        m_sat = std::move(t.value());
        return {};
    }
    }
    return {};
}

// ---------------------------------------------------------------------------------------

Result<Sampler> Sampler::create(const SamplerTexture& texture,
                                const SampleOptions& options) {
    if (texture.empty()) return Error{ErrorCode::InvalidArgument, "empty texture"};
    if (texture.channels() > kMaxChannels)
        return Error{ErrorCode::InvalidArgument,
                     "the sampler handles at most 64 channels, texture has " +
                         std::to_string(texture.channels())};
    if (options.supersample < 1 || options.supersample > 256)
        return Error{ErrorCode::InvalidArgument, "supersample count must be 1..256"};
    if (!(options.max_aniso >= 1) || !std::isfinite(options.max_aniso))
        return Error{ErrorCode::InvalidArgument, "max anisotropy must be >= 1"};
    if (!(options.tolerance >= 0) || !std::isfinite(options.tolerance))
        return Error{ErrorCode::InvalidArgument, "tolerance must be finite and >= 0"};
    const TextureStructure s = structure_for(options.method);
    if (!texture.has(s)) {
        const char* what = s == TextureStructure::MipChain ? "a mip chain"
                           : s == TextureStructure::Ripmap ? "a rip-map"
                                                           : "a summed-area table";
        return Error{ErrorCode::UnsupportedInput,
                     std::string("method ") + std::string(to_string(options.method)) +
                         " needs " + what + " (SamplerTexture::prepare builds it)"};
    }
    Sampler sm;
    sm.m_tex = &texture;
    sm.m_opt = options;
    // Only Auto reads the selector's table (~1 ms to build): other methods skip it.
    if (options.method == SampleMethod::Auto)
        sm.m_auto = MethodSelector::shared(options.tolerance, options.max_aniso);
    return sm;
}

namespace {

struct Env {
    const SamplerTexture& tex;
    const SampleOptions& opt;
    Ctx k;
    int W, H;
};

// Trilinear at continuous level D (texel coordinates of level 0 in x, y).
uint32_t trilinear_at(const Env& e, double x, double y, double D, float w, float* acc) {
    const int last = e.tex.mip_levels() - 1;
    if (!(D > 0)) D = 0;  // also NaN
    if (D >= last) {
        const ConstImageView L = e.tex.mip(last);
        add_bilinear(L, x * L.width / e.W, y * L.height / e.H, e.k, w, acc);
        return 4;
    }
    const int l0 = int(D);
    const float f = float(D - l0);
    const ConstImageView A = e.tex.mip(l0);
    add_bilinear(A, x * A.width / e.W, y * A.height / e.H, e.k, w * (1 - f), acc);
    if (f == 0) return 4;
    const ConstImageView B = e.tex.mip(l0 + 1);
    add_bilinear(B, x * B.width / e.W, y * B.height / e.H, e.k, w * f, acc);
    return 8;
}

uint32_t sample_bicubic(const Env& e, double x, double y, float* out) {
    const ConstImageView L = e.tex.mip(0);
    double B = 0, Cc = 0.5;
    if (e.opt.cubic == CubicKernel::Mitchell) B = Cc = 1.0 / 3;
    if (e.opt.cubic == CubicKernel::BSpline) B = 1, Cc = 0;
    x = sanitize_coord(x) - 0.5;
    y = sanitize_coord(y) - 0.5;
    const double fx = std::floor(x), fy = std::floor(y);
    const double tx = x - fx, ty = y - fy;
    float wx[4], wy[4];
    for (int i = 0; i < 4; ++i) {
        wx[i] = float(mn_cubic(tx - (i - 1), B, Cc));
        wy[i] = float(mn_cubic(ty - (i - 1), B, Cc));
    }
    const int C = e.k.C;
    float lo[kMaxChannels], hi[kMaxChannels];
    for (int c = 0; c < C; ++c) {
        out[c] = 0;
        lo[c] = std::numeric_limits<float>::infinity();
        hi[c] = -lo[c];
    }
    int xs[4], ys[4];  // wrapped tap indices, computed once per axis
    for (int i = 0; i < 4; ++i) {
        xs[i] = wrap64(int64_t(fx) + i - 1, L.width, e.k.ws);
        ys[i] = wrap64(int64_t(fy) + i - 1, L.height, e.k.wt);
    }
    for (int j = 0; j < 4; ++j) {
        const int yy = ys[j];
        for (int i = 0; i < 4; ++i) {
            const int xx = xs[i];
            const float w = wx[i] * wy[j];
            if (xx < 0 || yy < 0) {  // black border texel: value 0
                for (int c = 0; c < C; ++c)
                    lo[c] = std::min(lo[c], 0.f), hi[c] = std::max(hi[c], 0.f);
                continue;
            }
            const float* p = L.pixel(xx, yy);
            for (int c = 0; c < C; ++c) {
                out[c] += w * p[c];
                lo[c] = std::min(lo[c], p[c]);
                hi[c] = std::max(hi[c], p[c]);
            }
        }
    }
    if (e.opt.cubic_clamp)
        for (int c = 0; c < C; ++c) out[c] = std::clamp(out[c], lo[c], hi[c]);
    return 16;
}

uint32_t sample_supersample(const Env& e, double x, double y, double ax, double ay,
                            double bx, double by, double u, double v, float* out) {
    const int N = e.opt.supersample;
    const float w = 1.f / float(N * N);
    const uint64_t base =
        bits_of(u) * 0x9e3779b97f4a7c15ull ^ bits_of(v) ^ (uint64_t(e.opt.seed) << 32);
    const ConstImageView L = e.tex.mip(0);
    for (int j = 0; j < N; ++j)
        for (int i = 0; i < N; ++i) {
            const uint64_t h = base + uint64_t(j * N + i) * 0x2545f4914f6cdd1dull;
            const double s = (i + hash01(h)) / N - 0.5,
                         t = (j + hash01(h ^ 0x5bd1e995)) / N - 0.5;
            add_bilinear(L, x + s * ax + t * bx, y + s * ay + t * by, e.k, w, out);
        }
    return uint32_t(4 * N * N);
}

// n trilinear probes spread along the major axis (ax, ay) of length la, at
// D = log2(la / n): each probe covers la / n texels of the major axis.
uint32_t aniso_probes(const Env& e, double x, double y, double ax, double ay, double la,
                      int n, float* out) {
    const double D = la > 0 ? std::log2(la / n) : 0;
    const float w = 1.f / float(n);
    uint32_t reads = 0;
    for (int k = 0; k < n; ++k) {
        const double s = (k + 0.5) / n - 0.5;
        reads += trilinear_at(e, x + s * ax, y + s * ay, D, w, out);
    }
    return reads;
}

uint32_t sample_aniso(const Env& e, double x, double y, double ax, double ay, double bx,
                      double by, float* out) {
    double la = std::sqrt(ax * ax + ay * ay), lb = std::sqrt(bx * bx + by * by);
    if (la < lb) std::swap(ax, bx), std::swap(ay, by), std::swap(la, lb);
    // EXT_texture_filter_anisotropic: N = min(ceil(Pmax / Pmin), maxAniso),
    // lambda = log2(Pmax / N).
    const int maxn = std::max(1, int(e.opt.max_aniso));
    int n = 1;
    if (la > 0) {
        const double ratio = lb > 0 ? la / lb : double(maxn);
        n = int(std::min<double>(std::ceil(ratio), maxn));
        n = std::max(n, 1);
    }
    return aniso_probes(e, x, y, ax, ay, la, n, out);
}

// Quadrilinear rip-map sample over the footprint's axis-aligned bounds.
uint32_t sample_ripmap(const Env& e, double x, double y, double wx, double wy, float* out) {
    const Ripmap& R = *e.tex.ripmap();
    const double nx = R.levels_x() - 1, ny = R.levels_y() - 1;
    double Di = wx > 1 ? std::min(std::log2(wx), nx) : 0;
    double Dj = wy > 1 ? std::min(std::log2(wy), ny) : 0;
    // Beyond the band: blur the finer axis (raise its level), like GPU aniso limits.
    const double k = R.max_delta();
    if (Di - Dj > k) Dj = std::min(Di - k, ny);
    if (Dj - Di > k) Di = std::min(Dj - k, nx);
    const int i0 = int(Di), j0 = int(Dj);
    const int i1 = std::min(i0 + 1, R.levels_x() - 1),
              j1 = std::min(j0 + 1, R.levels_y() - 1);
    const float fi = float(Di - i0), fj = float(Dj - j0);
    uint32_t reads = 0;
    const int is[2] = {i0, i1}, js[2] = {j0, j1};
    const float wi[2] = {1 - fi, fi}, wj[2] = {1 - fj, fj};
    for (int b = 0; b < 2; ++b)
        for (int a = 0; a < 2; ++a) {
            const float w = wi[a] * wj[b];
            if (w == 0) continue;
            int i = is[a], j = js[b];
            // Not kept: move the finer index towards the coarser one (blur).
            while (!R.has_level(i, j)) {
                if (i > j && j < R.levels_y() - 1)
                    ++j;
                else if (j > i && i < R.levels_x() - 1)
                    ++i;
                else {
                    R.nearest_kept(i, j);
                    break;
                }
            }
            const ConstImageView L = R.level(i, j);
            add_bilinear(L, x * L.width / e.W, y * L.height / e.H, e.k, w, out);
            reads += 4;
        }
    return reads;
}

// Exact average over the box [x0, x1] x [y0, y1] (texel coordinates, real) of the
// piecewise-constant texture, from the SAT, with the wrap modes.
uint32_t sample_sat(const Env& e, double x0, double y0, double x1, double y1, float* out) {
    const SummedAreaTable& S = *e.tex.sat();
    Terms tx, ty;
    prefix_terms(x1, S.width(), e.k.ws, 1, tx);
    prefix_terms(x0, S.width(), e.k.ws, -1, tx);
    prefix_terms(y1, S.height(), e.k.wt, 1, ty);
    prefix_terms(y0, S.height(), e.k.wt, -1, ty);
    const double area = (x1 - x0) * (y1 - y0);
    uint32_t reads = 0;
    for (int c = 0; c < e.k.C; ++c) {
        long double sum = 0;
        for (int b = 0; b < ty.n; ++b) {
            if (ty.coef[b] == 0) continue;
            long double row = 0;
            for (int a = 0; a < tx.n; ++a) {
                if (tx.coef[a] == 0) continue;
                row += (long double)tx.coef[a] *
                       (long double)S.prefix(tx.idx[a], ty.idx[b], c);
                ++reads;
            }
            sum += row * (long double)ty.coef[b];
        }
        // With Black the outside counts as 0, not as the offset: the mean of the
        // quantised values covers only the inside; add the offset only for the
        // inside area (the SAT stores v - offset).
        double inside = area;
        if (e.k.ws == WrapMode::Black || e.k.wt == WrapMode::Black) {
            const double ix =
                e.k.ws == WrapMode::Black
                    ? std::max(0.0, std::min(x1, double(S.width())) - std::max(x0, 0.0))
                    : x1 - x0;
            const double iy =
                e.k.wt == WrapMode::Black
                    ? std::max(0.0, std::min(y1, double(S.height())) - std::max(y0, 0.0))
                    : y1 - y0;
            inside = ix * iy;
        }
        out[c] = float((double(sum) / S.scale(c) + S.offset(c) * inside) / area);
    }
    return reads * 4;
}

// Gaussian EWA on one mip level. (x, y) and the axes are in level-0 texels.
uint32_t ewa_level(const Env& e, int level, double x, double y, double ax, double ay,
                   double bx, double by, float w, float* acc) {
    const ConstImageView L = e.tex.mip(level);
    const double sx = double(L.width) / e.W, sy = double(L.height) / e.H;
    const double s = x * sx - 0.5, t = y * sy - 0.5;
    ax *= sx, bx *= sx, ay *= sy, by *= sy;
    // Keep the loop bounded where the level is clamped (huge footprints on the
    // coarsest level): shrink the ellipse so its minor half-axis is at most 2 texels.
    const double minor =
        std::min(std::sqrt(ax * ax + ay * ay), std::sqrt(bx * bx + by * by));
    if (minor > 2) {
        const double f = 2 / minor;
        ax *= f, ay *= f, bx *= f, by *= f;
    }
    // Implicit ellipse A s^2 + B s t + C t^2 < F with 1 added to A and C (the
    // reconstruction filter's support) so it never misses every texel centre.
    double A = ay * ay + by * by + 1;
    double B = -2 * (ax * ay + bx * by);
    double C = ax * ax + bx * bx + 1;
    const double invF = 1 / (A * C - B * B * 0.25);
    A *= invF, B *= invF, C *= invF;
    const double det = -B * B + 4 * A * C, invDet = 1 / det;
    const double uh = std::sqrt(det * C) * invDet * 2, vh = std::sqrt(A * det) * invDet * 2;
    const int64_t s0 = int64_t(std::ceil(s - uh)), s1 = int64_t(std::floor(s + uh));
    const int64_t t0 = int64_t(std::ceil(t - vh)), t1 = int64_t(std::floor(t + vh));
    const auto& G = gauss_table();
    const int Cn = e.k.C;
    float sum[kMaxChannels];
    for (int c = 0; c < Cn; ++c) sum[c] = 0;
    float wsum = 0;
    uint32_t reads = 0;
    for (int64_t it = t0; it <= t1; ++it) {
        const double tt = double(it) - t;
        for (int64_t is = s0; is <= s1; ++is) {
            const double ss = double(is) - s;
            const double r2 = A * ss * ss + B * ss * tt + C * tt * tt;
            if (r2 >= 1) continue;
            const float g =
                G[size_t(std::min<int>(int(r2 * (kGaussTable - 1)), kGaussTable - 1))];
            add_texel(L, is, it, e.k, g, sum);
            wsum += g;
            ++reads;
        }
    }
    if (!(wsum > 0)) {  // cannot happen with the +1 above; stay finite regardless
        add_bilinear(L, x * sx, y * sy, e.k, w, acc);
        return reads + 4;
    }
    const float inv = w / wsum;
    for (int c = 0; c < Cn; ++c) acc[c] += sum[c] * inv;
    return reads;
}

uint32_t sample_ewa(const Env& e, double x, double y, double ax, double ay, double bx,
                    double by, float* out) {
    double la = std::sqrt(ax * ax + ay * ay), lb = std::sqrt(bx * bx + by * by);
    if (la < lb) std::swap(ax, bx), std::swap(ay, by), std::swap(la, lb);
    if (la == 0) return trilinear_at(e, x, y, 0, 1, out);  // no footprint: bilinear
    // Bounded eccentricity (pbrt): grow the minor axis to |major| / max_aniso. A zero
    // minor axis takes the direction perpendicular to the major one.
    const double e_max = e.opt.max_aniso;
    if (lb * e_max < la) {
        const double target = la / e_max;
        if (lb > 0) {
            const double f = target / lb;
            bx *= f, by *= f;
        } else {
            bx = -ay / la * target, by = ax / la * target;
        }
        lb = target;
    }
    const int last = e.tex.mip_levels() - 1;
    double lod = std::log2(lb);
    if (!(lod > 0)) lod = 0;
    if (lod >= last) return ewa_level(e, last, x, y, ax, ay, bx, by, 1, out);
    const int l0 = int(lod);
    const float f = float(lod - l0);
    uint32_t reads = ewa_level(e, l0, x, y, ax, ay, bx, by, 1 - f, out);
    if (f > 0) reads += ewa_level(e, l0 + 1, x, y, ax, ay, bx, by, f, out);
    return reads;
}

}  // namespace

uint32_t Sampler::sample(double u, double v, const Footprint& fp, float* out) const {
    const SamplerTexture& T = *m_tex;
    const Env e{T, m_opt, Ctx{m_opt.wrap_s, m_opt.wrap_t, T.channels()}, T.width(),
                T.height()};
    const int C = e.k.C;
    for (int c = 0; c < C; ++c) out[c] = 0;
    u = finite_or(u, 0);
    v = finite_or(v, 0);
    const double x = sanitize_coord(u * e.W), y = sanitize_coord(v * e.H);
    const double ax = sanitize_deriv(fp.dudx * e.W), ay = sanitize_deriv(fp.dvdx * e.H);
    const double bx = sanitize_deriv(fp.dudy * e.W), by = sanitize_deriv(fp.dvdy * e.H);
    const ConstImageView L0 = T.mip(0);
    switch (m_opt.method) {
    case SampleMethod::Nearest:
    case SampleMethod::Point: {
        add_texel(L0, int64_t(std::floor(x)), int64_t(std::floor(y)), e.k, 1, out);
        return 1;
    }
    case SampleMethod::Bilinear: add_bilinear(L0, x, y, e.k, 1, out); return 4;
    case SampleMethod::Bicubic: return sample_bicubic(e, x, y, out);
    case SampleMethod::Supersample:
        return sample_supersample(e, x, y, ax, ay, bx, by, u, v, out);
    case SampleMethod::MipNearest:
    case SampleMethod::Trilinear: {
        const double Lm =
            std::max(std::sqrt(ax * ax + ay * ay), std::sqrt(bx * bx + by * by));
        double D = Lm > 0 ? std::log2(Lm) : 0;
        if (m_opt.method == SampleMethod::MipNearest) D = std::floor(D + 0.5);
        return trilinear_at(e, x, y, D, 1, out);
    }
    case SampleMethod::Aniso: return sample_aniso(e, x, y, ax, ay, bx, by, out);
    case SampleMethod::Ripmap:
        return sample_ripmap(e, x, y, std::fabs(ax) + std::fabs(bx),
                             std::fabs(ay) + std::fabs(by), out);
    case SampleMethod::Sat: {
        // Bounding box of the parallelogram, at least one texel wide.
        const double hx = std::max(0.5, 0.5 * (std::fabs(ax) + std::fabs(bx)));
        const double hy = std::max(0.5, 0.5 * (std::fabs(ay) + std::fabs(by)));
        return sample_sat(e, x - hx, y - hy, x + hx, y + hy, out);
    }
    case SampleMethod::Ewa: return sample_ewa(e, x, y, ax, ay, bx, by, out);
    case SampleMethod::Auto: {
        // The same axes as aniso: major = max(|a|, |b|), minor = min(|a|, |b|).
        double la = std::sqrt(ax * ax + ay * ay), lb = std::sqrt(bx * bx + by * by);
        if (la < lb) std::swap(la, lb);
        const MethodChoice c = m_auto->choose(la, lb);
        switch (c.method) {
        case SampleMethod::Bilinear: add_bilinear(L0, x, y, e.k, 1, out); return 4;
        case SampleMethod::Aniso: {
            const bool a_major = ax * ax + ay * ay >= bx * bx + by * by;
            return aniso_probes(e, x, y, a_major ? ax : bx, a_major ? ay : by, la,
                                std::max(1, c.probes), out);
        }
        case SampleMethod::Ewa: return sample_ewa(e, x, y, ax, ay, bx, by, out);
        default: return trilinear_at(e, x, y, la > 0 ? std::log2(la) : 0, 1, out);
        }
    }
    }
    return 0;
}

}  // namespace texkit
