// texgen ripmap IN -o OUT.exr: every (W/2^i) x (H/2^j) level in one tiled OpenEXR
// (RIPMAP_LEVELS), via texkit::make_ripmap_file.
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

struct RipmapArgs {
    std::string input, output;
    std::string filter = "box";
    std::string wrap, swrap, twrap;
    std::string colorspace;
    std::string nan = "refuse";
    std::string type = "half";
    std::string compression = "zip";
    int tile = 64;
    int max_aniso = 0;
    float alpha_coverage = 0.f;
    int alpha_channel = -2;
    texkit::ReadLimits limits;  // --max-pixels / --max-memory (common/limits.h)
    bool normal_map = false, json = false, quiet = false;
    int threads = 0;
};

texkit::Status to_options(const RipmapArgs& a, texkit::MakeRipmapOptions* o) {
    using texkit::ErrorCode;
    if (auto s = texkit_cli::parse_filter_option(a.filter, &o->rip.mip.filter); !s)
        return s;
    if (auto s = texkit_cli::parse_wrap_options(a.wrap, a.swrap, a.twrap,
                                                &o->rip.mip.wrap_s, &o->rip.mip.wrap_t);
        !s)
        return s;
    if (auto s = texkit_cli::parse_nan_option(a.nan, &o->nan); !s) return s;
    auto type = texkit::parse_pixel_type(a.type);
    if (!type || (*type != texkit::PixelType::Half && *type != texkit::PixelType::Float))
        return {
            ErrorCode::InvalidArgument,
            "--type must be half or float for an OpenEXR rip-map, not '" + a.type + "'"};
    o->write.type = *type;
    if (a.max_aniso < 0) return {ErrorCode::InvalidArgument, "--max-aniso must be >= 1"};
    if (a.alpha_coverage < 0.f || a.alpha_coverage >= 1.f)
        return {ErrorCode::InvalidArgument, "--alpha-coverage must be in (0, 1)"};
    if (a.tile < 1 || a.tile > 4096)
        return {ErrorCode::InvalidArgument, "--tile must be 1..4096"};
    o->rip.max_aniso = a.max_aniso;
    o->rip.mip.alpha_coverage_cutoff = a.alpha_coverage;
    o->rip.mip.normal_map = a.normal_map;
    o->colorspace = a.colorspace;
    o->alpha_channel = a.alpha_channel;
    o->write.compression = a.compression;
    o->write.tile = a.tile;
    o->limits = a.limits;
    return {};
}

int run_ripmap(const RipmapArgs& a) {
    const std::string prog = "texgen ripmap";
    texkit::MakeRipmapOptions opts;
    if (auto s = to_options(a, &opts); !s) return texkit_cli::report_error(prog, s);
    texkit::Executor exec(a.threads);
    auto result = texkit::make_ripmap_file(a.input, a.output, opts, exec);
    if (!result) return texkit_cli::report_error(prog, result.status());
    const auto& r = result.value();
    if (a.json) {
        nlohmann::json j = {{"status", "ok"},
                            {"input", a.input},
                            {"output", a.output},
                            {"size", {r.width, r.height}},
                            {"channels", r.channels},
                            {"levels", {r.levels_x, r.levels_y}},
                            {"levels_kept", r.levels_kept},
                            {"max_aniso", a.max_aniso},
                            {"texels", r.texels},
                            {"filter", std::string(texkit::to_string(opts.rip.mip.filter))},
                            {"colorspace", r.input_colorspace},
                            {"alpha_channel", r.alpha_channel},
                            {"nonfinite_repaired", r.nonfinite_repaired},
                            {"seconds", r.seconds}};
        std::cout << j.dump(2) << "\n";
    } else if (!a.quiet) {
        std::printf("wrote %s (%dx%d rip-map levels, %d kept, %.2fx level 0, %.2f s)\n",
                    a.output.c_str(), r.levels_x, r.levels_y, r.levels_kept,
                    double(r.texels) / (double(r.width) * r.height), r.seconds);
    }
    return texkit_cli::kExitOk;
}

std::function<int()> setup_ripmap(CLI::App& sub) {
    auto a = std::make_shared<RipmapArgs>();
    sub.add_option("input", a->input,
                   "Input image (PNG, JPEG, TIFF, OpenEXR, HDR, ...: the formats in "
                   "docs/security.md)")
        ->required();
    sub.add_option("-o,--output", a->output,
                   "Output .exr: tiled OpenEXR with RIPMAP_LEVELS, linear, premultiplied")
        ->required();
    sub.add_option("--filter", a->filter,
                   "Filter per axis (box, tent, mitchell, catmull-rom, bspline, lanczos3, "
                   "kaiser); default box, the exact area average");
    sub.add_option("--wrap", a->wrap, "Wrap mode for both axes: black|clamp|repeat|mirror");
    sub.add_option("--swrap", a->swrap, "Horizontal wrap mode (overrides --wrap)");
    sub.add_option("--twrap", a->twrap, "Vertical wrap mode (overrides --wrap)");
    sub.add_option("--max-aniso", a->max_aniso,
                   "Keep only the levels with |i - j| <= log2 N (0: all levels, ~4x the "
                   "texels of level 0; N = 1 is a mip chain)");
    sub.add_option("--colorspace", a->colorspace,
                   "Input colour space (default: the file's tag, else srgb for 8/16-bit, "
                   "linear for float); the output is always linear");
    sub.add_option("--alpha-channel", a->alpha_channel,
                   "Alpha channel index, -1 for none (default: from the file)");
    sub.add_option("--alpha-coverage", a->alpha_coverage,
                   "Alpha-test cutoff in (0,1): keep each level's coverage");
    sub.add_flag("--normal-map", a->normal_map,
                 "Input holds normals encoded 0.5n+0.5: decode, filter, renormalise, "
                 "re-encode");
    sub.add_option("--nan", a->nan, "Non-finite texels: refuse, black or neighbors");
    sub.add_option("--type", a->type, "Output pixel type: half|float");
    sub.add_option("--compression", a->compression,
                   "OpenEXR compression: zip, zips, piz, rle, none, pxr24, b44, dwaa...");
    sub.add_option("--tile", a->tile, "Tile size");
    texkit_cli::add_limit_options(sub, &a->limits);
    texkit_cli::add_json_flag(sub, &a->json);  // errors too: one JSON object
    sub.add_flag("-q,--quiet", a->quiet, "No summary line");
    texkit_cli::add_threads_option(sub, &a->threads);
    return [a] { return run_ripmap(*a); };
}

const bool registered = texgen::register_subcommand(
    {"ripmap",
     "Build a rip-map (all W/2^i x H/2^j levels) as a tiled OpenEXR",
     setup_ripmap,
     20,
     {"texgen ripmap floor.png -o floor.rip.exr",
      "texgen ripmap floor.png -o floor.rip.exr --filter lanczos3 --wrap repeat --json"}});

}  // namespace
