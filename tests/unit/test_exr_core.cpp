// io/exr_core.h: the OpenEXR files texkit writes through the Core C API. A chain
// written with each Core codec reads back (OpenImageIO, i.e. OpenEXR's C++ library)
// as exactly the half-rounded input at every level, edge tiles included, and the
// file's bytes do not depend on the thread count.
#include <Imath/half.h>
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <fstream>

#include "io/streaming_writer.h"
#include "support/test_util.h"
#include "texkit/io/io.h"

using namespace texkit;
using namespace texkit_test;

namespace {

// A 37x23 (edge tiles of 5 and 7 at tile 16) three-level chain, each level its own
// random image (the writer does not filter), written with `comp` on `threads`.
std::vector<Image> write_chain(const std::string& path, const char* comp, PixelType type,
                               int threads) {
    TextureWriteOptions opt;
    opt.compression = comp;
    opt.type = type;
    opt.tile_width = opt.tile_height = 16;
    const Executor exec(threads);
    auto w = detail::create_streaming_mip_writer(path, 37, 23, 3, opt, exec);
    EXPECT_TRUE(w.ok()) << w.error().message;
    std::vector<Image> levels;
    if (!w.ok()) return levels;
    for (int l = 0; l < w.value()->levels(); ++l) {
        levels.push_back(random_image(std::max(1, 37 >> l), std::max(1, 23 >> l), 3,
                                      unsigned(10 + l), -2.f, 3.f));
        const Image& img = levels.back();
        for (int y0 = 0; y0 < img.height(); y0 += 16) {
            const int rows = std::min(16, img.height() - y0);
            const ConstImageView band(img.data() + size_t(y0) * size_t(img.width()) * 3,
                                      img.width(), rows, 3);
            EXPECT_TRUE(w.value()->write_rows(l, y0, band).ok());
        }
    }
    EXPECT_TRUE(w.value()->commit().ok());
    return levels;
}

std::string bytes_of(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), {}};
}

}  // namespace

TEST(ExrCore, EveryCoreCodecReadsBackExactlyAtEveryLevel) {
    TempDir d;
    for (const char* comp : {"none", "rle", "zips", "zip", "piz", "pxr24"})
        for (PixelType type : {PixelType::Half, PixelType::Float}) {
            const std::string f = d.file(std::string(comp) + ".exr");
            const std::vector<Image> levels = write_chain(f, comp, type, 1);
            ASSERT_EQ(levels.size(), 6u) << comp;  // 37x23 down to 1x1
            auto in = OIIO::ImageInput::open(f);
            ASSERT_TRUE(in) << comp;
            EXPECT_EQ(in->spec().get_string_attribute("compression"), comp);
            for (size_t l = 0; l < levels.size(); ++l) {
                ASSERT_TRUE(in->seek_subimage(0, int(l))) << comp << " level " << l;
                const Image& want = levels[l];
                ASSERT_EQ(in->spec().width, want.width());
                ASSERT_EQ(in->spec().height, want.height());
                std::vector<float> px(want.size());
                ASSERT_TRUE(
                    in->read_image(0, int(l), 0, 3, OIIO::TypeDesc::FLOAT, px.data()));
                for (size_t i = 0; i < px.size(); ++i) {
                    const float v = want.data()[i];
                    if (type == PixelType::Half)
                        ASSERT_EQ(px[i], float(Imath::half(v)))
                            << comp << " " << l << " " << i;
                    else if (std::string(comp) == "pxr24")  // 24-bit float: lossy
                        ASSERT_NEAR(px[i], v, 2e-5f * (1.f + std::fabs(v)))
                            << l << " " << i;
                    else
                        ASSERT_EQ(px[i], v) << comp << " " << l << " " << i;
                }
            }
        }
}

TEST(ExrCore, FilesAreTheSameBytesForAnyThreadCount) {
    TempDir d;
    for (const char* comp : {"rle", "piz", "pxr24"}) {
        write_chain(d.file("one.exr"), comp, PixelType::Half, 1);
        write_chain(d.file("three.exr"), comp, PixelType::Half, 3);
        const std::string a = bytes_of(d.file("one.exr")),
                          b = bytes_of(d.file("three.exr"));
        EXPECT_GT(a.size(), 37u * 23u) << comp;
        EXPECT_TRUE(a == b) << comp;
    }
}
