// texconv: converts environment maps between lat-long, cube (faces, strips, crosses,
// multi-subimage files), light-probe, mirror-ball and octahedral layouts, and makes
// prefiltered lighting. All the work is texkit::make_envmap_file /
// make_prefiltered_envmap_file; this file parses flags and reports (main.cpp is the
// program, and texgen batch runs texconv jobs through run_in_process).
#include "texconv_app.h"

#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "common/cli.h"
#include "common/format_choice.h"
#include "common/limits.h"
#include "common/scripting.h"
#include "texkit/envmap/envmap.h"
#include "texkit/io/io.h"
#include "texkit/jobs/envmap_io.h"
#include "texkit/jobs/envmap_prefilter.h"
#include "texkit/mip/mipmap.h"

namespace {

const char* kProg = "texconv";

struct Args {
    std::string input, output;
    std::string to;
    std::string from_layout, layout;
    std::string face_size = "auto", width = "auto", size = "auto";
    std::string up = "y";
    bool flip = false;
    double rotate = 0;
    bool report = false, json = false, quiet = false, mipmap = false;
    std::string colorspace, nan = "refuse", type = "auto", compression;
    std::string format, dds_header = "auto";  // .ktx2/.dds cube outputs
    std::string effort = "normal";            // block formats
    int zstd = 0;                             // KTX2 supercompression level
    texkit_cli::AutoFormatBounds bounds;      // --format auto|auto-astc
    int threads = 0;
    int min_samples = 2, max_aniso = 45;
    // --prefilter radiance|irradiance|sh9 (texkit/jobs/envmap_prefilter.h)
    std::string prefilter, roughness_map = "linear";
    int levels = 0, samples = 0;
    double sample_error = 0.005;
    texkit::ReadLimits limits;  // --max-pixels / --max-memory (common/limits.h)
};

// One line on stderr, and with --json one JSON object on stdout (report_error).
int usage_error(const std::string& msg) {
    return texkit_cli::report_error(
        kProg, {texkit::ErrorCode::InvalidArgument, msg + " (see --help)"});
}

// "auto" -> 0; a positive integer -> itself; anything else -> -1.
int parse_size(const std::string& s) {
    if (s == "auto" || s.empty()) return 0;
    try {
        size_t used = 0;
        const long v = std::stol(s, &used);
        if (used != s.size() || v < 1 || v > texkit::kMaxImageDimension) return -1;
        return int(v);
    } catch (...) {
        return -1;
    }
}

nlohmann::json stats_json(const texkit::EnvMapStats& s) {
    return {{"projection", std::string(texkit::to_string(s.projection))},
            {"width", s.width},
            {"height", s.height},
            {"planes", s.planes},
            {"texels", s.texels},
            {"total_solid_angle", s.total_solid_angle},
            {"min_texel_solid_angle", s.min_texel_solid_angle},
            {"max_texel_solid_angle", s.max_texel_solid_angle},
            {"distortion", s.distortion}};
}

void print_stats(const char* label, const texkit::EnvMapStats& s,
                 const std::string& layout) {
    std::printf(
        "%s %s (%s), %d x %dx%d: %zu texels, solid angle %.6f sr, texel solid angle "
        "min %.4g max %.4g sr, distortion max/min %.4g\n",
        label, std::string(texkit::to_string(s.projection)).c_str(), layout.c_str(),
        s.planes, s.width, s.height, s.texels, s.total_solid_angle, s.min_texel_solid_angle,
        s.max_texel_solid_angle, s.distortion);
}

// --up/--flip/--rotate into the orientation; 0 or the usage-error exit code.
int parse_orientation(const Args& a, texkit::EnvOrientation* o) {
    if (a.up == "y" || a.up == "Y")
        o->up = texkit::UpAxis::Y;
    else if (a.up == "z" || a.up == "Z")
        o->up = texkit::UpAxis::Z;
    else
        return usage_error("--up: expected y or z, got '" + a.up + "'");
    o->flip = a.flip;
    o->rotate_degrees = a.rotate;
    return 0;
}

// --to, --from-layout, --layout, --format and --dds-header into the job; 0 or the
// usage-error exit code.
int parse_layouts(const Args& a, texkit::EnvConvertJob* job) {
    using namespace texkit;
    const auto to = parse_env_projection(a.to);
    if (!to)
        return usage_error("--to: unknown projection '" + a.to +
                           "' (cube, latlong, lightprobe, mirrorball, octahedral)");
    job->to = *to;
    if (!a.from_layout.empty()) {
        job->from_layout = parse_env_layout(a.from_layout);
        if (!job->from_layout)
            return usage_error("--from-layout: unknown layout '" + a.from_layout + "' (" +
                               env_layout_names() + ")");
    }
    // A .ktx2/.dds output is itself the cube layout ("--layout cube" or none).
    const bool container = container_kind_for_path(a.output).has_value();
    if (container && !a.layout.empty() && a.layout != "cube")
        return usage_error("--layout " + a.layout +
                           ": a .ktx2/.dds output holds the cube "
                           "itself (use --layout cube or no --layout)");
    if (!container && a.layout == "cube")
        return usage_error("--layout cube needs a .ktx2 or .dds output");
    const bool auto_format = a.format == "auto" || a.format == "auto-astc";
    if (auto_format) {
        if (!container) return usage_error("--format applies to .ktx2/.dds outputs only");
        job->container.auto_family =
            a.format == "auto" ? compress::FormatFamily::BC : compress::FormatFamily::ASTC;
        job->container.bound = {a.bounds.min_psnr, a.bounds.max_error, 0};
        if (job->container.bound.empty())
            return usage_error("--format " + a.format +
                               " needs a bound: --min-psnr DB or --max-error E");
    } else if (!a.format.empty()) {
        job->container.format = parse_container_format(a.format);
        if (!job->container.format)
            return usage_error("--format: unknown format '" + a.format + "' (" +
                               container_format_names() + ")");
        if (!container) return usage_error("--format applies to .ktx2/.dds outputs only");
    }
    if (auto h = parse_dds_header(a.dds_header))
        job->container.dds_header = *h;
    else
        return usage_error("--dds-header: expected auto, dx10 or legacy, got '" +
                           a.dds_header + "'");
    if (auto e = texkit::compress::parse_effort(a.effort))
        job->container.effort = *e;
    else
        return usage_error("--effort: expected fast, normal or max, got '" + a.effort +
                           "'");
    if (a.zstd != 0 && container_kind_for_path(a.output) != ContainerKind::KTX2)
        return usage_error("--zstd applies to .ktx2 outputs only");
    job->container.zstd_level = a.zstd;
    if (!a.layout.empty() && !container) {
        job->layout = parse_env_layout(a.layout);
        if (!job->layout)
            return usage_error("--layout: unknown layout '" + a.layout + "' (" +
                               env_layout_names() + ")");
        if (projection_of(*job->layout) != job->to)
            return usage_error("--layout " + a.layout + " does not hold a " + a.to +
                               " map");
    }
    return 0;
}

const char* size_flag(texkit::EnvProjection to) {
    return to == texkit::EnvProjection::Cube      ? "--face-size"
           : to == texkit::EnvProjection::LatLong ? "--width"
                                                  : "--size";
}

// The remaining flags into the conversion job; 0 or the usage-error exit code.
int parse_conversion(const Args& a, texkit::EnvConvertJob* job) {
    using namespace texkit;
    job->input = a.input;
    job->output = a.output;
    if (int rc = parse_layouts(a, job)) return rc;
    const std::string& size_opt = job->to == EnvProjection::Cube      ? a.face_size
                                  : job->to == EnvProjection::LatLong ? a.width
                                                                      : a.size;
    job->size_pow2 = size_opt == "auto-pow2";
    job->size = job->size_pow2 ? 0 : parse_size(size_opt);
    if (job->size < 0)
        return usage_error(std::string(size_flag(job->to)) +
                           ": expected a positive integer, auto or auto-pow2, got '" +
                           size_opt + "'");
    if (job->to == EnvProjection::LatLong && job->size % 2 != 0)
        return usage_error("--width must be even (lat-long maps are 2:1), got " + size_opt);
    if (int rc = parse_orientation(a, &job->convert.orientation)) return rc;
    job->convert.min_samples = a.min_samples;
    job->convert.max_aniso = a.max_aniso;
    job->colorspace = a.colorspace;
    const auto nan = parse_nan_policy(a.nan);
    if (!nan)
        return usage_error("--nan: expected refuse, black or neighbors, got '" + a.nan +
                           "'");
    job->nan = *nan;
    const auto type = parse_pixel_type(a.type);
    if (!type) return usage_error("--type: unknown pixel type '" + a.type + "'");
    job->type = *type;
    job->compression = a.compression;
    job->mipmap = a.mipmap;
    job->limits = a.limits;
    job->dry_run = a.output.empty();
    job->report = a.report || a.json;
    if (job->dry_run && !a.report && !a.json)
        return usage_error("no output: give -o OUT (or --report to only report)");
    return 0;
}

void print_conversion(const Args& a, const texkit::EnvConvertJob& job,
                      const texkit::EnvJobResult& r) {
    using namespace texkit;
    const bool container = container_kind_for_path(a.output).has_value();
    const char* size_name = size_flag(job.to);
    for (const std::string& w : r.warnings) texkit_cli::warn(kProg, w);
    texkit_cli::verbose_line(kProg, "input " + std::string(to_string(r.input.layout)) +
                                        " " + std::to_string(r.input.info.width) + "x" +
                                        std::to_string(r.input.info.height) + " -> " +
                                        a.to + " size " + std::to_string(r.size) + " (" +
                                        size_name + ")");
    if (a.json) {
        nlohmann::json j;
        j["status"] = "ok";
        j["input"] = stats_json(r.report.input);
        j["input"]["layout"] = std::string(to_string(r.input.layout));
        j["input"]["files"] = r.input.paths;
        j["output"] = stats_json(r.report.output);
        j["output"]["layout"] = container ? "cube" : std::string(to_string(r.layout));
        j["output"]["files"] = r.outputs;
        j["size"] = r.size;
        j["output_texels_fillable"] = r.report.output_texels_fillable;
        j["fillable_fraction"] = r.report.fillable_fraction;
        j["nonfinite_repaired"] = r.nonfinite_repaired;
        j["warnings"] = r.warnings;
        if (!r.container_format.empty()) j["container_format"] = r.container_format;
        if (a.format == "auto" || a.format == "auto-astc")
            j["format_choice"] = texkit_cli::format_choice_json(
                a.format, a.bounds, r.container_format, r.format_trials, false);
        std::printf("%s\n", j.dump(2).c_str());
    } else if (a.report) {
        print_stats("input: ", r.report.input, std::string(to_string(r.input.layout)));
        print_stats("output:", r.report.output, std::string(to_string(r.layout)));
        std::printf(
            "fillable: %zu of %zu output texels (%.1f%%) are at least as large as the "
            "input "
            "texel in their direction\n",
            r.report.output_texels_fillable, r.report.output.texels,
            100.0 * r.report.fillable_fraction);
    }
    if (!a.quiet && !a.json && !job.dry_run) {
        std::printf(
            "%s: wrote %s (%s, %s %d)%s%s\n", kProg,
            r.outputs.size() == 6 ? face_file_path(a.output, 0).c_str() : a.output.c_str(),
            container ? "cube" : std::string(to_string(r.layout)).c_str(), size_name,
            r.size, r.outputs.size() == 6 ? " and 5 more faces" : "",
            job.container.auto_family ? (" as " + r.container_format).c_str() : "");
    }
}

int run_conversion(const Args& a) {
    texkit::EnvConvertJob job;
    if (int rc = parse_conversion(a, &job)) return rc;
    texkit::Executor exec(a.threads);
    auto res = texkit::make_envmap_file(job, exec);
    if (!res) return texkit_cli::report_error(kProg, res.status());
    print_conversion(a, job, res.value());
    return texkit_cli::kExitOk;
}

// --prefilter: the flags into texkit::EnvPrefilterJob; 0 or the usage-error exit code.
int parse_prefilter(const Args& a, texkit::EnvPrefilterJob* job) {
    using namespace texkit;
    const auto kind = parse_prefilter_kind(a.prefilter);
    if (!kind)
        return usage_error("--prefilter: expected radiance, irradiance or sh9, got '" +
                           a.prefilter + "'");
    job->kind = *kind;
    if (!a.to.empty() && a.to != "cube")
        return usage_error("--prefilter makes cube maps (or SH); --to " + a.to +
                           " does not apply");
    if (a.output.empty()) return usage_error("--prefilter needs -o OUT");
    job->input = a.input;
    job->output = a.output;
    if (!a.from_layout.empty()) {
        job->from_layout = parse_env_layout(a.from_layout);
        if (!job->from_layout)
            return usage_error("--from-layout: unknown layout '" + a.from_layout + "' (" +
                               env_layout_names() + ")");
    }
    if (!a.layout.empty() && a.layout != "cube") {
        job->layout = parse_env_layout(a.layout);
        if (!job->layout)
            return usage_error("--layout: unknown layout '" + a.layout + "' (" +
                               env_layout_names() + ")");
    }
    if (!a.format.empty()) {
        job->format = parse_container_format(a.format);
        if (!job->format)
            return usage_error("--format: expected rgba16f or rgba32f, got '" + a.format +
                               "'");
    }
    if (auto h = parse_dds_header(a.dds_header))
        job->dds_header = *h;
    else
        return usage_error("--dds-header: expected auto, dx10 or legacy, got '" +
                           a.dds_header + "'");
    const int size = parse_size(a.face_size);
    if (size < 0)
        return usage_error("--face-size: expected a positive integer or auto, got '" +
                           a.face_size + "'");
    job->radiance.face_size = size;
    if (size > 0) job->irradiance.face_size = size;
    if (a.levels < 0) return usage_error("--levels: expected a positive integer");
    job->radiance.levels = a.levels;
    if (a.samples < 0) return usage_error("--samples: expected a positive integer");
    if (!(a.sample_error > 0 && a.sample_error < 1))
        return usage_error(
            "--sample-error: expected a relative error in (0, 1), e.g. 0.01");
    job->radiance.samples = a.samples;
    job->radiance.target_error = a.sample_error;
    const auto rm = parse_roughness_map(a.roughness_map);
    if (!rm)
        return usage_error("--roughness-map: expected linear or filament, got '" +
                           a.roughness_map + "'");
    job->radiance.roughness_map = *rm;
    if (int rc = parse_orientation(a, &job->orientation)) return rc;
    job->colorspace = a.colorspace;
    const auto nan = parse_nan_policy(a.nan);
    if (!nan)
        return usage_error("--nan: expected refuse, black or neighbors, got '" + a.nan +
                           "'");
    job->nan = *nan;
    job->limits = a.limits;
    return 0;
}

int run_prefilter(const Args& a) {
    texkit::EnvPrefilterJob job;
    if (int rc = parse_prefilter(a, &job)) return rc;
    texkit::Executor exec(a.threads);
    auto res = texkit::make_prefiltered_envmap_file(job, exec);
    if (!res) return texkit_cli::report_error(kProg, res.status());
    const texkit::EnvPrefilterResult& r = res.value();
    if (a.json) {
        nlohmann::json j = {{"status", "ok"},
                            {"prefilter", a.prefilter},
                            {"input", r.input.paths},
                            {"outputs", r.outputs},
                            {"nonfinite_repaired", r.nonfinite_repaired}};
        if (job.kind != texkit::PrefilterKind::Sh9) j["face_size"] = r.face_size;
        if (job.kind == texkit::PrefilterKind::Radiance) {
            j["levels"] = r.roughness.size();
            j["roughness"] = r.roughness;
            j["roughness_map"] = a.roughness_map;
            j["samples"] = r.samples;
        }
        if (job.kind == texkit::PrefilterKind::Sh9) {
            nlohmann::json c = nlohmann::json::array();
            for (const auto& k : r.sh.coefficients) c.push_back({k[0], k[1], k[2]});
            j["coefficients"] = c;
        }
        std::printf("%s\n", j.dump(2).c_str());
    } else if (!a.quiet) {
        std::printf("%s: wrote %s (%s", kProg,
                    r.outputs.size() == 6 ? (r.outputs[0] + " and 5 more faces").c_str()
                                          : a.output.c_str(),
                    a.prefilter.c_str());
        if (job.kind != texkit::PrefilterKind::Sh9)
            std::printf(", face size %d", r.face_size);
        if (job.kind == texkit::PrefilterKind::Radiance)
            std::printf(", %zu levels", r.roughness.size());
        std::printf(")\n");
    }
    return texkit_cli::kExitOk;
}

int run(const Args& a) {
    if (const std::string why = texkit_cli::max_angle_refusal(a.bounds); !why.empty())
        return usage_error(why);
    if (!a.prefilter.empty()) return run_prefilter(a);
    if (a.to.empty()) return usage_error("--to is required (or --prefilter)");
    return run_conversion(a);
}

// The input, the output and the projection.
void add_io_options(CLI::App& app, Args& a) {
    app.add_option("input", a.input,
                   "Input map: one file, a {face} pattern, or one face file of six")
        ->required();
    app.add_option("-o,--output", a.output,
                   "Output file (faces layout: NAME.EXT -> NAME_px.EXT ..., or a {face} "
                   "pattern)");
    app.add_option("--to", a.to,
                   "Output projection: cube, latlong, lightprobe, mirrorball, octahedral "
                   "(required unless --prefilter)");
}

// --prefilter and the radiance chain's levels, roughness mapping and samples.
void add_prefilter_options(CLI::App& app, Args& a) {
    app.add_option("--prefilter", a.prefilter,
                   "Prefiltered lighting instead of a conversion: radiance (GGX mip chain, "
                   ".ktx2/.dds), irradiance (E/pi cube) or sh9 (.json)");
    app.add_option("--levels", a.levels,
                   "--prefilter radiance: mip levels (default: down to faces of 4)");
    app.add_option("--roughness-map", a.roughness_map,
                   "--prefilter radiance: level -> roughness, linear (r = i/(L-1)) or "
                   "filament (cmgen's)");
    app.add_option("--sample-error", a.sample_error,
                   "--prefilter radiance: relative RMS error the per-level sample counts "
                   "aim for (default 0.005; 0.01 takes about half the samples)");
    app.add_option("--samples", a.samples,
                   "--prefilter radiance: GGX samples per texel for every level (default: "
                   "per level, from the lobe width)");
}

// Layouts, and the KTX2/DDS cube's format, effort, supercompression and header.
void add_layout_and_container_options(CLI::App& app, Args& a) {
    app.add_option(
        "--from-layout", a.from_layout,
        "Input layout when its shape does not say: " + texkit::env_layout_names());
    app.add_option(
        "--layout", a.layout,
        "Output layout (cube: faces [default], strip-h, strip-v, cross-h, cross-v, "
        "subimages; cube for a .ktx2/.dds cube map)");
    app.add_option("--format", a.format,
                   "KTX2/DDS cube outputs: auto|auto-astc|" +
                       texkit::container_format_names() +
                       " (default from the input: rgba8-srgb/rgba8, rgba16f for half, "
                       "rgba32f for float). auto: the BC format with the fewest bits per "
                       "texel meeting --min-psnr/--max-error over the six faces "
                       "(BC6H for HDR), auto-astc: the same among the ASTC block sizes");
    texkit_cli::add_auto_format_options(app, &a.bounds, false);
    app.add_option("--effort", a.effort,
                   "Block formats (bc*) of KTX2/DDS cubes: encoder effort fast|normal|max");
    app.add_option("--zstd", a.zstd, "KTX2: Zstandard supercompression level (1-22)")
        ->check(CLI::Range(0, 22));
    app.add_option("--dds-header", a.dds_header,
                   "DDS header: auto (legacy for rgba8/rg8/r8, DX10 otherwise), dx10 or "
                   "legacy (docs/containers.md)");
}

// Output sizes and the input's orientation.
void add_geometry_options(CLI::App& app, Args& a) {
    app.add_option(
        "--face-size", a.face_size,
        "Cube face size N, auto (from the input's resolution) or auto-pow2 (that, "
        "rounded to the nearest power of two)");
    app.add_option("--width", a.width, "Lat-long width (height = width/2), or auto");
    app.add_option("--size", a.size,
                   "Side of a light-probe/mirror-ball/octahedral output, or auto");
    app.add_option("--up", a.up, "Up axis of the input: y (texkit, OpenEXR, USD) or z");
    app.add_flag("--flip", a.flip, "Mirror the input horizontally (x -> -x)");
    app.add_option("--rotate", a.rotate,
                   "Rotate about the up axis by this many degrees (counter-clockwise seen "
                   "from above)");
}

}  // namespace

