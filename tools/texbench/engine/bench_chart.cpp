// texbench chart: render a scene with every sampling configuration, measure error and
// cost, and write images, tables, the chart (cairo) and an HTML page
// (tools/texbench/engine/bench_chart.h).
#include "engine/bench_chart.h"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/scene.h"
#include "texkit/core/color.h"
#include "texkit/io/io.h"

namespace texkit {
namespace {

namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string file_label(const std::string& label) {
    std::string s = label;
    for (char& c : s)
        if (c == ':') c = '_';
    return s;
}

// A 3-channel display copy: linear -> sRGB-encoded, clamped to [0, 1]; grey images
// replicate their first channel.
Image display_copy(ConstImageView v) {
    Image out(v.width, v.height, 3);
    for (int y = 0; y < v.height; ++y)
        for (int x = 0; x < v.width; ++x) {
            const float* p = v.pixel(x, y);
            for (int c = 0; c < 3; ++c) {
                double val = p[v.channels >= 3 ? c : 0];
                if (!std::isfinite(val)) val = c == 1 ? 1 : 0;  // NaN shows green
                out.at(x, y, c) = float(linear_to_srgb(std::clamp(val, 0.0, 1.0)));
            }
        }
    return out;
}

Status write_png(const std::string& path, ConstImageView v) {
    WriteOptions wo;
    wo.type = PixelType::UInt8;
    return write_image(path, v, wo);
}

// Writes a colour image as EXR (linear, half) and an sRGB PNG preview.
Status write_pair(const fs::path& dir, const std::string& stem, ConstImageView v) {
    if (Status s = write_image((dir / (stem + ".exr")).string(), v); !s) return s;
    Image d = display_copy(v);
    return write_png((dir / (stem + ".png")).string(), d.cview());
}

// Williams' D per pixel as a false-coloured image over [0, levels - 1].
Image mip_level_image(const Scene& scene, const std::vector<ScenePixel>& px, int tw, int th,
                      int levels, bool rounded) {
    Image img(scene.width, scene.height, 3);
    const double top = std::max(1, levels - 1);
    for (int y = 0; y < scene.height; ++y)
        for (int x = 0; x < scene.width; ++x) {
            const ScenePixel& p = px[size_t(y) * size_t(scene.width) + size_t(x)];
            float* o = img.view().pixel(x, y);
            if (!p.hit) {
                o[0] = o[1] = o[2] = 0.5f;
                continue;
            }
            const double ax = p.fp.dudx * tw, ay = p.fp.dvdx * th;
            const double bx = p.fp.dudy * tw, by = p.fp.dvdy * th;
            const double L = std::max(std::hypot(ax, ay), std::hypot(bx, by));
            double d = std::isfinite(L) ? (L > 0 ? std::log2(L) : -1e9) : 1e9;
            if (std::isnan(L)) d = 0;
            d = std::clamp(d, 0.0, top);
            if (rounded) d = std::round(d);
            false_colour(d / top, o);
        }
    return img;
}

// ---- The chart ----------------------------------------------------------------------

constexpr double kChartW = 900, kChartH = 600;
constexpr double kLeft = 80, kRight = 30, kTop = 50, kBottom = 60;
// Point colours (also what the page test looks for): Pareto-front red, others blue.
constexpr double kFront[3] = {214 / 255.0, 39 / 255.0, 40 / 255.0};
constexpr double kOther[3] = {31 / 255.0, 119 / 255.0, 180 / 255.0};

struct LogAxis {
    double lo = 0, hi = 1;  // decades (log10)
    void fit(double vmin, double vmax) {
        lo = std::floor(std::log10(vmin));
        hi = std::ceil(std::log10(vmax));
        if (hi <= lo) hi = lo + 1;
    }
    double frac(double v) const { return (std::log10(v) - lo) / (hi - lo); }
};

double plotted_rmse(double r) {
    if (!std::isfinite(r)) return 1e3;
    return std::max(r, 1e-7);
}

struct Box {
    double x0, y0, x1, y1;
    bool overlaps(const Box& o) const {
        return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1;
    }
};

// Where a label goes: its text origin (tx, ty), and whether a leader line joins it to
// its point at (ax, ay) (the label's nearest corner).
struct LabelSpot {
    double tx = 0, ty = 0;
    bool leader = false;
    double ax = 0, ay = 0;
};

constexpr double kLabelFont = 10;

// Greedy label placement: labels in order of the points' x, each at the first of a
// ring of candidate offsets (nearest first, then 2x, 3x ... farther with a leader line)
// whose box stays inside the plot and overlaps no point and no label placed before it.
// The last resort (nothing free within 8 rings) is the nearest spot, overlapping.
// Cost: O(n^2 * candidates) box tests, n the configurations (~30).
std::vector<LabelSpot> place_labels(cairo_t* cr, const ChartPlot& plot_data,
                                    const std::vector<Box>& points, double pw, double ph) {
    cairo_set_font_size(cr, kLabelFont);
    const size_t n = plot_data.points.size();
    std::vector<size_t> order(n);
    for (size_t i = 0; i < n; ++i) order[i] = i;
    std::sort(order.begin(), order.end(),
              [&](size_t a, size_t b) { return points[a].x0 < points[b].x0; });
    const Box plot{kLeft, kTop, kLeft + pw, kTop + ph};
    std::vector<Box> taken = points;
    std::vector<LabelSpot> out(n);
    // Directions (unit offsets of the label's anchor corner from the point centre).
    const double dirs[8][2] = {{1, -1}, {1, 1},  {-1, -1}, {-1, 1},
                               {1, 0},  {-1, 0}, {0, -1},  {0, 1}};
    for (size_t i : order) {
        cairo_text_extents_t te;
        cairo_text_extents(cr, plot_data.points[i].label.c_str(), &te);
        const double w = te.x_advance + 2, h = kLabelFont + 2;
        const double cx = 0.5 * (points[i].x0 + points[i].x1),
                     cy = 0.5 * (points[i].y0 + points[i].y1);
        bool placed = false;
        Box first{};
        LabelSpot first_spot;
        for (int ring = 1; ring <= 8 && !placed; ++ring)
            for (const auto& d : dirs) {
                const double r = 7.0 * ring;
                const double ax = cx + d[0] * r, ay = cy + d[1] * r;
                // The box hangs off the anchor away from the point.
                const double bx0 = d[0] > 0 ? ax : (d[0] < 0 ? ax - w : ax - w / 2);
                const double by0 = d[1] > 0 ? ay : (d[1] < 0 ? ay - h : ay - h / 2);
                const Box b{bx0, by0, bx0 + w, by0 + h};
                LabelSpot sp{bx0 + 1, by0 + h - 3, ring > 1, ax, ay};
                if (ring == 1 && &d == &dirs[0]) first = b, first_spot = sp;
                if (b.x0 < plot.x0 || b.x1 > plot.x1 || b.y0 < plot.y0 || b.y1 > plot.y1)
                    continue;
                bool free = true;
                for (const Box& t : taken)
                    if (b.overlaps(t)) {
                        free = false;
                        break;
                    }
                if (!free) continue;
                taken.push_back(b);
                out[i] = sp;
                placed = true;
                break;
            }
        if (!placed) {
            taken.push_back(first);
            out[i] = first_spot;
        }
    }
    return out;
}

// The plot area and its two log axes, fitted to the points.
struct PlotFrame {
    double pw = kChartW - kLeft - kRight, ph = kChartH - kTop - kBottom;
    LogAxis ax, ay;
    double X(double v) const { return kLeft + ax.frac(std::max(v, 1e-3)) * pw; }
    double Y(double v) const { return kTop + (1 - ay.frac(plotted_rmse(v))) * ph; }
};

PlotFrame fit_frame(const ChartPlot& plot) {
    double xmin = 1e300, xmax = 0, ymin = 1e300, ymax = 0;
    for (const ChartPoint& e : plot.points) {
        const double x = std::max(e.x, 1e-3);
        const double y = plotted_rmse(e.y);
        xmin = std::min(xmin, x);
        xmax = std::max(xmax, x);
        ymin = std::min(ymin, y);
        ymax = std::max(ymax, y);
    }
    PlotFrame f;
    f.ax.fit(xmin, xmax);
    f.ay.fit(ymin, ymax);
    return f;
}

// Decade grid lines with their tick labels, the frame, the axis titles and the title.
void draw_axes(cairo_t* cr, const ChartPlot& plot, const PlotFrame& f) {
    const double pw = f.pw, ph = f.ph;
    cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                           CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_line_width(cr, 1);
    cairo_set_font_size(cr, 11);
    auto tick = [&](double d, double lx, double ly) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "1e%d", int(d));
        cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
        cairo_move_to(cr, lx, ly);
        cairo_show_text(cr, buf);
    };
    for (double d = f.ax.lo; d <= f.ax.hi + 1e-9; d += 1) {
        const double x = kLeft + (d - f.ax.lo) / (f.ax.hi - f.ax.lo) * pw;
        cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
        cairo_move_to(cr, x, kTop);
        cairo_line_to(cr, x, kTop + ph);
        cairo_stroke(cr);
        tick(d, x - 10, kTop + ph + 16);
    }
    for (double d = f.ay.lo; d <= f.ay.hi + 1e-9; d += 1) {
        const double y = kTop + (1 - (d - f.ay.lo) / (f.ay.hi - f.ay.lo)) * ph;
        cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
        cairo_move_to(cr, kLeft, y);
        cairo_line_to(cr, kLeft + pw, y);
        cairo_stroke(cr);
        tick(d, kLeft - 40, y + 4);
    }
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    cairo_rectangle(cr, kLeft, kTop, pw, ph);
    cairo_stroke(cr);
    cairo_set_font_size(cr, 13);
    cairo_move_to(cr, kLeft + pw / 2 - 150, kChartH - 18);
    cairo_show_text(cr, plot.x_title.c_str());
    cairo_save(cr);
    cairo_move_to(cr, 22, kTop + ph / 2 + 110);
    cairo_rotate(cr, -kPi / 2);
    cairo_show_text(cr, plot.y_title.c_str());
    cairo_restore(cr);
    cairo_set_font_size(cr, 15);
    cairo_move_to(cr, kLeft, 30);
    cairo_show_text(cr, plot.title.c_str());
}

