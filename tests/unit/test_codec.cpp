// The codec stage (lib/src/io/deflate.*, exr_mip_writer.cpp, tiff_tile_writer.cpp):
// predictors on hand-made rows, and streamed EXR/TIFF mip chains written with levels
// interleaved, read back level by level through OIIO, byte-identical for any thread
// count.
#include <Imath/half.h>
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "io/deflate.h"
#include "io/streaming_writer.h"
#include "support/test_util.h"
#include "texkit/io/io.h"
#include "texkit/mip/mipmap.h"

using namespace texkit;
using texkit_test::TempDir;

namespace {

using texkit_test::slurp;

// A deterministic, not-flat value for texel (x, y), channel c of level l, in [0, 1].
float texel(int x, int y, int c, int l) {
    const unsigned h = unsigned(x) * 73856093u ^ unsigned(y) * 19349663u ^
                       unsigned(c + 1) * 83492791u ^ unsigned(l + 7) * 2654435761u;
    return float(((x + 2 * y + 5 * c + l) % 16) * 16 + (h >> 28)) / 255.f;
}

Image level_image(int w, int h, int channels, int l) {
    Image img(w, h, channels);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < channels; ++c) img.view().at(x, y, c) = texel(x, y, c, l);
    return img;
}

// Writes a 37x23 chain with 16x16 tiles, the tile rows of every level interleaved
// (coarse levels first: what the streaming pipeline never does, and RANDOM_Y / the
// spill file must still take).
void write_chain(const std::string& path, int channels, const TextureWriteOptions& o,
                 int threads) {
    const int W = 37, H = 23, L = mip_level_count(W, H);
    Executor exec(threads);
    auto w = detail::create_streaming_mip_writer(path, W, H, channels, o, exec);
    ASSERT_TRUE(w) << w.error().message;
    std::vector<Image> levels;
    for (int l = 0; l < L; ++l) {
        const LevelSize s = mip_level_size(W, H, l);
        levels.push_back(level_image(s.width, s.height, channels, l));
    }
    const int th = o.tile_height;
    for (int t = 0; t * th < H; ++t)
        for (int l = L - 1; l >= 0; --l) {
            const Image& img = levels[size_t(l)];
            if (t * th >= img.height()) continue;
            const int y1 = std::min(img.height(), (t + 1) * th);
            ASSERT_TRUE(
                w.value()->write_rows(l, t * th, img.cview().rows(t * th, y1)).ok());
        }
    ASSERT_FALSE(std::filesystem::exists(path));  // not before commit
    ASSERT_TRUE(w.value()->commit().ok());
}

float stored(float v, PixelType t) {
    switch (t) {
    case PixelType::Half: return float(Imath::half(v));
    case PixelType::UInt8: return std::floor(v * 255.f + 0.5f) / 255.f;
    case PixelType::UInt16: return std::floor(v * 65535.f + 0.5f) / 65535.f;
    default: return v;
    }
}

void expect_chain(const std::string& path, int channels, PixelType t) {
    const int W = 37, H = 23, L = mip_level_count(W, H);
    auto r = ImageReader::open(path);
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(r.value()->info().miplevels, L);
    for (int l = 0; l < L; ++l) {
        auto img = read_image(path, nullptr, {}, 0, l);
        ASSERT_TRUE(img) << img.error().message;
        const LevelSize s = mip_level_size(W, H, l);
        ASSERT_EQ(img->width(), s.width);
        ASSERT_EQ(img->height(), s.height);
        ASSERT_EQ(img->channels(), channels);
        int bad = 0;
        for (int y = 0; y < s.height; ++y)
            for (int x = 0; x < s.width; ++x)
                for (int c = 0; c < channels; ++c)
                    bad +=
                        std::abs(img->at(x, y, c) - stored(texel(x, y, c, l), t)) > 1e-6f;
        EXPECT_EQ(bad, 0) << path << " level " << l;
    }
}

}  // namespace

