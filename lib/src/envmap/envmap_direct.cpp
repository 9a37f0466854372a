// Direct conversions between lat-long and cube maps: the two common conversions,
// resampled straight from the input texels with no pyramid, no weight channel and no
// copy of the input (convert_env's fast path; the general EnvSampler path does the rest).
//
// The filter is the one EnvSampler's box probes use: each output texel is the
// solid-angle-weighted mean, over the axis-aligned bounding box of the output texel's
// footprint in input texels, of the input's bilinear reconstruction (each input texel a
// tent of width 2 texels). A footprint smaller than an input texel gives about the
// bilinear value at the texel centre (upsizing interpolates), a larger one a box mean
// whose weights tile the footprint (a point light keeps its energy). The footprint is
// the output texel's parallelogram under the exact Jacobian of the mapping, taken in
// closed form per texel (no finite differences, no mip-level search).
//
// Cost: lat-long -> cube: two arc tangents per output texel plus (footprint width + 2)
// x (height + 2) taps; the taps are separable in weight (lat-long solid angles depend
// on the row only), so one normalisation per texel. Cube -> lat-long: no trig per texel
// (sin/cos per row and column), one division, and the taps of the footprint (2 x 2 to
// 3 x 3 when the lat-long is as fine as the cube). Shared work: the four side faces
// of lat-long -> cube share one geometry and row window per (i, j), +Y and -Y one
// geometry per mirrored pair of rows (as do lat-long rows y and H - 1 - y of cube ->
// lat-long when the orientation keeps +Y). Memory: the output, one n^2 float
// table of cube texel solid angles and per-thread tap buffers.
#include <algorithm>
#include <cmath>
#include <type_traits>
#include <vector>

#include "envmap/envmap_pvt.h"

namespace texkit {
namespace {

// Weights of texels i0, i0+1, ... for the window [c - side/2, c + side/2] (texel i
// spans [i, i+1]) over the tent reconstruction (the bilinear one: each texel a tent
// over [i - 0.5, i + 1.5]): the integral over the window of each texel's tent, via
// its antiderivative G (EnvSampler::Impl::axis_weights with smooth = true, without its
// cap). Windows that tile the input give every texel a total weight of 1 (a point
// light keeps its energy); a window much smaller than a texel gives the bilinear value.
// Writes at most side + 3 weights; returns their count.
int window_weights(double c, double side, double* wt, int* i0) {
    // G(t): the integral of the tent over [-0.5, 1.5] up to t; branch-free: with
    // u = clamp(t + 0.5, 0, 2), a = min(u, 1), b = max(u - 1, 0), G = a^2/2 + b - b^2/2.
    auto G = [](double t) {
        const double u = std::min(std::max(t + 0.5, 0.0), 2.0);
        const double a = std::min(u, 1.0), b = std::max(u - 1, 0.0);
        return 0.5 * a * a + b * (1 - 0.5 * b);
    };
    const double x0 = c - side / 2, x1 = c + side / 2;
    const int first = int(std::floor(x0 - 0.5)), last = int(std::floor(x1 + 0.5));
    *i0 = first;
    const int count = last - first + 1;
    if (count <= 6) {  // the common small window
        for (int n = 0; n < count; ++n) wt[n] = G(x1 - (first + n)) - G(x0 - (first + n));
        return count;
    }
    // Tents wholly inside the window, i in [in0, in1], weigh exactly 1.
    const int in0 = std::max(first, int(std::ceil(x0 + 0.5))),
              in1 = std::min(last, int(std::floor(x1 - 1.5)));
    for (int n = 0; n < count; ++n) {
        const int i = first + n;
        wt[n] = i >= in0 && i <= in1 ? 1.0 : G(x1 - i) - G(x0 - i);
    }
    return count;
}

// A lat-long input as rows with their solid angles; rows past a pole continue down the
// opposite meridian (row -1 is row 0 half a turn round).
struct LatLongIn {
    ConstImageView img;
    std::vector<double> omega;  // per row

