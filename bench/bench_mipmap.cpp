// In-memory mip-chain cost against a plain copy of the same bytes (the yardstick:
// box chain within 2x of the copy, lanczos3/kaiser within 6x). The chain includes
// allocating its levels (fresh pages); the copy's destination is pre-faulted. Default size
// 4096^2 RGBA float (256 MiB); set TEXKIT_BENCH_SIZE=8192 for the 1 GiB case.
// BM_MipChainKernel/<filter>/<threads>/<level> caps the row kernels' instruction set
// (0 scalar, 1 SSE2, 2 AVX2; core/filter_rows.h): same results, the SIMD gain.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <cstring>

#include "core/filter_rows.h"
#include "texkit/mip/mipmap.h"

namespace {

int bench_size() {
    const char* s = std::getenv("TEXKIT_BENCH_SIZE");
    return s ? std::atoi(s) : 4096;
}

texkit::Image& source() {
    static texkit::Image img = [] {
        const int n = bench_size();
        texkit::Image im(n, n, 4);
        for (size_t i = 0; i < im.size(); ++i)
            im.data()[i] = float((i * 2654435761u) & 1023) / 1023.f;
        return im;
    }();
    return img;
}

void BM_PlainCopy(benchmark::State& state) {
    texkit::Image& src = source();
    texkit::Image dst(src.width(), src.height(), 4);
    const texkit::Executor exec(int(state.range(0)));
    const size_t row = size_t(src.width()) * 4;
    for (auto _ : state) {
        exec.parallel_for(0, size_t(src.height()), 16, [&](size_t y0, size_t y1) {
            std::memcpy(dst.data() + y0 * row, src.data() + y0 * row, (y1 - y0) * row * 4);
        });
        benchmark::DoNotOptimize(dst.data());
    }
    state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(src.size() * 4));
}

void BM_MipChain(benchmark::State& state, texkit::FilterKind filter) {
    texkit::Image& src = source();
    const texkit::Executor exec(int(state.range(0)));
    texkit::MipmapOptions o;
    o.filter = filter;
    for (auto _ : state) {
        auto chain = texkit::build_mip_chain(src.cview(), o, exec);
        benchmark::DoNotOptimize(chain.ok());
    }
    state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(src.size() * 4));
}

void BM_MipChainKernel(benchmark::State& state, texkit::FilterKind filter) {
    texkit::detail::set_row_kernel_level(int(state.range(1)));
    BM_MipChain(state, filter);
    state.SetLabel(texkit::detail::row_kernel_name());
    texkit::detail::set_row_kernel_level(-1);
}

}  // namespace

BENCHMARK(BM_PlainCopy)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_MipChain, box, texkit::FilterKind::Box)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_MipChain, lanczos3, texkit::FilterKind::Lanczos3)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_MipChain, kaiser, texkit::FilterKind::Kaiser)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_MAIN();
BENCHMARK_CAPTURE(BM_MipChainKernel, lanczos3, texkit::FilterKind::Lanczos3)
    ->Args({2, 0})
    ->Args({2, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
