// The batched grid kernel of texkit/noise/noise.h: one row of one octave at a time.
//
// Along a grid row y and z are fixed, so in Perlin's trilinear blend of the eight
// corner gradients the y/z weights v, w and the y/z parts of every dot product are
// row constants. Within one lattice cell (a run of texels with the same floor(x)) the
// noise is then, exactly in real arithmetic,
//     n(fx) = L0(fx) + fade(fx) * (L1(fx) - L0(fx)),
//     L0(fx) = a0 fx + b0  (the x = 0 face: y/z-blended corner values),
//     L1(fx) = a1 fx + b1  (the x = 1 face, with the corners' (fx - 1)),
// so a texel costs one fade and a few multiply-adds, and the hashing is paid once per
// cell face, not per texel: 7 permutation lookups per face, and a cell's x = 1 face is
// the next cell's x = 0 face. The per-texel loops are straight-line double
// arithmetic that the compiler vectorises; the same source is compiled twice, for the
// x86-64 baseline (SSE2) and for AVX2, and one dispatch point picks one. No FMA is
// enabled in either, so both give bit-identical results. Against Perlin's operation
// order (perlin_noise) the grouping differs, which changes results by a few ulp of the
// octave's magnitude (measured max 5e-16 Perlin, 7e-16 fBm6; tests assert 1e-12).

// FP exceptions are never inspected here, so let the compiler if-convert comparisons
// (otherwise -ftrapping-math keeps the floor loop scalar). Value-safe: no result changes.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("no-trapping-math")
#endif

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "noise/noise_pvt.h"
#include "texkit/noise/noise.h"

