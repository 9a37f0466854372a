// tools/texbench/engine/bench_prefilter.h: `texbench prefilter`: the GGX radiance
// prefilter (texkit/envmap/prefilter.h) at several sample counts, with and without
// filtered importance sampling, its error against brute-force quadrature set against
// the time it takes, charted like `texbench chart` (docs/envmap.md).
//
// What is measured, per method (importance: every sample reads level 0; filtered: the
// source mip whose texel solid angle matches 1/(K pdf), Krivanek & Colbert 2008) and
// sample count K (a fixed K for every level, or "auto": the library's per-level choice):
// - error: at `directions` texel centres of every level > 0 (the same ones for every
//   row: a fixed seed), the prefiltered value against radiance_reference
//   (texkit/envmap/prefilter_reference.h) of the same input, read by bilinear point
//   lookups (EnvSampler::sample_point), so only the prefilter's own error is measured.
//   Per level: sqrt(mean (got - want)^2) / sqrt(mean want^2) over the directions and
//   the colour channels (a relative RMS that stays finite where the map is black);
//   the row's error is the RMS of its levels' errors.
// - time: prefilter_radiance alone (level 0's resampling included, no I/O): `warmup`
//   untimed runs, then the median, minimum and maximum of `repeats` timed runs on
//   `threads` threads. Wall-clock: it depends on the machine's load, so it is reported
//   and charted but decides nothing.
// Peers: cmft's radiance filter (../shared/anchors/cmft) has a Phong lobe, and reading its
// float DDS output back needs a DDS reader texkit does not have: not charted here
// (bench/compare_envmap.sh times it; docs/performance.md).
//
// Files written into the output directory (created; files replaced atomically):
// results.json (every row and level), chart.svg / chart.png (x: seconds, y: relative
// RMS error, both log; the Pareto front in red) and index.html with the table.
#pragma once

#include <string>
#include <vector>

#include "texkit/core/result.h"

namespace texkit {

struct PrefilterBenchOptions {
    std::string input;  // an environment map texconv reads; empty: the built-in sky
    int face_size = 64;
    int levels = 6;
    std::vector<int> samples{16, 64, 256, 1024, 4096};  // fixed K rows, each >= 1
    bool include_auto = true;  // also the library's per-level K (samples = 0)
    int directions = 200;      // texel centres per level (>= 1)
    int repeats = 3;           // timed runs per row (>= 1)
    int warmup = 1;            // untimed runs per row (>= 0)
    bool timing = true;        // false: one untimed run per row (the tests)
    int threads = 0;           // 0: all cores
};

struct PrefilterRow {
    std::string method;                                    // "importance" or "filtered"
    int samples = 0;                                       // K for every level; 0: auto
    std::vector<int> level_samples;                        // K used per level (levels > 0)
    std::vector<double> level_error;                       // relative RMS per level > 0
    double error = 0;                                      // RMS over the levels
    double seconds = 0, seconds_min = 0, seconds_max = 0;  // median, spread
    bool front = false;         // on the Pareto front of (seconds, error)
    std::string label() const;  // "filtered 256", "importance auto"
};

struct PrefilterBenchReport {
    std::string input;  // the file, or "built-in sky"
    int face_size = 0, levels = 0, directions = 0, threads = 0;
    std::vector<double> roughness;  // per level
    std::vector<PrefilterRow> rows;
};

// Measures every row (no files). Errors: InvalidArgument (bad options), the input's
// read errors.
Result<PrefilterBenchReport> measure_prefilter_bench(const PrefilterBenchOptions& options);
// Measures, then writes results.json, chart.svg/png and index.html into out_dir.
Result<PrefilterBenchReport> run_prefilter_bench(const PrefilterBenchOptions& options,
                                                 const std::string& out_dir);
std::string prefilter_bench_json(const PrefilterBenchReport& report);

}  // namespace texkit