    // The stored row and the column shift (0 or W/2) of row index j (-H <= j < 2H).
    void row_of(int j, int* row, int* shift) const {
        const int H = img.height;
        *shift = 0;
        if (j < 0) {
            j = -1 - j;
            *shift = img.width / 2;
        } else if (j >= H) {
            j = 2 * H - 1 - j;
            *shift = img.width / 2;
        }
        *row = std::clamp(j, 0, H - 1);
    }
};

// The columns an output texel reads: weights w[0..nx) of columns ix0.. (mod W).
struct ColumnTaps {
    int ix0 = 0, nx = 0;
    double sum = 0;
    const double* w = nullptr;
};

ColumnTaps column_taps(double X, double ex, int W, double* w) {
    ColumnTaps t;
    t.nx = window_weights(X, std::min(ex, double(W)), w, &t.ix0);
    t.w = w;
    for (int a = 0; a < t.nx; ++a) t.sum += w[a];
    return t;
}

// Adds w times the sum of row index r (row_of) over the columns `cols` to acc (C
// values); returns w times the row's solid angle (0: nothing added).
template <int NC>
double add_row(const LatLongIn& in, const ColumnTaps& cols, int r, double w, double* acc) {
    const int W = in.img.width, H = in.img.height, C = NC ? NC : in.img.channels;
    int row, shift;
    in.row_of(std::clamp(r, -H, 2 * H - 1), &row, &shift);
    const double wyb = w * in.omega[row];
    if (!(wyb > 0)) return 0;
    const float* rp = in.img.row(row);
    int col = ((cols.ix0 + shift) % W + W) % W;
    constexpr int kMax = NC ? NC : 16;
    double racc[kMax];
    std::fill_n(racc, C, 0.0);
    for (int a = 0; a < cols.nx; ++a) {
        const float* t = rp + size_t(col) * C;
        for (int c = 0; c < C; ++c) racc[c] += cols.w[a] * t[c];
        if (++col == W) col = 0;
    }
    for (int c = 0; c < C; ++c) acc[c] += wyb * racc[c];
    return wyb;
}

// The mean of a lat-long input over one window: the columns `cols`, the rows iy0.. with
// weights wy[0..ny) (window_weights), into out; and into mirror (when not null) the
// same window mirrored through the equator (row r -> H - 1 - r: what -Y reads where +Y
// reads the window). NC channels (0: in.img.channels, <= 16).
template <int NC>
void gather_rows(const LatLongIn& in, const ColumnTaps& cols, int iy0, int ny,
                 const double* wy, double* out, double* mirror = nullptr) {
    const int H = in.img.height, C = NC ? NC : in.img.channels;
    constexpr int kMax = NC ? NC : 16;
    double acc[kMax], acc2[kMax];
    std::fill_n(acc, C, 0.0);
    std::fill_n(acc2, C, 0.0);
    double den = 0, den2 = 0;
    for (int b = 0; b < ny; ++b) {
        den += add_row<NC>(in, cols, iy0 + b, wy[b], acc);
        if (mirror) den2 += add_row<NC>(in, cols, H - 1 - (iy0 + b), wy[b], acc2);
    }
    den *= cols.sum;
    den2 *= cols.sum;
    for (int c = 0; c < C; ++c) out[c] = den > 0 ? acc[c] / den : 0.0;
    if (mirror)
        for (int c = 0; c < C; ++c) mirror[c] = den2 > 0 ? acc2[c] / den2 : 0.0;
}

// The same over the rows of the window of side ey around Y (wy: scratch of 2H + 4).
template <int NC>
void gather_latlong(const LatLongIn& in, const ColumnTaps& cols, double Y, double ey,
                    double* wy, double* out, double* mirror = nullptr) {
    int iy0;
    const int ny = window_weights(Y, std::min(ey, double(in.img.height)), wy, &iy0);
    gather_rows<NC>(in, cols, iy0, ny, wy, out, mirror);
}

// How the input's longitude follows the output's for an orientation that keeps +Y:
// phi_in = sign * phi_out + phi0.
struct LongitudeMap {
    double sign = 1, phi0 = 0;
};

// The geometry of lat-long -> cube. A point (ci, cj) of face f (n x n, texel units) has
// face coordinates sc = 2 ci/n - 1, tc = 2 cj/n - 1. A cell of ki x kj face
// coordinates around it lands on the lat-long (input texels) at (X, Y) with the
// Jacobian |dX/dsc| ki, |dX/dtc| kj, |dY/dsc| ki, |dY/dtc| kj (absolute values), and
// (ex, ey) is the window of the cell's own area: the bounding box of the parallelogram
// shrunk to its area, so that the windows of neighbouring cells tile the lat-long
// instead of overlapping (what keeps a point light's energy).
struct CellOnLatLong {
    double X, Y, Xi, Xj, Yi, Yj, ex, ey;
    double ratio = 1;  // bounding box / area of the footprint
};

struct LatLongOfCube {
    int n, W, H;
    LongitudeMap lm;

    double X_of(double phi) const {
        const double X = W * (0.5 - (lm.sign * phi + lm.phi0) / (2 * kPi));
        return X - W * std::floor(X / W);
    }
    double Y_of(double theta) const { return H * (0.5 - theta / kPi); }

