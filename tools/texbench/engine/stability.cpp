// Regime sweeps of every sampling method (tools/texbench/engine/stability.h): where each
// method breaks and how, measured against exact (closed-form) truths, plus the sweep that
// produced Auto's error model (method_select.cpp).
#include "engine/stability.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <random>

#include "texkit/mip/sat.h"
#include "texkit/sample/method_select.h"
#include "texkit/sample/sampler.h"

namespace texkit {

namespace {

constexpr double kPi = 3.14159265358979323846;
const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

inline double sinc(double z) {
    return std::fabs(z) < 1e-8 ? 1 - z * z / 6 : std::sin(z) / z;
}

// Deterministic per-item random numbers: splitmix64 of (seed, a, b, k).
struct Rng {
    uint64_t s;
    Rng(uint64_t seed, uint64_t a, uint64_t b, uint64_t k)
        : s(seed * 0x9e3779b97f4a7c15ull ^ (a << 48) ^ (b << 32) ^ k) {}
    double next() {
        uint64_t z = (s += 0x9e3779b97f4a7c15ull);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        z ^= z >> 31;
        return double(z >> 11) * (1.0 / 9007199254740992.0);
    }
};

}  // namespace

BroadbandTexture::BroadbandTexture(int size, uint32_t seed, int components)
    : m_size(std::max(1, size)) {
    components = std::max(1, components);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> U(0, 1);
    const double n_max = m_size / 2.5;  // |n| of the 2.5-texel wavelength
    for (int c = 0; c < components; ++c) {
        // |n| log-uniform in [1, n_max]: equal energy per octave.
        const double r = std::pow(std::max(1.0, n_max), U(rng));
        const double th = 2 * kPi * U(rng);
        double nx = std::round(r * std::cos(th)), ny = std::round(r * std::sin(th));
        if (nx == 0 && ny == 0) nx = 1;
        while (std::hypot(nx, ny) > std::max(1.0, n_max) && (nx != 0 || ny != 0)) {
            nx = std::trunc(nx * 0.9);
            ny = std::trunc(ny * 0.9);
            if (nx == 0 && ny == 0) nx = 1;
        }
        m_waves.push_back({2 * kPi * nx / m_size, 2 * kPi * ny / m_size, 2 * kPi * U(rng)});
    }
    // Variance sum A^2 / 2 = 0.15^2.
    m_amp = 0.15 * std::sqrt(2.0 / components);
}

double BroadbandTexture::value(double x, double y) const {
    double s = 0;
    for (const Wave& w : m_waves) s += std::cos(w.kx * x + w.ky * y + w.phase);
    return 0.5 + m_amp * s;
}

double BroadbandTexture::box_average(double cx, double cy, double ax, double ay, double bx,
                                     double by) const {
    // The average of cos(k.p + phi) over p = c + s a + t b, s, t uniform in [-1/2, 1/2],
    // is cos(k.c + phi) sinc(k.a / 2) sinc(k.b / 2).
    double s = 0;
    for (const Wave& w : m_waves)
        s += std::cos(w.kx * cx + w.ky * cy + w.phase) *
             sinc(0.5 * (w.kx * ax + w.ky * ay)) * sinc(0.5 * (w.kx * bx + w.ky * by));
    return 0.5 + m_amp * s;
}

Image BroadbandTexture::image(const Executor& exec) const {
    Image img(m_size, m_size, 1);
    ImageView v = img.view();
    exec.parallel_for(0, size_t(m_size), 8, [&](size_t y0, size_t y1) {
        for (size_t y = y0; y < y1; ++y) {
            float* row = v.row(int(y));
            for (int x = 0; x < m_size; ++x)
                row[x] = float(value(x + 0.5, double(y) + 0.5));
        }
    });
    return img;
}

namespace {

Status prepare_all(SamplerTexture& t, WrapMode w, const Executor& exec, bool ripmap = true,
                   bool sat = true) {
    MipmapOptions mo;
    mo.wrap_s = mo.wrap_t = w;
    for (SampleMethod m : all_sample_methods()) {
        const TextureStructure s = structure_for(m);
        if ((s == TextureStructure::Ripmap && !ripmap) ||
            (s == TextureStructure::Sat && !sat))
            continue;
        Status st = t.prepare(m, mo, exec);
        if (!st) return st;
    }
    return {};
}

SampleOptions options_for(SampleMethod m, WrapMode w, float max_aniso, float tol) {
    SampleOptions o;
    o.method = m;
    o.wrap_s = o.wrap_t = w;
    o.max_aniso = max_aniso;
    o.tolerance = tol;
    return o;
}

// One footprint of the model sweep: perpendicular axes of `major` and `minor` texels at
// a random angle, at a random position.
struct Probe {
    double x, y, ax, ay, bx, by;
};
Probe random_probe(Rng& r, int size, double major, double minor) {
    const double th = 2 * kPi * r.next();
    const double c = std::cos(th), s = std::sin(th);
    return {r.next() * size, r.next() * size, major * c, major * s, -minor * s, minor * c};
}

struct ErrAcc {
    double sq = 0, texels = 0;
    uint64_t n = 0;
};

// RMS error and mean texels of `sampler` over `count` random probes of one cell.
ErrAcc measure_cell(const Sampler& sm, const BroadbandTexture& tex, uint64_t seed, int i,
                    int j, int count, double major, double minor, const Executor& exec) {
    const int N = tex.size();
    return exec.parallel_reduce(
        0, size_t(count), 256, ErrAcc{},
        [&](size_t b, size_t e) {
            ErrAcc a;
            for (size_t k = b; k < e; ++k) {
                Rng r(seed, uint64_t(i), uint64_t(j), k);
                const Probe p = random_probe(r, N, major, minor);
                const Footprint fp{p.ax / N, p.ay / N, p.bx / N, p.by / N};
                float out[1];
                a.texels += sm.sample(p.x / N, p.y / N, fp, out);
                const double d = out[0] - tex.box_average(p.x, p.y, p.ax, p.ay, p.bx, p.by);
                a.sq += d * d;
                ++a.n;
            }
            return a;
        },
        [](ErrAcc x, const ErrAcc& y) {
            x.sq += y.sq;
            x.texels += y.texels;
            x.n += y.n;
            return x;
        });
}

}  // namespace

Result<ErrorModelTable> measure_error_model(const ErrorModelOptions& options,
                                            const Executor& exec) {
    if (options.texture_size < 16 || options.samples_per_cell < 1)
        return Error{ErrorCode::InvalidArgument,
                     "error model: texture >= 16, samples >= 1"};
    const BroadbandTexture tex(options.texture_size, options.seed);
    SamplerTexture t = SamplerTexture::from_image(tex.image(exec));
    Status st = prepare_all(t, WrapMode::Repeat, exec, false, false);
    if (!st) return st;
    const WrapMode R = WrapMode::Repeat;
    auto mk = [&](SampleMethod m, float ma) {
        return Sampler::create(t, options_for(m, R, ma, 0.01f));
    };
    auto tri = mk(SampleMethod::Trilinear, 16), ewa = mk(SampleMethod::Ewa, 1e4f),
         bil = mk(SampleMethod::Bilinear, 16), cub = mk(SampleMethod::Bicubic, 16);
    if (!tri || !ewa || !bil || !cub)
        return Error{ErrorCode::Internal, "error model: sampler creation failed"};
    ErrorModelTable T{};
    const int S = options.samples_per_cell;
    const uint64_t seed = options.seed;
    for (int i = 0; i < ErrorModelTable::kMinor; ++i)
        for (int j = 0; j < ErrorModelTable::kRatio; ++j) {
            const double minor = std::exp2(i - 2), major = minor * std::exp2(j);
            auto rms = [](const ErrAcc& a) { return float(std::sqrt(a.sq / double(a.n))); };
            const ErrAcc et =
                measure_cell(tri.value(), tex, seed, i, j, S, major, minor, exec);
            const ErrAcc ee =
                measure_cell(ewa.value(), tex, seed, i, j, S, major, minor, exec);
            T.trilinear[i][j] = rms(et);
            T.ewa[i][j] = rms(ee);
            T.ewa_texels[i][j] = float(ee.texels / double(ee.n));
            // Aniso with P = 2^(j - e) probes: max_aniso = P caps the probe count.
            for (int e = 0; e < ErrorModelTable::kRatio; ++e) {
                if (e > j) {
                    T.aniso[i][j][e] = T.trilinear[i][j];
                    continue;
                }
                auto an = mk(SampleMethod::Aniso, float(std::exp2(j - e)));
                if (!an) return an.status();
                T.aniso[i][j][e] =
                    rms(measure_cell(an.value(), tex, seed, i, j, S, major, minor, exec));
            }
        }
    for (int i = 0; i < ErrorModelTable::kMag; ++i) {
        const double m = std::exp2(i - 4);
        const ErrAcc eb = measure_cell(bil.value(), tex, seed, 100 + i, 0, S, m, m, exec);
        const ErrAcc ec = measure_cell(cub.value(), tex, seed, 100 + i, 0, S, m, m, exec);
        T.bilinear[i] = float(std::sqrt(eb.sq / double(eb.n)));
        T.bicubic[i] = float(std::sqrt(ec.sq / double(ec.n)));
    }
    return T;
}

std::string error_model_cpp(const ErrorModelTable& T) {
    std::string s;
    char buf[64];
    // A C++ float literal: "%.4g" plus a '.' when it printed an integer.
    auto lit = [&](bool comma, double v) {
        std::snprintf(buf, sizeof buf, "%.4g", v);
        std::string t = buf;
        if (t.find_first_of(".e") == std::string::npos) t += ".";
        if (comma) s += ", ";
        s += t;
        s += 'f';
    };
    auto table = [&](const char* name,
                     const float(&t)[ErrorModelTable::kMinor][ErrorModelTable::kRatio]) {
        s += std::string("constexpr float ") + name + "[kMinor][kRatio] = {\n";
        for (int i = 0; i < ErrorModelTable::kMinor; ++i) {
            s += "    {";
            for (int j = 0; j < ErrorModelTable::kRatio; ++j) lit(j > 0, double(t[i][j]));
            s += "},\n";
        }
        s += "};\n";
    };
    auto row = [&](const char* name, const float(&t)[ErrorModelTable::kMag]) {
        s += std::string("constexpr float ") + name + "[kMag] = {";
        for (int i = 0; i < ErrorModelTable::kMag; ++i) lit(i > 0, double(t[i]));
        s += "};\n";
    };
    table("kTrilinear", T.trilinear);
    s += "constexpr float kAniso[kMinor][kRatio][kRatio] = {\n";
    for (int i = 0; i < ErrorModelTable::kMinor; ++i) {
        s += "    {";
        for (int j = 0; j < ErrorModelTable::kRatio; ++j) {
            s += j ? ",\n     {" : "{";
            for (int e = 0; e < ErrorModelTable::kRatio; ++e)
                lit(e > 0, double(T.aniso[i][j][e]));
            s += "}";
        }
        s += "},\n";
    }
    s += "};\n";
    table("kEwa", T.ewa);
    table("kEwaTexels", T.ewa_texels);
    row("kBilinearMag", T.bilinear);
    row("kBicubicMag", T.bicubic);
    return s;
}

// ---------------------------------------------------------------------------------------
// Regimes.

namespace {

struct Query {
    double u, v;
    Footprint fp;
    double truth;  // NaN: no truth for this query
};

struct Case {
    std::string param;
    std::vector<Query> q;
};

// A method or a bicubic variant.
struct Variant {
    std::string name;
    SampleOptions opt;
};

std::vector<Variant> method_variants(WrapMode w, const StabilityOptions& so,
                                     bool cubic_variants) {
    std::vector<Variant> v;
    for (SampleMethod m : all_sample_methods())
        v.push_back(
            {std::string(to_string(m)), options_for(m, w, so.max_aniso, so.tolerance)});
    if (cubic_variants) {
        SampleOptions o = options_for(SampleMethod::Bicubic, w, so.max_aniso, so.tolerance);
        o.cubic = CubicKernel::Mitchell;
        v.push_back({"bicubic/mitchell", o});
        o.cubic = CubicKernel::BSpline;
        v.push_back({"bicubic/bspline", o});
        o.cubic = CubicKernel::CatmullRom;
        o.cubic_clamp = true;
        v.push_back({"bicubic/catmull-rom+clamp", o});
    }
    return v;
}

std::string fmt(const char* f, double a) {
    char buf[96];
    std::snprintf(buf, sizeof buf, f, a);
    return buf;
}

// Runs one variant over one case (single thread, timed) and fills the row's figures.
StabilityRow evaluate(const std::string& regime, const Case& c, const Variant& var,
                      const SamplerTexture& tex) {
    StabilityRow row;
    row.regime = regime;
    row.param = c.param;
    row.method = var.name;
    auto sm = Sampler::create(tex, var.opt);
    if (!sm) {
        row.breaks = "refuses: " + sm.error().message;
        return row;
    }
    const int C = tex.channels();
    std::vector<float> out(c.q.size());
    std::vector<float> px(static_cast<size_t>(C));
    uint64_t texels = 0;
    // Time the loop at least 3 times (and until ~2 ms have passed, at most 5): the
    // fastest run, since a shared machine only ever adds time.
    double best_ns = 0;
    int reps = 0;
    double spent = 0;
    do {
        const auto t0 = std::chrono::steady_clock::now();
        uint64_t tx = 0;
        for (size_t k = 0; k < c.q.size(); ++k) {
            tx += sm->sample(c.q[k].u, c.q[k].v, c.q[k].fp, px.data());
            out[k] = px[0];
        }
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double ns = s * 1e9 / double(std::max<size_t>(1, c.q.size()));
        best_ns = reps == 0 ? ns : std::min(best_ns, ns);
        texels = tx;
        spent += s;
        ++reps;
    } while ((reps < 3 || spent < 2e-3) && reps < 5);
    row.samples = c.q.size();
    row.ns_per_sample = best_ns;
    row.texels_per_sample = double(texels) / double(std::max<size_t>(1, c.q.size()));
    double sq = 0, mx = 0, lo = kInf, hi = -kInf;
    double so = 0, so2 = 0, st = 0, st2 = 0;
    uint64_t nt = 0;
    for (size_t k = 0; k < c.q.size(); ++k) {
        const double o = out[k];
        if (!std::isfinite(o)) {
            ++row.nonfinite;
            continue;
        }
        lo = std::min(lo, o);
        hi = std::max(hi, o);
        const double t = c.q[k].truth;
        if (std::isnan(t)) continue;
        const double d = o - t;
        sq += d * d;
        mx = std::max(mx, std::fabs(d));
        so += o, so2 += o * o, st += t, st2 += t * t;
        ++nt;
    }
    row.min_value = std::isfinite(lo) ? lo : 0;
    row.max_value = std::isfinite(hi) ? hi : 0;
    if (nt > 0) {
        row.rms_error = std::sqrt(sq / double(nt));
        row.max_error = mx;
        const double n = double(nt);
        const double vo = std::max(0.0, so2 / n - (so / n) * (so / n));
        const double vt = std::max(0.0, st2 / n - (st / n) * (st / n));
        row.variance_ratio = vt > 1e-12 ? vo / vt : (vo > 1e-12 ? 1e9 : 1);
    }
    return row;
}

// The one-line "how it breaks" of a row with figures (regime-specific rules).
void classify(StabilityRow& r, double ok_error) {
    if (!r.breaks.empty()) return;  // refused
    if (r.nonfinite > 0) {
        r.breaks = "propagates NaN: " + fmt("%.3g%% of samples non-finite",
                                            100.0 * double(r.nonfinite) /
                                                double(std::max<uint64_t>(1, r.samples)));
        return;
    }
    if (r.regime == "hdr-spike") {
        if (r.min_value < -1e-3)
            r.breaks = "rings: min " + fmt("%.4g", r.min_value) + ", max " +
                       fmt("%.5g", r.max_value);
        else if (r.max_value > 1000.001)
            r.breaks = "overshoots: max " + fmt("%.5g", r.max_value);
        else
            r.breaks = "ok: range [" + fmt("%.3g", r.min_value) + ", " +
                       fmt("%.5g", r.max_value) + "]";
        return;
    }
    if (r.rms_error < 0) {
        r.breaks = "ok: finite";
        return;
    }
    if (r.rms_error <= ok_error) {
        r.breaks = "ok";
        return;
    }
    const std::string e = fmt("rms %.3g", r.rms_error);
    if (r.variance_ratio > 1.25)
        r.breaks =
            "aliases: " + e + ", variance " + fmt("%.3gx the truth's", r.variance_ratio);
    else if (r.variance_ratio < 0.8)
        r.breaks = "blurs: " + e + ", keeps " +
                   fmt("%.2g%% of the variance", 100 * r.variance_ratio);
    else
        r.breaks = "inexact: " + e;
}

// Broadband queries: `count` footprints with perpendicular axes (major, minor texels),
// random (or fixed, angle_deg >= 0) orientation and position.
Case broadband_case(const std::string& param, const BroadbandTexture& tex, uint64_t tag,
                    int count, double major, double minor, double angle_deg = -1) {
    Case c{param, {}};
    const int N = tex.size();
    for (int k = 0; k < count; ++k) {
        Rng r(99, tag, 0, uint64_t(k));
        Probe p = random_probe(r, N, major, minor);
        if (angle_deg >= 0) {
            const double th = angle_deg * kPi / 180;
            p.ax = major * std::cos(th), p.ay = major * std::sin(th);
            p.bx = -minor * std::sin(th), p.by = minor * std::cos(th);
        }
        c.q.push_back({p.x / N,
                       p.y / N,
                       {p.ax / N, p.ay / N, p.bx / N, p.by / N},
                       tex.box_average(p.x, p.y, p.ax, p.ay, p.bx, p.by)});
    }
    return c;
}

// The sampler's documented derivative rule (NaN -> 0, +-Inf and beyond -> +-1e12 texels).
double sanitized(double d) {
    if (std::isnan(d)) return 0;
    return std::clamp(d, -1e12, 1e12);
}

struct Runner {
    const StabilityOptions& so;
    StabilityReport& rep;
    int total_cases;
    int done = 0;
    bool cancelled = false;