namespace texconv {

const char* const kDescription =
    "texconv: convert environment maps between lat-long, cube-map layouts, light probes "
    "and octahedral maps (texkit conventions: +Y up, lat-long centre +Z)";

std::function<int()> setup_app(CLI::App& app) {
    auto args = std::make_shared<Args>();
    Args& a = *args;
    app.set_version_flag("--version", texkit_cli::version_string(kProg));
    texkit_cli::set_formatter(app);
    texkit_cli::add_limit_options(app, &a.limits);
    add_io_options(app, a);
    add_prefilter_options(app, a);
    add_layout_and_container_options(app, a);
    add_geometry_options(app, a);
    app.add_flag("--report", a.report,
                 "Print texel solid-angle distortion and how many output texels the input "
                 "can fill (without -o: report only)");
    texkit_cli::add_json_flag(app, &a.json);
    app.add_flag("--mipmap", a.mipmap,
                 "Cube faces as tiled mip-mapped textures, levels filtered across faces");
    app.add_option(
        "--colorspace", a.colorspace,
        "Colour space of the input (default: the file's tag, else srgb for 8/16-bit, "
        "linear for float); output is re-encoded to it");
    app.add_option("--nan", a.nan, "NaN/Inf texels: refuse, black or neighbors");
    app.add_option("--type", a.type, "Output pixel type: auto, uint8, uint16, half, float");
    app.add_option("--compression", a.compression, "Output compression (format default)");
    app.add_option(
        "--min-samples", a.min_samples,
        "Sub-samples per axis in an output texel that covers several input texels");
    app.add_option(
        "--max-aniso", a.max_aniso,
        "At most N^2 sub-samples per output texel (long footprints next to a pole)");
    app.add_flag("-q,--quiet", a.quiet, "No summary line");
    texkit_cli::add_threads_option(app, &a.threads);
    texkit_cli::add_verbose_flag(app);
    texkit_cli::set_examples(
        app,
        {"texconv sky.exr --to cube --layout cross-h -o sky_cross.exr",
         "texconv sky.exr --to cube --face-size 512 --mipmap -o sky.ktx2 --format rgba16f",
         "texconv sky_px.exr --to latlong --width 2048 -o sky_latlong.exr --json",
         "texconv sky.exr --prefilter radiance --face-size 256 -o sky_radiance.ktx2",
         "texconv sky.exr --prefilter irradiance -o sky_irradiance.ktx2",
         "texconv sky.exr --prefilter sh9 -o sky_sh.json"});
    return [args] { return run(*args); };
}

int run_in_process(const std::vector<std::string>& args, std::string* diag_text) {
    return texkit_cli::capture_diag(
        [&] {
            CLI::App app{kDescription};
            auto run_texconv = setup_app(app);
            try {
                app.parse(std::vector<std::string>(args.rbegin(), args.rend()));
            } catch (const CLI::ParseError& e) {
                return texkit_cli::handle_parse_error(app, e, kProg);
            }
            return texkit_cli::run_catching(kProg, run_texconv);
        },
        diag_text);
}

}  // namespace texconv
