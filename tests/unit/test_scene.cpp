// Scenes: parsing, ray differentials against finite differences, the analytic
// checkerboard reference against brute-force integration, the supersampled
// reference's convergence, and the error ordering the chart relies on.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <random>

#include "engine/image_metrics.h"
#include "engine/scene.h"
#include "support/test_util.h"
#include "texkit/envmap/envmap.h"

using namespace texkit;

namespace {

const std::string kScenes = std::string(TEXKIT_SOURCE_DIR) + "/samples/scenes/";

Scene parse_ok(const std::string& json) {
    auto r = parse_scene(json, "/base");
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
    return r.ok() ? r.value() : Scene{};
}

std::string parse_error(const std::string& json) {
    auto r = parse_scene(json, "/base");
    EXPECT_FALSE(r.ok());
    if (r.ok()) return "";
    EXPECT_EQ(r.error().code, ErrorCode::InvalidArgument);
    return r.error().message;
}

const char* kChecker = R"("texture": {"checkerboard": {"checks": 8, "resolution": 256}})";

// The grazing plane of the committed plane.json, at a reduced size.
Scene grazing_plane(int size) {
    auto r = load_scene(kScenes + "plane.json");
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
    Scene s = r.value();
    s.width = s.height = size;
    return s;
}

// (u, v) of the ray through (px, py), for finite differences.
void uv_at(const Scene& s, double px, double py, double* u, double* v) {
    const ScenePixel p = trace_scene_point(s, px, py);
    ASSERT_TRUE(p.hit);
    *u = p.u;
    *v = p.v;
}

}  // namespace

TEST(SceneParse, CommittedScenesLoad) {
    for (const char* name : {"plane.json", "plane_image.json", "sphere.json",
                             "quad_tilted.json", "mixed_mag.json"}) {
        auto r = load_scene(kScenes + name);
        ASSERT_TRUE(r.ok()) << name << ": " << r.error().message;
        EXPECT_GT(r->width, 0);
        auto tex = load_scene_texture(r.value());
        ASSERT_TRUE(tex.ok()) << name << ": " << tex.error().message;
        EXPECT_GT(tex->width(), 0);
    }
    auto plane = load_scene(kScenes + "plane.json");
    EXPECT_TRUE(has_analytic_reference(plane.value()));
    auto sphere = load_scene(kScenes + "sphere.json");
    EXPECT_EQ(sphere->kind, SceneKind::Sphere);
    EXPECT_FALSE(has_analytic_reference(sphere.value()));
    EXPECT_EQ(sphere->texture.wrap_s, WrapMode::Repeat);
    EXPECT_EQ(sphere->texture.wrap_t, WrapMode::Clamp);
}

TEST(SceneParse, ValuesAndRelativePaths) {
    Scene s = parse_ok(R"({"kind": "plane", "width": 64, "height": 32,
        "camera": {"position": [1, 2, 3], "look_at": [0, 0, 0], "fov": 30},
        "texture": {"file": "tex/a.png"}, "wrap_s": "mirror", "wrap_t": "clamp",
        "plane": {"height": -1, "uv_scale": 2}})");
    EXPECT_EQ(s.width, 64);
    EXPECT_EQ(s.height, 32);
    EXPECT_DOUBLE_EQ(s.camera.position.y, 2);
    EXPECT_DOUBLE_EQ(s.camera.fov_y_degrees, 30);
    EXPECT_FALSE(s.texture.checkerboard);
    EXPECT_EQ(s.texture.path, "/base/tex/a.png");
    EXPECT_EQ(s.texture.wrap_s, WrapMode::Mirror);
    EXPECT_EQ(s.texture.wrap_t, WrapMode::Clamp);
    EXPECT_DOUBLE_EQ(s.plane_height, -1);
    EXPECT_DOUBLE_EQ(s.uv_scale, 2);
}