    void run(const std::string& regime, const std::vector<Case>& cases,
             const SamplerTexture& tex, const std::vector<Variant>& vars,
             const std::map<std::string, std::string>& refused = {}) {
        for (const Case& c : cases) {
            if (cancelled) return;
            for (const Variant& v : vars) {
                StabilityRow r;
                auto it = refused.find(v.name);
                if (it != refused.end()) {
                    r.regime = regime;
                    r.param = c.param;
                    r.method = v.name;
                    r.breaks = it->second;
                } else {
                    r = evaluate(regime, c, v, tex);
                }
                classify(r, so.ok_error);
                rep.rows.push_back(std::move(r));
            }
            ++done;
            if (so.progress && !so.progress(float(done) / float(std::max(1, total_cases))))
                cancelled = true;
        }
    }
};

// Float32 prefix sums (the naive GPU/CPU table) of the values `val(x, y)`, kept only
// for rows in [keep0, H]: S(x, y) = S(x, y - 1) + rowprefix(x, y), all in float.
std::vector<std::vector<float>> float_prefix_rows(
    int W, int H, int keep0, const std::function<float(int, int)>& val) {
    std::vector<std::vector<float>> keep(size_t(H - keep0 + 1), std::vector<float>());
    std::vector<float> S(size_t(W) + 1, 0.f);
    if (keep0 == 0) keep[0] = S;
    for (int y = 0; y < H; ++y) {
        float rp = 0;
        for (int x = 0; x < W; ++x) {
            rp += val(x, y);
            S[size_t(x) + 1] += rp;
        }
        if (y + 1 >= keep0) keep[size_t(y + 1 - keep0)] = S;
    }
    return keep;
}

inline float byte_value(int x, int y) {
    uint32_t h = uint32_t(x) * 73856093u ^ uint32_t(y) * 19349663u;
    h ^= h >> 13;
    h *= 0x5bd1e995u;
    h ^= h >> 15;
    return float(h & 255u) / 255.f;
}

// The texture sizes of the size and sat-precision regimes.
std::vector<int> stability_sizes(bool quick) {
    std::vector<int> sizes = {1, 2, 3, 64, 256, 1024};
    if (!quick) sizes.insert(sizes.end(), {4096, 16384});
    return sizes;
}
std::vector<int> stability_sat_sizes(bool quick) {
    std::vector<int> sizes = {256, 1024, 4096};
    if (!quick) sizes.push_back(16384);
    return sizes;
}

// The sweep's shared state: the options, the report being filled, the broadband texture
// (N^2) and its sampler set, and the progress counter. One method per regime.
class StabilitySweep {
public:
    StabilitySweep(const StabilityOptions& options, const Executor& executor,
                   StabilityReport& report, int total)
        : so(options),
          exec(executor),
          rep(report),
          Q(options.quick ? 600 : 3000),
          N(options.quick ? 256 : 512),
          bb(N, 1),
          run{options, report, total} {}

