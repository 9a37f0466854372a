#!/usr/bin/env bash
# Perlin noise throughput: texkit vs libnoise (Debian libnoise-dev) vs python3-noise,
# measured in one run on the same grids and the same texel-to-noise mapping:
#   2D Perlin and 6-octave fBm on 2048^2 (frequency 8: 8 lattice cells across),
#   3D Perlin and 6-octave fBm on 256^3 (frequency 8).
# texkit and libnoise run 1 and 2 threads (libnoise rows handed out by the same
# texkit::Executor); python3-noise runs one thread on a 2^18-sample part of each grid.
# Figures are million samples (output texels) per second, median of 3 runs: by wall
# clock, and per CPU-second of the process (the per-core rate; steadier on a shared
# machine). python3-noise reports CPU time only.
#
# usage: bench/compare_noise.sh [BUILD_DIR]   (default: build; needs libtexkit built)
# needs: apt-get install libnoise-dev python3-noise
set -euo pipefail

ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BUILD="${1:-$ROOT/build}"
LIB="$BUILD/lib"
[ -e "$LIB/libtexkit.so" ] || { echo "compare_noise: $LIB/libtexkit.so not built" >&2; exit 3; }
[ -e /usr/include/libnoise/noise.h ] || { echo "compare_noise: apt-get install libnoise-dev" >&2; exit 3; }
/usr/bin/python3 -c "import noise" 2>/dev/null || { echo "compare_noise: apt-get install python3-noise" >&2; exit 3; }

WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT

cat > "$WORK/compare.cpp" <<'EOF'
#include <libnoise/noise.h>

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <vector>

#include "noise/noise_pvt.h"
#include "texkit/noise/noise.h"

using namespace texkit;

// Median of 3 runs: wall-clock seconds, and process CPU seconds of the same run (on a
// shared, loaded machine CPU time is the steadier per-core figure).
struct Timing {
    double wall, cpu;
};
static double cpu_now() {
    timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}
static Timing median_seconds(const std::function<void()>& fn) {
    std::vector<Timing> t;
    for (int r = 0; r < 3; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        const double c0 = cpu_now();
        fn();
        t.push_back({std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                     cpu_now() - c0});
    }
    std::sort(t.begin(), t.end(), [](const Timing& a, const Timing& b) { return a.wall < b.wall; });
    return t[1];
}
static void report(const char* grid, const char* impl, int threads, double samples, Timing t) {
    std::printf("%-18s %-24s %7d %12.1f %14.1f\n", grid, impl, threads, samples / t.wall / 1e6,
                samples / t.cpu / 1e6);
}

int main() {
    struct Config { const char* name; int w, d, octaves; };
    const Config configs[] = {{"2D perlin 2048^2", 2048, 1, 1}, {"2D fbm6   2048^2", 2048, 1, 6},
                              {"3D perlin 256^3 ", 256, 256, 1}, {"3D fbm6   256^3 ", 256, 256, 6}};
    const double freq = 8;
    std::printf("%-18s %-24s %7s %12s %14s\n", "grid", "implementation", "threads",
                "M samples/s", "M/s per CPU-s");
    for (const Config& c : configs) {
        const int w = c.w, h = c.w, d = c.d;
        const double samples = double(w) * h * d;
        const double s = freq / w;  // noise units per texel; texel centres at i + 0.5
        std::vector<float> out(size_t(w) * h * d);
        for (int threads : {1, 2}) {
            Executor exec(threads);
            // texkit grid kernel (raw values, float slices).
            NoiseOptions o;
            o.type = c.octaves == 1 ? NoiseType::Perlin : NoiseType::Fbm;
            o.octaves = c.octaves;
            o.width = w, o.height = h, o.depth = d;
            o.frequency = freq;
            o.origin = {0, 0, 0};  // the same positions as libnoise below
            const NoisePlan plan = plan_noise(o).value();
            std::vector<ImageView> views;
            std::vector<double> zs;
            for (int k = 0; k < d; ++k) {
                views.emplace_back(out.data() + size_t(k) * w * h, w, h, 1);
                zs.push_back(k + 0.5);
            }
            report(c.name, "texkit grid", threads, samples, median_seconds([&] {
                       if (!detail::render_noise_rows(plan, views, zs, exec).ok()) std::abort();
                   }));
            // texkit per point, Perlin's operation order (evaluate_noise_texel), 1 thread.
            if (threads == 1) {
                report(c.name, "texkit per point", threads, samples, median_seconds([&] {
                    exec.parallel_for(0, size_t(h) * d, 16, [&](size_t r0, size_t r1) {
                        for (size_t r = r0; r < r1; ++r) {
                            const double ty = double(r % h) + 0.5, tz = double(r / h) + 0.5;
                            float* row = out.data() + r * w;
                            for (int i = 0; i < w; ++i)
                                row[i] = float(evaluate_noise_texel(plan, i + 0.5, ty, tz));
                        }
                    });
                }));
            }
            // libnoise: Perlin module, same octaves, lacunarity 2, persistence 0.5.
            noise::module::Perlin perlin;
            perlin.SetFrequency(1.0);
            perlin.SetOctaveCount(c.octaves);
            perlin.SetLacunarity(2.0);
            perlin.SetPersistence(0.5);
            report(c.name, "libnoise module::Perlin", threads, samples, median_seconds([&] {
                exec.parallel_for(0, size_t(h) * d, 16, [&](size_t r0, size_t r1) {
                    for (size_t r = r0; r < r1; ++r) {
                        const double y = (double(r % h) + 0.5) * s, z = (double(r / h) + 0.5) * s;
                        float* row = out.data() + r * w;
                        for (int i = 0; i < w; ++i)
                            row[i] = float(perlin.GetValue((i + 0.5) * s, y, z));
                    }
                });
            }));
        }
    }
    return 0;
}
EOF

g++ -O3 -DNDEBUG -std=c++20 -I"$ROOT/lib/include" -I"$ROOT/lib/src" "$WORK/compare.cpp" \
    -L"$LIB" -ltexkit -lnoise -Wl,-rpath,"$LIB" -o "$WORK/compare"

echo "# $(date -u '+%Y-%m-%d %H:%M UTC'), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
"$WORK/compare"

/usr/bin/python3 - <<'EOF'
import time
import noise
freq = 8.0
def run(w, d, octaves, rows, slices):
    s = freq / w
    best = []
    for _ in range(3):
        t0 = time.process_time()
        n = 0
        for k in range(slices):
            z = (k + 0.5) * s
            for j in range(rows):
                y = (j + 0.5) * s
                for i in range(w):
                    noise.pnoise3((i + 0.5) * s, y, z, octaves)
                n += w
        best.append(time.process_time() - t0)
    best.sort()
    return n / best[1] / 1e6
for name, w, d, octaves, rows, slices in [("2D perlin 2048^2", 2048, 1, 1, 128, 1),
                                         ("2D fbm6   2048^2", 2048, 1, 6, 128, 1),
                                         ("3D perlin 256^3 ", 256, 256, 1, 256, 4),
                                         ("3D fbm6   256^3 ", 256, 256, 6, 256, 4)]:
    print("%-18s %-24s %7d %12s %14.2f" % (name, "python3-noise pnoise3", 1, "-", run(w, d, octaves, rows, slices)))
EOF
