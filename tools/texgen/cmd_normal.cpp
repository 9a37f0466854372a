// texgen normal HEIGHT -o OUT: a tangent-space normal map from a height map (or a
// normal map re-encoded), via texkit::make_normal_map_file.
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "common/cli.h"
#include "common/height_scale.h"
#include "common/limits.h"
#include "common/scripting.h"
#include "subcommand.h"
#include "texkit/jobs/normal_files.h"
#include "texkit/normal/normalmap.h"

namespace {

struct NormalArgs {
    std::string input, output;
    std::string from = "height";
    std::string kernel = "central";
    std::string channel = "auto";
    std::string convention = "opengl";
    std::string input_convention = "opengl";
    std::string wrap = "clamp";
    std::string type = "auto";
    std::string filter = "box";
    std::string variance = "none";
    std::string nan = "refuse";
    std::string compression;
    texkit_cli::HeightScaleFlags height;
    float base_roughness = 0.f;
    int tile = 64;
    texkit::ReadLimits limits;  // --max-pixels / --max-memory (common/limits.h)
    bool two_channel = false, dither = false, mipmap = false, quiet = false;
    bool json = false;
    int threads = 0;
};

template <class T>
std::string names_of(const std::vector<T>& all) {
    std::string s;
    for (auto v : all) s += (s.empty() ? "" : "|") + std::string(texkit::to_string(v));
    return s;
}

texkit::Status to_options(const NormalArgs& a, const CLI::App& sub,
                          texkit::NormalMapFileOptions* o) {
    using texkit::ErrorCode;
    auto bad = [](const std::string& what) {
        return texkit::Status(ErrorCode::InvalidArgument, what);
    };
    auto src = texkit::parse_normal_source(a.from);
    if (!src) return bad("unknown --from '" + a.from + "' (height|normal)");
    o->source = *src;
    auto k = texkit::parse_normal_kernel(a.kernel);
    if (!k)
        return bad("unknown --kernel '" + a.kernel + "' (" +
                   names_of(texkit::all_normal_kernels()) + ")");
    o->normal.kernel = *k;
    auto ch = texkit::parse_height_channel(a.channel);
    if (!ch) return bad("unknown --channel '" + a.channel + "' (r|g|b|a|luminance)");
    o->channel = *ch;
    auto conv = texkit::parse_normal_convention(a.convention);
    if (!conv) return bad("unknown --convention '" + a.convention + "' (opengl|directx)");
    o->normal.convention = *conv;
    auto iconv = texkit::parse_normal_convention(a.input_convention);
    if (!iconv)
        return bad("unknown --input-convention '" + a.input_convention +
                   "' (opengl|directx)");
    o->input_convention = *iconv;
    auto wrap = texkit::parse_wrap_mode(a.wrap);
    if (!wrap || *wrap == texkit::WrapMode::Black)
        return bad("unknown --wrap '" + a.wrap + "' (clamp|repeat|mirror)");
    o->normal.wrap = *wrap;
    auto type = texkit::parse_pixel_type(a.type);
    if (!type) return bad("unknown --type '" + a.type + "' (auto|uint8|uint16|half|float)");
    o->type = *type;
    auto filter = texkit::parse_filter(a.filter);
    if (!filter) return bad("unknown --filter '" + a.filter + "'");
    o->mip.filter = *filter;
    auto var = texkit::parse_normal_variance(a.variance);
    if (!var)
        return bad("unknown --variance '" + a.variance + "' (none|toksvig|roughness)");
    o->mip.variance = *var;
    if (!(a.base_roughness >= 0.f && a.base_roughness <= 1.f))
        return bad("--base-roughness must be in [0, 1]");
    o->mip.base_roughness = a.base_roughness;
    auto nan = texkit::parse_nan_policy(a.nan);
    if (!nan) return bad("unknown --nan '" + a.nan + "' (refuse|black|neighbors)");
    o->nan = *nan;

    auto height = texkit_cli::resolve_height_scale(a.height, sub);
    if (!height) return height.status();
    o->normal.height_scale = height->scale;
    if (o->source == texkit::NormalSource::Normal && height->given)
        return bad(
            "--from normal takes no height scale (the input is already a normal map)");
    if (a.tile < 8 || a.tile > 4096 || (a.tile & 7))
        return bad("--tile must be a multiple of 8 in [8, 4096]");
    o->tile = a.tile;
    o->two_channel = a.two_channel;
    o->dither = a.dither;
    o->mipmap = a.mipmap;
    o->compression = a.compression;
    o->limits = a.limits;
    return {};
}

int run_normal(const NormalArgs& a, const CLI::App& sub) {
    const std::string prog = "texgen normal";
    texkit::NormalMapFileOptions opts;
    if (auto s = to_options(a, sub, &opts); !s) return texkit_cli::report_error(prog, s);
    texkit::Executor exec(a.threads);
    auto r = texkit::make_normal_map_file(a.input, a.output, opts, exec);
    if (!r) return texkit_cli::report_error(prog, r.status());
    for (const auto& w : r->warnings) texkit_cli::warn(prog, w);
    if (a.json) {
        const nlohmann::json j = {
            {"status", "ok"},
            {"input", a.input},
            {"output", a.output},
            {"size", {r->width, r->height}},
            {"channels", r->channels},
            {"levels", r->levels},
            {"type", std::string(texkit::to_string(r->type))},
            {"convention", std::string(texkit::to_string(opts.normal.convention))},
            {"height_channel", r->height_channel},
            {"seconds", r->seconds},
            {"warnings", r->warnings}};
        std::printf("%s\n", j.dump(2).c_str());
    } else if (!a.quiet)
        std::printf(
            "wrote %s (%dx%d, %d channels, %d level%s, %s, %s, height from %s, %.2f s)\n",
            a.output.c_str(), r->width, r->height, r->channels, r->levels,
            r->levels == 1 ? "" : "s", std::string(texkit::to_string(r->type)).c_str(),
            std::string(texkit::to_string(opts.normal.convention)).c_str(),
            r->height_channel.c_str(), r->seconds);
    return texkit_cli::kExitOk;
}

std::function<int()> setup_normal(CLI::App& sub) {
    auto a = std::make_shared<NormalArgs>();
    sub.add_option(
           "input", a->input,
           "Height map (an image in one of the formats in docs/security.md; values as "
           "stored, integer "
           "files read as [0,1], no colour conversion), or a normal map with --from "
           "normal")
        ->required();
    sub.add_option("-o,--output", a->output, "Output normal map (.png, .exr, .tif, ...)")
        ->required();
    sub.add_option("--from", a->from,
                   "Input kind: height (default) or normal (an encoded 0.5n+0.5 normal map "
                   "to re-encode between conventions, layouts and types)");
    sub.add_option(
        "--kernel", a->kernel,
        "Derivative stencil: " + names_of(texkit::all_normal_kernels()) +
            ". Default central: the most accurate on smooth heights (0.74 deg max "
            "error at a 16-texel wavelength); sobel/scharr/sobel5 smooth noise at "
            "some accuracy cost; forward is biased by half a texel (15 deg)");
    texkit_cli::add_height_scale_options(sub, &a->height);
    sub.add_option(
        "--channel", a->channel,
        "Height channel: r|g|b|a|luminance (Rec.709 weights on the stored values). "
        "Default: the only channel of a grey image; a colour image whose R, G, B "
        "differ is refused without --channel");
    sub.add_option("--convention", a->convention,
                   "Output convention: opengl (default; green up: n = normalize(-dh/dx, "
                   "+dh/dy_row, 1)) or directx (green flipped); recorded in the file's "
                   "texkit:normal_convention and ImageDescription");
    sub.add_option(
        "--input-convention", a->input_convention,
        "Convention of the input with --from normal: opengl (default) or directx");
    sub.add_option(
        "--wrap", a->wrap,
        "What the stencil sees past the borders: clamp (default), repeat (tileable "
        "heights give tileable normal maps) or mirror");
    sub.add_option("--type", a->type,
                   "Output pixel type: auto|uint8|uint16|half|float (auto: half for .exr, "
                   "uint16 for .tif, uint8 otherwise)");
    sub.add_flag("--two-channel", a->two_channel,
                 "Write x and y only (BC5-style; z = sqrt(1 - x^2 - y^2))");
    sub.add_flag("--dither", a->dither,
                 "Stochastic rounding for 8/16-bit output (error < 1 code, no banding on "
                 "gentle slopes)");
    sub.add_flag(
        "--mipmap", a->mipmap,
        "Write a tiled mip-mapped texture (.exr/.tif) with renormalised levels, as "
        "texgen mipmap --normal-map");
    sub.add_option("--filter", a->filter,
                   "Mip downsampling filter with --mipmap (default box)");
    sub.add_option(
        "--variance", a->variance,
        "Extra last channel with --mipmap: none (default), toksvig (|mean normal|) "
        "or roughness (sqrt(base^2 + (1-|Na|)/|Na|))");
    sub.add_option("--base-roughness", a->base_roughness,
                   "Base roughness alpha0 for --variance roughness (default 0)");
    sub.add_option("--nan", a->nan,
                   "Non-finite input values: refuse (default), black, neighbors");
    sub.add_option("--compression", a->compression, "Output compression (format default)");
    sub.add_option("--tile", a->tile, "Tile size of --mipmap output (default 64)");
    texkit_cli::add_limit_options(sub, &a->limits);
    texkit_cli::add_json_flag(sub, &a->json);
    sub.add_flag("-q,--quiet", a->quiet, "No summary line");
    texkit_cli::add_threads_option(sub, &a->threads);
    CLI::App* subp = &sub;
    return [a, subp] { return run_normal(*a, *subp); };
}

const bool registered = texgen::register_subcommand(
    {"normal",
     "Bake a tangent-space normal map from a height map",
     setup_normal,
     40,
     {"texgen normal height.png -o normal.png --height-scale 4",
      "texgen normal height.exr -o normal.exr --convention directx"}});

}  // namespace
