// texgen mipmap end to end: outputs read back through OIIO (ImageInput and
// TextureSystem), compared with maketx where the two should agree, and the bad-input
// suite (exit codes, one-line messages, no clobbered or half-written outputs).
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/texture.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "support/test_util.h"
#include "texkit/io/io.h"

namespace fs = std::filesystem;
using namespace texkit_test;
namespace OIIO = OIIO_NAMESPACE;

namespace {
const std::string kTexgen = TEXGEN_EXE;
const std::string kSample =
    std::string(TEXKIT_SOURCE_DIR) + "/samples/checker_gradient.png";

RunResult texgen(const std::string& args) {
    return run(quote(kTexgen) + " " + args);
}
RunResult mipmap(const std::string& args) {
    return texgen("mipmap " + args);
}

// Level `level` of a texture as float, through OIIO directly.
std::vector<float> read_level(const std::string& path, int level, int* w = nullptr,
                              int* h = nullptr, int* c = nullptr) {
    auto in = OIIO::ImageInput::open(path);
    EXPECT_TRUE(in) << path;
    if (!in) return {};
    EXPECT_TRUE(in->seek_subimage(0, level)) << path << " level " << level;
    const OIIO::ImageSpec& s = in->spec();
    std::vector<float> px(size_t(s.width) * s.height * s.nchannels);
    EXPECT_TRUE(in->read_image(0, level, 0, s.nchannels, OIIO::TypeDesc::FLOAT, px.data()));
    if (w) *w = s.width;
    if (h) *h = s.height;
    if (c) *c = s.nchannels;
    return px;
}

int mip_levels(const std::string& path) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) return 0;
    int n = 0;
    while (in->seek_subimage(0, n)) ++n;
    return n;
}

void write_float_exr(const std::string& path, const texkit::Image& img) {
    texkit::WriteOptions o;
    o.type = texkit::PixelType::Float;
    ASSERT_TRUE(texkit::write_image(path, img.cview(), o).ok()) << path;
}

