// Environment-map resampling: the footprint-filtered direction lookup (EnvSampler), the
// conversions between projections, the seam-aware cube mip chain and the layout report.
//
// The filter: every input texel is premultiplied by its solid angle and a weight
// channel holding that solid angle is appended; the mip chain of this image is built
// with the box filter, and each level gets a one-texel border copied across the seams
// (so bilinear taps never clamp at a cube edge, the lat-long seam or a pole). Any
// lookup returns filtered(value * omega) / filtered(omega): a solid-angle-weighted mean.
// An output texel is covered by nx x ny sub-samples placed in the output's own texel
// (weighted by the output's solid-angle density there); each sub-sample is a trilinear
// probe at the mip level matching the sub-footprint in input texels (footprint
// assembly: the sub-sample count follows the footprint's anisotropy, up to max_aniso
// per axis, so lat-long rows near the poles are covered along their long axis).
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "envmap/envmap_pvt.h"
#include "texkit/envmap/envmap.h"
#include "texkit/mip/mipmap.h"
#include "texkit/sample/lookup.h"

namespace texkit {
namespace {

// The geometry of one projection at level-0 plane size w x h (texel-space coords).
struct Chart {
    EnvProjection proj = EnvProjection::LatLong;
    int w = 0, h = 0, planes = 1;

    static Chart make(EnvProjection p, int w, int h) {
        return {p, w, h, p == EnvProjection::Cube ? 6 : 1};
    }

    // Direction at texel-space point (x, y) of `plane`; beyond the plane the formulas
    // extend across the seam (used for the border texels). *valid: inside the map.
    Dir3 direction(int plane, double x, double y, bool* valid = nullptr) const {
        const double u = x / w, v = y / h;
        if (proj == EnvProjection::Cube) {
            if (valid) *valid = true;
            return cube_direction(plane, u, v);
        }
        if (proj == EnvProjection::LatLong) {
            if (valid) *valid = true;
            return latlong_direction(u, v);
        }
        return probe_direction(proj, u, v, valid);
    }

    void locate(Dir3 d, int* plane, double* x, double* y) const {
        double u, v;
        if (proj == EnvProjection::Cube) {
            const CubeCoord c = cube_coords(d);
            *plane = c.face;
            u = c.s;
            v = c.t;
        } else {
            *plane = 0;
            if (proj == EnvProjection::LatLong)
                latlong_coords(d, &u, &v);
            else
                probe_coords(proj, d, &u, &v);
        }
        *x = u * w;
        *y = v * h;
    }

    // Solid angle per unit texel area at texel-space (x, y).
    double density(double x, double y) const {
        return param_density(proj, x / w, y / h) / (double(w) * h);
    }

    // Derivative of the texel-space position along the unit tangent t at unit d:
    // (dX, dY) in texels per radian. Degenerate spots (a pole of the lat-long) give a
    // very large but finite value.
    void texel_derivative(Dir3 d, Dir3 t, double* dX, double* dY) const {
        if (proj == EnvProjection::LatLong) {
            // u = 0.5 - phi / 2pi, v = 0.5 - theta / pi with phi = atan2(x, z),
            // theta = asin(y): dphi = (t . e_phi) / rho, dtheta = t . e_theta.
            const double rho = std::max(std::hypot(d.x, d.z), 1e-9);
            const double dphi = (t.x * d.z - t.z * d.x) / (rho * rho);
            const double dtheta = t.y * rho - d.y * (t.x * d.x + t.z * d.z) / rho;
            *dX = -w / (2 * kPi) * dphi;
            *dY = -h / kPi * dtheta;
            return;
        }
        if (proj == EnvProjection::Cube) {
            const CubeCoord c = cube_coords(d);
            const FaceAxes& f = face_axes(c.face);
            const double dc[3] = {d.x, d.y, d.z}, tc[3] = {t.x, t.y, t.z};
            const double ma = std::max(f.ma_sign * dc[f.ma_axis], 1e-9);
            const double dma = f.ma_sign * tc[f.ma_axis];
            const double sc = f.sc_sign * dc[f.sc_axis], dsc = f.sc_sign * tc[f.sc_axis];
            const double tcv = f.tc_sign * dc[f.tc_axis], dtc = f.tc_sign * tc[f.tc_axis];
            // s = (sc/ma + 1)/2: ds = (dsc ma - sc dma) / (2 ma^2); texels = s * n.
            *dX = (dsc * ma - sc * dma) / (2 * ma * ma) * w;
            *dY = (dtc * ma - tcv * dma) / (2 * ma * ma) * h;
            return;
        }
        // Probes and octahedral: one-sided differences, the smaller of the two (one
        // side may cross a fold or the rim where the map jumps).
        constexpr double kStep = 1e-5;
        int p0, p1, p2;
        double x0, y0, x1, y1, x2, y2;
        locate(d, &p0, &x0, &y0);
        locate(normalize(add(d, scale(t, kStep))), &p1, &x1, &y1);
        locate(normalize(sub(d, scale(t, kStep))), &p2, &x2, &y2);
        if (std::hypot(x1 - x0, y1 - y0) <= std::hypot(x2 - x0, y2 - y0)) {
            *dX = (x1 - x0) / kStep;
            *dY = (y1 - y0) / kStep;
        } else {
            *dX = (x0 - x2) / kStep;
            *dY = (y0 - y2) / kStep;
        }
    }

