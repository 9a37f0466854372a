// texbench prefilter (bench_prefilter.h): sample count and method against error and time
// for the GGX radiance prefilter.
#include "engine/bench_prefilter.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "engine/bench_chart.h"
#include "texkit/core/exec.h"
#include "texkit/envmap/prefilter.h"
#include "texkit/envmap/prefilter_reference.h"
#include "texkit/jobs/envmap_io.h"

namespace texkit {
namespace {

namespace fs = std::filesystem;

// The built-in sky: a smooth gradient and a small bright sun (about 3 degrees wide, 40
// times the sky), so low roughness levels see a sharp feature and plain importance
// sampling aliases on it. 1024 x 512 lat-long, RGB, linear.
EnvImage builtin_sky() {
    const Dir3 sun = normalize({0.4, 0.6, 0.7});
    Image img(1024, 512, 3);
    for (int y = 0; y < 512; ++y)
        for (int x = 0; x < 1024; ++x) {
            const Dir3 d = latlong_direction((x + 0.5) / 1024, (y + 0.5) / 512);
            const double cosang = d.x * sun.x + d.y * sun.y + d.z * sun.z;
            const double s = 40 * std::exp((cosang - 1) / 0.0015);
            const double sky = 0.3 + 0.5 * std::max(0.0, d.y) + 0.1 * d.x;
            img.at(x, y, 0) = float(sky * 0.8 + s);
            img.at(x, y, 1) = float(sky * 0.9 + s);
            img.at(x, y, 2) = float(sky * 1.2 + s * 0.9);
        }
    EnvImage e;
    e.projection = EnvProjection::LatLong;
    e.planes.push_back(std::move(img));
    return e;
}

struct Probe {
    int face, x, y;
};

// `count` texel centres of each level > 0 (face size max(1, n >> l)), from a fixed seed.
std::vector<std::vector<Probe>> pick_probes(int n, int levels, int count) {
    std::mt19937 rng(7);
    std::vector<std::vector<Probe>> probes(static_cast<size_t>(levels));
    for (int l = 1; l < levels; ++l) {
        const unsigned m = unsigned(std::max(1, n >> l));
        for (int k = 0; k < count; ++k)
            probes[size_t(l)].push_back({int(rng() % 6), int(rng() % m), int(rng() % m)});
    }
    return probes;
}

Dir3 probe_direction(const Probe& p, int n) {
    return cube_direction(p.face, (p.x + 0.5) / n, (p.y + 0.5) / n);
}

// truth[l][k * C + c]: radiance_reference at probe k of level l, colour channel c.
std::vector<std::vector<double>> reference_values(
    const EnvSampler& src, int C, const std::vector<double>& roughness, int n,
    const std::vector<std::vector<Probe>>& probes, const Executor& exec) {
    std::vector<std::vector<double>> truth(probes.size());
    const int channels = src.channels();
    const EnvFunction L = [&](Dir3 d, double* out) {
        float v[16];
        src.sample_point(d, v);
        for (int c = 0; c < channels; ++c) out[c] = v[c];
    };
    for (size_t l = 1; l < probes.size(); ++l) {
        const double alpha = roughness[l] * roughness[l];
        const int m = std::max(1, n >> l);
        truth[l].resize(probes[l].size() * size_t(C));
        exec.parallel_for(0, probes[l].size(), 1, [&](size_t k0, size_t k1) {
            std::vector<double> out(static_cast<size_t>(channels));
            for (size_t k = k0; k < k1; ++k) {
                radiance_reference(L, channels, probe_direction(probes[l][k], m), alpha,
                                   out.data());
                for (int c = 0; c < C; ++c) truth[l][k * size_t(C) + size_t(c)] = out[c];
            }
        });
    }
    return truth;
}

// The row's relative RMS errors against the truth.
void row_errors(const RadianceCube& cube, int C,
                const std::vector<std::vector<Probe>>& probes,
                const std::vector<std::vector<double>>& truth, PrefilterRow* row) {
    double total = 0;
    for (size_t l = 1; l < probes.size(); ++l) {
        double se = 0, ss = 0;
        for (size_t k = 0; k < probes[l].size(); ++k) {
            const Probe& p = probes[l][k];
            for (int c = 0; c < C; ++c) {
                const double want = truth[l][k * size_t(C) + size_t(c)];
                const double got = cube.levels[l].planes[size_t(p.face)].at(p.x, p.y, c);
                se += (got - want) * (got - want);
                ss += want * want;
            }
        }
        const double e = ss > 0 ? std::sqrt(se / ss) : std::sqrt(se);
        row->level_error.push_back(e);
        row->level_samples.push_back(cube.samples[l]);
        total += e * e;
    }
    row->error = probes.size() > 1 ? std::sqrt(total / double(probes.size() - 1)) : 0;
}

Status check_options(const PrefilterBenchOptions& o) {
    if (o.face_size < 4 || o.levels < 2 || (o.face_size >> (o.levels - 1)) < 1)
        return {ErrorCode::InvalidArgument,
                "the face size must be >= 4 and keep faces of at least 1 at the last of "
                "at least 2 levels"};
    if (o.directions < 1 || o.repeats < 1 || o.warmup < 0)
        return {ErrorCode::InvalidArgument,
                "directions and repeats must be >= 1, warm-up runs >= 0"};
    for (int k : o.samples)
        if (k < 1) return {ErrorCode::InvalidArgument, "sample counts must be >= 1"};
    if (o.samples.empty() && !o.include_auto)
        return {ErrorCode::InvalidArgument, "no sample count to measure"};
    return {};
}

// One row: the prefilter `warmup + repeats` times (once without timing), its errors.
Result<PrefilterRow> measure_row(const EnvImage& input, const PrefilterBenchOptions& o,
                                 bool filtered, int samples, int C,
                                 const std::vector<std::vector<Probe>>& probes,
                                 const std::vector<std::vector<double>>& truth,
                                 const Executor& exec) {
    RadianceOptions ro;
    ro.face_size = o.face_size;
    ro.levels = o.levels;
    ro.samples = samples;
    ro.filtered = filtered;
    PrefilterRow row;
    row.method = filtered ? "filtered" : "importance";
    row.samples = samples;
    std::vector<double> times;
    const int runs = o.timing ? o.warmup + o.repeats : 1;
    Result<RadianceCube> cube = Error{ErrorCode::Internal, "not run"};
    for (int r = 0; r < runs; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        cube = prefilter_radiance(input, ro, exec);
        if (!cube) return cube.error();
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (!o.timing || r >= o.warmup) times.push_back(s);
    }
    std::sort(times.begin(), times.end());
    row.seconds = times[times.size() / 2];
    row.seconds_min = times.front();
    row.seconds_max = times.back();
    row_errors(cube.value(), C, probes, truth, &row);
    return row;
}

void mark_front(std::vector<PrefilterRow>& rows) {
    for (PrefilterRow& a : rows) {
        a.front = true;
        for (const PrefilterRow& b : rows)
            if ((b.seconds <= a.seconds && b.error < a.error) ||
                (b.seconds < a.seconds && b.error <= a.error))
                a.front = false;
    }
}

}  // namespace

std::string PrefilterRow::label() const {
    return method + " " + (samples > 0 ? std::to_string(samples) : std::string("auto"));
}

Result<PrefilterBenchReport> measure_prefilter_bench(const PrefilterBenchOptions& o) {
    if (Status s = check_options(o); !s) return s;
    EnvImage input;
    if (o.input.empty()) {
        input = builtin_sky();
    } else {
        auto read = read_env(o.input, std::nullopt);
        if (!read) return read.error();
        input = std::move(read.value());
    }
    const Executor exec(o.threads);
    auto sampler = EnvSampler::create(input, exec);
    if (!sampler) return sampler.error();
    PrefilterBenchReport rep;
    rep.input = o.input.empty() ? "built-in sky" : o.input;
    rep.face_size = o.face_size;
    rep.levels = o.levels;
    rep.directions = o.directions;
    rep.threads = exec.threads();
    for (int l = 0; l < o.levels; ++l)
        rep.roughness.push_back(level_roughness(RoughnessMap::Linear, l, o.levels));
    const int C = std::min(3, input.channels());
    const auto probes = pick_probes(o.face_size, o.levels, o.directions);
    const auto truth =
        reference_values(sampler.value(), C, rep.roughness, o.face_size, probes, exec);
    std::vector<int> counts = o.samples;
    if (o.include_auto) counts.push_back(0);
    for (bool filtered : {false, true})
        for (int k : counts) {
            auto row = measure_row(input, o, filtered, k, C, probes, truth, exec);
            if (!row) return row.error();
            rep.rows.push_back(std::move(row.value()));
        }
    mark_front(rep.rows);
    return rep;
}

std::string prefilter_bench_json(const PrefilterBenchReport& rep) {
    nlohmann::json rows = nlohmann::json::array();
    for (const PrefilterRow& r : rep.rows)
        rows.push_back({{"label", r.label()},
                        {"method", r.method},
                        {"samples", r.samples},
                        {"level_samples", r.level_samples},
                        {"level_error", r.level_error},
                        {"error", r.error},
                        {"seconds", r.seconds},
                        {"seconds_min", r.seconds_min},
                        {"seconds_max", r.seconds_max},
                        {"pareto", r.front}});
    const nlohmann::json j = {{"input", rep.input},
                              {"face_size", rep.face_size},
                              {"levels", rep.levels},
                              {"roughness", rep.roughness},
                              {"directions", rep.directions},
                              {"threads", rep.threads},
                              {"error", "relative RMS against radiance_reference"},
                              {"rows", rows}};
    return j.dump(2);
}

namespace {

std::string page(const PrefilterBenchReport& rep) {
    std::ostringstream h;
    h << "<!doctype html><html><head><meta charset=\"utf-8\"><title>texbench "
         "prefilter</title><style>body{font-family:sans-serif}td,th{padding:2px "
         "8px;text-align:right}</style></head><body><h1>texbench prefilter: "
      << html_escape(rep.input) << "</h1><p>GGX radiance, faces " << rep.face_size << ", "
      << rep.levels << " levels, " << rep.directions
      << " directions per level against brute-force quadrature; " << rep.threads
      << " threads.</p><img src=\"chart.svg\" alt=\"chart\"><table><tr><th>row</th>"
         "<th>error</th><th>seconds (median)</th><th>min</th><th>max</th>"
         "<th>per level</th><th>front</th></tr>";
    for (const PrefilterRow& r : rep.rows) {
        h << "<tr><td>" << html_escape(r.label()) << "</td><td>" << r.error << "</td><td>"
          << r.seconds << "</td><td>" << r.seconds_min << "</td><td>" << r.seconds_max
          << "</td><td>";
        for (size_t l = 0; l < r.level_error.size(); ++l)
            h << (l ? ", " : "") << r.level_error[l] << " (K " << r.level_samples[l] << ")";
        h << "</td><td>" << (r.front ? "yes" : "") << "</td></tr>";
    }
    h << "</table></body></html>\n";
    return h.str();
}

}  // namespace

Result<PrefilterBenchReport> run_prefilter_bench(const PrefilterBenchOptions& o,
                                                 const std::string& out_dir) {
    if (Status s = check_options(o); !s) return s;
    std::error_code ec;
    fs::create_directories(out_dir, ec);
    if (ec) return Error{ErrorCode::OutputError, out_dir + ": " + ec.message()};
    auto rep = measure_prefilter_bench(o);
    if (!rep) return rep;
    ChartPlot plot;
    plot.title = "texbench prefilter: " + rep->input;
    plot.x_title = "seconds (log scale; prefilter_radiance, wall clock)";
    plot.y_title = "relative RMS error against brute force (log scale)";
    for (const PrefilterRow& r : rep->rows)
        plot.points.push_back({r.label(), r.seconds, r.error, r.front});
    if (Status s = write_chart_plot(out_dir, plot); !s) return s;
    const fs::path dir(out_dir);
    if (Status s = write_text(dir / "results.json", prefilter_bench_json(rep.value())); !s)
        return s;
    if (Status s = write_text(dir / "index.html", page(rep.value())); !s) return s;
    return rep;
}

}  // namespace texkit
