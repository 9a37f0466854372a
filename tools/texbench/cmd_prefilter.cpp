// texbench prefilter [ENV] -o DIR: the GGX radiance prefilter at several sample counts,
// with and without filtered importance sampling, its error against brute-force
// quadrature against its time, charted (texkit::run_prefilter_bench; docs/envmap.md).
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "common/cli.h"
#include "common/scripting.h"
#include "common/subcommand.h"
#include "engine/bench_prefilter.h"

namespace {

struct PrefilterArgs {
    texkit::PrefilterBenchOptions options;
    std::string output;
    bool no_auto = false, json = false, quiet = false;
};

int run_prefilter_cmd(PrefilterArgs a) {
    const std::string prog = "texbench prefilter";
    a.options.include_auto = !a.no_auto;
    auto result = texkit::run_prefilter_bench(a.options, a.output);
    if (!result) return texkit_cli::report_error(prog, result.status());
    const auto& r = result.value();
    if (a.json) {
        std::cout << texkit::prefilter_bench_json(r) << "\n";
    } else if (!a.quiet) {
        std::printf("%-18s %12s %12s\n", "row", "error", "seconds");
        for (const auto& row : r.rows)
            std::printf("%-18s %12.3e %12.4f%s\n", row.label().c_str(), row.error,
                        row.seconds, row.front ? "  front" : "");
        std::printf("wrote %s/index.html\n", a.output.c_str());
    }
    return texkit_cli::kExitOk;
}

std::function<int()> setup_prefilter(CLI::App& sub) {
    auto a = std::make_shared<PrefilterArgs>();
    texkit::PrefilterBenchOptions& o = a->options;
    sub.add_option("input", o.input,
                   "Environment map (any layout texconv reads); default: a built-in sky "
                   "with a small bright sun");
    sub.add_option("-o,--output", a->output,
                   "Output directory (created): results.json, chart.svg/png, index.html")
        ->required();
    sub.add_option("--face-size", o.face_size, "Face size of level 0");
    sub.add_option("--levels", o.levels, "Mip levels (roughness i/(L-1))");
    sub.add_option("--samples", o.samples, "Fixed sample counts to measure")
        ->delimiter(',');
    sub.add_flag("--no-auto", a->no_auto, "Leave out the per-level automatic count");
    sub.add_option("--directions", o.directions,
                   "Texel centres per level compared with brute force");
    sub.add_option("--repeats", o.repeats, "Timed runs per row (the median is charted)")
        ->check(CLI::Range(1, 1000));
    sub.add_option("--warmup", o.warmup, "Untimed runs per row before the timed ones")
        ->check(CLI::Range(0, 1000));
    texkit_cli::add_json_flag(sub, &a->json);
    sub.add_flag("-q,--quiet", a->quiet, "No table");
    texkit_cli::add_threads_option(sub, &o.threads);
    return [a] { return run_prefilter_cmd(*a); };
}

const bool registered = texkit_cli::register_subcommand(
    {"prefilter",
     "GGX radiance prefilter: error against brute force vs time, per sample count",
     setup_prefilter,
     50,
     {"texbench prefilter -o out/prefilter",
      "texbench prefilter sky.hdr --face-size 128 --samples 64,256,1024 -o out/pf"}});

}  // namespace
