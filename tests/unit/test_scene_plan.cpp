// texbench plan's library side (tools/texbench/engine/scene_plan.h): a far, fronto-parallel
// plane never reads level 0 (half size suffices, checked by rendering from the half-size
// texture), reports anisotropy ~1; the grazing plane needs level 0 and high anisotropy; the
// recommended method meets the tolerance when rendered independently.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/scene.h"
#include "engine/scene_plan.h"
#include "support/test_util.h"

using namespace texkit;

namespace {

// Camera 1.2 units above the plane looking straight down, 30 degree field of view,
// 64 x 64 pixels; checkerboard of 16 squares at 256 texels per texture unit: every
// pixel covers ~2.6-3.1 texels, so D is in [1, 2) everywhere.
Scene far_plane() {
    Scene s;
    s.kind = SceneKind::Plane;
    s.width = s.height = 64;
    s.camera.position = {0, 1.2, 0};
    s.camera.look_at = {0, 0, 0};
    s.camera.up = {0, 0, 1};
    s.camera.fov_y_degrees = 30;
    s.texture.checkerboard = true;
    s.texture.checks = 16;
    s.texture.resolution = 256;
    s.plane_height = 0;
    s.uv_scale = 1;
    return s;
}

double rms_hit(const Scene& s, const std::vector<ScenePixel>& px, ConstImageView a,
               ConstImageView b) {
    double sq = 0;
    size_t n = 0;
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            if (!px[size_t(y) * size_t(s.width) + size_t(x)].hit) continue;
            for (int c = 0; c < 3; ++c) {
                const double d = double(a.at(x, y, c)) - double(b.at(x, y, c));
                sq += d * d;
                ++n;
            }
        }
    return std::sqrt(sq / double(n));
}

}  // namespace

TEST(ScenePlan, FarPlaneNeverReadsLevelZeroAndShipsAtHalfSize) {
    const Scene s = far_plane();
    ScenePlanOptions o;
    o.tolerance = 0.02f;
    auto p = plan_scene(s, o, Executor(0));
    ASSERT_TRUE(p.ok()) << p.error().message;
    EXPECT_EQ(p->hit_pixels, 64u * 64u);
    EXPECT_EQ(p->texture_width, 256);
    EXPECT_GE(p->min_D, 1.0);
    EXPECT_LT(p->min_D, 2.0);
    EXPECT_EQ(p->level_histogram[0], 0u);
    EXPECT_EQ(p->magnified_pixels, 0u);
    EXPECT_EQ(p->trilinear_finest_level, 1);
    EXPECT_EQ(p->reference, "analytic");
    // Fronto-parallel: anisotropy ~1 (perspective adds a little toward the corners).
    EXPECT_LT(p->aniso_p50, 1.05);
    EXPECT_LT(p->aniso_max, 1.3);
    EXPECT_LE(p->recommended_max_aniso, 2);
    ASSERT_TRUE(p->tolerance_met);
    EXPECT_EQ(p->recommended_width, 128);
    EXPECT_EQ(p->recommended_height, 128);

    // The claim checked: trilinear from the half-size texture (its level 0 = level 1 of
    // the full chain) renders the same image as from the full texture.
    auto img = load_scene_texture(s);
    ASSERT_TRUE(img.ok());
    SamplerTexture full = SamplerTexture::from_image(std::move(img.value()));
    MipmapOptions mo;
    mo.wrap_s = mo.wrap_t = WrapMode::Repeat;
    ASSERT_TRUE(full.prepare(SampleMethod::Trilinear, mo, Executor(1)).ok());
    SamplerTexture half = SamplerTexture::from_image(Image::copy_of(full.mip(1)));
    ASSERT_TRUE(half.prepare(SampleMethod::Trilinear, mo, Executor(1)).ok());
    auto px = trace_scene(s, Executor(1));
    ASSERT_TRUE(px.ok());
    SampleOptions so;
    so.method = SampleMethod::Trilinear;
    so.wrap_s = so.wrap_t = WrapMode::Repeat;
    auto a = render_scene(s, px.value(), full, so, Executor(1), nullptr);
    auto b = render_scene(s, px.value(), half, so, Executor(1), nullptr);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_LT(rms_hit(s, px.value(), a->cview(), b->cview()), 1e-6);
}

