// The native PNG (libspng) and JPEG (libjpeg-turbo) readers against OpenImageIO on the
// same files: the same ImageInfo (as the OIIO path through the module describes it)
// and the same pixels (difference 0: PNG samples are exact; the JPEG decoder is the
// same libjpeg-turbo with the same settings, accurate IDCT and fancy upsampling).
// Files the native readers do not describe (Exif, zTXt, ...) must be left to OIIO.
// Also: the output-format table (image_io.cpp) against OIIO's writers.
#include <Imath/half.h>
#include <OpenImageIO/imageio.h>
#include <libdeflate.h>

#include <algorithm>
#include <cstring>

#include "core/util.h"
#include "io/image_io_detail.h"
#include "support/native_reader_check.h"
#include "support/test_util.h"
#include "texkit/io/io.h"

namespace fs = std::filesystem;
using namespace texkit_test;
namespace detail = texkit::detail;

namespace {

const std::string kCorpus = std::string(TEXKIT_SOURCE_DIR) + "/tests/corpus/image_read/";

// ---- a minimal PNG writer: any header chunks, one IDAT of the given filtered rows
std::string be32(uint32_t v) {
    return {char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
}
std::string chunk(const std::string& type, const std::string& data) {
    const uint32_t crc =
        libdeflate_crc32(libdeflate_crc32(0, type.data(), 4), data.data(), data.size());
    return be32(uint32_t(data.size())) + type + data + be32(crc);
}
std::string ihdr(uint32_t w, uint32_t h, int depth, int color, int interlace = 0) {
    return chunk("IHDR", be32(w) + be32(h) + char(depth) + char(color) + '\0' + '\0' +
                             char(interlace));
}
// rows: raw bytes per row, each prefixed with filter type 0 here.
std::string png(const std::string& header_chunks, const std::vector<std::string>& rows) {
    std::string raw;
    for (const auto& r : rows) raw += '\0' + r;
    libdeflate_compressor* c = libdeflate_alloc_compressor(6);
    std::string z(libdeflate_zlib_compress_bound(c, raw.size()), '\0');
    z.resize(libdeflate_zlib_compress(c, raw.data(), raw.size(), z.data(), z.size()));
    libdeflate_free_compressor(c);
    return std::string("\x89PNG\r\n\x1a\n", 8) + header_chunks + chunk("IDAT", z) +
           chunk("IEND", "");
}
std::string bytes(std::initializer_list<int> v) {
    std::string s;
    for (int b : v) s += char(b);
    return s;
}
void write_file(const std::string& path, const std::string& data) {
    std::ofstream(path, std::ios::binary) << data;
}

}  // namespace

TEST(NativePng, CorpusFilesMatchOpenImageIO) {
    for (const char* f : {"rgb8.png", "rgba16.png", "palette.png", "interlaced.png"})
        expect_native_matches_oiio(kCorpus + f, "png");
    expect_native_matches_oiio(
        std::string(TEXKIT_SOURCE_DIR) + "/samples/checker_gradient.png", "png");
}

TEST(NativePng, EveryColourTypeDepthAndTransparencyMatchesOpenImageIO) {
    TempDir d;
    const std::string rgb3 = bytes({10, 20, 30, 200, 100, 0});
    const struct {
        const char* name;
        std::string data;
    } cases[] = {
        {"grey1", png(ihdr(8, 1, 1, 0), {bytes({0xb1})})},
        {"grey2", png(ihdr(4, 1, 2, 0), {bytes({0x1b})})},
        {"grey4_trns",
         png(ihdr(2, 1, 4, 0) + chunk("tRNS", bytes({0, 1})), {bytes({0x1f})})},
        {"grey8_trns",
         png(ihdr(2, 1, 8, 0) + chunk("tRNS", bytes({0, 7})), {bytes({7, 9})})},
        {"grey16", png(ihdr(2, 1, 16, 0), {bytes({1, 2, 255, 4})})},
        {"grey16_trns",
         png(ihdr(2, 1, 16, 0) + chunk("tRNS", bytes({1, 2})), {bytes({1, 2, 255, 4})})},
        {"ga8", png(ihdr(2, 1, 8, 4), {bytes({1, 2, 3, 4})})},
        {"ga16", png(ihdr(1, 1, 16, 4), {bytes({1, 2, 3, 4})})},
        {"rgb8", png(ihdr(2, 2, 8, 2), {rgb3, rgb3})},
        {"rgb8_trns",
         png(ihdr(2, 1, 8, 2) + chunk("tRNS", bytes({0, 10, 0, 20, 0, 30})), {rgb3})},
        {"rgb16_trns", png(ihdr(1, 1, 16, 2) + chunk("tRNS", bytes({0, 1, 0, 2, 0, 3})),
                           {bytes({0, 1, 0, 2, 0, 3})})},
        {"rgba8", png(ihdr(1, 2, 8, 6), {bytes({1, 2, 3, 4}), bytes({5, 6, 7, 8})})},
        {"palette8_trns", png(ihdr(2, 1, 8, 3) + chunk("PLTE", bytes({1, 2, 3, 4, 5, 6})) +
                                  chunk("tRNS", bytes({100})),
                              {bytes({0, 1})})},
        {"palette4", png(ihdr(3, 1, 4, 3) + chunk("PLTE", bytes({1, 2, 3, 4, 5, 6})),
                         {bytes({0x01, 0x10})})},
        {"gamma22", png(ihdr(2, 2, 8, 2) + chunk("gAMA", be32(45455)), {rgb3, rgb3})},
        {"gamma1", png(ihdr(2, 2, 8, 2) + chunk("gAMA", be32(100000)), {rgb3, rgb3})},
        {"srgb_and_gamma",
         png(ihdr(2, 2, 8, 2) + chunk("gAMA", be32(45455)) + chunk("sRGB", bytes({0})),
             {rgb3, rgb3})},
        {"text_time_phys",
         png(ihdr(2, 2, 8, 2) + chunk("tIME", bytes({7, 228, 1, 2, 3, 4, 5})) +
                 chunk("tEXt", std::string("Description\0hello", 17)) +
                 chunk("tEXt", std::string("Author\0me", 9)) +
                 chunk("tEXt", std::string("Title\0tt", 8)) +
                 chunk("tEXt", std::string("oiio:ColorSpace\0Linear", 22)) +
                 chunk("pHYs", be32(2835) + be32(2835) + bytes({1})),
             {rgb3, rgb3})},
        {"phys_none", png(ihdr(2, 2, 8, 2) + chunk("pHYs", be32(2) + be32(3) + bytes({0})),
                          {rgb3, rgb3})},
        {"iccp_chrm_bkgd_sbit",
         png(ihdr(2, 2, 8, 2) + chunk("cHRM", std::string(32, '\0')) +
                 chunk("sBIT", bytes({5, 6, 5})) + chunk("bKGD", bytes({0, 1, 0, 2, 0, 3})),
             {rgb3, rgb3})},
    };
    for (const auto& c : cases) {
        const std::string p = d.file(std::string(c.name) + ".png");
        write_file(p, c.data);
        expect_native_matches_oiio(p, "png");
    }
}

TEST(NativePng, FilesItDoesNotDescribeAreLeftToOpenImageIO) {
    TempDir d;
    const std::string rgb3 = bytes({10, 20, 30, 200, 100, 0});
    const std::pair<const char*, std::string> cases[] = {
        {"ztxt", png(ihdr(2, 1, 8, 2) + chunk("zTXt", std::string("k\0\0x", 4)), {rgb3})},
        {"exif", png(ihdr(2, 1, 8, 2) + chunk("eXIf", "MM"), {rgb3})},
        {"gamma_odd", png(ihdr(2, 1, 8, 2) + chunk("gAMA", be32(41000)), {rgb3})},
    };
    for (const auto& [name, data] : cases) {
        const std::string p = d.file(std::string(name) + ".png");
        write_file(p, data);
        auto native = detail::open_native_reader(p, "png", {});
        ASSERT_TRUE(native) << native.error().message;
        EXPECT_FALSE(native.value()) << name;
        // and ImageReader::open still reads it (through OIIO)
        EXPECT_TRUE(texkit::ImageReader::open(p)) << name;
    }
}

TEST(NativePng, TruncatedPixelsAreAnErrorNamingTheRows) {
    TempDir d;
    std::ifstream f(kCorpus + "rgba16.png", std::ios::binary);
    std::string b((std::istreambuf_iterator<char>(f)), {});
    const size_t idat = b.find("IDAT");
    ASSERT_NE(idat, std::string::npos);
    const std::string p = d.file("cut.png");
    write_file(p, b.substr(0, idat + 12));
    auto r = texkit::ImageReader::open(p);
    ASSERT_TRUE(r) << r.error().message;
    const auto& info = r.value()->info();
    auto img = texkit::Image::create(info.width, info.height, info.channels);
    const texkit::Status s = r.value()->read_rows(0, info.height, img->view());
    EXPECT_EQ(s.code(), texkit::ErrorCode::InputUnreadable);
    EXPECT_NE(s.error().message.find("truncated or corrupt"), std::string::npos);
}

// JPEGs OIIO writes, with the Exif and IPTC markers removed (a plain JFIF file, as
// most encoders other than cameras write): 4:2:0, 4:4:4, grey, progressive.
TEST(NativeJpeg, PlainJfifFilesMatchOpenImageIO) {
    TempDir d;
    const struct {
        const char* name;
        int channels;
        const char* subsampling;
        bool progressive;
    } cases[] = {{"s420", 3, "4:2:0", false},
                 {"s444", 3, "4:4:4", false},
                 {"s422", 3, "4:2:2", false},
                 {"grey", 1, "", false},
                 {"prog", 3, "4:2:0", true}};
    for (const auto& c : cases) {
        const std::string full = d.file(std::string(c.name) + "_full.jpg");
        {
            auto img = random_image(67, 41, c.channels, 5);
            OIIO::ImageSpec spec(67, 41, c.channels, OIIO::TypeDesc::UINT8);
            if (*c.subsampling) spec.attribute("jpeg:subsampling", c.subsampling);
            if (c.progressive) spec.attribute("jpeg:progressive", 1);
            auto out = OIIO::ImageOutput::create(full);
            ASSERT_TRUE(out && out->open(full, spec));
            ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, img.data()));
            ASSERT_TRUE(out->close());
        }
        std::ifstream f(full, std::ios::binary);
        const std::string p = d.file(std::string(c.name) + ".jpg");
        write_file(p, strip_jpeg_app_markers(
                          std::string((std::istreambuf_iterator<char>(f)), {})));
        expect_native_matches_oiio(p, "jpeg");
    }
}

