// The one output path (texkit/io/texture_output.h): tags, the level check before the
// rename, the stored type, maketx's statistics; on tiny hand-made images.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "support/test_util.h"
#include "texkit/io/texture_output.h"

using namespace texkit_test;

namespace {

texkit::TextureOutputOptions linear_options() {
    texkit::TextureOutputOptions o;
    o.tags.colorspace = "linear";
    return o;
}

TEST(TextureOutput, AChainIsCheckedAndReportsWhatIsStored) {
    TempDir d;
    // 4x2 -> 2x1 -> 1x1: the whole floor-rule chain, values 0.25 everywhere.
    texkit::Image l0(4, 2, 3), l1(2, 1, 3), l2(1, 1, 3);
    for (texkit::Image* l : {&l0, &l1, &l2})
        for (size_t i = 0; i < l->size(); ++i) l->data()[i] = 0.25f;
    const std::string path = d.file("t.exr");
    auto w =
        texkit::write_texture(path, {l0.cview(), l1.cview(), l2.cview()}, linear_options());
    ASSERT_TRUE(w) << w.error().message;
    EXPECT_EQ(w->levels, 3);
    EXPECT_EQ(w->type, texkit::PixelType::Half);  // Auto in OpenEXR
    EXPECT_EQ(w->path, path);
    auto r = texkit::ImageReader::open(path);
    ASSERT_TRUE(r);
    const texkit::ImageInfo& info = r.value()->info();
    EXPECT_EQ(info.attribute("texkit:colorspace"), "linear");
    EXPECT_EQ(info.attribute("oiio:AverageColor"), "0.25,0.25,0.25");
    EXPECT_EQ(info.attribute("oiio:ConstantColor"), "0.25,0.25,0.25");
    // The check names a file that declares other levels than were written.
    auto bad = texkit::check_written_texture(path, 2, 4, 2);
    ASSERT_FALSE(bad);
    EXPECT_EQ(bad.error().code, texkit::ErrorCode::Internal);
    EXPECT_NE(bad.error().message.find("declares 3 mip levels but 2 were written"),
              std::string::npos)
        << bad.error().message;
    EXPECT_FALSE(texkit::check_written_texture(path, 3, 8, 2));
}

TEST(TextureOutput, RefusesWhatItCannotWriteTrulyAndLeavesNoFile) {
    TempDir d;
    texkit::Image l0(4, 4, 1), wrong(3, 2, 1);
    const std::string path = d.file("t.exr");
    // Level 1 off the floor rule (4x4 -> 2x2).
    auto r = texkit::write_texture(path, {l0.cview(), wrong.cview()}, linear_options());
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, texkit::ErrorCode::InvalidArgument);
    // No colour space: the tags could not say what the values are.
    r = texkit::write_texture(path, {l0.cview()}, texkit::TextureOutputOptions{});
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, texkit::ErrorCode::InvalidArgument);
    // Several levels into a format that holds one.
    r = texkit::write_texture(d.file("t.png"), {l0.cview(), texkit::Image(2, 2, 1).cview()},
                              linear_options());
    ASSERT_FALSE(r);
    size_t files = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(d.path()))
        ++files;
    EXPECT_EQ(files, 0u);
}

TEST(TextureOutput, TheStoredTypeIsReadBackAndClipsAreCounted) {
    TempDir d;
    texkit::Image img(2, 2, 1);
    img.data()[0] = -0.5f;
    img.data()[1] = 0.5f;
    img.data()[2] = 2.f;
    img.data()[3] = 1.f;
    auto o = linear_options();
    o.write.type = texkit::PixelType::Half;
    auto w = texkit::write_texture(d.file("h.tif"), {img.cview()}, o);
    ASSERT_TRUE(w) << w.error().message;
    EXPECT_EQ(w->type, texkit::PixelType::Float);  // OIIO's TIFF writer promotes half
    EXPECT_EQ(texkit::count_clipped(img.cview(), texkit::Executor(1)), 2u);
    EXPECT_EQ(texkit::clipped_warning(2, texkit::PixelType::UInt8),
              "2 values of level 0 are outside [0, 1] and were clipped to fit uint8 (write "
              ".exr, or a half or float output type, to keep them)");
}

}  // namespace

// PixelStats (texkit/core/pixel_stats.h), the one statistics pass of the output path and
// of maketx's detection flags: exact equality, strip- and thread-independent means.
TEST(PixelStats, ExactEqualityStripAndThreadIndependentMean) {
    texkit::Image img(5, 7, 4);
    for (int y = 0; y < 7; ++y)
        for (int x = 0; x < 5; ++x) {
            const float g = float((x * 3 + y * 5) % 256) / 255.f;
            img.at(x, y, 0) = img.at(x, y, 1) = img.at(x, y, 2) = g;
            img.at(x, y, 3) = 1.f;
        }
    texkit::PixelStats whole(4), strips(4);
    whole.add(img.cview(), texkit::Executor(1));
    for (int y = 0; y < 7; y += 3)
        strips.add(img.cview().rows(y, std::min(7, y + 3)), texkit::Executor(2));
    EXPECT_EQ(whole.count(), 35u);
    EXPECT_EQ(whole.mean(), strips.mean());  // bit-identical
    double sum = 0;
    for (int y = 0; y < 7; ++y)
        for (int x = 0; x < 5; ++x) sum += img.at(x, y, 0);
    EXPECT_NEAR(whole.mean()[0], sum / 35, 1e-15);
    EXPECT_TRUE(whole.monochrome());
    EXPECT_TRUE(whole.constant_channel(3));
    EXPECT_FALSE(whole.constant_channel(0));
    EXPECT_FALSE(whole.constant());
    // Near misses: green one 8-bit code up in one texel; alpha 254/255 in one texel.
    img.at(4, 6, 1) += 1.f / 255.f;
    img.at(0, 3, 3) = 254.f / 255.f;
    texkit::PixelStats near(4);
    near.add(img.cview(), texkit::Executor(1));
    EXPECT_FALSE(near.monochrome());
    EXPECT_FALSE(near.constant_channel(3));
    // One value everywhere is constant; one ulp off, or a NaN, is not.
    texkit::Image flat(3, 2, 2);
    for (size_t i = 0; i < flat.size(); ++i) flat.data()[i] = i % 2 ? 0.25f : 3.5f;
    texkit::PixelStats f(2);
    f.add(flat.cview(), texkit::Executor(1));
    EXPECT_TRUE(f.constant());
    EXPECT_EQ(f.first(), (std::vector<float>{3.5f, 0.25f}));
    EXPECT_FALSE(f.monochrome());  // two channels
    flat.at(2, 1, 0) = std::nextafter(3.5f, 4.f);
    texkit::PixelStats g(2);
    g.add(flat.cview(), texkit::Executor(1));
    EXPECT_FALSE(g.constant());
    EXPECT_TRUE(g.constant_channel(1));
    flat.at(2, 1, 0) = std::nanf("");
    texkit::PixelStats h(2);
    h.add(flat.cview(), texkit::Executor(1));
    EXPECT_FALSE(h.constant_channel(0));
    EXPECT_TRUE(texkit::PixelStats(3).mean().empty());
    EXPECT_FALSE(texkit::PixelStats(3).constant());
}
