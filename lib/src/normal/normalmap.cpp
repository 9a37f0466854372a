// Height -> normal maps: derivative stencils, encodings, conventions, normal mip chains.
//
// Each output row is computed from copies of the 3 (or 5) source rows it needs, padded
// by 2 texels on both sides with the wrap mode, so the inner loops have no branches and
// the borders follow exactly the same arithmetic as the interior (tileable in, tileable
// out). The padded rows stay in L1/L2, so the pass reads the height once from memory and
// writes the normals once: it is memory-bound (bench/bench_normalmap.cpp).
#include "texkit/normal/normalmap.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "core/util.h"
#include "texkit/mip/mipmap.h"

namespace texkit {

namespace {

constexpr int kPad = 2;  // the widest stencil (Sobel5) reaches 2 texels

struct KernelName {
    NormalKernel kernel;
    std::string_view name;
};
constexpr KernelName kKernelNames[] = {
    {NormalKernel::Forward, "forward"}, {NormalKernel::Central, "central"},
    {NormalKernel::Sobel, "sobel"},     {NormalKernel::Scharr, "scharr"},
    {NormalKernel::Sobel5, "sobel5"},
};

int kernel_radius(NormalKernel k) {
    switch (k) {
    case NormalKernel::Forward:
    case NormalKernel::Central:
    case NormalKernel::Sobel:
    case NormalKernel::Scharr: return 1;
    case NormalKernel::Sobel5: return 2;
    }
    return 2;
}

// Copies row `y` of the one-channel view into dst[0 .. W + 2*kPad), dst[kPad + i] being
// texel i, with the wrap mode applied to the columns outside.
void padded_row(ConstImageView h, int y, WrapMode wrap, float* dst) {
    const int w = h.width;
    const float* src = h.row(wrap_index(y, h.height, wrap));
    if (h.channels == 1) {
        std::memcpy(dst + kPad, src, sizeof(float) * size_t(w));
    } else {
        for (int i = 0; i < w; ++i) dst[kPad + i] = src[size_t(i) * size_t(h.channels)];
    }
    for (int i = 1; i <= kPad; ++i) {
        dst[kPad - i] = dst[kPad + wrap_index(-i, w, wrap)];
        dst[kPad + w - 1 + i] = dst[kPad + wrap_index(w - 1 + i, w, wrap)];
    }
}

// Scratch rows of one worker: column sums / differences (padded length) and the two
// derivative rows (width).
struct RowScratch {
    std::vector<float> cs, vd, gx, gy;
    explicit RowScratch(size_t padded, size_t w) : cs(padded), vd(padded), gx(w), gy(w) {}
};

// Derivative rows gx = dh/dx, gy = dh/dy_row (unscaled) of one output row. r[k] points at
// texel 0 of padded row y + k - 2 (k = 0..4; only the rows the kernel needs are valid;
// the padding makes indices -2..w+1 valid). Every loop is a plain vectorisable sweep;
// the separable kernels first sum down the columns (cs) or difference them (vd), then
// along the row, so each tap is added once.
void derivative_rows(NormalKernel kernel, const float* const* r, int w, RowScratch& s) {
    const float* m2 = r[0];
    const float* m1 = r[1];
    const float* c0 = r[2];
    const float* p1 = r[3];
    const float* p2 = r[4];
    float* gx = s.gx.data();
    float* gy = s.gy.data();
    float* cs = s.cs.data() + kPad;  // cs[i], vd[i] valid for i in [-kPad, w + kPad)
    float* vd = s.vd.data() + kPad;
    switch (kernel) {
    case NormalKernel::Forward:
        // dh/dx ~ h(x+1) - h(x): exact for planes, centred at x + 0.5 (half a texel off).
        for (int i = 0; i < w; ++i) {
            gx[i] = c0[i + 1] - c0[i];
            gy[i] = p1[i] - c0[i];
        }
        break;
    case NormalKernel::Central:
        // (h(x+1) - h(x-1)) / 2: second-order, gain sin(k)/k at wavenumber k.
        for (int i = 0; i < w; ++i) {
            gx[i] = 0.5f * (c0[i + 1] - c0[i - 1]);
            gy[i] = 0.5f * (p1[i] - m1[i]);
        }
        break;
    case NormalKernel::Sobel:
    case NormalKernel::Scharr: {
        // Central difference smoothed across by [1 2 1]/4 (Sobel, weights sum to 8 on a
        // unit slope) or [3 10 3]/16 (Scharr's rotation-optimised 3x3, sum 32).
        const bool sobel = kernel == NormalKernel::Sobel;
        const float e = sobel ? 1.f : 3.f, m = sobel ? 2.f : 10.f;
        const float norm = sobel ? 0.125f : 1.f / 32.f;
        for (int i = -1; i <= w; ++i) {
            cs[i] = e * m1[i] + m * c0[i] + e * p1[i];
            vd[i] = p1[i] - m1[i];
        }
        for (int i = 0; i < w; ++i) {
            gx[i] = norm * (cs[i + 1] - cs[i - 1]);
            gy[i] = norm * (e * vd[i - 1] + m * vd[i] + e * vd[i + 1]);
        }
        break;
    }
    case NormalKernel::Sobel5:
        // Derivative d = [-1 -2 0 2 1] (8 on a unit slope) times smoothing s = [1 4 6 4 1]
        // (sum 16) across: 1/128.
        for (int i = -2; i < w + 2; ++i) {
            cs[i] = m2[i] + 4.f * m1[i] + 6.f * c0[i] + 4.f * p1[i] + p2[i];
            vd[i] = 2.f * (p1[i] - m1[i]) + (p2[i] - m2[i]);
        }
        for (int i = 0; i < w; ++i) {
            gx[i] =
                (1.f / 128.f) * (2.f * (cs[i + 1] - cs[i - 1]) + (cs[i + 2] - cs[i - 2]));
            gy[i] = (1.f / 128.f) * (vd[i - 2] + 4.f * vd[i - 1] + 6.f * vd[i] +
                                     4.f * vd[i + 1] + vd[i + 2]);
        }
        break;
    }
}

// n = normalize(-sx gx, sy gy, 1) into `out` (pixel stride Stride, or `stride` when
// Stride == 0). sx is the height scale; sy carries the convention's sign too.
// std::sqrt keeps a loop scalar (errno handling), so for the common 3-channel output the
// SSE2 path (baseline on x86-64) does 4 texels at a time with the same correctly rounded
// sqrt and division, and stores them interleaved: both paths give identical bits.
// With `stream` (large outputs, 16-byte aligned rows) the SSE2 path uses non-temporal
// stores, which skip the read-for-ownership of output lines nobody will read soon.
template <int Stride>
void store_normals(const float* gx, const float* gy, int w, float sx, float sy, float* out,
                   size_t stride, bool stream) {
    const size_t st = Stride ? size_t(Stride) : stride;
    int i = 0;
#if defined(__SSE2__)
    if (Stride == 3) {
        stream = stream && (reinterpret_cast<uintptr_t>(out) & 15) == 0;
        const __m128 vsx = _mm_set1_ps(sx), vsy = _mm_set1_ps(sy), one = _mm_set1_ps(1.f);
        const __m128 sign = _mm_set1_ps(-0.f);
        for (; i + 4 <= w; i += 4) {
            const __m128 x = _mm_mul_ps(vsx, _mm_loadu_ps(gx + i));
            const __m128 y = _mm_mul_ps(vsy, _mm_loadu_ps(gy + i));
            const __m128 len2 =
                _mm_add_ps(_mm_add_ps(_mm_mul_ps(x, x), _mm_mul_ps(y, y)), one);
            const __m128 c = _mm_div_ps(one, _mm_sqrt_ps(len2));  // z
            const __m128 a = _mm_mul_ps(_mm_xor_ps(x, sign), c);  // -x / len
            const __m128 b = _mm_mul_ps(y, c);                    // y / len
            // Interleave (a, b, c) x 4 into a0 b0 c0 a1 | b1 c1 a2 b2 | c2 a3 b3 c3.
            const __m128 t0 = _mm_unpacklo_ps(a, b);                          // a0 b0 a1 b1
            const __m128 t1 = _mm_unpackhi_ps(a, b);                          // a2 b2 a3 b3
            const __m128 u = _mm_shuffle_ps(c, t0, _MM_SHUFFLE(3, 2, 0, 0));  // c0 c0 a1 b1
            const __m128 v0 =
                _mm_shuffle_ps(t0, u, _MM_SHUFFLE(2, 0, 1, 0));               // a0 b0 c0 a1
            const __m128 q = _mm_shuffle_ps(t0, c, _MM_SHUFFLE(1, 1, 3, 3));  // b1 b1 c1 c1
            const __m128 v1 =
                _mm_shuffle_ps(q, t1, _MM_SHUFFLE(1, 0, 2, 0));               // b1 c1 a2 b2
            const __m128 r = _mm_shuffle_ps(c, t1, _MM_SHUFFLE(3, 2, 2, 2));  // c2 c2 a3 b3
            const __m128 z = _mm_shuffle_ps(t1, c, _MM_SHUFFLE(3, 3, 3, 3));  // b3 b3 c3 c3
            const __m128 v2 = _mm_shuffle_ps(r, z, _MM_SHUFFLE(2, 0, 2, 0));  // c2 a3 b3 c3
            float* o = out + size_t(i) * 3;
            if (stream) {
                _mm_stream_ps(o, v0);
                _mm_stream_ps(o + 4, v1);
                _mm_stream_ps(o + 8, v2);
            } else {
                _mm_storeu_ps(o, v0);
                _mm_storeu_ps(o + 4, v1);
                _mm_storeu_ps(o + 8, v2);
            }
        }
    }
#else
    (void)stream;
#endif
    for (; i < w; ++i) {
        const float x = sx * gx[i], y = sy * gy[i];
        const float inv = 1.f / std::sqrt(x * x + y * y + 1.f);
        float* o = out + size_t(i) * st;
        o[0] = -x * inv;
        o[1] = y * inv;
        o[2] = inv;
    }
}

// 32-bit integer hash (the "lowbias32" mixer by Chris Wellons) for the dither.
inline uint32_t hash32(uint32_t x) {
    x ^= x >> 16;
    x *= 0x7feb352dU;
    x ^= x >> 15;
    x *= 0x846ca68bU;
    x ^= x >> 16;
    return x;
}

}  // namespace

std::optional<NormalKernel> parse_normal_kernel(std::string_view name) {
    const std::string n = detail::lower(name);
    for (const auto& k : kKernelNames)
        if (n == k.name) return k.kernel;
    return std::nullopt;
}

std::string_view to_string(NormalKernel kernel) {
    for (const auto& k : kKernelNames)
        if (k.kernel == kernel) return k.name;
    return "?";
}

const std::vector<NormalKernel>& all_normal_kernels() {
    static const std::vector<NormalKernel> all = {
        NormalKernel::Forward, NormalKernel::Central, NormalKernel::Sobel,
        NormalKernel::Scharr, NormalKernel::Sobel5};
    return all;
}

std::optional<NormalConvention> parse_normal_convention(std::string_view name) {
    const std::string n = detail::lower(name);
    if (n == "opengl" || n == "gl") return NormalConvention::OpenGL;
    if (n == "directx" || n == "dx" || n == "d3d") return NormalConvention::DirectX;
    return std::nullopt;
}

std::string_view to_string(NormalConvention convention) {
    return convention == NormalConvention::OpenGL ? "opengl" : "directx";
}

std::optional<HeightChannel> parse_height_channel(std::string_view name) {
    const std::string n = detail::lower(name);
    if (n == "auto") return HeightChannel::Auto;
    if (n == "r" || n == "red") return HeightChannel::R;
    if (n == "g" || n == "green") return HeightChannel::G;
    if (n == "b" || n == "blue") return HeightChannel::B;
    if (n == "a" || n == "alpha") return HeightChannel::A;
    if (n == "luminance" || n == "luma" || n == "y") return HeightChannel::Luminance;
    return std::nullopt;
}

std::string_view to_string(HeightChannel channel) {
    switch (channel) {
    case HeightChannel::Auto: return "auto";
    case HeightChannel::R: return "r";
    case HeightChannel::G: return "g";
    case HeightChannel::B: return "b";
    case HeightChannel::A: return "a";
    case HeightChannel::Luminance: return "luminance";
    }
    return "?";
}

Result<Image> extract_height(ConstImageView image, HeightChannel channel, int alpha_channel,
                             std::string_view source, const Executor& exec) {
    const std::string src(source.empty() ? "input" : source);
    if (image.empty()) return Error{ErrorCode::InvalidArgument, src + ": empty image"};
    const int nc = image.channels;
    const int ncolor = alpha_channel >= 0 ? std::min(nc, alpha_channel) : nc;
    int index = -1;  // single channel to copy, or -1 for luminance
    switch (channel) {
    case HeightChannel::Auto:
        if (ncolor >= 3) {
            // A colour image is only accepted when it is grey stored as RGB: check it.
            // int, not bool: parallel_reduce keeps a std::vector of partial results.
            const int grey = exec.parallel_reduce(
                size_t(0), size_t(image.height), Executor::row_grain(size_t(image.width)),
                1,
                [&](size_t y0, size_t y1) {
                    for (size_t y = y0; y < y1; ++y) {
                        const float* p = image.row(int(y));
                        for (int x = 0; x < image.width; ++x, p += nc)
                            if (p[0] != p[1] || p[0] != p[2]) return 0;
                    }
                    return 1;
                },
                [](int a, int b) { return a & b; });
            if (!grey)
                return Error{ErrorCode::UnsupportedInput,
                             src + ": is a colour image with " + std::to_string(nc) +
                                 " channels whose R, G, B differ; choose the height "
                                 "channel (r|g|b|a|luminance)",
                             "height_channel"};
        }
        index = 0;
        break;
    case HeightChannel::R: index = 0; break;
    case HeightChannel::G: index = 1; break;
    case HeightChannel::B: index = 2; break;
    case HeightChannel::A:
        index = alpha_channel >= 0 ? alpha_channel : (nc == 2 || nc == 4 ? nc - 1 : -2);
        if (index == -2)
            return Error{ErrorCode::InvalidArgument,
                         src + ": has no alpha channel to read the height from",
                         "height_channel"};
        break;
    case HeightChannel::Luminance:
        if (ncolor < 3)
            return Error{ErrorCode::InvalidArgument,
                         src + ": a luminance height needs an RGB image, this one has " +
                             std::to_string(ncolor) + " colour channel(s)",
                         "height_channel"};
        index = -1;
        break;
    }
    if (index >= nc)
        return Error{ErrorCode::InvalidArgument, src + ": has " + std::to_string(nc) +
                                                     " channel(s), no channel '" +
                                                     std::string(to_string(channel)) + "'"};
    auto out = Image::create(image.width, image.height, 1);
    if (!out) return out.error();
    ImageView dst = out->view();
    exec.parallel_for(0, size_t(image.height), Executor::row_grain(size_t(image.width)),
                      [&](size_t y0, size_t y1) {
                          for (size_t y = y0; y < y1; ++y) {
                              const float* p = image.row(int(y));
                              float* d = dst.row(int(y));
                              for (int x = 0; x < image.width; ++x, p += nc)
                                  d[x] = index >= 0 ? p[index]
                                                    : float(0.2126 * p[0] + 0.7152 * p[1] +
                                                            0.0722 * p[2]);
                          }
                      });
    return out;
}

Status height_to_normals(ConstImageView height, ImageView out,
                         const NormalMapOptions& options, const Executor& exec) {
    if (height.empty() || height.channels < 1)
        return {ErrorCode::InvalidArgument, "height_to_normals: empty height image"};
    if (out.width != height.width || out.height != height.height || out.channels < 3)
        return {ErrorCode::InvalidArgument,
                "height_to_normals: output must be the height's size with >= 3 channels"};
    if (options.wrap == WrapMode::Black)
        return {ErrorCode::InvalidArgument,
                "height_to_normals: wrap 'black' is not supported (use clamp, repeat or "
                "mirror)"};
    if (!(options.height_scale > 0.0) || !std::isfinite(options.height_scale))
        return {ErrorCode::InvalidArgument,
                "height_to_normals: the height scale must be a finite number > 0"};
    const int w = height.width, h = height.height;
    const float sx = float(options.height_scale);
    // OpenGL: n_y = +dh/dy_row (green points toward row 0); DirectX flips it.
    const float sy = options.convention == NormalConvention::OpenGL ? sx : -sx;
    const int radius = kernel_radius(options.kernel);
    const size_t padded = size_t(w) + 2 * kPad;
    // Outputs beyond 32 MiB do not stay in cache anyway: stream them.
    const bool stream =
        out.pixel_count() * size_t(out.channels) * sizeof(float) > (size_t(32) << 20);
    // Chunks of ~512k texels: the per-chunk scratch (8 padded rows) and the re-read of
    // the kernel's border rows stay negligible.
    exec.parallel_for(
        0, size_t(h), Executor::row_grain(size_t(w), size_t(1) << 19),
        [&](size_t y0, size_t y1) {
            // A ring of 5 padded rows, slot (y mod 5) holds row y.
            std::vector<float> ring(5 * padded);
            RowScratch scratch(padded, size_t(w));
            auto slot = [&](int y) {
                return ring.data() + size_t(((y % 5) + 5) % 5) * padded;
            };
            for (int y = int(y0) - radius; y < int(y0) + radius; ++y)
                padded_row(height, y, options.wrap, slot(y));
            for (size_t yy = y0; yy < y1; ++yy) {
                const int y = int(yy);
                padded_row(height, y + radius, options.wrap, slot(y + radius));
                const float* rows[5];
                for (int k = -2; k <= 2; ++k)
                    rows[k + 2] =
                        (k >= -radius && k <= radius) ? slot(y + k) + kPad : slot(y) + kPad;
                derivative_rows(options.kernel, rows, w, scratch);
                const float* gx = scratch.gx.data();
                const float* gy = scratch.gy.data();
                if (out.channels == 3)
                    store_normals<3>(gx, gy, w, sx, sy, out.row(y), 3, stream);
                else
                    store_normals<0>(gx, gy, w, sx, sy, out.row(y), size_t(out.channels),
                                     false);
            }
#if defined(__SSE2__)
            if (stream) _mm_sfence();  // make the streamed rows visible
#endif
        });
    return {};
}

Result<Image> height_to_normals(ConstImageView height, const NormalMapOptions& options,
                                const Executor& exec) {
    if (height.empty())
        return Error{ErrorCode::InvalidArgument, "height_to_normals: empty height image"};
    auto out = Image::create(height.width, height.height, 3);
    if (!out) return out.error();
    if (Status s = height_to_normals(height, out->view(), options, exec); !s) return s;
    return out;
}

Status encode_normals(ConstImageView normals, ImageView out,
                      const NormalEncodeOptions& options, const Executor& exec) {
    const int nc = options.two_channel ? 2 : 3;
    if (normals.empty() || normals.channels < 3)
        return {ErrorCode::InvalidArgument,
                "encode_normals: needs 3-channel decoded normals"};
    if (out.width != normals.width || out.height != normals.height || out.channels < nc)
        return {ErrorCode::InvalidArgument,
                "encode_normals: output must be the normals' size with >= " +
                    std::to_string(nc) + " channels"};
    if (options.quantize_bits != 0 &&
        (options.quantize_bits < 1 || options.quantize_bits > 16))
        return {ErrorCode::InvalidArgument,
                "encode_normals: quantize_bits must be 0 or 1..16"};
    const float levels = float((1u << options.quantize_bits) - 1u);
    const int w = normals.width;
    const int bits = options.quantize_bits;
    const bool dither = options.dither && bits > 0;
    const uint32_t seed = hash32(options.seed * 0x9e3779b9U + 0x7f4a7c15U);
    exec.parallel_for(
        0, size_t(normals.height), Executor::row_grain(size_t(w)),
        [&](size_t y0, size_t y1) {
            for (size_t y = y0; y < y1; ++y) {
                const float* n = normals.row(int(y));
                float* o = out.row(int(y));
                if (!dither && normals.channels == nc && out.channels == nc) {
                    // Same arithmetic as below on a flat row: the compiler vectorises it.
                    const size_t len = size_t(w) * size_t(nc);
                    size_t i = 0;
#if defined(__SSE2__)
                    // 4 values at a time (the auto-vectorised loop fell back to scalar at
                    // run time); max(e, 0) maps NaN to 0 like the scalar max(0, e).
                    const __m128 half = _mm_set1_ps(0.5f), zero = _mm_setzero_ps();
                    const __m128 one = _mm_set1_ps(1.f), vl = _mm_set1_ps(levels);
                    for (; i + 4 <= len; i += 4) {
                        __m128 e = _mm_add_ps(_mm_mul_ps(half, _mm_loadu_ps(n + i)), half);
                        e = _mm_min_ps(_mm_max_ps(e, zero), one);
                        if (bits) {
                            const __m128i q =
                                _mm_cvttps_epi32(_mm_add_ps(_mm_mul_ps(e, vl), half));
                            e = _mm_div_ps(_mm_cvtepi32_ps(q), vl);
                        }
                        _mm_storeu_ps(o + i, e);
                    }
#endif
                    for (; i < len; ++i) {
                        float e = std::min(1.f, std::max(0.f, 0.5f * n[i] + 0.5f));
                        if (bits) e = float(int32_t(e * levels + 0.5f)) / levels;
                        o[i] = e;
                    }
                    continue;
                }
                const uint32_t row_key = hash32(uint32_t(y) ^ seed);
                for (int x = 0; x < w; ++x, n += normals.channels, o += out.channels) {
                    const uint32_t key = hash32(uint32_t(x) * 0x85ebca6bU ^ row_key);
                    for (int c = 0; c < nc; ++c) {
                        // max(0, NaN) is 0: a stray NaN encodes as 0, never as garbage.
                        float e = std::min(1.f, std::max(0.f, 0.5f * n[c] + 0.5f));
                        if (bits) {
                            // e * M + 0.5 (round half up) or e * M + u (stochastic
                            // rounding, u uniform in [0, 1) from a hash of x, y, c, seed:
                            // unbiased, error < 1 code) is >= 0 and < M + 1, so the
                            // truncating conversion is the floor and needs no clamp.
                            float add = 0.5f;
                            if (dither) {
                                const uint32_t k = hash32(key + uint32_t(c) * 0x9e3779b9U);
                                add = float(k >> 8) * (1.f / 16777216.f);
                            }
                            e = float(int32_t(e * levels + add)) / levels;
                        }
                        o[c] = e;
                    }
                }
            }
        });
    return {};
}

Result<Image> decode_normals(ConstImageView encoded, NormalConvention from,
                             NormalConvention to, const Executor& exec) {
    if (encoded.empty() || encoded.channels < 2)
        return Error{ErrorCode::InvalidArgument,
                     "decode_normals: a normal map needs at least 2 channels"};
    auto out = Image::create(encoded.width, encoded.height, 3);
    if (!out) return out.error();
    ImageView dst = out->view();
    const bool flip = from != to;
    const bool two = encoded.channels == 2;
    exec.parallel_for(
        0, size_t(encoded.height), Executor::row_grain(size_t(encoded.width)),
        [&](size_t y0, size_t y1) {
            for (size_t y = y0; y < y1; ++y) {
                const float* e = encoded.row(int(y));
                float* d = dst.row(int(y));
                for (int x = 0; x < encoded.width; ++x, e += encoded.channels, d += 3) {
                    double n[3] = {2.0 * e[0] - 1.0, 2.0 * e[1] - 1.0, 0.0};
                    n[2] = two ? std::sqrt(std::max(0.0, 1.0 - n[0] * n[0] - n[1] * n[1]))
                               : 2.0 * e[2] - 1.0;
                    if (flip) n[1] = -n[1];
                    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
                    if (!(len > 1e-12) || !std::isfinite(len)) {
                        d[0] = 0.f, d[1] = 0.f, d[2] = 1.f;
                    } else {
                        for (int c = 0; c < 3; ++c) d[c] = float(n[c] / len);
                    }
                }
            }
        });
    return out;
}

double angle_between_deg(const float* a, const float* b) {
    const double ax = a[0], ay = a[1], az = a[2], bx = b[0], by = b[1], bz = b[2];
    // atan2(|a x b|, a . b) is accurate for tiny angles, unlike acos of the dot product.
    const double cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx;
    const double cross = std::sqrt(cx * cx + cy * cy + cz * cz);
    const double dot = ax * bx + ay * by + az * bz;
    return std::atan2(cross, dot) * (180.0 / 3.14159265358979323846);
}

std::optional<NormalVariance> parse_normal_variance(std::string_view name) {
    const std::string n = detail::lower(name);
    if (n == "none") return NormalVariance::None;
    if (n == "toksvig") return NormalVariance::Toksvig;
    if (n == "roughness") return NormalVariance::Roughness;
    return std::nullopt;
}

std::string_view to_string(NormalVariance variance) {
    switch (variance) {
    case NormalVariance::None: return "none";
    case NormalVariance::Toksvig: return "toksvig";
    case NormalVariance::Roughness: return "roughness";
    }
    return "?";
}

float variance_value(double mean_length, const NormalMipOptions& options) {
    const double len = std::clamp(mean_length, 1e-6, 1.0);
    if (options.variance == NormalVariance::Toksvig) return float(len);
    // Toksvig's variance (1 - |Na|) / |Na| added to the base roughness squared.
    const double a0 = options.base_roughness;
    return float(std::min(1.0, std::sqrt(a0 * a0 + (1.0 - len) / len)));
}

float variance_at_level0(const NormalMipOptions& options) {
    return variance_value(1.0, options);
}

Result<std::vector<Image>> build_normal_mip_chain(ConstImageView normals,
                                                  const NormalMipOptions& options,
                                                  const Executor& exec) {
    if (normals.empty() || normals.channels < 3)
        return Error{ErrorCode::InvalidArgument,
                     "build_normal_mip_chain: needs 3-channel decoded normals"};
    MipmapOptions mo;
    mo.filter = options.filter;
    mo.wrap_s = mo.wrap_t = options.wrap;
    mo.premultiply = false;
    mo.normal_map = true;  // channels 0..2 renormalised per level
    mo.max_levels = options.max_levels;
    // build_mip_chain needs exactly the 3 vector channels; copy only if there are more.
    Image tight;
    ConstImageView three = normals;
    if (normals.channels != 3) {
        auto t = Image::create(normals.width, normals.height, 3);
        if (!t) return t.error();
        tight = std::move(*t);
        for (int y = 0; y < normals.height; ++y)
            for (int x = 0; x < normals.width; ++x)
                std::memcpy(tight.view().pixel(x, y), normals.pixel(x, y),
                            3 * sizeof(float));
        three = tight.cview();
    }
    auto chain = build_mip_chain(three, mo, exec);
    if (!chain || options.variance == NormalVariance::None) return chain;
    // A second chain of the same vectors, filtered but never renormalised: its length at
    // level l is |Na|, the mean of the level-0 normals under the texel (exact for the box
    // filter on even sizes). Memory: a third of level 0, no level-0 copy.
    MipmapOptions raw = mo;
    raw.normal_map = false;
    auto means = build_mip_chain(three, raw, exec);
    if (!means) return means.error();
    std::vector<Image> levels;
    levels.reserve(chain->size());
    for (size_t l = 0; l < chain->size(); ++l) {
        const Image& lvl = (*chain)[l];
        auto o = Image::create(lvl.width(), lvl.height(), 4);
        if (!o) return o.error();
        ImageView ov = o->view();
        ConstImageView lv = lvl.cview();
        ConstImageView mv = (*means)[l].cview();
        exec.parallel_for(0, size_t(lvl.height()), Executor::row_grain(size_t(lvl.width())),
                          [&](size_t y0, size_t y1) {
                              for (size_t y = y0; y < y1; ++y)
                                  for (int x = 0; x < lv.width; ++x) {
                                      const float* s = lv.pixel(x, int(y));
                                      const float* m = mv.pixel(x, int(y));
                                      float* d = ov.pixel(x, int(y));
                                      d[0] = s[0], d[1] = s[1], d[2] = s[2];
                                      const double len = std::sqrt(double(m[0]) * m[0] +
                                                                   double(m[1]) * m[1] +
                                                                   double(m[2]) * m[2]);
                                      d[3] = variance_value(len, options);
                                  }
                          });
        (*chain)[l] = Image();  // release as we go
        (*means)[l] = Image();
        levels.push_back(std::move(*o));
    }
    return levels;
}

}  // namespace texkit