// The Pareto front, joined in order of cost.
void draw_front(cairo_t* cr, const ChartPlot& plot, const PlotFrame& f) {
    std::vector<const ChartPoint*> front;
    for (const ChartPoint& e : plot.points)
        if (e.front) front.push_back(&e);
    std::sort(front.begin(), front.end(),
              [](const ChartPoint* a, const ChartPoint* b) { return a->x < b->x; });
    cairo_set_source_rgb(cr, kFront[0], kFront[1], kFront[2]);
    cairo_set_line_width(cr, 2);
    for (size_t i = 0; i < front.size(); ++i) {
        const double x = f.X(front[i]->x), y = f.Y(front[i]->y);
        if (i == 0)
            cairo_move_to(cr, x, y);
        else
            cairo_line_to(cr, x, y);
    }
    if (front.size() > 1) cairo_stroke(cr);
    cairo_new_path(cr);
}

// Leader lines (grey) from a point to a label placed away from it, then the points
// (one filled circle each: the only red/blue fills of the chart) and the labels.
void draw_points(cairo_t* cr, const ChartPlot& plot, const PlotFrame& f) {
    std::vector<Box> points;
    for (const ChartPoint& e : plot.points) {
        const double x = f.X(e.x), y = f.Y(e.y);
        points.push_back({x - 6, y - 6, x + 6, y + 6});
    }
    const std::vector<LabelSpot> spots = place_labels(cr, plot, points, f.pw, f.ph);
    cairo_set_line_width(cr, 0.7);
    for (size_t i = 0; i < plot.points.size(); ++i) {
        if (!spots[i].leader) continue;
        const Box& b = points[i];
        cairo_set_source_rgb(cr, 0.55, 0.55, 0.55);
        cairo_move_to(cr, 0.5 * (b.x0 + b.x1), 0.5 * (b.y0 + b.y1));
        cairo_line_to(cr, spots[i].ax, spots[i].ay);
        cairo_stroke(cr);
    }
    cairo_set_font_size(cr, kLabelFont);
    for (size_t i = 0; i < plot.points.size(); ++i) {
        const ChartPoint& e = plot.points[i];
        const double x = f.X(e.x), y = f.Y(e.y);
        const double* col = e.front ? kFront : kOther;
        cairo_set_source_rgb(cr, col[0], col[1], col[2]);
        cairo_new_path(cr);
        cairo_arc(cr, x, y, e.front ? 5.5 : 4.5, 0, 2 * kPi);
        cairo_fill(cr);
        cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
        cairo_move_to(cr, spots[i].tx, spots[i].ty);
        cairo_show_text(cr, e.label.c_str());
    }
}

