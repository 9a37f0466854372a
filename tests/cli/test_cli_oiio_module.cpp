// texkit_oiio, the runtime-loaded OpenImageIO module (lib/src/io/oiio_module.h):
// libtexkit does not link OIIO (nor cairo and the rest of OIIO's ~260 libraries), a
// format only OIIO reads still works through the module, and without the module the
// native formats still work while the others fail with one clear line. The same for
// texkit_ocio, the OpenColorIO module (lib/src/io/ocio_module.h; OcioModule.*), and
// libtiff, libturbojpeg and libastcenc, opened on first use (lib/src/io/tiff_api.h,
// jpeg_api.h, astc_api.h; DeferredLibraries.*).
#include <OpenImageIO/imageio.h>
#include <dlfcn.h>

#include <cmath>

#include "support/test_util.h"
#include "texkit/io/io.h"

namespace fs = std::filesystem;
using namespace texkit_test;

namespace {

const std::string kCorpus = std::string(TEXKIT_SOURCE_DIR) + "/tests/corpus/image_read/";

// The libtexkit.so this test runs against (it links the shared library).
std::string libtexkit_path() {
    Dl_info dl{};
    if (!dladdr(reinterpret_cast<void*>(&texkit::check_input_path), &dl) || !dl.dli_fname)
        return {};
    return dl.dli_fname;
}

// `readelf -d` of libtexkit.so (checked: it is libtexkit and its NEEDED list was
// parsed), or exit code -1 when readelf is not installed (the caller skips).
RunResult readelf_dynamic(const std::string& lib) {
    EXPECT_NE(lib.find("libtexkit.so"), std::string::npos) << lib;
    if (!have_program("readelf")) return RunResult{-1, {}, {}};
    RunResult r = run("readelf -d " + quote(lib));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("(NEEDED)"), std::string::npos) << r.out;  // parsed at all
    return r;
}

// A plain JFIF JPEG (what the native reader takes): OIIO's, Exif and IPTC removed.
void write_plain_jpeg(const std::string& path) {
    const std::string full = path + ".full.jpg";
    OIIO::ImageSpec spec(32, 16, 3, OIIO::TypeDesc::UINT8);
    std::vector<float> px(32 * 16 * 3, 0.25f);
    auto out = OIIO::ImageOutput::create(full);
    ASSERT_TRUE(out && out->open(full, spec));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
    ASSERT_TRUE(out->close());
    std::ifstream f(full, std::ios::binary);
    const std::string in((std::istreambuf_iterator<char>(f)), {});
    std::ofstream(path, std::ios::binary) << strip_jpeg_app_markers(in);
}

// A tiny OCIO config: "lin" (the reference, scene_linear) and "half" = lin * 0.5.
std::string write_config(const TempDir& d) {
    const std::string path = d.file("config.ocio");
    std::ofstream(path)
        << "ocio_profile_version: 2\n"
           "roles:\n  scene_linear: lin\n  default: lin\n"
           "displays:\n  sRGB:\n    - !<View> {name: Raw, colorspace: lin}\n"
           "colorspaces:\n"
           "  - !<ColorSpace>\n    name: lin\n    isdata: false\n"
           "  - !<ColorSpace>\n    name: half\n    isdata: false\n"
           "    to_scene_reference: !<MatrixTransform> {matrix: "
           "[2,0,0,0, 0,2,0,0, 0,0,2,0, 0,0,0,1]}\n";
    return path;
}

// A 4x4 RGB float EXR of one value (input in the config's "half" space).
void write_flat_exr(const std::string& path, float v) {
    OIIO::ImageSpec spec(4, 4, 3, OIIO::TypeDesc::FLOAT);
    std::vector<float> px(4 * 4 * 3, v);
    auto out = OIIO::ImageOutput::create(path);
    ASSERT_TRUE(out && out->open(path, spec));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
    ASSERT_TRUE(out->close());
}

RunResult texgen(const std::string& args, const std::string& env = {}) {
    return run(env + (env.empty() ? "" : " ") + TEXGEN_EXE + std::string(" ") + args);
}

}  // namespace

