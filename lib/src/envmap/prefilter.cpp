// Prefiltered image-based lighting (texkit/envmap/prefilter.h): GGX radiance mip chain,
// irradiance cube, SH9 projection and the DFG table. Hand-written: no Debian package
// prefilters environment maps (cmft and Filament's cmgen are not packaged).
#include "texkit/envmap/prefilter.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "envmap/envmap_pvt.h"
#include "texkit/mip/mipmap.h"

namespace texkit {

std::optional<RoughnessMap> parse_roughness_map(std::string_view name) {
    if (name == "linear") return RoughnessMap::Linear;
    if (name == "filament") return RoughnessMap::Filament;
    return std::nullopt;
}

std::string_view to_string(RoughnessMap m) {
    return m == RoughnessMap::Filament ? "filament" : "linear";
}

double level_roughness(RoughnessMap m, int level, int levels) {
    if (levels <= 1 || level <= 0) return 0;
    const double lod = std::min(1.0, double(level) / double(levels - 1));
    // Filament: the root of lod = r (2 - r) in [0, 1].
    return m == RoughnessMap::Filament ? 1 - std::sqrt(1 - lod) : lod;
}

namespace {

// Hammersley point i of n: (i / n, radical inverse of i in base 2).
inline void hammersley(uint32_t i, uint32_t n, double* u, double* v) {
    uint32_t b = i;
    b = (b << 16u) | (b >> 16u);
    b = ((b & 0x55555555u) << 1u) | ((b & 0xAAAAAAAAu) >> 1u);
    b = ((b & 0x33333333u) << 2u) | ((b & 0xCCCCCCCCu) >> 2u);
    b = ((b & 0x0F0F0F0Fu) << 4u) | ((b & 0xF0F0F0F0u) >> 4u);
    b = ((b & 0x00FF00FFu) << 8u) | ((b & 0xFF00FF00u) >> 8u);
    *u = (i + 0.5) / n;  // centred in its stratum, so u never reaches 0 or 1
    *v = double(b) * (1.0 / 4294967296.0);
}

// GGX half vector about +Z for the sample point (u, v): cos^2 theta_h =
// (1 - u) / (1 + (alpha^2 - 1) u), phi = 2 pi v; pdf(h) = D(h) (n.h).
inline Dir3 ggx_half(double u, double v, double alpha) {
    const double a2 = alpha * alpha;
    const double c2 = (1 - u) / (1 + (a2 - 1) * u);
    const double c = std::sqrt(c2), s = std::sqrt(std::max(0.0, 1 - c2));
    const double phi = 2 * kPi * v;
    return {s * std::cos(phi), s * std::sin(phi), c};
}

inline double ggx_d(double noh, double alpha) {
    const double a2 = alpha * alpha;
    const double f = noh * noh * (a2 - 1) + 1;
    return a2 / (kPi * f * f);
}

inline Dir3 cross(Dir3 a, Dir3 b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

// An orthonormal frame (t, b, n) about n (unit).
inline void frame(Dir3 n, Dir3* t, Dir3* b) {
    const Dir3 up = std::fabs(n.y) < 0.999 ? Dir3{0, 1, 0} : Dir3{1, 0, 0};
    *t = normalize(cross(up, n));
    *b = cross(n, *t);
}

// A cube mip pyramid whose faces carry a one-texel border copied from the neighbouring
// faces (the nearest texel of the same level across the edge), so that bilinear
// lookups are continuous over seams. Levels follow the floor rule (box filter).
class CubePyramid {
public:
    static Result<CubePyramid> create(const EnvImage& cube, const Executor& exec) {
        CubePyramid p;
        p.m_c = cube.channels();
        const int n0 = cube.planes[0].width();
        MipmapOptions mo;
        mo.filter = FilterKind::Box;
        mo.alpha_channel = -1;
        mo.premultiply = false;
        std::vector<std::vector<Image>> faces(6);  // faces[f][level]
        for (int f = 0; f < 6; ++f) {
            auto chain = build_mip_chain(cube.planes[f].cview(), mo, exec);
            if (!chain) return chain.error();
            faces[f].push_back(Image::copy_of(cube.planes[f].cview()));
            for (Image& l : chain.value()) faces[f].push_back(std::move(l));
        }
        for (size_t l = 0; l < faces[0].size(); ++l) {
            p.m_sizes.push_back(faces[0][l].width());
            if (Status s = p.add_level(faces, l); !s) return s.error();
        }
        p.m_n0 = n0;
        return p;
    }

    int levels() const { return int(m_sizes.size()); }
    int channels() const { return m_c; }

    // Trilinear lookup at direction d (any length > 0) and fractional level lod;
    // adds weight * value to acc[0..channels).
    void lookup(Dir3 d, double lod, float weight, float* acc) const {
        const CubeCoord cc = cube_coords(d);
        lod = std::clamp(lod, 0.0, double(levels() - 1));
        const int l0 = int(lod);
        const float fl = float(lod - l0);
        float a[4], b[4];
        bilinear(l0, cc, a);
        if (fl > 0 && l0 + 1 < levels()) {
            bilinear(l0 + 1, cc, b);
            for (int c = 0; c < m_c; ++c) a[c] += fl * (b[c] - a[c]);
        }
        for (int c = 0; c < m_c; ++c) acc[c] += weight * a[c];
    }

private:
    Status add_level(const std::vector<std::vector<Image>>& faces, size_t l) {
        const int n = faces[0][l].width(), np = n + 2;
        std::vector<Image> padded;
        for (int f = 0; f < 6; ++f) {
            auto img = Image::create(np, np, m_c);
            if (!img) return img.status();
            ConstImageView src = faces[f][l].cview();
            for (int y = -1; y <= n; ++y)
                for (int x = -1; x <= n; ++x) {
                    int q = f, sx = x, sy = y;
                    if (x < 0 || y < 0 || x >= n || y >= n) {
                        // The border texel's centre extended across the edge.
                        const CubeCoord cc =
                            cube_coords(cube_direction(f, (x + 0.5) / n, (y + 0.5) / n));
                        q = cc.face;
                        sx = std::clamp(int(cc.s * n), 0, n - 1);
                        sy = std::clamp(int(cc.t * n), 0, n - 1);
                    }
                    const float* s = (q == f ? src : faces[q][l].cview()).pixel(sx, sy);
                    std::copy_n(s, m_c, img->view().pixel(x + 1, y + 1));
                }
            padded.push_back(std::move(img.value()));
        }
        m_levels.push_back(std::move(padded));
        return {};
    }

    void bilinear(int l, const CubeCoord& cc, float* out) const {
        const int n = m_sizes[size_t(l)];
        const ConstImageView v = m_levels[size_t(l)][size_t(cc.face)].cview();
        // Padded texel coordinates: texel i of the face is at i + 1.
        const double x = cc.s * n + 0.5, y = cc.t * n + 0.5;
        const int x0 = std::clamp(int(x), 0, n), y0 = std::clamp(int(y), 0, n);
        const float fx = float(x - x0), fy = float(y - y0);
        const float* p00 = v.pixel(x0, y0);
        const float* p10 = v.pixel(x0 + 1, y0);
        const float* p01 = v.pixel(x0, y0 + 1);
        const float* p11 = v.pixel(x0 + 1, y0 + 1);
        for (int c = 0; c < m_c; ++c) {
            const float top = p00[c] + fx * (p10[c] - p00[c]);
            const float bot = p01[c] + fx * (p11[c] - p01[c]);
            out[c] = top + fy * (bot - top);
        }
    }

    int m_c = 0, m_n0 = 0;
    std::vector<int> m_sizes;
    std::vector<std::vector<Image>> m_levels;  // [level][face], padded
};

// One GGX sample in the frame of R (z = R): direction, weight n.l, source lod.
struct LobeSample {
    Dir3 l;
    float weight;
    double lod;
};

// The sample set of one level: K Hammersley half vectors reflected about +Z, kept where
// n.l > 0. lod (filtered importance sampling): half the log2 of the ratio of the
// sample's solid angle 1 / (K pdf(l)), pdf(l) = D(h) / 4 for n = v, to the source
// texel's mean solid angle 4 pi / (6 n0^2), plus Krivanek's bias of 1.
std::vector<LobeSample> lobe_samples(double alpha, int K, int n0, bool filtered) {
    std::vector<LobeSample> s;
    const double texel = 4 * kPi / (6.0 * n0 * n0);
    for (int k = 0; k < K; ++k) {
        double u, v;
        hammersley(uint32_t(k), uint32_t(K), &u, &v);
        const Dir3 h = ggx_half(u, v, alpha);
        const Dir3 l = {2 * h.z * h.x, 2 * h.z * h.y, 2 * h.z * h.z - 1};
        if (l.z <= 0) continue;
        double lod = 0;
        if (filtered) {
            const double pdf = ggx_d(h.z, alpha) / 4;
            lod = std::max(0.0, 0.5 * std::log2(1.0 / (K * pdf * texel)) + 1);
        }
        s.push_back({l, float(l.z), lod});
    }
    return s;
}

// Samples per texel from the error model measured against brute-force integration
// (tests/unit/test_prefilter.cpp, RadianceMatchesBruteForce): the RMS relative error
// falls as about K^-0.85 and grows with roughness (wider lobes see more of the map per
// sample footprint); K = 192 (1 + 7 r^2), rounded up to a power of two, keeps it near
// 0.5% at every roughness (256 samples at r = 0.2, 2048 at r = 1), and a target E
// scales K by (0.005 / E)^(1 / 0.85).
int level_samples(const RadianceOptions& o, double r) {
    if (o.samples > 0) return o.samples;
    const double need = std::pow(0.005 / o.target_error, 1 / 0.85) * 192 * (1 + 7 * r * r);
    int K = 32;
    while (K < 4096 && K < need) K *= 2;
    return K;
}

Result<EnvImage> filter_level(const CubePyramid& src, int n,
                              const std::vector<LobeSample>& s, const Executor& exec) {
    const int C = src.channels();
    auto allocated = allocate_env_uninitialized(EnvProjection::Cube, n, n, C);
    if (!allocated) return allocated.error();
    EnvImage& out = allocated.value();
    float wsum = 0;
    for (const LobeSample& x : s) wsum += x.weight;
    const size_t rows = size_t(6) * n;
    const size_t work = std::max<size_t>(1, size_t(n) * s.size());
    const size_t grain = std::max<size_t>(1, 262144 / work);
    exec.parallel_for(0, rows, grain, [&](size_t r0, size_t r1) {
        for (size_t r = r0; r < r1; ++r) {
            const int f = int(r / size_t(n)), y = int(r % size_t(n));
            for (int x = 0; x < n; ++x) {
                const Dir3 R = cube_direction(f, (x + 0.5) / n, (y + 0.5) / n);
                Dir3 t, b;
                frame(R, &t, &b);
                float acc[4] = {0, 0, 0, 0};
                for (const LobeSample& k : s) {
                    const Dir3 l = {t.x * k.l.x + b.x * k.l.y + R.x * k.l.z,
                                    t.y * k.l.x + b.y * k.l.y + R.y * k.l.z,
                                    t.z * k.l.x + b.z * k.l.y + R.z * k.l.z};
                    src.lookup(l, k.lod, k.weight, acc);
                }
                float* o = out.planes[size_t(f)].view().pixel(x, y);
                for (int c = 0; c < C; ++c) o[c] = acc[c] / wsum;
            }
        }
    });
    return std::move(out);
}

}  // namespace

Result<RadianceCube> prefilter_radiance(const EnvImage& input, const RadianceOptions& o,
                                        const Executor& exec) {
    if (Status s = input.validate(); !s) return s.error();
    if (input.channels() > 4)
        return Error{ErrorCode::InvalidArgument,
                     "prefiltering takes at most 4 channels, got " +
                         std::to_string(input.channels())};
    if (!(o.target_error > 0 && o.target_error < 1))
        return Error{ErrorCode::InvalidArgument,
                     "the radiance target error must be in (0, 1), got " +
                         std::to_string(o.target_error)};
    const int N = o.face_size > 0
                      ? o.face_size
                      : std::min(512, auto_env_size(input, EnvProjection::Cube));
    int max_levels = 1;
    while ((N >> max_levels) >= 1) ++max_levels;
    int L = o.levels;
    if (L <= 0) L = std::max(1, max_levels - 2);
    if (L > max_levels)
        return Error{ErrorCode::InvalidArgument,
                     std::to_string(L) + " levels requested: a face of " +
                         std::to_string(N) + " has at most " + std::to_string(max_levels) +
                         " levels"};
    auto level0 = convert_env(input, EnvProjection::Cube, N, {}, exec);
    if (!level0) return level0.error();
    auto pyramid = CubePyramid::create(level0.value(), exec);
    if (!pyramid) return pyramid.error();
    RadianceCube out;
    out.levels.push_back(std::move(level0.value()));
    out.roughness.push_back(level_roughness(o.roughness_map, 0, L));
    out.samples.push_back(0);
    for (int i = 1; i < L; ++i) {
        const int n = std::max(1, N >> i);
        const double r = level_roughness(o.roughness_map, i, L);
        // alpha = r^2, kept above 1e-4 so that D stays finite.
        const double alpha = std::max(1e-4, r * r);
        const int K = level_samples(o, r);
        const auto samples = lobe_samples(alpha, K, N, o.filtered);
        auto lvl = filter_level(pyramid.value(), n, samples, exec);
        if (!lvl) return lvl.error();
        out.levels.push_back(std::move(lvl.value()));
        out.roughness.push_back(r);
        out.samples.push_back(K);
    }
    return out;
}

namespace {
// A cube of face n as flat arrays: texel-centre directions, solid angles, values.
struct FlatCube {
    std::vector<float> dir, omega, value;  // 3, 1 and C floats per texel
    int channels = 0;
};

Result<FlatCube> flat_cube(const EnvImage& input, int n, const Executor& exec) {
    auto cube = convert_env(input, EnvProjection::Cube, n, {}, exec);
    if (!cube) return cube.error();
    FlatCube fc;
    fc.channels = cube->channels();
    for (int f = 0; f < 6; ++f)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const Dir3 d = cube_direction(f, (x + 0.5) / n, (y + 0.5) / n);
                fc.dir.insert(fc.dir.end(), {float(d.x), float(d.y), float(d.z)});
                fc.omega.push_back(float(cube_texel_solid_angle(n, x, y)));
                const float* v = cube->planes[size_t(f)].cview().pixel(x, y);
                fc.value.insert(fc.value.end(), v, v + fc.channels);
            }
    return fc;
}
}  // namespace

Result<EnvImage> prefilter_irradiance(const EnvImage& input, const IrradianceOptions& o,
                                      const Executor& exec) {
    if (Status s = input.validate(); !s) return s.error();
    if (o.face_size < 1 || o.source_size < 1)
        return Error{ErrorCode::InvalidArgument, "irradiance face sizes must be >= 1"};
    auto src = flat_cube(input, o.source_size, exec);
    if (!src) return src.error();
    const FlatCube& fc = src.value();
    const int C = fc.channels, n = o.face_size;
    const size_t K = fc.omega.size();
    auto allocated = allocate_env_uninitialized(EnvProjection::Cube, n, n, C);
    if (!allocated) return allocated.error();
    EnvImage& out = allocated.value();
    const size_t grain = std::max<size_t>(1, (size_t(1) << 22) / (size_t(n) * K));
    exec.parallel_for(0, size_t(6) * n, grain, [&](size_t r0, size_t r1) {
        std::vector<double> acc(static_cast<size_t>(C));
        for (size_t r = r0; r < r1; ++r) {
            const int f = int(r / size_t(n)), y = int(r % size_t(n));
            for (int x = 0; x < n; ++x) {
                const Dir3 nd = cube_direction(f, (x + 0.5) / n, (y + 0.5) / n);
                const float nx = float(nd.x), ny = float(nd.y), nz = float(nd.z);
                std::fill(acc.begin(), acc.end(), 0.0);
                double den = 0;
                for (size_t k = 0; k < K; ++k) {
                    const float* d = &fc.dir[3 * k];
                    const float c = nx * d[0] + ny * d[1] + nz * d[2];
                    if (c <= 0) continue;
                    const double w = double(c) * fc.omega[k];
                    den += w;
                    for (int ch = 0; ch < C; ++ch)
                        acc[size_t(ch)] += w * fc.value[k * C + ch];
                }
                float* o2 = out.planes[size_t(f)].view().pixel(x, y);
                for (int ch = 0; ch < C; ++ch) o2[ch] = float(acc[size_t(ch)] / den);
            }
        }
    });
    return std::move(out);
}

std::array<double, 9> sh9_basis(Dir3 d) {
    d = normalize(d);
    const double x = d.x, y = d.y, z = d.z;
    return {0.282094791773878,
            0.488602511902920 * y,
            0.488602511902920 * z,
            0.488602511902920 * x,
            1.092548430592079 * x * y,
            1.092548430592079 * y * z,
            0.315391565252520 * (3 * z * z - 1),
            1.092548430592079 * x * z,
            0.546274215296040 * (x * x - y * y)};
}

Result<Sh9> project_sh9(const EnvImage& input, const Executor& exec, int face_size) {
    if (Status s = input.validate(); !s) return s.error();
    auto src = flat_cube(input, face_size, exec);
    if (!src) return src.error();
    const FlatCube& fc = src.value();
    const int C = std::min(4, fc.channels);
    using Acc = std::array<double, 36>;
    // Fixed chunks combined in order: the same sums for any thread count.
    const Acc sum = exec.parallel_reduce(
        0, fc.omega.size(), 4096, Acc{},
        [&](size_t b, size_t e) {
            Acc a{};
            for (size_t k = b; k < e; ++k) {
                const auto y =
                    sh9_basis({fc.dir[3 * k], fc.dir[3 * k + 1], fc.dir[3 * k + 2]});
                for (int i = 0; i < 9; ++i)
                    for (int c = 0; c < C; ++c)
                        a[size_t(i * 4 + c)] +=
                            y[size_t(i)] * fc.omega[k] * fc.value[k * fc.channels + c];
            }
            return a;
        },
        [](Acc a, const Acc& b) {
            for (size_t i = 0; i < a.size(); ++i) a[i] += b[i];
            return a;
        });
    Sh9 out;
    out.channels = C;
    out.coefficients.resize(9);
    for (int i = 0; i < 9; ++i)
        for (int c = 0; c < 4; ++c)
            out.coefficients[size_t(i)][size_t(c)] = c < C ? sum[size_t(i * 4 + c)] : 0.0;
    return out;
}

namespace {
// Smith visibility terms, returned as G / (4 n.l n.v) so that the DFG integrand under
// GGX importance sampling is vis * 4 (v.h) (n.l) / (n.h).
inline double vis_schlick(double nov, double nol, double alpha) {
    const double k = alpha / 2;
    const double g = (nov / (nov * (1 - k) + k)) * (nol / (nol * (1 - k) + k));
    return g / (4 * nol * nov);
}
inline double vis_height_correlated(double nov, double nol, double alpha) {
    const double a2 = alpha * alpha;
    const double gv = nol * std::sqrt(nov * nov * (1 - a2) + a2);
    const double gl = nov * std::sqrt(nol * nol * (1 - a2) + a2);
    return 0.5 / (gv + gl);
}
}  // namespace

// The DFG integrals at (n.v, alpha), integral over h of f (n.l) 4 (v.h) dh, by the
// midpoint rule on an m x m grid: m rows in t with theta_h = atan(alpha tan(pi t / 2))
// (dense where D is, and smooth at both ends: the plain GGX warp has a 1 / cos theta_h
// singularity at the horizon that the midpoint rule misses), and in each row m azimuths
// over only the arc of phi_h where v.h > 0 and n.l > 0 (cos phi_h > c_min, solved in
// closed form), so the integrand has no cut inside the grid. Symmetric in phi_h: the
// arc [0, phi_max] counts twice.
void dfg_texel(double nov, double alpha, int m, bool correlated, double* scale,
               double* bias) {
    const double sv = std::sqrt(std::max(0.0, 1 - nov * nov)), cv = nov;
    const Dir3 v = {sv, 0, cv};
    double a = 0, b = 0;
    for (int i = 0; i < m; ++i) {
        const double T = std::tan(kPi / 2 * (i + 0.5) / m);
        const double th = std::atan(alpha * T);
        const double dth = alpha * (kPi / 2) * (1 + T * T) / (1 + alpha * alpha * T * T);
        const double st = std::sin(th), ct = std::cos(th);
        // n.l = 2 (v.h) ct - cv > 0 and v.h = sv st cos(phi) + cv ct > 0.
        double cmin = -1;
        if (sv * st > 0)
            cmin =
                std::max(cv * (1 - 2 * ct * ct) / (2 * sv * st * ct), -cv * ct / (sv * st));
        else if (2 * cv * ct * ct - cv <= 0)
            continue;
        if (cmin >= 1) continue;
        const double phimax = std::acos(std::max(-1.0, cmin));
        double ra = 0, rb = 0;
        for (int j = 0; j < m; ++j) {
            const double phi = phimax * (j + 0.5) / m;
            const Dir3 h = {st * std::cos(phi), st * std::sin(phi), ct};
            const double voh = dot(v, h);
            const double nol = 2 * voh * ct - cv;
            if (nol <= 0 || voh <= 0) continue;  // rounding at the arc's end
            const double vis = correlated ? vis_height_correlated(nov, nol, alpha)
                                          : vis_schlick(nov, nol, alpha);
            const double g = vis * nol * 4 * voh;  // f (n.l) 4 (v.h) / D, with F = 1
            const double q = 1 - voh, fc = q * q * q * q * q;  // (1 - v.h)^5
            ra += (1 - fc) * g;
            rb += fc * g;
        }
        // D sin(theta) dtheta/dt / m, times the arc 2 phi_max over its m points.
        const double w = ggx_d(ct, alpha) * st * dth / m * (2 * phimax / m);
        a += ra * w;
        b += rb * w;
    }
    *scale = a;
    *bias = b;
}

Result<Image> brdf_lut(const BrdfLutOptions& o, const Executor& exec) {
    if (o.size < 1 || o.size > 4096 || o.samples < 1)
        return Error{ErrorCode::InvalidArgument,
                     "brdf-lut: size must be 1..4096 and samples >= 1"};
    auto img = Image::create(o.size, o.size, 2);
    if (!img) return img.error();
    const int N = o.size;
    const int m = std::max(1, int(std::lround(std::sqrt(double(o.samples)))));
    ImageView out = img->view();
    exec.parallel_for(0, size_t(N), 1, [&](size_t y0, size_t y1) {
        for (size_t y = y0; y < y1; ++y) {
            const double r = (double(y) + 0.5) / N;
            for (int x = 0; x < N; ++x) {
                double a, b;
                dfg_texel((x + 0.5) / N, r * r, m, o.height_correlated, &a, &b);
                float* p = out.pixel(x, int(y));
                p[0] = float(a);
                p[1] = float(b);
            }
        }
    });
    return img;
}

}  // namespace texkit