    CellOnLatLong cell(int face, double ci, double cj, double ki, double kj) const {
        const double sc = 2 * ci / n - 1, tc = 2 * cj / n - 1;
        const double sx = W / (2 * kPi), sy = H / kPi;  // texels per radian
        CellOnLatLong g{};
        if (face != 2 && face != 3) {
            // Side faces: d = (x, -tc, z) with (x, z) = (1, -sc), (-1, sc), (sc, 1),
            // (-sc, -1): longitude offset + atan(sc) (the column alone), latitude
            // -atan(tc / r), r^2 = 1 + sc^2. dX/dtc = 0: the area is Xi Yj.
            static const double offset[6] = {0.5 * kPi, -0.5 * kPi, 0, 0, 0, kPi};
            const double r2 = 1 + sc * sc, r = std::sqrt(r2), q = r2 + tc * tc;
            g.X = X_of(offset[face] + std::atan(sc));
            g.Y = Y_of(-std::atan(tc / r));
            // The sheared parallelogram's columns tile exactly (X depends on sc alone),
            // and so do windows of height Yj within a column: ratio 1.
            g.Xi = g.ex = sx * ki / r2;
            g.Yi = sy * ki * std::fabs(tc * sc) / (r * q);
            g.Yj = g.ey = sy * kj * r / q;
            return g;
        }
        // +Y: d = (sc, 1, tc); -Y: d = (sc, -1, -tc). Polar angle psi = atan(rho) from
        // the pole, rho^2 = sc^2 + tc^2, longitude atan2(sc, +-tc); the parallelogram's
        // area is ki kj / (rho (1 + rho^2)) in (phi, psi).
        const double rho2 = sc * sc + tc * tc, rho = std::sqrt(rho2);
        const double psi = std::atan(rho);
        g.X = X_of(std::atan2(sc, face == 2 ? tc : -tc));
        g.Y = Y_of(face == 2 ? 0.5 * kPi - psi : psi - 0.5 * kPi);
        if (rho2 < 1e-24) {  // the centre of the pole texel (odd n): every longitude
            g.Xi = g.Xj = g.ex = 4 * kPi * sx;
            g.Yi = g.Yj = g.ey = sy * std::max(ki, kj);
            g.ratio = 2;
            return g;
        }
        g.Xi = sx * ki * std::fabs(tc) / rho2;
        g.Xj = sx * kj * std::fabs(sc) / rho2;
        g.Yi = sy * ki * std::fabs(sc) / (rho * (1 + rho2));
        g.Yj = sy * kj * std::fabs(tc) / (rho * (1 + rho2));
        const double area = sx * sy * ki * kj / (rho * (1 + rho2));
        const double bx = g.Xi + g.Xj, by = g.Yi + g.Yj;
        g.ratio = bx * by / area;
        const double shrink = std::sqrt(1 / g.ratio);
        g.ex = bx * shrink;
        g.ey = by * shrink;
        return g;
    }
};

// Cells per output texel along one of its axes, whose image spans len input texels
// (long: the longer of the two axes). A small footprint whose bounding box is close
// to its area (ratio = box / area < 1.15: not rotated against the input's axes) is one
// window, which tiles with its neighbours'. A rotated one (near a pole, near a cube
// corner) or a large one (where the mapping curves within the footprint) is split
// into cells of at most one input texel along each axis (at most 16), so that the
// cells' windows follow the footprint closely: a point light then keeps its energy
// within ~1% (tests/unit/test_envmap.cpp, PointLightEnergy).
int cells_for(double len, double longest, double ratio) {
    if (ratio < 1.15 && longest <= 2) return 1;
    return std::clamp(int(std::ceil(len - 1e-9)), 1, 16);
}

// What the rows of lat-long -> cube share: the input, the geometry, the output and the
// side faces' columns. A side face's one-cell texel reads columns that depend on the
// column alone, so they are computed once per face column (side_cols, weights in
// side_w).
struct LatLongToCube {
    LatLongIn in;
    LatLongOfCube geo;
    EnvImage* out = nullptr;
    double k = 0;  // 2 / n: one texel in face coordinates
    std::vector<ColumnTaps> side_cols;
    std::vector<std::vector<double>> side_w;
};

// One thread's rows of lat-long -> cube, with its scratch: tap weights wx (W + 4), wy
// (2 H + 4) and four means s (4 C). NC channels (0: in.img.channels). Each texel is
// computed on its own: any split of the rows gives the same bits.
template <int NC>
class CubeRowWriter {
public:
    explicit CubeRowWriter(const LatLongToCube& t)
        : t(t),
          C(t.in.img.channels),
          n(t.geo.n),
          wx(size_t(t.geo.W) + 4),
          wy(size_t(2 * t.geo.H) + 4),
          s(size_t(4 * C)) {}

