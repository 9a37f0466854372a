// texbench stability's sweeps (tools/texbench/engine/stability.h): the documented behaviour
// of every regime (docs/stability.md), asserted on the --quick run, plus the broadband
// texture's exact box averages.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/stability.h"
#include "support/test_util.h"
#include "texkit/sample/sampler.h"

using namespace texkit;

namespace {

const StabilityReport& report() {
    static const StabilityReport r = [] {
        StabilityOptions o;
        o.quick = true;
        auto rep = run_stability(o, Executor(0));
        EXPECT_TRUE(rep.ok()) << (rep.ok() ? "" : rep.error().message);
        return rep.ok() ? rep.value() : StabilityReport{};
    }();
    return r;
}

const StabilityRow& row(const std::string& regime, const std::string& param,
                        const std::string& method) {
    for (const auto& r : report().rows)
        if (r.regime == regime && r.param == param && r.method == method) return r;
    static StabilityRow none;
    ADD_FAILURE() << "no row " << regime << " / " << param << " / " << method;
    return none;
}

bool starts(const std::string& s, const std::string& p) {
    return s.rfind(p, 0) == 0;
}

}  // namespace

TEST(BroadbandTexture, BoxAveragesMatchNumericalIntegration) {
    const BroadbandTexture bb(64, 4, 40);
    // Midpoint rule over the parallelogram with 400 x 400 points.
    const double c[2] = {17.3, 40.1}, a[2] = {5.0, 1.5}, b[2] = {-0.7, 3.2};
    double sum = 0;
    const int n = 400;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const double s = (i + 0.5) / n - 0.5, t = (j + 0.5) / n - 0.5;
            sum += bb.value(c[0] + s * a[0] + t * b[0], c[1] + s * a[1] + t * b[1]);
        }
    EXPECT_NEAR(bb.box_average(c[0], c[1], a[0], a[1], b[0], b[1]), sum / (n * n), 1e-5);
    // Zero footprint: the point value; periodic in both axes; the mean is 0.5.
    EXPECT_DOUBLE_EQ(bb.box_average(3.3, 9.1, 0, 0, 0, 0), bb.value(3.3, 9.1));
    EXPECT_NEAR(bb.value(3.3 + 64, 9.1 - 128), bb.value(3.3, 9.1), 1e-9);
    EXPECT_NEAR(bb.box_average(10, 10, 64, 0, 0, 64), 0.5, 1e-9);
    const Image img = bb.image(Executor(1));
    EXPECT_NEAR(texkit_test::image_mean(img.cview(), 0), 0.5, 1e-6);
}

TEST(Stability, QuickRunCoversEveryMethodAndRegime) {
    const auto& rows = report().rows;
    ASSERT_FALSE(rows.empty());
    for (const char* g : {"angle", "anisotropy", "magnification", "derivatives", "size",
                          "nan-texel", "hdr-spike", "sat-precision"}) {
        for (SampleMethod m : all_sample_methods()) {
            if (std::string(g) == "sat-precision") break;
            bool found = false;
            for (const auto& r : rows) found |= r.regime == g && r.method == to_string(m);
            EXPECT_TRUE(found) << g << " " << to_string(m);
        }
    }
    for (const auto& r : rows)
        EXPECT_FALSE(r.breaks.empty()) << r.regime << " " << r.method;
    // Quick has no 4096^2 / 16384^2 texture-size cases.
    for (const auto& r : rows) EXPECT_FALSE(r.regime == "size" && r.param == "16384^2");
}

TEST(Stability, EveryMethodStaysFiniteOnFiniteTextures) {
    for (const auto& r : report().rows) {
        if (r.regime == "nan-texel") continue;
        EXPECT_EQ(r.nonfinite, 0u) << r.regime << " " << r.param << " " << r.method;
    }
}

