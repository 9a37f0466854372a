// File I/O: round trips, atomic writes, tiled mip writer, error classification.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "support/test_util.h"
#include "texkit/io/io.h"
#include "texkit/jobs/texture.h"

using namespace texkit;
using texkit_test::TempDir;

TEST(IO, FloatExrRoundTripsExactly) {
    TempDir d;
    Image img = texkit_test::random_image(13, 7, 3, 9, -2.f, 5.f);
    WriteOptions o;
    o.type = PixelType::Float;
    ASSERT_TRUE(write_image(d.file("a.exr"), img.cview(), o).ok());
    ImageInfo info;
    auto back = read_image(d.file("a.exr"), &info);
    ASSERT_TRUE(back);
    EXPECT_EQ(info.width, 13);
    EXPECT_EQ(info.channels, 3);
    EXPECT_TRUE(info.is_float);
    EXPECT_EQ(default_colorspace(info), "linear");
    for (size_t i = 0; i < img.size(); ++i) ASSERT_EQ(back->data()[i], img.data()[i]);
}

TEST(IO, EightBitPngIsSrgbAndStraightAlpha) {
    TempDir d;
    Image img(4, 4, 4);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) {
            img.at(x, y, 0) = 1.f;  // colour under alpha 0 must survive (straight)
            img.at(x, y, 3) = x == 0 ? 0.f : 1.f;
        }
    WriteOptions o;
    o.alpha_channel = 3;
    ASSERT_TRUE(write_image(d.file("a.png"), img.cview(), o).ok());
    ImageInfo info;
    auto back = read_image(d.file("a.png"), &info);
    ASSERT_TRUE(back);
    EXPECT_EQ(info.type, PixelType::UInt8);
    EXPECT_EQ(info.alpha_channel, 3);
    EXPECT_FALSE(info.alpha_premultiplied);
    EXPECT_EQ(default_colorspace(info), "srgb");
    EXPECT_EQ(back->at(0, 0, 0), 1.f);
    EXPECT_EQ(back->at(0, 0, 3), 0.f);
}

TEST(IO, ErrorsAreClassified) {
    TempDir d;
    EXPECT_EQ(ImageReader::open(d.file("missing.png")).error().code,
              ErrorCode::InputNotFound);
    EXPECT_EQ(ImageReader::open(d.path().string()).error().code, ErrorCode::InputNotFound);
    { std::ofstream(d.file("empty.png")); }
    auto e = ImageReader::open(d.file("empty.png"));
    EXPECT_EQ(e.error().code, ErrorCode::InputUnreadable);
    EXPECT_NE(e.error().message.find("empty.png"), std::string::npos);
    { std::ofstream(d.file("text.png")) << "this is not a png\n"; }
    EXPECT_EQ(ImageReader::open(d.file("text.png")).error().code,
              ErrorCode::InputUnreadable);
    // A header declaring 10^6 x 10^6 pixels is refused before any allocation.
    {
        std::ofstream(d.file("bomb.ppm")) << "P6\n1000000 1000000\n255\n"
                                          << std::string(64, 'x');
    }
    auto bomb = ImageReader::open(d.file("bomb.ppm"));
    ASSERT_FALSE(bomb);
    EXPECT_EQ(bomb.error().code, ErrorCode::ResourceLimit);
}

// The format comes from the magic number, else the extension, and only that plugin
// opens the file: a misnamed file is read by the right plugin, and a file no readable
// format claims never reaches OIIO's other plugins (FFmpeg, LibRaw, DICOM, "null", ...).
TEST(IO, FormatFromMagicNumberThenExtensionOnly) {
    TempDir d;
    Image img(3, 2, 3);
    for (size_t i = 0; i < img.size(); ++i) img.data()[i] = float(i) / 17.f;
    ASSERT_TRUE(write_image(d.file("a.png"), img.cview()).ok());
    std::filesystem::copy_file(d.file("a.png"), d.file("misnamed.tga"));
    auto r = ImageReader::open(d.file("misnamed.tga"));
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r.value()->info().format, "png");
    ASSERT_TRUE(write_image(d.file("b.tga"), img.cview()).ok());  // TGA: no magic number
    auto t = ImageReader::open(d.file("b.tga"));
    ASSERT_TRUE(t.ok()) << t.error().message;
    EXPECT_EQ(t.value()->info().format, "targa");
    for (const char* name : {"clip.mp4", "shot.cr2", "scan.dcm", "x.null", "y.xyz"}) {
        { std::ofstream(d.file(name)) << "RES=100000x100000 not an image in any format\n"; }
        auto e = ImageReader::open(d.file(name));
        ASSERT_FALSE(e.ok()) << name;
        EXPECT_EQ(e.error().code, ErrorCode::UnsupportedInput) << name;
        EXPECT_NE(
            e.error().message.find("not an image in a format texkit reads (png, jpeg"),
            std::string::npos)
            << e.error().message;
    }
    const auto& formats = readable_image_formats();
    for (const char* never : {"ffmpeg", "raw", "dicom", "null", "openvdb", "heif"})
        EXPECT_EQ(std::count(formats.begin(), formats.end(), never), 0) << never;
}