    Status prepare() {
        tex = SamplerTexture::from_image(bb.image(exec));
        if (Status st = prepare_all(tex, WrapMode::Repeat, exec); !st) return st;
        vars = method_variants(WrapMode::Repeat, so, false);
        return {};
    }
    bool cancelled() const { return run.cancelled; }
    int broadband_size() const { return N; }

    // Viewing angle: a pixel 1 texel wide on a plane seen at angle theta from the
    // normal has axes 1 and 1 / cos(theta) texels (random in-plane rotation).
    void sweep_angle() {
        std::vector<Case> cs;
        int k = 0;
        for (double a : {0.0, 60.0, 80.0, 85.0, 88.0, 89.0, 89.9}) {
            const double major = 1 / std::cos(a * kPi / 180);
            cs.push_back(
                broadband_case(fmt("%g deg", a), bb, uint64_t(10 + k++), Q, major, 1));
        }
        run.run("angle", cs, tex, vars);
    }

    // Anisotropy: major axis 64 texels, minor 64 / R (so the truth keeps its detail
    // across the footprint however thin it gets), random rotation; plus R = 16
    // axis-aligned and at 45 degrees (rip-maps and SATs only know axis-aligned boxes).
    void sweep_anisotropy() {
        std::vector<Case> cs;
        int k = 0;
        for (double r : {1.0, 4.0, 16.0, 64.0, 256.0, 1000.0, 10000.0})
            cs.push_back(
                broadband_case(fmt("R=%g", r), bb, uint64_t(30 + k++), Q, 64, 64 / r));
        cs.push_back(broadband_case("R=16 axis-aligned", bb, 50, Q, 64, 4, 0));
        cs.push_back(broadband_case("R=16 at 45 deg", bb, 51, Q, 64, 4, 45));
        run.run("anisotropy", cs, tex, vars);
    }

