// The native Radiance RGBE reader (lib/src/io/hdr_reader.h) on tiny hand-made files and
// on bigger ones OIIO writes, against OpenImageIO's hdr plugin on the same file: the same
// ImageInfo (metadata names and values) and bit-identical pixels. Flat and RLE
// scanlines (runs and literals at the 127/128 boundaries), both per scanline in one
// file, OIIO's eight orientation lines, GAMMA/EXPOSURE; headers it leaves to OIIO;
// truncated and corrupt files are one InputUnreadable error naming the rows.
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstring>
#include <random>

#include "io/image_io_detail.h"
#include "support/native_reader_check.h"
#include "support/test_util.h"
#include "texkit/io/io.h"

using namespace texkit_test;
namespace detail = texkit::detail;

namespace {

struct Rgbe {
    unsigned char r, g, b, e;
};

std::string header(int w, int h, const std::string& extra = "",
                   const std::string& res_format = "-Y %d +X %d") {
    char res[64];
    std::snprintf(res, sizeof res, res_format.c_str(), h, w);
    return "#?RADIANCE\n# made by test_hdr_reader\nFORMAT=32-bit_rle_rgbe\n" + extra +
           "\n" + res + "\n";
}

std::string flat_scanline(const std::vector<Rgbe>& px) {
    std::string s;
    for (const Rgbe& p : px) s += {char(p.r), char(p.g), char(p.b), char(p.e)};
    return s;
}

// One channel plane, new-style RLE: runs of 3..127 equal bytes as (128 + n, v), the
// rest as literals of up to 128 bytes (count, bytes...).
std::string rle_plane(const std::vector<unsigned char>& v) {
    std::string s;
    size_t x = 0;
    auto run_at = [&v](size_t i) {
        size_t n = 1;
        while (i + n < v.size() && n < 127 && v[i + n] == v[i]) ++n;
        return n;
    };
    while (x < v.size()) {
        const size_t n = run_at(x);
        if (n >= 3) {
            s += {char(128 + n), char(v[x])};
            x += n;
            continue;
        }
        size_t lit = 0;
        while (x + lit < v.size() && lit < 128 && run_at(x + lit) < 3) ++lit;
        s += char(lit);
        for (size_t i = 0; i < lit; ++i) s += char(v[x + i]);
        x += lit;
    }
    return s;
}

std::string rle_scanline(const std::vector<Rgbe>& px) {
    const size_t w = px.size();
    std::string s = {2, 2, char(w >> 8), char(w & 255)};
    for (int c = 0; c < 4; ++c) {
        std::vector<unsigned char> plane(w);
        for (size_t x = 0; x < w; ++x)
            plane[x] = c == 0 ? px[x].r : c == 1 ? px[x].g : c == 2 ? px[x].b : px[x].e;
        s += rle_plane(plane);
    }
    return s;
}

// Pixels with long runs (constant stretches), literal stretches, black (e = 0), and
// exponents from tiny (denormal floats) to huge.
std::vector<Rgbe> scanline_pixels(int w, int y) {
    std::vector<Rgbe> px(static_cast<size_t>(w));
    std::mt19937 rng(unsigned(y * 7919 + w));
    for (int x = 0; x < w; ++x) {
        const bool flat_stretch = (x / 150) % 2 == 0;
        const unsigned v = flat_stretch ? 77u : unsigned(rng());
        px[size_t(x)] = {(unsigned char)(v), (unsigned char)(v >> 8 | 0x80),
                         (unsigned char)(v >> 16),
                         (unsigned char)(x % 97 == 0   ? 0
                                         : x % 53 == 0 ? 1
                                                       : 120 + y % 20)};
    }
    if (w > 3) px[3].e = 255;
    return px;
}

std::string make_file(int w, int h, bool rle, const std::string& extra = "") {
    std::string f = header(w, h, extra);
    for (int y = 0; y < h; ++y) {
        const auto px = scanline_pixels(w, y);
        f += rle ? rle_scanline(px) : flat_scanline(px);
    }
    return f;
}

void write_file(const std::string& path, const std::string& data) {
    std::ofstream(path, std::ios::binary) << data;
}

// The first read_rows error on `path` (opened natively), or "" when all rows read.
std::string read_error(const std::string& path) {
    auto r = detail::open_native_reader(path, "hdr", {});
    if (!r) return "open: " + r.error().message;
    if (!r.value()) return "left to OIIO";
    const auto& info = r.value()->info();
    auto img = texkit::Image::create(info.width, info.height, 3);
    const texkit::Status s = r.value()->read_rows(0, info.height, img->view());
    if (s.ok()) return "";
    EXPECT_EQ(s.code(), texkit::ErrorCode::InputUnreadable);
    EXPECT_EQ(s.error().message.find('\n'), std::string::npos) << "one line";
    return s.error().message;
}

}  // namespace

