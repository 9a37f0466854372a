// texgen normal / texgen ao end to end: outputs read back and checked against analytic
// normals, conventions, tileability, quantisation, metadata, and the bad-input suite
// (exit codes, one-line messages, outputs never clobbered).
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include "texkit/io/io.h"
#include "texkit/normal/normalmap.h"

namespace {

namespace fs = std::filesystem;
using namespace texkit;

constexpr double kPi = 3.14159265358979323846;

struct CmdResult {
    int code = -1;
    std::string err;  // stderr
};

class CliNormal : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("texkit_cli_normal_" + std::to_string(getpid()) + "_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    std::string path(const std::string& name) const { return (dir_ / name).string(); }

    CmdResult texgen(const std::string& args) const {
        const std::string err = path("stderr.txt");
        const std::string cmd =
            std::string(TEXGEN_EXE) + " " + args + " >/dev/null 2>" + err;
        const int rc = std::system(cmd.c_str());
        CmdResult r;
        r.code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
        std::ifstream f(err);
        std::stringstream ss;
        ss << f.rdbuf();
        r.err = ss.str();
        return r;
    }

    // Writes a one-channel height image.
    std::string write_height(const std::string& name, int w, int h,
                             const std::function<double(int, int)>& f,
                             PixelType type = PixelType::Float) const {
        Image img(w, h, 1);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) img.at(x, y, 0) = float(f(x, y));
        WriteOptions wo;
        wo.type = type;
        const std::string p = path(name);
        EXPECT_TRUE(write_image(p, img.cview(), wo).ok());
        return p;
    }

    Image read(const std::string& p, ImageInfo* info = nullptr, int miplevel = 0) const {
        auto r = read_image(p, info, {}, 0, miplevel);
        EXPECT_TRUE(r.ok()) << p << ": " << (r.ok() ? "" : r.error().message);
        return r.ok() ? std::move(*r) : Image();
    }

    // Mip level `level` through OIIO directly (an independent reader of our output).
    Image read_level(const std::string& p, int level) const {
        auto in = OIIO::ImageInput::open(p);
        EXPECT_TRUE(in) << p;
        if (!in || !in->seek_subimage(0, level)) return Image();
        const OIIO::ImageSpec& spec = in->spec();
        Image img(spec.width, spec.height, spec.nchannels);
        EXPECT_TRUE(
            in->read_image(0, level, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, img.data()));
        return img;
    }

    fs::path dir_;
};

// One period-16 sine field, 64x64, steepest slope 1 at scale 1: a = 16 / (2 pi).
double sine(int x, int y) {
    const double k = 2 * kPi / 16;
    return std::sin(k * x) * std::sin(k * y) / k;
}

// Lines of our own error format (libpng may add its own diagnostics: not ours).
int count_error_lines(const std::string& s) {
    int n = 0;
    std::istringstream in(s);
    for (std::string line; std::getline(in, line);)
        n += line.rfind("texgen ", 0) == 0 && line.find(": error: ") != std::string::npos;
    return n;
}

TEST_F(CliNormal, SineFieldMatchesAnalyticNormalsAndRecordsConvention) {
    // Height stored in [0, 1] with --height-scale 8 giving the field above.
    const std::string h =
        write_height("sine.exr", 64, 64, [](int x, int y) { return 0.5 + sine(x, y) / 8; });
    const std::string out = path("n.exr");
    CmdResult r = texgen("normal " + h + " -o " + out +
                         " --height-scale 8 --wrap repeat --type float");
    ASSERT_EQ(r.code, 0) << r.err;
    ImageInfo info;
    Image n = read(out, &info);
    ASSERT_EQ(n.channels(), 3);
    EXPECT_EQ(info.attribute("texkit:normal_convention"), "opengl");
    EXPECT_EQ(info.attribute("texkit:normal_encoding"), "0.5n+0.5");
    EXPECT_EQ(info.attribute("texkit:normal_kernel"), "central");
    EXPECT_NE(info.attribute("ImageDescription").find("opengl"), std::string::npos);
    const double k = 2 * kPi / 16;
    double max_err = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            const float dec[3] = {2 * n.at(x, y, 0) - 1, 2 * n.at(x, y, 1) - 1,
                                  2 * n.at(x, y, 2) - 1};
            const float truth[3] = {float(-std::cos(k * x) * std::sin(k * y)),
                                    float(std::sin(k * x) * std::cos(k * y)), 1.f};
            max_err = std::max(max_err, angle_between_deg(dec, truth));
        }
    EXPECT_LT(max_err, 0.75);  // central: 0.740 degree (docs/normalmap.md)
    EXPECT_GT(max_err, 0.70);
}