TEST(NativeJpeg, ExifJpegIsLeftToOpenImageIOAndReadsTheSame) {
    const std::string p = kCorpus + "rgb.jpg";  // Exif + IPTC from oiiotool
    auto native = detail::open_native_reader(p, "jpeg", {});
    ASSERT_TRUE(native);
    EXPECT_FALSE(native.value());
    auto r = texkit::read_image(p);
    ASSERT_TRUE(r);
    EXPECT_EQ(std::vector<float>(r->data(), r->data() + r->size()), oiio_pixels(p));
}

// Every entry of the table answers as OIIO's own writer does; every extension OIIO
// writes is in the table.
TEST(OutputFormatTable, MatchesOpenImageIO) {
    for (const auto& f : detail::output_formats()) {
        std::string_view list(f.extensions);
        std::vector<std::string> names{f.name};
        while (!list.empty()) {
            const size_t sp = list.find(' ');
            names.emplace_back(list.substr(0, sp));
            list = sp == std::string_view::npos ? std::string_view() : list.substr(sp + 1);
        }
        for (const auto& ext : names) {
            SCOPED_TRACE(ext);
            auto out = OIIO::ImageOutput::create("x." + ext);
            ASSERT_TRUE(out) << "OIIO writes no ." << ext;
            EXPECT_EQ(std::string(out->format_name()), f.name);
            EXPECT_EQ(bool(out->supports("tiles")), f.tiles);
            EXPECT_EQ(bool(out->supports("mipmap")), f.mipmap);
            EXPECT_EQ(bool(out->supports("multiimage")), f.multiimage);
            EXPECT_TRUE(detail::output_format_of("dir/x." + ext));
            EXPECT_TRUE(detail::output_format_of("X." + texkit::detail::lower(ext)));
        }
    }
    // OIIO's extension list, format:ext,ext;...: each extension with a writer is known.
    const std::string all = OIIO::get_string_attribute("extension_list");
    size_t at = 0;
    while (at < all.size()) {
        size_t end = all.find(';', at);
        if (end == std::string::npos) end = all.size();
        const std::string entry = all.substr(at, end - at);
        const size_t colon = entry.find(':');
        size_t e = colon + 1;
        while (colon != std::string::npos && e < entry.size()) {
            size_t comma = entry.find(',', e);
            if (comma == std::string::npos) comma = entry.size();
            const std::string ext = entry.substr(e, comma - e);
            const bool writes = bool(OIIO::ImageOutput::create("x." + ext));
            EXPECT_EQ(detail::output_format_of("x." + ext) != nullptr, writes) << ext;
            e = comma + 1;
        }
        at = end + 1;
    }
    EXPECT_FALSE(detail::output_format_of("x.unknownext"));
    EXPECT_TRUE(texkit::format_supports_mipmaps("a.exr"));
    EXPECT_TRUE(texkit::format_supports_mipmaps("a.TIF"));
    EXPECT_FALSE(texkit::format_supports_mipmaps("a.png"));
}