TEST(Codec, HorizontalPredictorDifferencesPerSample) {
    // Two RGB pixels per row, two rows: each sample minus the same sample to its left.
    uint8_t tile[] = {10, 20, 30, 11, 18, 40, 5, 5, 5, 4, 6, 250};
    detail::tiff_horizontal_predict(tile, 2, 2, 3, 1);
    const uint8_t want[] = {10, 20, 30, 1, uint8_t(-2), 10, 5, 5, 5, uint8_t(-1), 1, 245};
    for (int i = 0; i < 12; ++i) EXPECT_EQ(tile[i], want[i]) << i;
}

TEST(Codec, FloatPredictorIsBytePlanesThenDifferences) {
    // One row, two one-channel floats: planes MSB first, then byte-wise differences.
    const float row[2] = {1.0f, -2.0f};  // 0x3f800000, 0xc0000000
    uint8_t out[8];
    detail::tiff_float_predict(reinterpret_cast<const uint8_t*>(row), 2, 1, 1, 4, out);
    const uint8_t planes[8] = {0x3f, 0xc0, 0x80, 0x00, 0x00, 0x00, 0x00, 0x00};
    uint8_t want[8];
    want[0] = planes[0];
    for (int i = 1; i < 8; ++i) want[i] = uint8_t(planes[i] - planes[i - 1]);
    for (int i = 0; i < 8; ++i) EXPECT_EQ(out[i], want[i]) << i;
}

TEST(Codec, IncompressibleExrChunkIsStoredRaw) {
    const uint8_t raw[3] = {0x12, 0xfe, 0x7a};
    std::vector<uint8_t> out, scratch;
    detail::exr_zip_pack(raw, 3, detail::kDeflateLevel, out, scratch);
    ASSERT_EQ(out.size(), 3u);  // as large as unpacked: OpenEXR reads it as raw
    EXPECT_TRUE(std::equal(out.begin(), out.end(), raw));
    std::vector<uint8_t> zeros(4096, 0);
    detail::exr_zip_pack(zeros.data(), zeros.size(), detail::kDeflateLevel, out, scratch);
    EXPECT_LT(out.size(), 100u);
}

TEST(Codec, ExrChainsRoundTripForEveryCoreCodec) {
    TempDir d;
    for (const char* comp : {"zip", "zips", "none"})
        for (PixelType t : {PixelType::Half, PixelType::Float}) {
            TextureWriteOptions o;
            o.type = t;
            o.compression = comp;
            o.tile_width = o.tile_height = 16;
            const std::string p =
                d.file(std::string(comp) + std::string(to_string(t)) + ".exr");
            write_chain(p, 4, o, 1);
            expect_chain(p, 4, t);
        }
}

TEST(Codec, TiffChainsRoundTripForEveryType) {
    TempDir d;
    for (const char* comp : {"zip", "none"})
        for (PixelType t : {PixelType::UInt8, PixelType::UInt16, PixelType::Float}) {
            for (int channels : {1, 3, 4}) {
                TextureWriteOptions o;
                o.type = t;
                o.compression = comp;
                o.tile_width = o.tile_height = 16;
                o.alpha_channel = channels == 4 ? 3 : -1;
                o.attributes = {{"oiio:ColorSpace", "sRGB"}, {"wrapmodes", "black,black"}};
                const std::string p = d.file(std::string(comp) + std::string(to_string(t)) +
                                             std::to_string(channels) + ".tif");
                write_chain(p, channels, o, 1);
                expect_chain(p, channels, t);
                auto r = ImageReader::open(p);
                ASSERT_TRUE(r);
                EXPECT_EQ(r.value()->info().attribute("wrapmodes"), "black,black");
                EXPECT_EQ(r.value()->info().alpha_channel, o.alpha_channel);
            }
        }
}

