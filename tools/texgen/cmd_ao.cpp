// texgen ao HEIGHT -o OUT: horizon-based ambient occlusion of a height map, via
// texkit::make_ambient_occlusion_file.
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "common/cli.h"
#include "common/height_scale.h"
#include "common/limits.h"
#include "common/scripting.h"
#include "subcommand.h"
#include "texkit/jobs/normal_files.h"
#include "texkit/normal/ambient_occlusion.h"

namespace {

struct AoArgs {
    std::string input, output;
    std::string channel = "auto";
    std::string wrap = "clamp";
    std::string type = "auto";
    std::string nan = "refuse";
    std::string compression;
    texkit_cli::HeightScaleFlags height;
    int directions = 16;
    float radius = 16.f;
    int steps = 0;
    texkit::ReadLimits limits;  // --max-pixels / --max-memory (common/limits.h)
    bool quiet = false, json = false;
    int threads = 0;
};

texkit::Status to_options(const AoArgs& a, const CLI::App& sub,
                          texkit::AmbientOcclusionFileOptions* o) {
    using texkit::ErrorCode;
    auto bad = [](const std::string& what) {
        return texkit::Status(ErrorCode::InvalidArgument, what);
    };
    auto ch = texkit::parse_height_channel(a.channel);
    if (!ch) return bad("unknown --channel '" + a.channel + "' (r|g|b|a|luminance)");
    o->channel = *ch;
    auto wrap = texkit::parse_wrap_mode(a.wrap);
    if (!wrap || *wrap == texkit::WrapMode::Black)
        return bad("unknown --wrap '" + a.wrap + "' (clamp|repeat|mirror)");
    o->ao.wrap = *wrap;
    auto type = texkit::parse_pixel_type(a.type);
    if (!type) return bad("unknown --type '" + a.type + "' (auto|uint8|uint16|half|float)");
    o->type = *type;
    auto nan = texkit::parse_nan_policy(a.nan);
    if (!nan) return bad("unknown --nan '" + a.nan + "' (refuse|black|neighbors)");
    o->nan = *nan;
    auto height = texkit_cli::resolve_height_scale(a.height, sub);
    if (!height) return height.status();
    o->ao.height_scale = height->scale;
    o->ao.directions = a.directions;
    o->ao.radius = a.radius;
    o->ao.steps = a.steps;
    o->compression = a.compression;
    o->limits = a.limits;
    return {};
}

int run_ao(const AoArgs& a, const CLI::App& sub) {
    const std::string prog = "texgen ao";
    texkit::AmbientOcclusionFileOptions opts;
    if (auto s = to_options(a, sub, &opts); !s) return texkit_cli::report_error(prog, s);
    texkit::Executor exec(a.threads);
    auto r = texkit::make_ambient_occlusion_file(a.input, a.output, opts, exec);
    if (!r) return texkit_cli::report_error(prog, r.status());
    for (const auto& w : r->warnings) texkit_cli::warn(prog, w);
    if (a.json) {
        const nlohmann::json j = {{"status", "ok"},
                                  {"input", a.input},
                                  {"output", a.output},
                                  {"size", {r->width, r->height}},
                                  {"type", std::string(texkit::to_string(r->type))},
                                  {"height_channel", r->height_channel},
                                  {"min_ao", r->min_ao},
                                  {"mean_ao", r->mean_ao},
                                  {"seconds", r->seconds},
                                  {"warnings", r->warnings}};
        std::printf("%s\n", j.dump(2).c_str());
    } else if (!a.quiet)
        std::printf("wrote %s (%dx%d, %s, height from %s, AO min %.3f mean %.3f, %.2f s)\n",
                    a.output.c_str(), r->width, r->height,
                    std::string(texkit::to_string(r->type)).c_str(),
                    r->height_channel.c_str(), r->min_ao, r->mean_ao, r->seconds);
    return texkit_cli::kExitOk;
}

std::function<int()> setup_ao(CLI::App& sub) {
    auto a = std::make_shared<AoArgs>();
    sub.add_option("input", a->input,
                   "Height map (values as stored, integer files read as [0,1], no colour "
                   "conversion)")
        ->required();
    sub.add_option("-o,--output", a->output, "Output: one channel, 1 = unoccluded")
        ->required();
    sub.add_option("--directions", a->directions,
                   "Azimuths of the horizon search, at 2 pi (k + 0.5) / N (default 16)")
        ->check(CLI::Range(1, 1024));
    sub.add_option("--radius", a->radius,
                   "Occluders are searched out to this many texels (default 16)");
    sub.add_option(
           "--steps", a->steps,
           "Horizon samples per direction, evenly out to the radius (0 = 2 per texel "
           "of radius)")
        ->check(CLI::Range(0, 4096));
    texkit_cli::add_height_scale_options(sub, &a->height);
    sub.add_option("--channel", a->channel,
                   "Height channel: r|g|b|a|luminance (default: the only channel of a grey "
                   "image; a colour image is refused without --channel)");
    sub.add_option("--wrap", a->wrap,
                   "Borders: clamp (default), repeat (tileable) or mirror");
    sub.add_option("--type", a->type,
                   "Output pixel type: auto|uint8|uint16|half|float (auto: half for .exr, "
                   "uint16 for .tif, uint8 otherwise)");
    sub.add_option("--nan", a->nan,
                   "Non-finite input values: refuse (default), black, neighbors");
    sub.add_option("--compression", a->compression, "Output compression (format default)");
    texkit_cli::add_limit_options(sub, &a->limits);
    texkit_cli::add_json_flag(sub, &a->json);
    sub.add_flag("-q,--quiet", a->quiet, "No summary line");
    texkit_cli::add_threads_option(sub, &a->threads);
    CLI::App* subp = &sub;
    return [a, subp] { return run_ao(*a, *subp); };
}

const bool registered = texgen::register_subcommand(
    {"ao",
     "Bake ambient occlusion from a height map (horizon-based)",
     setup_ao,
     41,
     {"texgen ao height.png -o ao.png --radius 16",
      "texgen ao height.exr -o ao.exr --directions 16 --height-scale 8"}});

}  // namespace
