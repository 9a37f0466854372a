// texbench encode IMAGES... -o DIR: texkit's block encoders at every format and effort,
// error against time, charted (texkit::run_encode_bench; docs/containers.md).
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "common/cli.h"
#include "common/scripting.h"
#include "common/subcommand.h"
#include "engine/bench_encode.h"

namespace {

struct EncodeArgs {
    std::vector<std::string> images, formats, efforts{"fast", "normal", "max"};
    std::string output, anchors = "../shared/anchors";
    bool no_peers = false;
    int repeats = 1;
    int threads = 0;
    bool normal_map = false, json = false, quiet = false;
};

int run_encode_cmd(const EncodeArgs& a) {
    const std::string prog = "texbench encode";
    texkit::EncodeBenchOptions opt;
    opt.formats = a.formats;
    opt.efforts.clear();
    for (const std::string& e : a.efforts) {
        const auto eff = texkit::compress::parse_effort(e);
        if (!eff)
            return texkit_cli::report_error(
                prog, {texkit::ErrorCode::InvalidArgument,
                       "--effort '" + e + "' is not fast, normal or max"});
        opt.efforts.push_back(*eff);
    }
    opt.normal_map = a.normal_map;
    opt.repeats = a.repeats;
    opt.threads = a.threads;
    opt.peers = !a.no_peers;
    opt.anchors_dir = a.anchors;
    auto result = texkit::run_encode_bench(a.images, a.output, opt);
    if (!result) return texkit_cli::report_error(prog, result.status());
    const auto& r = result.value();
    if (a.json) {
        std::cout << texkit::encode_bench_json(r) << "\n";
    } else if (!a.quiet) {
        size_t run = 0;
        for (const auto& row : r.rows) run += row.skipped.empty();
        std::printf("wrote %s/index.html (%zu images, %zu rows measured, %zu skipped)\n",
                    a.output.c_str(), r.images.size(), run, r.rows.size() - run);
    }
    return texkit_cli::kExitOk;
}

std::function<int()> setup_encode(CLI::App& sub) {
    auto a = std::make_shared<EncodeArgs>();
    sub.add_option("images", a->images,
                   "Input images (8-bit, values taken as stored; or float EXR/HDR, "
                   "measured in the HDR formats with a tone-mapped error)")
        ->required();
    sub.add_option("-o,--output", a->output,
                   "Output directory (created): results.json, index.html, and per image "
                   "STEM/chart.svg and chart.png")
        ->required();
    sub.add_option("--formats", a->formats,
                   "Block formats to measure (default: bc1/bc1a, bc3, bc7, astc-4x4, "
                   "astc-6x6, astc-8x8; bc4 for grey; bc5, bc7 and ASTC for normal maps)")
        ->delimiter(',');
    sub.add_option("--efforts", a->efforts, "Efforts to measure (fast,normal,max)")
        ->delimiter(',');
    sub.add_flag("--normal-map", a->normal_map,
                 "The images hold normals 0.5n+0.5: chart the mean angular error");
    sub.add_option("--repeats", a->repeats, "Timed encodes per row (the minimum is kept)")
        ->check(CLI::Range(1, 1000));
    sub.add_option("--anchors", a->anchors,
                   "Directory of the peer build of bc7enc (rgbcx and bc7enc rows)");
    sub.add_flag("--no-peers", a->no_peers,
                 "Skip rgbcx, bc7enc, nvcompress and astcenc (their rows say so)");
    texkit_cli::add_json_flag(sub, &a->json);
    sub.add_flag("-q,--quiet", a->quiet, "No summary line");
    texkit_cli::add_threads_option(sub, &a->threads);
    return [a] { return run_encode_cmd(*a); };
}

const bool registered = texkit_cli::register_subcommand(
    {"encode",
     "Block encoders at every format and effort: error against time, charted",
     setup_encode,
     40,
     {"texbench encode photo.png -o out/encode",
      "texbench encode normal.png --normal-map --formats bc5,bc7 -o out/encode-normal",
      "texbench encode a.png b.png --efforts normal --json > encode.json"}});

}  // namespace