// plane.extent bounds the plane to a quad (misses outside are background) and
// plane.uv_rotation turns (u, v) and the derivatives by the same rotation.
TEST(SceneParse, QuadExtentAndUvRotation) {
    const std::string cam =
        R"("camera": {"position": [0, 5, 0], "look_at": [0, 0, 0.001], "fov": 60}, )";
    Scene q =
        parse_ok(std::string(R"({"kind": "plane", "width": 16, "height": 16, )") + cam +
                 kChecker + R"(, "plane": {"uv_scale": 1, "extent": [-1, -1, 1, 1]}})");
    EXPECT_TRUE(q.bounded);
    auto px = trace_scene(q, Executor(1));
    ASSERT_TRUE(px.ok());
    int hits = 0;
    for (const auto& p : px.value()) {
        hits += p.hit;
        if (p.hit) {
            EXPECT_LE(std::fabs(p.u), 1 + 1e-9);
            EXPECT_LE(std::fabs(p.v), 1 + 1e-9);
        }
    }
    // Looking straight down from 5 units with a 60 degree view: the frame spans
    // +-2.89 units, the quad +-1: about (2 / 5.77)^2 of the 256 pixels.
    EXPECT_GT(hits, 20);
    EXPECT_LT(hits, 45);

    Scene r0 = parse_ok(std::string(R"({"kind": "plane", "width": 8, "height": 8, )") +
                        cam + kChecker + R"(, "plane": {"uv_scale": 2}})");
    Scene r90 =
        parse_ok(std::string(R"({"kind": "plane", "width": 8, "height": 8, )") + cam +
                 kChecker + R"(, "plane": {"uv_scale": 2, "uv_rotation": 90}})");
    const ScenePixel a = trace_scene_point(r0, 2.5, 6.5),
                     b = trace_scene_point(r90, 2.5, 6.5);
    ASSERT_TRUE(a.hit && b.hit);
    // Rotation by 90 degrees: u' = z-part = v, v' = -x-part = -u.
    EXPECT_NEAR(b.u, a.v, 1e-12);
    EXPECT_NEAR(b.v, -a.u, 1e-12);
    EXPECT_NEAR(b.fp.dudx, a.fp.dvdx, 1e-12);
    EXPECT_NEAR(b.fp.dvdy, -a.fp.dudy, 1e-12);

    const std::string base = std::string(R"({"kind": "plane", )") + kChecker;
    EXPECT_NE(parse_error(base + R"(, "plane": {"extent": [1, 0, 0, 1]}})")
                  .find("'plane.extent'"),
              std::string::npos);
    EXPECT_NE(
        parse_error(base + R"(, "plane": {"extent": [0, 0, 1]}})").find("'plane.extent'"),
        std::string::npos);
    EXPECT_NE(parse_error(base + R"(, "plane": {"uv_rotation": 400}})")
                  .find("'plane.uv_rotation'"),
              std::string::npos);
}

TEST(SceneParse, ErrorsNameTheKey) {
    const std::string base = std::string(R"({"kind": "plane", )") + kChecker;
    EXPECT_NE(parse_error(base + R"(, "colour": 1})").find("'colour'"), std::string::npos);
    EXPECT_NE(parse_error(base + R"(, "camera": {"fov": "wide"}})").find("'camera.fov'"),
              std::string::npos);
    EXPECT_NE(parse_error(base + R"(, "camera": {"fov": 180}})").find("'camera.fov'"),
              std::string::npos);
    EXPECT_NE(parse_error(base + R"(, "width": 0})").find("'width'"), std::string::npos);
    EXPECT_NE(parse_error(base + R"(, "width": 1.5})").find("'width'"), std::string::npos);
    EXPECT_NE(parse_error(base + R"(, "camera": {"position": [0, 1]}})")
                  .find("'camera.position'"),
              std::string::npos);
    EXPECT_NE(parse_error(base + R"(, "wrap": "tile"})").find("'wrap'"), std::string::npos);
    EXPECT_NE(parse_error(base + R"(, "plane": {"uv_scale": 0}})").find("'plane.uv_scale'"),
              std::string::npos);
    EXPECT_NE(parse_error(base + R"(, "sphere": {"radius": 1}})").find("'sphere'"),
              std::string::npos);
    EXPECT_NE(
        parse_error(R"({"kind": "plane", "texture": {"checkerboard": {"checks": 3}}})")
            .find("'texture.checkerboard.checks'"),
        std::string::npos);
    EXPECT_NE(
        parse_error(R"({"kind": "cube", "texture": {"file": "a.png"}})").find("'kind'"),
        std::string::npos);
    EXPECT_NE(parse_error(R"({"kind": "plane"})").find("'texture'"), std::string::npos);
    EXPECT_NE(parse_error(base + R"(, "camera": {"up": [0, 2, 0], "look_at": [0, 1, 0],
        "position": [0, 0, 0]}})")
                  .find("'camera.up'"),
              std::string::npos);
    EXPECT_FALSE(parse_error("{not json").empty());
}