    // Row j of the four side faces: their cells have the same latitude, row window and
    // split (they differ by a quarter turn of longitude, their precomputed columns).
    void side_row(int j) {
        constexpr int kSides[4] = {0, 1, 4, 5};
        for (int i = 0; i < n; ++i) {
            const CellOnLatLong g = t.geo.cell(0, i + 0.5, j + 0.5, t.k, t.k);
            const double li = std::hypot(g.Xi, g.Yi), lj = std::hypot(g.Xj, g.Yj);
            const int ni = cells_for(li, std::max(li, lj), g.ratio);
            const int nj = cells_for(lj, std::max(li, lj), g.ratio);
            if (ni * nj != 1) {
                for (int f : kSides)
                    cells_mean(f, i, j, ni, nj, face_row(f, j) + size_t(i) * C, nullptr);
                continue;
            }
            int iy0;
            const int ny =
                window_weights(g.Y, std::min(g.ey, double(t.geo.H)), wy.data(), &iy0);
            for (int f : kSides) {
                gather_rows<NC>(t.in, t.side_cols[size_t(f) * n + i], iy0, ny, wy.data(),
                                s.data());
                float* px = face_row(f, j) + size_t(i) * C;
                for (int c = 0; c < C; ++c) px[c] = float(s[size_t(c)]);
            }
        }
    }

    // Row j of +Y and row n - 1 - j of -Y: mirror images through the equator (same
    // longitudes, latitudes negated), so one geometry serves both.
    void polar_row(int j) {
        float* o = face_row(2, j);
        float* o2 = face_row(3, n - 1 - j);
        double* m = s.data();
        for (int i = 0; i < n; ++i) {
            const CellOnLatLong g = t.geo.cell(2, i + 0.5, j + 0.5, t.k, t.k);
            const double li = std::hypot(g.Xi, g.Yi), lj = std::hypot(g.Xj, g.Yj);
            const int ni = cells_for(li, std::max(li, lj), g.ratio);
            const int nj = cells_for(lj, std::max(li, lj), g.ratio);
            float *px = o + size_t(i) * C, *px2 = o2 + size_t(i) * C;
            if (ni * nj == 1) {
                cell_mean(g, m, m + C);
                for (int c = 0; c < C; ++c) px[c] = float(m[c]), px2[c] = float(m[C + c]);
                continue;
            }
            cells_mean(2, i, j, ni, nj, px, px2);
        }
    }

private:
    float* face_row(int f, int j) const { return t.out->planes[size_t(f)].view().row(j); }

    // One cell's box mean, and (mirror not null) that of the cell mirrored through the
    // equator (what -Y reads where +Y reads c).
    void cell_mean(const CellOnLatLong& c, double* mean, double* mirror) {
        gather_latlong<NC>(t.in, column_taps(c.X, c.ex, t.geo.W, wx.data()), c.Y, c.ey,
                           wy.data(), mean, mirror);
    }

    // ni x nj cells of texel (i, j) of face f, each weighted by the face's solid-angle
    // density 1 / (1 + sc^2 + tc^2)^(3/2) at its centre: into px, and (+Y, px2 not
    // null) the mirrored cells into px2 (-Y).
    void cells_mean(int f, int i, int j, int ni, int nj, float* px, float* px2) {
        double *mean = s.data(), *mean2 = mean + C, *sum = mean + 2 * C,
               *sum2 = mean + 3 * C;
        std::fill_n(sum, 2 * C, 0.0);
        double wsum = 0;
        for (int b = 0; b < nj; ++b)
            for (int a = 0; a < ni; ++a) {
                const double ci = i + (a + 0.5) / ni, cj = j + (b + 0.5) / nj;
                const CellOnLatLong c = t.geo.cell(f, ci, cj, t.k / ni, t.k / nj);
                cell_mean(c, mean, px2 ? mean2 : nullptr);
                const double sc = 2 * ci / n - 1, tc = 2 * cj / n - 1;
                const double q = 1 + sc * sc + tc * tc;
                const double w = 1 / (q * std::sqrt(q));
                for (int ch = 0; ch < C; ++ch) sum[ch] += w * mean[ch];
                if (px2)
                    for (int ch = 0; ch < C; ++ch) sum2[ch] += w * mean2[ch];
                wsum += w;
            }
        for (int c = 0; c < C; ++c) px[c] = float(sum[c] / wsum);
        if (px2)
            for (int c = 0; c < C; ++c) px2[c] = float(sum2[c] / wsum);
    }