TEST(IO, TruncatedFileFailsOnRead) {
    TempDir d;
    Image img = texkit_test::random_image(64, 64, 3, 1);
    ASSERT_TRUE(write_image(d.file("full.png"), img.cview()).ok());
    const auto size = std::filesystem::file_size(d.file("full.png"));
    std::filesystem::copy_file(d.file("full.png"), d.file("cut.png"));
    std::filesystem::resize_file(d.file("cut.png"), size / 2);
    auto r = read_image(d.file("cut.png"));
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, ErrorCode::InputUnreadable);
}

TEST(IO, FailedWriteLeavesNoFileAndDoesNotClobber) {
    TempDir d;
    Image img(2, 2, 1);
    EXPECT_EQ(write_image(d.file("nodir/a.exr"), img.cview()).code(),
              ErrorCode::OutputError);
    EXPECT_EQ(write_image(d.path().string(), img.cview()).code(), ErrorCode::OutputError);
    // An extension no writer knows is a usage error (exit 2), not an output failure.
    EXPECT_EQ(write_image(d.file("a.unknownext"), img.cview()).code(),
              ErrorCode::InvalidArgument);
    // Existing file kept when the write fails part-way (16 channels into PNG).
    { std::ofstream(d.file("keep.png")) << "old"; }
    Image wide(2, 2, 16);
    EXPECT_FALSE(write_image(d.file("keep.png"), wide.cview()).ok());
    EXPECT_EQ(texkit_test::slurp(d.file("keep.png")), "old");
    EXPECT_FALSE(texkit_test::has_temp_files(d.path()));  // no temporaries left behind
}

TEST(IO, OutputSameAsInputIsRefused) {
    TempDir d;
    Image img(2, 2, 1);
    ASSERT_TRUE(write_image(d.file("a.exr"), img.cview()).ok());
    const Status s = check_output_path(d.file("./a.exr"), d.file("a.exr"));
    EXPECT_EQ(s.code(), ErrorCode::OutputError);
    EXPECT_NE(s.message().find("same file"), std::string::npos);
}

TEST(IO, TiledWriterWritesAMipChainOiioReads) {
    TempDir d;
    TextureWriteOptions o;
    o.type = PixelType::Float;
    o.tile_width = o.tile_height = 4;
    auto w = TiledTextureWriter::create(d.file("t.exr"), 8, 6, 1, o);
    ASSERT_TRUE(w);
    Image l0(8, 6, 1);
    for (size_t i = 0; i < l0.size(); ++i) l0.data()[i] = float(i);
    ASSERT_TRUE(w.value()->write_level0_rows(0, l0.cview().rows(0, 4)).ok());
    ASSERT_TRUE(w.value()->write_level0_rows(4, l0.cview().rows(4, 6)).ok());
    for (auto [lw, lh] : {std::pair{4, 3}, {2, 1}, {1, 1}}) {
        Image l(lw, lh, 1);
        ASSERT_TRUE(w.value()->append_level(l.cview()).ok());
    }
    ASSERT_FALSE(std::filesystem::exists(d.file("t.exr")));  // not until commit
    ASSERT_TRUE(w.value()->commit().ok());
    auto r = ImageReader::open(d.file("t.exr"));
    ASSERT_TRUE(r);
    EXPECT_EQ(r.value()->info().miplevels, 4);
    EXPECT_TRUE(r.value()->info().tiled);
    auto back = read_image(d.file("t.exr"));
    ASSERT_TRUE(back);
    EXPECT_EQ(back->at(7, 5, 0), 47.f);
    auto lvl = read_image(d.file("t.exr"), nullptr, {}, 0, 2);
    ASSERT_TRUE(lvl);
    EXPECT_EQ(lvl->width(), 2);
    EXPECT_EQ(lvl->height(), 1);
}

TEST(TextureJob, TextureHashIsTheHashTheJobRecords) {
    // texture_hash answers "would make_mipmap_file redo this?" without the work: it is
    // the job's texkit:hash, in the report and in the file, and it follows the options.
    TempDir d;
    const std::string in = d.file("in.png"), out = d.file("out.exr");
    ASSERT_TRUE(write_image(in, texkit_test::random_image(12, 8, 3, 4).cview()).ok());
    MakeTextureOptions o;
    Executor exec(1);
    auto made = make_mipmap_file(in, out, o, exec);
    ASSERT_TRUE(made.ok()) << made.error().message;
    auto h = texture_hash(in, out, o);
    ASSERT_TRUE(h.ok()) << h.error().message;
    EXPECT_EQ(h.value(), made->hash);
    ImageInfo info;
    ASSERT_TRUE(read_image(out, &info).ok());
    EXPECT_EQ(info.attribute("texkit:hash"), h.value());
    // With update, the same hash means nothing to do.
    o.update = true;
    auto again = make_mipmap_file(in, out, o, exec);
    ASSERT_TRUE(again.ok());
    EXPECT_TRUE(again->skipped);
    // Another filter, another hash; a missing input is an error, not a hash.
    o.mip.filter = FilterKind::Lanczos3;
    auto other = texture_hash(in, out, o);
    ASSERT_TRUE(other.ok());
    EXPECT_NE(other.value(), h.value());
    EXPECT_FALSE(texture_hash(d.file("missing.png"), out, o).ok());
}
