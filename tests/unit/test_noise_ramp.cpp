// texgen noise's --ramp syntax (tools/common/noise_ramp.h): stops, presets, errors.
#include <gtest/gtest.h>

#include "common/noise_ramp.h"

namespace {

using texkit_cli::parse_ramp;

TEST(NoiseRampSyntax, StopsPresetsAndEvenSpacing) {
    auto r = parse_ramp("0:#000000,0.5:#ff8000,1:#ffffff");
    ASSERT_TRUE(r.ok());
    ASSERT_EQ(r.value().size(), 3u);
    EXPECT_DOUBLE_EQ(r.value()[1].position, 0.5);
    EXPECT_FLOAT_EQ(r.value()[1].rgb[0], 1.f);
    EXPECT_FLOAT_EQ(r.value()[1].rgb[1], 128.f / 255);
    EXPECT_FLOAT_EQ(r.value()[1].rgb[2], 0.f);
    auto even = parse_ramp("#000000,#808080,#ffffff");
    ASSERT_TRUE(even.ok());
    EXPECT_DOUBLE_EQ(even.value()[1].position, 0.5);
    for (const char* preset : {"grey", "GRAY", "terrain", "fire"})
        EXPECT_TRUE(parse_ramp(preset).ok()) << preset;
    EXPECT_EQ(parse_ramp("terrain").value().back().rgb[0], 1.f);
}

TEST(NoiseRampSyntax, BadRampsNameTheFlagAndTheBadPart) {
    for (const char* bad : {"0:#000000", "0:#00000g,1:#ffffff", "0.7:#000000,0.2:#ffffff",
                            "x:#000000,1:#ffffff", "0:#000000,1.5:#ffffff"}) {
        auto r = parse_ramp(bad);
        ASSERT_FALSE(r.ok()) << bad;
        EXPECT_EQ(r.error().code, texkit::ErrorCode::InvalidArgument);
        EXPECT_NE(r.error().message.find("--ramp '"), std::string::npos)
            << r.error().message;
    }
    EXPECT_NE(parse_ramp("0:#00000g,1:#ffffff").error().message.find("#00000g"),
              std::string::npos);
}

}  // namespace