    double texels_per_radian(Dir3 d, Dir3 t) const {
        double a, b;
        texel_derivative(d, t, &a, &b);
        return std::hypot(a, b);
    }
};

// Tangent-plane part of v at unit d, normalised (zero if v is along d).
Dir3 tangent_unit(Dir3 d, Dir3 v) {
    return normalize(sub(v, scale(d, dot(d, v))));
}

// How one footprint is covered. The footprint is the unit square [-0.5, 0.5]^2 of a
// local (x, y) frame (an output texel, or the dx/dy parallelogram) whose image in
// input texels is spanned by the columns of J = [jx jy]. Its singular vectors e1, e2
// (in the local frame) give the long and short axes, of lengths sigma1 >= sigma2 in
// input texels. Probes of size s = 2^lod input texels are laid on a grid along e1, e2
// (n1 x n2, covering the square's extent r1, r2 along each; grid points outside the
// square are skipped): s follows the short axis, so a long thin footprint (a lat-long
// row near a pole) gets many small probes along its length instead of one blurry one.
struct Plan {
    double e1x = 1, e1y = 0, e2x = 0, e2y = 1;
    double r1 = 0.5, r2 = 0.5;
    int n1 = 1, n2 = 1;
    double lod = 0;
    // Box probes: each averages the bilinear reconstruction over the axis-aligned
    // bounding box (bx x by level-0 texels) of its share of the footprint, exactly, at
    // mip level `level` (the box spans 2..4 texels there, or less at level 0). Unlike
    // point samples, boxes that tile the footprint count every input texel once: a
    // point light keeps its energy.
    bool box = false;
    bool smooth = false;  // bilinear reconstruction under the box (else adaptive)
    double bx = 1, by = 1;
    int level = 0;
    // The k-th grid point in the local frame; false if outside the square.
    bool offset(int i, int j, double* ox, double* oy) const {
        const double a = -r1 + (i + 0.5) * 2 * r1 / n1, b = -r2 + (j + 0.5) * 2 * r2 / n2;
        *ox = a * e1x + b * e2x;
        *oy = a * e1y + b * e2y;
        return std::fabs(*ox) <= 0.5 + 1e-9 && std::fabs(*oy) <= 0.5 + 1e-9;
    }
};

constexpr int kMaxProbes = 2048;  // per footprint; beyond it the probes grow instead

// plan_footprint's grid case (footprints not strongly anisotropic): fills p's grid,
// box and level from the Jacobian, the probe size s (level-0 texels), the footprint's
// column lengths lx, ly, at least ms probes across a side longer than a texel, at most
// cap probes.
void grid_plan(Plan& p, double jxx, double jxy, double jyx, double jyy, double lx,
               double ly, double s, int ms, int cap) {
    // Not strongly anisotropic: a grid along the local axes, whose cells tile the
    // square exactly; each probe is the bounding box of its cell's parallelogram.
    p.e1x = 1;
    p.e1y = 0;
    p.e2x = 0;
    p.e2y = 1;
    p.r1 = p.r2 = 0.5;
    p.n1 = std::max(1, int(std::ceil(lx / s - 1e-9)));
    p.n2 = std::max(1, int(std::ceil(ly / s - 1e-9)));
    if (lx > 1) p.n1 = std::max(p.n1, std::min(ms, cap));
    if (ly > 1) p.n2 = std::max(p.n2, std::min(ms, cap));
    while (double(p.n1) * p.n2 > cap) {
        p.n1 = std::max(1, p.n1 / 2);
        p.n2 = std::max(1, p.n2 / 2);
    }
    p.box = true;
    p.smooth = true;
    p.bx = std::max(1e-6, std::fabs(jxx) / p.n1 + std::fabs(jyx) / p.n2);
    p.by = std::max(1e-6, std::fabs(jxy) / p.n1 + std::fabs(jyy) / p.n2);
    p.level = std::max(0, int(std::floor(std::log2(std::min(p.bx, p.by)))));
}

// plan_footprint's strongly anisotropic case: boxes bounding the probe's rectangle along
// J's left singular vectors (s1 >= s2 the singular values; p's frame and grid set).
void rotated_plan(Plan& p, double jxx, double jxy, double jyx, double jyy, double s1,
                  double s2) {
    // The probe's rectangle in input texels: sides L1, L2 along u1 = J e1 / s1 and
    // u2 = J e2 / s2 (orthogonal: J's left singular vectors).
    const double u1x = (jxx * p.e1x + jyx * p.e1y) / s1,
                 u1y = (jxy * p.e1x + jyy * p.e1y) / s1;
    double u2x = -u1y, u2y = u1x;
    if (s2 > 1e-9) {
        u2x = (jxx * p.e2x + jyx * p.e2y) / s2;
        u2y = (jxy * p.e2x + jyy * p.e2y) / s2;
    }
    const double L1 = s1 * 2 * p.r1 / p.n1, L2 = s2 * 2 * p.r2 / p.n2;
    p.box = true;
    p.bx = std::max(1e-6, std::fabs(u1x) * L1 + std::fabs(u2x) * L2);
    p.by = std::max(1e-6, std::fabs(u1y) * L1 + std::fabs(u2y) * L2);
    p.level = std::max(0, int(std::floor(std::log2(std::min(p.bx, p.by)))));
}

Plan plan_footprint(double jxx, double jxy, double jyx, double jyy, int min_samples,
                    int max_aniso) {
    Plan p;
    auto bad = [](double v) { return !std::isfinite(v); };
    if (bad(jxx) || bad(jxy) || bad(jyx) || bad(jyy)) jxx = jxy = jyx = jyy = 1e6;
    // J^T J = [[a, b], [b, c]]: eigenvalues sigma^2, eigenvectors in the local frame.
    const double a = jxx * jxx + jxy * jxy, c = jyx * jyx + jyy * jyy;
    const double b = jxx * jyx + jxy * jyy;
    const double mean = 0.5 * (a + c), dev = std::sqrt(0.25 * (a - c) * (a - c) + b * b);
    const double s1 = std::sqrt(mean + dev), s2 = std::sqrt(std::max(0.0, mean - dev));
    if (s1 <= 1) {
        // Magnification: one probe over the footprint's bounding box (smaller than a
        // texel: its kernel is then close to bilinear, see box_probe).
        p.box = true;
        p.smooth = true;
        p.bx = std::max(1e-6, std::fabs(jxx) + std::fabs(jyx));
        p.by = std::max(1e-6, std::fabs(jxy) + std::fabs(jyy));
        return p;
    }
    if (std::fabs(b) > 1e-12 * (a + c)) {
        const double l1 = mean + dev;
        const double vx = b, vy = l1 - a, n = std::hypot(vx, vy);
        p.e1x = vx / n;
        p.e1y = vy / n;
    } else if (c > a) {
        p.e1x = 0;
        p.e1y = 1;
    }
    p.e2x = -p.e1y;
    p.e2y = p.e1x;
    // Half-extent of the unit square along each axis.
    p.r1 = 0.5 * (std::fabs(p.e1x) + std::fabs(p.e1y));
    p.r2 = 0.5 * (std::fabs(p.e2x) + std::fabs(p.e2y));
    // Probe size from the short axis (at least min_samples across it when it covers
    // more than one texel), and no more than max_aniso^2 ... kMaxProbes probes.
    const int ms = std::max(1, min_samples);
    double s = std::max(1.0, s2 / ms);
    const int cap = std::clamp(max_aniso * max_aniso, 1, kMaxProbes);
    for (int iter = 0; iter < 64; ++iter) {
        p.n1 = std::max(1, int(std::ceil(2 * p.r1 * s1 / s - 1e-9)));
        p.n2 = std::max(1, int(std::ceil(2 * p.r2 * s2 / s - 1e-9)));
        if (s1 > 1) p.n1 = std::max(p.n1, std::min(ms, cap));
        if (double(p.n1) * p.n2 <= cap) break;
        s *= std::sqrt(double(p.n1) * p.n2 / cap) * 1.01;
    }
    p.lod = s > 1 ? std::log2(s) : 0;
    const double lx = std::hypot(jxx, jxy), ly = std::hypot(jyx, jyy);
    if (s1 <= 64 * std::max(s2, 1.0) &&
        double(std::ceil(lx / s)) * std::ceil(ly / s) <= cap) {
        grid_plan(p, jxx, jxy, jyx, jyy, lx, ly, s, ms, cap);
        return p;
    }
    rotated_plan(p, jxx, jxy, jyx, jyy, s1, s2);
    return p;
}

// Solid-angle weight of a level-0 texel, normalised so that the mean is about 1.
double texel_weight(const Chart& c, int i, int j) {
    if (c.proj == EnvProjection::Cube || c.proj == EnvProjection::LatLong)
        return texel_solid_angle(c.proj, c.w, c.h, i, j);
    // A probe texel whose centre is outside the disc holds no direction: weight 0.
    bool valid = true;
    c.direction(0, i + 0.5, j + 0.5, &valid);
    if (!valid) return 0;
    // 2 x 2 quadrature of the density (zero outside a probe's disc).
    double s = 0;
    for (int b = 0; b < 2; ++b)
        for (int a = 0; a < 2; ++a) s += c.density(i + 0.25 + 0.5 * a, j + 0.25 + 0.5 * b);
    return s / 4;
}

}  // namespace

struct EnvSampler::Impl {
    Chart chart;
    int channels = 0;  // of the input; the stored levels have channels + 1
    // levels[l][plane]: (w_l + 2) x (h_l + 2) padded, premultiplied by solid angle.
    std::vector<std::vector<Image>> levels;
    std::vector<LevelSize> sizes;

