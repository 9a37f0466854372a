// Height -> normal map throughput at 8192^2 against plain copies of the same bytes, and
// the AO bake's cost per megapixel.
//
//   BM_CopyHeight        memcpy of the height (8192^2 float = 256 MiB): the bytes read
//   BM_CopyNormalBytes   memcpy of 768 MiB: the bytes a 3-channel float output writes
//   BM_HeightToNormals   height_to_normals per kernel (reads 256 MiB, writes 768 MiB)
//   BM_Encode8           encode_normals in place, quantised to 8 bits (768 MiB r+w)
//   BM_AmbientOcclusion  1024^2, 16 directions, radius 16 (32 steps)
// The height holds 16-bit values (k / 65535), as read_image gives a 16-bit file.
// Counters: MB/s of input texels, peak_rss_MiB (getrusage; run one benchmark per process
// with --benchmark_filter for a per-benchmark peak). Each benchmark takes `threads` as
// its second argument (1 or 2).
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cstring>
#include <memory>

#include "texkit/normal/ambient_occlusion.h"
#include "texkit/normal/normalmap.h"

namespace {

using namespace texkit;

constexpr int kSize = 8192;

double peak_rss_mib() {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return double(ru.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

uint32_t mix(uint32_t x) {
    x ^= x >> 16;
    x *= 0x7feb352dU;
    x ^= x >> 15;
    x *= 0x846ca68bU;
    x ^= x >> 16;
    return x;
}

// A smooth-ish 16-bit height: a coarse hash lattice, quantised to k / 65535.
const Image& height_8k() {
    static Image h = [] {
        Image img(kSize, kSize, 1);
        Executor exec(0);
        exec.parallel_for(0, kSize, 64, [&](size_t y0, size_t y1) {
            for (size_t y = y0; y < y1; ++y)
                for (int x = 0; x < kSize; ++x) {
                    const uint32_t v =
                        (mix(uint32_t(x >> 3) * 7919u + uint32_t(y >> 3) * 104729u) &
                         0xffffu);
                    img.view().at(x, int(y), 0) = float(v) / 65535.f;
                }
        });
        return img;
    }();
    return h;
}

void BM_CopyHeight(benchmark::State& state) {
    const Image& h = height_8k();
    const size_t bytes = h.size() * sizeof(float);
    std::unique_ptr<float[]> dst(new float[h.size()]);
    std::memset(dst.get(), 0, bytes);
    for (auto _ : state) {
        std::memcpy(dst.get(), h.data(), bytes);
        benchmark::DoNotOptimize(dst.get());
        benchmark::ClobberMemory();
    }
    state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(bytes));
    state.counters["peak_rss_MiB"] = peak_rss_mib();
}
BENCHMARK(BM_CopyHeight)->Unit(benchmark::kMillisecond)->Iterations(5)->UseRealTime();

void BM_CopyNormalBytes(benchmark::State& state) {
    const size_t n = size_t(kSize) * kSize * 3;
    std::unique_ptr<float[]> src(new float[n]), dst(new float[n]);
    std::memset(src.get(), 1, n * sizeof(float));
    std::memset(dst.get(), 0, n * sizeof(float));
    for (auto _ : state) {
        std::memcpy(dst.get(), src.get(), n * sizeof(float));
        benchmark::DoNotOptimize(dst.get());
        benchmark::ClobberMemory();
    }
    state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(n * sizeof(float)));
    state.counters["peak_rss_MiB"] = peak_rss_mib();
}
BENCHMARK(BM_CopyNormalBytes)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

void BM_HeightToNormals(benchmark::State& state) {
    const Image& h = height_8k();
    Image out(kSize, kSize, 3);
    Executor exec(int(state.range(1)));
    NormalMapOptions o;
    o.kernel = all_normal_kernels()[size_t(state.range(0))];
    o.wrap = WrapMode::Repeat;
    o.height_scale = 64.0;
    for (auto _ : state) {
        Status s = height_to_normals(h.cview(), out.view(), o, exec);
        if (!s) state.SkipWithError(s.message().c_str());
        benchmark::ClobberMemory();
    }
    state.SetLabel(std::string(to_string(o.kernel)));
    state.SetBytesProcessed(int64_t(state.iterations()) *
                            int64_t(h.size() * sizeof(float)));
    state.counters["Mtexel/s"] = benchmark::Counter(
        double(h.size()) * double(state.iterations()) / 1e6, benchmark::Counter::kIsRate);
    state.counters["peak_rss_MiB"] = peak_rss_mib();
}
BENCHMARK(BM_HeightToNormals)
    ->ArgsProduct({{0, 1, 2, 3, 4}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();

void BM_Encode8(benchmark::State& state) {
    const Image& h = height_8k();
    Executor exec(int(state.range(0)));
    NormalMapOptions o;
    o.height_scale = 64.0;
    auto n = height_to_normals(h.cview(), o, exec);
    NormalEncodeOptions eo;
    eo.quantize_bits = 8;
    eo.dither = state.range(1) != 0;
    Image out(kSize, kSize, 3);
    for (auto _ : state) {
        Status s = encode_normals(n->cview(), out.view(), eo, exec);
        if (!s) state.SkipWithError(s.message().c_str());
        benchmark::ClobberMemory();
    }
    state.SetLabel(eo.dither ? "dither" : "round");
    state.counters["Mtexel/s"] = benchmark::Counter(
        double(h.size()) * double(state.iterations()) / 1e6, benchmark::Counter::kIsRate);
    state.counters["peak_rss_MiB"] = peak_rss_mib();
}
BENCHMARK(BM_Encode8)
    ->ArgsProduct({{1, 2}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();

void BM_AmbientOcclusion(benchmark::State& state) {
    const int n = 1024;
    Image h(n, n, 1);
    const Image& big = height_8k();
    for (int y = 0; y < n; ++y)
        std::memcpy(h.view().row(y), big.cview().row(y), n * sizeof(float));
    Executor exec(int(state.range(0)));
    AmbientOcclusionOptions o;
    o.directions = 16;
    o.radius = 16.f;
    o.height_scale = 16.0;
    o.wrap = WrapMode::Repeat;
    for (auto _ : state) {
        auto ao = ambient_occlusion(h.cview(), o, exec);
        if (!ao) state.SkipWithError(ao.error().message.c_str());
        benchmark::DoNotOptimize(ao->data());
    }
    state.counters["Mtexel/s"] = benchmark::Counter(
        double(n) * n * double(state.iterations()) / 1e6, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_AmbientOcclusion)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
