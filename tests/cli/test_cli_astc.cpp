// ASTC end to end: our level 0 written as a .astc file (ARM's 16-byte header) and
// decoded by the astcenc CLI (Debian astcenc; skipped when absent) equals our decoder
// exactly; texgen mipmap and texconv write ASTC KTX2 files that ktx-parse (npm; skipped
// when unavailable) reads as meant; ASTC in DDS is a one-line usage error, no file.
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "support/ktx_parse_util.h"
#include "support/test_util.h"
#include "texkit/compress/compress.h"
#include "texkit/io/io.h"

namespace {

using texkit::compress::BlockFormat;
using texkit_test::quote;
using texkit_test::run;
using texkit_test::TempDir;

const std::string kTexgen = TEXGEN_EXE;
const std::string kTexconv = TEXCONV_EXE;
const std::string kNpmDir = TEXKIT_NPM_DIR;

texkit::Image smooth_image(int w, int h, int c, float scale) {
    texkit::Image img(w, h, c);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int k = 0; k < c; ++k)
                img.view().at(x, y, k) =
                    scale * (0.5f + 0.4f * std::sin(0.11f * float(x) + 0.07f * float(y) +
                                                    float(k)));
    return img;
}

// ARM's .astc file: magic 0x5CA1AB13, block x, y, z (1 byte each), then the image
// x, y, z sizes as 24-bit little-endian numbers, then the blocks.
void write_astc_file(const std::string& path, BlockFormat f, int w, int h,
                     const std::vector<uint8_t>& blocks) {
    std::vector<uint8_t> b = {0x13,
                              0xAB,
                              0xA1,
                              0x5C,
                              uint8_t(texkit::compress::block_width(f)),
                              uint8_t(texkit::compress::block_height(f)),
                              1};
    for (int v : {w, h, 1})
        for (int k = 0; k < 3; ++k) b.push_back(uint8_t(v >> (8 * k)));
    b.insert(b.end(), blocks.begin(), blocks.end());
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}

// The RGBA of an image file as float (OIIO's own conversion), alpha left unassociated
// (OIIO premultiplies PNG colour by alpha unless told not to).
std::vector<float> read_rgba(const std::string& path, int* w, int* h) {
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in) return {};
    const OIIO::ImageSpec& s = in->spec();
    *w = s.width, *h = s.height;
    std::vector<float> px(size_t(s.width) * size_t(s.height) * size_t(s.nchannels));
    if (!in->read_image(0, 0, 0, s.nchannels, OIIO::TypeDesc::FLOAT, px.data())) return {};
    if (s.nchannels != 4) return {};
    return px;
}

TEST(CliAstc, AstcencDecodesOurBlocksAsWeDo) {
    if (!texkit_test::have_program("astcenc")) GTEST_SKIP() << "astcenc CLI not installed";
    TempDir d;
    const int W = 37, H = 23;
    struct Case {
        BlockFormat f;
        const char* mode;  // astcenc decode mode: -dl LDR, -ds sRGB, -dh HDR
        const char* ext;
        float scale;
    } cases[] = {{BlockFormat::ASTC_6x5, "-dl", ".png", 1.f},
                 {BlockFormat::ASTC_8x8_SRGB, "-ds", ".png", 1.f},
                 {BlockFormat::ASTC_4x4_HDR, "-dh", ".exr", 6.f}};
    texkit::Executor exec(2);
    for (const Case& c : cases) {
        const std::string name(texkit::compress::to_string(c.f));
        SCOPED_TRACE(name);
        const texkit::Image img = smooth_image(W, H, 4, c.scale);
        std::vector<uint8_t> blocks;
        ASSERT_TRUE(texkit::compress::encode_level(
                        img.cview(), c.f, texkit::compress::Effort::Fast, exec, &blocks)
                        .ok());
        auto ours =
            texkit::compress::decode_level(blocks.data(), blocks.size(), W, H, c.f, exec);
        ASSERT_TRUE(ours.ok());
        const std::string astc = d.file(name + ".astc"), out = d.file(name + c.ext);
        write_astc_file(astc, c.f, W, H, blocks);
        auto r =
            run("astcenc " + std::string(c.mode) + " " + quote(astc) + " " + quote(out));
        ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
        int w = 0, h = 0;
        const std::vector<float> theirs = read_rgba(out, &w, &h);
        ASSERT_EQ(w, W);
        ASSERT_EQ(h, H);
        ASSERT_EQ(theirs.size(), ours->size());
        size_t differ = 0;
        const bool hdr = texkit::compress::block_is_float(c.f);
        for (size_t i = 0; i < theirs.size(); ++i) {
            const float a = ours->data()[i], b = theirs[i];
            // 8-bit files: the same 8-bit value; EXR: the same half value.
            if (hdr ? a != b : std::lrint(a * 255.f) != std::lrint(b * 255.f)) {
                if (differ++ < 4)
                    ADD_FAILURE() << "value " << i << ": ours " << a << ", astcenc " << b;
            }
        }
        EXPECT_EQ(differ, 0u);
    }
}