// ---- OpenEXR through the Core C API (io/exr_reader.h) against OIIO's plugin

namespace {

// `spec`'s image of random values (in [0, 1); uint channels get the full 32-bit range)
// written by OIIO, level by level when `levels` > 1 (a mip-mapped tiled file).
void write_exr(const std::string& path, OIIO::ImageSpec spec, int levels = 1,
               unsigned seed = 7) {
    auto out = OIIO::ImageOutput::create(path);
    ASSERT_TRUE(out);
    if (levels > 1) spec.attribute("textureformat", "Plain Texture");  // MIPMAP_LEVELS
    std::mt19937 rng(seed);
    for (int l = 0; l < levels; ++l) {
        const auto mode =
            l == 0 ? OIIO::ImageOutput::Create : OIIO::ImageOutput::AppendMIPLevel;
        ASSERT_TRUE(out->open(path, spec, mode)) << out->geterror();
        const size_t n = size_t(spec.width) * size_t(spec.height);
        std::vector<char> px(n * spec.pixel_bytes(true));
        size_t at = 0;
        for (size_t i = 0; i < n; ++i)
            for (int c = 0; c < spec.nchannels; ++c) {
                const OIIO::TypeDesc t = spec.channelformat(c);
                if (t == OIIO::TypeDesc::UINT) {
                    const uint32_t v = c == 0 && i < 4 ? uint32_t(0) - uint32_t(i) : rng();
                    std::memcpy(px.data() + at, &v, 4);
                } else if (t == OIIO::TypeDesc::HALF) {
                    const Imath::half v(float(rng() % 100000) / 50000.0f - 0.5f);
                    std::memcpy(px.data() + at, &v, 2);
                } else {
                    const float v = float(rng()) / 4294967296.0f * 3.0f - 1.0f;
                    std::memcpy(px.data() + at, &v, 4);
                }
                at += t.size();
            }
        ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UNKNOWN, px.data()))
            << out->geterror();
        spec.width = std::max(1, spec.width / 2);
        spec.height = std::max(1, spec.height / 2);
    }
    ASSERT_TRUE(out->close());
}

