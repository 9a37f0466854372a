// tools/texbench/engine/bench_chart.h: `texbench chart`: every sampling method rendered on
// one scene, its error against the scene's reference set against its cost, written out as
// images, tables, a chart and an HTML page (docs/methods.md).
//
// What is measured, per configuration (chart_configurations):
// - error against the reference over the hit pixels (image_metrics.h): RMSE, PSNR, max
//   abs error, SSIM. The reference is the analytic one where the scene has it
//   (scene.h analytic_reference), else supersampled_reference with
//   ChartOptions::reference_spp (>= 512) sub-rays per pixel; the report says which.
// - texels read per hit pixel (the sampler's own count): the chart's cost, a
//   deterministic figure (the same on any machine and load), on the x axis.
// - time per pixel, in ns per hit pixel: `warmup` untimed runs, then the median, minimum
//   and maximum of `repeats` timed runs of render_scene's sampling loop; once on one
//   thread and once on `threads` (0: all cores). Wall-clock times: they depend on the
//   machine's load, so they are reported (table, JSON) but decide nothing.
// The Pareto front (minimise both texels per pixel and RMSE): a configuration is on it
// when no other reads at most as many texels and is strictly more accurate, or reads
// strictly fewer and is at most as inaccurate.
// Auto is charted once per tolerance of ChartOptions::auto_tolerances ("auto:0.01");
// check_auto_front states, per tolerance, whether auto is the least configuration that
// meets it (the property tests/unit/test_scene_auto.cpp asserts on every scene).
//
// Files written into the output directory (created if missing; existing files of
// the same names are replaced atomically):
//   reference.exr / reference.png, img_LABEL.exr / .png and err_LABEL.png per
//   configuration (LABEL with ':' as '_'), mip_level_continuous.png and
//   mip_level_rounded.png (Williams' D at each pixel, false-coloured over [0, levels-1]),
//   results.csv, results.json, chart.svg, chart.png (RMSE against ns/pixel, both log
//   scales, drawn with cairo) and index.html (self-contained: relative links, inline
//   CSS, no script). PNG previews of colour images are sRGB-encoded from linear values
//   clamped to [0, 1]; heat maps use a common scale (the largest max error, at least
//   1/255) so that they compare across methods.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "engine/image_metrics.h"
#include "engine/scene.h"
#include "texkit/core/result.h"
#include "texkit/sample/sampler.h"