// A bumpy unit-normal field as 0.5 n + 0.5 (3 channels), quantised to 8 bits.
texkit::Image normal_image(int w, int h) {
    texkit::Image img(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float nx = 0.5f * std::sin(0.3f * float(x)) * std::cos(0.17f * float(y));
            const float ny = 0.4f * std::sin(0.23f * float(y) + 0.05f * float(x));
            const float n[3] = {nx, ny, std::sqrt(1.f - nx * nx - ny * ny)};
            for (int k = 0; k < 3; ++k)
                img.view().at(x, y, k) = std::round((0.5f * n[k] + 0.5f) * 255.f) / 255.f;
        }
    return img;
}

TEST(CliAstc, NormalMapsAreCodedAsAstcencNormalDoes) {
    // encode_level(normal_map) is `astcenc -cl ... -normal` (rrrg swizzle, normal-map
    // metric): the same bytes from the same PNG; `astcenc -dl -normal` decodes them as
    // decode_level(normal_map) does (x, y, z rebuilt, 1); and the mode beats coding the
    // RGB normals directly at the same block size on the angle.
    if (!texkit_test::have_program("astcenc")) GTEST_SKIP() << "astcenc CLI not installed";
    TempDir d;
    const int W = 37, H = 23;
    const BlockFormat f = BlockFormat::ASTC_6x6;
    const texkit::Image img = normal_image(W, H);
    texkit::WriteOptions wo;
    wo.type = texkit::PixelType::UInt8;
    const std::string png = d.file("n.png");
    ASSERT_TRUE(texkit::write_image(png, img.cview(), wo).ok());
    texkit::Executor exec(2);
    const auto normal = texkit::compress::Effort::Normal;  // astcenc -medium
    std::vector<uint8_t> ours, plain;
    ASSERT_TRUE(
        texkit::compress::encode_level(img.cview(), f, normal, true, exec, &ours).ok());
    ASSERT_TRUE(
        texkit::compress::encode_level(img.cview(), f, normal, false, exec, &plain).ok());
    auto r = run("astcenc -cl " + quote(png) + " " + quote(d.file("theirs.astc")) +
                 " 6x6 -medium -normal -silent -j 1");
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    std::ifstream in(d.file("theirs.astc"), std::ios::binary);
    const std::vector<uint8_t> file{std::istreambuf_iterator<char>(in),
                                    std::istreambuf_iterator<char>()};
    ASSERT_EQ(file.size(), 16 + ours.size());
    EXPECT_TRUE(std::equal(ours.begin(), ours.end(), file.begin() + 16));

    write_astc_file(d.file("ours.astc"), f, W, H, ours);
    r = run("astcenc -dl " + quote(d.file("ours.astc")) + " " + quote(d.file("dec.png")) +
            " -normal -silent");
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    auto dec =
        texkit::compress::decode_level(ours.data(), ours.size(), W, H, f, true, exec);
    ASSERT_TRUE(dec.ok());
    int w = 0, h = 0;
    const std::vector<float> theirs = read_rgba(d.file("dec.png"), &w, &h);
    ASSERT_EQ(theirs.size(), dec->size());
    size_t differ = 0;
    for (size_t i = 0; i < theirs.size(); ++i)
        differ += std::lrint(dec->data()[i] * 255.f) != std::lrint(theirs[i] * 255.f);
    EXPECT_EQ(differ, 0u);

    auto dec_plain =
        texkit::compress::decode_level(plain.data(), plain.size(), W, H, f, false, exec);
    ASSERT_TRUE(dec_plain.ok());
    const auto e_normal =
        texkit::compress::measure_level_error(img.cview(), dec->cview(), f, true, exec);
    const auto e_plain = texkit::compress::measure_level_error(
        img.cview(), dec_plain->cview(), f, true, exec);
    EXPECT_GT(e_normal.mean_angle_deg, 0.0);
    EXPECT_LT(e_normal.mean_angle_deg, e_plain.mean_angle_deg);
}