namespace texkit {
namespace {

struct GradTables {
    double gx[16], gy[16], gz[16];
    GradTables() { detail::gradient_table(gx, gy, gz); }
};
const GradTables& grad_tables() {
    static const GradTables t;
    return t;
}

// floor(x) for |x| < 2^51 without a library call, so the loop vectorises on SSE2:
// adding and subtracting 1.5 * 2^52 rounds to the nearest integer, then corrects down.
constexpr double kRoundMagic = 6755399441055744.0;
inline double floor_exact(double x) {
    const double r = (x + kRoundMagic) - kRoundMagic;
    return r > x ? r - 1.0 : r;
}

inline double fade(double t) {
    return t * t * t * (t * (t * 6 - 15) + 10);
}

struct RowArgs {
    const NoiseOctave* oc;
    const uint8_t* p;
    double ty, tz;  // texel-space y and z of the row
    int width;
    double amp;
    double* __restrict acc;   // width: the running fractal sum
    double* __restrict fx;    // width: scratch, fraction of x in its cell
    double* __restrict cell;  // width: scratch, floor(x)
};

template <int Mode>
inline __attribute__((always_inline)) double octave_term(double n) {
    if constexpr (Mode == 0) {
        return n;
    } else if constexpr (Mode == 1) {
        return std::fabs(n);
    } else {
        const double r = 1 - std::fabs(n);
        return r * r;
    }
}

// The row's constants: the hashed y/z lattice indices, and for edge q = cy + 2 cz of a
// cell and gradient id h the trilinear-weighted x slope G and y/z part K of the
// corner's dot product.
struct RowConstants {
    int Y0, Y1, Z0, Z1;
    double G[4][16], K[4][16];
};

inline __attribute__((always_inline)) void row_constants(const RowArgs& a,
                                                         RowConstants* rc) {
    const GradTables& T = grad_tables();
    const NoiseOctave& oc = *a.oc;
    const double py = oc.base[1] + a.ty * oc.step[1];
    const double pz = oc.base[2] + a.tz * oc.step[2];
    const double fy0 = std::floor(py), fz0 = std::floor(pz);
    const int64_t iy = int64_t(fy0), iz = int64_t(fz0);
    rc->Y0 = detail::lattice_hash_index(iy, oc.period.y);
    rc->Y1 = detail::lattice_hash_index(iy + 1, oc.period.y);
    rc->Z0 = detail::lattice_hash_index(iz, oc.period.z);
    rc->Z1 = detail::lattice_hash_index(iz + 1, oc.period.z);
    const double fy = py - fy0, fz = pz - fz0;
    const double v = fade(fy), w = fade(fz);
    const double wq[4] = {(1 - v) * (1 - w), v * (1 - w), (1 - v) * w, v * w};
    const double dy[2] = {fy, fy - 1}, dz[2] = {fz, fz - 1};
    for (int q = 0; q < 4; ++q)
        for (int h = 0; h < 16; ++h) {
            rc->G[q][h] = wq[q] * T.gx[h];
            rc->K[q][h] = wq[q] * (T.gy[h] * dy[q & 1] + T.gz[h] * dz[q >> 1]);
        }
}

// Positions from the texel index (never accumulated): their cells floor(x) into a.cell
// and fractions into a.fx.
inline __attribute__((always_inline)) void row_cells(const RowArgs& a) {
    double* __restrict fxs = a.fx;
    double* __restrict cells = a.cell;
    const double bx = a.oc->base[0], sx = a.oc->step[0];
    for (int i = 0; i < a.width; ++i) {
        const double x = bx + (double(i) + 0.5) * sx;
        const double f = floor_exact(x);
        fxs[i] = x - f;
        cells[i] = f;
    }
}

// The y/z-blended x slope (al) and offset (be) of a cell face.
struct Face {
    double al, be;
};

// The face at wrapped lattice x = xm: 7 permutation lookups and 8 table loads.
inline __attribute__((always_inline)) Face cell_face(const uint8_t* p,
                                                     const RowConstants& rc, int64_t xm) {
    const int pa = p[detail::fold_hash_index(xm)];
    const int a0 = p[pa + rc.Y0], a1 = p[pa + rc.Y1];
    const int h0 = p[a0 + rc.Z0] & 15, h1 = p[a1 + rc.Z0] & 15;
    const int h2 = p[a0 + rc.Z1] & 15, h3 = p[a1 + rc.Z1] & 15;
    return {rc.G[0][h0] + rc.G[1][h1] + rc.G[2][h2] + rc.G[3][h3],
            rc.K[0][h0] + rc.K[1][h1] + rc.K[2][h2] + rc.K[3][h3]};
}

// Mode 0: acc += amp n; 1: acc += amp |n|; 2: acc += amp (1 - |n|)^2.
template <int Mode>
inline __attribute__((always_inline)) void octave_row(const RowArgs& a) {
    RowConstants rc;
    row_constants(a, &rc);
    row_cells(a);
    const int W = a.width;
    double* __restrict acc = a.acc;
    const double* __restrict fxs = a.fx;
    const double* __restrict cells = a.cell;
    const int64_t Px = a.oc->period.x;
    const double amp = a.amp;
    double prev = std::numeric_limits<double>::quiet_NaN();
    int64_t xm1 = 0;
    // A cell's x = 1 face is the next cell's x = 0 face, so consecutive cells compute
    // one new face each.
    Face f1{0, 0};
    for (int i = 0; i < W;) {
        const double c = cells[i];
        int j = i + 1;
        while (j < W && cells[j] == c) ++j;
        // Wrapped lattice x of the cell's two faces; consecutive cells step by one.
        Face f0;
        int64_t xm0;
        if (c == prev + 1) {
            xm0 = xm1;
            f0 = f1;
        } else {
            xm0 = detail::floor_mod(int64_t(c), Px);
            f0 = cell_face(a.p, rc, xm0);
        }
        xm1 = xm0 + 1 == Px ? 0 : xm0 + 1;
        prev = c;
        f1 = cell_face(a.p, rc, xm1);
        const double al0 = f0.al, be0 = f0.be;
        const double al1 = f1.al, be1 = f1.be - al1;  // the x = 1 face sees (fx - 1)
        const double d1 = al1 - al0, d0 = be1 - be0;
        for (int k = i; k < j; ++k) {
            const double f = fxs[k];
            acc[k] += amp * octave_term<Mode>(al0 * f + be0 + fade(f) * (d1 * f + d0));
        }
        i = j;
    }
}

void row_baseline(const RowArgs& a, int mode) {
    switch (mode) {
    case 1: octave_row<1>(a); break;
    case 2: octave_row<2>(a); break;
    default: octave_row<0>(a); break;
    }
}

#if defined(__x86_64__) && defined(__GNUC__)
#define TEXKIT_NOISE_HAVE_AVX2 1
// Same source, AVX2 code generation (no "fma": results stay bit-identical).
__attribute__((target("avx2"))) void row_avx2(const RowArgs& a, int mode) {
    switch (mode) {
    case 1: octave_row<1>(a); break;
    case 2: octave_row<2>(a); break;
    default: octave_row<0>(a); break;
    }
}
bool cpu_has_avx2() {
    static const bool has = __builtin_cpu_supports("avx2");
    return has;
}
#endif

using RowFn = void (*)(const RowArgs&, int);
RowFn select_kernel(int kernel) {
#ifdef TEXKIT_NOISE_HAVE_AVX2
    if (kernel == 0 && cpu_has_avx2()) return row_avx2;
#endif
    (void)kernel;
    return row_baseline;
}

int mode_of(NoiseType t) {
    return t == NoiseType::Turbulence ? 1 : t == NoiseType::Ridged ? 2 : 0;
}

}  // namespace

const char* detail::grid_kernel_name(int kernel) {
    return select_kernel(kernel) == row_baseline ? "scalar" : "avx2";
}

namespace detail {
Status check_slice_z(const NoisePlan& plan, double z_texel) {
    if (!std::isfinite(z_texel))
        return {ErrorCode::InvalidArgument, "slice z is not finite"};
    for (const NoiseOctave& oc : plan.octaves)
        if (!(std::fabs(oc.base[2] + z_texel * oc.step[2]) < 1099511627776.0))
            return {ErrorCode::InvalidArgument, "slice z puts noise positions beyond 2^40"};
    return {};
}

// Rows `row` in [0, rows) of the slices: slice = row / height, y = row % height; the
// slice's texel z is z_of(slice). Writes raw values to channel 0 of views[slice].
Status render_noise_rows(const NoisePlan& plan, const std::vector<ImageView>& views,
                         const std::vector<double>& z_texel, const Executor& exec) {
    if (plan.octaves.empty()) return {ErrorCode::InvalidArgument, "empty noise plan"};
    const int W = views.at(0).width, H = views.at(0).height;
    for (const ImageView& v : views)
        if (v.width != W || v.height != H || v.channels < 1)
            return {ErrorCode::InvalidArgument, "noise slices differ in size"};
    const RowFn fn = select_kernel(plan.options.kernel);
    const int mode = mode_of(plan.options.type);
    const size_t rows = views.size() * size_t(H);
    const size_t grain =
        Executor::row_grain(size_t(W) * plan.octaves.size(), size_t(1) << 16);
    exec.parallel_for(0, rows, grain, [&](size_t r0, size_t r1) {
        std::vector<double> buf(3 * size_t(W));
        RowArgs a{};
        a.p = plan.perm.p.data();
        a.width = W;
        a.acc = buf.data();
        a.fx = buf.data() + W;
        a.cell = buf.data() + 2 * size_t(W);
        for (size_t r = r0; r < r1; ++r) {
            const size_t slice = r / size_t(H);
            const int y = int(r % size_t(H));
            std::memset(a.acc, 0, sizeof(double) * size_t(W));
            a.ty = y + 0.5;
            a.tz = z_texel[slice];
            for (const NoiseOctave& oc : plan.octaves) {
                a.oc = &oc;
                a.amp = oc.amplitude;
                fn(a, mode);
            }
            const ImageView& v = views[slice];
            float* row = v.row(y);
            if (v.channels == 1) {
                for (int x = 0; x < W; ++x) row[x] = float(a.acc[x]);
            } else {
                for (int x = 0; x < W; ++x)
                    row[size_t(x) * size_t(v.channels)] = float(a.acc[x]);
            }
        }
    });
    return {};
}
}  // namespace detail

Status render_noise_row(const NoisePlan& plan, int row, double z_texel, double* out) {
    const int W = plan.options.width;
    if (W <= 0 || row < 0 || row >= plan.options.height || !out)
        return {ErrorCode::InvalidArgument, "noise row outside the plan's grid"};
    if (plan.octaves.empty()) return {ErrorCode::InvalidArgument, "empty noise plan"};
    if (Status s = detail::check_slice_z(plan, z_texel); !s.ok()) return s;
    std::vector<double> scratch(2 * size_t(W));
    std::memset(out, 0, sizeof(double) * size_t(W));
    RowArgs a{};
    a.p = plan.perm.p.data();
    a.width = W;
    a.acc = out;
    a.fx = scratch.data();
    a.cell = scratch.data() + W;
    a.ty = row + 0.5;
    a.tz = z_texel;
    const RowFn fn = select_kernel(plan.options.kernel);
    for (const NoiseOctave& oc : plan.octaves) {
        a.oc = &oc;
        a.amp = oc.amplitude;
        fn(a, mode_of(plan.options.type));
    }
    return {};
}

Status render_noise_slice(const NoisePlan& plan, double z_texel, ImageView out,
                          const Executor& exec) {
    if (out.empty()) return {ErrorCode::InvalidArgument, "empty noise output"};
    if (plan.options.width > 0 &&
        (out.width != plan.options.width || out.height != plan.options.height))
        return {ErrorCode::InvalidArgument,
                "noise output size differs from the plan's grid"};
    if (Status s = detail::check_slice_z(plan, z_texel); !s.ok()) return s;
    return detail::render_noise_rows(plan, {out}, {z_texel}, exec);
}

}  // namespace texkit