TEST(Stability, DegenerateDerivativesFollowTheDocumentedRule) {
    // NaN counts as 0 and Inf as 1e12 texels: the footprint-aware methods give the
    // texture mean for huge/infinite footprints and the point value for zero/NaN ones.
    for (const char* m : {"trilinear", "mip-nearest", "aniso", "ewa", "sat", "auto"}) {
        EXPECT_LT(row("derivatives", "huge 1e30", m).rms_error, 1e-6) << m;
        EXPECT_LT(row("derivatives", "Inf", m).rms_error, 1e-6) << m;
    }
    // The footprint-blind methods alias there (variance far above the truth's).
    for (const char* m : {"nearest", "point", "bilinear", "bicubic"})
        EXPECT_TRUE(starts(row("derivatives", "Inf", m).breaks, "aliases")) << m;
    // Zero and all-NaN derivatives: the same result (NaN -> 0).
    for (SampleMethod m : all_sample_methods()) {
        const std::string n(to_string(m));
        EXPECT_DOUBLE_EQ(row("derivatives", "zero", n).rms_error,
                         row("derivatives", "NaN (all)", n).rms_error)
            << n;
    }
}

TEST(Stability, GrazingAnglesAliasPointSamplingAndBlurTrilinear) {
    for (const char* a : {"85 deg", "89 deg", "89.9 deg"}) {
        for (const char* m : {"point", "nearest", "bilinear"}) {
            const auto& r = row("angle", a, m);
            EXPECT_TRUE(starts(r.breaks, "aliases")) << a << " " << m << ": " << r.breaks;
            EXPECT_GT(r.variance_ratio, 1.25);
        }
        for (const char* m : {"trilinear", "mip-nearest"})
            EXPECT_TRUE(starts(row("angle", a, m).breaks, "blurs")) << a << " " << m;
        for (const char* m : {"ewa", "supersample", "aniso", "auto"}) {
            const auto& r = row("angle", a, m);
            EXPECT_TRUE(starts(r.breaks, "ok")) << a << " " << m << ": " << r.breaks;
            EXPECT_LT(r.rms_error, 0.5 * row("angle", a, "point").rms_error);
        }
    }
}

TEST(Stability, TrilinearBlursWithAnisotropyWhileAnisoAndEwaDoNotUpToMaxAniso) {
    for (const char* R : {"R=4", "R=16"}) {
        const double tri = row("anisotropy", R, "trilinear").rms_error;
        EXPECT_GT(tri, 3 * row("anisotropy", R, "aniso").rms_error) << R;
        EXPECT_GT(tri, 2 * row("anisotropy", R, "ewa").rms_error) << R;
        EXPECT_LT(row("anisotropy", R, "trilinear").variance_ratio, 0.8) << R;
    }
    // Trilinear's error grows with the ratio; at R = 1 all three agree roughly.
    EXPECT_GT(row("anisotropy", "R=16", "trilinear").rms_error,
              1.5 * row("anisotropy", "R=1", "trilinear").rms_error);
    // Past max_aniso (16) the probes overblur again: aniso's error grows.
    EXPECT_GT(row("anisotropy", "R=10000", "aniso").rms_error,
              1.5 * row("anisotropy", "R=16", "aniso").rms_error);
    // Rip-maps and SATs know only axis-aligned rectangles: worse when rotated 45 deg.
    for (const char* m : {"ripmap", "sat"})
        EXPECT_GT(row("anisotropy", "R=16 at 45 deg", m).rms_error,
                  1.3 * row("anisotropy", "R=16 axis-aligned", m).rms_error)
            << m;
}

TEST(Stability, MagnificationIsReconstructionBicubicBeatsBilinear) {
    for (const char* c : {"8x", "32x", "256x"}) {
        EXPECT_LT(row("magnification", c, "bicubic").rms_error,
                  0.8 * row("magnification", c, "bilinear").rms_error)
            << c;
        EXPECT_GT(row("magnification", c, "nearest").rms_error,
                  row("magnification", c, "bilinear").rms_error)
            << c;
    }
}

