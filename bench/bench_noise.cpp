// Perlin noise throughput (texkit/noise/noise.h): 2D Perlin and 6-octave fBm on a 2048^2
// grid, 3D on a 256^3 grid, 1 and 2 threads, the AVX2 and the baseline kernel, plus the
// scalar per-point reference. Counter "samples/s" counts output texels (one fBm texel
// is one sample whatever its octave count). Raw values into preallocated float slices,
// so no allocation or file I/O is timed. bench/compare_noise.sh times libnoise and
// python3-noise on the same grids.
#include <benchmark/benchmark.h>

#include <vector>

#include "noise/noise_pvt.h"
#include "texkit/noise/noise.h"

namespace {

using namespace texkit;

struct Grid {
    std::vector<Image> slices;
    std::vector<ImageView> views;
    std::vector<double> z;
    Grid(int w, int h, int d) {
        for (int k = 0; k < d; ++k) {
            slices.emplace_back(w, h, 1);
            z.push_back(k + 0.5);
        }
        for (auto& s : slices) views.push_back(s.view());
    }
};

// args: {width, depth, octaves (1 = perlin), threads, kernel (0 auto, 1 baseline),
//        frequency}
void BM_NoiseGrid(benchmark::State& state) {
    const int w = int(state.range(0)), d = int(state.range(1));
    NoiseOptions o;
    o.type = state.range(2) == 1 ? NoiseType::Perlin : NoiseType::Fbm;
    o.octaves = int(state.range(2));
    o.width = o.height = w;
    o.depth = d;
    o.frequency = double(state.range(5));
    o.kernel = int(state.range(4));
    o.origin = {0, 0, 0};  // positions as in bench/compare_noise.sh
    auto plan = plan_noise(o);
    if (!plan.ok()) {
        state.SkipWithError(plan.error().message.c_str());
        return;
    }
    Grid grid(w, w, d);
    Executor exec(int(state.range(3)));
    for (auto _ : state) {
        Status s = detail::render_noise_rows(plan.value(), grid.views, grid.z, exec);
        benchmark::DoNotOptimize(grid.slices[0].data()[0]);
        if (!s.ok()) state.SkipWithError(s.message().c_str());
    }
    const double samples = double(w) * w * d;
    state.counters["samples/s"] =
        benchmark::Counter(samples, benchmark::Counter::kIsIterationInvariantRate);
    state.SetLabel(std::string(d > 1 ? "3D " : "2D ") +
                   (o.octaves == 1 ? "perlin" : "fbm6") + " " + plan.value().kernel_name +
                   " threads=" + std::to_string(state.range(3)) +
                   " freq=" + std::to_string(state.range(5)));
}

// Perlin's order of operations, one point at a time (what --at and evaluate_noise use).
void BM_PerlinPointReference(benchmark::State& state) {
    const NoisePermutation perm = NoisePermutation::from_seed(0);
    const int n = 1 << 16;
    for (auto _ : state) {
        double acc = 0;
        for (int i = 0; i < n; ++i)
            acc += perlin_noise(i * 0.0123, 0.37 + i * 1e-5, 0.71, perm);
        benchmark::DoNotOptimize(acc);
    }
    state.counters["samples/s"] =
        benchmark::Counter(double(n), benchmark::Counter::kIsIterationInvariantRate);
}

}  // namespace

// 2D 2048^2 at frequency 8 (256 texels per cell), and at the Nyquist worst case 1024
// (2 texels per cell: the per-cell hashing dominates).
BENCHMARK(BM_NoiseGrid)
    ->ArgNames({"w", "d", "oct", "thr", "kern", "freq"})
    ->Args({2048, 1, 1, 1, 0, 8})
    ->Args({2048, 1, 1, 2, 0, 8})
    ->Args({2048, 1, 1, 1, 1, 8})
    ->Args({2048, 1, 1, 1, 0, 1024})
    ->Args({2048, 1, 6, 1, 0, 8})
    ->Args({2048, 1, 6, 2, 0, 8})
    ->Args({256, 256, 1, 1, 0, 8})
    ->Args({256, 256, 1, 2, 0, 8})
    ->Args({256, 256, 1, 1, 1, 8})
    ->Args({256, 256, 1, 1, 0, 128})
    ->Args({256, 256, 6, 1, 0, 8})
    ->Args({256, 256, 6, 2, 0, 8})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_PerlinPointReference)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