// The fuzz seeds: OIIO's own RLE output, and a hand-made mix of RLE and flat scanlines
// with GAMMA, EXPOSURE and a "+Y H -X W" orientation.
TEST(NativeHdr, CorpusFilesMatchOpenImageIO) {
    const std::string corpus = std::string(TEXKIT_SOURCE_DIR) + "/tests/corpus/image_read/";
    for (const char* name : {"rgb.hdr", "rle_mixed_gamma.hdr"})
        expect_native_matches_oiio(corpus + name, "hdr");
}

TEST(NativeHdr, FlatScanlinesMatchOpenImageIO) {
    TempDir d;
    // Width 5 (< 8) is always flat; width 20 with flat scanlines (no 2 2 marker).
    for (int w : {1, 5, 20}) {
        const std::string p = d.file("flat" + std::to_string(w) + ".hdr");
        write_file(p, make_file(w, 3, false));
        expect_native_matches_oiio(p, "hdr");
    }
}

TEST(NativeHdr, RleScanlinesMatchOpenImageIO) {
    TempDir d;
    // 300 and 1000: runs of 127 then more of the same value, literals of 128 bytes.
    for (int w : {8, 127, 128, 129, 300, 1000}) {
        const std::string p = d.file("rle" + std::to_string(w) + ".hdr");
        const std::string f = make_file(w, 4, true);
        if (w == 300) {  // the encoder did write a 128-byte literal and a 127 run
            EXPECT_NE(f.find(std::string(1, char(128))), std::string::npos);
            EXPECT_NE(f.find(std::string(1, char(255))), std::string::npos);
        }
        write_file(p, f);
        expect_native_matches_oiio(p, "hdr");
    }
}

TEST(NativeHdr, FlatAndRleScanlinesMixedPerScanline) {
    TempDir d;
    const int w = 40;
    std::string f = header(w, 4);
    for (int y = 0; y < 4; ++y) {
        const auto px = scanline_pixels(w, y);
        f += y % 2 ? rle_scanline(px) : flat_scanline(px);
    }
    const std::string p = d.file("mixed.hdr");
    write_file(p, f);
    expect_native_matches_oiio(p, "hdr");
}

TEST(NativeHdr, ValuesAreMantissaTimesTwoToTheExponentMinus136) {
    TempDir d;
    const std::string p = d.file("v.hdr");
    write_file(p, header(2, 1) + flat_scanline({{128, 64, 1, 129}, {255, 1, 0, 0}}));
    auto img = texkit::read_image(p);
    ASSERT_TRUE(img) << img.error().message;
    EXPECT_EQ(img->data()[0], 128.0f / 128.0f);  // 128 * 2^(129 - 136) = 1
    EXPECT_EQ(img->data()[1], 0.5f);
    EXPECT_EQ(img->data()[2], 1.0f / 128.0f);
    for (int i = 3; i < 6; ++i) EXPECT_EQ(img->data()[i], 0.0f);  // e = 0: black
}

