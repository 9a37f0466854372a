// texgen mipmap -o OUT.ktx2|OUT.dds and texconv --to cube -o OUT.ktx2|OUT.dds end to
// end: the level data equals texkit's own mip chain quantised, the headers are what
// the specs say (parsed here independently), DDS files read back through OIIO, and a
// texture that cannot be stored fails with one line, exit 2 and no file.
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "support/test_util.h"
#include "texkit/io/io.h"
#include "texkit/mip/mipmap.h"

namespace {

using texkit_test::slurp_bytes;

using texkit_test::quote;
using texkit_test::run;
using texkit_test::TempDir;

const std::string kTexgen = TEXGEN_EXE;
const std::string kTexconv = TEXCONV_EXE;

uint32_t u32(const std::vector<uint8_t>& b, size_t at) {
    if (at + 4 > b.size()) return 0;
    return uint32_t(b[at]) | uint32_t(b[at + 1]) << 8 | uint32_t(b[at + 2]) << 16 |
           uint32_t(b[at + 3]) << 24;
}
uint64_t u64(const std::vector<uint8_t>& b, size_t at) {
    return uint64_t(u32(b, at)) | uint64_t(u32(b, at + 4)) << 32;
}

size_t files_in(const TempDir& d) {
    size_t n = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(d.path()))
        ++n;
    return n;
}

// level 0 and the levels build_mip_chain makes from it with default options.
std::vector<texkit::Image> reference_chain(const std::string& path, int alpha) {
    std::vector<texkit::Image> levels;
    auto img = texkit::read_image(path);
    EXPECT_TRUE(img.ok());
    texkit::MipmapOptions mo;
    mo.alpha_channel = alpha;
    auto rest = texkit::build_mip_chain(img->cview(), mo, texkit::Executor(1));
    EXPECT_TRUE(rest.ok());
    levels.push_back(std::move(img.value()));
    for (auto& l : rest.value()) levels.push_back(std::move(l));
    return levels;
}

TEST(CliContainers, Ktx2Rgba32fLevelsEqualTheMipChain) {
    TempDir d;
    const texkit::Image src = texkit_test::random_image(19, 12, 3, 11, 0.f, 4.f);
    texkit::WriteOptions wo;
    wo.type = texkit::PixelType::Float;
    ASSERT_TRUE(texkit::write_image(d.file("in.exr"), src.cview(), wo).ok());
    const auto r = run(kTexgen + " mipmap " + quote(d.file("in.exr")) + " -o " +
                       quote(d.file("out.ktx2")) + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["container_format"], "rgba32f");  // float input -> rgba32f by default
    const auto ref = reference_chain(d.file("in.exr"), -1);
    const auto b = slurp_bytes(d.file("out.ktx2"));
    ASSERT_GT(b.size(), 80u);
    EXPECT_EQ(u32(b, 12), 109u);  // VK_FORMAT_R32G32B32A32_SFLOAT
    EXPECT_EQ(u32(b, 20), 19u);
    EXPECT_EQ(u32(b, 24), 12u);
    ASSERT_EQ(u32(b, 40), uint32_t(ref.size()));  // levelCount: 19x12 .. 1x1
    for (size_t l = 0; l < ref.size(); ++l) {
        const uint64_t off = u64(b, 80 + 24 * l), len = u64(b, 88 + 24 * l);
        EXPECT_EQ(off % 16, 0u);  // lcm(16, 4)
        const auto& img = ref[l];
        ASSERT_EQ(len, uint64_t(img.width()) * img.height() * 16);
        ASSERT_LE(off + len, b.size());
        for (int y = 0; y < img.height(); ++y)
            for (int x = 0; x < img.width(); ++x)
                for (int c = 0; c < 4; ++c) {
                    float v;
                    std::memcpy(&v, &b[off + ((size_t(y) * img.width() + x) * 4 + c) * 4],
                                4);
                    const float want = c < 3 ? img.at(x, y, c) : 1.f;  // RGB -> alpha 1
                    ASSERT_EQ(v, want) << "level " << l << " " << x << "," << y << "," << c;
                }
    }
}

