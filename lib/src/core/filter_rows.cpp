// The row kernels of the separable resampler (core/filter_rows.h): the horizontal pass
// (one row through an AxisWeights table) and the vertical pass (a weighted sum of rows).
//
// Exactness: every output value is the same sum in the same order whatever kernel runs,
//     horizontal: acc = 0; acc = acc + w_k * p_k for k = 0, 1, ... (one rounding each),
//     vertical:   acc = w_0 * r_0; acc = acc + w_t * r_t for t = 1, 2, ...
// The SIMD kernels vectorise across channels, texels or row positions, never across
// taps, and use no FMA (this file is compiled with -ffp-contract=off, and the AVX2
// functions enable "avx2" only), so the scalar, SSE2 and AVX2 paths give bit-identical
// results, and so does any thread count (each row is computed by one call).
//
// Speed: inside AxisWeights' uniform run (the interior of a 2:1 reduction) the taps are
// contiguous and the weights shared, so the horizontal kernel reads one weight vector
// and no index table; the vertical kernel keeps a block of sums in registers over all
// taps instead of re-reading the destination once per tap. Hand-written: no Debian
// library resamples with these kernels and this exact operation order.
#include "core/filter_rows.h"

#include <algorithm>
#include <atomic>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define TEXKIT_FILTER_HAVE_AVX2 1
#endif

namespace texkit {
namespace {

std::atomic<int> g_kernel_level{-1};  // -1: not chosen yet (see row_kernel_level)

// Outputs [i0, i1) through the index table (any tap pattern), C channels (C <= 0: the
// run-time count `ch`).
template <int C>
void table_texels(const float* src, float* dst, int ch, const AxisWeights& w, int i0,
                  int i1) {
    const int nc = C > 0 ? C : ch;
    for (int i = i0; i < i1; ++i) {
        float acc[C > 0 ? C : 1] = {};
        float* out = dst + size_t(i) * size_t(nc);
        if (C <= 0) std::fill(out, out + nc, 0.f);
        float* a = C > 0 ? acc : out;
        const int f = w.first[size_t(i)], n = w.count[size_t(i)];
        for (int k = 0; k < n; ++k) {
            const float wt = w.weight[size_t(f + k)];
            const float* p = src + size_t(w.index[size_t(f + k)]) * size_t(nc);
            for (int c = 0; c < nc; ++c) a[c] += wt * p[c];
        }
        if (C > 0)
            for (int c = 0; c < nc; ++c) out[c] = acc[c];
    }
}

// The uniform run's outputs [i0, i1): taps are contiguous texels, weights shared.
template <int C>
void run_texels(const float* src, float* dst, const AxisWeights& w, int i0, int i1) {
    const float* kern = w.weight.data() + w.first[size_t(w.run_begin)];
    const int taps = w.count[size_t(w.run_begin)];
    for (int i = i0; i < i1; ++i) {
        const float* p = src + size_t(w.run_step * i + w.run_offset) * C;
        float acc[C] = {};
        for (int k = 0; k < taps; ++k)
            for (int c = 0; c < C; ++c) acc[c] += kern[k] * p[size_t(k) * C + c];
        for (int c = 0; c < C; ++c) dst[size_t(i) * C + c] = acc[c];
    }
}

#if defined(__SSE2__)
// Four channels, one texel per SSE vector (the x86-64 baseline).
void run_texels4_sse(const float* src, float* dst, const AxisWeights& w, int i0, int i1) {
    const float* kern = w.weight.data() + w.first[size_t(w.run_begin)];
    const int taps = w.count[size_t(w.run_begin)];
    const size_t stride = size_t(w.run_step) * 4;  // floats between outputs' windows
    int i = i0;
    for (; i + 2 <= i1; i += 2) {  // two independent sums hide the add latency
        const float* p = src + size_t(w.run_step * i + w.run_offset) * 4;
        __m128 a0 = _mm_setzero_ps(), a1 = _mm_setzero_ps();
        for (int k = 0; k < taps; ++k) {
            const __m128 wk = _mm_set1_ps(kern[k]);
            a0 = _mm_add_ps(a0, _mm_mul_ps(wk, _mm_loadu_ps(p + 4 * k)));
            a1 = _mm_add_ps(a1, _mm_mul_ps(wk, _mm_loadu_ps(p + stride + 4 * k)));
        }
        _mm_storeu_ps(dst + size_t(i) * 4, a0);
        _mm_storeu_ps(dst + size_t(i) * 4 + 4, a1);
    }
    if (i < i1) run_texels<4>(src, dst, w, i, i1);
}
#endif

#ifdef TEXKIT_FILTER_HAVE_AVX2
// One tap's texels for outputs i and i + 1: the texels at q and q + s.
__attribute__((target("avx2"))) inline __m256 texel_pair(const float* q, size_t s) {
    return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(q)),
                                _mm_loadu_ps(q + s), 1);
}