TEST(ScenePlan, GrazingPlaneReadsLevelZeroAndMeetsHighAnisotropy) {
    // Built with += (GCC 12 warns falsely, -Warray-bounds, on std::string(dir) + "...").
    std::string path = TEXKIT_SOURCE_DIR;
    path += "/samples/scenes/plane.json";
    auto s = load_scene(path);
    ASSERT_TRUE(s.ok()) << s.error().message;  // 512 x 512: the bottom rows magnify
    ScenePlanOptions o;
    o.tolerance = 0.01f;
    o.methods = {SampleMethod::Trilinear, SampleMethod::Aniso, SampleMethod::Ewa,
                 SampleMethod::Auto, SampleMethod::Point};
    auto p = plan_scene(s.value(), o, Executor(0));
    ASSERT_TRUE(p.ok()) << p.error().message;
    EXPECT_EQ(p->trilinear_finest_level, 0);
    EXPECT_LT(p->min_D, 1);
    EXPECT_GT(p->level_histogram[0], 0u);
    // Level 0 is read: no smaller texture. No method meets 0.01 at 512^2 with 16
    // probes; the plan names the larger size or the higher probe limit that does
    // (verified below).
    if (p->upsized) {
        EXPECT_GT(p->recommended_width, 512);
        ASSERT_FALSE(p->size_trials.empty());
        EXPECT_TRUE(p->size_trials.back().meets_tolerance);
    } else {
        EXPECT_EQ(p->recommended_width, 512);
    }
    EXPECT_FALSE(p->verdict.empty());
    EXPECT_GT(p->aniso_p90, 4);
    EXPECT_GT(p->aniso_p99, p->aniso_p50);
    EXPECT_GE(p->recommended_max_aniso, p->aniso_p99);
    EXPECT_LT(p->recommended_max_aniso, 2 * p->aniso_p99);
    ASSERT_EQ(p->methods.size(), 5u);
    double tri = 0, point = 0;
    for (const auto& m : p->methods) {
        if (m.method == SampleMethod::Trilinear) tri = m.rms_error;
        if (m.method == SampleMethod::Point) point = m.rms_error;
        EXPECT_GT(m.texels_per_pixel, 0);
        EXPECT_EQ(m.meets_tolerance, m.rms_error <= 0.01);
    }
    EXPECT_GT(point, tri);  // point sampling aliases at the horizon

    // The recommended method, rendered independently against the analytic reference,
    // meets the tolerance (or, if none does, is the most accurate of those compared).
    auto px = trace_scene(s.value(), Executor(1));
    ASSERT_TRUE(px.ok());
    auto ref = analytic_reference(s.value(), px.value(), Executor(1));
    ASSERT_TRUE(ref.ok());
    Scene shipped = s.value();  // the checkerboard rasterised at the recommended size
    shipped.texture.resolution = p->recommended_width;
    auto img = load_scene_texture(shipped);
    ASSERT_TRUE(img.ok());
    SamplerTexture tex = SamplerTexture::from_image(std::move(img.value()));
    MipmapOptions mo;
    mo.wrap_s = s->texture.wrap_s;
    mo.wrap_t = s->texture.wrap_t;
    ASSERT_TRUE(tex.prepare(p->recommended_method, mo, Executor(1)).ok());
    SampleOptions so;
    so.method = p->recommended_method;
    so.wrap_s = s->texture.wrap_s;
    so.wrap_t = s->texture.wrap_t;
    so.tolerance = o.tolerance;
    so.max_aniso = p->recommended_method_max_aniso;  // the answer's probe limit
    auto out = render_scene(s.value(), px.value(), tex, so, Executor(1), nullptr);
    ASSERT_TRUE(out.ok());
    const double rms = rms_hit(s.value(), px.value(), out->cview(), ref->cview());
    std::printf("recommended %s: rms %.5f\n",
                std::string(to_string(p->recommended_method)).c_str(), rms);
    if (p->tolerance_met) {
        EXPECT_LE(rms, o.tolerance);
    } else {
        for (const auto& m : p->methods) EXPECT_LE(rms, m.rms_error + 1e-9);
    }
}

TEST(ScenePlan, RejectsBadOptionsAndScenesThatMissTheObject) {
    Scene s = far_plane();
    ScenePlanOptions o;
    o.max_aniso = 0.5f;
    EXPECT_EQ(plan_scene(s, o, Executor(1)).error().code, ErrorCode::InvalidArgument);
    // Looking up at the sky: nothing hits the plane.
    s.camera.look_at = {0, 5, 0};
    s.camera.up = {0, 0, 1};
    EXPECT_EQ(plan_scene(s, ScenePlanOptions{}, Executor(1)).error().code,
              ErrorCode::InvalidArgument);
}