TEST_F(CliNormal, OpenGLAndDirectXDifferOnlyInGreen) {
    const std::string h = write_height(
        "h.png", 40, 30,
        [](int x, int y) { return 0.5 + 0.4 * std::sin(0.3 * x + 0.2 * y); },
        PixelType::UInt16);
    ASSERT_EQ(texgen("normal " + h + " -o " + path("gl.png") + " --height-scale 10").code,
              0);
    ASSERT_EQ(texgen("normal " + h + " -o " + path("dx.png") +
                     " --height-scale 10 --convention directx")
                  .code,
              0);
    ImageInfo gi, di;
    Image gl = read(path("gl.png"), &gi), dx = read(path("dx.png"), &di);
    EXPECT_EQ(gi.attribute("texkit:normal_convention"), "opengl");
    EXPECT_EQ(di.attribute("texkit:normal_convention"), "directx");
    for (int y = 0; y < 30; ++y)
        for (int x = 0; x < 40; ++x) {
            EXPECT_EQ(gl.at(x, y, 0), dx.at(x, y, 0));
            EXPECT_EQ(gl.at(x, y, 2), dx.at(x, y, 2));
            const float sum = (gl.at(x, y, 1) + dx.at(x, y, 1)) * 255.f;
            EXPECT_NEAR(sum, 255.f, 1.01f);
        }
    // --help states the default.
    const std::string help = path("help.txt");
    ASSERT_EQ(std::system((std::string(TEXGEN_EXE) + " normal --help > " + help).c_str()),
              0);
    std::ifstream f(help);
    std::stringstream ss;
    ss << f.rdbuf();
    EXPECT_NE(ss.str().find("opengl (default"), std::string::npos);
}

TEST_F(CliNormal, TileableInTileableOut) {
    // A tileable random-ish field and its circular shift: with --wrap repeat the normal
    // maps are shifts of each other (no seam).
    auto f = [](int x, int y) {
        return 0.5 + 0.2 * std::sin(2 * kPi * (3 * x + y) / 32.0) +
               0.1 * std::cos(2 * kPi * (x - 2 * y) / 32.0);
    };
    const std::string a = write_height("a.exr", 32, 32, f);
    const std::string b = write_height("b.exr", 32, 32, [&](int x, int y) {
        return f((x + 32 - 5) % 32, (y + 32 - 9) % 32);
    });
    for (const char* kernel :
         {"sobel5"}) {  // the widest stencil reaches furthest past the seam
        const std::string args =
            std::string(" --height-scale 20 --wrap repeat --type float --kernel ") + kernel;
        ASSERT_EQ(texgen("normal " + a + " -o " + path("na.exr") + args).code, 0);
        ASSERT_EQ(texgen("normal " + b + " -o " + path("nb.exr") + args).code, 0);
        Image na = read(path("na.exr")), nb = read(path("nb.exr"));
        for (int y = 0; y < 32; ++y)
            for (int x = 0; x < 32; ++x)
                for (int c = 0; c < 3; ++c)
                    ASSERT_NEAR(na.at(x, y, c), nb.at((x + 5) % 32, (y + 9) % 32, c), 1e-6)
                        << kernel << " " << x << "," << y;
    }
}