TEST(SceneParse, LoadSceneFileErrors) {
    auto missing = load_scene("/nonexistent/scene.json");
    ASSERT_FALSE(missing.ok());
    EXPECT_EQ(missing.error().code, ErrorCode::InputNotFound);
    texkit_test::TempDir tmp;
    {
        std::ofstream f(tmp.file("bad.json"));
        f << R"({"kind": "plane", "texture": {"file": "x.png"}, "extra": true})";
    }
    auto bad = load_scene(tmp.file("bad.json"));
    ASSERT_FALSE(bad.ok());
    EXPECT_EQ(bad.error().code, ErrorCode::InputUnreadable);
    EXPECT_NE(bad.error().message.find("bad.json"), std::string::npos);
    EXPECT_NE(bad.error().message.find("'extra'"), std::string::npos);
}

// The exact derivatives agree with central differences of the traced uv: with a step of
// 1e-3 pixels to ~1e-6 relative (the differences' own truncation error), and with the
// neighbouring pixels (step 1) to the second-order term (a few per cent at most).
TEST(SceneRayDifferentials, PlaneMatchesFiniteDifferences) {
    const Scene s = grazing_plane(256);
    auto px = trace_scene(s, Executor(1));
    ASSERT_TRUE(px.ok());
    std::mt19937 rng(7);
    int tested = 0;
    for (int k = 0; k < 400 && tested < 100; ++k) {
        const int x = 1 + int(rng() % 254), y = 1 + int(rng() % 254);
        const ScenePixel& p = (*px)[size_t(y) * 256 + size_t(x)];
        const ScenePixel& below = (*px)[size_t(y - 1) * 256 + size_t(x)];
        if (!p.hit || !below.hit) continue;  // need the neighbours on the plane too
        ++tested;
        const double cx = x + 0.5, cy = y + 0.5, h = 1e-3;
        double u0, v0, u1, v1;
        uv_at(s, cx - h, cy, &u0, &v0);
        uv_at(s, cx + h, cy, &u1, &v1);
        const double scale_x = std::hypot(p.fp.dudx, p.fp.dvdx);
        EXPECT_NEAR((u1 - u0) / (2 * h), p.fp.dudx, 1e-5 * scale_x);
        EXPECT_NEAR((v1 - v0) / (2 * h), p.fp.dvdx, 1e-5 * scale_x);
        uv_at(s, cx, cy - h, &u0, &v0);
        uv_at(s, cx, cy + h, &u1, &v1);
        const double scale_y = std::hypot(p.fp.dudy, p.fp.dvdy);
        EXPECT_NEAR((u1 - u0) / (2 * h), p.fp.dudy, 1e-5 * scale_y);
        EXPECT_NEAR((v1 - v0) / (2 * h), p.fp.dvdy, 1e-5 * scale_y);
        // The central difference of the neighbouring pixels agrees to second order.
        const ScenePixel& l = (*px)[size_t(y) * 256 + size_t(x - 1)];
        const ScenePixel& r = (*px)[size_t(y) * 256 + size_t(x + 1)];
        if (l.hit && r.hit) {
            EXPECT_NEAR((r.u - l.u) / 2, p.fp.dudx, 0.05 * scale_x);
            EXPECT_NEAR((r.v - l.v) / 2, p.fp.dvdx, 0.05 * scale_x);
        }
    }
    EXPECT_GE(tested, 50);
}

