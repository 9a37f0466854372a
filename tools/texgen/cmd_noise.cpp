// texgen noise -o OUT --size WxH[xD]: Perlin noise textures and volumes, or values at
// points with --at (docs/noise.md). All the maths is texkit/noise/noise.h.
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "common/cli.h"
#include "common/noise_ramp.h"
#include "common/scripting.h"
#include "subcommand.h"
#include "texkit/io/io.h"
#include "texkit/jobs/noise_file.h"
#include "texkit/noise/noise.h"

namespace {

using texkit::ErrorCode;
using texkit::Status;

struct NoiseArgs {
    std::string output;
    std::string size;
    std::string type = "perlin";
    double frequency = 4;
    std::string octaves = "auto";
    bool octaves_given = false;
    double lacunarity = 2;
    double gain = 0.5;
    uint32_t seed = 0;
    std::string origin;
    bool tileable = false;
    double z = 0.5;
    bool z_given = false;
    std::vector<std::string> at;
    bool raw = false;
    std::string ramp;
    std::string pixel_type = "auto";
    bool no_dither = false;
    std::string compression;
    bool scalar = false;
    bool quiet = false, json = false;
    int threads = 0;
};

Status usage(std::string m) {
    return {ErrorCode::InvalidArgument, std::move(m)};
}

// Parses "a,b[,c]" (commas or 'x' for sizes) into 2..3 doubles.
bool parse_list(const std::string& s, char sep, std::vector<double>* out) {
    out->clear();
    size_t start = 0;
    while (start <= s.size()) {
        size_t end = s.find_first_of(sep == 'x' ? "xX" : ",", start);
        if (end == std::string::npos) end = s.size();
        const std::string item = s.substr(start, end - start);
        if (item.empty()) return false;
        char* endp = nullptr;
        errno = 0;
        const double v = std::strtod(item.c_str(), &endp);
        if (*endp != '\0' || errno == ERANGE || !std::isfinite(v)) return false;
        out->push_back(v);
        if (end == s.size()) break;
        start = end + 1;
    }
    return out->size() >= 2 && out->size() <= 3;
}

// "X,Y,Z", "X,Y" or whitespace-separated "X Y Z" (stdin lines).
bool parse_position(std::string s, std::array<double, 3>* p) {
    for (char& c : s)
        if (c == ' ' || c == '\t' || c == ';') c = ',';
    // Collapse repeated separators and trim.
    std::string t;
    for (char c : s)
        if (!(c == ',' && (t.empty() || t.back() == ','))) t += c;
    while (!t.empty() && (t.back() == ',' || t.back() == '\r' || t.back() == '\n'))
        t.pop_back();
    std::vector<double> v;
    if (!parse_list(t, ',', &v)) return false;
    *p = {v[0], v[1], v.size() > 2 ? v[2] : 0.0};
    return true;
}

bool is_8bit_only_format(const std::string& path) {
    const size_t dot = path.rfind('.');
    if (dot == std::string::npos) return false;
    std::string ext = path.substr(dot + 1);
    for (char& c : ext) c = char(std::tolower((unsigned char)c));
    return ext == "png" || ext == "jpg" || ext == "jpeg" || ext == "bmp" || ext == "tga" ||
           ext == "gif" || ext == "ppm" || ext == "pgm" || ext == "pnm" || ext == "webp";
}

Status to_options(const NoiseArgs& a, texkit::NoiseOptions* o) {
    auto type = texkit::parse_noise_type(a.type);
    if (!type)
        return usage("unknown --type '" + a.type + "' (perlin|fbm|turbulence|ridged)");
    o->type = *type;
    o->frequency = a.frequency;
    o->lacunarity = a.lacunarity;
    o->gain = a.gain;
    o->seed = a.seed;
    o->tileable = a.tileable;
    o->kernel = a.scalar ? 1 : 0;
    if (o->type == texkit::NoiseType::Perlin) {
        o->octaves = 1;
    } else if (a.octaves == "auto") {
        o->octaves = 0;
    } else {
        char* endp = nullptr;
        const long n = std::strtol(a.octaves.c_str(), &endp, 10);
        if (a.octaves.empty() || *endp != '\0' || n < 1 || n > texkit::kMaxNoiseOctaves)
            return usage("--octaves must be 1.." +
                         std::to_string(texkit::kMaxNoiseOctaves) + " or auto (got '" +
                         a.octaves + "')");
        o->octaves = int(n);
    }
    if (!a.origin.empty()) {
        std::array<double, 3> p{};
        if (!parse_position(a.origin, &p))
            return usage("bad --origin '" + a.origin + "' (expected X,Y,Z)");
        o->origin = p;
    }
    if (!a.size.empty()) {
        std::vector<double> v;
        if (!parse_list(a.size, 'x', &v))
            return usage("bad --size '" + a.size + "' (WxH or WxHxD)");
        for (double d : v)
            if (d < 1 || d != std::floor(d) || d > texkit::kMaxImageDimension)
                return usage("bad --size '" + a.size + "': sizes must be integers in 1.." +
                             std::to_string(texkit::kMaxImageDimension));
        o->width = int(v[0]);
        o->height = int(v[1]);
        o->depth = v.size() > 2 ? int(v[2]) : 1;
    }
    return {};
}

int run_at(const NoiseArgs& a, const texkit::NoisePlan& plan, const std::string& prog) {
    std::vector<std::array<double, 3>> points;
    for (const std::string& s : a.at) {
        if (s == "-") {
            std::string line;
            int lineno = 0;
            while (std::getline(std::cin, line)) {
                ++lineno;
                const size_t first = line.find_first_not_of(" \t\r");
                if (first == std::string::npos || line[first] == '#') continue;
                std::array<double, 3> p{};
                if (!parse_position(line, &p))
                    return texkit_cli::report_error(
                        prog, {ErrorCode::InputUnreadable,
                               "stdin line " + std::to_string(lineno) + ": '" + line +
                                   "' is not a position X,Y,Z"});
                points.push_back(p);
            }
        } else {
            std::array<double, 3> p{};
            if (!parse_position(s, &p))
                return texkit_cli::report_error(
                    prog, usage("bad --at '" + s + "' (expected X,Y,Z)"));
            points.push_back(p);
        }
    }
    std::string out;
    char buf[64];
    nlohmann::json values = nlohmann::json::array();
    for (const auto& p : points) {
        // Every octave's position must stay well inside double's integer range.
        for (int axis = 0; axis < 3; ++axis)
            for (const auto& oc : plan.octaves)
                if (!(std::fabs(p[size_t(axis)] * oc.ratio[size_t(axis)] +
                                oc.offset[size_t(axis)]) < 2251799813685248.0))  // 2^51
                    return texkit_cli::report_error(
                        prog,
                        usage("--at position too far from the origin for the octaves "
                              "(|position * lacunarity^octave| must stay below 2^51)"));
        const double raw = texkit::evaluate_noise(plan, p[0], p[1], p[2]);
        const double v = a.raw ? raw : plan.remap(raw);
        std::snprintf(buf, sizeof buf, "%.17g\n", v);
        out += buf;
        values.push_back(v);
    }
    if (a.json) {  // one object: the values in the order of the positions
        nlohmann::json pos = nlohmann::json::array();
        for (const auto& p : points) pos.push_back({p[0], p[1], p[2]});
        out = nlohmann::json{{"status", "ok"}, {"positions", pos}, {"values", values}}.dump(
                  2) +
              "\n";
    }
    std::fwrite(out.data(), 1, out.size(), stdout);
    return texkit_cli::kExitOk;
}

// The flag combinations that make no sense (usage errors), before any work.
Status check_noise_flags(const NoiseArgs& a, const texkit::NoiseOptions& opts) {
    const bool at_mode = !a.at.empty();
    if (at_mode && !a.output.empty()) return usage("--at prints values: do not give -o");
    if (!at_mode && a.output.empty()) return usage("-o OUT is required (or --at X,Y,Z)");
    if (!at_mode && a.size.empty()) return usage("--size WxH[xD] is required");
    if (at_mode && !a.ramp.empty()) return usage("--ramp does not apply to --at");
    if (opts.depth > 1 && a.z_given)
        return usage(
            "--z selects a slice of a 2D output; a WxHxD volume holds every slice");
    if (!a.ramp.empty() && a.raw) return usage("--ramp and --raw exclude each other");
    return {};
}

// The file job's options from the flags (the field's options already in opts).
Status file_options_from_flags(const NoiseArgs& a, const texkit::NoiseOptions& opts,
                               texkit::NoiseFileOptions* f) {
    auto ptype = texkit::parse_pixel_type(a.pixel_type);
    if (!ptype)
        return usage("unknown --pixel-type '" + a.pixel_type +
                     "' (auto|uint8|uint16|half|float)");
    f->noise = opts;
    f->z_texel = a.z;
    f->type = *ptype;
    f->compression = a.compression;
    f->output.raw = a.raw;
    if (!a.ramp.empty()) {
        auto ramp = texkit_cli::parse_ramp(a.ramp);
        if (!ramp) return ramp.status();
        f->output.ramp = ramp.value();
    }
    const bool eight_bit =
        *ptype == texkit::PixelType::UInt8 ||
        (*ptype == texkit::PixelType::Auto && is_8bit_only_format(a.output));
    if (eight_bit && !a.no_dither && !a.raw) f->output.dither_bits = 8;
    if (a.raw && (eight_bit || *ptype == texkit::PixelType::UInt16))
        texkit_cli::warn("texgen noise",
                         "--raw values outside [0,1] clip in integer output");
    return {};
}

void print_noise_report(const NoiseArgs& a, const texkit::NoiseOptions& opts,
                        const texkit::NoiseFileReport& r) {
    const texkit::NoisePlan& plan = r.plan;
    if (a.json) {
        nlohmann::json periods = nlohmann::json::array();
        for (const auto& oc : plan.octaves)
            periods.push_back({oc.period.x, oc.period.y, oc.period.z});
        const nlohmann::json j = {
            {"status", "ok"},
            {"output", a.output},
            {"size", {opts.width, opts.height, opts.depth}},
            {"type", std::string(texkit::to_string(opts.type))},
            {"octaves", plan.octaves.size()},
            {"octave_reason", plan.octave_reason},
            {"raw_range", {plan.raw_min, plan.raw_max}},
            {"remapped", !a.raw},
            {"tileable_periods", opts.tileable ? periods : nlohmann::json()},
            {"kernel", plan.kernel_name},
            {"seconds", r.seconds}};
        std::printf("%s\n", j.dump(2).c_str());
        return;
    }
    if (a.quiet) return;
    std::printf("wrote %s (%dx%d%s, %s, %s; range [%g, %g] -> %s; %s kernel, %.3f s)\n",
                a.output.c_str(), opts.width, opts.height,
                opts.depth > 1 ? ("x" + std::to_string(opts.depth)).c_str() : "",
                std::string(texkit::to_string(opts.type)).c_str(),
                plan.octave_reason.c_str(), plan.raw_min, plan.raw_max,
                a.raw ? "raw" : "[0,1]", plan.kernel_name.c_str(), r.seconds);
    if (!opts.tileable) return;
    std::printf("tileable lattice periods (x,y%s) per octave:", opts.depth > 1 ? ",z" : "");
    for (const auto& oc : plan.octaves) {
        std::printf(" %lld,%lld", (long long)oc.period.x, (long long)oc.period.y);
        if (opts.depth > 1) std::printf(",%lld", (long long)oc.period.z);
    }
    std::printf("\n");
}

int run_noise(const NoiseArgs& a) {
    const std::string prog = "texgen noise";
    texkit::NoiseOptions opts;
    if (Status s = to_options(a, &opts); !s) return texkit_cli::report_error(prog, s);
    if (Status s = check_noise_flags(a, opts); !s) return texkit_cli::report_error(prog, s);
    if (a.octaves_given && opts.type == texkit::NoiseType::Perlin)
        texkit_cli::warn(prog, "--octaves is ignored for --type perlin (one octave)");
    if (!a.at.empty()) {
        auto plan = texkit::plan_noise(opts);
        if (!plan) return texkit_cli::report_error(prog, plan.status());
        return run_at(a, plan.value(), prog);
    }
    texkit::NoiseFileOptions f;
    if (Status s = file_options_from_flags(a, opts, &f); !s)
        return texkit_cli::report_error(prog, s);
    texkit::Executor exec(a.threads);
    auto r = texkit::make_noise_file(a.output, f, exec);
    if (!r) return texkit_cli::report_error(prog, r.status());
    if (r->plan.aliasing)
        texkit_cli::warn(prog,
                         "octaves above the Nyquist limit alias: " + r->plan.octave_reason);
    print_noise_report(a, opts, r.value());
    return texkit_cli::kExitOk;
}

std::function<int()> setup_noise(CLI::App& sub) {
    auto a = std::make_shared<NoiseArgs>();
    sub.add_option("-o,--output", a->output,
                   "Output image (.exr, .tif, .png, ...); a WxHxD volume needs .exr/.tif");
    sub.add_option("--size", a->size,
                   "Grid size WxH (image) or WxHxD (volume, one subimage "
                   "per depth slice)");
    sub.add_option("--type", a->type, "perlin|fbm|turbulence|ridged")
        ->capture_default_str();
    sub.add_option("--frequency", a->frequency, "Lattice cells across the width (octave 0)")
        ->capture_default_str();
    auto* oct = sub.add_option("--octaves", a->octaves,
                               "Octaves of fbm/turbulence/ridged: N or auto (all below the "
                               "Nyquist limit of the grid)")
                    ->capture_default_str();
    sub.add_option("--lacunarity", a->lacunarity, "Frequency ratio between octaves")
        ->capture_default_str();
    sub.add_option("--gain", a->gain, "Amplitude ratio between octaves")
        ->capture_default_str();
    sub.add_option("--seed", a->seed, "Permutation seed; 0 = Perlin's reference table")
        ->capture_default_str();
    sub.add_option(
        "--origin", a->origin,
        "Noise-space position X,Y,Z of the grid's top-left-front corner (default 0,0,0.5)");
    sub.add_flag("--tileable", a->tileable,
                 "Integer lattice periods per octave: the output tiles exactly");
    auto* z =
        sub.add_option("--z", a->z,
                       "Texel-space depth of a 2D output (slice k of a volume is k+0.5)")
            ->capture_default_str();
    sub.add_option("--at", a->at,
                   "Print the value at noise-space X,Y,Z instead of writing an image "
                   "(repeatable; '-' reads positions from stdin, one per line)");
    sub.add_flag("--raw", a->raw, "Keep raw noise values (no [0,1] remap, no dither)");
    sub.add_option("--ramp", a->ramp,
                   "Colour ramp 'pos:#rrggbb,...' or grey|terrain|fire (RGB output)");
    sub.add_option("--pixel-type", a->pixel_type, "auto|uint8|uint16|half|float")
        ->capture_default_str();
    sub.add_flag("--no-dither", a->no_dither, "No dither for 8-bit output (on by default)");
    sub.add_option("--compression", a->compression, "Output compression (format default)");
    sub.add_flag("--scalar", a->scalar, "Use the baseline (non-AVX2) kernel");
    texkit_cli::add_json_flag(sub, &a->json);
    sub.add_flag("-q,--quiet", a->quiet, "Print nothing on success");
    texkit_cli::add_threads_option(sub, &a->threads);
    return [a, oct, z] {
        a->octaves_given = oct->count() > 0;
        a->z_given = z->count() > 0;
        return run_noise(*a);
    };
}

const bool registered = texgen::register_subcommand(
    {"noise",
     "Perlin noise textures and volumes (perlin, fbm, turbulence, ridged)",
     setup_noise,
     40,
     {"texgen noise -o clouds.png --size 512x512 --type fbm --octaves 6 --tileable",
      "texgen noise -o perlin.exr --size 256x256 --type perlin --frequency 8"}});

}  // namespace
