// Block formats in the KTX2 and DDS writers (texkit/io/containers.h): header fields and
// DFD parsed here from the KTX 2.0 / Khronos Data Format 1.3 / DDS reference pages,
// Zstandard supercompression, and independent decoders: OpenImageIO's DDS reader and
// NVTT's nvdecompress (Debian libnvtt-bin; skipped when absent) against our decoder.
#include <OpenImageIO/imageio.h>
#include <zstd.h>

#include <cstring>
#include <fstream>

#include "support/test_util.h"
#include "texkit/compress/compress.h"
#include "texkit/io/containers.h"
#include "texkit/mip/mipmap.h"

namespace {

using texkit::ContainerFormat;
using texkit::ContainerImage;
using texkit::DdsHeader;
using texkit::compress::BlockFormat;

uint32_t u32(const std::vector<uint8_t>& b, size_t at) {
    if (at + 4 > b.size()) return 0;
    return uint32_t(b[at]) | uint32_t(b[at + 1]) << 8 | uint32_t(b[at + 2]) << 16 |
           uint32_t(b[at + 3]) << 24;
}
uint64_t u64(const std::vector<uint8_t>& b, size_t at) {
    return uint64_t(u32(b, at)) | uint64_t(u32(b, at + 4)) << 32;
}

// A smooth colour image with alpha holes: what a cutout texture looks like.
texkit::Image test_image(int w, int h, int c) {
    texkit::Image img(w, h, c);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int k = 0; k < c; ++k) {
                float v =
                    0.5f + 0.45f * std::sin(0.3f * float(x + 2 * k) + 0.2f * float(y));
                if (k == 3) v = ((x / 3 + y / 2) % 3 == 0) ? 0.f : 1.f;
                img.view().at(x, y, k) = v;
            }
    return img;
}

struct Chain {
    std::vector<texkit::Image> levels;
    ContainerImage image(ContainerFormat f) const {
        ContainerImage ci;
        ci.format = f;
        for (const auto& l : levels) ci.levels.push_back({l.cview()});
        return ci;
    }
};

Chain chain_of(int w, int h, int c) {
    Chain ch;
    const int n = texkit::mip_level_count(w, h);
    for (int l = 0; l < n; ++l) {
        const texkit::LevelSize s = texkit::mip_level_size(w, h, l);
        ch.levels.push_back(test_image(s.width, s.height, c));
    }
    return ch;
}

std::vector<uint8_t> encoded(const texkit::Image& img, BlockFormat f) {
    texkit::Executor exec(1);
    std::vector<uint8_t> b;
    EXPECT_TRUE(texkit::compress::encode_level(img.cview(), f,
                                               texkit::compress::Effort::Normal, exec, &b));
    return b;
}

struct KtxCase {
    ContainerFormat format;
    uint32_t vk;
    uint8_t model, transfer, bytes;
    int channels;
};