TEST(SceneRayDifferentials, FrontoParallelPlaneHasConstantFootprint) {
    Scene s = parse_ok(std::string(R"({"kind": "plane", "width": 40, "height": 30,
        "camera": {"position": [0.3, 5, 0.2], "look_at": [0.3, 0, 0.2], "up": [0, 0, 1],
                   "fov": 50}, "plane": {"uv_scale": 0.5}, )") +
                       kChecker + "}");
    auto px = trace_scene(s, Executor(2));
    ASSERT_TRUE(px.ok());
    const Footprint f0 = (*px)[0].fp;
    // Pixel size on the plane: 2 tan(25 deg) 5 / 30 world units, times uv_scale.
    const double pixel_uv = 2 * std::tan(25 * 3.14159265358979 / 180) * 5 / 30 * 0.5;
    EXPECT_NEAR(std::hypot(f0.dudx, f0.dvdx), pixel_uv, 1e-12);
    EXPECT_NEAR(std::hypot(f0.dudy, f0.dvdy), pixel_uv, 1e-12);
    EXPECT_NEAR(f0.dudx * f0.dudy + f0.dvdx * f0.dvdy, 0, 1e-15);  // square pixels
    for (const ScenePixel& p : px.value()) {
        ASSERT_TRUE(p.hit);
        EXPECT_NEAR(p.fp.dudx, f0.dudx, 1e-12);
        EXPECT_NEAR(p.fp.dvdx, f0.dvdx, 1e-12);
        EXPECT_NEAR(p.fp.dudy, f0.dudy, 1e-12);
        EXPECT_NEAR(p.fp.dvdy, f0.dvdy, 1e-12);
    }
}

TEST(SceneRayDifferentials, PlaneMissesAboveTheHorizon) {
    const Scene s = grazing_plane(64);
    auto px = trace_scene(s, Executor(1));
    ASSERT_TRUE(px.ok());
    EXPECT_FALSE((*px)[0].hit);               // top row: sky
    EXPECT_TRUE((*px)[size_t(63) * 64].hit);  // bottom row: the plane
}

// Sphere: chain-rule derivatives through the mirror reflection and the lat-long map
// agree with finite differences wherever the map is smooth (away from the poles, where
// du/dx blows up, and from the u seam, where u jumps by 1).
TEST(SceneRayDifferentials, SphereMatchesFiniteDifferencesAwayFromPoles) {
    auto r = load_scene(kScenes + "sphere.json");
    ASSERT_TRUE(r.ok());
    Scene s = r.value();
    s.width = s.height = 128;
    std::mt19937 rng(3);
    int on_sphere = 0, tested = 0;
    for (int k = 0; k < 600; ++k) {
        const double cx = 1 + (rng() % 12600) / 100.0, cy = 1 + (rng() % 12600) / 100.0;
        const ScenePixel p = trace_scene_point(s, cx, cy);
        ASSERT_TRUE(p.hit);
        if (std::abs(p.v - 0.5) > 0.4 || p.u < 0.05 || p.u > 0.95) continue;
        const double h = 1e-4;
        const ScenePixel a = trace_scene_point(s, cx - h, cy),
                         b = trace_scene_point(s, cx + h, cy);
        const ScenePixel c = trace_scene_point(s, cx, cy - h),
                         d = trace_scene_point(s, cx, cy + h);
        // Skip the sphere's silhouette, where neighbours switch between sphere and sky.
        const double sx = std::hypot(p.fp.dudx, p.fp.dvdx),
                     sy = std::hypot(p.fp.dudy, p.fp.dvdy);
        const double fdx = std::hypot((b.u - a.u) / (2 * h), (b.v - a.v) / (2 * h));
        if (std::abs(fdx - sx) > 0.5 * sx) continue;
        ++tested;
        // The sphere is centred in the image, about 50 pixels in radius (17.9 degrees
        // of a 22.5 degree half field of view): count the samples well inside it.
        on_sphere += std::hypot(cx - 64, cy - 64) < 40;
        EXPECT_NEAR((b.u - a.u) / (2 * h), p.fp.dudx, 1e-4 * sx + 1e-9);
        EXPECT_NEAR((b.v - a.v) / (2 * h), p.fp.dvdx, 1e-4 * sx + 1e-9);
        EXPECT_NEAR((d.u - c.u) / (2 * h), p.fp.dudy, 1e-4 * sy + 1e-9);
        EXPECT_NEAR((d.v - c.v) / (2 * h), p.fp.dvdy, 1e-4 * sy + 1e-9);
    }
    EXPECT_GE(tested, 200);
    EXPECT_GE(on_sphere, 20);
}

