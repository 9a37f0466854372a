// Colour conversion: exact sRGB curves, 8-bit round trips, data passthrough, errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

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