TEST(CliAstc, TexgenAndTexconvWriteAstcKtx2) {
    TempDir d;
    texkit::WriteOptions wo;
    wo.type = texkit::PixelType::UInt8;
    const std::string png = d.file("in.png");
    ASSERT_TRUE(texkit::write_image(png, smooth_image(40, 24, 3, 1.f).cview(), wo).ok());
    auto r = run(kTexgen + " mipmap " + quote(png) + " -o " + quote(d.file("a.ktx2")) +
                 " --format astc-6x6 --report");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("level 0: PSNR"), std::string::npos) << r.out;
    // Level 0: 7 x 4 blocks of 16 bytes; the file holds the whole chain.
    EXPECT_GT(std::filesystem::file_size(d.file("a.ktx2")), 7u * 4u * 16u);
    texkit::WriteOptions ho;
    ho.type = texkit::PixelType::Half;
    ASSERT_TRUE(
        texkit::write_image(d.file("sky.exr"), smooth_image(64, 32, 3, 5.f).cview(), ho)
            .ok());
    r = run(kTexconv + " " + quote(d.file("sky.exr")) +
            " --to cube --face-size 16 --mipmap --format astc-4x4-hdr -o " +
            quote(d.file("c.ktx2")));
    ASSERT_EQ(r.exit_code, 0) << r.err;

    const std::string script = texkit_test::ktx_parse_script(kNpmDir);
    if (script.empty())
        GTEST_SKIP()
            << "ktx-parse unavailable (needs node, and npm with network access once)";
    r = run("node " + quote(script) + " " + quote(d.file("a.ktx2")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["vkFormat"], 165);  // VK_FORMAT_ASTC_6x6_UNORM_BLOCK
    EXPECT_EQ(j["colorModel"], 162);
    EXPECT_EQ(j["transfer"], 1);
    EXPECT_EQ(j["block"], nlohmann::json::array({5, 5, 0, 0}));
    r = run("node " + quote(script) + " " + quote(d.file("c.ktx2")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["vkFormat"], 1000066000);  // VK_FORMAT_ASTC_4x4_SFLOAT_BLOCK
    EXPECT_EQ(j["colorModel"], 162);
    EXPECT_EQ(j["faces"], 6);
    EXPECT_EQ(j["levels"], 5);
    r = run(kTexgen + " mipmap " + quote(png) + " -o " + quote(d.file("s.ktx2")) +
            " --format astc-10x8-srgb --zstd 3");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = run("node " + quote(script) + " " + quote(d.file("s.ktx2")));
    j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["vkFormat"], 178);  // VK_FORMAT_ASTC_10x8_SRGB_BLOCK
    EXPECT_EQ(j["transfer"], 2);
    EXPECT_EQ(j["scheme"], 2);
    EXPECT_EQ(j["block"], nlohmann::json::array({9, 7, 0, 0}));
}

TEST(CliAstc, AstcInDdsIsAUsageError) {
    TempDir d;
    texkit::WriteOptions wo;
    wo.type = texkit::PixelType::UInt8;
    const std::string png = d.file("in.png");
    ASSERT_TRUE(texkit::write_image(png, smooth_image(16, 16, 3, 1.f).cview(), wo).ok());
    const auto r = run(kTexgen + " mipmap " + quote(png) + " -o " + quote(d.file("x.dds")) +
                       " --format astc-4x4");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(texkit_test::count_lines(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find("ktx2"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(d.file("x.dds")));
}

}  // namespace