    // Magnification: isotropic footprints of 1/m texels.
    void sweep_magnification() {
        std::vector<Case> cs;
        int k = 0;
        for (double m : {1.0, 2.0, 8.0, 32.0, 256.0})
            cs.push_back(
                broadband_case(fmt("%gx", m), bb, uint64_t(60 + k++), Q, 1 / m, 1 / m));
        run.run("magnification", cs, tex, vars);
    }

    // Degenerate derivatives; the truth follows the documented rule (NaN -> 0,
    // Inf -> 1e12 texels): zero/NaN footprints are point values, huge ones the mean.
    void sweep_derivatives() {
        const double px = 1.0 / N;
        struct D {
            const char* name;
            Footprint fp;
        };
        const D ds[] = {{"zero", {0, 0, 0, 0}},
                        {"huge 1e30", {1e30, 0, 0, 1e30}},
                        {"Inf", {kInf, 0, 0, -kInf}},
                        {"NaN (all)", {kNaN, kNaN, kNaN, kNaN}},
                        {"NaN (one)", {kNaN, 0, 0, 4 * px}},
                        {"minor 0", {16 * px, 0, 0, 0}}};
        std::vector<Case> cs;
        int k = 0;
        for (const D& d : ds) {
            Case c{d.name, {}};
            for (int i = 0; i < Q; ++i) {
                Rng r(99, 70, 0, uint64_t(i));  // the same positions in every case
                const double x = r.next() * N, y = r.next() * N;
                const double ax = sanitized(d.fp.dudx * N), ay = sanitized(d.fp.dvdx * N),
                             bx = sanitized(d.fp.dudy * N), by = sanitized(d.fp.dvdy * N);
                c.q.push_back({x / N, y / N, d.fp, bb.box_average(x, y, ax, ay, bx, by)});
            }
            cs.push_back(std::move(c));
            ++k;
        }
        run.run("derivatives", cs, tex, vars);
    }