OIIO::ImageSpec exr_spec(int w, int h, std::vector<std::string> names, OIIO::TypeDesc t,
                         const char* compression, int tile = 0) {
    OIIO::ImageSpec s(w, h, int(names.size()), t);
    s.channelnames = std::move(names);
    s.alpha_channel = -1;
    s.attribute("compression", compression);
    s.tile_width = s.tile_height = tile;
    return s;
}

// Whole-image rows of `path` read natively in strips of `strip` rows with `exec`.
std::vector<float> native_strips(const std::string& path, int strip,
                                 const texkit::Executor* exec) {
    auto r = detail::open_native_reader(path, "openexr", {}, exec);
    EXPECT_TRUE(r && r.value());
    if (!r || !r.value()) return {};
    const auto& i = r.value()->info();
    std::vector<float> v(size_t(i.width) * size_t(i.height) * size_t(i.channels));
    for (int y = 0; y < i.height; y += strip) {
        const int y1 = std::min(i.height, y + strip);
        texkit::ImageView view{v.data() + size_t(y) * size_t(i.width) * size_t(i.channels),
                               i.width, y1 - y, i.channels,
                               size_t(i.width) * size_t(i.channels)};
        EXPECT_TRUE(r.value()->read_rows(y, y1, view).ok()) << y;
    }
    return v;
}

}  // namespace

