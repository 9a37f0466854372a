// texgen mipmap IN -o OUT: a tiled, mip-mapped texture (maketx's job), via
// texkit::make_mipmap_file.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "common/cli.h"
#include "common/format_choice.h"
#include "common/limits.h"
#include "common/scripting.h"
#include "subcommand.h"
#include "texkit/io/containers.h"
#include "texkit/jobs/texture.h"

namespace {

struct MipmapArgs {
    std::string input, output;
    std::string filter = "box";
    std::string wrap, swrap, twrap;
    std::string colorspace, output_colorspace;
    std::string nan = "refuse";
    std::string type = "auto";
    std::string compression = "zip";
    std::string tile = "64";
    float alpha_coverage = 0.f;
    int alpha_channel = -2;
    int max_levels = 0;
    texkit::ReadLimits limits;  // --max-pixels / --max-memory (common/limits.h)
    bool normal_map = false, levels_as_files = false, update = false, json = false;
    bool quiet = false;
    bool constant_detect = false, opaque_detect = false, mono_detect = false;
    std::string format, dds_header = "auto";  // KTX2/DDS outputs (docs/containers.md)
    std::string effort = "normal";            // block formats
    int zstd = 0;                             // KTX2 supercompression level
    bool report = false;                      // per-level error of block formats
    texkit_cli::AutoFormatBounds bounds;      // --format auto|auto-astc
    int threads = 0;
};

std::string filter_names() {
    std::string s;
    for (auto f : texkit::all_filters()) {
        if (!s.empty()) s += "|";
        s += std::string(texkit::to_string(f));
    }
    return s;
}

// Parses "64" or "64x32".
bool parse_tile(const std::string& s, int* w, int* h) {
    int a = 0, b = 0;
    char x = 0;
    const int n = std::sscanf(s.c_str(), "%d%c%d", &a, &x, &b);
    if (n == 1)
        b = a;
    else if (n != 3 || (x != 'x' && x != 'X'))
        return false;
    *w = a;
    *h = b;
    return a > 0 && b > 0;
}

texkit::Status to_options(const MipmapArgs& a, texkit::MakeTextureOptions* o) {
    using texkit::ErrorCode;
    if (auto s = texkit_cli::parse_filter_option(a.filter, &o->mip.filter); !s) return s;
    if (auto s = texkit_cli::parse_wrap_options(a.wrap, a.swrap, a.twrap, &o->mip.wrap_s,
                                                &o->mip.wrap_t);
        !s)
        return s;
    if (auto s = texkit_cli::parse_nan_option(a.nan, &o->nan); !s) return s;
    auto type = texkit::parse_pixel_type(a.type);
    if (!type)
        return {ErrorCode::InvalidArgument,
                "unknown --type '" + a.type + "' (auto|uint8|uint16|half|float)"};
    o->type = *type;
    if (!parse_tile(a.tile, &o->tile_width, &o->tile_height))
        return {ErrorCode::InvalidArgument, "bad --tile '" + a.tile + "' (N or WxH)"};
    if (a.alpha_coverage < 0.f || a.alpha_coverage >= 1.f)
        return {ErrorCode::InvalidArgument, "--alpha-coverage must be in (0, 1)"};
    o->mip.alpha_coverage_cutoff = a.alpha_coverage;
    o->mip.normal_map = a.normal_map;
    o->mip.max_levels = a.max_levels;
    o->colorspace = a.colorspace;
    o->output_colorspace = a.output_colorspace;
    o->compression = a.compression;
    o->levels_as_files = a.levels_as_files;
    o->update = a.update;
    o->alpha_channel = a.alpha_channel;
    o->limits = a.limits;
    o->constant_color_detect = a.constant_detect;
    o->opaque_detect = a.opaque_detect;
    o->monochrome_detect = a.mono_detect;
    o->container_format = a.format;
    o->dds_header = a.dds_header;
    o->effort = a.effort;
    o->zstd_level = a.zstd;
    o->min_psnr = a.bounds.min_psnr;
    o->max_error = a.bounds.max_error;
    o->max_angle_deg = a.bounds.max_angle;
    o->measure_error = a.report || a.json;
    return {};
}

// -v: every level's size, the colour spaces and types chosen, the time.
void print_verbose(const std::string& prog, const texkit::MakeTextureReport& r,
                   const texkit::Executor& exec) {
    std::string sizes;
    for (const auto& l : r.levels)
        sizes += " " + std::to_string(l.width) + "x" + std::to_string(l.height);
    texkit_cli::verbose_line(prog, std::to_string(r.levels.size()) + " levels:" + sizes);
    texkit_cli::verbose_line(
        prog,
        "colour " + r.input_colorspace + " -> " + r.output_colorspace + ", type " +
            std::string(texkit::to_string(r.type)) +
            (r.container_format.empty() ? "" : ", container format " + r.container_format) +
            ", alpha channel " + std::to_string(r.alpha_channel) +
            (r.constant_color ? ", constant colour: written as a constant tile" : "") +
            (r.dropped_alpha ? ", opaque: alpha dropped" : "") +
            (r.monochrome ? ", monochrome: one channel" : ""));
    texkit_cli::verbose_line(prog, "read + filter + write: " + std::to_string(r.seconds) +
                                       " s on " + std::to_string(exec.threads()) +
                                       " threads");
}

nlohmann::json report_json(const MipmapArgs& a, const texkit::MakeTextureOptions& opts,
                           const texkit::MakeTextureReport& r,
                           const texkit::Executor& exec) {
    nlohmann::json levels = nlohmann::json::array();
    for (const auto& l : r.levels) levels.push_back({l.width, l.height});
    nlohmann::json j = {
        {"status", r.skipped ? "up-to-date" : "ok"},
        {"input", a.input},
        {"outputs", r.outputs},
        {"levels", levels},
        {"filter", std::string(texkit::to_string(opts.mip.filter))},
        {"wrap",
         {std::string(texkit::to_string(opts.mip.wrap_s)),
          std::string(texkit::to_string(opts.mip.wrap_t))}},
        {"colorspace", {{"input", r.input_colorspace}, {"output", r.output_colorspace}}},
        {"type", std::string(texkit::to_string(r.type))},
        {"container_format", r.container_format},
        {"alpha_channel", r.alpha_channel},
        {"premultiplied_output", r.output_premultiplied},
        {"nonfinite_repaired", r.nonfinite_repaired},
        {"detected",
         {{"constant_color", r.constant_color},
          {"opaque", r.dropped_alpha},
          {"monochrome", r.monochrome}}},
        {"hash", r.hash},
        {"seconds", r.seconds},
        {"threads", exec.threads()},
        {"warnings", r.warnings}};
    if (!r.level_errors.empty()) {
        nlohmann::json errs = nlohmann::json::array();
        for (const auto& e : r.level_errors) {
            nlohmann::json le = {{"max_error", e.max_error}};
            // PSNR of an exact level is infinite: JSON null.
            le["psnr"] = std::isinf(e.psnr) ? nlohmann::json() : nlohmann::json(e.psnr);
            if (opts.mip.normal_map) {
                le["mean_angle_deg"] = e.mean_angle_deg;
                le["max_angle_deg"] = e.max_angle_deg;
            }
            errs.push_back(le);
        }
        j["effort"] = std::string(a.effort);
        j["level_errors"] = errs;
    }
    if (a.format == "auto" || a.format == "auto-astc")
        j["format_choice"] = texkit_cli::format_choice_json(
            a.format, a.bounds, r.container_format, r.format_trials, a.normal_map);
    return j;
}

// The one-line outcome (and with --report, a line per level).
void print_report(const MipmapArgs& a, const texkit::MakeTextureOptions& opts,
                  const texkit::MakeTextureReport& r) {
    for (size_t l = 0; a.report && l < r.level_errors.size(); ++l) {
        const auto& e = r.level_errors[l];
        std::printf("level %zu: PSNR %.2f dB, max error %.0f", l, e.psnr, e.max_error);
        if (opts.mip.normal_map)
            std::printf(", angle mean %.3f max %.2f deg", e.mean_angle_deg,
                        e.max_angle_deg);
        std::printf("\n");
    }
    if (r.skipped)
        std::printf("%s is up to date\n",
                    r.outputs.empty() ? a.output.c_str() : r.outputs[0].c_str());
    else
        std::printf("wrote %s (%zu levels, %dx%d, %.2f s)%s\n",
                    r.outputs.size() == 1 ? r.outputs[0].c_str()
                                          : (a.output + " (one file per level)").c_str(),
                    r.levels.size(), r.levels[0].width, r.levels[0].height, r.seconds,
                    r.format_trials.empty() ? "" : (" as " + r.container_format).c_str());
}

int run_mipmap(const MipmapArgs& a) {
    const std::string prog = "texgen mipmap";
    texkit::MakeTextureOptions opts;
    auto fail = [&](const texkit::Status& s) {
        if (a.json) {
            nlohmann::json j = {{"status", "error"},
                                {"code", std::string(texkit::to_string(s.code()))},
                                {"message", s.message()},
                                {"input", a.input}};
            std::cout << j.dump(2) << "\n";
        }
        return texkit_cli::report_error(prog, s);
    };
    if (auto s = to_options(a, &opts); !s) return fail(s);
    texkit::Executor exec(a.threads);
    texkit_cli::ProgressBar bar("mipmap", !a.quiet && !a.json);
    // One call: the library picks the tiled or the KTX2/DDS writer by the extension.
    auto result = texkit::make_mipmap_file(a.input, a.output, opts, exec, bar.callback());
    bar.finish();
    if (!result) return fail(result.status());
    const auto& r = result.value();
    for (const auto& w : r.warnings) texkit_cli::warn(prog, w);
    if (texkit_cli::verbose()) print_verbose(prog, r, exec);
    if (a.json)
        std::cout << report_json(a, opts, r, exec).dump(2) << "\n";
    else if (!a.quiet)
        print_report(a, opts, r);
    return texkit_cli::kExitOk;
}

// Filtering, wrap modes, colour spaces, alpha and normal maps, non-finite texels.
void add_filter_options(CLI::App& sub, MipmapArgs& a) {
    sub.add_option(
        "--filter", a.filter,
        "Downsampling filter: " + filter_names() +
            ". Default box: the exact area average of each 2x2 (polyphase 3-tap "
            "for odd sizes), mean-preserving, no ringing or negative HDR values, "
            "and what maketx uses; lanczos3/kaiser are sharper but ring");
    sub.add_option("--wrap", a.wrap,
                   "Wrap mode for both axes while filtering, recorded in the file for "
                   "renderers: black|clamp|repeat|mirror (default clamp)");
    sub.add_option("--swrap", a.swrap, "Horizontal wrap mode (overrides --wrap)");
    sub.add_option("--twrap", a.twrap, "Vertical wrap mode (overrides --wrap)");
    sub.add_option("--colorspace", a.colorspace,
                   "Input colour space: srgb|linear|data|gammaN or an $OCIO colour space. "
                   "Default: the file's tag, else srgb for 8/16-bit, linear for float");
    sub.add_option("--output-colorspace", a.output_colorspace,
                   "Colour space written (default: the input's)");
    sub.add_option("--alpha-channel", a.alpha_channel,
                   "Alpha channel index, -1 for none (default: from the file)");
    sub.add_option(
        "--alpha-coverage", a.alpha_coverage,
        "Alpha-test cutoff in (0,1): scale each level's alpha so the fraction of "
        "texels above the cutoff stays level 0's (foliage does not thin out)");
    sub.add_flag("--normal-map", a.normal_map,
                 "Input holds normals encoded 0.5n+0.5: decode, filter, renormalise, "
                 "re-encode; no colour conversion");
    sub.add_option(
        "--nan", a.nan,
        "Non-finite texels: refuse (error with count and first position), black, "
        "or neighbors (mean of the finite 8-neighbours in the same tile row)");
}

// The output's pixel type, compression, tiles, levels, --update and maketx's detection.
void add_output_options(CLI::App& sub, MipmapArgs& a) {
    sub.add_option("--type", a.type,
                   "Output pixel type: auto|uint8|uint16|half|float (auto: the input's; "
                   "8/16-bit become half in OpenEXR)");
    sub.add_option("--compression", a.compression,
                   "Output compression (zip, none, piz, dwaa, lzw, ...)");
    sub.add_option("--tile", a.tile, "Tile size N or WxH");
    sub.add_option("--max-levels", a.max_levels, "Stop after this many levels (0: to 1x1)");
    sub.add_flag("--levels-as-files", a.levels_as_files,
                 "Write each level as its own file NAME.mipN.EXT (for PNG/JPEG)");
    sub.add_flag("--update", a.update,
                 "Do nothing if OUT was made from the same input bytes with the same "
                 "options (texkit:hash metadata)");
    sub.add_flag("--constant-color-detect", a.constant_detect,
                 "An input of one value everywhere (exactly: decoded values) becomes a "
                 "tile-sized constant texture, as maketx writes it");
    sub.add_flag("--opaque-detect", a.opaque_detect,
                 "Drop an alpha channel (the last one) that is exactly 1 everywhere");
    sub.add_flag("--monochrome-detect", a.mono_detect,
                 "Write one channel (Y) when a 3-channel input has R = G = B everywhere");
}

// KTX2/DDS: the format (block formats, auto), effort, zstd, --report and the DDS header.
void add_container_options(CLI::App& sub, MipmapArgs& a) {
    sub.add_option("--format", a.format,
                   "KTX2/DDS outputs: auto|auto-astc|" + texkit::container_format_names() +
                       " (default: keeps the input's encoding: r8/r8-srgb for 1 "
                       "channel, rg8 or rgba8-srgb for 2, rgba8-srgb or rgba8 for 3/4, "
                       "rgba16f/rgba32f for half/float input; 3 channels get alpha 1). "
                       "auto: the BC format with the fewest bits per texel meeting "
                       "--min-psnr/--max-error/--max-angle, auto-astc: the same among "
                       "the ASTC block sizes (.ktx2)");
    texkit_cli::add_auto_format_options(sub, &a.bounds, true);
    sub.add_option("--effort", a.effort,
                   "Block formats (bc*): encoder effort fast|normal|max");
    sub.add_option("--zstd", a.zstd, "KTX2: Zstandard supercompression level (1-22)")
        ->check(CLI::Range(0, 22));
    sub.add_flag("--report", a.report,
                 "Block formats: print each level's PSNR and max error (normal maps: "
                 "angular error)");
    sub.add_option("--dds-header", a.dds_header,
                   "DDS header: auto (legacy for rgba8/rg8/r8, which OpenImageIO 2.4 "
                   "reads; DX10 for rgba8-srgb and float), dx10 or legacy");
}

std::function<int()> setup_mipmap(CLI::App& sub) {
    auto a = std::make_shared<MipmapArgs>();
    sub.add_option("input", a->input,
                   "Input image (PNG, JPEG, TIFF, OpenEXR, HDR, ...: the formats in "
                   "docs/security.md)")
        ->required();
    sub.add_option("-o,--output", a->output,
                   "Output texture: .exr or .tif (tiled, mip-mapped); other formats need "
                   "--levels-as-files")
        ->required();
    add_filter_options(sub, *a);
    add_output_options(sub, *a);
    texkit_cli::add_limit_options(sub, &a->limits);
    add_container_options(sub, *a);
    sub.add_flag("--json", a->json, "Print a JSON report on stdout");
    sub.add_flag("-q,--quiet", a->quiet, "No progress bar or summary line");
    texkit_cli::add_threads_option(sub, &a->threads);
    return [a] { return run_mipmap(*a); };
}

const bool registered = texgen::register_subcommand(
    {"mipmap",
     "Build a tiled, mip-mapped texture (like maketx)",
     setup_mipmap,
     10,
     {"texgen mipmap albedo.png -o albedo.tx.exr --filter lanczos3 --wrap repeat",
      "texgen mipmap albedo.png -o albedo.ktx2 --format rgba8-srgb",
      "texgen mipmap scan.exr -o scan.dds --format rgba16f --json"}});

}  // namespace