TEST(NativeHdr, OrientationGammaAndExposureMatchOpenImageIO) {
    TempDir d;
    const char* orders[] = {"-Y %d +X %d", "-Y %d -X %d", "+Y %d -X %d",
                            "+Y %d +X %d", "+X %d -Y %d", "+X %d +Y %d",
                            "-X %d +Y %d", "-X %d -Y %d", "-Y  %d   +X %d  "};
    int i = 0;
    for (const char* o : orders) {
        const std::string p = d.file(std::to_string(i++) + "_o.hdr");
        std::string f = header(9, 2, "", o);
        for (int y = 0; y < 2; ++y) f += rle_scanline(scanline_pixels(9, y));
        write_file(p, f);
        expect_native_matches_oiio(p, "hdr");
    }
    const char* extras[] = {"GAMMA=0.4545\n",
                            "GAMMA=1.0\n",
                            "GAMMA=0.99\n",
                            "GAMMA=0.5\n",
                            "GAMMA=3\n",
                            "EXPOSURE=2.5\n",
                            "EXPOSURE=0.125\nGAMMA=0.4167\nSOFTWARE=x\nPRIMARIES=0 0 1 1\n",
                            "  GAMMA=2\n"};
    for (const char* e : extras) {
        const std::string p = d.file(std::to_string(i++) + "_g.hdr");
        write_file(p, make_file(9, 2, true, e));
        expect_native_matches_oiio(p, "hdr");
    }
    auto r = detail::open_native_reader(d.file("9_g.hdr"), "hdr", {});  // GAMMA=0.4545
    ASSERT_TRUE(r && r.value());
    EXPECT_EQ(r.value()->info().colorspace_tag, "Gamma2.2");
}

TEST(NativeHdr, RowsInAnyOrderAndNativeTypesAreTheSame) {
    TempDir d;
    const std::string p = d.file("r.hdr");
    write_file(p, make_file(50, 6, true));
    auto whole = texkit::read_image(p);
    ASSERT_TRUE(whole);
    auto r = detail::open_native_reader(p, "hdr", {});
    ASSERT_TRUE(r && r.value());
    auto row = texkit::Image::create(50, 1, 3);
    const size_t n = 50 * 3;
    for (int y : {4, 1, 5, 0, 3, 3, 2}) {
        ASSERT_TRUE(r.value()->read_rows(y, y + 1, row->view()).ok());
        EXPECT_EQ(std::memcmp(row->data(), whole->data() + size_t(y) * n, n * 4), 0) << y;
    }
    std::vector<float> f(6 * n);
    ASSERT_TRUE(r.value()->read_rows_native(0, 6, texkit::PixelType::Float, f.data()).ok());
    EXPECT_EQ(std::memcmp(f.data(), whole->data(), f.size() * 4), 0);
    std::vector<uint16_t> h(6 * n);
    ASSERT_TRUE(r.value()->read_rows_native(0, 6, texkit::PixelType::Half, h.data()).ok());
    std::vector<uint16_t> want(6 * n);
    detail::store_floats_as(texkit::PixelType::Half, whole->data(), want.size(),
                            want.data());
    EXPECT_EQ(h, want);
}

// A bigger file as OIIO writes it (RLE), and any real .hdr on the machine.
TEST(NativeHdr, FilesOpenImageIOWritesMatchExactly) {
    TempDir d;
    const std::string p = d.file("big.hdr");
    {
        const int w = 1024, h = 512;
        std::vector<float> v(size_t(w) * h * 3);
        std::mt19937 rng(5);
        std::uniform_real_distribution<float> u(0.0f, 1.0f);
        for (size_t i = 0; i < v.size(); ++i)
            v[i] = (i / 3 / 1024) % 64 < 32 ? std::exp2(20.0f * u(rng) - 10.0f) : 0.25f;
        auto out = OIIO::ImageOutput::create(p);
        ASSERT_TRUE(out);
        ASSERT_TRUE(out->open(p, OIIO::ImageSpec(w, h, 3, OIIO::TypeDesc::FLOAT)));
        ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, v.data()));
        ASSERT_TRUE(out->close());
    }
    expect_native_matches_oiio(p, "hdr");
    // A real file where present (an earlier benchmark input here, 27 MB; no Blender
    // studio lights are installed on this machine).
    for (const char* real : {"/tmp/env19t/s4.hdr"})
        if (std::filesystem::exists(real)) expect_native_matches_oiio(real, "hdr");
}