TEST_F(CliNormal, EightBitWithinOneStepOfFloat) {
    const std::string h = write_height("h.exr", 48, 48, [](int x, int y) {
        return 0.3 * std::sin(0.25 * x) * std::cos(0.15 * y);
    });
    ASSERT_EQ(
        texgen("normal " + h + " -o " + path("f.exr") + " --height-scale 12 --type float")
            .code,
        0);
    ASSERT_EQ(texgen("normal " + h + " -o " + path("q.png") + " --height-scale 12").code,
              0);
    ASSERT_EQ(
        texgen("normal " + h + " -o " + path("d.png") + " --height-scale 12 --dither").code,
        0);
    Image f = read(path("f.exr")), q = read(path("q.png")), d = read(path("d.png"));
    int dither_differs = 0;
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 48; ++x)
            for (int c = 0; c < 3; ++c) {
                EXPECT_LE(std::abs(q.at(x, y, c) - f.at(x, y, c)), 0.5f / 255 + 1e-6f);
                EXPECT_LT(std::abs(d.at(x, y, c) - f.at(x, y, c)), 1.f / 255 + 1e-6f);
                dither_differs += q.at(x, y, c) != d.at(x, y, c);
            }
    EXPECT_GT(dither_differs, 100);
}

TEST_F(CliNormal, TwoChannelScaleUnitsAndReencode) {
    const std::string h = write_height(
        "h.exr", 24, 24, [](int x, int y) { return 0.05 * x + 0.02 * (y % 7); });
    // --height-range 2 --texel-size 0.5 is --height-scale 4.
    ASSERT_EQ(
        texgen("normal " + h + " -o " + path("s.exr") + " --height-scale 4 --type float")
            .code,
        0);
    ASSERT_EQ(texgen("normal " + h + " -o " + path("r.exr") +
                     " --height-range 2 --texel-size 0.5 --type float")
                  .code,
              0);
    Image s = read(path("s.exr")), r = read(path("r.exr"));
    for (size_t i = 0; i < s.size(); ++i) ASSERT_EQ(s.data()[i], r.data()[i]);

    ImageInfo info;
    ASSERT_EQ(texgen("normal " + h + " -o " + path("xy.exr") +
                     " --height-scale 4 --two-channel --type float")
                  .code,
              0);
    Image xy = read(path("xy.exr"), &info);
    ASSERT_EQ(xy.channels(), 2);
    EXPECT_EQ(info.attribute("texkit:normal_channels"), "xy");
    for (int y = 0; y < 24; ++y)
        for (int x = 0; x < 24; ++x) {
            EXPECT_EQ(xy.at(x, y, 0), s.at(x, y, 0));
            EXPECT_EQ(xy.at(x, y, 1), s.at(x, y, 1));
        }
    // Re-encode the OpenGL map as DirectX: the same as baking DirectX directly.
    ASSERT_EQ(texgen("normal " + path("s.exr") + " -o " + path("re.exr") +
                     " --from normal --convention directx --type float")
                  .code,
              0);
    ASSERT_EQ(texgen("normal " + h + " -o " + path("dx.exr") +
                     " --height-scale 4 --convention directx --type float")
                  .code,
              0);
    Image re = read(path("re.exr")), dx = read(path("dx.exr"));
    for (size_t i = 0; i < re.size(); ++i) EXPECT_NEAR(re.data()[i], dx.data()[i], 1e-6);
    // And from the two-channel map (z reconstructed).
    ASSERT_EQ(texgen("normal " + path("xy.exr") + " -o " + path("re2.exr") +
                     " --from normal --type float")
                  .code,
              0);
    Image re2 = read(path("re2.exr"));
    for (size_t i = 0; i < re2.size(); ++i) EXPECT_NEAR(re2.data()[i], s.data()[i], 1e-5);
}

