// texgen sat IN -o OUT.exr: an exact summed-area table (docs/sat-format.md), via
// texkit::make_sat_file.
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "common/cli.h"
#include "common/limits.h"
#include "common/scripting.h"
#include "subcommand.h"
#include "texkit/jobs/texture_files.h"

namespace {

struct SatArgs {
    std::string input, output;
    std::string colorspace;
    std::string nan = "refuse";
    std::string compression = "zip";
    int alpha_channel = -2;
    texkit::ReadLimits limits;  // --max-pixels / --max-memory (common/limits.h)
    bool json = false, quiet = false;
    int threads = 0;
};

int run_sat(const SatArgs& a) {
    const std::string prog = "texgen sat";
    texkit::MakeSatOptions opts;
    auto nan = texkit::parse_nan_policy(a.nan);
    if (!nan)
        return texkit_cli::report_error(
            prog, {texkit::ErrorCode::InvalidArgument,
                   "unknown --nan '" + a.nan + "' (refuse|black|neighbors)"});
    opts.nan = *nan;
    opts.colorspace = a.colorspace;
    opts.alpha_channel = a.alpha_channel;
    opts.write.compression = a.compression;
    opts.limits = a.limits;
    texkit::Executor exec(a.threads);
    auto result = texkit::make_sat_file(a.input, a.output, opts, exec);
    if (!result) return texkit_cli::report_error(prog, result.status());
    const auto& r = result.value();
    if (a.json) {
        nlohmann::json j = {{"status", "ok"},
                            {"input", a.input},
                            {"output", a.output},
                            {"size", {r.width, r.height}},
                            {"channels", r.channels},
                            {"offsets", r.offsets},
                            {"scales", r.scales},
                            {"colorspace", r.input_colorspace},
                            {"alpha_channel", r.alpha_channel},
                            {"nonfinite_repaired", r.nonfinite_repaired},
                            {"seconds", r.seconds}};
        std::cout << j.dump(2) << "\n";
    } else if (!a.quiet) {
        std::printf("wrote %s (%dx%d summed-area table, %d channels, %.2f s)\n",
                    a.output.c_str(), r.width, r.height, r.channels, r.seconds);
    }
    return texkit_cli::kExitOk;
}

std::function<int()> setup_sat(CLI::App& sub) {
    auto a = std::make_shared<SatArgs>();
    sub.add_option("input", a->input,
                   "Input image (PNG, JPEG, TIFF, OpenEXR, HDR, ...: the formats in "
                   "docs/security.md)")
        ->required();
    sub.add_option("-o,--output", a->output,
                   "Output .exr: 24-bit fixed-point block sums in UINT channels "
                   "(docs/sat-format.md); any box average is within 3e-8 of the range")
        ->required();
    sub.add_option("--colorspace", a->colorspace,
                   "Input colour space (default: the file's tag, else srgb for 8/16-bit, "
                   "linear for float); the table holds linear values");
    sub.add_option("--alpha-channel", a->alpha_channel,
                   "Alpha channel index, -1 for none (default: from the file); colour is "
                   "premultiplied by it");
    sub.add_option("--nan", a->nan, "Non-finite texels: refuse, black or neighbors");
    sub.add_option("--compression", a->compression,
                   "Lossless OpenEXR compression: zip, "
                   "zips, piz, rle, none");
    texkit_cli::add_limit_options(sub, &a->limits);
    texkit_cli::add_json_flag(sub, &a->json);  // errors too: one JSON object
    sub.add_flag("-q,--quiet", a->quiet, "No summary line");
    texkit_cli::add_threads_option(sub, &a->threads);
    return [a] { return run_sat(*a); };
}

const bool registered = texgen::register_subcommand(
    {"sat",
     "Build an exact summed-area table (box averages of any rectangle) as OpenEXR",
     setup_sat,
     21,
     {"texgen sat albedo.png -o albedo.sat.exr",
      "texgen sat scan.exr -o scan.sat.exr --nan black --json"}});

}  // namespace