    const LatLongToCube& t;
    const int C, n;
    std::vector<double> wx, wy, s;
};

// Work items: row j of the four side faces (items 0..n-1), then row j of +Y with row
// n - 1 - j of -Y (items n..2n-1).
template <int NC>
void latlong_to_cube_rows(const LatLongToCube& t, const Executor& exec) {
    const int n = t.geo.n;
    exec.parallel_for(0, size_t(2) * n, Executor::row_grain(size_t(4) * n, 8192),
                      [&](size_t r0, size_t r1) {
                          CubeRowWriter<NC> w(t);
                          for (size_t r = r0; r < r1; ++r) {
                              if (r < size_t(n))
                                  w.side_row(int(r));
                              else
                                  w.polar_row(int(r) - n);
                          }
                      });
}

Result<EnvImage> latlong_to_cube(const EnvImage& input, int n, const LongitudeMap& lm,
                                 const Executor& exec) {
    LatLongToCube t;
    t.in.img = input.planes[0].cview();
    const int W = t.in.img.width, H = t.in.img.height, C = t.in.img.channels;
    for (int j = 0; j < H; ++j) t.in.omega.push_back(latlong_texel_solid_angle(W, H, j));
    auto allocated = allocate_env_uninitialized(EnvProjection::Cube, n, n, C);
    if (!allocated) return allocated.error();
    t.out = &allocated.value();
    t.geo = LatLongOfCube{n, W, H, lm};
    t.k = 2.0 / n;
    t.side_cols.resize(size_t(6) * n);
    t.side_w.resize(size_t(6) * n);
    for (int f : {0, 1, 4, 5})
        for (int i = 0; i < n; ++i) {
            const CellOnLatLong g = t.geo.cell(f, i + 0.5, 0.5 * n, t.k, t.k);
            std::vector<double>& w = t.side_w[size_t(f) * n + i];
            w.resize(size_t(std::min(g.ex, double(W))) + 4);
            t.side_cols[size_t(f) * n + i] = column_taps(g.X, g.ex, W, w.data());
        }
    // The common channel counts get their own loops (accumulators in registers).
    switch (C) {
    case 1: latlong_to_cube_rows<1>(t, exec); break;
    case 3: latlong_to_cube_rows<3>(t, exec); break;
    case 4: latlong_to_cube_rows<4>(t, exec); break;
    default: latlong_to_cube_rows<0>(t, exec); break;
    }
    return std::move(allocated.value());
}

// A cube input: faces and their texel solid angles (the same table for every face). A
// tap beyond a face's edge reads the neighbouring face, bilinearly at the point its
// centre lands on (clamped there to that face), so the filter is continuous across
// the seams.
struct CubeIn {
    const EnvImage* env = nullptr;
    int n = 0, C = 0;
    std::vector<float> omega;  // n x n
    const float* face_data[6] = {};
    size_t row_stride = 0;  // floats

