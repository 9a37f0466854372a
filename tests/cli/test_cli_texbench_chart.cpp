// texbench chart end to end: a reduced-size run of the committed plane scene writes
// every file, the tables parse and agree, the chart SVG is well-formed with one point
// per configuration, and the HTML page renders in headless Chromium.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <OpenImageIO/detail/pugixml/pugixml.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "engine/bench_chart.h"
#include "support/test_util.h"

using texkit_test::quote;
using texkit_test::run;
using texkit_test::TempDir;
namespace fs = std::filesystem;

namespace {

using texkit_test::slurp;

const std::string kTexbench = TEXBENCH_EXE;
const std::string kScenes = std::string(TEXKIT_SOURCE_DIR) + "/samples/scenes/";
constexpr int kSize = 256;         // the reduced chart of the issue
constexpr int kBrowserSize = 128;  // the page test needs only the files

struct Pixels {
    int w = 0, h = 0, c = 0;
    std::vector<float> data;
    float at(int x, int y, int ch) const {
        return data[(size_t(y) * size_t(w) + size_t(x)) * size_t(c) + size_t(ch)];
    }
};

bool read_pixels(const std::string& path, Pixels* p) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) return false;
    const auto& spec = in->spec();
    p->w = spec.width;
    p->h = spec.height;
    p->c = spec.nchannels;
    p->data.resize(size_t(p->w) * size_t(p->h) * size_t(p->c));
    return in->read_image(0, 0, 0, p->c, OIIO::TypeDesc::FLOAT, p->data.data());
}

// Pixels within 40/255 per channel of an 8-bit colour, in the rectangle [x0,x1)x[y0,y1).
int count_colour(const Pixels& p, int x0, int y0, int x1, int y1, int r, int g, int b) {
    int n = 0;
    for (int y = y0; y < std::min(y1, p.h); ++y)
        for (int x = x0; x < std::min(x1, p.w); ++x)
            n += std::abs(p.at(x, y, 0) * 255 - r) < 40 &&
                 std::abs(p.at(x, y, 1) * 255 - g) < 40 &&
                 std::abs(p.at(x, y, 2) * 255 - b) < 40;
    return n;
}

// Standard deviation of the first channel over a rectangle.
double region_stddev(const Pixels& p, int x0, int y0, int x1, int y1) {
    double s = 0, s2 = 0;
    int n = 0;
    for (int y = y0; y < std::min(y1, p.h); ++y)
        for (int x = x0; x < std::min(x1, p.w); ++x) {
            const double v = p.at(x, y, 0);
            s += v;
            s2 += v * v;
            ++n;
        }
    if (n == 0) return 0;
    const double m = s / n;
    return std::sqrt(std::max(0.0, s2 / n - m * m));
}

// One reduced chart run, shared by the checks below. ctest runs every TEST in its own
// process, so the checks of one run are grouped into one TEST (ReducedPlaneChart) and
// the browser test makes its own, smaller run.
class ChartRun {
public:
    static void start(int size) {
        dir = new TempDir();
        result = new texkit_test::RunResult(
            run(quote(kTexbench) + " chart " + quote(kScenes + "plane.json") + " -o " +
                quote(dir->file("out")) + " --size " + std::to_string(size) + "x" +
                std::to_string(size) + " --repeats 1 --json"));
    }
    static void stop() {
        delete result;
        delete dir;
        result = nullptr;
        dir = nullptr;
    }
    static std::string out(const std::string& name) { return dir->file("out/" + name); }
    static nlohmann::json results() {
        return nlohmann::json::parse(slurp(out("results.json")), nullptr, false);
    }
    static void SucceedsWithTheJsonReport();
    static void ResultsJsonHasEveryMethod();
    static void CsvHasOneRowPerConfiguration();
    static void ImagesReadBackWithTheRightSize();
    static void ChartSvgIsWellFormedWithOnePointPerConfiguration();
    static void PageRendersInHeadlessChromium();
    static TempDir* dir;
    static texkit_test::RunResult* result;
};
TempDir* ChartRun::dir = nullptr;
texkit_test::RunResult* ChartRun::result = nullptr;

}  // namespace