// Four channels, two outputs per AVX vector (lanes 0-3 output i, 4-7 output i + 1),
// four vectors (eight outputs) per step so four sums are in flight.
__attribute__((target("avx2"))) void run_texels4_avx2(const float* src, float* dst,
                                                      const AxisWeights& w, int i0,
                                                      int i1) {
    const float* kern = w.weight.data() + w.first[size_t(w.run_begin)];
    const int taps = w.count[size_t(w.run_begin)];
    const size_t s = size_t(w.run_step) * 4;  // floats between outputs' windows
    int i = i0;
    for (; i + 8 <= i1; i += 8) {
        const float* p = src + size_t(w.run_step * i + w.run_offset) * 4;
        __m256 a0 = _mm256_setzero_ps(), a1 = a0, a2 = a0, a3 = a0;
        for (int k = 0; k < taps; ++k) {
            const __m256 wk = _mm256_set1_ps(kern[k]);
            const float* q = p + 4 * k;
            a0 = _mm256_add_ps(a0, _mm256_mul_ps(wk, texel_pair(q, s)));
            a1 = _mm256_add_ps(a1, _mm256_mul_ps(wk, texel_pair(q + 2 * s, s)));
            a2 = _mm256_add_ps(a2, _mm256_mul_ps(wk, texel_pair(q + 4 * s, s)));
            a3 = _mm256_add_ps(a3, _mm256_mul_ps(wk, texel_pair(q + 6 * s, s)));
        }
        float* o = dst + size_t(i) * 4;
        _mm256_storeu_ps(o, a0);
        _mm256_storeu_ps(o + 8, a1);
        _mm256_storeu_ps(o + 16, a2);
        _mm256_storeu_ps(o + 24, a3);
    }
    if (i < i1) run_texels4_sse(src, dst, w, i, i1);
}

// The vertical sum, 32 floats per step in four AVX sums; returns the first position
// not done. row_sum_sse below is the same loop on SSE2 vectors. One plain-C++ block
// loop compiled for both instruction sets (as the noise kernel does) was measured
// instead: GCC 12 kept the 32 sums in memory, and the lanczos3 chain took 1.8x the CPU.
__attribute__((target("avx2"))) size_t row_sum_avx2(const float* const* rows,
                                                    const float* weights, int taps,
                                                    float* dst, size_t length) {
    size_t k = 0;
    for (; k + 32 <= length; k += 32) {
        __m256 w0 = _mm256_set1_ps(weights[0]);
        const float* r = rows[0] + k;
        __m256 a0 = _mm256_mul_ps(w0, _mm256_loadu_ps(r));
        __m256 a1 = _mm256_mul_ps(w0, _mm256_loadu_ps(r + 8));
        __m256 a2 = _mm256_mul_ps(w0, _mm256_loadu_ps(r + 16));
        __m256 a3 = _mm256_mul_ps(w0, _mm256_loadu_ps(r + 24));
        for (int t = 1; t < taps; ++t) {
            const __m256 wt = _mm256_set1_ps(weights[t]);
            r = rows[t] + k;
            a0 = _mm256_add_ps(a0, _mm256_mul_ps(wt, _mm256_loadu_ps(r)));
            a1 = _mm256_add_ps(a1, _mm256_mul_ps(wt, _mm256_loadu_ps(r + 8)));
            a2 = _mm256_add_ps(a2, _mm256_mul_ps(wt, _mm256_loadu_ps(r + 16)));
            a3 = _mm256_add_ps(a3, _mm256_mul_ps(wt, _mm256_loadu_ps(r + 24)));
        }
        _mm256_storeu_ps(dst + k, a0);
        _mm256_storeu_ps(dst + k + 8, a1);
        _mm256_storeu_ps(dst + k + 16, a2);
        _mm256_storeu_ps(dst + k + 24, a3);
    }
    return k;
}
#endif