TEST(OiioModule, LibtexkitDoesNotLinkOpenImageIO) {
    const std::string lib = libtexkit_path();
    const RunResult r = readelf_dynamic(lib);
    if (r.exit_code < 0) GTEST_SKIP() << "readelf (binutils) not installed";
    EXPECT_NE(r.out.find("libOpenEXR"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("OpenImageIO"), std::string::npos) << r.out;
    // Nor anything of OIIO's dependencies, directly or not.
    const auto l = run("ldd " + quote(lib));
    ASSERT_EQ(l.exit_code, 0) << l.err;
    for (const char* dep : {"OpenImageIO", "cairo", "fontconfig", "pixman", "avcodec"})
        EXPECT_EQ(l.out.find(dep), std::string::npos) << dep << " in\n" << l.out;
}

TEST(OiioModule, ModuleSitsNextToLibtexkit) {
    const fs::path dir = fs::path(libtexkit_path()).parent_path();
    EXPECT_TRUE(fs::exists(dir / "libtexkit_oiio.so") ||
                fs::exists(dir / "texkit" / "libtexkit_oiio.so"))
        << dir;
}

TEST(OiioModule, OiioOnlyFormatReadsThroughTheModule) {
    TempDir d;
    const auto r = texgen("mipmap " + kCorpus + "rgb.tga -o " + d.file("t.exr") + " -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // The same pixels as OIIO reads from the TGA (level 0, half precision).
    auto in = OIIO::ImageInput::open(kCorpus + "rgb.tga");
    auto out = OIIO::ImageInput::open(d.file("t.exr"));
    ASSERT_TRUE(in && out);
    const auto& s = in->spec();
    std::vector<float> a(size_t(s.image_pixels()) * size_t(s.nchannels)), b(a.size());
    ASSERT_TRUE(in->read_image(0, 0, 0, s.nchannels, OIIO::TypeDesc::FLOAT, a.data()));
    ASSERT_EQ(out->spec().width, s.width);
    ASSERT_TRUE(out->read_image(0, 0, 0, s.nchannels, OIIO::TypeDesc::FLOAT, b.data()));
    // EXR output is linear light: compare after the sRGB decode of the 8-bit input.
    for (size_t i = 0; i < a.size(); ++i) {
        const float v = a[i];
        const float lin =
            v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
        EXPECT_NEAR(b[i], lin, 2e-3f) << i;
    }
}

TEST(OiioModule, WithoutTheModuleNativeFormatsWorkOthersFailInOneLine) {
    TempDir d;
    const std::string env = "TEXKIT_OIIO_MODULE=/nonexistent/libtexkit_oiio.so";
    for (const char* png : {"rgb8.png", "rgba16.png", "palette.png", "interlaced.png"}) {
        const auto r =
            texgen("mipmap " + kCorpus + png + " -o " + d.file("p.exr") + " -q", env);
        EXPECT_EQ(r.exit_code, 0) << png << ": " << r.err;
        EXPECT_TRUE(fs::exists(d.file("p.exr"))) << png;
        fs::remove(d.file("p.exr"));
    }
    write_plain_jpeg(d.file("plain.jpg"));
    const auto j =
        texgen("mipmap " + d.file("plain.jpg") + " -o " + d.file("j.exr") + " -q", env);
    EXPECT_EQ(j.exit_code, 0) << j.err;
    // A camera-style JPEG (Exif) is described by OIIO: it needs the module.
    const auto e = texgen("mipmap " + kCorpus + "rgb.jpg -o " + d.file("e.exr"), env);
    EXPECT_EQ(e.exit_code, 3) << e.err;
    EXPECT_EQ(count_lines(e.err), 1u) << e.err;

    const auto r = texgen("mipmap " + kCorpus + "rgb.tga -o " + d.file("t.exr"), env);
    EXPECT_EQ(r.exit_code, 3) << r.err;
    EXPECT_EQ(count_lines(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find("rgb.tga"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("/nonexistent/libtexkit_oiio.so"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("PNG"), std::string::npos) << r.err;  // what still works
    EXPECT_FALSE(fs::exists(d.file("t.exr")));
    for (const auto& e : fs::directory_iterator(d.path()))
        EXPECT_EQ(e.path().filename().string().find(".texkit-tmp"), std::string::npos)
            << e.path();
}

TEST(OiioModule, WithoutTheModuleAnOiioOutputFailsInOneLine) {
    TempDir d;
    const std::string env = "TEXKIT_OIIO_MODULE=/nonexistent/libtexkit_oiio.so";
    // One file per level as TGA: written by OIIO only.
    const auto r = texgen(
        "mipmap " + kCorpus + "rgb8.png -o " + d.file("l.tga") + " --levels-as-files", env);
    EXPECT_NE(r.exit_code, 0) << r.err;
    EXPECT_EQ(count_lines(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find("OpenImageIO module"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(d.file("l.tga")));
}

// OpenEXR in and out never needs OIIO (io/exr_reader.h reads, the Core API writes):
// texgen mipmap and texconv work without the module, on the same pixels as with it,
// and a truncated EXR still fails in one line (exit 3) with no output left behind.
TEST(OiioModule, WithoutTheModuleExrToExrWorks) {
    TempDir d;
    const std::string env = "TEXKIT_OIIO_MODULE=/nonexistent/libtexkit_oiio.so";
    const std::string in = d.file("in.exr");
    {
        OIIO::ImageSpec spec(64, 32, 4, OIIO::TypeDesc::HALF);
        spec.attribute("compression", "zip");
        std::vector<float> px(64 * 32 * 4);
        for (size_t i = 0; i < px.size(); ++i) px[i] = float(i % 97) / 96.0f;
        auto out = OIIO::ImageOutput::create(in);
        ASSERT_TRUE(out && out->open(in, spec));
        ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
        ASSERT_TRUE(out->close());
    }
    const auto without = texgen("mipmap " + in + " -o " + d.file("a.exr") + " -q", env);
    ASSERT_EQ(without.exit_code, 0) << without.err;
    const auto with = texgen("mipmap " + in + " -o " + d.file("b.exr") + " -q");
    ASSERT_EQ(with.exit_code, 0) << with.err;
    if (have_program("idiff")) {
        const auto r =
            run("idiff -a " + quote(d.file("a.exr")) + " " + quote(d.file("b.exr")));
        EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
    }
    // --update reads texkit:hash back from the output natively too.
    const auto update =
        texgen("mipmap " + in + " -o " + d.file("a.exr") + " --update -q", env);
    EXPECT_EQ(update.exit_code, 0) << update.err;
    // A lat-long EXR through texconv.
    const auto tc = run(env + " " + TEXCONV_EXE + std::string(" ") + in +
                        " --to latlong --width 32 -o " + d.file("ll.exr") + " -q");
    EXPECT_EQ(tc.exit_code, 0) << tc.err;

    std::ifstream f(in, std::ios::binary);
    const std::string b((std::istreambuf_iterator<char>(f)), {});
    std::ofstream(d.file("cut.exr"), std::ios::binary) << b.substr(0, b.size() * 7 / 10);
    const auto cut = texgen("mipmap " + d.file("cut.exr") + " -o " + d.file("c.exr"), env);
    EXPECT_EQ(cut.exit_code, 3) << cut.err;
    EXPECT_EQ(count_lines(cut.err), 1u) << cut.err;
    EXPECT_NE(cut.err.find("end of file"), std::string::npos) << cut.err;
    EXPECT_FALSE(fs::exists(d.file("c.exr")));
    for (const auto& e : fs::directory_iterator(d.path()))
        EXPECT_EQ(e.path().filename().string().find(".texkit-tmp"), std::string::npos)
            << e.path();
}

TEST(OcioModule, LibtexkitDoesNotLinkOpenColorIO) {
    const std::string lib = libtexkit_path();
    const RunResult r = readelf_dynamic(lib);
    if (r.exit_code < 0) GTEST_SKIP() << "readelf (binutils) not installed";
    EXPECT_EQ(r.out.find("OpenColorIO"), std::string::npos) << r.out;
    const auto l = run("ldd " + quote(lib));
    ASSERT_EQ(l.exit_code, 0) << l.err;
    for (const char* dep : {"OpenColorIO", "yaml-cpp", "pystring"})
        EXPECT_EQ(l.out.find(dep), std::string::npos) << dep << " in\n" << l.out;
    const fs::path dir = fs::path(lib).parent_path();
    EXPECT_TRUE(fs::exists(dir / "libtexkit_ocio.so") ||
                fs::exists(dir / "texkit" / "libtexkit_ocio.so"))
        << dir;
}

TEST(OcioModule, ConfigColourSpaceConvertsThroughTheModule) {
    TempDir d;
    const std::string env = "OCIO=" + quote(write_config(d));
    write_flat_exr(d.file("in.exr"), 0.25f);
    const auto r = texgen(
        "mipmap " + d.file("in.exr") + " -o " + d.file("out.exr") + " --colorspace half -q",
        env);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto in = OIIO::ImageInput::open(d.file("out.exr"));
    ASSERT_TRUE(in);
    std::vector<float> px(4 * 4 * 3);
    ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, px.data()));
    for (float v : px) EXPECT_NEAR(v, 0.5f, 1e-3f);  // half 0.25 -> linear 0.5
}

TEST(OcioModule, WithoutTheModuleAConfigSpaceFailsInOneLine) {
    TempDir d;
    const std::string env = "OCIO=" + quote(write_config(d)) +
                            " TEXKIT_OCIO_MODULE=/nonexistent/libtexkit_ocio.so";
    write_flat_exr(d.file("in.exr"), 0.25f);
    const auto r = texgen(
        "mipmap " + d.file("in.exr") + " -o " + d.file("out.exr") + " --colorspace half",
        env);
    EXPECT_EQ(r.exit_code, 2) << r.err;  // invalid argument: the space cannot be used
    EXPECT_EQ(count_lines(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find("OpenColorIO module"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("/nonexistent/libtexkit_ocio.so"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("'half'"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(d.file("out.exr")));
    // The built-in spaces need no module.
    const auto ok =
        texgen("mipmap " + kCorpus + "rgb8.png -o " + d.file("p.exr") + " -q", env);
    EXPECT_EQ(ok.exit_code, 0) << ok.err;
    EXPECT_TRUE(fs::exists(d.file("p.exr")));
}

// libtiff (and webp, lzma, Lerc, jbig, libjpeg behind it) is dlopen()ed on the first
// TIFF output (lib/src/io/tiff_api.h), not linked; a TIFF chain is still written.
TEST(DeferredLibraries, LibtexkitDoesNotLinkLibtiffAndStillWritesTiff) {
    const std::string lib = libtexkit_path();
    const RunResult r = readelf_dynamic(lib);
    if (r.exit_code < 0) GTEST_SKIP() << "readelf (binutils) not installed";
    EXPECT_EQ(r.out.find("libtiff"), std::string::npos) << r.out;
    TempDir d;
    const auto t = texgen("mipmap " + kCorpus + "rgb8.png -o " + d.file("t.tif") + " -q");
    ASSERT_EQ(t.exit_code, 0) << t.err;
    auto in = OIIO::ImageInput::open(d.file("t.tif"));
    ASSERT_TRUE(in);
    int levels = 0;
    while (in->seek_subimage(0, levels)) ++levels;
    EXPECT_GT(levels, 1);
}

namespace {

// Level 0 of an OpenEXR texgen wrote, as float RGB (OIIO reads it).
std::vector<float> read_level0(const std::string& path, int* w, int* h) {
    auto in = OIIO::ImageInput::open(path);
    EXPECT_TRUE(in) << path;
    if (!in) return {};
    const OIIO::ImageSpec& s = in->spec();
    *w = s.width;
    *h = s.height;
    std::vector<float> px(size_t(s.width) * size_t(s.height) * size_t(s.nchannels));
    EXPECT_TRUE(in->read_image(0, 0, 0, s.nchannels, OIIO::TypeDesc::FLOAT, px.data()));
    return px;
}

float srgb_to_linear(float v) {
    return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

}  // namespace

// libturbojpeg is opened on the first native JPEG read (lib/src/io/jpeg_api.h): not
// in libtexkit's NEEDED list, and a plain JFIF file is still read natively (the OIIO
// module is made unloadable, so only the native reader can read it) with OIIO's pixels.
TEST(DeferredLibraries, LibtexkitDoesNotLinkTurbojpegAndStillReadsJpeg) {
    const std::string lib = libtexkit_path();
    const RunResult r = readelf_dynamic(lib);
    if (r.exit_code < 0) GTEST_SKIP() << "readelf (binutils) not installed";
    EXPECT_EQ(r.out.find("turbojpeg"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("libjpeg"), std::string::npos) << r.out;
    TempDir d;
    write_plain_jpeg(d.file("plain.jpg"));
    const auto t =
        texgen("mipmap " + d.file("plain.jpg") + " -o " + d.file("j.exr") + " -q",
               "TEXKIT_OIIO_MODULE=/nonexistent/libtexkit_oiio.so");
    ASSERT_EQ(t.exit_code, 0) << t.err;
    int w = 0, h = 0, jw = 0, jh = 0;
    const std::vector<float> out = read_level0(d.file("j.exr"), &w, &h);
    const std::vector<float> jpg = read_level0(d.file("plain.jpg"), &jw, &jh);
    ASSERT_EQ(w, 32);
    ASSERT_EQ(h, 16);
    ASSERT_EQ(out.size(), jpg.size());
    for (size_t i = 0; i < out.size(); ++i)  // sRGB decoded to linear, stored as half
        ASSERT_NEAR(out[i], srgb_to_linear(jpg[i]), 1e-3f) << "sample " << i;
}

// libastcenc is opened on the first ASTC encode or decode (lib/src/io/astc_api.h): not
// in libtexkit's NEEDED list, and texgen still writes an ASTC KTX2 chain whose level 0
// is 5 x 3 blocks of 16 bytes (a 20 x 12 input at 4x4) after the 80-byte header.
TEST(DeferredLibraries, LibtexkitDoesNotLinkAstcencAndStillEncodesAstc) {
    const std::string lib = libtexkit_path();
    const RunResult r = readelf_dynamic(lib);
    if (r.exit_code < 0) GTEST_SKIP() << "readelf (binutils) not installed";
    EXPECT_EQ(r.out.find("astcenc"), std::string::npos) << r.out;
    TempDir d;
    texkit::WriteOptions wo;
    wo.type = texkit::PixelType::UInt8;
    texkit::Image img(20, 12, 3);
    for (int y = 0; y < 12; ++y)
        for (int x = 0; x < 20; ++x)
            for (int c = 0; c < 3; ++c)
                img.at(x, y, c) = float((x + 3 * y + c) % 17) / 16.f;
    ASSERT_TRUE(texkit::write_image(d.file("in.png"), img.cview(), wo).ok());
    const auto t = texgen("mipmap " + d.file("in.png") + " -o " + d.file("a.ktx2") +
                          " --format astc-4x4 --report");
    ASSERT_EQ(t.exit_code, 0) << t.err;
    EXPECT_NE(t.out.find("level 0: PSNR"), std::string::npos) << t.out;
    EXPECT_GT(fs::file_size(d.file("a.ktx2")), 80u + 5u * 3u * 16u);
}

// Radiance HDR in never needs OIIO either (io/hdr_reader.h): texconv's prefilters run
// without the module on the same output bytes as with it, and a truncated .hdr fails in
// one line (exit 3) with no output left behind.
TEST(OiioModule, WithoutTheModuleHdrPrefilterWorks) {
    TempDir d;
    const std::string env = "TEXKIT_OIIO_MODULE=/nonexistent/libtexkit_oiio.so";
    const std::string in = d.file("sky.hdr");
    {
        OIIO::ImageSpec spec(64, 32, 3, OIIO::TypeDesc::FLOAT);
        std::vector<float> px(64 * 32 * 3);
        for (size_t i = 0; i < px.size(); ++i) px[i] = 0.1f + float(i % 89) / 16.0f;
        auto out = OIIO::ImageOutput::create(in);
        ASSERT_TRUE(out && out->open(in, spec));
        ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
        ASSERT_TRUE(out->close());
    }
    auto texconv = [&](const std::string& args, const std::string& e) {
        return run(e + (e.empty() ? "" : " ") + TEXCONV_EXE + std::string(" ") + in + " " +
                   args + " -q");
    };
    for (const std::string job : {"--prefilter irradiance --face-size 8",
                                  "--prefilter radiance --face-size 16 --levels 3"}) {
        const auto without = texconv(job + " -o " + d.file("a.ktx2"), env);
        ASSERT_EQ(without.exit_code, 0) << job << ": " << without.err;
        const auto with = texconv(job + " -o " + d.file("b.ktx2"), "");
        ASSERT_EQ(with.exit_code, 0) << job << ": " << with.err;
        EXPECT_EQ(slurp(d.file("a.ktx2")), slurp(d.file("b.ktx2"))) << job;
    }
    const std::string b = slurp(in);
    std::ofstream(d.file("cut.hdr"), std::ios::binary) << b.substr(0, b.size() * 7 / 10);
    const auto cut = run(env + " " + TEXCONV_EXE + std::string(" ") + d.file("cut.hdr") +
                         " --prefilter irradiance -o " + d.file("c.ktx2"));
    EXPECT_EQ(cut.exit_code, 3) << cut.err;
    EXPECT_EQ(count_lines(cut.err), 1u) << cut.err;
    EXPECT_NE(cut.err.find("end of file"), std::string::npos) << cut.err;
    EXPECT_FALSE(fs::exists(d.file("c.ktx2")));
    for (const auto& e : fs::directory_iterator(d.path()))
        EXPECT_EQ(e.path().filename().string().find(".texkit-tmp"), std::string::npos)
            << e.path();
}