TEST(Stability, HdrSpikeRingsCatmullRomNotBSplineOrClamped) {
    for (const char* c : {"magnified 8x", "1.5-texel footprint"}) {
        const auto& cr = row("hdr-spike", c, "bicubic");
        EXPECT_LT(cr.min_value, -10) << c;  // negative light around a 1000 spike
        EXPECT_TRUE(starts(cr.breaks, "rings")) << cr.breaks;
        EXPECT_LT(row("hdr-spike", c, "bicubic/mitchell").min_value, -1) << c;
        for (const char* m : {"bicubic/bspline", "bicubic/catmull-rom+clamp", "bilinear",
                              "trilinear", "ewa", "sat"}) {
            const auto& r = row("hdr-spike", c, m);
            EXPECT_GE(r.min_value, -1e-4) << c << " " << m;
            EXPECT_LE(r.max_value, 1000.001) << c << " " << m;
        }
    }
}

TEST(Stability, OneNanTexelSpreadsThroughThePyramidAndTheSatRefusesIt) {
    const std::string c = "1 NaN of 64^2";
    // Pyramid methods read the NaN from every level that averages it in.
    for (const char* m : {"trilinear", "mip-nearest", "aniso", "ewa", "ripmap", "auto"}) {
        const auto& r = row("nan-texel", c, m);
        EXPECT_GT(r.nonfinite, r.samples / 10) << m;
        EXPECT_TRUE(starts(r.breaks, "propagates NaN")) << m;
    }
    // Level-0 methods only where their taps touch it.
    EXPECT_LT(row("nan-texel", c, "nearest").nonfinite,
              row("nan-texel", c, "trilinear").nonfinite / 10);
    EXPECT_TRUE(starts(row("nan-texel", c, "sat").breaks, "refuses"))
        << row("nan-texel", c, "sat").breaks;
}

TEST(Stability, TextureSizesFrom1x1KeepConstantsAndRamps) {
    // Constants (1^2 .. 64^2) stay constant to float rounding for every method.
    for (const char* s : {"1^2", "2^2", "3x5", "64^2"})
        for (SampleMethod m : all_sample_methods()) {
            const auto& r = row("size", s, std::string(to_string(m)));
            EXPECT_TRUE(r.finite()) << s;
            EXPECT_LT(r.max_error, 1e-6) << s << " " << to_string(m);
        }
    // Ramps over [0, 1]: within a texel's slope (point sampling is off by up to half a
    // texel; the others reproduce a linear function), at 256^2 and 1024^2.
    for (const char* s : {"256^2", "1024^2"})
        for (SampleMethod m : all_sample_methods()) {
            const auto& r = row("size", s, std::string(to_string(m)));
            const double slope = std::string(s) == "256^2" ? 1.0 / 256 : 1.0 / 1024;
            EXPECT_LT(r.max_error, slope) << s << " " << to_string(m);
        }
}

TEST(Stability, SatStaysExactWhereFloatPrefixSumsCancel) {
    for (const char* s : {"256^2", "1024^2", "4096^2"}) {
        EXPECT_LT(row("sat-precision", s, "sat").max_error, 1e-6) << s;
    }
    // float32 prefix sums: the error grows with the table (~0.45 at 4096^2).
    EXPECT_GT(row("sat-precision", "4096^2", "float32 prefix sums").max_error, 0.1);
    EXPECT_GT(row("sat-precision", "4096^2", "float32 prefix sums").max_error,
              10 * row("sat-precision", "256^2", "float32 prefix sums").max_error);
}

TEST(Stability, MarkdownHasTheCommandTheSummaryAndEveryRegime) {
    const std::string md = stability_markdown(report(), "texbench stability --quick");
    EXPECT_NE(md.find("`texbench stability --quick`"), std::string::npos);
    EXPECT_NE(md.find("Where each method breaks"), std::string::npos);
    for (const char* g :
         {"### angle", "### anisotropy", "### magnification", "### derivatives", "### size",
          "### nan-texel", "### hdr-spike", "### sat-precision"})
        EXPECT_NE(md.find(g), std::string::npos) << g;
    // One table line per row.
    size_t lines = 0;
    for (const auto& r : report().rows)
        lines += md.find("| " + r.param + " | " + r.method + " |") != std::string::npos;
    EXPECT_EQ(lines, report().rows.size());
}