TEST_F(CliNormal, MipmappedWithToksvigChannel) {
    const std::string h = write_height("h.exr", 64, 32, [](int x, int y) {
        return 0.5 + 0.5 * std::sin(1.3 * x) * std::sin(0.9 * y);
    });
    CmdResult r =
        texgen("normal " + h + " -o " + path("m.exr") +
               " --height-scale 3 --mipmap --variance toksvig --type float --wrap repeat");
    ASSERT_EQ(r.code, 0) << r.err;
    ImageInfo info;
    Image l0 = read(path("m.exr"), &info, 0);
    EXPECT_EQ(info.miplevels, 7);  // 64x32 .. 1x1
    EXPECT_EQ(info.attribute("texkit:normal_channels"), "xyz,toksvig");
    ASSERT_EQ(l0.channels(), 4);
    EXPECT_EQ(l0.at(5, 5, 3), 1.f);
    float min_toksvig = 1;
    for (int level = 1; level < 7; ++level) {
        Image l = read_level(path("m.exr"), level);
        EXPECT_EQ(l.width(), 64 >> level);
        EXPECT_EQ(l.height(), std::max(1, 32 >> level));
        for (int y = 0; y < l.height(); ++y)
            for (int x = 0; x < l.width(); ++x) {
                const double nx = 2 * l.at(x, y, 0) - 1, ny = 2 * l.at(x, y, 1) - 1,
                             nz = 2 * l.at(x, y, 2) - 1;
                EXPECT_NEAR(std::sqrt(nx * nx + ny * ny + nz * nz), 1.0, 1e-5) << level;
                EXPECT_LE(l.at(x, y, 3), 1.f);
                min_toksvig = std::min(min_toksvig, l.at(x, y, 3));
            }
    }
    EXPECT_LT(min_toksvig, 0.9f);  // the bumpy field really loses variance
    // --variance without --mipmap, and --mipmap to PNG, are usage errors.
    EXPECT_EQ(texgen("normal " + h + " -o " + path("v.exr") + " --variance toksvig").code,
              2);
    EXPECT_EQ(texgen("normal " + h + " -o " + path("v.png") + " --mipmap").code, 2);
}