TEST(CompressKtx2, BlockFormatHeaderDfdAndLevels) {
    const KtxCase cases[] = {
        {ContainerFormat::BC1, 131, 128, 1, 8, 3},
        {ContainerFormat::BC1_SRGB, 132, 128, 2, 8, 3},
        {ContainerFormat::BC1A, 133, 128, 1, 8, 4},
        {ContainerFormat::BC3_SRGB, 138, 130, 2, 16, 4},
        {ContainerFormat::BC4, 139, 131, 1, 8, 1},
        {ContainerFormat::BC5, 141, 132, 1, 16, 2},
    };
    for (const KtxCase& k : cases) {
        SCOPED_TRACE(std::string(texkit::to_string(k.format)));
        const Chain ch = chain_of(13, 6, k.channels);
        auto file = texkit::encode_ktx2(ch.image(k.format));
        ASSERT_TRUE(file.ok()) << file.error().message;
        const auto& b = file.value();
        EXPECT_EQ(u32(b, 12), k.vk);
        EXPECT_EQ(u32(b, 16), 1u);  // typeSize 1 for block formats
        EXPECT_EQ(u32(b, 20), 13u);
        EXPECT_EQ(u32(b, 24), 6u);
        EXPECT_EQ(u32(b, 36), 1u);  // faceCount
        EXPECT_EQ(u32(b, 40), 4u);  // levels 13x6, 6x3, 3x1, 1x1
        EXPECT_EQ(u32(b, 44), 0u);  // no supercompression
        const uint32_t dfd = u32(b, 48);
        EXPECT_EQ(b[dfd + 12], k.model);
        EXPECT_EQ(b[dfd + 14], k.transfer);
        EXPECT_EQ(b[dfd + 16], 3);  // 4x4 blocks
        EXPECT_EQ(b[dfd + 17], 3);
        EXPECT_EQ(b[dfd + 20], k.bytes);
        const auto bf = *texkit::container_block_format(k.format);
        for (int l = 0; l < 4; ++l) {
            const size_t e = 80 + size_t(l) * 24;
            const uint64_t at = u64(b, e), len = u64(b, e + 8);
            EXPECT_EQ(at % k.bytes, 0u);
            const std::vector<uint8_t> want = encoded(ch.levels[size_t(l)], bf);
            ASSERT_EQ(len, want.size()) << "level " << l;
            EXPECT_EQ(std::memcmp(b.data() + at, want.data(), want.size()), 0);
        }
    }
}

TEST(CompressKtx2, ZstdLevelsDecompressToTheSameBytes) {
    const Chain ch = chain_of(32, 16, 4);
    for (ContainerFormat f : {ContainerFormat::BC3, ContainerFormat::RGBA8}) {
        ContainerImage plain = ch.image(f), packed = ch.image(f);
        packed.zstd_level = 9;
        auto a = texkit::encode_ktx2(plain), z = texkit::encode_ktx2(packed);
        ASSERT_TRUE(a.ok() && z.ok());
        EXPECT_EQ(u32(z.value(), 44), 2u);  // supercompressionScheme: Zstandard
        EXPECT_LT(z->size(), a->size());
        for (int l = 0; l < 6; ++l) {
            const size_t e = 80 + size_t(l) * 24;
            const uint64_t raw_at = u64(*a, e), raw_len = u64(*a, e + 8);
            const uint64_t z_at = u64(*z, e), z_len = u64(*z, e + 8);
            ASSERT_EQ(u64(*z, e + 16), raw_len);
            std::vector<uint8_t> out(raw_len);
            const size_t n =
                ZSTD_decompress(out.data(), out.size(), z->data() + z_at, z_len);
            ASSERT_FALSE(ZSTD_isError(n));
            ASSERT_EQ(n, raw_len);
            EXPECT_EQ(std::memcmp(out.data(), a->data() + raw_at, raw_len), 0);
        }
    }
    ContainerImage bad = ch.image(ContainerFormat::BC1);
    bad.zstd_level = 99;
    EXPECT_FALSE(texkit::encode_ktx2(bad).ok());
}

