// texgen brdf-lut -o lut.exr: the split-sum DFG table (texkit::make_brdf_lut_file,
// texkit/envmap/prefilter.h).
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "common/cli.h"
#include "common/scripting.h"
#include "subcommand.h"
#include "texkit/jobs/envmap_prefilter.h"

namespace {

struct BrdfLutArgs {
    std::string output;
    int size = 128, samples = 16384;
    bool multiscatter = false, json = false, quiet = false;
    int threads = 0;
};

int run_brdf_lut(const BrdfLutArgs& a) {
    const std::string prog = "texgen brdf-lut";
    texkit::BrdfLutOptions o;
    o.size = a.size;
    o.samples = a.samples;
    o.height_correlated = a.multiscatter;
    texkit::Executor exec(a.threads);
    if (texkit::Status s = texkit::make_brdf_lut_file(a.output, o, exec); !s)
        return texkit_cli::report_error(prog, s);
    const char* vis = a.multiscatter ? "height-correlated" : "schlick-ggx";
    if (a.json) {
        const nlohmann::json j = {{"status", "ok"},    {"output", a.output},
                                  {"size", a.size},    {"samples", a.samples},
                                  {"visibility", vis}, {"channels", {"R", "G"}}};
        std::printf("%s\n", j.dump(2).c_str());
    } else if (!a.quiet) {
        std::printf("wrote %s (%dx%d DFG table, R = scale, G = bias, %s)\n",
                    a.output.c_str(), a.size, a.size, vis);
    }
    return texkit_cli::kExitOk;
}

std::function<int()> setup_brdf_lut(CLI::App& sub) {
    auto a = std::make_shared<BrdfLutArgs>();
    sub.add_option(
           "-o,--output", a->output,
           "Output .exr (float; also .tif, .hdr): R = scale, G = bias of F0; column "
           "x at n.v = (x+0.5)/N, row y (0 = first row) at roughness (y+0.5)/N")
        ->required();
    sub.add_option("--size", a->size, "Table size N (N x N)");
    sub.add_option("--samples", a->samples,
                   "Samples per texel: the midpoints of a sqrt(N) x sqrt(N) grid over the "
                   "half vector");
    sub.add_flag("--multiscatter", a->multiscatter,
                 "Filament's height-correlated Smith visibility (R + G is then the "
                 "single-scattering albedo for energy compensation) instead of Karis's "
                 "Schlick-GGX with k = alpha/2");
    texkit_cli::add_json_flag(sub, &a->json);  // errors too: one JSON object
    sub.add_flag("-q,--quiet", a->quiet, "No summary line");
    texkit_cli::add_threads_option(sub, &a->threads);
    return [a] { return run_brdf_lut(*a); };
}

const bool registered = texgen::register_subcommand(
    {"brdf-lut",
     "Build the split-sum BRDF (DFG) lookup table for image-based lighting",
     setup_brdf_lut,
     45,
     {"texgen brdf-lut -o dfg.exr",
      "texgen brdf-lut -o dfg.exr --size 256 --multiscatter"}});

}  // namespace