TEST_F(CliNormal, BadInputSuite) {
    // A colour image whose channels differ: refused, not guessed; names the file.
    {
        Image c(8, 8, 3);
        for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x)
                for (int ch = 0; ch < 3; ++ch) c.at(x, y, ch) = 0.1f * ch + 0.01f * x;
        ASSERT_TRUE(write_image(path("colour.png"), c.cview()).ok());
    }
    {
        std::ofstream keep(path("precious.png"));
        keep << "do not clobber";
    }
    CmdResult r = texgen("normal " + path("colour.png") + " -o " + path("precious.png"));
    EXPECT_EQ(r.code, 3);
    EXPECT_EQ(count_error_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("colour.png"), std::string::npos);
    EXPECT_NE(r.err.find("--channel"), std::string::npos);
    {
        std::ifstream keep(path("precious.png"));
        std::string s;
        std::getline(keep, s);
        EXPECT_EQ(s, "do not clobber");
    }
    EXPECT_EQ(texgen("normal " + path("colour.png") + " -o " + path("ok.png") +
                     " --channel luminance")
                  .code,
              0);
    EXPECT_EQ(texgen("ao " + path("colour.png") + " -o " + path("ao.png")).code, 3);

    // A grey image stored as RGB is exact, not a guess: accepted.
    {
        Image g(8, 8, 3);
        for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x)
                for (int ch = 0; ch < 3; ++ch) g.at(x, y, ch) = 0.1f * x;
        ASSERT_TRUE(write_image(path("grey.png"), g.cview()).ok());
    }
    EXPECT_EQ(texgen("normal " + path("grey.png") + " -o " + path("g.png")).code, 0);

    // Missing, corrupt and empty inputs: exit 3, one line naming the file.
    r = texgen("normal " + path("missing.png") + " -o " + path("x.png"));
    EXPECT_EQ(r.code, 3);
    EXPECT_NE(r.err.find("missing.png"), std::string::npos);
    {
        std::ofstream bad(path("corrupt.png"), std::ios::binary);
        bad << "\x89PNG\r\n\x1a\n garbage that is not a png";
    }
    r = texgen("normal " + path("corrupt.png") + " -o " + path("x.png"));
    EXPECT_EQ(r.code, 3);
    EXPECT_EQ(count_error_lines(r.err), 1) << r.err;
    { std::ofstream empty(path("empty.exr")); }
    EXPECT_EQ(texgen("ao " + path("empty.exr") + " -o " + path("x.png")).code, 3);
    EXPECT_FALSE(fs::exists(path("x.png")));

    // Usage errors: exit 2.
    const std::string h = write_height("h.exr", 8, 8, [](int x, int) { return 0.1 * x; });
    EXPECT_EQ(texgen("normal " + h + " -o " + path("x.png") + " --kernel laplace").code, 2);
    EXPECT_EQ(texgen("normal " + h + " -o " + path("x.png") + " --wrap black").code, 2);
    EXPECT_EQ(texgen("normal " + h + " -o " + path("x.png") + " --height-scale 0").code, 2);
    EXPECT_EQ(texgen("normal " + h + " -o " + path("x.png") + " --height-range 1").code, 2);
    EXPECT_EQ(texgen("normal " + h + " -o " + path("x.png") + " --channel a").code, 2);
    EXPECT_EQ(texgen("ao " + h + " -o " + path("x.png") + " --radius -1").code, 2);
    EXPECT_EQ(texgen("ao " + h + " -o " + path("x.png") + " --directions 0").code, 2);
    EXPECT_FALSE(fs::exists(path("x.png")));

    // Over the pixel limit: exit 6, before any pixel is allocated.
    EXPECT_EQ(texgen("normal " + h + " -o " + path("x.png") + " --max-pixels 10").code, 6);
    EXPECT_FALSE(fs::exists(path("x.png")));

    // Output cannot be written: exit 5.
    EXPECT_EQ(texgen("normal " + h + " -o " + path("no/such/dir/x.png")).code, 5);
    EXPECT_EQ(texgen("normal " + h + " -o " + h).code, 5);  // the input itself

    // NaN heights: refused with exit 4 (count and position), repaired on request.
    {
        Image n(6, 6, 1);
        n.at(2, 3, 0) = std::nanf("");
        WriteOptions wo;
        wo.type = PixelType::Float;
        ASSERT_TRUE(write_image(path("nan.exr"), n.cview(), wo).ok());
    }
    r = texgen("normal " + path("nan.exr") + " -o " + path("x.exr"));
    EXPECT_EQ(r.code, 4);
    EXPECT_NE(r.err.find("x=2 y=3"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(path("x.exr")));
    EXPECT_EQ(
        texgen("normal " + path("nan.exr") + " -o " + path("x.exr") + " --nan black").code,
        0);
    Image fixed = read(path("x.exr"));
    for (size_t i = 0; i < fixed.size(); ++i) EXPECT_TRUE(std::isfinite(fixed.data()[i]));
}

TEST_F(CliNormal, AmbientOcclusionFlatIsOneAndPitIsDark) {
    const std::string flat = write_height(
        "flat.png", 16, 16, [](int, int) { return 0.5; }, PixelType::UInt16);
    ASSERT_EQ(texgen("ao " + flat + " -o " + path("f.png") + " --height-scale 50").code, 0);
    Image f = read(path("f.png"));
    ASSERT_EQ(f.channels(), 1);
    for (size_t i = 0; i < f.size(); ++i) ASSERT_EQ(f.data()[i], 1.f);

    const std::string pit = write_height("pit.exr", 33, 33, [](int x, int y) {
        const double r2 = (x - 16) * (x - 16) + (y - 16) * (y - 16);
        return 1.0 - std::exp(-r2 / 10.0);
    });
    ImageInfo info;
    ASSERT_EQ(texgen("ao " + pit + " -o " + path("p.exr") +
                     " --height-scale 4 --radius 8 --directions 8 --type float")
                  .code,
              0);
    Image p = read(path("p.exr"), &info);
    EXPECT_EQ(info.attribute("texkit:ao_directions"), "8");
    EXPECT_EQ(info.attribute("texkit:ao_radius"), "8");
    EXPECT_LT(p.at(16, 16, 0), 0.7f);
    EXPECT_GT(p.at(0, 0, 0), 0.95f);
}

}  // namespace
