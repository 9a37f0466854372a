// texbench chart SCENE -o DIR: every sampling method on one scene, error against cost,
// charted (texkit::run_chart; docs/methods.md).
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "common/cli.h"
#include "common/scripting.h"
#include "common/subcommand.h"
#include "engine/bench_chart.h"

namespace {

struct ChartArgs {
    std::string scene, output, size;
    int repeats = 3;
    int warmup = 1;
    int reference_spp = 512;
    std::string pixel_filter = "box";
    int threads = 0;
    bool json = false, quiet = false;
};

int run_chart_cmd(const ChartArgs& a) {
    const std::string prog = "texbench chart";
    texkit::ChartOptions opt;
    opt.repeats = a.repeats;
    opt.warmup = a.warmup;
    auto pf = texkit::parse_pixel_filter(a.pixel_filter);
    if (!pf)
        return texkit_cli::report_error(
            prog, {texkit::ErrorCode::InvalidArgument,
                   "--pixel-filter '" + a.pixel_filter + "' is not box or gaussian"});
    opt.pixel_filter = *pf;
    opt.threads = a.threads;
    opt.reference_spp = a.reference_spp;
    if (!a.size.empty()) {
        int w = 0, h = 0;
        char tail = 0;
        if (std::sscanf(a.size.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w < 1 || h < 1)
            return texkit_cli::report_error(
                prog, {texkit::ErrorCode::InvalidArgument,
                       "--size '" + a.size + "' is not WxH (e.g. 256x256)"});
        opt.width = w;
        opt.height = h;
    }
    texkit_cli::ProgressBar bar("chart", !a.quiet && !a.json);
    opt.progress = bar.callback();
    auto result = texkit::run_chart(a.scene, a.output, opt);
    bar.finish();
    if (!result) return texkit_cli::report_error(prog, result.status());
    const auto& r = result.value();
    if (a.json) {
        // The report results.json holds, plus the status every --json object carries.
        auto j = nlohmann::json::parse(texkit::chart_report_json(r));
        j["status"] = "ok";
        std::cout << j.dump(2) << "\n";
    } else if (!a.quiet) {
        int front = 0;
        for (const auto& e : r.entries) front += e.pareto;
        std::printf(
            "wrote %s/index.html (%zu configurations, %dx%d, %s reference, %d on the "
            "Pareto "
            "front, %.1f s)\n",
            a.output.c_str(), r.entries.size(), r.width, r.height, r.reference.c_str(),
            front, r.total_seconds);
    }
    return texkit_cli::kExitOk;
}

std::function<int()> setup_chart(CLI::App& sub) {
    auto a = std::make_shared<ChartArgs>();
    sub.add_option("scene", a->scene, "Scene file (JSON, e.g. samples/scenes/plane.json)")
        ->required();
    sub.add_option("-o,--output", a->output,
                   "Output directory (created): images, heat maps, results.csv/json, "
                   "chart.svg/png, index.html")
        ->required();
    sub.add_option("--repeats", a->repeats,
                   "Timing runs per method and thread count (median)")
        ->check(CLI::Range(1, 1000));
    sub.add_option("--warmup", a->warmup,
                   "Untimed runs per method and thread count before the timed ones")
        ->check(CLI::Range(0, 1000));
    sub.add_option("--pixel-filter", a->pixel_filter,
                   "The reference's pixel filter: box (the pixel square) or gaussian "
                   "(sigma 0.5 px; always supersampled)");
    sub.add_option("--size", a->size, "Output size WxH, overriding the scene's");
    sub.add_option("--reference-spp", a->reference_spp,
                   "Sub-rays per pixel of the supersampled reference (>= 512)")
        ->check(CLI::Range(512, 65536));
    texkit_cli::add_json_flag(sub, &a->json);  // errors too: one JSON object
    sub.add_flag("-q,--quiet", a->quiet, "No progress bar, no summary line");
    texkit_cli::add_threads_option(sub, &a->threads);
    return [a] { return run_chart_cmd(*a); };
}

const bool registered = texkit_cli::register_subcommand(
    {"chart",
     "Render a scene with every sampling method; chart error against time",
     setup_chart,
     10,
     {"texbench chart samples/scenes/plane.json -o out/chart-plane",
      "texbench chart samples/scenes/sphere.json -o out/chart-sphere --size 256x256 "
      "--repeats 1",
      "texbench chart samples/scenes/plane.json -o out/chart --json > figures.json"}});

}  // namespace