// Bad input must fail with `code`, print exactly one line naming `name`, and leave
// no output and no temporary file behind.
void expect_clean_failure(const RunResult& r, int code, const std::string& name,
                          const TempDir& d, const std::string& out) {
    EXPECT_EQ(r.exit_code, code) << r.err;
    EXPECT_EQ(count_lines(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find(name), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("error:"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << out;
    EXPECT_FALSE(has_temp_files(d.path()));
}
}  // namespace

TEST(TexgenMipmap, HelpDocumentsEveryOption) {
    auto r = texgen("mipmap --help");
    EXPECT_EQ(r.exit_code, 0);
    for (const char* opt :
         {"--filter", "--wrap", "--swrap", "--twrap", "--colorspace", "--alpha-coverage",
          "--normal-map", "--nan", "--type", "--compression", "--tile", "--levels-as-files",
          "--update", "--json", "--threads", "lanczos3", "kaiser", "Default box"})
        EXPECT_NE(r.out.find(opt), std::string::npos) << opt;
    auto top = texgen("--help");
    EXPECT_EQ(top.exit_code, 0);
    EXPECT_NE(top.out.find("mipmap"), std::string::npos);
}

TEST(TexgenMipmap, SampleBecomesATiledMipmappedTextureOiioReads) {
    TempDir d;
    const std::string out = d.file("s.exr");
    auto r = mipmap(quote(kSample) + " -o " + out + " --wrap repeat --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("\"status\": \"ok\""), std::string::npos) << r.out;
    auto in = OIIO::ImageInput::open(out);
    ASSERT_TRUE(in);
    const OIIO::ImageSpec spec = in->spec();
    EXPECT_EQ(spec.width, 1000);
    EXPECT_EQ(spec.height, 750);
    EXPECT_EQ(spec.tile_width, 64);
    EXPECT_EQ(spec.get_string_attribute("textureformat"), "Plain Texture");
    EXPECT_EQ(spec.get_string_attribute("wrapmodes"), "periodic,periodic");
    EXPECT_EQ(spec.get_string_attribute("texkit:filter"), "box");
    EXPECT_FALSE(spec.get_string_attribute("texkit:hash").empty());
    in.reset();
    // Floor rule down to 1x1: 1000x750 ... 3x2, 1x1.
    EXPECT_EQ(mip_levels(out), 10);
    int w, h;
    read_level(out, 2, &w, &h);
    EXPECT_EQ(w, 250);
    EXPECT_EQ(h, 187);
    read_level(out, 9, &w, &h);
    EXPECT_EQ(w, 1);
    EXPECT_EQ(h, 1);

    // OIIO's TextureSystem sees one mip-mapped texture and reads level 0 texel centres.
    auto* ts = OIIO::TextureSystem::create(false);
    int nlevels = 0;
    EXPECT_TRUE(ts->get_texture_info(OIIO::ustring(out), 0, OIIO::ustring("miplevels"),
                                     OIIO::TypeDesc::INT, &nlevels));
    EXPECT_EQ(nlevels, 10);
    auto level0 = read_level(out, 0, &w, &h);
    OIIO::TextureOpt opt;
    opt.interpmode = OIIO::TextureOpt::InterpBilinear;
    for (auto [x, y] : {std::pair{10, 20}, {500, 375}, {999, 749}}) {
        float px[3];
        const float s = (x + 0.5f) / 1000.f, t = (y + 0.5f) / 750.f;
        ASSERT_TRUE(ts->texture(OIIO::ustring(out), opt, s, t, 0, 0, 0, 0, 3, px));
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(px[c], level0[(size_t(y) * 1000 + x) * 3 + c], 1e-3);
    }
    OIIO::TextureSystem::destroy(ts);
}

TEST(TexgenMipmap, EightBitLevelZeroIsBitExactAndSrgbCheckerMipsTo188) {
    // A 1-pixel black/white checker in 8-bit sRGB: filtering in linear light gives
    // 0.5 linear = 188 in sRGB at level 1 (128 would mean filtering in gamma space).
    TempDir d;
    texkit::Image chk(16, 16, 3);
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x)
            for (int c = 0; c < 3; ++c) chk.at(x, y, c) = float((x + y) & 1);
    ASSERT_TRUE(texkit::write_image(d.file("chk.png"), chk.cview()).ok());
    auto r = mipmap(d.file("chk.png") + " -o " + d.file("chk.tif") + " -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto in = OIIO::ImageInput::open(d.file("chk.tif"));
    ASSERT_TRUE(in);
    EXPECT_EQ(in->spec().format, OIIO::TypeDesc::UINT8);
    in.reset();
    auto l0 = read_level(d.file("chk.tif"), 0);
    for (size_t i = 0; i < l0.size(); ++i) ASSERT_EQ(l0[i], chk.data()[i]);
    auto l1 = read_level(d.file("chk.tif"), 1);
    for (float v : l1) EXPECT_NEAR(v * 255.f, 188.f, 0.51f);
    // Told the data is linear, it averages to 128.
    r = mipmap(d.file("chk.png") + " -o " + d.file("lin.tif") + " -q --colorspace linear");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (float v : read_level(d.file("lin.tif"), 1)) EXPECT_NEAR(v * 255.f, 127.5f, 0.51f);
}

TEST(TexgenMipmap, AgreesWithMaketxOnEvenSizesAndKeepsTheMeanOnOddOnes) {
    if (!have_program("maketx")) GTEST_SKIP() << "maketx not installed";
    TempDir d;
    // Linear float data, even size: box 2x2 averages, the two tools must agree.
    texkit::Image img = random_image(256, 128, 3, 42);
    write_float_exr(d.file("even.exr"), img);
    ASSERT_EQ(mipmap(d.file("even.exr") + " -o " + d.file("ours.exr") + " -q --type float")
                  .exit_code,
              0);
    auto m = run("maketx --filter box --wrap clamp -d float " + d.file("even.exr") +
                 " -o " + d.file("theirs.exr"));
    ASSERT_EQ(m.exit_code, 0) << m.err;
    ASSERT_EQ(mip_levels(d.file("ours.exr")), mip_levels(d.file("theirs.exr")));
    for (int l = 0; l < mip_levels(d.file("ours.exr")); ++l) {
        auto a = read_level(d.file("ours.exr"), l), b = read_level(d.file("theirs.exr"), l);
        ASSERT_EQ(a.size(), b.size());
        double max_err = 0;
        for (size_t i = 0; i < a.size(); ++i)
            max_err = std::max(max_err, double(std::fabs(a[i] - b[i])));
        EXPECT_LT(max_err, 1e-5) << "level " << l;
    }
    // Odd size (57x43): every level keeps the image mean exactly (box area weights).
    texkit::Image odd = random_image(57, 43, 1, 7);
    write_float_exr(d.file("odd.exr"), odd);
    ASSERT_EQ(
        mipmap(d.file("odd.exr") + " -o " + d.file("odd_tex.exr") + " -q --type float")
            .exit_code,
        0);
    const double mean = image_mean(odd.cview(), 0);
    for (int l = 1; l < mip_levels(d.file("odd_tex.exr")); ++l) {
        auto px = read_level(d.file("odd_tex.exr"), l);
        double s = 0;
        for (float v : px) s += v;
        EXPECT_NEAR(s / double(px.size()), mean, 1e-6) << "level " << l;
    }
}

TEST(TexgenMipmap, StraightAlphaPngKeepsHiddenColourOutOfTheMips) {
    TempDir d;
    texkit::Image img(8, 8, 4);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) {
            const bool opaque = x % 2 == 0;
            img.at(x, y, 0) = opaque ? 1.f : 0.f;
            img.at(x, y, 1) = opaque ? 0.f : 1.f;  // green hidden under alpha 0
            img.at(x, y, 3) = opaque ? 1.f : 0.f;
        }
    texkit::WriteOptions wo;
    wo.alpha_channel = 3;
    ASSERT_TRUE(texkit::write_image(d.file("a.png"), img.cview(), wo).ok());
    ASSERT_EQ(mipmap(d.file("a.png") + " -o " + d.file("a.tif") + " -q").exit_code, 0);
    // Read as stored (texkit asks OIIO not to premultiply on read).
    texkit::ImageInfo info;
    auto lvl = texkit::read_image(d.file("a.tif"), &info, {}, 0, 1);
    ASSERT_TRUE(lvl);
    EXPECT_FALSE(info.alpha_premultiplied);
    std::vector<float> l1(lvl->data(), lvl->data() + lvl->size());
    for (size_t i = 0; i < l1.size(); i += 4) {
        EXPECT_NEAR(l1[i + 0], 1.f, 1.f / 255);  // straight colour stays pure red
        EXPECT_NEAR(l1[i + 1], 0.f, 1.f / 255);
        EXPECT_NEAR(l1[i + 3], 0.5f, 1.f / 255);
    }
}

