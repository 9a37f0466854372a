// Sampling cost per method (ns/sample) on a 2048^2 RGBA float texture over the
// footprints of a grazing-angle plane (the scene of texbench's `plane`), on 1 and 2
// threads; rip-map and SAT generation against a plain copy of the same bytes.
//
//   bench_sampler                         default run (SAT generation at 4096^2 RGBA)
//   TEXKIT_BENCH_16K=1 bench_sampler      adds SAT generation at 16384^2 RGBA (~12 GiB)
// ns_per_sample is printed with an "s" suffix by Google Benchmark (an inverted rate);
// its value is nanoseconds per sample.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <random>

#include "texkit/core/exec.h"
#include "texkit/mip/ripmap.h"
#include "texkit/mip/sat.h"
#include "texkit/sample/method_select.h"
#include "texkit/sample/sampler.h"

using namespace texkit;

namespace {

struct Query {
    double u, v;
    Footprint fp;
};

// A 2048^2 RGBA texture: smooth waves plus per-texel noise (so caches see real data).
Image make_texture(int n) {
    Image img(n, n, 4);
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> d(0.f, 0.2f);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            float* p = img.view().pixel(x, y);
            p[0] = 0.5f + 0.3f * std::sin(x * 0.05f) + d(rng);
            p[1] = 0.5f + 0.3f * std::cos(y * 0.031f) + d(rng);
            p[2] = float((x / 64 + y / 64) % 2) * 0.8f + d(rng);
            p[3] = 1.f;
        }
    return img;
}

// Camera 1 unit above the plane y = 0, looking down by 12 degrees (horizon in the
// frame), 60 degree field of view, 512 x 512 pixels; the texture repeats every 4 units.
// Footprints from exact ray differentials (the plane intersection of the neighbouring
// pixels' rays). Pixels that miss the plane are skipped. Anisotropy runs from ~1 at the
// bottom of the frame to > 1000 near the horizon.
std::vector<Query> grazing_plane_queries() {
    const int R = 512;
    const double fov = 60 * M_PI / 180, pitch = 12 * M_PI / 180;
    const double f = 0.5 * R / std::tan(fov / 2);
    const double cp = std::cos(pitch), sp = std::sin(pitch);
    auto hit = [&](double px, double py, double& u, double& v) {
        // Camera ray (x right, y up, z forward), pitched down.
        const double dx = px - R / 2.0, dy = -(py - R / 2.0), dz = f;
        const double wy = dy * cp - dz * sp, wz = dy * sp + dz * cp;
        if (wy >= -1e-9) return false;
        const double t = 1.0 / -wy;
        u = dx * t / 4;
        v = wz * t / 4;
        return true;
    };
    std::vector<Query> q;
    for (int py = 0; py < R; ++py)
        for (int px = 0; px < R; ++px) {
            double u, v, ux, vx, uy, vy;
            if (!hit(px + 0.5, py + 0.5, u, v) || !hit(px + 1.5, py + 0.5, ux, vx) ||
                !hit(px + 0.5, py + 1.5, uy, vy))
                continue;
            q.push_back({u, v, {ux - u, vx - v, uy - u, vy - v}});
        }
    return q;
}

struct Scene {
    SamplerTexture tex;
    std::vector<Query> queries;
};

Scene& scene() {
    static Scene* s = [] {
        auto* sc = new Scene;
        sc->tex = SamplerTexture::from_image(make_texture(2048));
        MipmapOptions mo;
        mo.wrap_s = mo.wrap_t = WrapMode::Repeat;
        Executor exec(0);
        for (SampleMethod m : all_sample_methods())
            if (!sc->tex.prepare(m, mo, exec).ok()) std::abort();
        sc->queries = grazing_plane_queries();
        return sc;
    }();
    return *s;
}