TEST(SceneRayDifferentials, SphereReflectsTheCentreRayBack) {
    // Camera on the -Z axis looking at the sphere: the central ray hits it head-on and
    // reflects straight back along -Z (the lat-long seam); the corner rays see the sky.
    Scene s = parse_ok(R"({"kind": "sphere", "width": 64, "height": 64,
        "camera": {"position": [0, 0, -4], "look_at": [0, 0, 0], "fov": 40},
        "texture": {"file": "env.exr"}, "sphere": {"radius": 1}})");
    const ScenePixel c = trace_scene_point(s, 32, 32);
    const Dir3 d = latlong_direction(c.u, c.v);
    EXPECT_NEAR(d.x, 0, 1e-9);
    EXPECT_NEAR(d.y, 0, 1e-9);
    EXPECT_NEAR(d.z, -1, 1e-9);
    // Corner (0, 0): the backdrop, i.e. the camera ray's own direction.
    const ScenePixel k = trace_scene_point(s, 0, 0);
    const Dir3 dk = latlong_direction(k.u, k.v);
    const double t = std::tan(20 * 3.14159265358979 / 180);
    const double n = std::sqrt(1 + 2 * t * t);
    // Image left is +X when looking along +Z (right = f x up = -X), top is +Y.
    EXPECT_NEAR(dk.x, t / n, 1e-9);
    EXPECT_NEAR(dk.y, t / n, 1e-9);
    EXPECT_NEAR(dk.z, 1 / n, 1e-9);
}

TEST(SceneRayDifferentials, PoleGivesInfiniteUDerivative) {
    // Looking straight up from inside the backdrop: the lookup direction is the pole.
    Scene s = parse_ok(R"({"kind": "sphere", "width": 2, "height": 2,
        "camera": {"position": [0, 0, 0], "look_at": [0, 5, 0], "up": [0, 0, 1], "fov": 40},
        "texture": {"file": "env.exr"}, "sphere": {"center": [0, -10, 0], "radius": 1}})");
    const ScenePixel p = trace_scene_point(s, 1, 1);
    EXPECT_NEAR(p.v, 0, 1e-12);
    EXPECT_TRUE(std::isinf(p.fp.dudx));
    EXPECT_TRUE(std::isfinite(p.fp.dvdx));
    // Slightly off the pole: finite but large, growing as the pole nears.
    const ScenePixel q1 = trace_scene_point(s, 1.01, 1.2),
                     q2 = trace_scene_point(s, 1.001, 1.02);
    EXPECT_TRUE(std::isfinite(q1.fp.dudx));
    EXPECT_GT(std::hypot(q2.fp.dudx, q2.fp.dudy), 5 * std::hypot(q1.fp.dudx, q1.fp.dudy));
}

// The closed form equals brute-force midpoint integration of the checker over the
// footprint parallelogram (N x N grid: error ~ perimeter / N).
TEST(SceneAnalytic, CheckerBoxAverageMatchesBruteForce) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> U(-1, 1);
    const int checks = 8, N = 1200;
    for (int k = 0; k < 24; ++k) {
        const double size = std::pow(10.0, 1.5 * U(rng) - 1);  // 0.003 .. 0.3 uv
        Footprint fp{size * U(rng), size * U(rng), size * U(rng), size * U(rng)};
        const double u = 3 * U(rng), v = 3 * U(rng);
        double sum = 0;
        for (int i = 0; i < N; ++i)
            for (int j = 0; j < N; ++j) {
                const double s = (i + 0.5) / N - 0.5, t = (j + 0.5) / N - 0.5;
                const double uu = u + s * fp.dudx + t * fp.dudy;
                const double vv = v + s * fp.dvdx + t * fp.dvdy;
                sum +=
                    (int64_t(std::floor(uu * checks)) + int64_t(std::floor(vv * checks))) &
                    1;
            }
        const double brute = sum / (double(N) * N);
        EXPECT_NEAR(checker_box_average(checks, u, v, fp), brute, 2.5e-3)
            << "case " << k << " size " << size;
    }
    // Axis-aligned unit-cell footprints (exact by symmetry): covering 2 x 2 cells = 1/2.
    EXPECT_NEAR(checker_box_average(8, 0.25, 0.25, {0.25, 0, 0, 0.25}), 0.5, 1e-12);
    // Inside one odd square: 1; inside an even one: 0.
    EXPECT_NEAR(checker_box_average(8, 1.5 / 8, 0.5 / 8, {0.01, 0.02, -0.03, 0.01}), 1,
                1e-12);
    EXPECT_NEAR(checker_box_average(8, 0.5 / 8, 0.5 / 8, {0.01, 0.02, -0.03, 0.01}), 0,
                1e-12);
    // Degenerate and infinite footprints: the point value and the mean.
    EXPECT_EQ(checker_box_average(8, 1.5 / 8, 0.5 / 8, {}), 1.0);
    EXPECT_EQ(checker_box_average(8, 0.1, 0.1, {INFINITY, 0, 0, 1}), 0.5);
}