namespace texkit {

struct ChartConfig {
    std::string label;  // "trilinear", "aniso:8", "bicubic:mitchell", "supersample:4"
    SampleOptions options;
};

// Every method of all_sample_methods() in order with its default options, expanded
// by its main setting: max_aniso 2/4/8/16 for aniso and ewa, the three cubic kernels
// for bicubic, N = 2/4/8/16 for supersample, one auto per tolerance ("auto:0.005";
// max_aniso 16). wrap_s / wrap_t are set on each.
std::vector<ChartConfig> chart_configurations(WrapMode wrap_s, WrapMode wrap_t,
                                              const std::vector<float>& auto_tolerances = {
                                                  0.005f, 0.01f, 0.02f});

struct ChartOptions {
    int repeats = 3;     // timed runs per configuration and thread count (>= 1)
    int warmup = 1;      // untimed runs before them (>= 0)
    bool timing = true;  // false: no timed runs (errors and texels only; the tests)
    int width = 0;       // > 0 with height: override the scene's output size
    int height = 0;
    int threads = 0;             // the multi-threaded timing (0: all cores)
    int reference_spp = 512;     // supersampled reference (>= 512 unless allow_low_spp)
    bool allow_low_spp = false;  // tests only: permit reference_spp < 512
    // Supersampled references' RMSE against the analytic one at these counts (only
    // for scenes with an analytic reference; empty: skip).
    std::vector<int> convergence_spp{4, 16, 64, 256};
    // The reference's pixel filter. Gaussian (scene.h) uses the supersampled reference
    // even where an analytic (box) one exists: the continuous checkerboard, or the
    // texture's bilinear reconstruction, integrated under the Gaussian.
    PixelFilter pixel_filter = PixelFilter::Box;
    std::vector<float> auto_tolerances{0.005f, 0.01f, 0.02f};  // each in (0, 1]
    std::function<bool(float)> progress;  // fraction done; returning false cancels
};

struct ChartEntry {
    ChartConfig config;
    ImageMetrics metrics;
    double ns_per_pixel_single = 0;               // median, one thread (0 without timing)
    double ns_per_pixel_multi = 0;                // median, ChartReport::threads threads
    double ns_single_min = 0, ns_single_max = 0;  // the spread of the timed runs
    double ns_multi_min = 0, ns_multi_max = 0;
    double texels_per_pixel = 0;
    bool pareto = false;
    std::string image_png, image_exr, heatmap_png;  // file names inside the directory
};

struct ChartReport {
    std::string scene_path, scene_name, scene_kind;
    int width = 0, height = 0;
    uint64_t hit_pixels = 0;
    int texture_width = 0, texture_height = 0, texture_levels = 0;
    std::string reference;  // "analytic" or "supersampled"
    int reference_spp = 0;  // sub-rays per pixel actually used (0 for analytic)
    PixelFilter pixel_filter = PixelFilter::Box;  // the reference's
    double reference_seconds = 0;
    std::vector<std::pair<int, double>> convergence;  // (spp, RMSE vs analytic)
    int threads = 1;
    int repeats = 1;
    int warmup = 0;
    bool timed = true;
    double heatmap_scale = 0;
    double total_seconds = 0;
    std::vector<ChartEntry> entries;
};

// Runs the whole chart. Errors: the scene's (load_scene: InputNotFound / InputUnreadable
// / InvalidArgument naming the key), the texture's, InvalidArgument for options out of
// range, OutputError for the directory or any file, Cancelled.
Result<ChartReport> run_chart(const std::string& scene_path, const std::string& out_dir,
                              const ChartOptions& options);

// Everything run_chart measures, without writing files (and without timing when
// options.timing is false): the tests' entry point. Same errors, less OutputError.
Result<ChartReport> measure_chart(const std::string& scene_path,
                                  const ChartOptions& options);

// Marks ChartEntry::pareto (the header's rule) on `entries`.
void mark_pareto_front(std::vector<ChartEntry>& entries);

// Auto against the fixed configurations (every entry whose method is neither auto nor
// supersample: supersampling is the reference's own estimator, not a candidate, as in
// scene_plan.h) at one tolerance, from the chart's own figures (RMSE and texels per pixel;
// never time).
struct AutoFrontCheck {
    double tolerance = 0;
    const ChartEntry* auto_entry = nullptr;      // "auto:T" (null: not charted)
    const ChartEntry* cheapest_fixed = nullptr;  // least texels among fixed RMSE <= T
    bool auto_meets = false;                     // auto's RMSE <= T
    // ok: no fixed configuration can meet T, or auto meets it and no fixed one that
    // meets it reads fewer texels per pixel.
    bool ok = false;
};
AutoFrontCheck check_auto_front(const ChartReport& report, double tolerance);
// The chart label of auto at a tolerance: "auto:0.005", "auto:0.01", "auto:0.02".
std::string auto_label(double tolerance);

// The chart drawing on its own, for other benches (texbench encode): labelled points
// on log-log axes (y <= 0 or non-finite is drawn at the axis' ends), the `front` ones
// red and joined in order of x, the others blue; labels placed clear of points and
// of each other. Writes DIR/chart.svg and DIR/chart.png atomically (OutputError).
struct ChartPoint {
    std::string label;
    double x = 0, y = 0;
    bool front = false;
};
struct ChartPlot {
    std::string title, x_title, y_title;
    std::vector<ChartPoint> points;
};
Status write_chart_plot(const std::string& dir, const ChartPlot& plot);
// A text file written atomically (OutputError), and text escaped for HTML.
Status write_text(const std::filesystem::path& path, const std::string& text);
std::string html_escape(const std::string& text);

// The JSON summary (every figure; what results.json holds). Non-finite numbers are
// written as null.
std::string chart_report_json(const ChartReport& report);

}  // namespace texkit