    // acc[0..channels] += weight * trilinear(plane, x, y, lod) (premultiplied + weight).
    void probe(int plane, double x, double y, double lod, float weight, float* acc,
               float* tmp) const {
        const int last = int(levels.size()) - 1;
        lod = std::clamp(lod, 0.0, double(last));
        const int l0 = std::min(int(lod), last);
        const double f = lod - l0;
        const int nc = channels + 1;
        auto level_lookup = [&](int l, float wgt) {
            const LevelSize& sz = sizes[l];
            const double lx = x * sz.width / chart.w + 1, ly = y * sz.height / chart.h + 1;
            bilinear_lookup(levels[l][plane].cview(), lx, ly, WrapMode::Clamp,
                            WrapMode::Clamp, tmp);
            for (int c = 0; c < nc; ++c) acc[c] += wgt * tmp[c];
        };
        if (f < 1e-4 || l0 == last) {
            level_lookup(l0, weight);
        } else {
            level_lookup(l0, float(weight * (1 - f)));
            level_lookup(l0 + 1, float(weight * f));
        }
    }

    // acc[0..channels] += the average over the box of bx x by level-0 texels centred at
    // (x, y) of the bilinear reconstruction of the level read. The reconstruction has
    // each texel's own integral, so boxes that tile a footprint weigh every input texel
    // by exactly its area (a point light keeps its energy), and a box much smaller than
    // a texel is a bilinear lookup (upsizing interpolates smoothly). The level is the
    // given one, raised while the box would need more than ~80 texels. Border texels
    // carry the neighbours across the seams; a box reaching beyond them repeats them.
    void box_probe(int plane, double x, double y, double bx, double by, int level,
                   bool smooth, float* acc) const {
        const int last = int(levels.size()) - 1;
        int l = std::clamp(level, 0, last);
        double sx, sy;
        for (;; ++l) {
            sx = bx * sizes[l].width / chart.w;
            sy = by * sizes[l].height / chart.h;
            if ((sx + 2) * (sy + 2) <= 80 || l == last) break;
        }
        const LevelSize& sz = sizes[l];
        double wx[16], wy[16];
        int ix0, iy0;
        const int nx = axis_weights(x * sz.width / chart.w, sx, smooth, wx, &ix0);
        const int ny = axis_weights(y * sz.height / chart.h, sy, smooth, wy, &iy0);
        ConstImageView img = levels[l][plane].cview();
        const int nc = channels + 1;
        for (int b = 0; b < ny; ++b) {
            if (!(wy[b] > 0)) continue;
            const int jj = std::clamp(iy0 + b, -1, sz.height) + 1;
            for (int a = 0; a < nx; ++a) {
                if (!(wx[a] > 0)) continue;
                const int ii = std::clamp(ix0 + a, -1, sz.width) + 1;
                const float w = float(wx[a] * wy[b]);
                const float* t = img.pixel(ii, jj);
                for (int c = 0; c < nc; ++c) acc[c] += w * t[c];
            }
        }
    }