TEST(SceneAnalytic, ReferenceIsTheBoxAverageOfEachPixel) {
    const Scene s = grazing_plane(64);
    auto px = trace_scene(s, Executor(1));
    ASSERT_TRUE(px.ok());
    auto ref = analytic_reference(s, px.value(), Executor(2));
    ASSERT_TRUE(ref.ok());
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            const ScenePixel& p = (*px)[size_t(y) * 64 + size_t(x)];
            if (!p.hit) {
                EXPECT_FLOAT_EQ(ref->at(x, y, 2), s.background[2]);
                continue;
            }
            const double odd = checker_box_average(s.texture.checks, p.u, p.v, p.fp);
            EXPECT_NEAR(ref->at(x, y, 0),
                        (1 - odd) * s.texture.color_a[0] + odd * s.texture.color_b[0],
                        1e-6);
        }
    Scene img_scene = s;
    img_scene.texture.checkerboard = false;
    auto none = analytic_reference(img_scene, px.value(), Executor(1));
    ASSERT_FALSE(none.ok());
    EXPECT_EQ(none.error().code, ErrorCode::UnsupportedInput);
}

// The supersampled reference (point-sampling the continuous checker) converges to the
// analytic one. On a gently tilted plane the pixel pre-image is nearly the linearised
// parallelogram, so the remaining difference is the sampling error, which must fall.
TEST(SceneAnalytic, SupersampledReferenceConverges) {
    Scene s = parse_ok(std::string(R"({"kind": "plane", "width": 40, "height": 40,
        "camera": {"position": [0, 3, 0], "look_at": [0.4, 0, 1.2], "fov": 40},
        "plane": {"uv_scale": 0.7}, )") +
                       kChecker + "}");
    auto px = trace_scene(s, Executor(1));
    ASSERT_TRUE(px.ok());
    std::vector<uint8_t> mask;
    for (const auto& p : px.value()) mask.push_back(p.hit);
    auto ref = analytic_reference(s, px.value(), Executor(2));
    ASSERT_TRUE(ref.ok());
    double prev = 1e9;
    std::vector<double> errs;
    for (int spp : {16, 64, 256, 1024}) {
        auto ss = supersampled_reference(s, nullptr, spp, Executor(2));
        ASSERT_TRUE(ss.ok());
        auto m = compare_images(ss->cview(), ref->cview(), mask);
        ASSERT_TRUE(m.ok());
        errs.push_back(m->rmse);
        EXPECT_LT(m->rmse, prev) << spp << " spp";
        prev = m->rmse;
    }
    EXPECT_LT(errs.back(), 0.35 * errs.front());
    EXPECT_LT(errs.back(), 0.01);
    // Deterministic for any thread count.
    auto a = supersampled_reference(s, nullptr, 64, Executor(1));
    auto b = supersampled_reference(s, nullptr, 64, Executor(2));
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_EQ(0, std::memcmp(a->data(), b->data(), a->size() * sizeof(float)));
}

TEST(SceneAnalytic, SupersampledReferenceWithTextureMatchesCheckerRaster) {
    // Point-sampling the rasterised checker (bilinear) approaches the same average as
    // the continuous checker: they differ only within half a texel of square edges.
    Scene s = grazing_plane(32);
    auto px = trace_scene(s, Executor(1));
    ASSERT_TRUE(px.ok());
    auto img = load_scene_texture(s);
    ASSERT_TRUE(img.ok());
    SamplerTexture tex = SamplerTexture::from_image(std::move(img.value()));
    auto with_tex = supersampled_reference(s, &tex, 256, Executor(2));
    auto analytic = supersampled_reference(s, nullptr, 256, Executor(2));
    ASSERT_TRUE(with_tex.ok() && analytic.ok());
    std::vector<uint8_t> mask;
    for (const auto& p : px.value()) mask.push_back(p.hit);
    auto m = compare_images(with_tex->cview(), analytic->cview(), mask);
    ASSERT_TRUE(m.ok());
    EXPECT_LT(m->rmse, 0.02);
    EXPECT_FALSE(supersampled_reference(s, nullptr, 0, Executor(1)).ok());
}

