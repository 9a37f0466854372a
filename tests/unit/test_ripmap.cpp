// Rip-maps: floor-rule level sizes, box levels equal SAT boxes for aligned power-of-two
// rectangles, the --max-aniso band, and the OpenEXR files (texkit and OIIO read them).
#include <OpenEXR/ImfThreading.h>
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "support/test_util.h"
#include "texkit/io/io.h"
#include "texkit/jobs/texture_files.h"
#include "texkit/mip/mipmap.h"
#include "texkit/mip/ripmap.h"
#include "texkit/mip/sat.h"

using namespace texkit;
using namespace texkit_test;
namespace OIIO = OIIO_NAMESPACE;

TEST(Ripmap, LevelSizesFollowTheFloorRule) {
    const Image img = random_image(57, 43, 2, 1);
    auto r = Ripmap::build(img.cview(), {}, Executor(1));
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->levels_x(), 6);  // 57 28 14 7 3 1
    EXPECT_EQ(r->levels_y(), 6);  // 43 21 10 5 2 1
    for (int j = 0; j < 6; ++j)
        for (int i = 0; i < 6; ++i) {
            ASSERT_TRUE(r->has_level(i, j));
            EXPECT_EQ(r->level(i, j).width, std::max(1, 57 >> i));
            EXPECT_EQ(r->level(i, j).height, std::max(1, 43 >> j));
        }
    // Odd sizes keep every texel's weight: a box rip-map keeps the mean in every level.
    const double m = image_mean(img.cview(), 1);
    for (int j = 0; j < 6; ++j)
        for (int i = 0; i < 6; ++i)
            EXPECT_NEAR(image_mean(r->level(i, j), 1), m, 1e-5) << i << "," << j;
}

TEST(Ripmap, ConstantStaysConstantUnderEveryFilterAndWrap) {
    Image img(20, 9, 3);
    for (size_t i = 0; i < img.size(); ++i) img.data()[i] = 0.625f;
    for (FilterKind f : all_filters())
        for (WrapMode w : {WrapMode::Clamp, WrapMode::Repeat, WrapMode::Mirror}) {
            RipmapOptions o;
            o.mip.filter = f;
            o.mip.wrap_s = o.mip.wrap_t = w;
            auto r = Ripmap::build(img.cview(), o, Executor(1));
            ASSERT_TRUE(r.ok());
            for (int j = 0; j < r->levels_y(); ++j)
                for (int i = 0; i < r->levels_x(); ++i) {
                    const ConstImageView l = r->level(i, j);
                    for (int y = 0; y < l.height; ++y)
                        for (int x = 0; x < l.width; ++x)
                            ASSERT_NEAR(l.at(x, y, 2), 0.625f, 1e-5)
                                << to_string(f) << " " << i << "," << j;
                }
        }
}

TEST(Ripmap, AlignedPowerOfTwoBoxesEqualSatBoxes) {
    const Image img = random_image(64, 32, 1, 9);
    auto r = Ripmap::build(img.cview(), {}, Executor(1));
    auto s = SummedAreaTable::build(img.cview(), Executor(1));
    ASSERT_TRUE(r.ok() && s.ok());
    for (int i = 0; i < r->levels_x(); ++i)
        for (int j = 0; j < r->levels_y(); ++j) {
            const int bw = 1 << i, bh = 1 << j;
            for (int y0 = 0; y0 + bh <= 32; y0 += bh * 3)
                for (int x0 = 0; x0 + bw <= 64; x0 += bw * 5) {
                    double a, b;
                    int li, lj;
                    ASSERT_TRUE(
                        r->box_average(x0, y0, x0 + bw, y0 + bh, &a, &li, &lj).ok());
                    ASSERT_TRUE(s->box_average(x0, y0, x0 + bw, y0 + bh, &b).ok());
                    EXPECT_EQ(li, i);
                    EXPECT_EQ(lj, j);
                    EXPECT_NEAR(a, b, 2e-6) << x0 << "," << y0 << " " << bw << "x" << bh;
                }
        }
    // A non-aligned box is still a good estimate (within a level texel's blur).
    double a, b;
    ASSERT_TRUE(r->box_average(3, 5, 40, 29, &a).ok());
    ASSERT_TRUE(s->box_average(3, 5, 40, 29, &b).ok());
    EXPECT_NEAR(a, b, 0.03);
}

TEST(Ripmap, DiagonalIsTheMipChain) {
    const Image img = random_image(32, 16, 2, 4);
    MipmapOptions mo;
    auto chain = build_mip_chain(img.cview(), mo, Executor(1));
    RipmapOptions ro;
    auto r = Ripmap::build(img.cview(), ro, Executor(1));
    ASSERT_TRUE(chain.ok() && r.ok());
    for (size_t l = 0; l < chain->size(); ++l) {
        const int i = std::min(int(l) + 1, r->levels_x() - 1);
        const int j = std::min(int(l) + 1, r->levels_y() - 1);
        const ConstImageView a = (*chain)[l].cview(), b = r->level(i, j);
        ASSERT_EQ(a.width, b.width);
        ASSERT_EQ(a.height, b.height);
        for (int y = 0; y < a.height; ++y)
            for (int x = 0; x < a.width; ++x)
                EXPECT_NEAR(a.at(x, y, 0), b.at(x, y, 0), 1e-5);
    }
}