void ChartRun::SucceedsWithTheJsonReport() {
    ASSERT_EQ(result->exit_code, 0) << result->err;
    // No timing is asserted: tests never time (benchmarks do: bench/, texbench).
    // --json prints the same report as results.json.
    auto j = nlohmann::json::parse(result->out, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << result->out;
    EXPECT_EQ(j["methods"].size(), results()["methods"].size());
}

void ChartRun::ResultsJsonHasEveryMethod() {
    ASSERT_EQ(result->exit_code, 0) << result->err;
    auto j = results();
    ASSERT_FALSE(j.is_discarded());
    const auto configs =
        texkit::chart_configurations(texkit::WrapMode::Repeat, texkit::WrapMode::Repeat);
    ASSERT_EQ(j["methods"].size(), configs.size());
    std::set<std::string> methods, labels;
    int front = 0;
    for (const auto& m : j["methods"]) {
        methods.insert(m["method"].get<std::string>());
        labels.insert(m["label"].get<std::string>());
        EXPECT_TRUE(m["rmse"].is_number()) << m["label"];
        EXPECT_GT(m["rmse"].get<double>(), 0);
        EXPECT_GT(m["ns_per_pixel_1thread"].get<double>(), 0);
        EXPECT_GT(m["ns_per_pixel_mt"].get<double>(), 0);
        EXPECT_GE(m["texels_per_pixel"].get<double>(), 1);
        EXPECT_LE(m["ssim"].get<double>(), 1);
        front += m["pareto"].get<bool>();
    }
    EXPECT_GE(front, 2);
    for (texkit::SampleMethod m : texkit::all_sample_methods())
        EXPECT_TRUE(methods.count(std::string(texkit::to_string(m))))
            << texkit::to_string(m);
    for (const auto& c : configs) EXPECT_TRUE(labels.count(c.label)) << c.label;
    EXPECT_EQ(j["scene"]["width"], kSize);
    EXPECT_EQ(j["reference"]["kind"], "analytic");
    // The supersampled reference converges to the analytic one.
    const auto& conv = j["reference"]["convergence"];
    ASSERT_GE(conv.size(), 3u);
    for (size_t i = 1; i < conv.size(); ++i)
        EXPECT_LT(conv[i]["rmse_vs_analytic"].get<double>(),
                  conv[i - 1]["rmse_vs_analytic"].get<double>());
    // The ordering that must hold on the grazing plane.
    auto rmse_of = [&](const std::string& label) {
        for (const auto& m : j["methods"])
            if (m["label"] == label) return m["rmse"].get<double>();
        return -1.0;
    };
    EXPECT_GT(rmse_of("point"), rmse_of("trilinear"));
    EXPECT_GT(rmse_of("trilinear"), rmse_of("ewa:16"));
    EXPECT_GT(rmse_of("supersample:2"), rmse_of("supersample:16"));
}

void ChartRun::CsvHasOneRowPerConfiguration() {
    ASSERT_EQ(result->exit_code, 0) << result->err;
    const std::string csv = slurp(out("results.csv"));
    EXPECT_EQ(texkit_test::count_lines(csv), results()["methods"].size() + 1);
    EXPECT_EQ(csv.rfind("label,method,", 0), 0u);
}

void ChartRun::ImagesReadBackWithTheRightSize() {
    ASSERT_EQ(result->exit_code, 0) << result->err;
    auto j = results();
    std::vector<std::string> files{"reference.png", "reference.exr",
                                   "mip_level_continuous.png", "mip_level_rounded.png"};
    for (const auto& m : j["methods"])
        for (const char* k : {"image_png", "image_exr", "heatmap_png"})
            files.push_back(m[k].get<std::string>());
    for (const auto& f : files) {
        Pixels p;
        ASSERT_TRUE(read_pixels(out(f), &p)) << f;
        EXPECT_EQ(p.w, kSize) << f;
        EXPECT_EQ(p.h, kSize) << f;
        EXPECT_GE(p.c, 3) << f;
    }
    Pixels chart;
    ASSERT_TRUE(read_pixels(out("chart.png"), &chart));
    EXPECT_EQ(chart.w, 900);
    EXPECT_EQ(chart.h, 600);
}

void ChartRun::ChartSvgIsWellFormedWithOnePointPerConfiguration() {
    ASSERT_EQ(result->exit_code, 0) << result->err;
    pugi::xml_document doc;
    const auto parsed = doc.load_file(out("chart.svg").c_str());
    ASSERT_TRUE(parsed) << parsed.description();
    EXPECT_STREQ(doc.document_element().name(), "svg");
    // Points are the only paths filled with the front red (214, 39, 40) or the other
    // blue (31, 119, 180); cairo writes colours as percentages with 6 decimals.
    auto pct = [](int r, int g, int b) {
        char buf[96];
        std::snprintf(buf, sizeof buf, "fill:rgb(%f%%,%f%%,%f%%)", r / 2.55, g / 2.55,
                      b / 2.55);
        return std::string(buf);
    };
    const std::string red = pct(214, 39, 40), blue = pct(31, 119, 180);
    int reds = 0, blues = 0;
    struct Walker : pugi::xml_tree_walker {
        const std::string *red, *blue;
        int *reds, *blues;
        bool for_each(pugi::xml_node& n) override {
            if (std::string(n.name()) == "path") {
                const std::string style = n.attribute("style").value();
                *reds += style.find(*red) != std::string::npos;
                *blues += style.find(*blue) != std::string::npos;
            }
            return true;
        }
    } walker;
    walker.red = &red;
    walker.blue = &blue;
    walker.reds = &reds;
    walker.blues = &blues;
    doc.traverse(walker);
    auto j = results();
    int front = 0;
    for (const auto& m : j["methods"]) front += m["pareto"].get<bool>();
    EXPECT_EQ(reds, front);
    EXPECT_EQ(reds + blues, int(j["methods"].size()));
}

TEST(ChartRun, ReducedPlaneChart) {
    ChartRun::start(kSize);
    {
        SCOPED_TRACE("SucceedsWithTheJsonReport");
        ChartRun::SucceedsWithTheJsonReport();
    }
    {
        SCOPED_TRACE("ResultsJsonHasEveryMethod");
        ChartRun::ResultsJsonHasEveryMethod();
    }
    {
        SCOPED_TRACE("CsvHasOneRowPerConfiguration");
        ChartRun::CsvHasOneRowPerConfiguration();
    }
    {
        SCOPED_TRACE("ImagesReadBackWithTheRightSize");
        ChartRun::ImagesReadBackWithTheRightSize();
    }
    {
        SCOPED_TRACE("ChartSvgIsWellFormedWithOnePointPerConfiguration");
        ChartRun::ChartSvgIsWellFormedWithOnePointPerConfiguration();
    }
    ChartRun::stop();
}

TEST(ChartRun, PageRendersInHeadlessChromium) {
    if (!texkit_test::have_program("chromium"))
        GTEST_SKIP() << "chromium not installed (scripts/install-deps.sh installs it)";
    ChartRun::start(kBrowserSize);
    ChartRun::PageRendersInHeadlessChromium();
    ChartRun::stop();
}

// The page in a real browser: the chart's point colours appear where the page puts the
// chart (900 x 600 CSS px at (10, 60)) and the reference image's checkerboard at
// (920, 60); with those two files deleted (a broken link) neither check passes.
void ChartRun::PageRendersInHeadlessChromium() {
    ASSERT_EQ(result->exit_code, 0) << result->err;
    auto screenshot = [](const std::string& html_dir, const std::string& png) {
        const auto r =
            run("timeout 120 chromium --headless --no-sandbox --disable-gpu "
                "--hide-scrollbars --screenshot=" +
                quote(png) + " --window-size=1200,1600 " +
                quote("file://" + html_dir + "/index.html"));
        Pixels p;
        EXPECT_TRUE(read_pixels(png, &p)) << r.err;
        return p;
    };
    const Pixels good = screenshot(fs::absolute(out("")).string(), dir->file("good.png"));
    ASSERT_EQ(good.w, 1200);
    ASSERT_EQ(good.h, 1600);
    const int good_points = count_colour(good, 10, 60, 910, 660, 214, 39, 40) +
                            count_colour(good, 10, 60, 910, 660, 31, 119, 180);
    EXPECT_GT(good_points, 500);
    EXPECT_GT(region_stddev(good, 0, 0, 1200, 1600), 0.1);  // not blank
    // The reference: sky and the checkerboard, whose squares (linear 0.9 and 0.05)
    // are 243 and 63 in the sRGB preview.
    EXPECT_GT(region_stddev(good, 930, 70, 1166, 306), 0.12);
    EXPECT_GT(count_colour(good, 920, 60, 1176, 316, 243, 243, 243), 500);
    const int good_dark = count_colour(good, 920, 60, 1176, 316, 63, 63, 63);
    EXPECT_GT(good_dark, 500);

    // Negative control: the same page with chart.svg and reference.png missing.
    TempDir broken;
    fs::copy(out(""), broken.path() / "page", fs::copy_options::recursive);
    fs::remove(broken.path() / "page" / "chart.svg");
    fs::remove(broken.path() / "page" / "reference.png");
    const Pixels bad =
        screenshot((broken.path() / "page").string(), broken.file("bad.png"));
    const int bad_points = count_colour(bad, 10, 60, 910, 660, 214, 39, 40) +
                           count_colour(bad, 10, 60, 910, 660, 31, 119, 180);
    EXPECT_LT(bad_points, 50);
    EXPECT_LT(region_stddev(bad, 930, 70, 1166, 306), 0.06);
    // (The broken-image icon and alt text leave a few dark pixels.)
    EXPECT_LT(count_colour(bad, 920, 60, 1176, 316, 63, 63, 63), good_dark / 10);
}

TEST(ChartCli, SphereSceneUsesTheSupersampledReference) {
    TempDir tmp;
    const auto r =
        run(quote(kTexbench) + " chart " + quote(kScenes + "sphere.json") + " -o " +
            quote(tmp.file("sph")) + " --size 48x48 --repeats 1 --threads 2 --quiet");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(r.out.empty());
    auto j = nlohmann::json::parse(slurp(tmp.file("sph/results.json")), nullptr, false);
    ASSERT_FALSE(j.is_discarded());
    EXPECT_EQ(j["reference"]["kind"], "supersampled");
    EXPECT_GE(j["reference"]["samples_per_pixel"].get<int>(), 512);
    EXPECT_EQ(j["scene"]["hit_pixels"], 48 * 48);  // the backdrop covers every pixel
    EXPECT_TRUE(fs::exists(tmp.file("sph/index.html")));
}

// --pixel-filter gaussian: the reference is supersampled (even on the analytic plane),
// the chart and the report name the filter; a bad name is a one-line error.
TEST(ChartCli, GaussianPixelFilterIsNamedAndSupersampled) {
    TempDir tmp;
    auto r = run(quote(kTexbench) + " chart " + quote(kScenes + "plane.json") + " -o " +
                 quote(tmp.file("g")) +
                 " --size 32x32 --repeats 1 --warmup 0 --threads 2 --quiet "
                 "--pixel-filter gaussian");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto j = nlohmann::json::parse(slurp(tmp.file("g/results.json")), nullptr, false);
    ASSERT_FALSE(j.is_discarded());
    EXPECT_EQ(j["reference"]["kind"], "supersampled");
    EXPECT_EQ(j["reference"]["pixel_filter"], "gaussian");
    // (cairo's SVG draws the chart title as glyphs, so the page is where it reads.)
    EXPECT_NE(slurp(tmp.file("g/index.html")).find("gaussian pixel filter"),
              std::string::npos);
    EXPECT_EQ(j["auto_front"].size(), 3u);
    r = run(quote(kTexbench) + " chart " + quote(kScenes + "plane.json") + " -o " +
            quote(tmp.file("h")) + " --size 32x32 --pixel-filter tent");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(texkit_test::count_lines(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find("--pixel-filter"), std::string::npos) << r.err;
}

TEST(ChartCli, BadInputsGiveOneLineErrors) {
    TempDir tmp;
    {
        std::ofstream f(tmp.file("bad.json"));
        f << R"({"kind": "plane", "texture": {"checkerboard": {}}, "camera": {"fov": -3}})";
    }
    auto r = run(quote(kTexbench) + " chart " + quote(tmp.file("bad.json")) + " -o " +
                 quote(tmp.file("o")));
    EXPECT_EQ(r.exit_code, 3);
    EXPECT_EQ(texkit_test::count_lines(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find("bad.json"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("camera.fov"), std::string::npos) << r.err;

    r = run(quote(kTexbench) + " chart " + quote(tmp.file("missing.json")) + " -o " +
            quote(tmp.file("o")));
    EXPECT_EQ(r.exit_code, 3);
    EXPECT_NE(r.err.find("missing.json"), std::string::npos) << r.err;

    r = run(quote(kTexbench) + " chart " + quote(kScenes + "plane.json") + " -o " +
            quote(tmp.file("o")) + " --size 12by12");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("--size"), std::string::npos) << r.err;

    r = run(quote(kTexbench) + " chart " + quote(kScenes + "plane.json") + " -o " +
            quote(tmp.file("o")) + " --repeats 0");
    EXPECT_EQ(r.exit_code, 2);

    // The output directory cannot be created under a regular file.
    { std::ofstream f(tmp.file("file")); }
    r = run(quote(kTexbench) + " chart " + quote(kScenes + "plane.json") + " -o " +
            quote(tmp.file("file") + "/sub") + " --size 8x8 --repeats 1");
    EXPECT_EQ(r.exit_code, 5);
    EXPECT_EQ(texkit_test::count_lines(r.err), 1u) << r.err;
}
