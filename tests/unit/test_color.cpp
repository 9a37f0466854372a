// Colour conversion: exact sRGB curves, 8-bit round trips, data passthrough, errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <vector>

#include "texkit/core/color.h"

using namespace texkit;

TEST(Color, SrgbCurveMatchesIec61966) {
    EXPECT_DOUBLE_EQ(srgb_to_linear(0.0), 0.0);
    EXPECT_DOUBLE_EQ(srgb_to_linear(1.0), 1.0);
    EXPECT_NEAR(srgb_to_linear(0.5), 0.21404114, 1e-8);
    EXPECT_NEAR(srgb_to_linear(0.04045), 0.04045 / 12.92, 1e-12);
    EXPECT_NEAR(linear_to_srgb(0.5), 0.73535698, 1e-8);  // the "188 not 128" grey
    for (double v = 0; v <= 1.0; v += 1.0 / 64)
        EXPECT_NEAR(linear_to_srgb(srgb_to_linear(v)), v, 1e-12);
    EXPECT_NEAR(srgb_to_linear(-0.5), -srgb_to_linear(0.5), 1e-15);  // mirrored below 0
}

TEST(Color, CanonicalNames) {
    EXPECT_EQ(canonical_colorspace("sRGB"), "srgb");
    EXPECT_EQ(canonical_colorspace("Linear"), "linear");
    EXPECT_EQ(canonical_colorspace("scene_linear"), "linear");
    EXPECT_EQ(canonical_colorspace("raw"), "data");
    EXPECT_EQ(canonical_colorspace("Gamma2.2"), "gamma2.2");
    EXPECT_EQ(canonical_colorspace("ACEScg"), "ACEScg");
    EXPECT_TRUE(is_data_colorspace("Non-Color"));
}

TEST(Color, EightBitTableRoundTripsExactly) {
    auto dec = ColorConverter::create("srgb", "linear");
    auto enc = ColorConverter::create("linear", "srgb");
    ASSERT_TRUE(dec && enc);
    const std::vector<float> t = dec->table(256);
    ASSERT_EQ(t.size(), 256u);
    for (int i = 0; i < 256; ++i) {
        float px[3] = {t[i], t[i], t[i]};
        enc->apply(px, 1, 3, 3);
        EXPECT_EQ(int(std::lrint(px[0] * 255.f)), i);
    }
}

TEST(Color, ConvertsOnlyColourChannels) {
    auto cc = ColorConverter::create("srgb", "linear");
    ASSERT_TRUE(cc);
    float px[4] = {0.5f, 0.5f, 0.5f, 0.5f};
    cc->apply(px, 1, 4, color_channel_count(4, 3));
    EXPECT_NEAR(px[0], 0.21404114f, 1e-6);
    EXPECT_EQ(px[3], 0.5f);  // alpha untouched
    float ga[2] = {0.5f, 0.5f};
    cc->apply(ga, 1, 2, color_channel_count(2, 1));
    EXPECT_NEAR(ga[0], 0.21404114f, 1e-6);
    EXPECT_EQ(ga[1], 0.5f);
}

TEST(Color, DataAndSameSpaceAreIdentity) {
    EXPECT_TRUE(ColorConverter::create("data", "linear")->is_identity());
    EXPECT_TRUE(ColorConverter::create("srgb", "data")->is_identity());
    EXPECT_TRUE(ColorConverter::create("sRGB", "srgb")->is_identity());
    EXPECT_FALSE(ColorConverter::create("gamma2.2", "linear")->is_identity());
    float v[1] = {0.5f};
    ColorConverter::create("gamma2.2", "linear")->apply(v, 1, 1, 1);
    EXPECT_NEAR(v[0], std::pow(0.5, 2.2), 1e-6);
}

TEST(Color, UnknownSpaceWithoutOcioIsAnError) {
    if (std::getenv("OCIO")) GTEST_SKIP() << "$OCIO is set";
    auto cc = ColorConverter::create("ACEScg", "linear");
    ASSERT_FALSE(cc);
    EXPECT_EQ(cc.error().code, ErrorCode::InvalidArgument);
    EXPECT_NE(cc.error().message.find("ACEScg"), std::string::npos);
}