TEST(NativeExr, CorpusFilesMatchOpenImageIO) {
    for (const char* f : {"rgb_half.exr", "tiled.exr"})
        expect_native_matches_oiio(kCorpus + f, "openexr");
}

TEST(NativeExr, EveryCompressionTypeAndLayoutMatchesOpenImageIO) {
    TempDir d;
    const auto H = OIIO::TypeDesc::HALF, F = OIIO::TypeDesc::FLOAT;
    const std::vector<std::string> rgba{"R", "G", "B", "A"};
    int k = 0;
    for (const char* comp : {"none", "rle", "zips", "zip", "piz", "pxr24"})
        for (int tile : {0, 16})
            for (auto type : {H, F}) {
                // Built with append (GCC 12 warns falsely, -Wstringop-overflow, on
                // "c" + std::string).
                const std::string p =
                    d.file(std::string("c").append(std::to_string(k++)).append(".exr"));
                write_exr(p, exr_spec(37, 45, rgba, type, comp, tile));
                SCOPED_TRACE(std::string(comp) + " tile " + std::to_string(tile));
                expect_native_matches_oiio(p, "openexr");
            }
}

TEST(NativeExr, ChannelSetsTypesAndWindowsMatchOpenImageIO) {
    TempDir d;
    const auto H = OIIO::TypeDesc::HALF, F = OIIO::TypeDesc::FLOAT,
               U = OIIO::TypeDesc::UINT;
    std::vector<std::pair<std::string, OIIO::ImageSpec>> cases = {
        {"y", exr_spec(9, 7, {"Y"}, H, "zip")},
        {"ya", exr_spec(9, 7, {"Y", "A"}, F, "zip")},
        {"rgb", exr_spec(9, 7, {"R", "G", "B"}, H, "piz", 4)},
        {"uint_id", exr_spec(9, 7, {"id"}, U, "zip")},
        {"odd", exr_spec(5, 3, {"Z", "diffuse.R", "diffuse.G", "a", "N.x", "zz", "Alpha"},
                         H, "zip")},
        {"layers",
         exr_spec(5, 3, {"B", "G", "R", "A", "spec.B", "spec.R", "spec.A"}, H, "rle")},
        {"sixteen", exr_spec(4, 4, std::vector<std::string>(16, ""), H, "zip")},
    };
    for (int c = 0; c < 16; ++c)
        cases.back().second.channelnames[size_t(c)] =
            std::string("c").append(std::to_string(c));
    {
        OIIO::ImageSpec mixed = exr_spec(11, 6, {"R", "G", "B", "A"}, H, "zip");
        mixed.channelformats = {H, H, H, F};
        cases.emplace_back("mixed", mixed);
        OIIO::ImageSpec mixed_uint = exr_spec(11, 6, {"R", "G", "id"}, H, "zips");
        mixed_uint.channelformats = {H, H, U};
        cases.emplace_back("mixed_uint", mixed_uint);
    }
    for (int tile : {0, 8}) {
        OIIO::ImageSpec win = exr_spec(13, 10, {"R", "G", "B", "A"}, H, "zip", tile);
        win.x = 5;
        win.y = -3;
        win.full_x = 0;
        win.full_y = 0;
        win.full_width = 40;
        win.full_height = 30;
        cases.emplace_back("window" + std::to_string(tile), win);
    }
    for (const auto& [name, spec] : cases) {
        const std::string p = d.file(name + ".exr");
        write_exr(p, spec);
        expect_native_matches_oiio(p, "openexr");
    }
}