    // Weights of texels i0, i0+1, ... for the box [c - side/2, c + side/2] over texels
    // [i, i+1] blurred by a box of width w: the integral over the box of that trapezoid,
    // via its antiderivative G(t) = R(t - i) - R(t - i - 1), R the integral of the ramp
    // step of width w. smooth: w = 1, the bilinear reconstruction (second-order
    // accurate). Otherwise w = max(0, 1 - side): boxes of a texel or more see the texels
    // as constant squares, which keeps energy where boxes overlap (footprints along a
    // lat-long pole) better than the smoother kernel.
    static int axis_weights(double c, double side, bool smooth, double* wt, int* i0) {
        side = std::min(side, 12.0);
        const double w = smooth ? 1.0 : std::clamp(1 - side, 0.0, 1.0);
        const double x0 = c - side / 2, x1 = c + side / 2;
        auto R = [w](double t) {
            if (t <= -w / 2) return 0.0;
            if (t >= w / 2) return t;
            return (t + w / 2) * (t + w / 2) / (2 * w);
        };
        const int first = int(std::floor(x0 - w / 2)), lastI = int(std::floor(x1 + w / 2));
        int n = 0;
        for (int i = first; i <= lastI && n < 16; ++i, ++n)
            wt[n] = (R(x1 - i) - R(x1 - i - 1)) - (R(x0 - i) - R(x0 - i - 1));
        *i0 = first;
        return n;
    }

    void any_probe(const Plan& plan, int plane, double x, double y, float* acc,
                   float* tmp) const {
        if (plan.box)
            box_probe(plane, x, y, plan.bx, plan.by, plan.level, plan.smooth, acc);
        else
            probe(plane, x, y, plan.lod, 1.f, acc, tmp);
    }