    // Texture sizes: a constant 0.3 up to 64 texels (any footprint, repeat wrap), a
    // linear ramp (x + 2 y) / (W + 2 H) from 256 up with clamp wrap and footprints kept
    // 40 texels away from the edges, where every prefilter of a linear function is exact
    // (up to the half-texel offsets of point sampling).
    Status sweep_sizes() {
        for (int n : stability_sizes(so.quick)) {
            if (run.cancelled) break;
            const bool ramp = n >= 256;
            const WrapMode w = ramp ? WrapMode::Clamp : WrapMode::Repeat;
            const int H = n == 3 ? 5 : n;  // 3 x 5: odd sizes
            Image img(n, H, 1);
            ImageView iv = img.view();
            exec.parallel_for(0, size_t(H), 64, [&](size_t y0, size_t y1) {
                for (size_t y = y0; y < y1; ++y)
                    for (int x = 0; x < n; ++x)
                        iv.at(x, int(y), 0) =
                            ramp ? float((x + 0.5 + 2 * (double(y) + 0.5)) / (n + 2.0 * H))
                                 : 0.3f;
            });
            SamplerTexture t = SamplerTexture::from_image(std::move(img));
            const bool big = n >= 16384;  // the full rip-map would need 4 GiB: skipped
            if (Status st = prepare_all(t, w, exec, !big, true); !st) return st;
            Case c{n == 3 ? std::string("3x5") : fmt("%g^2", n), {}};
            for (int i = 0; i < Q; ++i) {
                Rng r(99, 90, uint64_t(n), uint64_t(i));
                const int kind =
                    i % 3;  // isotropic 4 texels, 1 x 16 at 30 deg, magnified 1/4
                const double major = kind == 0 ? 4 : kind == 1 ? 16 : 0.25;
                const double minor = kind == 0 ? 4 : kind == 1 ? 1 : 0.25;
                const double th = kind == 1 ? kPi / 6 : 0;
                const double ax = major * std::cos(th), ay = major * std::sin(th),
                             bx = -minor * std::sin(th), by = minor * std::cos(th);
                double x, y, truth;
                if (ramp) {
                    const double m = 40;  // > 2 x the footprint: clear of the clamped edge
                    x = m + r.next() * (n - 2 * m);
                    y = m + r.next() * (H - 2 * m);
                    truth = (x + 2 * y) / (n + 2.0 * H);
                } else {
                    x = r.next() * n;
                    y = r.next() * H;
                    truth = 0.3f;
                }
                c.q.push_back({x / n, y / H, {ax / n, ay / H, bx / n, by / H}, truth});
            }
            std::map<std::string, std::string> refused;
            if (big) refused["ripmap"] = "skipped: a 16384^2 rip-map needs 4 GiB";
            run.run("size", {c}, t, method_variants(w, so, false), refused);
        }
        return {};
    }