TEST(TexgenMipmap, ResultsAreIdenticalForAnyThreadCount) {
    TempDir d;
    texkit::Image img = random_image(301, 177, 4, 3);
    write_float_exr(d.file("in.exr"), img);
    for (const char* t : {"1", "2", "7"})
        ASSERT_EQ(mipmap(d.file("in.exr") + " -o " + d.file(std::string("t") + t + ".exr") +
                         " -q --filter lanczos3 --wrap mirror --type float --threads " + t)
                      .exit_code,
                  0);
    const int n = mip_levels(d.file("t1.exr"));
    for (int l = 0; l < n; ++l) {
        auto a = read_level(d.file("t1.exr"), l);
        EXPECT_EQ(a, read_level(d.file("t2.exr"), l)) << "level " << l;
        EXPECT_EQ(a, read_level(d.file("t7.exr"), l)) << "level " << l;
    }
}

TEST(TexgenMipmap, UpdateSkipsUpToDateOutputsAndRebuildsChangedOnes) {
    TempDir d;
    const std::string out = d.file("u.exr");
    ASSERT_EQ(mipmap(quote(kSample) + " -o " + out + " -q").exit_code, 0);
    const auto t0 = fs::last_write_time(out);
    auto r = mipmap(quote(kSample) + " -o " + out + " --update --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("up-to-date"), std::string::npos) << r.out;
    EXPECT_EQ(fs::last_write_time(out), t0);
    r = mipmap(quote(kSample) + " -o " + out + " --update --json --filter kaiser");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("\"status\": \"ok\""), std::string::npos) << r.out;
}