void draw_chart(cairo_t* cr, const ChartPlot& plot) {
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_rectangle(cr, 0, 0, kChartW, kChartH);
    cairo_fill(cr);
    const PlotFrame f = fit_frame(plot);
    draw_axes(cr, plot, f);
    draw_front(cr, plot, f);
    draw_points(cr, plot, f);
}

}  // namespace

Status write_chart_plot(const std::string& dir_name, const ChartPlot& plot) {
    const fs::path dir(dir_name);
    {
        AtomicFile f((dir / "chart.svg").string());
        cairo_surface_t* s =
            cairo_svg_surface_create(f.temp_path().c_str(), kChartW, kChartH);
        cairo_t* cr = cairo_create(s);
        draw_chart(cr, plot);
        const cairo_status_t st = cairo_status(cr);
        cairo_destroy(cr);
        cairo_surface_finish(s);
        const cairo_status_t st2 = cairo_surface_status(s);
        cairo_surface_destroy(s);
        if (st != CAIRO_STATUS_SUCCESS || st2 != CAIRO_STATUS_SUCCESS)
            return {ErrorCode::OutputError, f.path() + ": cannot write the chart (cairo: " +
                                                cairo_status_to_string(st ? st : st2) +
                                                ")"};
        if (Status c = f.commit(); !c) return c;
    }
    AtomicFile f((dir / "chart.png").string());
    cairo_surface_t* s =
        cairo_image_surface_create(CAIRO_FORMAT_ARGB32, int(kChartW), int(kChartH));
    cairo_t* cr = cairo_create(s);
    draw_chart(cr, plot);
    cairo_destroy(cr);
    const cairo_status_t st = cairo_surface_write_to_png(s, f.temp_path().c_str());
    cairo_surface_destroy(s);
    if (st != CAIRO_STATUS_SUCCESS)
        return {ErrorCode::OutputError, f.path() + ": cannot write the chart (cairo: " +
                                            cairo_status_to_string(st) + ")"};
    return f.commit();
}

