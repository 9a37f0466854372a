// ASTC through libastcenc (compress/astc.cpp): round trips on tiny hand-made images,
// HDR values above 1, identical bytes for any thread count, the format names and the
// KTX2 header/DFD fields (KTX 2.0 and Khronos Data Format 1.3, parsed here by hand).
#include <cmath>

#include "support/test_util.h"
#include "texkit/compress/compress.h"
#include "texkit/io/containers.h"

namespace {

using texkit::ContainerFormat;
using texkit::compress::BlockFormat;
using texkit::compress::Effort;

uint32_t u32(const std::vector<uint8_t>& b, size_t at) {
    return uint32_t(b[at]) | uint32_t(b[at + 1]) << 8 | uint32_t(b[at + 2]) << 16 |
           uint32_t(b[at + 3]) << 24;
}

texkit::Image solid(int w, int h, std::initializer_list<float> rgba) {
    texkit::Image img(w, h, int(rgba.size()));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            int c = 0;
            for (float v : rgba) img.view().at(x, y, c++) = v;
        }
    return img;
}

texkit::Image gradient(int w, int h) {
    texkit::Image img(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            img.view().at(x, y, 0) = float(x) / float(w - 1);
            img.view().at(x, y, 1) = float(y) / float(h - 1);
            img.view().at(x, y, 2) = 0.5f + 0.3f * std::sin(0.2f * float(x + y));
        }
    return img;
}

texkit::Image round_trip(const texkit::Image& img, BlockFormat f, Effort e,
                         const texkit::Executor& exec, std::vector<uint8_t>* bytes) {
    EXPECT_TRUE(texkit::compress::encode_level(img.cview(), f, e, exec, bytes).ok());
    EXPECT_EQ(bytes->size(),
              texkit::compress::level_block_bytes(f, img.width(), img.height()));
    auto dec = texkit::compress::decode_level(bytes->data(), bytes->size(), img.width(),
                                              img.height(), f, exec);
    EXPECT_TRUE(dec.ok());
    return dec.ok() ? std::move(dec.value()) : texkit::Image(1, 1, 4);
}

TEST(Astc, NamesSizesAndBytes) {
    EXPECT_EQ(texkit::parse_container_format("ASTC-10x8-HDR"),
              ContainerFormat::ASTC_10x8_HDR);
    EXPECT_EQ(texkit::to_string(ContainerFormat::ASTC_12x12_SRGB), "astc-12x12-srgb");
    EXPECT_EQ(texkit::compress::to_string(BlockFormat::ASTC_5x4), "astc-5x4");
    EXPECT_EQ(texkit::compress::block_width(BlockFormat::ASTC_10x6_SRGB), 10);
    EXPECT_EQ(texkit::compress::block_height(BlockFormat::ASTC_10x6_SRGB), 6);
    EXPECT_TRUE(texkit::compress::block_is_float(BlockFormat::ASTC_6x6_HDR));
    EXPECT_TRUE(texkit::container_is_srgb(ContainerFormat::ASTC_6x6_SRGB));
    EXPECT_FALSE(texkit::container_is_srgb(ContainerFormat::ASTC_6x6_HDR));
    // 13 x 9 in 6 x 5 blocks: 3 x 2 blocks of 16 bytes.
    EXPECT_EQ(texkit::container_level_bytes(ContainerFormat::ASTC_6x5, 13, 9), 6u * 16u);
    EXPECT_EQ(texkit::vk_format_of(ContainerFormat::ASTC_4x4), 157u);
    EXPECT_EQ(texkit::vk_format_of(ContainerFormat::ASTC_12x12_SRGB), 184u);
    EXPECT_EQ(texkit::vk_format_of(ContainerFormat::ASTC_4x4_HDR), 1000066000u);
    EXPECT_EQ(texkit::vk_format_of(ContainerFormat::ASTC_12x12_HDR), 1000066013u);
    EXPECT_EQ(texkit::dxgi_format_of(ContainerFormat::ASTC_8x8), 0u);
}

TEST(Astc, SolidColourWithinOneStep) {
    texkit::Executor exec(1);
    const texkit::Image img = solid(13, 9, {0.2f, 0.6f, 0.9f, 0.5f});
    for (BlockFormat f : {BlockFormat::ASTC_4x4, BlockFormat::ASTC_6x5_SRGB,
                          BlockFormat::ASTC_12x12, BlockFormat::ASTC_10x5_SRGB}) {
        SCOPED_TRACE(std::string(texkit::compress::to_string(f)));
        std::vector<uint8_t> bytes;
        const texkit::Image dec = round_trip(img, f, Effort::Normal, exec, &bytes);
        ASSERT_EQ(dec.channels(), 4);
        const float want[4] = {0.2f, 0.6f, 0.9f, 0.5f};
        for (int y = 0; y < 9; ++y)
            for (int x = 0; x < 13; ++x)
                for (int c = 0; c < 4; ++c)
                    EXPECT_NEAR(dec.cview().at(x, y, c), want[c], 1.0f / 255.f + 1e-6f);
    }
}

TEST(Astc, GradientErrorFallsWithSmallerBlocks) {
    texkit::Executor exec(2);
    const texkit::Image img = gradient(48, 40);
    double psnr[2];
    int k = 0;
    for (BlockFormat f : {BlockFormat::ASTC_4x4, BlockFormat::ASTC_8x8}) {
        std::vector<uint8_t> bytes;
        const texkit::Image dec = round_trip(img, f, Effort::Normal, exec, &bytes);
        psnr[k++] =
            texkit::compress::measure_level_error(img.cview(), dec.cview(), f, false, exec)
                .psnr;
    }
    EXPECT_GT(psnr[0], 36.0);  // a smooth gradient at 8 bits per texel (39.8 seen)
    EXPECT_GT(psnr[1], 26.0);  // 2 bits per texel
    EXPECT_GT(psnr[0], psnr[1] + 2.0) << psnr[1];
}

