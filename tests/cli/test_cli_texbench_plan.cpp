// texbench plan end to end on every bundled scene (samples/scenes/*.json, at kSize^2 to
// stay fast): it always ends with an answer a user can act on, a method and a texture
// size, and at the default tolerance (0.01) that answer meets it, as the plan verified
// by rendering (at the recommended size when it had to enlarge the texture). The
// answer is re-checked here from the JSON report's own figures.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "support/test_util.h"

using texkit_test::quote;
using texkit_test::run;

namespace {

const std::string kTexbench = TEXBENCH_EXE;
const std::string kScenes = std::string(TEXKIT_SOURCE_DIR) + "/samples/scenes/";
constexpr int kSize = 128;

// size: the rendering (square). The image-textured scenes run at 256^2: at 128^2 their
// pixels average so many texels that the filters' floor (~0.011 and ~0.014 against the
// supersampled reference) passes the default tolerance, which no method, probe limit
// or texture size fixes (the plan says so); at 256^2 and at the scenes' own 512^2 it is
// met.
nlohmann::json plan(const std::string& scene, const std::string& extra = "",
                    int size = kSize) {
    const auto r = run(quote(kTexbench) + " plan " + quote(kScenes + scene + ".json") +
                       " --width " + std::to_string(size) + " --height " +
                       std::to_string(size) + " --threads 2 --json " + extra);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    auto j = nlohmann::json::parse(r.out, nullptr, false);
    EXPECT_FALSE(j.is_discarded()) << r.out;
    return j;
}

// The default tolerance is met by the recommended method at the recommended size.
void expect_actionable_answer(const std::string& scene, int size = kSize) {
    const nlohmann::json j = plan(scene, "", size);
    if (j.is_discarded()) return;
    ASSERT_TRUE(j.contains("verdict")) << j.dump(2);
    EXPECT_EQ(j["tolerance"].get<double>(), 0.01f);
    EXPECT_TRUE(j["tolerance_met"].get<bool>()) << scene << ": " << j["verdict"];
    const std::string method = j["recommended_method"].get<std::string>();
    const int w = j["recommended_size"][0].get<int>(),
              h = j["recommended_size"][1].get<int>();
    EXPECT_GT(w, 0);
    EXPECT_GT(h, 0);
    // The figure behind the answer: at the scene's size, the method's row; enlarged,
    // the trial at that size.
    double rms = -1;
    const double ma = j["recommended_method_max_aniso"].get<double>();
    if (ma != 16) {  // a higher probe limit at the scene's size
        for (const auto& t : j["size_trials"])
            if (t["max_aniso"] == ma && t["best_method"] == method)
                rms = t["rms_error"].get<double>();
        EXPECT_GT(ma, 16);
    } else if (j["upsized"].get<bool>()) {
        for (const auto& t : j["size_trials"])
            if (t["size"][0] == w && t["size"][1] == h && t["best_method"] == method)
                rms = t["rms_error"].get<double>();
        EXPECT_GT(w, j["texture"][0].get<int>());
    } else {
        for (const auto& m : j["methods"])
            if (m["method"] == method) rms = m["rms_error"].get<double>();
        EXPECT_LE(w, j["texture"][0].get<int>());
    }
    EXPECT_GE(rms, 0) << scene << ": no figure for " << method << " at " << w << "x" << h;
    EXPECT_LE(rms, 0.01f) << scene << ": " << j["verdict"];
    EXPECT_NE(j["verdict"].get<std::string>().find(method), std::string::npos);
}

}  // namespace

TEST(PlanCli, PlaneMeetsTheDefaultTolerance) {
    expect_actionable_answer("plane");
}
TEST(PlanCli, PlaneImageMeetsTheDefaultTolerance) {
    expect_actionable_answer("plane_image", 256);
}
TEST(PlanCli, SphereMeetsTheDefaultTolerance) {
    expect_actionable_answer("sphere", 256);
}
TEST(PlanCli, QuadTiltedMeetsTheDefaultTolerance) {
    expect_actionable_answer("quad_tilted");
}
TEST(PlanCli, MixedMagnificationMeetsTheDefaultTolerance) {
    expect_actionable_answer("mixed_mag");
}

// When nothing can meet the tolerance the answer still names a method and a size, with
// the floor: 1e-6 is beyond every method at every size.
TEST(PlanCli, UnreachableToleranceGivesTheFloorAndWhy) {
    const nlohmann::json j =
        plan("mixed_mag", "--tolerance 0.000001 --methods trilinear,aniso");
    if (j.is_discarded()) return;
    EXPECT_FALSE(j["tolerance_met"].get<bool>());
    EXPECT_GT(j["floor_rms_error"].get<double>(), 1e-6);
    EXPECT_FALSE(j["size_trials"].empty());  // it magnifies: larger sizes were tried
    const std::string v = j["verdict"].get<std::string>();
    EXPECT_NE(v.find("floor"), std::string::npos) << v;
    EXPECT_NE(v.find(j["recommended_method"].get<std::string>()), std::string::npos) << v;
}