    // Texel (i, j) of `face` (any i, j): its value (a pointer into the face, or into
    // `scratch`, C floats) and solid angle.
    const float* texel(int face, int i, int j, double* w, float* scratch) const {
        if (i >= 0 && j >= 0 && i < n && j < n) {
            *w = omega[size_t(j) * n + i];
            return face_data[face] + size_t(j) * row_stride + size_t(i) * C;
        }
        const CubeCoord cc =
            cube_coords(cube_direction(face, (i + 0.5) / n, (j + 0.5) / n));
        const double x = cc.s * n - 0.5, y = cc.t * n - 0.5;
        const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
        const double fx = x - x0, fy = y - y0;
        ConstImageView v = env->planes[cc.face].cview();
        std::fill_n(scratch, C, 0.f);
        for (int b = 0; b < 2; ++b)
            for (int a = 0; a < 2; ++a) {
                const int xi = std::clamp(x0 + a, 0, n - 1),
                          yi = std::clamp(y0 + b, 0, n - 1);
                const float wt = float((a ? fx : 1 - fx) * (b ? fy : 1 - fy));
                const float* t = v.pixel(xi, yi);
                for (int c = 0; c < C; ++c) scratch[c] += wt * t[c];
            }
        // The tap's weight is its own solid angle on the extended plane of `face`: the
        // density continues across the edge, so windows that straddle it weigh both
        // sides as they weigh texels inside a face.
        *w = cube_texel_solid_angle(n, i, j);
        return scratch;
    }
};

// A cell of the lat-long output seen on the cube: direction d with the derivatives
// ddx, ddy across the cell (all in the input's frame) -> the face, the centre (X, Y) in
// face texels, the Jacobian columns (a, c) along x and (b, e) along y, and the window
// (ex, ey): the bounding box shrunk to the parallelogram's area (as CellOnLatLong).
struct CellOnCube {
    int face;
    double X, Y, a, b, c, e, ex, ey;
    double ratio = 1;  // bounding box / area of the footprint
};

CellOnCube cell_on_cube(int n, Dir3 d, Dir3 ddx, Dir3 ddy) {
    const CubeCoord cc = cube_coords(d);
    const FaceAxes& fa = face_axes(cc.face);
    const double dv[3] = {d.x, d.y, d.z}, xv[3] = {ddx.x, ddx.y, ddx.z},
                 yv[3] = {ddy.x, ddy.y, ddy.z};
    const double ma = fa.ma_sign * dv[fa.ma_axis], sc = fa.sc_sign * dv[fa.sc_axis],
                 tc = fa.tc_sign * dv[fa.tc_axis];
    // s = (sc/ma + 1)/2: ds = (dsc ma - sc dma) / (2 ma^2), in texels: * n.
    const double k = n / (2 * ma * ma);
    auto ds = [&](const double* t) {
        return k * (fa.sc_sign * t[fa.sc_axis] * ma - sc * fa.ma_sign * t[fa.ma_axis]);
    };
    auto dt = [&](const double* t) {
        return k * (fa.tc_sign * t[fa.tc_axis] * ma - tc * fa.ma_sign * t[fa.ma_axis]);
    };
    CellOnCube g{cc.face, cc.s * n, cc.t * n, ds(xv), ds(yv), dt(xv), dt(yv), 0, 0, 1};
    g.ex = std::fabs(g.a) + std::fabs(g.b);
    g.ey = std::fabs(g.c) + std::fabs(g.e);
    const double area = std::fabs(g.a * g.e - g.b * g.c);
    if (area > 0 && g.ex * g.ey > area) {
        g.ratio = g.ex * g.ey / area;
        const double shrink = std::sqrt(1 / g.ratio);
        g.ex *= shrink;
        g.ey *= shrink;
    }
    g.ex = std::min(g.ex, 4.0 * n);
    g.ey = std::min(g.ey, 4.0 * n);
    return g;
}

// The solid-angle-weighted mean of face `face` over the texels ix0.. x iy0.. with
// weights wx[0..nx) x wy[0..ny) into out; flip: rows j -> n - 1 - j (the window
// mirrored through the equator). scratch: C floats. NC channels (0: in.C, <= 16).
template <int NC>
void sum_window(const CubeIn& in, int face, int ix0, int nx, int iy0, int ny,
                const double* wx, const double* wy, bool flip, float* scratch,
                double* out) {
    const int C = NC ? NC : in.C, n = in.n;
    constexpr int kMax = NC ? NC : 16;
    double acc[kMax];
    std::fill_n(acc, C, 0.0);
    double wsum = 0;
    auto row = [&](int b) { return flip ? n - 1 - (iy0 + b) : iy0 + b; };
    if (ix0 >= 0 && iy0 >= 0 && ix0 + nx <= n && iy0 + ny <= n) {
        // Inside the face: straight rows.
        const float* base = in.face_data[face] + size_t(ix0) * C;
        for (int b = 0; b < ny; ++b) {
            const float* r = base + size_t(row(b)) * in.row_stride;
            const float* om = in.omega.data() + size_t(row(b)) * n + ix0;
            for (int a = 0; a < nx; ++a) {
                const double w = wx[a] * wy[b] * om[a];
                for (int c = 0; c < C; ++c) acc[c] += w * r[size_t(a) * C + c];
                wsum += w;
            }
        }
    } else {
        for (int b = 0; b < ny; ++b)
            for (int a = 0; a < nx; ++a) {
                double om;
                const float* t = in.texel(face, ix0 + a, row(b), &om, scratch);
                const double w = wx[a] * wy[b] * om;
                for (int c = 0; c < C; ++c) acc[c] += w * t[c];
                wsum += w;
            }
    }
    for (int c = 0; c < C; ++c) out[c] = wsum > 0 ? acc[c] / wsum : 0.0;
}

// The solid-angle-weighted mean of the cube over the window of cell g into out (C
// doubles), and into mirror (when not null) the mean over the window mirrored through
// the equator (+Y <-> -Y, the other faces to themselves, rows j <-> n - 1 - j: what the
// lat-long row H - 1 - y reads where row y reads g, for orientations that keep +Y).
// wx, wy: scratch of 4n + 8, scratch: C floats.
template <int NC>
void gather_cube(const CubeIn& in, const CellOnCube& g, double* wx, double* wy,
                 float* scratch, double* out, double* mirror = nullptr) {
    int ix0, iy0;
    const int nx = window_weights(g.X, g.ex, wx, &ix0);
    const int ny = window_weights(g.Y, g.ey, wy, &iy0);
    sum_window<NC>(in, g.face, ix0, nx, iy0, ny, wx, wy, false, scratch, out);
    if (mirror) {
        const int mf = g.face == 2 ? 3 : g.face == 3 ? 2 : g.face;
        sum_window<NC>(in, mf, ix0, nx, iy0, ny, wx, wy, true, scratch, mirror);
    }
}

// Direction and its derivatives along x and y (per output texel, scaled by kx = dphi/dx
// and ky = dtheta/dy) at longitude/latitude with these sines and cosines.
void latlong_frame(double sp, double cp, double st, double ct, double kx, double ky,
                   Dir3* d, Dir3* ddx, Dir3* ddy) {
    *d = {sp * ct, st, cp * ct};
    *ddx = {kx * cp * ct, 0, -kx * sp * ct};
    *ddy = {-ky * sp * st, ky * ct, -ky * cp * st};
}

// What the rows of cube -> lat-long share: the cube input, the orientation M, the
// sines and cosines of each column's longitude, the output.
struct CubeToLatLong {
    CubeIn in;
    std::array<double, 9> M{};
    std::vector<double> sphi, cphi;  // per output column
    EnvImage* out = nullptr;
    int W = 0, H = 0;
    double kx = 0, ky = 0;  // dphi/dx, dtheta/dy
    // Orientations that keep +Y (M's y row and column (0, 1, 0)) commute with the
    // mirror through the equator: row H - 1 - y is then computed with row y.
    bool sym = false;