TEST(Ripmap, MaxAnisoKeepsTheBand) {
    const Image img = random_image(64, 64, 1, 2);
    for (int n : {1, 2, 4, 8}) {
        RipmapOptions o;
        o.max_aniso = n;
        auto r = Ripmap::build(img.cview(), o, Executor(1));
        ASSERT_TRUE(r.ok());
        const int d = int(std::log2(n));
        EXPECT_EQ(r->max_delta(), d);
        for (int j = 0; j < 7; ++j)
            for (int i = 0; i < 7; ++i) EXPECT_EQ(r->has_level(i, j), std::abs(i - j) <= d);
    }
    // The full rip-map holds ~4x the texels of level 0; with max-aniso 1 a mip chain's 4/3.
    auto full = Ripmap::build(img.cview(), {}, Executor(1));
    RipmapOptions one;
    one.max_aniso = 1;
    auto diag = Ripmap::build(img.cview(), one, Executor(1));
    EXPECT_NEAR(double(full->texel_count()) / 4096, 3.94, 0.01);
    EXPECT_NEAR(double(diag->texel_count()) / 4096, 1.333, 0.001);
    // Non-square: the clamped diagonal stays available.
    const Image wide = random_image(64, 4, 1, 2);
    auto w = Ripmap::build(wide.cview(), one, Executor(1));
    ASSERT_TRUE(w.ok());
    for (int l = 0; l < 7; ++l) EXPECT_TRUE(w->has_level(l, std::min(l, 2))) << l;
}

TEST(Ripmap, ExrRoundTripReadableByTexkitAndOiio) {
    TempDir tmp;
    const Image img = random_image(40, 24, 3, 6);
    RipmapOptions ro;
    ro.max_aniso = 2;
    auto r = Ripmap::build(img.cview(), ro, Executor(1));
    ASSERT_TRUE(r.ok());
    const std::string path = tmp.file("rip.exr");
    RipmapWriteOptions wo;
    wo.type = PixelType::Float;
    wo.tile = 16;
    ASSERT_TRUE(write_ripmap_exr(path, r.value(), wo).ok());
    auto back = read_ripmap_exr(path);
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_EQ(back->max_delta(), 1);
    for (int j = 0; j < r->levels_y(); ++j)
        for (int i = 0; i < r->levels_x(); ++i) {
            ASSERT_EQ(back->has_level(i, j), r->has_level(i, j));
            if (!r->has_level(i, j)) continue;
            const ConstImageView a = r->level(i, j), b = back->level(i, j);
            for (int y = 0; y < a.height; ++y)
                for (int x = 0; x < a.width; ++x)
                    for (int c = 0; c < 3; ++c) ASSERT_EQ(a.at(x, y, c), b.at(x, y, c));
        }
    auto kind = probe_texture_file(path);
    ASSERT_TRUE(kind.ok());
    EXPECT_EQ(*kind, TextureFileKind::Ripmap);
    // OIIO opens the file and reads level 0 as written.
    auto in = OIIO::ImageInput::open(path);
    ASSERT_TRUE(in);
    EXPECT_EQ(in->spec().width, 40);
    EXPECT_EQ(in->spec().nchannels, 3);
    std::vector<float> px(40 * 24 * 3);
    ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, px.data()));
    for (size_t k = 0; k < px.size(); ++k) ASSERT_EQ(px[k], img.data()[k]);
    // Half files round within half precision.
    wo.type = PixelType::Half;
    ASSERT_TRUE(write_ripmap_exr(tmp.file("h.exr"), r.value(), wo).ok());
    auto h = read_ripmap_exr(tmp.file("h.exr"));
    ASSERT_TRUE(h.ok());
    EXPECT_NEAR(h->level(2, 1).at(3, 2, 1), r->level(2, 1).at(3, 2, 1), 1e-3);
}

// Issue 15, defect 11: OpenEXR's process-wide compression pool follows the job's thread
// count by the Executor's rule (1 = inline, no pool), where it used to be sized from
// hardware_concurrency() on the first write whatever --threads said. (Each test runs in
// its own process, so the pool starts empty.)
TEST(Ripmap, OpenExrThreadPoolFollowsTheJobsThreadCount) {
    ASSERT_EQ(Imf::globalThreadCount(), 0);
    TempDir tmp;
    const Image img = random_image(40, 24, 3, 7);
    auto r = Ripmap::build(img.cview(), RipmapOptions{}, Executor(1));
    ASSERT_TRUE(r.ok());
    RipmapWriteOptions wo;
    wo.threads = 1;
    ASSERT_TRUE(write_ripmap_exr(tmp.file("one.exr"), r.value(), wo).ok());
    EXPECT_EQ(Imf::globalThreadCount(), 0);
    wo.threads = 3;
    ASSERT_TRUE(write_ripmap_exr(tmp.file("three.exr"), r.value(), wo).ok());
    EXPECT_EQ(Imf::globalThreadCount(), 3);
    wo.threads = 1;  // never shrunk: another writer may still use the pool
    ASSERT_TRUE(write_ripmap_exr(tmp.file("again.exr"), r.value(), wo).ok());
    EXPECT_EQ(Imf::globalThreadCount(), 3);
}