TEST(Color, OcioConfigSpacesConvert) {
    // A tiny OCIO config written by the test: "lin" (reference) and "half" = lin * 0.5.
    const std::string dir = ::testing::TempDir();
    const std::string path = dir + "/texkit_test_config.ocio";
    FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_TRUE(f);
    std::fputs(
        "ocio_profile_version: 2\n"
        "roles:\n  scene_linear: lin\n  default: lin\n"
        "displays:\n  sRGB:\n    - !<View> {name: Raw, colorspace: lin}\n"
        "colorspaces:\n"
        "  - !<ColorSpace>\n    name: lin\n    isdata: false\n"
        "  - !<ColorSpace>\n    name: half\n    isdata: false\n"
        "    to_scene_reference: !<MatrixTransform> {matrix: [2,0,0,0, 0,2,0,0, 0,0,2,0, "
        "0,0,0,1]}\n",
        f);
    std::fclose(f);
    // texkit reads $OCIO once per process; ctest runs every test in its own process.
    setenv("OCIO", path.c_str(), 1);
    auto cc = ColorConverter::create("half", "linear");
    ASSERT_TRUE(cc) << cc.error().message;
    float px[3] = {0.25f, 0.5f, 1.f};
    cc->apply(px, 1, 3, 3);
    EXPECT_NEAR(px[0], 0.5f, 1e-6);
    EXPECT_NEAR(px[1], 1.0f, 1e-6);
    EXPECT_NEAR(px[2], 2.0f, 1e-6);
    // Mixed: OCIO space to a built-in one (linear -> srgb after the OCIO step).
    auto mixed = ColorConverter::create("half", "srgb");
    ASSERT_TRUE(mixed);
    float g[3] = {0.25f, 0.25f, 0.25f};
    mixed->apply(g, 1, 3, 3);
    EXPECT_NEAR(g[0], linear_to_srgb(0.5), 1e-5);
    unsetenv("OCIO");
}

namespace {
// texkit's 8-bit writers' rounding (clamp, times 255, round half up; NaN -> 0).
int writer_code(float v) {
    const float s = std::clamp(v, 0.f, 1.f) * 255.f + 0.5f;
    return s == s ? int(s) : 0;
}
float next_up(float v) {
    return std::nextafter(v, 2.f);
}
}  // namespace

// apply_8bit gives, for every texel, the code the writer would store from apply()'s
// float: checked on every 251st float in [0, 1], one ulp either side of each code
// step, and the special values.
TEST(Color, Apply8bitEqualsApplyThenWriterRounding) {
    for (const char* to : {"srgb", "gamma2.2", "linear"}) {
        auto cc = ColorConverter::create("linear", to);
        ASSERT_TRUE(cc);
        std::vector<float> xs;
        for (uint32_t b = 0; b <= 0x3F800000u; b += 251)
            xs.push_back(std::bit_cast<float>(b));
        // One ulp around each step of the reference (found on a fine grid).
        int prev = writer_code(xs[0]);
        const size_t grid = xs.size();
        for (size_t i = 1; i < grid; ++i) {
            float v = xs[i];
            cc->apply(&v, 1, 1, 1);
            const int code = writer_code(v);
            if (code != prev)
                for (float x = xs[i - 1]; x <= xs[i]; x = next_up(x)) xs.push_back(x);
            prev = code;
        }
        const float special[] = {0.f,
                                 -0.f,
                                 -1e-30f,
                                 -1.f,
                                 1.f,
                                 next_up(1.f),
                                 7.f,
                                 std::numeric_limits<float>::infinity(),
                                 -std::numeric_limits<float>::infinity(),
                                 std::numeric_limits<float>::quiet_NaN(),
                                 std::numeric_limits<float>::denorm_min()};
        xs.insert(xs.end(), std::begin(special), std::end(special));
        std::vector<float> want = xs;
        cc->apply(want.data(), want.size(), 1, 1);
        std::vector<float> got = xs;
        cc->apply_8bit(ImageView(got.data(), int(got.size()), 1, 1), 1, Executor(1));
        size_t bad = 0;
        for (size_t i = 0; i < xs.size(); ++i) {
            if (got[i] != float(writer_code(want[i])) / 255.f) ++bad;
            if (writer_code(got[i]) != writer_code(want[i]) && bad < 5)
                ADD_FAILURE() << to << ": x=" << xs[i] << " code " << writer_code(got[i])
                              << " want " << writer_code(want[i]);
        }
        EXPECT_EQ(bad, 0u) << to;
    }
}

// Only the colour channels are encoded; alpha and any thread count change nothing.
TEST(Color, Apply8bitLeavesAlphaAndIsThreadCountIndependent) {
    auto cc = ColorConverter::create("linear", "srgb");
    ASSERT_TRUE(cc);
    const int W = 301, H = 67;
    std::vector<float> a(size_t(W) * H * 4);
    for (size_t i = 0; i < a.size(); ++i) a[i] = float((i * 2654435761u) % 1000) / 999.f;
    std::vector<float> b = a, ref = a;
    cc->apply_8bit(ImageView(a.data(), W, H, 4), 3, Executor(1));
    cc->apply_8bit(ImageView(b.data(), W, H, 4), 3, Executor(2));
    EXPECT_EQ(a, b);
    for (size_t i = 3; i < a.size(); i += 4) ASSERT_EQ(a[i], ref[i]) << i;  // alpha
    EXPECT_NEAR(a[0], float(writer_code(float(linear_to_srgb(ref[0])))) / 255.f, 0.f);
}