namespace {

Status write_chart_files(const fs::path& dir, const ChartReport& rep) {
    ChartPlot plot;
    plot.title = "texbench chart: " + rep.scene_name + " (" + std::to_string(rep.width) +
                 "x" + std::to_string(rep.height) + ", reference: " + rep.reference + ", " +
                 std::string(to_string(rep.pixel_filter)) + " pixel filter)";
    plot.x_title = "cost: texels read per pixel (log scale; times in the table)";
    plot.y_title = "RMSE vs reference (log scale)";
    for (const ChartEntry& e : rep.entries)
        plot.points.push_back(
            {e.config.label, e.texels_per_pixel, e.metrics.rmse, e.pareto});
    return write_chart_plot(dir.string(), plot);
}

// ---- Tables and page ----------------------------------------------------------------

nlohmann::json num(double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

}  // namespace

Status write_text(const fs::path& path, const std::string& text) {
    AtomicFile f(path.string());
    {
        std::ofstream o(f.temp_path(), std::ios::binary);
        o << text;
        o.flush();
        if (!o) return {ErrorCode::OutputError, path.string() + ": cannot write"};
    }
    return f.commit();
}

namespace {

std::string fmt_g(double v, int prec = 4) {
    if (!std::isfinite(v)) return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
    std::ostringstream os;
    os.precision(prec);
    os << v;
    return os.str();
}

std::string csv_text(const ChartReport& rep) {
    std::ostringstream os;
    os << "label,method,max_aniso,cubic,supersample,rmse,psnr_db,max_abs,ssim,"
          "ns_per_pixel_1thread,ns_per_pixel_mt,texels_per_pixel,pareto,"
          "ns_1thread_min,ns_1thread_max,ns_mt_min,ns_mt_max\n";
    for (const auto& e : rep.entries) {
        const auto& o = e.config.options;
        os << e.config.label << ',' << to_string(o.method) << ',' << o.max_aniso << ','
           << to_string(o.cubic) << ',' << o.supersample << ',' << fmt_g(e.metrics.rmse, 8)
           << ',' << fmt_g(e.metrics.psnr, 8) << ',' << fmt_g(e.metrics.max_abs, 8) << ','
           << fmt_g(e.metrics.ssim, 8) << ',' << fmt_g(e.ns_per_pixel_single, 8) << ','
           << fmt_g(e.ns_per_pixel_multi, 8) << ',' << fmt_g(e.texels_per_pixel, 8) << ','
           << (e.pareto ? 1 : 0) << ',' << fmt_g(e.ns_single_min, 8) << ','
           << fmt_g(e.ns_single_max, 8) << ',' << fmt_g(e.ns_multi_min, 8) << ','
           << fmt_g(e.ns_multi_max, 8) << '\n';
    }
    return os.str();
}

}  // namespace

std::string html_escape(const std::string& s) {
    std::string r;
    for (char c : s) {
        if (c == '<')
            r += "&lt;";
        else if (c == '>')
            r += "&gt;";
        else if (c == '&')
            r += "&amp;";
        else if (c == '"')
            r += "&quot;";
        else
            r += c;
    }
    return r;
}

namespace {

// Fixed positions (the browser test looks there): the chart at (10, 60) 900 x 600 CSS
// px, the reference image at (920, 60) 256 x 256, the two D images below it.
// The page's head, style sheet, title and the four images at fixed positions.
void html_head(std::ostream& h, const ChartReport& rep) {
    const double aspect = double(rep.height) / double(rep.width);
    const int tw = 240, th = std::max(1, int(std::lround(240 * aspect)));
    h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
      << "<title>texbench chart: " << html_escape(rep.scene_name) << "</title>\n"
      << "<style>\n"
         "body{margin:0;font-family:'DejaVu Sans',sans-serif;font-size:13px;"
         "background:#fff;color:#222}\n"
         "h1{position:absolute;left:10px;top:0;margin:0;height:50px;line-height:50px;"
         "font-size:20px;white-space:nowrap;overflow:hidden}\n"
         "#chart{position:absolute;left:10px;top:60px;width:900px;height:600px;"
         "border:0}\n"
         "#reference{position:absolute;left:920px;top:60px;width:256px;height:256px;"
         "object-fit:contain;border:0}\n"
         "#dcont{position:absolute;left:920px;top:340px;width:124px;height:124px;"
         "object-fit:contain}\n"
         "#dround{position:absolute;left:1052px;top:340px;width:124px;height:124px;"
         "object-fit:contain}\n"
         "#side{position:absolute;left:920px;top:470px;width:256px}\n"
         "#main{position:absolute;left:10px;top:680px;right:10px}\n"
         "table{border-collapse:collapse;margin-bottom:20px}\n"
         "td,th{border:1px solid #bbb;padding:2px 6px;text-align:right}\n"
         "td:first-child{text-align:left}\n"
         "tr.front td{background:#fde2e2}\n"
         ".grid{display:flex;flex-wrap:wrap;gap:10px}\n"
         "figure{margin:0;width:"
      << (2 * tw + 6) << "px}\nfigure img{width:" << tw << "px;height:" << th
      << "px;image-rendering:pixelated}\nfigcaption{font-size:12px}\n</style></head>\n"
      << "<body>\n<h1>texbench chart: " << html_escape(rep.scene_name) << " (" << rep.width
      << "x" << rep.height << ")</h1>\n"
      << "<img id=\"chart\" src=\"chart.svg\" alt=\"chart\" width=\"900\" height=\"600\">\n"
      << "<img id=\"reference\" src=\"reference.png\" alt=\"reference\">\n"
      << "<img id=\"dcont\" src=\"mip_level_continuous.png\" alt=\"D continuous\">\n"
      << "<img id=\"dround\" src=\"mip_level_rounded.png\" alt=\"D rounded\">\n";
}

// Beside the chart: what the reference and the D maps are, and the reference's
// convergence.
void html_side(std::ostream& h, const ChartReport& rep) {
    h << "<div id=\"side\"><p>Top: the reference (" << html_escape(rep.reference);
    if (rep.reference_spp > 0) h << ", " << rep.reference_spp << " samples per pixel";
    h << "). Below: Williams' D per pixel, continuous and rounded (black = level 0, "
         "yellow = level "
      << std::max(1, rep.texture_levels - 1) << ").</p>\n";
    if (!rep.convergence.empty()) {
        h << "<p>Supersampled reference against the analytic one:</p><table><tr><th>spp"
             "</th><th>RMSE</th></tr>\n";
        for (const auto& [spp, e] : rep.convergence)
            h << "<tr><td>" << spp << "</td><td>" << fmt_g(e) << "</td></tr>\n";
        h << "</table>\n";
    }
}

// The scene's description and the table of every configuration.
void html_entries(std::ostream& h, const ChartReport& rep) {
    h << "</div>\n<div id=\"main\">\n<p>Scene <b>" << html_escape(rep.scene_path)
      << "</b> (" << rep.scene_kind << "), " << rep.hit_pixels << " hit pixels, texture "
      << rep.texture_width << "x" << rep.texture_height << " (" << rep.texture_levels
      << " levels). Reference: " << html_escape(rep.reference) << ", "
      << to_string(rep.pixel_filter)
      << " pixel filter. Cost is texels read per hit pixel (deterministic). Times are "
         "medians of "
      << rep.repeats << " runs after " << rep.warmup << " warm-up runs, per hit pixel, "
      << "[min, max] beside them, on 1 and on " << rep.threads
      << " threads; wall-clock, so they depend on the machine's load. Red rows: the "
         "Pareto front in cost and RMSE (no configuration is both cheaper and more "
         "accurate).</p>\n"
      << "<table><tr><th>configuration</th><th>RMSE</th><th>PSNR dB</th><th>max err</th>"
         "<th>SSIM</th><th>ns/px 1T</th><th>ns/px "
      << rep.threads << "T</th><th>texels/px</th></tr>\n";
    for (const auto& e : rep.entries)
        h << "<tr" << (e.pareto ? " class=\"front\"" : "") << "><td>"
          << html_escape(e.config.label) << "</td><td>" << fmt_g(e.metrics.rmse)
          << "</td><td>" << fmt_g(e.metrics.psnr) << "</td><td>" << fmt_g(e.metrics.max_abs)
          << "</td><td>" << fmt_g(e.metrics.ssim) << "</td><td>"
          << fmt_g(e.ns_per_pixel_single) << " [" << fmt_g(e.ns_single_min, 3) << ", "
          << fmt_g(e.ns_single_max, 3) << "]</td><td>" << fmt_g(e.ns_per_pixel_multi)
          << " [" << fmt_g(e.ns_multi_min, 3) << ", " << fmt_g(e.ns_multi_max, 3)
          << "]</td><td>" << fmt_g(e.texels_per_pixel) << "</td></tr>\n";
}

// Auto against the fixed configurations, per tolerance.
void html_auto_table(std::ostream& h, const ChartReport& rep) {
    h << "</table>\n<p>Auto against the fixed configurations, per tolerance:</p>"
         "<table><tr><th>tolerance</th><th>auto RMSE</th><th>auto texels/px</th>"
         "<th>cheapest fixed that meets it</th><th>its texels/px</th><th>auto is the "
         "least</th></tr>\n";
    for (const auto& e : rep.entries) {
        if (e.config.options.method != SampleMethod::Auto) continue;
        const AutoFrontCheck c = check_auto_front(rep, e.config.options.tolerance);
        h << "<tr><td>" << fmt_g(c.tolerance) << "</td><td>" << fmt_g(e.metrics.rmse)
          << "</td><td>" << fmt_g(e.texels_per_pixel) << "</td><td>"
          << (c.cheapest_fixed ? html_escape(c.cheapest_fixed->config.label) : "none")
          << "</td><td>"
          << (c.cheapest_fixed ? fmt_g(c.cheapest_fixed->texels_per_pixel) : "-")
          << "</td><td>" << (c.ok ? "yes" : "no") << "</td></tr>\n";
    }
}

// Each image beside its error heat map.
void html_figures(std::ostream& h, const ChartReport& rep) {
    h << "</table>\n<p>Each image beside its error heat map (max abs error per pixel, "
         "black = 0, yellow-white = "
      << fmt_g(rep.heatmap_scale) << " or more; grey = not counted).</p>\n"
      << "<div class=\"grid\">\n";
    for (const auto& e : rep.entries)
        h << "<figure><img src=\"" << e.image_png << "\" alt=\""
          << html_escape(e.config.label) << "\"> <img src=\"" << e.heatmap_png
          << "\" alt=\"error " << html_escape(e.config.label) << "\"><figcaption>"
          << html_escape(e.config.label) << ": RMSE " << fmt_g(e.metrics.rmse) << ", "
          << fmt_g(e.ns_per_pixel_single) << " ns/px</figcaption></figure>\n";
    h << "</div>\n</div>\n</body></html>\n";
}

std::string html_text(const ChartReport& rep) {
    std::ostringstream h;
    html_head(h, rep);
    html_side(h, rep);
    html_entries(h, rep);
    html_auto_table(h, rep);
    html_figures(h, rep);
    return h.str();
}

}  // namespace

std::vector<ChartConfig> chart_configurations(WrapMode wrap_s, WrapMode wrap_t,
                                              const std::vector<float>& auto_tolerances) {
    std::vector<ChartConfig> out;
    for (SampleMethod m : all_sample_methods()) {
        SampleOptions o;
        o.method = m;
        o.wrap_s = wrap_s;
        o.wrap_t = wrap_t;
        const std::string name(to_string(m));
        if (m == SampleMethod::Aniso || m == SampleMethod::Ewa) {
            for (int a : {2, 4, 8, 16}) {
                o.max_aniso = float(a);
                out.push_back({name + ":" + std::to_string(a), o});
            }
        } else if (m == SampleMethod::Bicubic) {
            for (CubicKernel k : all_cubic_kernels()) {
                o.cubic = k;
                out.push_back({name + ":" + std::string(to_string(k)), o});
            }
        } else if (m == SampleMethod::Auto) {
            for (float t : auto_tolerances) {
                o.tolerance = t;
                out.push_back({auto_label(t), o});
            }
        } else if (m == SampleMethod::Supersample) {
            for (int n : {2, 4, 8, 16}) {
                o.supersample = n;
                out.push_back({name + ":" + std::to_string(n), o});
            }
        } else {
            out.push_back({name, o});
        }
    }
    return out;
}

void mark_pareto_front(std::vector<ChartEntry>& entries) {
    auto rmse = [](const ChartEntry& e) {
        return std::isfinite(e.metrics.rmse) ? e.metrics.rmse
                                             : std::numeric_limits<double>::max();
    };
    for (auto& e : entries) {
        e.pareto = true;
        for (const auto& o : entries) {
            if (&o == &e) continue;
            const bool dominates =
                (o.texels_per_pixel <= e.texels_per_pixel && rmse(o) < rmse(e)) ||
                (o.texels_per_pixel < e.texels_per_pixel && rmse(o) <= rmse(e));
            if (dominates) {
                e.pareto = false;
                break;
            }
        }
    }
}

std::string chart_report_json(const ChartReport& rep) {
    using nlohmann::json;
    json j;
    j["scene"] = {{"path", rep.scene_path}, {"name", rep.scene_name},
                  {"kind", rep.scene_kind}, {"width", rep.width},
                  {"height", rep.height},   {"hit_pixels", rep.hit_pixels}};
    j["texture"] = {{"width", rep.texture_width},
                    {"height", rep.texture_height},
                    {"levels", rep.texture_levels}};
    j["reference"] = {{"kind", rep.reference},
                      {"samples_per_pixel", rep.reference_spp},
                      {"seconds", num(rep.reference_seconds)}};
    json conv = json::array();
    for (const auto& [spp, e] : rep.convergence)
        conv.push_back({{"samples_per_pixel", spp}, {"rmse_vs_analytic", num(e)}});
    j["reference"]["convergence"] = conv;
    j["reference"]["pixel_filter"] = std::string(to_string(rep.pixel_filter));
    j["threads"] = rep.threads;
    j["repeats"] = rep.repeats;
    j["warmup"] = rep.warmup;
    j["timed"] = rep.timed;
    j["heatmap_scale"] = num(rep.heatmap_scale);
    j["total_seconds"] = num(rep.total_seconds);
    json methods = json::array();
    for (const auto& e : rep.entries) {
        const auto& o = e.config.options;
        methods.push_back({{"label", e.config.label},
                           {"method", std::string(to_string(o.method))},
                           {"max_aniso", o.max_aniso},
                           {"cubic", std::string(to_string(o.cubic))},
                           {"supersample", o.supersample},
                           {"tolerance", o.tolerance},
                           {"rmse", num(e.metrics.rmse)},
                           {"psnr_db", num(e.metrics.psnr)},
                           {"max_abs", num(e.metrics.max_abs)},
                           {"ssim", num(e.metrics.ssim)},
                           {"ns_per_pixel_1thread", num(e.ns_per_pixel_single)},
                           {"ns_per_pixel_mt", num(e.ns_per_pixel_multi)},
                           {"ns_per_pixel_1thread_min", num(e.ns_single_min)},
                           {"ns_per_pixel_1thread_max", num(e.ns_single_max)},
                           {"ns_per_pixel_mt_min", num(e.ns_multi_min)},
                           {"ns_per_pixel_mt_max", num(e.ns_multi_max)},
                           {"texels_per_pixel", num(e.texels_per_pixel)},
                           {"pareto", e.pareto},
                           {"image_png", e.image_png},
                           {"image_exr", e.image_exr},
                           {"heatmap_png", e.heatmap_png}});
    }
    j["methods"] = methods;
    json fronts = json::array();
    for (const auto& e : rep.entries) {
        if (e.config.options.method != SampleMethod::Auto) continue;
        const AutoFrontCheck c = check_auto_front(rep, e.config.options.tolerance);
        fronts.push_back(
            {{"tolerance", c.tolerance},
             {"auto", e.config.label},
             {"auto_meets", c.auto_meets},
             {"cheapest_fixed",
              c.cheapest_fixed ? json(c.cheapest_fixed->config.label) : json(nullptr)},
             {"ok", c.ok}});
    }
    j["auto_front"] = fronts;
    return j.dump(2);
}

namespace {

// What every configuration is rendered from: the scene, its texture with the
// structures the methods read, the traced pixels and their hit mask.
struct ChartScene {
    Scene scene;
    SamplerTexture tex;
    std::vector<ScenePixel> pixels;
    std::vector<uint8_t> mask;
    uint64_t hits = 0;
};

Status check_chart_options(const ChartOptions& opt) {
    if (opt.repeats < 1 || opt.repeats > 1000)
        return {ErrorCode::InvalidArgument, "repeats must be in [1, 1000]"};
    if (opt.warmup < 0 || opt.warmup > 1000)
        return {ErrorCode::InvalidArgument, "warm-up runs must be in [0, 1000]"};
    if ((opt.width > 0) != (opt.height > 0) || opt.width < 0 || opt.height < 0 ||
        opt.width > 16384 || opt.height > 16384)
        return {ErrorCode::InvalidArgument, "size must be WxH, each in [1, 16384]"};
    if (opt.reference_spp < (opt.allow_low_spp ? 1 : 512) || opt.reference_spp > 65536)
        return {ErrorCode::InvalidArgument,
                "reference samples per pixel must be in [512, 65536]"};
    for (float t : opt.auto_tolerances)
        if (!(t > 0 && t <= 1))
            return {ErrorCode::InvalidArgument, "auto tolerances must be in (0, 1]"};
    return {};
}

// Loads the scene (size overridden by the options), its texture (mip chain, rip-map,
// SAT) and traces it.
Result<ChartScene> load_chart_scene(const std::string& scene_path, const ChartOptions& opt,
                                    const Executor& mt) {
    auto scene_r = load_scene(scene_path);
    if (!scene_r) return scene_r.status();
    ChartScene cs;
    cs.scene = std::move(scene_r.value());
    if (opt.width > 0) {
        cs.scene.width = opt.width;
        cs.scene.height = opt.height;
    }
    auto tex_img = load_scene_texture(cs.scene);
    if (!tex_img) return tex_img.status();
    cs.tex = SamplerTexture::from_image(std::move(tex_img.value()));
    MipmapOptions mo;
    mo.wrap_s = cs.scene.texture.wrap_s;
    mo.wrap_t = cs.scene.texture.wrap_t;
    for (SampleMethod m :
         {SampleMethod::Trilinear, SampleMethod::Ripmap, SampleMethod::Sat})
        if (Status s = cs.tex.prepare(m, mo, mt); !s) return s;
    auto px_r = trace_scene(cs.scene, mt);
    if (!px_r) return px_r.status();
    cs.pixels = std::move(px_r.value());
    cs.mask.resize(cs.pixels.size());
    for (size_t k = 0; k < cs.pixels.size(); ++k) {
        cs.mask[k] = cs.pixels[k].hit ? 1 : 0;
        cs.hits += cs.mask[k];
    }
    if (cs.hits == 0)
        return Error{ErrorCode::InvalidArgument,
                     scene_path + ": no pixel of the scene hits the object"};
    return cs;
}

// The reference under the chosen pixel filter and, where the analytic one exists, the
// supersampled one's convergence towards it (box filter only: the analytic one is box).
Result<Image> chart_reference(const ChartScene& cs, const ChartOptions& opt,
                              const Executor& mt, ChartReport* rep) {
    const auto t0 = std::chrono::steady_clock::now();
    Image reference;
    rep->pixel_filter = opt.pixel_filter;
    if (has_analytic_reference(cs.scene) && opt.pixel_filter == PixelFilter::Box) {
        auto r = analytic_reference(cs.scene, cs.pixels, mt);
        if (!r) return r.status();
        reference = std::move(r.value());
        rep->reference = "analytic";
    } else {
        // The continuous checkerboard where there is one, else the texture.
        const SamplerTexture* t = cs.scene.texture.checkerboard ? nullptr : &cs.tex;
        auto r =
            supersampled_reference(cs.scene, t, opt.reference_spp, mt, 0, opt.pixel_filter);
        if (!r) return r.status();
        reference = std::move(r.value());
        rep->reference = "supersampled";
        const int n = int(std::ceil(std::sqrt(double(opt.reference_spp)) - 1e-9));
        rep->reference_spp = n * n;
    }
    rep->reference_seconds = seconds_since(t0);
    if (rep->reference == "analytic")
        for (int spp : opt.convergence_spp) {
            auto ss = supersampled_reference(cs.scene, nullptr, spp, mt);
            if (!ss) return ss.status();
            auto m = compare_images(ss->cview(), reference.cview(), cs.mask);
            if (!m) return m.status();
            const int n = int(std::ceil(std::sqrt(double(spp)) - 1e-9));
            rep->convergence.push_back({n * n, m->rmse});
        }
    return reference;
}

// ns per hit pixel of `runs` timed renders after `warmup` untimed ones: median, min, max.
Status time_config(const ChartScene& cs, const SampleOptions& so, const Executor& ex,
                   int warmup, int runs, double* med, double* lo, double* hi) {
    std::vector<double> t;
    RenderStats stats;
    for (int r = 0; r < warmup + runs; ++r) {
        auto out = render_scene(cs.scene, cs.pixels, cs.tex, so, ex, &stats);
        if (!out) return out.status();
        if (r >= warmup) t.push_back(stats.seconds * 1e9 / double(cs.hits));
    }
    *med = median(t);
    *lo = *std::min_element(t.begin(), t.end());
    *hi = *std::max_element(t.begin(), t.end());
    return {};
}

// One configuration: rendered once (image, texels read, errors), then timed.
Result<ChartEntry> measure_config(const ChartScene& cs, const ChartConfig& cfg,
                                  const Image& reference, const ChartOptions& opt,
                                  const Executor& st, const Executor& mt, Image* img) {
    ChartEntry e;
    e.config = cfg;
    RenderStats stats;
    auto out = render_scene(cs.scene, cs.pixels, cs.tex, cfg.options, st, &stats);
    if (!out) return out.status();
    *img = std::move(out.value());
    e.texels_per_pixel = double(stats.texels_read) / double(cs.hits);
    auto m = compare_images(img->cview(), reference.cview(), cs.mask);
    if (!m) return m.status();
    e.metrics = m.value();
    if (opt.timing) {
        if (Status s =
                time_config(cs, cfg.options, st, opt.warmup, opt.repeats,
                            &e.ns_per_pixel_single, &e.ns_single_min, &e.ns_single_max);
            !s)
            return s;
        if (Status s = time_config(cs, cfg.options, mt, opt.warmup, opt.repeats,
                                   &e.ns_per_pixel_multi, &e.ns_multi_min, &e.ns_multi_max);
            !s)
            return s;
    }
    const std::string stem = "img_" + file_label(cfg.label);
    e.image_exr = stem + ".exr";
    e.image_png = stem + ".png";
    e.heatmap_png = "err_" + file_label(cfg.label) + ".png";
    return e;
}

// measure_chart's work; `images` (may be null) receives each configuration's render.
Result<ChartReport> measure(const std::string& scene_path, const ChartOptions& opt,
                            ChartScene* cs_out, Image* ref_out,
                            std::vector<Image>* images) {
    const auto t_start = std::chrono::steady_clock::now();
    if (Status s = check_chart_options(opt); !s) return s;
    auto progress = [&](float f) { return !opt.progress || opt.progress(f); };
    Executor mt(opt.threads), st(1);
    auto cs_r = load_chart_scene(scene_path, opt, mt);
    if (!cs_r) return cs_r.status();
    ChartScene& cs = cs_r.value();
    ChartReport rep;
    rep.scene_path = scene_path;
    rep.scene_name = cs.scene.name;
    rep.scene_kind = std::string(to_string(cs.scene.kind));
    rep.width = cs.scene.width;
    rep.height = cs.scene.height;
    rep.hit_pixels = cs.hits;
    rep.texture_width = cs.tex.width();
    rep.texture_height = cs.tex.height();
    rep.texture_levels = cs.tex.mip_levels();
    rep.threads = mt.threads();
    rep.repeats = opt.timing ? opt.repeats : 0;
    rep.warmup = opt.timing ? opt.warmup : 0;
    rep.timed = opt.timing;

    const auto configs = chart_configurations(cs.scene.texture.wrap_s,
                                              cs.scene.texture.wrap_t, opt.auto_tolerances);
    const double total_steps = double(configs.size()) + 2;
    if (!progress(0)) return Error{ErrorCode::Cancelled, "cancelled"};
    auto reference = chart_reference(cs, opt, mt, &rep);
    if (!reference) return reference.status();
    if (!progress(float(1 / total_steps))) return Error{ErrorCode::Cancelled, "cancelled"};
    for (size_t ci = 0; ci < configs.size(); ++ci) {
        Image img;
        auto e = measure_config(cs, configs[ci], reference.value(), opt, st, mt, &img);
        if (!e) return e.status();
        rep.entries.push_back(std::move(e.value()));
        if (images) images->push_back(std::move(img));
        if (!progress(float((ci + 2) / total_steps)))
            return Error{ErrorCode::Cancelled, "cancelled"};
    }
    mark_pareto_front(rep.entries);
    rep.total_seconds = seconds_since(t_start);
    if (ref_out) *ref_out = std::move(reference.value());
    if (cs_out) *cs_out = std::move(cs);
    return rep;
}

// Every file of the header's list.
Status write_chart_outputs(const fs::path& dir, ChartReport& rep, const ChartScene& cs,
                           const Image& reference, const std::vector<Image>& images) {
    if (Status s = write_pair(dir, "reference", reference.cview()); !s) return s;
    for (size_t i = 0; i < rep.entries.size(); ++i)
        if (Status s = write_pair(dir, "img_" + file_label(rep.entries[i].config.label),
                                  images[i].cview());
            !s)
            return s;
    // Heat maps on one common scale.
    rep.heatmap_scale = 1.0 / 255;
    for (const auto& e : rep.entries)
        if (std::isfinite(e.metrics.max_abs))
            rep.heatmap_scale = std::max(rep.heatmap_scale, e.metrics.max_abs);
    for (size_t i = 0; i < rep.entries.size(); ++i) {
        auto hm =
            error_heatmap(images[i].cview(), reference.cview(), cs.mask, rep.heatmap_scale);
        if (!hm) return hm.status();
        if (Status s = write_png((dir / rep.entries[i].heatmap_png).string(), hm->cview());
            !s)
            return s;
    }
    for (bool rounded : {false, true}) {
        Image d = mip_level_image(cs.scene, cs.pixels, cs.tex.width(), cs.tex.height(),
                                  cs.tex.mip_levels(), rounded);
        const char* name = rounded ? "mip_level_rounded.png" : "mip_level_continuous.png";
        if (Status s = write_png((dir / name).string(), d.cview()); !s) return s;
    }
    if (Status s = write_chart_files(dir, rep); !s) return s;
    if (Status s = write_text(dir / "results.csv", csv_text(rep)); !s) return s;
    if (Status s = write_text(dir / "results.json", chart_report_json(rep)); !s) return s;
    return write_text(dir / "index.html", html_text(rep));
}

}  // namespace

Result<ChartReport> measure_chart(const std::string& scene_path, const ChartOptions& opt) {
    return measure(scene_path, opt, nullptr, nullptr, nullptr);
}

Result<ChartReport> run_chart(const std::string& scene_path, const std::string& out_dir,
                              const ChartOptions& opt) {
    const auto t_start = std::chrono::steady_clock::now();
    if (Status s = check_chart_options(opt); !s) return s;
    const fs::path dir(out_dir);
    {
        std::error_code ec;
        fs::create_directories(dir, ec);
        if (ec || !fs::is_directory(dir))
            return Error{ErrorCode::OutputError,
                         out_dir + ": cannot create the output directory"};
        if (Status s = check_output_path((dir / "index.png").string()); !s) return s;
    }
    ChartScene cs;
    Image reference;
    std::vector<Image> images;
    auto rep = measure(scene_path, opt, &cs, &reference, &images);
    if (!rep) return rep.status();
    rep->total_seconds = seconds_since(t_start);
    if (Status s = write_chart_outputs(dir, rep.value(), cs, reference, images); !s)
        return s;
    if (opt.progress) opt.progress(1);
    return rep;
}

std::string auto_label(double tolerance) {
    std::ostringstream os;
    os << "auto:" << tolerance;
    return os.str();
}

AutoFrontCheck check_auto_front(const ChartReport& rep, double tol) {
    AutoFrontCheck c;
    c.tolerance = tol;
    const std::string label = auto_label(tol);
    for (const auto& e : rep.entries) {
        if (e.config.options.method == SampleMethod::Auto) {
            if (e.config.label == label) c.auto_entry = &e;
            continue;
        }
        // Supersampling is the reference's own estimator (REFERENCE.md: the ground
        // truth, not a method; plan_scene leaves it out too).
        if (e.config.options.method == SampleMethod::Supersample) continue;
        if (!(e.metrics.rmse <= tol)) continue;
        if (!c.cheapest_fixed || e.texels_per_pixel < c.cheapest_fixed->texels_per_pixel)
            c.cheapest_fixed = &e;
    }
    c.auto_meets = c.auto_entry && c.auto_entry->metrics.rmse <= tol;
    c.ok = !c.cheapest_fixed || (c.auto_meets && c.auto_entry->texels_per_pixel <=
                                                     c.cheapest_fixed->texels_per_pixel);
    return c;
}

}  // namespace texkit