TEST(NativeHdr, HeadersItDoesNotParseAreLeftToOpenImageIO) {
    TempDir d;
    const std::string px = flat_scanline({{1, 2, 3, 128}});
    const std::pair<const char*, std::string> cases[] = {
        // no "#?" (OIIO reads it anyway), a spaced GAMMA value, an unknown size line
        {"nomagic.hdr", "XXRADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 1\n" + px},
        {"gamma.hdr", "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\nGAMMA= 2\n\n-Y 1 +X 1\n" + px},
        {"long.hdr", "#?RADIANCE\n#" + std::string(200, 'x') +
                         "\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 1\n" + px},
        {"xyze.hdr", "#?RADIANCE\nFORMAT=32-bit_rle_xyze\n\n-Y 1 +X 1\n" + px},
        {"size.hdr", "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 -Y 1\n" + px},
    };
    for (const auto& [name, data] : cases) {
        const std::string p = d.file(name);
        write_file(p, data);
        auto native = detail::open_native_reader(p, "hdr", {});
        ASSERT_TRUE(native) << name << ": " << native.error().message;
        EXPECT_FALSE(native.value()) << name;
        auto oiio = texkit::ImageReader::open(p);  // OIIO's own verdict
        const bool oiio_reads = std::string(name) == "nomagic.hdr" ||
                                std::string(name) == "gamma.hdr" ||
                                std::string(name) == "long.hdr";
        EXPECT_EQ(bool(oiio), oiio_reads) << name;
    }
}

TEST(NativeHdr, TruncatedOrCorruptFilesAreOneLineErrors) {
    TempDir d;
    const std::string good = make_file(300, 4, true);
    const size_t data = header(300, 4).size();
    // Shorter than 4 RLE scanlines can be: refused at open, before any allocation.
    write_file(d.file("short.hdr"), good.substr(0, data + 20));
    EXPECT_NE(read_error(d.file("short.hdr")).find("truncated Radiance HDR file"),
              std::string::npos);
    // Cut inside the last scanline: the rows' error.
    write_file(d.file("cut.hdr"), good.substr(0, good.size() - 10));
    std::string e = read_error(d.file("cut.hdr"));
    EXPECT_NE(e.find("truncated or corrupt"), std::string::npos) << e;
    EXPECT_NE(e.find("scanline 3: unexpected end of file"), std::string::npos) << e;
    // A run longer than the plane, a zero count, a wrong width in the RLE header.
    std::string bad = good;
    bad[data + 4] = char(128 + 127);  // first plane: a 127-run ...
    bad[data + 6] = char(128 + 127);  // ... twice, then whatever follows overflows 300
    bad[data + 8] = char(128 + 127);
    write_file(d.file("run.hdr"), bad);
    EXPECT_NE(read_error(d.file("run.hdr")).find("bad run length"), std::string::npos);
    bad = good;
    bad[data + 4] = 0;
    write_file(d.file("zero.hdr"), bad);
    EXPECT_NE(read_error(d.file("zero.hdr")).find("bad run length"), std::string::npos);
    bad = good;
    bad[data + 3] = char(301 & 255);
    write_file(d.file("width.hdr"), bad);
    EXPECT_NE(read_error(d.file("width.hdr")).find("wrong scanline width"),
              std::string::npos);
    // And OIIO also refuses the cut file (the native error is not stricter than OIIO).
    auto oiio = detail::open_oiio_reader(d.file("cut.hdr"));
    ASSERT_TRUE(oiio);
    auto img = texkit::Image::create(300, 4, 3);
    EXPECT_FALSE(oiio.value()->read_rows(0, 4, img->view()).ok());
}

TEST(NativeHdr, BadMagicIsAOneLineError) {
    TempDir d;
    const std::string p = d.file("text.hdr");
    write_file(p, "this is not an image\n");
    auto r = texkit::ImageReader::open(p);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, texkit::ErrorCode::InputUnreadable);
    EXPECT_EQ(r.error().message.find('\n'), std::string::npos);
}