#if defined(__SSE2__)
// The vertical sum from position k, 16 floats per step in four SSE sums; returns the
// first position not done.
size_t row_sum_sse(const float* const* rows, const float* weights, int taps, float* dst,
                   size_t k, size_t length) {
    for (; k + 16 <= length; k += 16) {
        __m128 w0 = _mm_set1_ps(weights[0]);
        const float* r = rows[0] + k;
        __m128 a0 = _mm_mul_ps(w0, _mm_loadu_ps(r));
        __m128 a1 = _mm_mul_ps(w0, _mm_loadu_ps(r + 4));
        __m128 a2 = _mm_mul_ps(w0, _mm_loadu_ps(r + 8));
        __m128 a3 = _mm_mul_ps(w0, _mm_loadu_ps(r + 12));
        for (int t = 1; t < taps; ++t) {
            const __m128 wt = _mm_set1_ps(weights[t]);
            r = rows[t] + k;
            a0 = _mm_add_ps(a0, _mm_mul_ps(wt, _mm_loadu_ps(r)));
            a1 = _mm_add_ps(a1, _mm_mul_ps(wt, _mm_loadu_ps(r + 4)));
            a2 = _mm_add_ps(a2, _mm_mul_ps(wt, _mm_loadu_ps(r + 8)));
            a3 = _mm_add_ps(a3, _mm_mul_ps(wt, _mm_loadu_ps(r + 12)));
        }
        _mm_storeu_ps(dst + k, a0);
        _mm_storeu_ps(dst + k + 4, a1);
        _mm_storeu_ps(dst + k + 8, a2);
        _mm_storeu_ps(dst + k + 12, a3);
    }
    return k;
}
#endif

// The vertical sum over [k0, length), one position at a time (the tails, and the whole
// row on the scalar level).
void row_sum_scalar(const float* const* rows, const float* weights, int taps, float* dst,
                    size_t k0, size_t length) {
    for (size_t k = k0; k < length; ++k) {
        float acc = weights[0] * rows[0][k];
        for (int t = 1; t < taps; ++t) acc = acc + weights[t] * rows[t][k];
        dst[k] = acc;
    }
}

// The uniform run of a row, on the chosen kernel level.
void run_row(const float* src, float* dst, int channels, const AxisWeights& w, int level) {
    const int i0 = w.run_begin, i1 = w.run_end;
    switch (channels) {
    case 1: return run_texels<1>(src, dst, w, i0, i1);
    case 2: return run_texels<2>(src, dst, w, i0, i1);
    case 3: return run_texels<3>(src, dst, w, i0, i1);
    case 4:
#ifdef TEXKIT_FILTER_HAVE_AVX2
        if (level >= 2) return run_texels4_avx2(src, dst, w, i0, i1);
#endif
#if defined(__SSE2__)
        if (level >= 1) return run_texels4_sse(src, dst, w, i0, i1);
#endif
        return run_texels<4>(src, dst, w, i0, i1);
    default: return table_texels<0>(src, dst, channels, w, i0, i1);
    }
}

void table_row(const float* src, float* dst, int channels, const AxisWeights& w, int i0,
               int i1) {
    switch (channels) {
    case 1: return table_texels<1>(src, dst, 1, w, i0, i1);
    case 2: return table_texels<2>(src, dst, 2, w, i0, i1);
    case 3: return table_texels<3>(src, dst, 3, w, i0, i1);
    case 4: return table_texels<4>(src, dst, 4, w, i0, i1);
    default: return table_texels<0>(src, dst, channels, w, i0, i1);
    }
}

int best_level() {
#ifdef TEXKIT_FILTER_HAVE_AVX2
    if (__builtin_cpu_supports("avx2")) return 2;
#endif
#if defined(__SSE2__)
    return 1;
#else
    return 0;
#endif
}

}  // namespace

int detail::row_kernel_level() {
    int level = g_kernel_level.load(std::memory_order_relaxed);
    if (level < 0) {
        level = best_level();
        g_kernel_level.store(level, std::memory_order_relaxed);
    }
    return level;
}

void detail::set_row_kernel_level(int level) {
    g_kernel_level.store(level < 0 ? best_level() : std::min(level, best_level()),
                         std::memory_order_relaxed);
}

const char* detail::row_kernel_name() {
    static const char* const names[] = {"scalar", "sse2", "avx2"};
    return names[row_kernel_level()];
}

void resample_row(const float* src, float* dst, int channels, const AxisWeights& w) {
    if (w.run_begin == w.run_end) return table_row(src, dst, channels, w, 0, w.n_out);
    table_row(src, dst, channels, w, 0, w.run_begin);
    run_row(src, dst, channels, w, detail::row_kernel_level());
    table_row(src, dst, channels, w, w.run_end, w.n_out);
}

void weighted_row_sum(const float* const* rows, const float* weights, int taps, float* dst,
                      size_t length) {
    if (taps == 0) {
        std::fill(dst, dst + length, 0.f);
        return;
    }
    const int level = detail::row_kernel_level();
    size_t done = 0;
#ifdef TEXKIT_FILTER_HAVE_AVX2
    if (level >= 2) done = row_sum_avx2(rows, weights, taps, dst, length);
#endif
#if defined(__SSE2__)
    if (level >= 1) done = row_sum_sse(rows, weights, taps, dst, done, length);
#endif
    row_sum_scalar(rows, weights, taps, dst, done, length);
}

}  // namespace texkit