// The ordering texbench's chart must show on the grazing plane.
TEST(SceneRender, ErrorOrderingOnThePlane) {
    const Scene s = grazing_plane(128);
    const Executor exec(2);
    auto px = trace_scene(s, exec);
    ASSERT_TRUE(px.ok());
    std::vector<uint8_t> mask;
    for (const auto& p : px.value()) mask.push_back(p.hit);
    auto ref = analytic_reference(s, px.value(), exec);
    ASSERT_TRUE(ref.ok());
    auto img = load_scene_texture(s);
    ASSERT_TRUE(img.ok());
    SamplerTexture tex = SamplerTexture::from_image(std::move(img.value()));
    MipmapOptions mo;
    mo.wrap_s = mo.wrap_t = WrapMode::Repeat;
    ASSERT_TRUE(tex.prepare(SampleMethod::Trilinear, mo, exec).ok());
    auto rmse = [&](SampleOptions o) {
        o.wrap_s = o.wrap_t = WrapMode::Repeat;
        RenderStats st;
        auto out = render_scene(s, px.value(), tex, o, exec, &st);
        EXPECT_TRUE(out.ok());
        if (!out.ok()) return 1e9;
        EXPECT_EQ(st.hit_pixels + st.miss_pixels, px->size());
        auto m = compare_images(out->cview(), ref->cview(), mask);
        return m.ok() ? m->rmse : 1e9;
    };
    SampleOptions o;
    o.method = SampleMethod::Point;
    const double point = rmse(o);
    o.method = SampleMethod::Trilinear;
    const double tri = rmse(o);
    o.method = SampleMethod::Ewa;
    const double ewa = rmse(o);
    EXPECT_GT(point, tri);
    EXPECT_GT(tri, ewa);
    EXPECT_GT(point, 1.5 * ewa);
    o.method = SampleMethod::Supersample;
    double prev = 1e9;
    for (int n : {2, 4, 8, 16}) {
        o.supersample = n;
        const double e = rmse(o);
        EXPECT_LT(e, prev) << "supersample " << n;
        prev = e;
    }
}

TEST(SceneRender, BackgroundStatsAndErrors) {
    const Scene s = grazing_plane(48);
    auto px = trace_scene(s, Executor(1));
    ASSERT_TRUE(px.ok());
    auto img = load_scene_texture(s);
    ASSERT_TRUE(img.ok());
    SamplerTexture tex = SamplerTexture::from_image(std::move(img.value()));
    SampleOptions o;
    o.method = SampleMethod::Point;
    RenderStats st;
    auto out = render_scene(s, px.value(), tex, o, Executor(2), &st);
    ASSERT_TRUE(out.ok());
    uint64_t misses = 0;
    for (size_t k = 0; k < px->size(); ++k) {
        const int x = int(k % 48), y = int(k / 48);
        if (!(*px)[k].hit) {
            ++misses;
            EXPECT_FLOAT_EQ(out->at(x, y, 0), s.background[0]);
        } else {
            // Point sampling the raster reads the checker colour at (u, v).
            const float c = out->at(x, y, 0);
            EXPECT_TRUE(c == s.texture.color_a[0] || c == s.texture.color_b[0]);
        }
    }
    EXPECT_GT(misses, 0u);
    EXPECT_EQ(st.miss_pixels, misses);
    EXPECT_EQ(st.texels_read, st.hit_pixels);  // point: one texel per pixel
    // A trilinear sampler on a texture without its mip chain is refused.
    o.method = SampleMethod::Trilinear;
    auto refused = render_scene(s, px.value(), tex, o, Executor(1), nullptr);
    ASSERT_FALSE(refused.ok());
    EXPECT_EQ(refused.error().code, ErrorCode::UnsupportedInput);
    std::vector<ScenePixel> short_list(3);
    EXPECT_FALSE(render_scene(s, short_list, tex, o, Executor(1), nullptr).ok());
}