void BM_Sample(benchmark::State& state, SampleMethod method) {
    Scene& sc = scene();
    SampleOptions o;
    o.method = method;
    o.wrap_s = o.wrap_t = WrapMode::Repeat;
    o.max_aniso = 16;
    o.supersample = 8;
    auto s = Sampler::create(sc.tex, o);
    if (!s.ok()) {
        state.SkipWithError(s.error().message.c_str());
        return;
    }
    const Sampler& sm = s.value();
    Executor exec(int(state.range(0)));
    const size_t n = sc.queries.size();
    uint64_t reads = 0;
    for (auto _ : state) {
        reads = exec.parallel_reduce(
            0, n, 4096, uint64_t(0),
            [&](size_t b, size_t e) {
                float out[4];
                uint64_t r = 0;
                float acc = 0;
                for (size_t i = b; i < e; ++i) {
                    const Query& q = sc.queries[i];
                    r += sm.sample(q.u, q.v, q.fp, out);
                    acc += out[0];
                }
                benchmark::DoNotOptimize(acc);
                return r;
            },
            [](uint64_t a, uint64_t c) { return a + c; });
    }
    state.counters["ns_per_sample"] =
        benchmark::Counter(double(n) * 1e-9 * double(state.iterations()),
                           benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
    state.counters["texels_per_sample"] = double(reads) / double(n);
    state.counters["samples"] = double(n);
}

void register_samplers() {
    for (SampleMethod m : all_sample_methods()) {
        const std::string name = "BM_Sample/" + std::string(to_string(m));
        auto* b = benchmark::RegisterBenchmark(name.c_str(), BM_Sample, m);
        b->Arg(1)->Arg(2)->ArgName("threads")->UseRealTime()->Unit(benchmark::kMillisecond);
        if (m == SampleMethod::Supersample) b->Iterations(1);
    }
}

// Auto's selection cost alone: MethodSelector::choose (the table lookup) or ::search
// (the model's rules evaluated per call, what the table replaces) over the grazing
// plane's footprints as (major, minor) in level-0 texels of the 2048^2 texture, one
// thread. This is what Auto adds on top of the method it picks (the sampler computes
// the two axis lengths for trilinear anyway). Reported as ns_per_lookup.
void BM_AutoSelect(benchmark::State& state, bool table) {
    Scene& sc = scene();
    std::vector<std::pair<double, double>> axes;
    for (const Query& q : sc.queries) {
        const double W = 2048;
        double la = std::hypot(q.fp.dudx * W, q.fp.dvdx * W);
        double lb = std::hypot(q.fp.dudy * W, q.fp.dvdy * W);
        if (la < lb) std::swap(la, lb);
        axes.push_back({la, lb});
    }
    const MethodSelector sel(float(state.range(0)) / 1000.f, 16);
    for (auto _ : state) {
        int acc = 0;
        for (const auto& [major, minor] : axes) {
            const MethodChoice c =
                table ? sel.choose(major, minor) : sel.search(major, minor);
            acc += c.probes + int(c.method);
        }
        benchmark::DoNotOptimize(acc);
    }
    state.counters["ns_per_lookup"] =
        benchmark::Counter(double(axes.size()) * 1e-9 * double(state.iterations()),
                           benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// Sampler::create per method (issue 17: it used to build Auto's selector table, ~1 ms,
// for every method; now only Auto reads it, from MethodSelector::shared's cache, so a
// repeated tolerance costs a lookup). The first Auto create of a tolerance builds the
// table: BM_AutoSelectorBuild times that alone.
void BM_SamplerCreate(benchmark::State& state, SampleMethod method) {
    static const SamplerTexture tex = [] {
        SamplerTexture t = SamplerTexture::from_image(make_texture(64));
        if (!t.prepare(SampleMethod::Trilinear, {}, Executor(1)).ok()) std::abort();
        return t;
    }();
    SampleOptions o;
    o.method = method;
    for (auto _ : state) {
        auto s = Sampler::create(tex, o);
        benchmark::DoNotOptimize(s);
    }
}
BENCHMARK_CAPTURE(BM_SamplerCreate, trilinear, SampleMethod::Trilinear)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_SamplerCreate, ewa, SampleMethod::Ewa)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_SamplerCreate, auto, SampleMethod::Auto)
    -> Unit(benchmark::kMicrosecond);

void BM_AutoSelectorBuild(benchmark::State& state) {
    for (auto _ : state) {
        const MethodSelector sel(0.01f, 16);
        benchmark::DoNotOptimize(sel);
    }
}
BENCHMARK(BM_AutoSelectorBuild)->Unit(benchmark::kMicrosecond);

// SAT generation and a plain copy of the same bytes (RGBA float, n x n).
Image& big_image(int n) {
    static std::unique_ptr<Image> img;
    static int size = 0;
    if (size != n) {
        img.reset();
        img = std::make_unique<Image>(n, n, 4);
        Executor exec(0);
        exec.parallel_for(0, size_t(n), 64, [&](size_t y0, size_t y1) {
            for (size_t y = y0; y < y1; ++y) {
                uint32_t h = uint32_t(y) * 2654435761u + 7u;
                float* r = img->view().row(int(y));
                for (size_t k = 0; k < size_t(n) * 4; ++k) {
                    h ^= h << 13, h ^= h >> 17, h ^= h << 5;
                    r[k] = float(h & 0xffffu) / 65535.f;
                }
            }
        });
        size = n;
    }
    return *img;
}

void BM_SatBuild(benchmark::State& state) {
    const int n = int(state.range(0));
    Image& img = big_image(n);
    Executor exec(int(state.range(1)));
    for (auto _ : state) {
        auto sat = SummedAreaTable::build(img.cview(), exec);
        benchmark::DoNotOptimize(sat.ok());
    }
    state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(img.size() * 4));
}