TEST(NativeExr, MetadataMatchesOpenImageIO) {
    TempDir d;
    const auto H = OIIO::TypeDesc::HALF;
    auto tagged = exr_spec(8, 8, {"R", "G", "B", "A"}, H, "zip");
    tagged.attribute("ImageDescription", "a description");
    tagged.attribute("Copyright", "me");
    tagged.attribute("DateTime", "2024:01:02 03:04:05");
    tagged.attribute("Artist", "someone");
    tagged.attribute("texkit:hash", "0123abcd");
    tagged.attribute("wrapmodes", "periodic,clamp");
    tagged.attribute("oiio:ColorSpace", "sRGB");
    tagged.attribute("XResolution", 72.0f);
    tagged.attribute("PixelAspectRatio", 2.0f);
    tagged.attribute("oiio:AverageColor", "0.5,0.5,0.5,1");  // dropped: no texture
    tagged.attribute("someInt", 7);
    auto texture = exr_spec(32, 16, {"R", "G", "B"}, H, "zip", 8);
    texture.attribute("textureformat", "Plain Texture");
    texture.attribute("oiio:AverageColor", "0.5,0.5,0.5");  // kept: OIIO wrote it
    texture.attribute("openexr:roundingmode", 1);           // ceil
    auto foreign = texture;
    foreign.attribute("Software", "Another Tool 1.0");
    auto latlong = exr_spec(16, 8, {"R", "G", "B"}, H, "zip", 8);
    latlong.attribute("textureformat", "LatLong Environment");
    const std::pair<const char*, OIIO::ImageSpec> cases[] = {{"tagged", tagged},
                                                             {"texture", texture},
                                                             {"foreign", foreign},
                                                             {"latlong", latlong}};
    for (const auto& [name, spec] : cases) {
        const std::string p = d.file(std::string(name) + ".exr");
        write_exr(p, spec, spec.tile_width > 0 && std::string(name) != "latlong" ? 6 : 1);
        expect_native_matches_oiio(p, "openexr");
    }
}

TEST(NativeExr, MipLevelsMatchOpenImageIO) {
    TempDir d;
    const std::string p = d.file("mip.exr");
    write_exr(p, exr_spec(37, 20, {"R", "G", "B", "A"}, OIIO::TypeDesc::HALF, "zip", 8), 6);
    auto native = detail::open_native_reader(p, "openexr", {});
    ASSERT_TRUE(native && native.value());
    auto oiio = detail::open_oiio_reader(p);
    ASSERT_TRUE(oiio);
    auto& n = *native.value();
    auto& o = *oiio.value();
    ASSERT_EQ(n.info().miplevels, o.info().miplevels);
    for (int l = 0; l < n.info().miplevels; ++l) {
        SCOPED_TRACE(l);
        ASSERT_TRUE(n.seek(0, l).ok());
        ASSERT_TRUE(o.seek(0, l).ok());
        ASSERT_EQ(n.info().width, o.info().width);
        ASSERT_EQ(n.info().height, o.info().height);
        auto a = texkit::Image::create(n.info().width, n.info().height, 4);
        auto b = texkit::Image::create(n.info().width, n.info().height, 4);
        ASSERT_TRUE(n.read_rows(0, n.info().height, a->view()).ok());
        ASSERT_TRUE(o.read_rows(0, n.info().height, b->view()).ok());
        EXPECT_EQ(std::memcmp(a->data(), b->data(), a->size() * sizeof(float)), 0);
    }
    EXPECT_EQ(n.seek(0, n.info().miplevels).code(), texkit::ErrorCode::InvalidArgument);
    EXPECT_EQ(n.seek(1, 0).code(), texkit::ErrorCode::InvalidArgument);
}

// Strips of any height, in order, with or without an Executor (one chunk per task):
// the same rows as one whole read, bit for bit.
TEST(NativeExr, StripsAndThreadCountsGiveTheSameRows) {
    TempDir d;
    const auto H = OIIO::TypeDesc::HALF;
    const std::pair<const char*, OIIO::ImageSpec> cases[] = {
        {"zip", exr_spec(70, 93, {"R", "G", "B", "A"}, H, "zip")},
        {"piz", exr_spec(70, 93, {"R", "G", "B"}, H, "piz")},
        {"zips", exr_spec(70, 93, {"Y"}, OIIO::TypeDesc::FLOAT, "zips")},
        {"tiled", exr_spec(70, 93, {"R", "G", "B", "A"}, H, "zip", 16)},
    };
    const texkit::Executor two(2), four(4);
    for (const auto& [name, spec] : cases) {
        SCOPED_TRACE(name);
        const std::string p = d.file(std::string(name) + ".exr");
        write_exr(p, spec);
        const auto whole = native_strips(p, 93, nullptr);
        EXPECT_EQ(whole, oiio_pixels(p));
        for (int strip : {1, 5, 16, 17, 64})
            for (const texkit::Executor* e :
                 {(const texkit::Executor*)nullptr, &two, &four})
                EXPECT_EQ(native_strips(p, strip, e), whole) << strip;
    }
}