    CellOnCube on_cube(Dir3 d, Dir3 ddx, Dir3 ddy) const {
        return cell_on_cube(in.n, apply_transposed(M, d), apply_transposed(M, ddx),
                            apply_transposed(M, ddy));
    }
};

// One thread's rows of cube -> lat-long, with its scratch. NC channels (0: in.C).
template <int NC>
class LatLongRowWriter {
public:
    explicit LatLongRowWriter(const CubeToLatLong& t)
        : t(t),
          C(t.in.C),
          wx(size_t(4) * t.in.n + 8),
          wy(size_t(4) * t.in.n + 8),
          mean(size_t(2 * C)),
          sum(size_t(2 * C)),
          scratch(size_t(C)) {}

    // Row y, and with it (sym) row H - 1 - y, its mirror through the equator.
    void row(size_t y) {
        const int H = t.H;
        const bool pair = t.sym && H - 1 - y != y;
        double* mirror = pair ? mean.data() + C : nullptr;
        const double theta = kPi * (0.5 - (y + 0.5) / H);
        const double st = std::sin(theta), ct = std::cos(theta);
        float* o = t.out->planes[0].view().row(int(y));
        float* o2 = t.out->planes[0].view().row(int(H - 1 - y));
        for (int x = 0; x < t.W; ++x) {
            Dir3 d, ddx, ddy;
            latlong_frame(t.sphi[x], t.cphi[x], st, ct, t.kx, t.ky, &d, &ddx, &ddy);
            const CellOnCube g = t.on_cube(d, ddx, ddy);
            const double lx = std::hypot(g.a, g.c), ly = std::hypot(g.b, g.e);
            const int nx = cells_for(lx, std::max(lx, ly), g.ratio);
            const int ny = cells_for(ly, std::max(lx, ly), g.ratio);
            float *px = o + size_t(x) * C, *px2 = pair ? o2 + size_t(x) * C : nullptr;
            if (nx * ny == 1) {
                gather_cube<NC>(t.in, g, wx.data(), wy.data(), scratch.data(), mean.data(),
                                mirror);
                for (int c = 0; c < C; ++c) px[c] = float(mean[c]);
                if (pair)
                    for (int c = 0; c < C; ++c) px2[c] = float(mirror[c]);
                continue;
            }
            cells_mean(x, y, nx, ny, mirror, px, px2);
        }
    }

private:
    // nx x ny cells of texel (x, y), weighted by the lat-long's solid-angle density
    // cos(theta), into px; the mirrored cells (the same weights) into px2 when mirror
    // (scratch for their means) is not null.
    void cells_mean(int x, size_t y, int nx, int ny, double* mirror, float* px,
                    float* px2) {
        std::fill(sum.begin(), sum.end(), 0.0);
        double wsum = 0;
        for (int b = 0; b < ny; ++b)
            for (int a = 0; a < nx; ++a) {
                const double phi = 2 * kPi * (0.5 - (x + (a + 0.5) / nx) / t.W);
                const double th = kPi * (0.5 - (y + (b + 0.5) / ny) / t.H);
                Dir3 dc, dcx, dcy;
                latlong_frame(std::sin(phi), std::cos(phi), std::sin(th), std::cos(th),
                              t.kx / nx, t.ky / ny, &dc, &dcx, &dcy);
                gather_cube<NC>(t.in, t.on_cube(dc, dcx, dcy), wx.data(), wy.data(),
                                scratch.data(), mean.data(), mirror);
                const double w = std::cos(th);
                for (int c = 0; c < C; ++c) sum[c] += w * mean[c];
                if (mirror)
                    for (int c = 0; c < C; ++c) sum[C + c] += w * mirror[c];
                wsum += w;
            }
        for (int c = 0; c < C; ++c) px[c] = float(sum[c] / wsum);
        if (mirror)
            for (int c = 0; c < C; ++c) px2[c] = float(sum[C + c] / wsum);
    }