// A copy into fresh memory (as Image::copy_of does, and as the SAT's new table is):
// both pay the kernel's page faults. range(2) = 1 reuses a pre-faulted buffer instead.
void BM_PlainCopy(benchmark::State& state) {
    const int n = int(state.range(0));
    Image& img = big_image(n);
    Executor exec(int(state.range(1)));
    const bool reuse = state.range(2) != 0;
    std::unique_ptr<float[]> keep;
    if (reuse) {
        keep.reset(new float[img.size()]);
        std::memset(keep.get(), 0, img.size() * 4);
    }
    for (auto _ : state) {
        std::unique_ptr<float[]> fresh;
        float* dst = keep.get();
        if (!reuse) {
            fresh.reset(new float[img.size()]);
            dst = fresh.get();
        }
        const size_t row = size_t(n) * 4;
        exec.parallel_for(0, size_t(n), 16, [&](size_t y0, size_t y1) {
            std::memcpy(dst + y0 * row, img.data() + y0 * row, (y1 - y0) * row * 4);
        });
        benchmark::DoNotOptimize(dst);
        benchmark::ClobberMemory();
    }
    state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(img.size() * 4));
}

void BM_RipmapBuild(benchmark::State& state) {
    Image& img = big_image(int(state.range(0)));
    Executor exec(int(state.range(1)));
    for (auto _ : state) {
        auto r = Ripmap::build(img.cview(), {}, exec);
        benchmark::DoNotOptimize(r.ok());
    }
}

void BM_MipChainBuild(benchmark::State& state) {
    Image& img = big_image(int(state.range(0)));
    Executor exec(int(state.range(1)));
    for (auto _ : state) {
        auto r = build_mip_chain(img.cview(), {}, exec);
        benchmark::DoNotOptimize(r.ok());
    }
}

// float32 prefix sums on random 8-bit data: the error of 1 x 1 boxes near the far
// corner (the failure REFERENCE.md describes), against texkit's exact table.
void BM_Float32SatError(benchmark::State& state) {
    const int n = int(state.range(0));
    double worst32 = 0, worst_tk = 0;
    for (auto _ : state) {
        std::vector<float> img(size_t(n) * n), P(size_t(n + 1) * (n + 1), 0.f);
        uint32_t h = 99;
        for (auto& v : img) {
            h ^= h << 13, h ^= h >> 17, h ^= h << 5;
            v = float(h & 255u) / 255.f;
        }
        for (int y = 0; y < n; ++y) {
            float row = 0;
            for (int x = 0; x < n; ++x) {
                row += img[size_t(y) * n + x];
                P[size_t(y + 1) * (n + 1) + x + 1] = P[size_t(y) * (n + 1) + x + 1] + row;
            }
        }
        auto sat = SummedAreaTable::build(ConstImageView(img.data(), n, n, 1), Executor(1));
        for (int k = 1; k <= 64; ++k) {
            const int x = n - k, y = n - (k * 7) % 61 - 1;
            const float p32 = P[size_t(y + 1) * (n + 1) + x + 1] -
                              P[size_t(y) * (n + 1) + x + 1] -
                              P[size_t(y + 1) * (n + 1) + x] + P[size_t(y) * (n + 1) + x];
            const double truth = img[size_t(y) * n + x];
            worst32 = std::max(worst32, std::fabs(double(p32) - truth));
            double v;
            if (sat->box_average(x, y, x + 1, y + 1, &v).ok())
                worst_tk = std::max(worst_tk, std::fabs(v - truth));
        }
    }
    state.counters["float32_max_err"] = worst32;
    state.counters["texkit_max_err"] = worst_tk;
}

}  // namespace

int main(int argc, char** argv) {
    register_samplers();
    benchmark::RegisterBenchmark("BM_Float32SatError", BM_Float32SatError)
        ->Arg(4096)
        ->Iterations(1)
        ->Unit(benchmark::kMillisecond);
    std::vector<int> sizes = {4096};
    if (const char* e = std::getenv("TEXKIT_BENCH_16K"); e && *e == '1')
        sizes.push_back(16384);
    for (int n : sizes)
        for (int t : {1, 2}) {
            benchmark::RegisterBenchmark("BM_PlainCopy", BM_PlainCopy)
                ->Args({n, t, 0})
                ->Args({n, t, 1})
                ->ArgNames({"size", "threads", "prefaulted"})
                ->UseRealTime()
                ->Unit(benchmark::kMillisecond);
            benchmark::RegisterBenchmark("BM_SatBuild", BM_SatBuild)
                ->Args({n, t})
                ->ArgNames({"size", "threads"})
                ->UseRealTime()
                ->Unit(benchmark::kMillisecond);
        }
    for (bool table : {true, false})
        benchmark::RegisterBenchmark(table ? "BM_AutoSelect/table" : "BM_AutoSelect/search",
                                     BM_AutoSelect, table)
            ->Arg(5)
            ->Arg(10)
            ->Arg(20)
            ->ArgName("tolerance_x1000")
            ->Unit(benchmark::kMillisecond);
    for (int t : {1, 2}) {
        benchmark::RegisterBenchmark("BM_MipChainBuild", BM_MipChainBuild)
            ->Args({2048, t})
            ->ArgNames({"size", "threads"})
            ->UseRealTime()
            ->Unit(benchmark::kMillisecond);
        benchmark::RegisterBenchmark("BM_RipmapBuild", BM_RipmapBuild)
            ->Args({2048, t})
            ->ArgNames({"size", "threads"})
            ->UseRealTime()
            ->Unit(benchmark::kMillisecond);
    }
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