    // The plan for the footprint at unit d spanned by the direction differentials dx,
    // dy (tangent vectors; their lengths are the footprint's widths in radians).
    Plan plan(Dir3 d, Dir3 dx, Dir3 dy, int min_samples, int max_aniso) const {
        double jxx = 0, jxy = 0, jyx = 0, jyy = 0;
        const double lx = length(dx), ly = length(dy);
        if (lx > 0) {
            chart.texel_derivative(d, tangent_unit(d, dx), &jxx, &jxy);
            jxx *= lx;
            jxy *= lx;
        }
        if (ly > 0) {
            chart.texel_derivative(d, tangent_unit(d, dy), &jyx, &jyy);
            jyx *= ly;
            jyy *= ly;
        }
        // No footprint is longer than the plane itself (the ring at a pole).
        const double lim = 2.0 * std::max(chart.w, chart.h);
        jxx = std::clamp(jxx, -lim, lim);
        jxy = std::clamp(jxy, -lim, lim);
        jyx = std::clamp(jyx, -lim, lim);
        jyy = std::clamp(jyy, -lim, lim);
        return plan_footprint(jxx, jxy, jyx, jyy, min_samples, max_aniso);
    }

    // levels and sizes from the input (EnvSampler::create; defined there).
    Status build_levels(const EnvImage& input, const Executor& exec);
    Result<Image> weighted_level0(ConstImageView src, double wnorm,
                                  const Executor& exec) const;
    void fill_borders();
};

struct EnvSamplerAccess {
    static const EnvSampler::Impl& get(const EnvSampler& s) { return *s.m_impl; }
};

EnvSampler::EnvSampler() = default;
EnvSampler::~EnvSampler() = default;
EnvSampler::EnvSampler(EnvSampler&&) noexcept = default;
EnvSampler& EnvSampler::operator=(EnvSampler&&) noexcept = default;

int EnvSampler::channels() const {
    return m_impl ? m_impl->channels : 0;
}
EnvProjection EnvSampler::projection() const {
    return m_impl ? m_impl->chart.proj : EnvProjection::LatLong;
}

// Level 0 of one plane: the input times each texel's solid-angle weight (times wnorm),
// the weight itself in channel C, inside a one-texel border (filled by fill_borders).
Result<Image> EnvSampler::Impl::weighted_level0(ConstImageView src, double wnorm,
                                                const Executor& exec) const {
    const int W = src.width, H = src.height, C = channels, NC = C + 1;
    auto padded = Image::create(W + 2, H + 2, NC);
    if (!padded) return padded.error();
    ImageView pv = padded->view();
    ImageView interior(pv.data + pv.row_stride + NC, W, H, NC, pv.row_stride);
    exec.parallel_for(
        0, size_t(H), Executor::row_grain(size_t(W)), [&](size_t y0, size_t y1) {
            for (int y = int(y0); y < int(y1); ++y)
                for (int x = 0; x < W; ++x) {
                    const float wgt = float(texel_weight(chart, x, y) * wnorm);
                    const float* s = src.pixel(x, y);
                    float* d = interior.pixel(x, y);
                    for (int c = 0; c < C; ++c) d[c] = s[c] * wgt;
                    d[C] = wgt;
                }
        });
    return padded;
}

// levels[l][plane] and sizes: level 0 weighted (weighted_level0), levels >= 1 its box
// mip chain, each copied inside a one-texel border.
Status EnvSampler::Impl::build_levels(const EnvImage& input, const Executor& exec) {
    const int W = chart.w, H = chart.h, NC = channels + 1;
    // Normalise the weights to a mean of ~1 (4 pi spread over all texels).
    const double wnorm = double(W) * H * chart.planes / (4 * kPi);
    MipmapOptions mo;
    mo.filter = FilterKind::Box;
    mo.wrap_s = chart.proj == EnvProjection::LatLong ? WrapMode::Repeat : WrapMode::Clamp;
    mo.wrap_t = WrapMode::Clamp;
    mo.alpha_channel = -1;
    mo.premultiply = false;
    for (int p = 0; p < chart.planes; ++p) {
        auto padded = weighted_level0(input.planes[p].cview(), wnorm, exec);
        if (!padded) return padded.error();
        ImageView pv = padded->view();
        const ConstImageView interior(pv.data + pv.row_stride + NC, W, H, NC,
                                      pv.row_stride);
        auto chain = build_mip_chain(interior, mo, exec);
        if (!chain) return chain.error();
        if (p == 0) {
            sizes.push_back({W, H});
            for (const Image& l : chain.value()) sizes.push_back({l.width(), l.height()});
            levels.resize(sizes.size());
        }
        levels[0].push_back(std::move(padded.value()));
        // Pad levels >= 1 (copy the interior).
        for (size_t l = 1; l < sizes.size(); ++l) {
            const Image& src = chain.value()[l - 1];
            auto level = Image::create(src.width() + 2, src.height() + 2, NC);
            if (!level) return level.error();
            for (int y = 0; y < src.height(); ++y)
                std::copy_n(src.cview().row(y), size_t(src.width()) * NC,
                            level->view().pixel(1, y + 1));
            levels[l].push_back(std::move(level.value()));
        }
    }
    return {};
}

// Borders: each border texel's centre, extended beyond the plane, is a direction on
// the other side of the seam; copy the texel of the same level found there.
void EnvSampler::Impl::fill_borders() {
    const int W = chart.w, H = chart.h, NC = channels + 1;
    for (size_t l = 0; l < sizes.size(); ++l) {
        const int wl = sizes[l].width, hl = sizes[l].height;
        for (int p = 0; p < chart.planes; ++p) {
            ImageView dst = levels[l][p].view();
            auto fill = [&](int i, int j) {
                const Dir3 d = chart.direction(p, (i + 0.5) * W / double(wl),
                                               (j + 0.5) * H / double(hl));
                int q;
                double x, y;
                chart.locate(d, &q, &x, &y);
                const int xi = std::clamp(int(std::floor(x * wl / W)), 0, wl - 1);
                const int yi = std::clamp(int(std::floor(y * hl / H)), 0, hl - 1);
                const float* s = levels[l][q].cview().pixel(xi + 1, yi + 1);
                std::copy_n(s, NC, dst.pixel(i + 1, j + 1));
            };
            for (int i = -1; i <= wl; ++i) {
                fill(i, -1);
                fill(i, hl);
            }
            for (int j = 0; j < hl; ++j) {
                fill(-1, j);
                fill(wl, j);
            }
        }
    }
}

Result<EnvSampler> EnvSampler::create(const EnvImage& input, const Executor& exec) {
    if (Status s = input.validate(); !s) return s;
    auto impl = std::make_unique<Impl>();
    const int W = input.planes[0].width(), H = input.planes[0].height();
    impl->chart = Chart::make(input.projection, W, H);
    impl->channels = input.channels();
    if (Status s = impl->build_levels(input, exec); !s) return s;
    impl->fill_borders();
    EnvSampler s;
    s.m_impl = std::move(impl);
    return s;
}

namespace {
inline void finish(const float* acc, int channels, float* out) {
    const float den = acc[channels];
    if (den > 0 && std::isfinite(den)) {
        for (int c = 0; c < channels; ++c) out[c] = acc[c] / den;
    } else {
        for (int c = 0; c < channels; ++c) out[c] = 0.f;
    }
}
}  // namespace

void EnvSampler::sample(Dir3 d, Dir3 dx, Dir3 dy, float* out, int max_aniso) const {
    const Impl& m = *m_impl;
    const int nc = m.channels + 1;
    std::vector<float> acc(size_t(nc) * 2, 0.f);
    d = normalize(d);
    const Plan plan = m.plan(d, dx, dy, 2, max_aniso);
    for (int j = 0; j < plan.n2; ++j)
        for (int i = 0; i < plan.n1; ++i) {
            double a, b;
            if (!plan.offset(i, j, &a, &b)) continue;
            const Dir3 ds = normalize(add(d, add(scale(dx, a), scale(dy, b))));
            int p;
            double x, y;
            m.chart.locate(ds, &p, &x, &y);
            m.any_probe(plan, p, x, y, acc.data(), acc.data() + nc);
        }
    finish(acc.data(), m.channels, out);
}

void EnvSampler::sample_cone(Dir3 d, double radius, float* out) const {
    d = normalize(d);
    // An orthonormal tangent basis at d.
    const Dir3 helper = std::fabs(d.y) < 0.9 ? Dir3{0, 1, 0} : Dir3{1, 0, 0};
    const Dir3 t1 = tangent_unit(d, helper);
    const Dir3 t2 = {d.y * t1.z - d.z * t1.y, d.z * t1.x - d.x * t1.z,
                     d.x * t1.y - d.y * t1.x};
    sample(d, scale(t1, 2 * radius), scale(t2, 2 * radius), out);
}

void EnvSampler::sample_point(Dir3 d, float* out) const {
    const Impl& m = *m_impl;
    const int nc = m.channels + 1;
    std::vector<float> acc(size_t(nc) * 2, 0.f);
    int p;
    double x, y;
    m.chart.locate(normalize(d), &p, &x, &y);
    m.probe(p, x, y, 0, 1.f, acc.data(), acc.data() + nc);
    finish(acc.data(), m.channels, out);
}

double EnvSampler::texels_per_radian(Dir3 d, Dir3 t) const {
    d = normalize(d);
    return m_impl->chart.texels_per_radian(d, tangent_unit(d, t));
}

double EnvSampler::texel_solid_angle_at(Dir3 d) const {
    const Chart& c = m_impl->chart;
    int p;
    double x, y;
    c.locate(normalize(d), &p, &x, &y);
    const int i = std::clamp(int(std::floor(x)), 0, c.w - 1);
    const int j = std::clamp(int(std::floor(y)), 0, c.h - 1);
    return texel_solid_angle(c.proj, c.w, c.h, i, j);
}

void env_plane_size(EnvProjection p, int size, int* width, int* height) {
    *width = size;
    *height = p == EnvProjection::LatLong ? size / 2 : size;
}

namespace {
Status check_env_size(EnvProjection to, int size) {
    if (size < 1 || size > kMaxImageDimension || (to == EnvProjection::LatLong && size < 2))
        return {ErrorCode::InvalidArgument,
                "output size " + std::to_string(size) + " is out of range"};
    if (to == EnvProjection::LatLong && size % 2 != 0)
        return {
            ErrorCode::InvalidArgument,
            "lat-long width must be even (height = width/2), got " + std::to_string(size)};
    return {};
}
}  // namespace

int auto_env_size(const EnvImage& input, EnvProjection to) {
    if (input.planes.empty()) return 0;
    const double w = input.planes[0].width(), h = input.planes[0].height();
    double count = w * h * double(input.planes.size());
    if (input.projection == EnvProjection::LightProbe ||
        input.projection == EnvProjection::MirrorBall)
        count *= kPi / 4;  // only the disc holds directions
    switch (to) {
    case EnvProjection::Cube: return std::max(1, int(std::lround(std::sqrt(count / 6))));
    case EnvProjection::LatLong:  // w * w/2 = count, w even
        return std::max(2, 2 * int(std::lround(std::sqrt(2 * count) / 2)));
    case EnvProjection::Octahedral: return std::max(1, int(std::lround(std::sqrt(count))));
    default: return std::max(1, int(std::lround(std::sqrt(count * 4 / kPi))));
    }
}

Result<EnvImage> convert_env(const EnvImage& input, EnvProjection to, int size,
                             const EnvConvertOptions& options, const Executor& exec) {
    if (Status s = input.validate(); !s) return s;
    if (Status s = check_env_size(to, size); !s) return s;
    if (auto direct = convert_env_direct(input, to, size, options.orientation, exec))
        return std::move(*direct);
    auto sampler = EnvSampler::create(input, exec);
    if (!sampler) return sampler.error();
    return convert_env(sampler.value(), to, size, options, exec);
}

Result<EnvImage> convert_env(const EnvSampler& input, EnvProjection to, int size,
                             const EnvConvertOptions& options, const Executor& exec) {
    if (input.channels() <= 0)
        return Error{ErrorCode::InvalidArgument, "convert_env: empty sampler"};
    if (Status s = check_env_size(to, size); !s) return s;
    int W, H;
    env_plane_size(to, size, &W, &H);
    const Chart out = Chart::make(to, W, H);
    const int C = input.channels(), NC = C + 1;
    auto allocated = allocate_env_uninitialized(to, W, H, C);
    if (!allocated) return allocated.error();
    EnvImage& result = allocated.value();
    const auto M = orientation_matrix(options.orientation);
    const auto& in = EnvSamplerAccess::get(input);
    const int min_samples = std::max(1, options.min_samples);
    const int max_aniso = std::max(1, options.max_aniso);

    const size_t rows = size_t(out.planes) * H;
    exec.parallel_for(
        0, rows, Executor::row_grain(size_t(W), 4096), [&](size_t r0, size_t r1) {
            std::vector<float> acc(NC), tmp(NC), val(C);
            std::vector<double> sum(C);
            for (size_t r = r0; r < r1; ++r) {
                const int p = int(r / H), y = int(r % H);
                ImageView dst = result.planes[p].view();
                for (int x = 0; x < W; ++x) {
                    float* o = dst.pixel(x, y);
                    bool valid = true;
                    const Dir3 dc = out.direction(p, x + 0.5, y + 0.5, &valid);
                    if (!valid) {  // outside a probe's disc: no direction, black
                        std::fill_n(o, C, 0.f);
                        continue;
                    }
                    // The output texel's axes as direction differences across the texel,
                    // taken into the input's frame (d_in = M^T d_out).
                    const Dir3 ddx = sub(out.direction(p, x + 1.0, y + 0.5),
                                         out.direction(p, double(x), y + 0.5));
                    const Dir3 ddy = sub(out.direction(p, x + 0.5, y + 1.0),
                                         out.direction(p, x + 0.5, double(y)));
                    const Dir3 din = apply_transposed(M, dc);
                    const Plan plan =
                        in.plan(din, apply_transposed(M, ddx), apply_transposed(M, ddy),
                                min_samples, max_aniso);
                    std::fill(sum.begin(), sum.end(), 0.0);
                    double wsum = 0;
                    const bool single = plan.n1 * plan.n2 == 1;
                    for (int j = 0; j < plan.n2; ++j) {
                        for (int i = 0; i < plan.n1; ++i) {
                            double ox, oy;
                            if (!plan.offset(i, j, &ox, &oy)) continue;
                            const double sx = x + 0.5 + ox, sy = y + 0.5 + oy;
                            // Weight by the output's solid angle at the sub-sample, so the
                            // texel value is a mean over solid angle, not over texel area.
                            const double wgt = single ? 1.0 : out.density(sx, sy);
                            if (!(wgt > 0)) continue;
                            const Dir3 ds =
                                single ? din
                                       : apply_transposed(M, out.direction(p, sx, sy));
                            int q;
                            double ix, iy;
                            in.chart.locate(ds, &q, &ix, &iy);
                            std::fill(acc.begin(), acc.end(), 0.f);
                            in.any_probe(plan, q, ix, iy, acc.data(), tmp.data());
                            finish(acc.data(), C, val.data());
                            for (int c = 0; c < C; ++c) sum[c] += wgt * val[c];
                            wsum += wgt;
                        }
                    }
                    for (int c = 0; c < C; ++c)
                        o[c] = wsum > 0 ? float(sum[c] / wsum) : 0.f;
                }
            }
        });
    return std::move(result);
}

Result<std::vector<EnvImage>> build_cube_mip_chain(const EnvImage& cube,
                                                   const Executor& exec) {
    if (cube.projection != EnvProjection::Cube)
        return Error{ErrorCode::InvalidArgument, "build_cube_mip_chain needs a cube map"};
    auto sampler = EnvSampler::create(cube, exec);
    if (!sampler) return sampler.error();
    std::vector<EnvImage> levels;
    EnvConvertOptions opt;
    for (int n = cube.planes[0].width() / 2; n >= 1; n /= 2) {
        auto level = convert_env(sampler.value(), EnvProjection::Cube, n, opt, exec);
        if (!level) return level.error();
        levels.push_back(std::move(level.value()));
        if (n == 1) break;
    }
    return levels;
}

namespace {
struct StatsAcc {
    double sum = 0, mn = std::numeric_limits<double>::infinity(), mx = 0;
    size_t count = 0;
};
StatsAcc combine(const StatsAcc& a, const StatsAcc& b) {
    return {a.sum + b.sum, std::min(a.mn, b.mn), std::max(a.mx, b.mx), a.count + b.count};
}
}  // namespace

EnvMapStats env_map_stats(EnvProjection p, int width, int height) {
    EnvMapStats st;
    st.projection = p;
    st.width = width;
    st.height = height;
    st.planes = p == EnvProjection::Cube ? 6 : 1;
    if (width <= 0 || height <= 0) return st;
    Executor exec(1);
    // Lat-long texels depend on the row only; every cube face is the same.
    const int cols = p == EnvProjection::LatLong ? 1 : width;
    StatsAcc a = exec.parallel_reduce(
        size_t(0), size_t(height), size_t(64), StatsAcc{},
        [&](size_t y0, size_t y1) {
            StatsAcc r;
            for (int y = int(y0); y < int(y1); ++y)
                for (int x = 0; x < cols; ++x) {
                    const double w = texel_solid_angle(p, width, height, x, y);
                    if (!(w > 0)) continue;
                    const double n = p == EnvProjection::LatLong ? width : 1;
                    r.sum += w * n;
                    r.mn = std::min(r.mn, w);
                    r.mx = std::max(r.mx, w);
                    r.count += size_t(n);
                }
            return r;
        },
        combine);
    st.texels = a.count * size_t(st.planes);
    st.total_solid_angle = a.sum * st.planes;
    st.min_texel_solid_angle = a.count ? a.mn : 0;
    st.max_texel_solid_angle = a.mx;
    st.distortion = a.mn > 0 && a.count ? a.mx / a.mn : 0;
    return st;
}

EnvConversionReport env_conversion_report(const EnvImage& input, EnvProjection to, int size,
                                          const EnvConvertOptions& options,
                                          const Executor& exec) {
    EnvConversionReport rep;
    if (input.planes.empty()) return rep;
    const int iw = input.planes[0].width(), ih = input.planes[0].height();
    rep.input = env_map_stats(input.projection, iw, ih);
    int W, H;
    env_plane_size(to, size, &W, &H);
    rep.output = env_map_stats(to, W, H);
    const Chart in = Chart::make(input.projection, iw, ih);
    const Chart out = Chart::make(to, W, H);
    const auto M = orientation_matrix(options.orientation);
    const size_t rows = size_t(out.planes) * H;
    rep.output_texels_fillable = exec.parallel_reduce(
        size_t(0), rows, Executor::row_grain(size_t(W)), size_t(0),
        [&](size_t r0, size_t r1) {
            size_t n = 0;
            for (size_t r = r0; r < r1; ++r) {
                const int p = int(r / H), y = int(r % H);
                for (int x = 0; x < W; ++x) {
                    const double wo = texel_solid_angle(to, W, H, x, y);
                    if (!(wo > 0)) continue;
                    const Dir3 d = apply_transposed(M, out.direction(p, x + 0.5, y + 0.5));
                    int q;
                    double ix, iy;
                    in.locate(d, &q, &ix, &iy);
                    const int i = std::clamp(int(std::floor(ix)), 0, iw - 1);
                    const int j = std::clamp(int(std::floor(iy)), 0, ih - 1);
                    const double wi = texel_solid_angle(input.projection, iw, ih, i, j);
                    if (wo >= wi * (1 - 1e-9)) ++n;
                }
            }
            return n;
        },
        [](size_t a, size_t b) { return a + b; });
    rep.fillable_fraction =
        rep.output.texels ? double(rep.output_texels_fillable) / rep.output.texels : 0;
    return rep;
}

}  // namespace texkit