TEST(NativeExr, TruncatedOrCorruptChunksAreAnErrorNamingTheRows) {
    TempDir d;
    const std::string p = d.file("full.exr");
    write_exr(p, exr_spec(64, 64, {"R", "G", "B", "A"}, OIIO::TypeDesc::HALF, "zip"));
    std::ifstream f(p, std::ios::binary);
    const std::string b((std::istreambuf_iterator<char>(f)), {});
    std::string corrupt = b;
    for (size_t i = b.size() / 2; i < b.size() / 2 + 64; ++i) corrupt[i] = char(i * 37);
    const std::pair<const char*, std::string> cases[] = {
        {"cut", b.substr(0, b.size() * 7 / 10)},
        {"cut_table", b.substr(0, b.size() * 3 / 10)},
        {"cut_end", b.substr(0, b.size() - 3)},
        {"corrupt", corrupt}};
    const texkit::Executor two(2);
    for (const auto& [name, data] : cases) {
        SCOPED_TRACE(name);
        const std::string q = d.file(std::string(name) + ".exr");
        write_file(q, data);
        auto r = detail::open_image_reader(q, {}, &two);
        ASSERT_TRUE(r) << r.error().message;
        ASSERT_EQ(r.value()->info().format, "openexr");
        auto img = texkit::Image::create(64, 64, 4);
        const texkit::Status s = r.value()->read_rows(0, 64, img->view());
        EXPECT_EQ(s.code(), texkit::ErrorCode::InputUnreadable);
        EXPECT_NE(s.error().message.find("truncated or corrupt"), std::string::npos)
            << s.error().message;
        EXPECT_EQ(s.error().message.find('\n'), std::string::npos) << s.error().message;
        if (std::string(name) != "corrupt") {
            EXPECT_NE(s.error().message.find("end of file"), std::string::npos)
                << s.error().message;
        }
    }
}

TEST(NativeExr, FilesItDoesNotCoverAreLeftToOpenImageIO) {
    TempDir d;
    // Two parts.
    const std::string multi = d.file("multi.exr");
    {
        OIIO::ImageSpec specs[2] = {
            exr_spec(4, 4, {"R", "G", "B"}, OIIO::TypeDesc::HALF, "zip"),
            exr_spec(4, 4, {"Y"}, OIIO::TypeDesc::HALF, "zip")};
        auto out = OIIO::ImageOutput::create(multi);
        ASSERT_TRUE(out && out->open(multi, 2, specs));
        std::vector<float> px(4 * 4 * 3, 0.5f);
        ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
        ASSERT_TRUE(out->open(multi, specs[1], OIIO::ImageOutput::AppendSubimage));
        ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
        ASSERT_TRUE(out->close());
    }
    // Ripmap levels.
    const std::string rip = d.file("rip.exr");
    {
        auto spec = exr_spec(8, 8, {"Y"}, OIIO::TypeDesc::HALF, "zip", 4);
        spec.attribute("textureformat", "Plain Texture");
        spec.attribute("openexr:levelmode", 2);  // RIPMAP_LEVELS
        auto out = OIIO::ImageOutput::create(rip);
        ASSERT_TRUE(out && out->open(rip, spec));
        std::vector<float> px(64, 0.5f);
        ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
        out->close();
    }
    // The lossy codecs whose Core API decoding differs from OpenEXR's C++ library.
    std::vector<std::string> others = {multi, rip};
    for (const char* comp : {"b44", "b44a", "dwaa", "dwab"}) {
        others.push_back(d.file(std::string(comp) + ".exr"));
        write_exr(others.back(),
                  exr_spec(40, 40, {"R", "G", "B"}, OIIO::TypeDesc::HALF, comp));
    }
    for (const std::string& p : others) {
        SCOPED_TRACE(p);
        if (!fs::exists(p)) continue;
        auto native = detail::open_native_reader(p, "openexr", {});
        ASSERT_TRUE(native) << native.error().message;
        EXPECT_FALSE(native.value());
        EXPECT_TRUE(texkit::ImageReader::open(p));
    }
    // Not an OpenEXR file at all, named .exr: OIIO's message.
    const std::string text = d.file("text.exr");
    write_file(text, "hello, not an image\n");
    auto native = detail::open_native_reader(text, "openexr", {});
    ASSERT_TRUE(native);
    EXPECT_FALSE(native.value());
}