TEST(CompressDds, FourCcAndDx10Headers) {
    const Chain ch = chain_of(8, 8, 4);
    struct Case {
        ContainerFormat f;
        const char* fourcc;
        uint32_t dxgi;  // 0: legacy
    } cases[] = {{ContainerFormat::BC1, "DXT1", 0},
                 {ContainerFormat::BC1A, "DXT1", 0},
                 {ContainerFormat::BC3, "DXT5", 0},
                 {ContainerFormat::BC1_SRGB, "DX10", 72},
                 {ContainerFormat::BC3_SRGB, "DX10", 78}};
    for (const Case& c : cases) {
        SCOPED_TRACE(std::string(texkit::to_string(c.f)));
        auto file = texkit::encode_dds(ch.image(c.f));
        ASSERT_TRUE(file.ok()) << file.error().message;
        const auto& b = file.value();
        EXPECT_EQ(std::memcmp(b.data() + 84, c.fourcc, 4), 0);
        EXPECT_TRUE(u32(b, 8) & 0x80000u);  // DDSD_LINEARSIZE
        const size_t level0 = texkit::container_level_bytes(c.f, 8, 8);
        EXPECT_EQ(u32(b, 20), level0);
        EXPECT_EQ(u32(b, 28), 4u);  // mip count
        if (c.dxgi) {
            EXPECT_EQ(u32(b, 128), c.dxgi);
        }
        const size_t data = c.dxgi ? 148 : 128;
        size_t total = 0;
        for (int l = 0; l < 4; ++l)
            total += texkit::container_level_bytes(c.f, 8 >> l, 8 >> l);
        EXPECT_EQ(b.size(), data + total);
    }
    // BC7 has no FourCC; r8-srgb has no DXGI format.
    EXPECT_FALSE(
        texkit::encode_dds(ch.image(ContainerFormat::BC7), DdsHeader::Legacy).ok());
    Chain grey = chain_of(4, 4, 1);
    EXPECT_FALSE(
        texkit::encode_dds(grey.image(ContainerFormat::R8_SRGB), DdsHeader::DX10).ok());
    EXPECT_TRUE(texkit::encode_dds(grey.image(ContainerFormat::R8_SRGB)).ok());
}

TEST(CompressContainers, DefaultFormatKeepsTheInputEncoding) {
    using texkit::PixelType;
    EXPECT_EQ(texkit::default_container_format(1, PixelType::UInt8, true),
              ContainerFormat::R8_SRGB);
    EXPECT_EQ(texkit::default_container_format(1, PixelType::UInt8, false),
              ContainerFormat::R8);
    EXPECT_EQ(texkit::default_container_format(2, PixelType::UInt8, true),
              ContainerFormat::RGBA8_SRGB);
    EXPECT_EQ(texkit::vk_format_of(ContainerFormat::R8_SRGB), 15u);
    EXPECT_EQ(texkit::vk_format_of(ContainerFormat::RG8_SRGB), 23u);
    for (const char* n : {"bc1", "bc1a-srgb", "bc3", "bc4", "bc5", "bc6h-signed",
                          "bc7-srgb", "r8-srgb", "rg8-srgb"}) {
        auto f = texkit::parse_container_format(n);
        ASSERT_TRUE(f) << n;
        EXPECT_EQ(texkit::to_string(*f), n);
    }
}

// Our decoder's output for level 0 of a DDS we wrote, as 8-bit RGBA.
std::vector<uint8_t> our_rgba8(const texkit::Image& img, ContainerFormat f) {
    texkit::Executor exec(1);
    const auto bf = *texkit::container_block_format(f);
    const std::vector<uint8_t> b = encoded(img, bf);
    auto dec = texkit::compress::decode_level(b.data(), b.size(), img.width(), img.height(),
                                              bf, exec);
    EXPECT_TRUE(dec.ok());
    std::vector<uint8_t> out;
    const int N = dec->channels();
    for (size_t i = 0; i < dec->size(); i += size_t(N)) {
        float px[4] = {0, 0, 0, 1};
        for (int c = 0; c < N; ++c) px[c] = dec->data()[i + size_t(c)];
        if (bf == BlockFormat::BC4) px[1] = px[2] = 0;  // decoders put R only
        if (bf == BlockFormat::BC5) px[2] = 0;
        for (float v : px) out.push_back(uint8_t(std::lround(v * 255.f)));
    }
    return out;
}