    // One NaN texel in the middle of a 64^2 broadband texture.
    Status sweep_nan_texel() {
        const BroadbandTexture small(64, 3);
        Image img = small.image(exec);
        img.at(32, 32, 0) = float(kNaN);
        SamplerTexture t = SamplerTexture::from_image(std::move(img));
        if (Status st = prepare_all(t, WrapMode::Repeat, exec, true, false); !st) return st;
        std::map<std::string, std::string> refused;
        {
            auto sat = SummedAreaTable::build(t.mip(0), exec);
            refused["sat"] = sat.ok() ? "unexpected: SAT accepted NaN"
                                      : "refuses: " + sat.error().message;
        }
        Case c{"1 NaN of 64^2", {}};
        for (int i = 0; i < Q; ++i) {
            Rng r(99, 95, 0, uint64_t(i));
            const double x = r.next() * 64, y = r.next() * 64;
            const double s = std::exp2(-2 + 8 * r.next());  // 1/4 .. 64 texels
            const double ratio = std::exp2(4 * r.next());
            Probe p = random_probe(r, 64, s * ratio, s);
            c.q.push_back({x / 64,
                           y / 64,
                           {p.ax / 64, p.ay / 64, p.bx / 64, p.by / 64},
                           small.box_average(x, y, p.ax, p.ay, p.bx, p.by)});
        }
        run.run("nan-texel", {c}, t, method_variants(WrapMode::Repeat, so, false), refused);
        return {};
    }