// An 8-bit RGBA PNG stored as data (no colour conversion) in a DDS with the automatic
// (legacy) header: OIIO reads every level, equal to the chain quantised to 8 bits.
TEST(CliContainers, DdsRgba8ReadsBackThroughOiioLevelByLevel) {
    TempDir d;
    const texkit::Image src = texkit_test::random_image(21, 10, 4, 12);
    texkit::WriteOptions wo;
    wo.type = texkit::PixelType::UInt8;
    wo.alpha_channel = 3;
    ASSERT_TRUE(texkit::write_image(d.file("in.png"), src.cview(), wo).ok());
    const std::string out = d.file("out.dds");
    const auto r = run(kTexgen + " mipmap " + quote(d.file("in.png")) + " -o " +
                       quote(out) + " --colorspace data --format rgba8");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto b = slurp_bytes(out);
    EXPECT_EQ(u32(b, 0), 0x20534444u);
    EXPECT_EQ(u32(b, 80), 0x41u);  // legacy DDPF_RGB | DDPF_ALPHAPIXELS
    const auto ref = reference_chain(d.file("in.png"), 3);
    EXPECT_EQ(u32(b, 28), uint32_t(ref.size()));  // dwMipMapCount
    auto in = OIIO::ImageInput::open(out);
    ASSERT_TRUE(in) << OIIO::geterror();
    for (size_t l = 0; l < ref.size(); ++l) {
        ASSERT_TRUE(in->seek_subimage(0, int(l)));
        const auto& img = ref[l];
        ASSERT_EQ(in->spec().width, img.width());
        ASSERT_EQ(in->spec().height, img.height());
        ASSERT_EQ(in->spec().nchannels, 4);
        std::vector<uint8_t> px(img.size());
        ASSERT_TRUE(in->read_image(0, int(l), 0, 4, OIIO::TypeDesc::UINT8, px.data()));
        for (size_t i = 0; i < img.size(); ++i) {
            const int want = int(std::lround(std::clamp(img.data()[i], 0.f, 1.f) * 255.f));
            ASSERT_EQ(int(px[i]), want) << "level " << l << " value " << i;
        }
    }
    // oiiotool lists the same chain.
    if (texkit_test::have_program("oiiotool")) {
        const auto info = run("oiiotool --info -v " + quote(out));
        EXPECT_EQ(info.exit_code, 0);
        EXPECT_NE(info.out.find("21x10 10x5 5x2 2x1 1x1"), std::string::npos) << info.out;
    }
}

