// Environment-map conversion speed and accuracy (docs/envmap.md):
//   LatLongToCube/W: a W x W/2 float RGB lat-long of an analytic environment -> six
//                    (W/4)^2 faces, with texkit's footprint filter;
//   CubeToLatLong/N: six N^2 faces -> a 4N x 2N lat-long;
//   Supersample/W/S: the brute-force reference, S x S stratified bilinear point
//                    samples per output texel (weighted by solid angle), same sizes.
// Counters: ms per output megapixel, max and RMS error against the analytic function
// at the output texel centres, and the process's peak resident memory so far.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <map>
#include <memory>

#include "texkit/core/exec.h"
#include "texkit/envmap/envmap.h"
#include "texkit/sample/lookup.h"

using namespace texkit;

namespace {

// Smooth but not trivial: low-order terms plus a band of detail ~ 20 texels wide at
// 4096 x 2048.
double env_fn(Dir3 d) {
    return 0.5 + 0.3 * d.x + 0.2 * d.y * d.y - 0.25 * d.z * d.y +
           0.1 * std::sin(12 * d.x) * std::sin(12 * d.z);
}

Executor& exec() {
    static Executor e(0);
    return e;
}

const EnvImage& latlong_source(int w) {
    static std::map<int, std::unique_ptr<EnvImage>> cache;
    auto& slot = cache[w];
    if (!slot) {
        slot = std::make_unique<EnvImage>();
        slot->projection = EnvProjection::LatLong;
        Image img(w, w / 2, 3);
        exec().parallel_for(0, size_t(w / 2), 16, [&](size_t y0, size_t y1) {
            for (int y = int(y0); y < int(y1); ++y)
                for (int x = 0; x < w; ++x) {
                    const double v =
                        env_fn(latlong_direction((x + 0.5) / w, (y + 0.5) / (w / 2)));
                    for (int c = 0; c < 3; ++c) img.at(x, y, c) = float(v * (c + 1) / 3);
                }
        });
        slot->planes.push_back(std::move(img));
    }
    return *slot;
}

const EnvImage& cube_source(int n) {
    static std::map<int, std::unique_ptr<EnvImage>> cache;
    auto& slot = cache[n];
    if (!slot) {
        slot = std::make_unique<EnvImage>();
        slot->projection = EnvProjection::Cube;
        for (int f = 0; f < 6; ++f) {
            Image img(n, n, 3);
            exec().parallel_for(0, size_t(n), 16, [&](size_t y0, size_t y1) {
                for (int y = int(y0); y < int(y1); ++y)
                    for (int x = 0; x < n; ++x) {
                        const double v =
                            env_fn(cube_direction(f, (x + 0.5) / n, (y + 0.5) / n));
                        for (int c = 0; c < 3; ++c)
                            img.at(x, y, c) = float(v * (c + 1) / 3);
                    }
            });
            slot->planes.push_back(std::move(img));
        }
    }
    return *slot;
}

void add_error(benchmark::State& state, const EnvImage& out) {
    double mx = 0, s2 = 0;
    size_t n = 0;
    for (size_t k = 0; k < out.planes.size(); ++k) {
        const Image& im = out.planes[k];
        for (int y = 0; y < im.height(); ++y)
            for (int x = 0; x < im.width(); ++x) {
                const double u = (x + 0.5) / im.width(), v = (y + 0.5) / im.height();
                const Dir3 d = out.projection == EnvProjection::Cube
                                   ? cube_direction(int(k), u, v)
                                   : latlong_direction(u, v);
                const double e = im.at(x, y, 2) - env_fn(d);
                mx = std::max(mx, std::fabs(e));
                s2 += e * e;
                ++n;
            }
    }
    state.counters["max_err"] = mx;
    state.counters["rms_err"] = std::sqrt(s2 / double(n));
}

void add_common(benchmark::State& state, size_t out_texels, double seconds, double cpu) {
    state.counters["out_MP"] = double(out_texels) / 1e6;
    // All threads' CPU time: independent of other load on the machine.
    state.counters["cpu_s_per_out_MP"] = cpu / (double(out_texels) / 1e6);
    state.counters["s_per_out_MP"] = seconds / (double(out_texels) / 1e6);
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    state.counters["peak_rss_MB"] = double(ru.ru_maxrss) / 1024.0;
}

double now() {
    return std::chrono::duration<double>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

// CPU seconds used by the whole process (all threads) so far.
double cpu_now() {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_utime.tv_sec + ru.ru_stime.tv_sec +
           1e-6 * (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

void LatLongToCube(benchmark::State& state) {
    const int w = int(state.range(0));
    const EnvImage& src = latlong_source(w);
    EnvImage out;
    const double t0 = now(), c0 = cpu_now();
    for (auto _ : state) {
        auto r = convert_env(src, EnvProjection::Cube, w / 4, {}, exec());
        if (!r) state.SkipWithError(r.error().message.c_str());
        out = std::move(r.value());
    }
    add_common(state, size_t(6) * (w / 4) * (w / 4), (now() - t0) / state.iterations(),
               (cpu_now() - c0) / state.iterations());
    add_error(state, out);
}

void CubeToLatLong(benchmark::State& state) {
    const int n = int(state.range(0));
    const EnvImage& src = cube_source(n);
    EnvImage out;
    const double t0 = now(), c0 = cpu_now();
    for (auto _ : state) {
        auto r = convert_env(src, EnvProjection::LatLong, 4 * n, {}, exec());
        if (!r) state.SkipWithError(r.error().message.c_str());
        out = std::move(r.value());
    }
    add_common(state, size_t(4 * n) * (2 * n), (now() - t0) / state.iterations(),
               (cpu_now() - c0) / state.iterations());
    add_error(state, out);
}

// Brute force: S x S stratified points per output cube texel, each a bilinear lookup
// of the lat-long (repeat in u, clamp in v), weighted by the cube's solid-angle density.
void Supersample(benchmark::State& state) {
    const int w = int(state.range(0)), S = int(state.range(1)), n = w / 4;
    const EnvImage& src = latlong_source(w);
    EnvImage out;
    const double t0 = now(), c0 = cpu_now();
    for (auto _ : state) {
        out = EnvImage{};
        out.projection = EnvProjection::Cube;
        for (int f = 0; f < 6; ++f) out.planes.emplace_back(n, n, 3);
        const ConstImageView in = src.planes[0].cview();
        exec().parallel_for(0, size_t(6) * n, 4, [&](size_t r0, size_t r1) {
            for (size_t r = r0; r < r1; ++r) {
                const int f = int(r / n), y = int(r % n);
                for (int x = 0; x < n; ++x) {
                    double acc[3] = {0, 0, 0}, wsum = 0;
                    for (int j = 0; j < S; ++j)
                        for (int i = 0; i < S; ++i) {
                            const double s = (x + (i + 0.5) / S) / n,
                                         t = (y + (j + 0.5) / S) / n;
                            const double sc = 2 * s - 1, tc = 2 * t - 1;
                            const double r2 = 1 + sc * sc + tc * tc;
                            const double wgt = 1 / (r2 * std::sqrt(r2));
                            double u, v;
                            latlong_coords(cube_direction(f, s, t), &u, &v);
                            float px[3];
                            bilinear_lookup(in, u * in.width, v * in.height,
                                            WrapMode::Repeat, WrapMode::Clamp, px);
                            for (int c = 0; c < 3; ++c) acc[c] += wgt * px[c];
                            wsum += wgt;
                        }
                    for (int c = 0; c < 3; ++c)
                        out.planes[f].at(x, y, c) = float(acc[c] / wsum);
                }
            }
        });
    }
    add_common(state, size_t(6) * n * n, (now() - t0) / state.iterations(),
               (cpu_now() - c0) / state.iterations());
    add_error(state, out);
}

}  // namespace

BENCHMARK(LatLongToCube)
    ->Arg(1024)
    ->Arg(4096)
    ->Arg(8192)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(CubeToLatLong)
    ->Arg(256)
    ->Arg(1024)
    ->Arg(2048)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(Supersample)
    ->Args({1024, 8})
    ->Args({1024, 16})
    ->Args({4096, 8})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

BENCHMARK_MAIN();