    // HDR spike: one texel of 1000 in a 32^2 zero texture, sampled densely around it.
    Status sweep_hdr_spike() {
        Image img(32, 32, 1);
        img.at(16, 16, 0) = 1000;
        SamplerTexture t = SamplerTexture::from_image(std::move(img));
        if (Status st = prepare_all(t, WrapMode::Clamp, exec); !st) return st;
        std::vector<Case> cs;
        for (double fpt : {0.125, 1.5}) {
            Case c{fpt < 1 ? "magnified 8x" : "1.5-texel footprint", {}};
            for (double y = 14.0; y <= 19.0; y += 0.125)
                for (double x = 14.0; x <= 19.0; x += 0.125)
                    c.q.push_back({x / 32, y / 32, {fpt / 32, 0, 0, fpt / 32}, kNaN});
            cs.push_back(std::move(c));
        }
        run.run("hdr-spike", cs, t, method_variants(WrapMode::Clamp, so, true));
        return {};
    }

    // SAT precision: 1 x 1 and 3 x 2 boxes in the far corner of random 8-bit data, the
    // sat method against exact double sums and against float32 prefix sums.
    Status sweep_sat_precision() {
        for (int n : stability_sat_sizes(so.quick)) {
            if (run.cancelled) break;
            Image img(n, n, 1);
            ImageView iv = img.view();
            exec.parallel_for(0, size_t(n), 64, [&](size_t y0, size_t y1) {
                for (size_t y = y0; y < y1; ++y)
                    for (int x = 0; x < n; ++x) iv.at(x, int(y), 0) = byte_value(x, int(y));
            });
            auto sat = SummedAreaTable::build(img.cview(), exec);
            if (!sat) return sat.status();
            const SamplerTexture t = SamplerTexture::from_sat(std::move(sat.value()));
            img = Image();  // the SAT texture keeps its own (dequantised) level 0
            auto sm =
                Sampler::create(t, options_for(SampleMethod::Sat, WrapMode::Clamp, 16, 0));
            if (!sm) return sm.status();
            const int corner = 64;
            const auto fl = float_prefix_rows(n, n, n - corner, byte_value);
            StabilityRow rs, rf;
            rs.regime = rf.regime = "sat-precision";
            rs.param = rf.param = fmt("%g^2", n);
            rs.method = "sat";
            rf.method = "float32 prefix sums";
            double ss = 0, sf = 0, ms = 0, mf = 0, tx = 0;
            int cnt = 0;
            const auto t0 = std::chrono::steady_clock::now();
            double spent = 0;
            for (int y0 = n - corner; y0 + 2 <= n; y0 += 7)
                for (int x0 = n - corner; x0 + 3 <= n; x0 += 5)
                    for (int shape = 0; shape < 2; ++shape) {
                        const int w = shape ? 3 : 1, h = shape ? 2 : 1;
                        double exact = 0;
                        for (int y = y0; y < y0 + h; ++y)
                            for (int x = x0; x < x0 + w; ++x) exact += byte_value(x, y);
                        exact /= w * h;
                        float out[1];
                        const auto a = std::chrono::steady_clock::now();
                        tx += sm->sample((x0 + 0.5 * w) / n, (y0 + 0.5 * h) / n,
                                         {double(w) / n, 0, 0, double(h) / n}, out);
                        spent += std::chrono::duration<double>(
                                     std::chrono::steady_clock::now() - a)
                                     .count();
                        const auto& r0 = fl[size_t(y0 - (n - corner))];
                        const auto& r1 = fl[size_t(y0 + h - (n - corner))];
                        const float fsum = r1[size_t(x0 + w)] - r1[size_t(x0)] -
                                           r0[size_t(x0 + w)] + r0[size_t(x0)];
                        const double ef = double(fsum) / (w * h) - exact,
                                     es = out[0] - exact;
                        ss += es * es, sf += ef * ef;
                        ms = std::max(ms, std::fabs(es));
                        mf = std::max(mf, std::fabs(ef));
                        if (!std::isfinite(out[0])) ++rs.nonfinite;
                        ++cnt;
                    }
            (void)t0;
            rs.samples = rf.samples = uint64_t(cnt);
            rs.rms_error = std::sqrt(ss / cnt);
            rf.rms_error = std::sqrt(sf / cnt);
            rs.max_error = ms;
            rf.max_error = mf;
            rs.min_value = rf.min_value = 0;
            rs.max_value = rf.max_value = 1;
            rs.texels_per_sample = tx / cnt;
            rf.texels_per_sample = 4;
            rs.ns_per_sample = spent * 1e9 / cnt;
            rs.breaks = ms <= 1e-6 ? fmt("ok: max error %.2g", ms)
                                   : fmt("loses precision: max error %.3g", ms);
            rf.breaks = mf <= 1e-6 ? fmt("ok: max error %.2g", mf)
                                   : fmt("cancellation: max error %.3g", mf);
            rep.rows.push_back(rs);
            rep.rows.push_back(rf);
            ++run.done;
            if (so.progress && !so.progress(float(run.done) / float(run.total_cases)))
                run.cancelled = true;
        }
        return {};
    }

private:
    const StabilityOptions& so;
    const Executor& exec;
    StabilityReport& rep;
    const int Q;  // queries per case
    const int N;  // broadband texture size
    const BroadbandTexture bb;
    SamplerTexture tex;
    std::vector<Variant> vars;
    Runner run;
};

}  // namespace

Result<StabilityReport> run_stability(const StabilityOptions& so, const Executor& exec) {
    StabilityReport rep;
    rep.quick = so.quick;
    const int total = 7 + 9 + 5 + 6 + int(stability_sizes(so.quick).size()) * 1 + 1 + 2 +
                      int(stability_sat_sizes(so.quick).size());
    StabilitySweep sweep(so, exec, rep, total);
    if (Status st = sweep.prepare(); !st) return st;
    rep.notes =
        "Truths: angle, anisotropy, magnification, derivatives and nan-texel use a " +
        std::to_string(sweep.broadband_size()) +
        "^2 broadband texture (texkit::BroadbandTexture, repeat wrap) " +
        "whose box average over the footprint parallelogram is exact; size uses a linear "
        "ramp (box averages = the value at the centre) from 256^2, a constant below; "
        "sat-precision uses random 8-bit data and exact double box sums.";
    sweep.sweep_angle();
    sweep.sweep_anisotropy();
    sweep.sweep_magnification();
    sweep.sweep_derivatives();
    for (auto step :
         {&StabilitySweep::sweep_sizes, &StabilitySweep::sweep_nan_texel,
          &StabilitySweep::sweep_hdr_spike, &StabilitySweep::sweep_sat_precision})
        if (Status st = (sweep.*step)(); !st) return st;
    if (sweep.cancelled()) return Error{ErrorCode::Cancelled, "stability sweep cancelled"};
    return rep;
}

std::string stability_markdown(const StabilityReport& rep, const std::string& command) {
    std::string s;
    s += "<!-- Generated by `" + command + "`; do not edit by hand. -->\n\n";
    s += rep.notes + "\n\n";
    // Summary: per method and regime, the first case that is not ok and how it breaks.
    std::vector<std::string> regimes, methods;
    auto add_unique = [](std::vector<std::string>& v, const std::string& x) {
        if (std::find(v.begin(), v.end(), x) == v.end()) v.push_back(x);
    };
    for (const auto& r : rep.rows) {
        add_unique(regimes, r.regime);
        add_unique(methods, r.method);
    }
    s += "### Where each method breaks (first failing case per regime)\n\n| method |";
    for (const auto& g : regimes) s += " " + g + " |";
    s += "\n|---|";
    for (size_t i = 0; i < regimes.size(); ++i) s += "---|";
    s += "\n";
    for (const auto& m : methods) {
        std::string line = "| " + m + " |";
        bool any = false;
        for (const auto& g : regimes) {
            std::string cell;
            bool seen = false;
            for (const auto& r : rep.rows) {
                if (r.method != m || r.regime != g) continue;
                seen = true;
                if (r.breaks.rfind("ok", 0) == 0) continue;
                cell = r.param + ": " + r.breaks;
                break;
            }
            if (seen) any = true;
            line += ' ';
            line += seen ? (cell.empty() ? std::string("ok") : cell) : std::string("-");
            line += " |";
        }
        if (any) s += line + "\n";
    }
    for (const auto& g : regimes) {
        s += "\n### " + g + "\n\n";
        s += "| case | method | finite | RMS error | max error | range | texels | ns | how "
             "it "
             "breaks |\n|---|---|---|---|---|---|---|---|---|\n";
        for (const auto& r : rep.rows) {
            if (r.regime != g) continue;
            char buf[512];
            const std::string finite = r.samples == 0 ? "-"
                                       : r.finite()   ? "yes"
                                                      : fmt("no (%g)", double(r.nonfinite));
            const std::string rms = r.rms_error < 0 ? "-" : fmt("%.3g", r.rms_error);
            const std::string mx = r.max_error < 0 ? "-" : fmt("%.3g", r.max_error);
            std::snprintf(buf, sizeof buf,
                          "| %s | %s | %s | %s | %s | [%.3g, %.4g] | %.1f | %.0f | %s |\n",
                          r.param.c_str(), r.method.c_str(), finite.c_str(), rms.c_str(),
                          mx.c_str(), r.min_value, r.max_value, r.texels_per_sample,
                          r.ns_per_sample, r.breaks.c_str());
            s += buf;
        }
    }
    return s;
}

}  // namespace texkit