TEST(Codec, OutputBytesDoNotDependOnThreadCount) {
    TempDir d;
    for (const char* ext : {".exr", ".tif"}) {
        TextureWriteOptions o;
        o.type = PixelType::Half;
        o.tile_width = o.tile_height = 16;
        o.attributes = {{"DateTime", "2026:01:01 00:00:00"}};
        write_chain(d.file(std::string("t1") + ext), 3, o, 1);
        write_chain(d.file(std::string("t3") + ext), 3, o, 3);
        const std::string a = slurp(d.file(std::string("t1") + ext));
        EXPECT_FALSE(a.empty());
        EXPECT_EQ(a, slurp(d.file(std::string("t3") + ext))) << ext;
    }
}

TEST(Codec, AbandonedWriterLeavesNoFiles) {
    TempDir d;
    for (const char* name : {"a.tif", "a.exr"}) {
        TextureWriteOptions o;
        o.tile_width = o.tile_height = 16;
        Executor exec(1);
        {
            auto w = detail::create_streaming_mip_writer(d.file(name), 37, 23, 3, o, exec);
            ASSERT_TRUE(w);
            Image l1 = level_image(18, 11, 3, 1);
            ASSERT_TRUE(w.value()->write_rows(1, 0, l1.cview()).ok());
        }  // destroyed without commit()
    }
    EXPECT_TRUE(std::filesystem::is_empty(d.path()));
}

TEST(Codec, EightBitPngRowsMatchOiioInAnyOrder) {
    TempDir d;
    for (int channels : {1, 2, 3, 4}) {
        Image img(21, 13, channels);
        for (int y = 0; y < 13; ++y)
            for (int x = 0; x < 21; ++x)
                for (int c = 0; c < channels; ++c)
                    img.view().at(x, y, c) = float((x * 7 + y * 13 + c * 50) % 256) / 255.f;
        const std::string p = d.file("p" + std::to_string(channels) + ".png");
        WriteOptions wo;
        wo.alpha_channel = channels % 2 == 0 ? channels - 1 : -1;
        ASSERT_TRUE(write_image(p, img.cview(), wo).ok());
        auto r = ImageReader::open(p);
        ASSERT_TRUE(r);
        // Rows 8..12 first, then 0..3 (the decoder restarts), then 4..7.
        Image back(21, 13, channels);
        for (auto [y0, y1] : {std::pair{8, 13}, {0, 4}, {4, 8}})
            ASSERT_TRUE(r.value()->read_rows(y0, y1, back.view().rows(y0, y1)).ok());
        // OIIO's own float decode of the same file (straight alpha, as texkit opens it).
        OIIO::ImageSpec config;
        config.attribute("oiio:UnassociatedAlpha", 1);
        auto in = OIIO::ImageInput::open(p, &config);
        ASSERT_TRUE(in);
        std::vector<float> oiio(back.size());
        ASSERT_TRUE(in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, oiio.data()));
        for (size_t i = 0; i < oiio.size(); ++i) ASSERT_EQ(back.data()[i], oiio[i]) << i;
    }
}

TEST(Codec, TruncatedPngIsAnErrorNotGrey) {
    TempDir d;
    Image img(64, 64, 3);
    for (size_t i = 0; i < img.size(); ++i) img.data()[i] = float(i % 251) / 255.f;
    ASSERT_TRUE(write_image(d.file("a.png"), img.cview(), {}).ok());
    const std::string bytes = slurp(d.file("a.png"));
    std::ofstream(d.file("cut.png"), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    auto r = ImageReader::open(d.file("cut.png"));
    if (!r) {  // refused at open: also a clean error
        EXPECT_EQ(r.error().code, ErrorCode::InputUnreadable);
        return;
    }
    Image back(64, 64, 3);
    const Status s = r.value()->read_rows(0, 64, back.view());
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.code(), ErrorCode::InputUnreadable);
    EXPECT_EQ(s.message().find('\n'), std::string::npos) << s.message();
}