TEST(CliContainers, SrgbPngDefaultsToRgba8SrgbKtx2AndDx10Dds) {
    TempDir d;
    const texkit::Image src = texkit_test::random_image(8, 8, 4, 13);
    texkit::WriteOptions wo;
    wo.type = texkit::PixelType::UInt8;
    wo.alpha_channel = 3;
    ASSERT_TRUE(texkit::write_image(d.file("in.png"), src.cview(), wo).ok());
    auto r = run(kTexgen + " mipmap " + quote(d.file("in.png")) + " -o " +
                 quote(d.file("a.ktx2")) + " -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "");  // --quiet
    auto b = slurp_bytes(d.file("a.ktx2"));
    EXPECT_EQ(u32(b, 12), 43u);  // VK_FORMAT_R8G8B8A8_SRGB
    // DFD transferFunction (byte 10 of the basic block) is SRGB.
    EXPECT_EQ(b[u32(b, 48) + 4 + 10], 2);
    r = run(kTexgen + " mipmap " + quote(d.file("in.png")) + " -o " +
            quote(d.file("a.dds")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    b = slurp_bytes(d.file("a.dds"));
    EXPECT_EQ(u32(b, 84), 0x30315844u);  // "DX10": sRGB needs the DXGI format
    EXPECT_EQ(u32(b, 128), 29u);         // DXGI_FORMAT_R8G8B8A8_UNORM_SRGB
    // Level 0 of an 8-bit sRGB input survives decode + encode exactly.
    for (int i = 0; i < 8 * 8 * 4; ++i)
        ASSERT_EQ(int(b[148 + size_t(i)]), int(std::lround(src.data()[i] * 255.f))) << i;
}

TEST(CliContainers, FiveChannelsIntoRgba8IsAUsageErrorAndWritesNothing) {
    TempDir d;
    const texkit::Image src = texkit_test::random_image(4, 4, 5, 14);
    ASSERT_TRUE(texkit::write_image(d.file("five.exr"), src.cview()).ok());
    for (const char* ext : {"ktx2", "dds"}) {
        const std::string out = d.file(std::string("out.") + ext);
        const auto r = run(kTexgen + " mipmap " + quote(d.file("five.exr")) + " -o " +
                           quote(out) + " --format rgba8");
        EXPECT_EQ(r.exit_code, 2) << ext;
        EXPECT_EQ(texkit_test::count_lines(r.err), 1u) << r.err;
        EXPECT_NE(r.err.find("texgen mipmap: error:"), std::string::npos) << r.err;
        EXPECT_NE(r.err.find("5 channels"), std::string::npos) << r.err;
        EXPECT_FALSE(std::filesystem::exists(out));
    }
    EXPECT_EQ(files_in(d), 1u);  // no temporaries left either
    // A bad --format name is a usage error too.
    const auto r = run(kTexgen + " mipmap " + quote(d.file("five.exr")) + " -o " +
                       quote(d.file("x.ktx2")) + " --format bc7");
    EXPECT_EQ(r.exit_code, 2);
}

TEST(CliContainers, TexconvCubeKtx2AndDds) {
    TempDir d;
    const texkit::Image ll = texkit_test::random_image(32, 16, 3, 15);
    texkit::WriteOptions wo;
    wo.type = texkit::PixelType::Half;
    ASSERT_TRUE(texkit::write_image(d.file("sky.exr"), ll.cview(), wo).ok());
    auto r = run(kTexconv + " " + quote(d.file("sky.exr")) + " --to cube --layout cube " +
                 "--face-size 8 --mipmap -o " + quote(d.file("sky.ktx2")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto b = slurp_bytes(d.file("sky.ktx2"));
    EXPECT_EQ(u32(b, 12), 97u);  // half input -> VK_FORMAT_R16G16B16A16_SFLOAT
    EXPECT_EQ(u32(b, 20), 8u);
    EXPECT_EQ(u32(b, 24), 8u);
    EXPECT_EQ(u32(b, 36), 6u);  // faceCount
    EXPECT_EQ(u32(b, 40), 4u);  // 8, 4, 2, 1
    for (size_t l = 0; l < 4; ++l) {
        const uint64_t n = 8 >> l;
        EXPECT_EQ(u64(b, 88 + 24 * l), 6 * n * n * 8) << "level " << l;
    }
    // The same cube as a legacy RGBA8 DDS: OIIO sees a cube map of six faces.
    r = run(kTexconv + " " + quote(d.file("sky.exr")) +
            " --to cube --face-size 8 --format rgba8 -o " + quote(d.file("sky.dds")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    b = slurp_bytes(d.file("sky.dds"));
    EXPECT_EQ(u32(b, 112), 0xFE00u);  // DDSCAPS2_CUBEMAP | all faces
    auto in = OIIO::ImageInput::open(d.file("sky.dds"));
    ASSERT_TRUE(in) << OIIO::geterror();
    EXPECT_EQ(in->spec().width, 8);
    EXPECT_EQ(in->spec().height, 48);
    EXPECT_EQ(in->spec().get_string_attribute("textureformat"), "CubeFace Environment");
    // A cube container with a strip layout, or a lat-long into KTX2, is refused.
    r = run(kTexconv + " " + quote(d.file("sky.exr")) + " --to cube --layout strip-h -o " +
            quote(d.file("bad.ktx2")));
    EXPECT_EQ(r.exit_code, 2);
    r = run(kTexconv + " " + quote(d.file("sky.exr")) + " --to latlong -o " +
            quote(d.file("bad.dds")));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_FALSE(std::filesystem::exists(d.file("bad.ktx2")));
    EXPECT_FALSE(std::filesystem::exists(d.file("bad.dds")));
}

}  // namespace