TEST(CompressInterop, OiioReadsOurBc1ToBc5Dds) {
    texkit_test::TempDir dir;
    struct Case {
        ContainerFormat f;
        int channels;
    } cases[] = {{ContainerFormat::BC1, 3},
                 {ContainerFormat::BC1A, 4},
                 {ContainerFormat::BC3, 4},
                 {ContainerFormat::BC4, 1},
                 {ContainerFormat::BC5, 2}};
    for (const Case& c : cases) {
        SCOPED_TRACE(std::string(texkit::to_string(c.f)));
        const texkit::Image img = test_image(12, 8, c.channels);
        ContainerImage ci;
        ci.format = c.f;
        ci.levels.push_back({img.cview()});
        const std::string path = dir.file(std::string(texkit::to_string(c.f)) + ".dds");
        ASSERT_TRUE(texkit::write_container(path, ci).ok());
        auto in = OIIO::ImageInput::open(path);
        ASSERT_TRUE(in) << OIIO::geterror();
        const OIIO::ImageSpec spec = in->spec();
        ASSERT_EQ(spec.width, 12);
        ASSERT_EQ(spec.height, 8);
        std::vector<uint8_t> px(size_t(12 * 8 * spec.nchannels));
        ASSERT_TRUE(
            in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, px.data()));
        const std::vector<uint8_t> ours = our_rgba8(img, c.f);
        int worst = 0;
        const int K = std::min(spec.nchannels, c.f == ContainerFormat::BC4   ? 1
                                               : c.f == ContainerFormat::BC5 ? 2
                                               : c.f == ContainerFormat::BC1 ? 3
                                                                             : 4);
        for (int i = 0; i < 12 * 8; ++i)
            for (int k = 0; k < K; ++k)
                worst = std::max(worst, std::abs(int(px[size_t(i * spec.nchannels + k)]) -
                                                 int(ours[size_t(i * 4 + k)])));
        // OIIO's decoder rounds its interpolants; ours truncates as NVTT does (both are
        // within the specification's 1/255 tolerance for interpolated entries).
        EXPECT_LE(worst, 1);
    }
}

TEST(CompressInterop, NvdecompressMatchesOurDecoderBitForBit) {
    if (!texkit_test::have_program("nvdecompress"))
        GTEST_SKIP() << "nvdecompress (Debian libnvtt-bin) is not installed";
    texkit_test::TempDir dir;
    struct Case {
        ContainerFormat f;
        int channels;
    } cases[] = {{ContainerFormat::BC1, 3},
                 {ContainerFormat::BC1A, 4},
                 {ContainerFormat::BC3, 4},
                 {ContainerFormat::BC4, 1},
                 {ContainerFormat::BC5, 2}};
    for (const Case& c : cases) {
        SCOPED_TRACE(std::string(texkit::to_string(c.f)));
        const texkit::Image img = test_image(16, 8, c.channels);
        ContainerImage ci;
        ci.format = c.f;
        ci.levels.push_back({img.cview()});
        const std::string path = dir.file(std::string(texkit::to_string(c.f)) + ".dds");
        ASSERT_TRUE(texkit::write_container(path, ci).ok());
        const auto r = texkit_test::run("cd " + texkit_test::quote(dir.path().string()) +
                                        " && nvdecompress " + texkit_test::quote(path));
        ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
        const std::string tga = path.substr(0, path.size() - 4) + ".tga";
        OIIO::ImageSpec config;  // read the TGA's straight alpha as it is (no premultiply)
        config.attribute("oiio:UnassociatedAlpha", 1);
        auto in = OIIO::ImageInput::open(tga, &config);
        ASSERT_TRUE(in) << OIIO::geterror();
        const OIIO::ImageSpec spec = in->spec();
        ASSERT_EQ(spec.width, 16);
        std::vector<uint8_t> px(size_t(16 * 8 * spec.nchannels));
        ASSERT_TRUE(
            in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, px.data()));
        const std::vector<uint8_t> ours = our_rgba8(img, c.f);
        const int K = c.f == ContainerFormat::BC4   ? 1
                      : c.f == ContainerFormat::BC5 ? 2
                      : c.f == ContainerFormat::BC1 ? 3
                                                    : 4;
        int diffs = 0;
        for (int i = 0; i < 16 * 8; ++i)
            for (int k = 0; k < std::min(K, spec.nchannels); ++k)
                diffs += px[size_t(i * spec.nchannels + k)] != ours[size_t(i * 4 + k)];
        EXPECT_EQ(diffs, 0);
    }
}

}  // namespace
