// BC7 and BC6H block codecs (compress/block_codec.h): speed and quality.
//
//   bench_bc7                       Google Benchmark: encode_bc7_block per effort on a
//                                   256^2 synthetic texture, decode_bc7_block.
//   bench_bc7 --bc7 IMAGE [DDS...]  encodes IMAGE (8-bit values as stored) at every
//                                   effort on 2 threads (block rows interleaved), prints
//                                   RGB PSNR and wall time, and the RGB PSNR of each BC7
//                                   DDS given (a peer's output, e.g. bc7enc -C), decoded
//                                   by texkit's decoder, on the same footing.
//   bench_bc7 --bc6h IMAGE [signed] encodes an HDR IMAGE (RGB, linear) to BC6H at every
//                                   effort and prints the tone-mapped PSNR
//                                   (x / (1 + x) per channel, peak 1) and wall time.
//   bench_bc7 --tonemapped-psnr REF TEST   the same metric between two HDR images (for a
//                                   peer's decoded output, e.g. astcenc -dh).
// bench/compare_bc7.sh runs the peers and these side by side.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "compress/block_codec.h"
#include "texkit/io/io.h"

namespace {

using namespace texkit;

double cpu_seconds() {  // both threads' CPU time: comparable under a loaded machine
    timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}
using compress::Effort;

struct Rgba8 {
    int w = 0, h = 0;
    std::vector<uint8_t> px;  // w*h*4
};

Rgba8 to_rgba8(const Image& im) {
    Rgba8 r;
    r.w = im.width(), r.h = im.height();
    r.px.resize(size_t(r.w) * r.h * 4);
    for (int y = 0; y < r.h; ++y)
        for (int x = 0; x < r.w; ++x)
            for (int c = 0; c < 4; ++c) {
                const float v = c < im.channels() ? im.at(x, y, c)
                                : c == 3          ? 1.0f
                                                  : im.at(x, y, 0);
                r.px[(size_t(y) * r.w + x) * 4 + c] =
                    uint8_t(std::lround(std::fmin(std::fmax(v, 0.0f), 1.0f) * 255.0f));
            }
    return r;
}

// Runs body(block_row) over block rows on two threads (rows interleaved).
void two_threads(int rows, const std::function<void(int)>& body) {
    std::thread t([&] {
        for (int by = 1; by < rows; by += 2) body(by);
    });
    for (int by = 0; by < rows; by += 2) body(by);
    t.join();
}

void get_block(const Rgba8& im, int bx, int by, uint8_t blk[16][4]) {
    for (int i = 0; i < 16; ++i) {
        const int x = std::min(bx * 4 + i % 4, im.w - 1),
                  y = std::min(by * 4 + i / 4, im.h - 1);
        std::memcpy(blk[i], &im.px[(size_t(y) * im.w + x) * 4], 4);
    }
}

double psnr_rgb(const Rgba8& a, const Rgba8& b) {
    double se = 0;
    for (size_t i = 0; i < a.px.size(); ++i)
        if (i % 4 != 3) se += double(a.px[i] - b.px[i]) * (a.px[i] - b.px[i]);
    const double mse = se / (double(a.w) * a.h * 3);
    return mse == 0 ? 99.0 : 10 * std::log10(255.0 * 255.0 / mse);
}

Rgba8 decode_blocks(const std::vector<uint8_t>& blocks, int w, int h) {
    Rgba8 out;
    out.w = w, out.h = h;
    out.px.resize(size_t(w) * h * 4);
    const int bw = (w + 3) / 4, bh = (h + 3) / 4;
    for (int by = 0; by < bh; ++by)
        for (int bx = 0; bx < bw; ++bx) {
            uint8_t dec[16][4];
            compress::decode_bc7_block(&blocks[(size_t(by) * bw + bx) * 16], dec);
            for (int i = 0; i < 16; ++i) {
                const int x = bx * 4 + i % 4, y = by * 4 + i / 4;
                if (x < w && y < h)
                    std::memcpy(&out.px[(size_t(y) * w + x) * 4], dec[i], 4);
            }
        }
    return out;
}

// The efforts to run: all, or the one named by TEXKIT_BENCH_EFFORT (fast|normal|max).
std::vector<Effort> efforts() {
    const char* only = std::getenv("TEXKIT_BENCH_EFFORT");
    if (!only) return {Effort::Fast, Effort::Normal, Effort::Max};
    const std::string o = only;
    return {o == "fast" ? Effort::Fast : o == "max" ? Effort::Max : Effort::Normal};
}

const char* effort_name(Effort e) {
    return e == Effort::Fast ? "fast" : e == Effort::Normal ? "normal" : "max";
}

int run_bc7(int argc, char** argv) {
    auto img = read_image(argv[2]);
    if (!img) {
        std::fprintf(stderr, "bench_bc7: %s\n", img.status().message().c_str());
        return 1;
    }
    const Rgba8 src = to_rgba8(*img);
    const int bw = (src.w + 3) / 4, bh = (src.h + 3) / 4;
    std::printf("image %s %dx%d\n", argv[2], src.w, src.h);
    for (Effort e : efforts()) {
        std::vector<uint8_t> blocks(size_t(bw) * bh * 16);
        const auto t0 = std::chrono::steady_clock::now();
        const double c0 = cpu_seconds();
        two_threads(bh, [&](int by) {
            for (int bx = 0; bx < bw; ++bx) {
                uint8_t blk[16][4];
                get_block(src, bx, by, blk);
                compress::encode_bc7_block(blk, e, &blocks[(size_t(by) * bw + bx) * 16]);
            }
        });
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double cpu = cpu_seconds() - c0;
        std::printf("texkit bc7 %-6s  PSNR %.3f dB  wall %.2f s  cpu %.2f s\n",
                    effort_name(e), psnr_rgb(src, decode_blocks(blocks, src.w, src.h)), s,
                    cpu);
        std::fflush(stdout);
    }
    for (int k = 3; k < argc; ++k) {
        std::ifstream f(argv[k], std::ios::binary);
        std::vector<uint8_t> dds((std::istreambuf_iterator<char>(f)), {});
        // DDS: "DDS " + 124-byte header (+ 20-byte DX10 header when FourCC is "DX10").
        size_t off = 128;
        if (dds.size() >= 128 && std::memcmp(&dds[84], "DX10", 4) == 0) off += 20;
        if (dds.size() < off + size_t(bw) * bh * 16) {
            std::fprintf(stderr, "bench_bc7: %s: too short for %dx%d BC7\n", argv[k], src.w,
                         src.h);
            return 1;
        }
        std::vector<uint8_t> blocks(dds.begin() + long(off),
                                    dds.begin() + long(off + size_t(bw) * bh * 16));
        std::printf("%s  PSNR %.3f dB (texkit decoder)\n", argv[k],
                    psnr_rgb(src, decode_blocks(blocks, src.w, src.h)));
    }
    return 0;
}

// ---- BC6H

uint16_t float_to_half(float f) {  // round to nearest even, finite inputs
    uint32_t u;
    std::memcpy(&u, &f, 4);
    const uint32_t sign = (u >> 16) & 0x8000;
    const float a = std::fabs(f);
    if (a >= 65520.0f) return uint16_t(sign | 0x7BFF);
    if (a < 6.103515625e-05f) {  // subnormal half
        return uint16_t(sign | uint32_t(std::nearbyint(a * 16777216.0f)));
    }
    std::memcpy(&u, &a, 4);
    uint32_t mant = u & 0x7FFFFF, exp = (u >> 23) - 127 + 15;
    uint32_t h = (exp << 10) | (mant >> 13);
    const uint32_t rest = mant & 0x1FFF;
    if (rest > 0x1000 || (rest == 0x1000 && (h & 1))) ++h;
    return uint16_t(sign | h);
}

float half_to_float(uint16_t h) {
    const int e = (h >> 10) & 31, m = h & 1023;
    float v = e == 0 ? std::ldexp(float(m), -24) : std::ldexp(float(m | 1024), e - 25);
    return (h & 0x8000) ? -v : v;
}

double tonemapped_psnr(const std::vector<float>& ref, const std::vector<float>& test) {
    double se = 0;
    for (size_t i = 0; i < ref.size(); ++i) {
        auto tm = [](float x) {
            x = std::fmax(x, 0.0f);
            return double(x) / (1.0 + x);
        };
        const double d = tm(ref[i]) - tm(test[i]);
        se += d * d;
    }
    const double mse = se / double(ref.size());
    return mse == 0 ? 99.0 : 10 * std::log10(1.0 / mse);
}

std::vector<float> rgb_of(const Image& im) {
    std::vector<float> v;
    for (int y = 0; y < im.height(); ++y)
        for (int x = 0; x < im.width(); ++x)
            for (int c = 0; c < 3; ++c)
                v.push_back(im.at(x, y, std::min(c, im.channels() - 1)));
    return v;
}

int run_bc6h(int argc, char** argv) {
    auto img = read_image(argv[2]);
    if (!img) {
        std::fprintf(stderr, "bench_bc7: %s\n", img.status().message().c_str());
        return 1;
    }
    const bool is_signed = argc > 3 && std::string(argv[3]) == "signed";
    const int w = img->width(), h = img->height(), bw = (w + 3) / 4, bh = (h + 3) / 4;
    const std::vector<float> ref = rgb_of(*img);
    std::printf("image %s %dx%d %s\n", argv[2], w, h, is_signed ? "signed" : "unsigned");
    for (Effort e : efforts()) {
        std::vector<float> out(ref.size());
        const auto t0 = std::chrono::steady_clock::now();
        const double c0 = cpu_seconds();
        two_threads(bh, [&](int by) {
            for (int bx = 0; bx < bw; ++bx) {
                uint16_t blk[16][3], dec[16][3];
                for (int i = 0; i < 16; ++i) {
                    const int x = std::min(bx * 4 + i % 4, w - 1),
                              y = std::min(by * 4 + i / 4, h - 1);
                    for (int c = 0; c < 3; ++c)
                        blk[i][c] = float_to_half(ref[(size_t(y) * w + x) * 3 + c]);
                }
                uint8_t block[16];
                compress::encode_bc6h_block(blk, is_signed, e, block);
                compress::decode_bc6h_block(block, is_signed, dec);
                for (int i = 0; i < 16; ++i) {
                    const int x = bx * 4 + i % 4, y = by * 4 + i / 4;
                    if (x < w && y < h)
                        for (int c = 0; c < 3; ++c)
                            out[(size_t(y) * w + x) * 3 + c] = half_to_float(dec[i][c]);
                }
            }
        });
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double cpu = cpu_seconds() - c0;
        std::printf(
            "texkit bc6h %-6s  tone-mapped PSNR %.3f dB  wall %.2f s  cpu %.2f s "
            "(encode+decode)\n",
            effort_name(e), tonemapped_psnr(ref, out), s, cpu);
        std::fflush(stdout);
    }
    return 0;
}

int run_tonemapped(char** argv) {
    auto a = read_image(argv[2]), b = read_image(argv[3]);
    if (!a || !b || a->width() != b->width() || a->height() != b->height()) {
        std::fprintf(stderr, "bench_bc7: unreadable or mismatched images\n");
        return 1;
    }
    std::printf("%s  tone-mapped PSNR %.3f dB\n", argv[3],
                tonemapped_psnr(rgb_of(*a), rgb_of(*b)));
    return 0;
}

// ---- Google Benchmark: per-block cost on a synthetic 256^2 texture (smooth gradients
// plus hashed noise), so that `bench` needs no input file.
Rgba8 synthetic() {
    Rgba8 r;
    r.w = r.h = 256;
    r.px.resize(256 * 256 * 4);
    for (int y = 0; y < 256; ++y)
        for (int x = 0; x < 256; ++x) {
            const uint32_t hsh = (uint32_t(x) * 73856093u) ^ (uint32_t(y) * 19349663u);
            uint8_t* p = &r.px[(size_t(y) * 256 + x) * 4];
            p[0] = uint8_t(x);
            p[1] = uint8_t((y + (hsh & 15)) & 255);
            p[2] = uint8_t(((x ^ y) & 64) ? 200 : 40);
            p[3] = 255;
        }
    return r;
}

void BM_EncodeBc7(benchmark::State& state) {
    static const Rgba8 src = synthetic();
    const Effort e = Effort(state.range(0));
    uint8_t out[16];
    for (auto _ : state) {
        for (int by = 0; by < 64; ++by)
            for (int bx = 0; bx < 64; ++bx) {
                uint8_t blk[16][4];
                get_block(src, bx, by, blk);
                compress::encode_bc7_block(blk, e, out);
                benchmark::DoNotOptimize(out);
            }
    }
    state.counters["blocks/s"] =
        benchmark::Counter(double(state.iterations()) * 4096, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EncodeBc7)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_DecodeBc7(benchmark::State& state) {
    static const Rgba8 src = synthetic();
    std::vector<uint8_t> blocks(4096 * 16);
    for (int k = 0; k < 4096; ++k) {
        uint8_t blk[16][4];
        get_block(src, k % 64, k / 64, blk);
        compress::encode_bc7_block(blk, Effort::Fast, &blocks[size_t(k) * 16]);
    }
    for (auto _ : state) benchmark::DoNotOptimize(decode_blocks(blocks, 256, 256));
    state.counters["blocks/s"] =
        benchmark::Counter(double(state.iterations()) * 4096, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DecodeBc7)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
    if (argc >= 3 && std::string(argv[1]) == "--bc7") return run_bc7(argc, argv);
    if (argc >= 3 && std::string(argv[1]) == "--bc6h") return run_bc6h(argc, argv);
    if (argc >= 4 && std::string(argv[1]) == "--tonemapped-psnr")
        return run_tonemapped(argv);
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