    const CubeToLatLong& t;
    const int C;
    std::vector<double> wx, wy, mean, sum;
    std::vector<float> scratch;
};

// Rows y (and with sym their mirrors) as work items; each texel on its own, so any
// split gives the same bits.
template <int NC>
void cube_to_latlong_rows(const CubeToLatLong& t, const Executor& exec) {
    const size_t items = t.sym ? size_t(t.H + 1) / 2 : size_t(t.H);
    exec.parallel_for(0, items, Executor::row_grain(size_t(t.W) * (t.sym ? 2 : 1), 8192),
                      [&](size_t y0, size_t y1) {
                          LatLongRowWriter<NC> w(t);
                          for (size_t y = y0; y < y1; ++y) w.row(y);
                      });
}

// The cube's texel solid angles (one n x n table serves every face) and face pointers.
void cube_in(const EnvImage& input, const Executor& exec, CubeIn* in) {
    in->env = &input;
    in->n = input.planes[0].width();
    in->C = input.channels();
    const int n = in->n;
    in->omega.resize(size_t(n) * n);
    for (int f = 0; f < 6; ++f) in->face_data[f] = input.planes[f].data();
    in->row_stride = input.planes[0].cview().row_stride;
    exec.parallel_for(
        0, size_t(n), Executor::row_grain(size_t(n)), [&](size_t j0, size_t j1) {
            for (size_t j = j0; j < j1; ++j)
                for (int i = 0; i < n; ++i)
                    in->omega[j * n + i] = float(cube_texel_solid_angle(n, i, int(j)));
        });
}

Result<EnvImage> cube_to_latlong(const EnvImage& input, int W,
                                 const std::array<double, 9>& M, const Executor& exec) {
    CubeToLatLong t;
    cube_in(input, exec, &t.in);
    const int C = t.in.C, H = W / 2;
    t.sphi.resize(size_t(W));
    t.cphi.resize(size_t(W));
    for (int x = 0; x < W; ++x) {
        const double phi = 2 * kPi * (0.5 - (x + 0.5) / W);
        t.sphi[x] = std::sin(phi);
        t.cphi[x] = std::cos(phi);
    }
    auto allocated = allocate_env_uninitialized(EnvProjection::LatLong, W, H, C);
    if (!allocated) return allocated.error();
    t.out = &allocated.value();
    t.M = M;
    t.W = W;
    t.H = H;
    t.kx = -2 * kPi / W;
    t.ky = -kPi / H;
    t.sym = std::fabs(M[4] - 1) < 1e-12;
    switch (C) {  // the common channel counts get their own loops
    case 1: cube_to_latlong_rows<1>(t, exec); break;
    case 3: cube_to_latlong_rows<3>(t, exec); break;
    case 4: cube_to_latlong_rows<4>(t, exec); break;
    default: cube_to_latlong_rows<0>(t, exec); break;
    }
    return std::move(allocated.value());
}

}  // namespace

std::optional<Result<EnvImage>> convert_env_direct(const EnvImage& input, EnvProjection to,
                                                   int size, const EnvOrientation& o,
                                                   const Executor& exec) {
    const auto M = orientation_matrix(o);
    if (input.channels() > 16) return std::nullopt;  // gather_latlong's accumulators
    if (input.projection == EnvProjection::Cube && to == EnvProjection::LatLong)
        return cube_to_latlong(input, size, M, exec);
    // Lat-long -> cube needs +Y kept (rotations about +Y and mirrors): then the input's
    // longitude is sign * phi + phi0 and its latitude the output's. d_in = M^T d_out:
    // (x, z)_in = A (x, z)_out with A = [[M0, M6], [M2, M8]].
    const bool keeps_y = std::fabs(M[4] - 1) < 1e-12;
    if (input.projection != EnvProjection::LatLong || to != EnvProjection::Cube || !keeps_y)
        return std::nullopt;
    LongitudeMap lm;
    lm.sign = M[0] * M[8] - M[6] * M[2] < 0 ? -1 : 1;
    lm.phi0 = std::atan2(M[6], M[8]);
    return latlong_to_cube(input, size, lm, exec);
}

}  // namespace texkit