TEST(TexgenMipmap, LevelsAsFilesForPng) {
    TempDir d;
    auto r = mipmap(quote(kSample) + " -o " + d.file("lv.png") +
                    " --levels-as-files -q --max-levels 4");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const int sizes[4][2] = {{1000, 750}, {500, 375}, {250, 187}, {125, 93}};
    for (int l = 0; l < 4; ++l) {
        int w, h;
        read_level(d.file("lv.mip" + std::to_string(l) + ".png"), 0, &w, &h);
        EXPECT_EQ(w, sizes[l][0]);
        EXPECT_EQ(h, sizes[l][1]);
    }
    EXPECT_FALSE(fs::exists(d.file("lv.mip4.png")));
    // Without --levels-as-files a PNG cannot hold mips: usage error, nothing written.
    r = mipmap(quote(kSample) + " -o " + d.file("x.png"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_FALSE(fs::exists(d.file("x.png")));
}

TEST(TexgenMipmap, NormalMapLevelsStayUnitLength) {
    TempDir d;
    texkit::Image n(32, 32, 3);
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            float v[3] = {std::sin(x * 0.8f) * 0.6f, std::cos(y * 0.9f) * 0.6f, 1.f};
            const float len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
            for (int c = 0; c < 3; ++c) n.at(x, y, c) = 0.5f * v[c] / len + 0.5f;
        }
    write_float_exr(d.file("n.exr"), n);
    ASSERT_EQ(mipmap(d.file("n.exr") + " -o " + d.file("nt.exr") +
                     " -q --normal-map --type float")
                  .exit_code,
              0);
    for (int l = 1; l < 6; ++l) {
        auto px = read_level(d.file("nt.exr"), l);
        for (size_t i = 0; i < px.size(); i += 3) {
            const float x = 2 * px[i] - 1, y = 2 * px[i + 1] - 1, z = 2 * px[i + 2] - 1;
            EXPECT_NEAR(x * x + y * y + z * z, 1.f, 1e-5);
        }
    }
}

// --- bad input -------------------------------------------------------------------

TEST(TexgenMipmapBadInput, MissingEmptyCorruptTruncatedAndDirectoryInputs) {
    TempDir d;
    const std::string out = d.file("o.exr");
    expect_clean_failure(mipmap(d.file("nope.png") + " -o " + out), 3, "nope.png", d, out);
    { std::ofstream(d.file("empty.png")); }
    expect_clean_failure(mipmap(d.file("empty.png") + " -o " + out), 3, "empty.png", d,
                         out);
    { std::ofstream(d.file("junk.exr")) << "definitely not an exr file"; }
    expect_clean_failure(mipmap(d.file("junk.exr") + " -o " + out), 3, "junk.exr", d, out);
    fs::create_directory(d.file("adir"));
    expect_clean_failure(mipmap(d.file("adir") + " -o " + out), 3, "adir", d, out);
    const std::string full = slurp(kSample);
    {
        std::ofstream(d.file("cut.png"), std::ios::binary)
            << full.substr(0, full.size() / 3);
    }
    expect_clean_failure(mipmap(d.file("cut.png") + " -o " + out), 3, "cut.png", d, out);
}

TEST(TexgenMipmapBadInput, HugeDeclaredSizeIsRefusedBeforeAllocating) {
    TempDir d;
    {
        std::ofstream(d.file("bomb.ppm")) << "P6\n1000000 1000000\n255\n"
                                          << std::string(99, 'x');
    }
    const std::string out = d.file("o.exr");
    expect_clean_failure(mipmap(d.file("bomb.ppm") + " -o " + out), 6, "bomb.ppm", d, out);
    expect_clean_failure(mipmap(quote(kSample) + " -o " + out + " --max-pixels 1000"), 6,
                         "checker_gradient.png", d, out);
}

TEST(TexgenMipmapBadInput, NonFiniteTexelsAreRefusedWithCountAndPosition) {
    TempDir d;
    texkit::Image img(20, 10, 3);
    img.at(7, 4, 1) = std::numeric_limits<float>::quiet_NaN();
    img.at(9, 8, 0) = std::numeric_limits<float>::infinity();
    write_float_exr(d.file("nan.exr"), img);
    const std::string out = d.file("o.exr");
    auto r = mipmap(d.file("nan.exr") + " -o " + out);
    expect_clean_failure(r, 4, "nan.exr", d, out);
    EXPECT_NE(r.err.find("2 non-finite"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("x=7 y=4"), std::string::npos) << r.err;
    for (const char* policy : {"black", "neighbors"}) {
        r = mipmap(d.file("nan.exr") + " -o " + out + " --nan " + policy +
                   " -q --type float");
        ASSERT_EQ(r.exit_code, 0) << r.err;
        for (int l = 0; l < mip_levels(out); ++l)
            for (float v : read_level(out, l)) ASSERT_TRUE(std::isfinite(v)) << policy;
    }
}

TEST(TexgenMipmapBadInput, BadOutputsAndOptions) {
    TempDir d;
    // Output directory missing; output is a directory; output is the input; a place
    // not even root can create files in.
    auto r = mipmap(quote(kSample) + " -o " + d.file("no/such/dir/o.exr"));
    EXPECT_EQ(r.exit_code, 5);
    EXPECT_EQ(count_lines(r.err), 1u);
    fs::create_directory(d.file("outdir"));
    EXPECT_EQ(mipmap(quote(kSample) + " -o " + d.file("outdir")).exit_code, 5);
    fs::copy_file(kSample, d.file("same.tif"));
    // (same.tif holds PNG bytes; OIIO sniffs the content.)
    r = mipmap(d.file("same.tif") + " -o " + d.file("same.tif"));
    EXPECT_EQ(r.exit_code, 5);
    EXPECT_NE(r.err.find("same file"), std::string::npos) << r.err;
    EXPECT_EQ(slurp(d.file("same.tif")), slurp(kSample));
    r = mipmap(quote(kSample) + " -o /proc/texkit-test.exr");
    EXPECT_EQ(r.exit_code, 5) << r.err;
    // Unknown option values are usage errors (exit 2), one line.
    for (const char* bad : {"--filter sinc9", "--wrap tile", "--type int7", "--nan ignore",
                            "--tile 0", "--alpha-coverage 1.5", "--no-such-flag"}) {
        r = mipmap(quote(kSample) + " -o " + d.file("o.exr") + " " + bad);
        EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
        EXPECT_EQ(count_lines(r.err), 1u) << bad << ": " << r.err;
    }
    EXPECT_FALSE(fs::exists(d.file("o.exr")));
    // --normal-map on a one-channel image: unsupported input.
    texkit::Image grey(4, 4, 1);
    write_float_exr(d.file("grey.exr"), grey);
    EXPECT_EQ(
        mipmap(d.file("grey.exr") + " -o " + d.file("g.exr") + " --normal-map").exit_code,
        3);
}

TEST(TexgenMipmapBadInput, FailureNeverClobbersThePreviousOutput) {
    TempDir d;
    const std::string out = d.file("keep.exr");
    ASSERT_EQ(mipmap(quote(kSample) + " -o " + out + " -q").exit_code, 0);
    const std::string before = slurp(out);
    texkit::Image img(8, 8, 3);
    img.at(1, 1, 1) = std::numeric_limits<float>::quiet_NaN();
    write_float_exr(d.file("nan.exr"), img);
    auto r = mipmap(d.file("nan.exr") + " -o " + out);
    EXPECT_EQ(r.exit_code, 4);
    EXPECT_EQ(slurp(out), before);
    EXPECT_FALSE(has_temp_files(d.path()));
}

TEST(TexgenMipmap, StreamedExrChainEqualsTheInMemoryChain) {
    // OpenEXR output streams every level (no level held whole); TIFF output builds
    // levels 1.. in memory. Both must give the same values for every filter and wrap.
    TempDir d;
    texkit::Image img = random_image(203, 97, 4, 17);
    for (size_t i = 3; i < img.size(); i += 4) img.data()[i] = 1.f;  // opaque alpha
    write_float_exr(d.file("in.exr"), img);
    for (const char* opts :
         {"--filter lanczos3 --wrap repeat", "--filter box --swrap mirror",
          "--filter mitchell --wrap black"}) {
        ASSERT_EQ(
            mipmap(d.file("in.exr") + " -o " + d.file("a.exr") + " -q --type float " + opts)
                .exit_code,
            0);
        ASSERT_EQ(
            mipmap(d.file("in.exr") + " -o " + d.file("b.tif") + " -q --type float " + opts)
                .exit_code,
            0);
        ASSERT_EQ(mip_levels(d.file("a.exr")), mip_levels(d.file("b.tif")));
        for (int l = 0; l < mip_levels(d.file("a.exr")); ++l) {
            auto a = read_level(d.file("a.exr"), l), b = read_level(d.file("b.tif"), l);
            ASSERT_EQ(a.size(), b.size());
            for (size_t i = 0; i < a.size(); ++i)
                ASSERT_NEAR(a[i], b[i], 1e-6) << opts << " level " << l << " at " << i;
        }
    }
}