TEST(Astc, HdrKeepsValuesAboveOneLdrClamps) {
    texkit::Executor exec(1);
    const texkit::Image img = solid(8, 8, {4.0f, 0.25f, 12.0f});
    std::vector<uint8_t> bytes;
    texkit::Image dec =
        round_trip(img, BlockFormat::ASTC_4x4_HDR, Effort::Normal, exec, &bytes);
    EXPECT_NEAR(dec.cview().at(3, 5, 0), 4.0f, 4.0f * 0.01f);
    EXPECT_NEAR(dec.cview().at(3, 5, 1), 0.25f, 0.25f * 0.01f);
    EXPECT_NEAR(dec.cview().at(3, 5, 2), 12.0f, 12.0f * 0.01f);
    EXPECT_NEAR(dec.cview().at(3, 5, 3), 1.0f, 0.01f);
    bytes.clear();
    dec = round_trip(img, BlockFormat::ASTC_4x4, Effort::Normal, exec, &bytes);
    EXPECT_NEAR(dec.cview().at(0, 0, 0), 1.0f, 1e-6f);
    EXPECT_NEAR(dec.cview().at(0, 0, 2), 1.0f, 1e-6f);
}

TEST(Astc, SameBytesForAnyThreadCount) {
    const texkit::Image img = texkit_test::random_image(70, 53, 4, 7);
    for (BlockFormat f : {BlockFormat::ASTC_6x6, BlockFormat::ASTC_10x5_HDR}) {
        std::vector<uint8_t> one, four;
        texkit::Executor e1(1), e4(4);
        ASSERT_TRUE(
            texkit::compress::encode_level(img.cview(), f, Effort::Fast, e1, &one).ok());
        ASSERT_TRUE(
            texkit::compress::encode_level(img.cview(), f, Effort::Fast, e4, &four).ok());
        EXPECT_EQ(one, four) << texkit::compress::to_string(f);
        auto d1 = texkit::compress::decode_level(one.data(), one.size(), 70, 53, f, e1);
        auto d4 = texkit::compress::decode_level(one.data(), one.size(), 70, 53, f, e4);
        ASSERT_TRUE(d1.ok() && d4.ok());
        EXPECT_TRUE(std::equal(d1->data(), d1->data() + d1->size(), d4->data()));
    }
}

TEST(Astc, Ktx2HeaderAndDfd) {
    const texkit::Image img = gradient(20, 12);
    struct Case {
        ContainerFormat f;
        uint32_t vk;
        uint8_t transfer, dim0, dim1, type;
        uint32_t lower, upper;
    } cases[] = {
        {ContainerFormat::ASTC_8x5_SRGB, 168, 2, 7, 4, 0, 0, 0xFFFFFFFFu},
        {ContainerFormat::ASTC_4x4, 157, 1, 3, 3, 0, 0, 0xFFFFFFFFu},
        {ContainerFormat::ASTC_12x10_HDR, 1000066012u, 1, 11, 9, 0xC0, 0xBF800000u,
         0x3F800000u},
    };
    for (const Case& k : cases) {
        SCOPED_TRACE(std::string(texkit::to_string(k.f)));
        texkit::ContainerImage ci;
        ci.format = k.f;
        ci.levels.push_back({img.cview()});
        auto file = texkit::encode_ktx2(ci);
        ASSERT_TRUE(file.ok()) << file.status().message();
        const std::vector<uint8_t>& b = *file;
        EXPECT_EQ(u32(b, 12), k.vk);
        EXPECT_EQ(u32(b, 16), 1u);  // typeSize 1 for block formats
        const uint32_t dfd = u32(b, 48);
        EXPECT_EQ(b[dfd + 12], 162);  // KHR_DF_MODEL_ASTC
        EXPECT_EQ(b[dfd + 14], k.transfer);
        EXPECT_EQ(b[dfd + 16], k.dim0);
        EXPECT_EQ(b[dfd + 17], k.dim1);
        EXPECT_EQ(b[dfd + 18], 0);
        EXPECT_EQ(b[dfd + 20], 16);  // bytesPlane0
        EXPECT_EQ(u32(b, dfd + 28), 0u | (127u << 16) | (uint32_t(k.type) << 24));
        EXPECT_EQ(u32(b, dfd + 36), k.lower);
        EXPECT_EQ(u32(b, dfd + 40), k.upper);
        // Level 0 byteLength (level index at 80: offset, length, uncompressed length).
        EXPECT_EQ(u32(b, 88), texkit::container_level_bytes(k.f, 20, 12));
    }
}

TEST(Astc, DdsRefusesAstc) {
    const texkit::Image img = gradient(8, 8);
    texkit::ContainerImage ci;
    ci.format = ContainerFormat::ASTC_4x4;
    ci.levels.push_back({img.cview()});
    auto file = texkit::encode_dds(ci);
    ASSERT_FALSE(file.ok());
    EXPECT_EQ(file.status().code(), texkit::ErrorCode::InvalidArgument);
    EXPECT_NE(file.status().message().find(".ktx2"), std::string::npos);
}

}  // namespace