TEST(Ripmap, ReadersRefuseOtherFiles) {
    TempDir tmp;
    const Image img = random_image(8, 8, 1, 1);
    WriteOptions o;
    o.type = PixelType::Float;
    ASSERT_TRUE(write_image(tmp.file("plain.exr"), img.cview(), o).ok());
    auto r = read_ripmap_exr(tmp.file("plain.exr"));
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::UnsupportedInput);
    auto s = read_sat_exr(tmp.file("plain.exr"));
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().code, ErrorCode::UnsupportedInput);
    EXPECT_EQ(read_sat_exr(tmp.file("missing.exr")).error().code, ErrorCode::InputNotFound);
    {
        std::ofstream f(tmp.file("trunc.exr"), std::ios::binary);
        f << "v/1\x01garbage";
    }
    EXPECT_FALSE(read_ripmap_exr(tmp.file("trunc.exr")).ok());
}

// Found by fuzz_texture_files: a 784-byte OpenEXR whose "textureformat" string declares
// 1694498829 bytes. OpenEXR's C++ reader allocated and cleared that much (13 s under
// ASan); the header pre-check refuses it before any reader runs, naming the attribute.
TEST(Ripmap, AnAttributeLargerThanTheFileIsACorruptHeader) {
    const std::string path = std::string(TEXKIT_SOURCE_DIR) +
                             "/tests/corpus/texture_files/huge_string_attribute.exr";
    for (const texkit::Status& s :
         {read_ripmap_exr(path).status(), read_sat_exr(path).status(),
          texkit::read_image(path).status()}) {
        ASSERT_FALSE(s.ok());
        EXPECT_EQ(s.code(), ErrorCode::InputUnreadable) << s.message();
        EXPECT_NE(
            s.message().find("truncated or corrupt OpenEXR header: attribute "
                             "'textureformat' declares 1694498829 bytes, past the end "
                             "of file (784 bytes)"),
            std::string::npos)
            << s.message();
    }
}

// Found by fuzz_texture_files: an 8 x 6 rip-map declaring 64 x 2097216 tiles made
// OpenEXR's C++ reader allocate and clear 0.8 GB per tile buffer (seconds under ASan).
TEST(Ripmap, TilesFarLargerThanTheImageAreACorruptHeader) {
    const std::string path =
        std::string(TEXKIT_SOURCE_DIR) + "/tests/corpus/texture_files/huge_tiles.exr";
    for (const texkit::Status& s :
         {read_ripmap_exr(path).status(), read_sat_exr(path).status(),
          texkit::read_image(path).status(), probe_texture_file(path).status()}) {
        ASSERT_FALSE(s.ok());
        EXPECT_EQ(s.code(), ErrorCode::InputUnreadable) << s.message();
        EXPECT_NE(s.message().find("truncated or corrupt OpenEXR header: tiles of "
                                   "64x2097216 for a 8x6 image"),
                  std::string::npos)
            << s.message();
    }
    // An ordinary tiled file whose tiles are larger than the image still reads.
    TempDir tmp;
    const Image img = random_image(5, 3, 3, 4);
    auto rip = Ripmap::build(img.cview(), RipmapOptions{}, Executor(1));
    ASSERT_TRUE(rip.ok());
    RipmapWriteOptions wo;
    wo.tile = 64;  // 64 x 64 tiles on a 5 x 3 image
    ASSERT_TRUE(write_ripmap_exr(tmp.file("r.exr"), rip.value(), wo).ok());
    auto back = read_ripmap_exr(tmp.file("r.exr"));
    EXPECT_TRUE(back.ok()) << back.error().message;
}

TEST(SatFile, RoundTripIsBitExact) {
    TempDir tmp;
    const Image img = random_image(33, 19, 4, 8, -2.f, 7.f);
    auto s = SummedAreaTable::build(img.cview(), Executor(1));
    ASSERT_TRUE(s.ok());
    ASSERT_TRUE(write_sat_exr(tmp.file("s.exr"), s.value()).ok());
    auto b = read_sat_exr(tmp.file("s.exr"));
    ASSERT_TRUE(b.ok()) << b.error().message;
    EXPECT_TRUE(std::equal(b->local(), b->local() + b->local_size(), s->local()));
    EXPECT_EQ(b->offsets(), s->offsets());
    EXPECT_EQ(b->scales(), s->scales());
    EXPECT_EQ(b->prefix(33, 19, 3), s->prefix(33, 19, 3));
    EXPECT_EQ(probe_texture_file(tmp.file("s.exr")).value(), TextureFileKind::Sat);
    // Lossy compression is refused.
    SatWriteOptions wo;
    wo.compression = "dwaa";
    EXPECT_EQ(write_sat_exr(tmp.file("l.exr"), s.value(), wo).code(),
              ErrorCode::InvalidArgument);
}
