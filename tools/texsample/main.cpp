// texsample: filtered texture lookups from the command line, with every texkit method.
//   texsample FILE --uv U,V [--dx DUDX,DVDX --dy DUDY,DVDY] [--method M] [--json]
//   texsample FILE --queries FILE|-          one query per line: U V [DUDX DVDX DUDY DVDY]
//   texsample FILE --box X0,Y0,X1,Y1         average over texels X0<=x<X1, Y0<=y<Y1
// Values are linear light (files are linearised on load, see texture_files.h), with
// alpha as stored. The sampling itself is texkit::Sampler (docs/sampling.md).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "common/cli.h"
#include "common/limits.h"
#include "common/sample_query.h"
#include "common/scripting.h"
#include "texkit/jobs/texture_files.h"
#include "texkit/sample/sampler.h"

namespace {

const std::string kProg = "texsample";

struct Args {
    std::string file;
    std::string uv, dx, dy, box, queries;
    std::string method = "trilinear";
    std::string wrap, swrap, twrap;
    std::string cubic = "catmull-rom";
    std::string colorspace;
    bool cubic_clamp = false, json = false;
    int samples = 8;
    unsigned seed = 0;
    float max_aniso = 16;
    float tolerance = texkit::SampleOptions{}.tolerance;
    std::string nan = "refuse";
    int threads = 0;
    texkit::ReadLimits limits;  // --max-pixels / --max-memory (common/limits.h)
};

// Parses exactly n numbers separated by commas or whitespace (tools/common/sample_query.h).
bool parse_numbers(const std::string& s, size_t n, std::vector<double>* out) {
    return texkit::parse_number_list(s, n, out);
}

std::string fmt_value(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

void print_values(const std::vector<double>& v) {
    std::string s;
    for (size_t i = 0; i < v.size(); ++i) s += (i ? " " : "") + fmt_value(v[i]);
    std::printf("%s\n", s.c_str());
}

nlohmann::json json_values(const std::vector<double>& v) {
    nlohmann::json a = nlohmann::json::array();
    for (double d : v) a.push_back(std::isfinite(d) ? nlohmann::json(d) : nlohmann::json());
    return a;
}

int run_box(const Args& a, const texkit::SamplerTexture& tex,
            texkit::TextureFileKind kind) {
    std::vector<double> b;
    if (!parse_numbers(a.box, 4, &b))
        return texkit_cli::report_error(
            kProg,
            {texkit::ErrorCode::InvalidArgument,
             "--box needs X0,Y0,X1,Y1 (integer texel indices), got '" + a.box + "'"});
    for (double d : b)
        if (d != std::floor(d) || std::fabs(d) > 1e9)
            return texkit_cli::report_error(
                kProg, {texkit::ErrorCode::InvalidArgument,
                        "--box coordinates must be integers, got '" + a.box + "'"});
    const int x0 = int(b[0]), y0 = int(b[1]), x1 = int(b[2]), y1 = int(b[3]);
    std::vector<double> v(size_t(tex.channels()));
    nlohmann::json j = {{"status", "ok"}, {"file", a.file}, {"box", {x0, y0, x1, y1}}};
    if (tex.sat()) {
        if (auto s = tex.sat()->box_average(x0, y0, x1, y1, v.data()); !s)
            return texkit_cli::report_error(kProg, {s.code(), a.file + ": " + s.message()});
        j["source"] = "sat";
        j["exact"] = true;
    } else if (tex.ripmap()) {
        int li = 0, lj = 0;
        if (auto s = tex.ripmap()->box_average(x0, y0, x1, y1, v.data(), &li, &lj); !s)
            return texkit_cli::report_error(kProg, {s.code(), a.file + ": " + s.message()});
        j["source"] = "ripmap";
        j["level"] = {li, lj};
        const bool aligned = (x1 - x0) == (1 << li) && (y1 - y0) == (1 << lj) &&
                             x0 % (1 << li) == 0 && y0 % (1 << lj) == 0;
        j["exact"] = aligned;
    } else {
        return texkit_cli::report_error(
            kProg,
            {texkit::ErrorCode::UnsupportedInput,
             a.file + ": --box needs a summed-area table or a rip-map, and this is " +
                 std::string(texkit::to_string(kind)) +
                 " file (build one with texgen sat or texgen ripmap)"});
    }
    if (a.json) {
        j["value"] = json_values(v);
        std::cout << j.dump() << "\n";
    } else {
        print_values(v);
    }
    return texkit_cli::kExitOk;
}

struct Query {
    double u = 0, v = 0;
    texkit::Footprint fp;
};

void emit(const Args& a, const texkit::Sampler& s, const Query& q,
          std::vector<float>& out) {
    const uint32_t reads = s.sample(q.u, q.v, q.fp, out.data());
    std::vector<double> v(out.begin(), out.end());
    if (a.json) {
        nlohmann::json j = {{"status", "ok"},
                            {"u", q.u},
                            {"v", q.v},
                            {"dx", {q.fp.dudx, q.fp.dvdx}},
                            {"dy", {q.fp.dudy, q.fp.dvdy}},
                            {"method", std::string(texkit::to_string(s.options().method))},
                            {"value", json_values(v)},
                            {"texels_read", reads}};
        std::cout << j.dump() << "\n";
    } else {
        print_values(v);
    }
}

int run(const Args& a) {
    using texkit::ErrorCode;
    auto method = texkit::parse_sample_method(a.method);
    if (!method) {
        std::string names;
        for (auto m : texkit::all_sample_methods())
            names += (names.empty() ? "" : "|") + std::string(texkit::to_string(m));
        return texkit_cli::report_error(
            kProg, {ErrorCode::InvalidArgument,
                    "unknown --method '" + a.method + "' (" + names + ")"});
    }
    auto cubic = texkit::parse_cubic_kernel(a.cubic);
    if (!cubic)
        return texkit_cli::report_error(
            kProg, {ErrorCode::InvalidArgument,
                    "unknown --cubic '" + a.cubic + "' (catmull-rom|mitchell|bspline)"});
    const int modes = int(!a.uv.empty()) + int(!a.box.empty()) + int(!a.queries.empty());
    if (modes != 1)
        return texkit_cli::report_error(
            kProg,
            {ErrorCode::InvalidArgument, "give exactly one of --uv, --queries, --box"});
    if ((!a.dx.empty() || !a.dy.empty()) && a.uv.empty())
        return texkit_cli::report_error(
            kProg, {ErrorCode::InvalidArgument, "--dx/--dy go with --uv"});

    texkit::SampleOptions so;
    so.method = *method;
    so.cubic = *cubic;
    so.cubic_clamp = a.cubic_clamp;
    so.supersample = a.samples;
    so.seed = a.seed;
    so.max_aniso = a.max_aniso;
    so.tolerance = a.tolerance;
    // Wrap: flags, else the file's "wrapmodes" metadata (OIIO names), else clamp.
    texkit::ImageInfo info;
    texkit::TextureFileKind kind = texkit::TextureFileKind::Image;
    texkit::TextureLoadOptions lo;
    lo.colorspace = a.colorspace;
    lo.limits = a.limits;
    if (auto st = texkit_cli::parse_nan_option(a.nan, &lo.nan); !st.ok())
        return texkit_cli::report_error(kProg, st);
    auto tex = texkit::load_sampler_texture(a.file, lo, &kind, &info);
    if (!tex) return texkit_cli::report_error(kProg, tex.status());
    if (!a.box.empty()) return run_box(a, tex.value(), kind);

    std::string file_wraps = info.attribute("wrapmodes");
    if (file_wraps.empty())
        if (auto r = texkit::ImageReader::open(a.file); r)
            file_wraps = r.value()->info().attribute("wrapmodes");
    if (!file_wraps.empty()) {
        const size_t comma = file_wraps.find(',');
        auto ws = texkit::parse_wrap_mode(file_wraps.substr(0, comma));
        auto wt = texkit::parse_wrap_mode(
            comma == std::string::npos ? file_wraps : file_wraps.substr(comma + 1));
        if (ws) so.wrap_s = *ws;
        if (wt) so.wrap_t = *wt;
    }
    for (auto [flag, dst] :
         {std::pair{&a.wrap, &so.wrap_s}, std::pair{&a.wrap, &so.wrap_t},
          std::pair{&a.swrap, &so.wrap_s}, std::pair{&a.twrap, &so.wrap_t}}) {
        if (flag->empty()) continue;
        auto w = texkit::parse_wrap_mode(*flag);
        if (!w)
            return texkit_cli::report_error(
                kProg, {ErrorCode::InvalidArgument,
                        "unknown wrap mode '" + *flag + "' (black|clamp|repeat|mirror)"});
        *dst = *w;
    }
    texkit::MipmapOptions mo;
    mo.wrap_s = so.wrap_s;
    mo.wrap_t = so.wrap_t;
    texkit::Executor exec(a.threads);
    if (auto s = tex->prepare(so.method, mo, exec); !s)
        return texkit_cli::report_error(kProg, {s.code(), a.file + ": " + s.message()});
    auto sampler = texkit::Sampler::create(tex.value(), so);
    if (!sampler) return texkit_cli::report_error(kProg, sampler.status());
    std::vector<float> out(size_t(tex->channels()));

    if (!a.uv.empty()) {
        Query q;
        std::vector<double> n;
        if (!parse_numbers(a.uv, 2, &n))
            return texkit_cli::report_error(
                kProg, {ErrorCode::InvalidArgument, "--uv needs U,V, got '" + a.uv + "'"});
        q.u = n[0];
        q.v = n[1];
        if (!a.dx.empty()) {
            if (!parse_numbers(a.dx, 2, &n))
                return texkit_cli::report_error(
                    kProg, {ErrorCode::InvalidArgument,
                            "--dx needs DUDX,DVDX, got '" + a.dx + "'"});
            q.fp.dudx = n[0];
            q.fp.dvdx = n[1];
        }
        if (!a.dy.empty()) {
            if (!parse_numbers(a.dy, 2, &n))
                return texkit_cli::report_error(
                    kProg, {ErrorCode::InvalidArgument,
                            "--dy needs DUDY,DVDY, got '" + a.dy + "'"});
            q.fp.dudy = n[0];
            q.fp.dvdy = n[1];
        }
        emit(a, sampler.value(), q, out);
        return texkit_cli::kExitOk;
    }

    // Queries: one per line, "U V" or "U V DUDX DVDX DUDY DVDY" (commas allowed),
    // blank lines and lines starting with # skipped. All lines are checked before any
    // output so that a malformed file prints nothing but the error.
    std::ifstream file;
    std::istream* in = &std::cin;
    const std::string qname = a.queries == "-" ? std::string("<stdin>") : a.queries;
    if (a.queries != "-") {
        file.open(a.queries);
        if (!file)
            return texkit_cli::report_error(
                kProg, {ErrorCode::InputNotFound, a.queries + ": cannot open query file"});
        in = &file;
    }
    std::vector<Query> qs;
    std::string line;
    for (size_t lineno = 1; std::getline(*in, line); ++lineno) {
        texkit::SampleQuery sq;
        const texkit::QueryLine kind = texkit::parse_query_line(line, &sq);
        if (kind == texkit::QueryLine::Skip) continue;
        if (kind == texkit::QueryLine::Malformed) {
            std::string shown = line.substr(0, 60);
            while (!shown.empty() && (shown.back() == '\r' || shown.back() == '\n'))
                shown.pop_back();
            return texkit_cli::report_error(
                kProg,
                {ErrorCode::InputUnreadable,
                 qname + ":" + std::to_string(lineno) +
                     ": expected 'U V' or 'U V DUDX DVDX DUDY DVDY', got '" + shown + "'"});
        }
        Query q;
        q.u = sq.u;
        q.v = sq.v;
        q.fp = sq.fp;
        qs.push_back(q);
    }
    for (const Query& q : qs) emit(a, sampler.value(), q, out);
    return texkit_cli::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{
        "texsample: filtered texture lookups with every texkit method (docs/sampling.md)"};
    app.set_version_flag("--version", texkit_cli::version_string("texsample"));
    texkit_cli::set_formatter(app);
    Args a;
    texkit_cli::add_limit_options(app, &a.limits);
    std::string methods;
    for (auto m : texkit::all_sample_methods())
        methods += (methods.empty() ? "" : "|") + std::string(texkit::to_string(m));
    app.add_option("file", a.file,
                   "Texture: any image, a mip-mapped file, a rip-map (texgen ripmap) or a "
                   "summed-area table (texgen sat)")
        ->required();
    app.add_option("--uv", a.uv, "Lookup position U,V (0,0 = top-left corner)");
    app.add_option("--dx", a.dx, "Derivatives DUDX,DVDX in uv units per pixel");
    app.add_option("--dy", a.dy, "Derivatives DUDY,DVDY in uv units per pixel");
    app.add_option("--queries", a.queries,
                   "Read queries from FILE ('-' = stdin): one per line, 'U V' or "
                   "'U V DUDX DVDX DUDY DVDY'; # comments");
    app.add_option("--box", a.box,
                   "Average over texels X0<=x<X1, Y0<=y<Y1 (row 0 at the top) from the "
                   "file's SAT (exact) or rip-map (best level)");
    app.add_option("--method", a.method, "Filtering method: " + methods);
    app.add_option("--wrap", a.wrap,
                   "Wrap mode for both axes (default: the file's wrapmodes, else clamp)");
    app.add_option("--swrap", a.swrap, "Horizontal wrap mode");
    app.add_option("--twrap", a.twrap, "Vertical wrap mode");
    app.add_option("--cubic", a.cubic, "Bicubic kernel: catmull-rom|mitchell|bspline");
    app.add_flag("--cubic-clamp", a.cubic_clamp,
                 "Clamp bicubic results to the range of the 16 taps (no overshoot)");
    app.add_option("--samples", a.samples, "Supersample: N x N samples per footprint");
    app.add_option("--seed", a.seed, "Supersample jitter seed");
    app.add_option("--max-aniso", a.max_aniso,
                   "Anisotropy limit for aniso probes and the EWA eccentricity bound");
    app.add_option("--tolerance", a.tolerance,
                   "auto: the RMS error accepted (value units of a [0,1] texture); auto "
                   "picks the cheapest method expected to meet it")
        ->capture_default_str();
    app.add_option("--nan", a.nan,
                   "NaN/Inf texels: refuse (exit 4) | black | neighbors (repair)")
        ->capture_default_str();
    app.add_option("--colorspace", a.colorspace,
                   "Colour space of a plain image file (default: its tag, else srgb for "
                   "8/16-bit, linear for float); values are returned linear");
    texkit_cli::add_json_flag(app, &a.json);  // errors too: one JSON object
    bool quiet = false;
    app.add_flag("-q,--quiet", quiet,
                 "Print no values: only the exit code (and an error line) says whether "
                 "every lookup succeeded");
    texkit_cli::add_threads_option(app, &a.threads);
    texkit_cli::add_verbose_flag(app);
    texkit_cli::set_examples(
        app, {"texsample albedo.tx.exr --uv 0.25,0.5 --dx 0.01,0 --dy 0,0.01 --method ewa",
              "texsample albedo.sat.exr --box 0,0,16,16 --json",
              "texsample albedo.tx.exr --queries queries.txt --method trilinear"});
    if (texkit_cli::maybe_print_help_markdown(app, kProg, argc, argv)) return 0;
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return texkit_cli::handle_parse_error(app, e, kProg);
    }
    texkit_cli::silence_library_stderr();
    texkit_cli::log_options(kProg, app);
    if (quiet && !std::freopen("/dev/null", "w", stdout)) return texkit_cli::kExitInternal;
    return texkit_cli::run_guarded(kProg, [&] { return run(a); });
}
