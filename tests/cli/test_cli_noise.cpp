// texgen noise end to end: values printed by --at, images and volumes read back through
// OpenImageIO and compared with the library, tiling, dithering, and the bad-input suite.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "texkit/noise/noise.h"

namespace fs = std::filesystem;
using namespace texkit;

namespace {

struct CmdResult {
    int code = -1;
    std::string out, err;
};

class CliNoise : public ::testing::Test {
protected:
    void SetUp() override {
        dir = fs::temp_directory_path() /
              ("texkit_cli_noise_" + std::to_string(::getpid()) + "_" +
               ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir);
        fs::create_directories(dir);
    }
    void TearDown() override { fs::remove_all(dir); }

    std::string path(const std::string& name) const { return (dir / name).string(); }

    static std::string slurp(const fs::path& p) {
        std::ifstream f(p);
        std::stringstream ss;
        ss << f.rdbuf();
        return ss.str();
    }

    CmdResult texgen(const std::string& args, const std::string& stdin_text = {}) const {
        std::string cmd = std::string(TEXGEN_EXE) + " noise " + args;
        if (!stdin_text.empty()) {
            std::ofstream(dir / "stdin.txt") << stdin_text;
            cmd += " < '" + (dir / "stdin.txt").string() + "'";
        }
        cmd += " > '" + (dir / "stdout.txt").string() + "' 2> '" +
               (dir / "stderr.txt").string() + "'";
        CmdResult r;
        const int status = std::system(cmd.c_str());
        r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        r.out = slurp(dir / "stdout.txt");
        r.err = slurp(dir / "stderr.txt");
        return r;
    }

    fs::path dir;
};

// All subimages of a file as float (one vector per subimage).
std::vector<std::vector<float>> read_all(const std::string& file, int* w, int* h, int* c) {
    std::vector<std::vector<float>> out;
    auto in = OIIO::ImageInput::open(file);
    if (!in) return out;
    for (int s = 0; in->seek_subimage(s, 0); ++s) {
        const OIIO::ImageSpec& spec = in->spec();
        *w = spec.width, *h = spec.height, *c = spec.nchannels;
        std::vector<float> px(size_t(spec.width) * spec.height * spec.nchannels);
        if (!in->read_image(s, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data()))
            return {};
        out.push_back(std::move(px));
    }
    return out;
}

std::vector<double> numbers(const std::string& text) {
    std::vector<double> v;
    std::istringstream ss(text);
    std::string line;
    while (std::getline(ss, line))
        if (!line.empty()) v.push_back(std::strtod(line.c_str(), nullptr));
    return v;
}

}  // namespace

TEST_F(CliNoise, AtPrintsPerlinsReferenceValue) {
    const CmdResult r = texgen("--at 3.14,42,7 --raw");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.out, "0.13691995878400012\n");
    const CmdResult lattice = texgen("--at 1,2,3 --at -5,-7,100 --raw");
    ASSERT_EQ(lattice.code, 0);
    EXPECT_EQ(lattice.out, "0\n0\n");
    // Without --raw the value is the documented remap 0.5 + 0.5 n / kPerlinRawBound.
    const CmdResult mapped = texgen("--at 3.14,42,7");
    ASSERT_EQ(mapped.code, 0);
    EXPECT_NEAR(numbers(mapped.out).at(0),
                0.5 + 0.5 * 0.13691995878400012 / kPerlinRawBound, 1e-15);
}

TEST_F(CliNoise, AtReadsPositionsFromStdin) {
    const CmdResult r = texgen("--at - --raw --type fbm --octaves 3 --seed 9",
                               "0.5 0.25 0.125\n# comment\n\n-3.5,1e6,2\n  7 8 9.75\n");
    ASSERT_EQ(r.code, 0) << r.err;
    const std::vector<double> v = numbers(r.out);
    ASSERT_EQ(v.size(), 3u);
    NoiseOptions o;
    o.type = NoiseType::Fbm;
    o.octaves = 3;
    o.seed = 9;
    const NoisePlan plan = plan_noise(o).value();
    EXPECT_EQ(v[0], evaluate_noise(plan, 0.5, 0.25, 0.125));
    EXPECT_EQ(v[1], evaluate_noise(plan, -3.5, 1e6, 2));
    EXPECT_EQ(v[2], evaluate_noise(plan, 7, 8, 9.75));

    const CmdResult bad = texgen("--at - --raw", "1 2 3\n1 two 3\n");
    EXPECT_EQ(bad.code, 3);
    EXPECT_NE(bad.err.find("stdin line 2"), std::string::npos) << bad.err;
    EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1);
}

TEST_F(CliNoise, ImageHoldsTheDocumentedTexelMapping) {
    // texel (i, j) -> noise (origin + (i + 0.5) F / W, origin + (j + 0.5) F / W, z).
    const std::string out = path("p.exr");
    const CmdResult r =
        texgen("-o " + out +
               " --size 32x16 --frequency 4 --origin 1,2,3 --raw --pixel-type float");
    ASSERT_EQ(r.code, 0) << r.err;
    int w = 0, h = 0, c = 0;
    auto img = read_all(out, &w, &h, &c);
    ASSERT_EQ(img.size(), 1u);
    ASSERT_EQ(w, 32);
    ASSERT_EQ(h, 16);
    ASSERT_EQ(c, 1);
    const double s = 4.0 / 32;
    for (int j = 0; j < 16; ++j)
        for (int i = 0; i < 32; ++i)
            ASSERT_NEAR(img[0][size_t(j * 32 + i)],
                        perlin_noise(1 + (i + 0.5) * s, 2 + (j + 0.5) * s, 3 + 0.5 * s),
                        1e-6);
    // And the same through --at at two texel centres.
    char at[200];
    std::snprintf(at, sizeof at, "--raw --at %.17g,%.17g,%.17g --at %.17g,%.17g,%.17g",
                  1 + 5.5 * s, 2 + 9.5 * s, 3 + 0.5 * s, 1 + 31.5 * s, 2 + 0.5 * s,
                  3 + 0.5 * s);
    const CmdResult pts = texgen(at);
    ASSERT_EQ(pts.code, 0);
    const auto v = numbers(pts.out);
    ASSERT_EQ(v.size(), 2u);
    EXPECT_NEAR(v[0], img[0][9 * 32 + 5], 1e-6);
    EXPECT_NEAR(v[1], img[0][0 * 32 + 31], 1e-6);
}

TEST_F(CliNoise, TileableOutputWrapsAndAutoOctavesAreReported) {
    const std::string out = path("t.exr");
    const CmdResult r =
        texgen("-o " + out +
               " --size 64x48 --type turbulence --octaves auto --frequency 3 "
               "--tileable --pixel-type float");
    ASSERT_EQ(r.code, 0) << r.err;
    // 64 texels at frequency 3: cells of 21.3, 10.7, 5.3, 2.7 texels, then 1.3.
    EXPECT_NE(r.out.find("auto: 4 octaves"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("Nyquist"), std::string::npos);
    EXPECT_NE(r.out.find("tileable lattice periods"), std::string::npos);
    int w = 0, h = 0, c = 0;
    auto img = read_all(out, &w, &h, &c);
    ASSERT_EQ(img.size(), 1u);
    const auto& p = img[0];
    double seam_x = 0, seam_y = 0, interior = 0;
    for (int j = 0; j < h; ++j) {
        seam_x += std::fabs(p[size_t(j * w)] - p[size_t(j * w + w - 1)]);
        for (int i = 0; i + 1 < w; ++i)
            interior += std::fabs(p[size_t(j * w + i + 1)] - p[size_t(j * w + i)]);
    }
    for (int i = 0; i < w; ++i)
        seam_y += std::fabs(p[size_t(i)] - p[size_t((h - 1) * w + i)]);
    seam_x /= h, seam_y /= w, interior /= double(h) * (w - 1);
    EXPECT_LT(seam_x, 2.5 * interior);
    EXPECT_LT(seam_y, 2.5 * interior);
    for (float v : p) {
        ASSERT_GE(v, 0.f);
        ASSERT_LE(v, 1.f);
    }
}

TEST_F(CliNoise, VolumeSlicesMatchTwoDimensionalZ) {
    const std::string vol = path("v.exr"), flat = path("s.exr");
    CmdResult r = texgen("-o " + vol +
                         " --size 16x8x4 --type fbm --octaves 2 --raw --pixel-type float");
    ASSERT_EQ(r.code, 0) << r.err;
    r = texgen(
        "-o " + flat +
        " --size 16x8 --z 2.5 --type fbm --octaves 2 --raw --pixel-type float --threads 1");
    ASSERT_EQ(r.code, 0) << r.err;
    int w = 0, h = 0, c = 0;
    auto v = read_all(vol, &w, &h, &c);
    ASSERT_EQ(v.size(), 4u);
    EXPECT_EQ(w, 16);
    EXPECT_EQ(h, 8);
    auto s = read_all(flat, &w, &h, &c);
    ASSERT_EQ(s.size(), 1u);
    EXPECT_EQ(s[0], v[2]);
    EXPECT_NE(v[1], v[2]);
}

TEST_F(CliNoise, EightBitOutputIsDitheredByAtMostOneStep) {
    const std::string a = path("d.png"), b = path("nd.png");
    ASSERT_EQ(texgen("-o " + a + " --size 64x64 --type fbm --octaves 4").code, 0);
    ASSERT_EQ(texgen("-o " + b + " --size 64x64 --type fbm --octaves 4 --no-dither").code,
              0);
    int w = 0, h = 0, c = 0;
    auto da = read_all(a, &w, &h, &c), db = read_all(b, &w, &h, &c);
    ASSERT_EQ(da.size(), 1u);
    ASSERT_EQ(db.size(), 1u);
    int differ = 0;
    double worst = 0;
    for (size_t i = 0; i < da[0].size(); ++i) {
        worst = std::max(worst, std::fabs(double(da[0][i]) - db[0][i]) * 255);
        differ += da[0][i] != db[0][i];
    }
    EXPECT_LE(worst, 1.0 + 1e-4);
    EXPECT_GT(differ, 100);
}

TEST_F(CliNoise, RampGivesRgbAndThreadsDoNotMatter) {
    const std::string a = path("r1.exr"), b = path("r2.exr");
    ASSERT_EQ(texgen("-o " + a +
                     " --size 40x30 --type ridged --octaves 3 --ramp terrain "
                     "--threads 1")
                  .code,
              0);
    ASSERT_EQ(texgen("-o " + b +
                     " --size 40x30 --type ridged --octaves 3 --ramp terrain "
                     "--threads 2")
                  .code,
              0);
    int w = 0, h = 0, c = 0;
    auto ia = read_all(a, &w, &h, &c);
    ASSERT_EQ(c, 3);
    auto ib = read_all(b, &w, &h, &c);
    ASSERT_EQ(ia.size(), 1u);
    EXPECT_EQ(ia, ib);
}

TEST_F(CliNoise, BadInputGivesOneLineAndTheDocumentedExitCode) {
    struct Case {
        std::string args;
        int code;
        std::string needle;
    };
    const std::string out = path("bad.exr");
    const Case cases[] = {
        {"-o " + out + " --size 16x16 --type foo", 2, "unknown --type"},
        {"-o " + out + " --size 0x16", 2, "--size"},
        {"-o " + out + " --size 16", 2, "--size"},
        {"-o " + out + " --size 16x16 --frequency -1", 2, "--frequency"},
        {"-o " + path("v.png") + " --size 8x8x8", 2, "volume"},
        {"--size 16x16", 2, "-o"},
        {"-o " + out, 2, "--size"},
        {"-o " + path("nodir/x.exr") + " --size 16x16", 5, "nodir"},
        {"-o " + out + " --size 64x64 --frequency 40 --type fbm --octaves auto", 2,
         "Nyquist"},
        {"-o " + out + " --size 64x64 --type fbm --octaves 99", 2, "--octaves"},
        {"-o " + out + " --size 64x64 --ramp 0:#zz0000,1:#ffffff", 2, "--ramp"},
        {"-o " + out + " --size 64x64 --pixel-type int9", 2, "--pixel-type"},
        {"-o " + out + " --size 64x64 --origin 1,x,3", 2, "--origin"},
        {"-o " + out + " --at 1,2,3", 2, "--at"},
        {"--at 1,abc,3", 2, "--at"},
        {"--at 1,2,3 --type fbm --octaves auto", 2, "--size"},
    };
    for (const Case& c : cases) {
        const CmdResult r = texgen(c.args);
        EXPECT_EQ(r.code, c.code) << c.args << "\n" << r.err;
        EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.args << "\n" << r.err;
        EXPECT_NE(r.err.find("error"), std::string::npos) << c.args;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.args << "\n"
                                                                   << r.err;
        EXPECT_FALSE(fs::exists(out)) << c.args;
    }
    // A failing run leaves an existing output untouched.
    { std::ofstream(out) << "keep"; }
    EXPECT_EQ(texgen("-o " + out + " --size 16x16 --type foo").code, 2);
    EXPECT_EQ(slurp(out), "keep");
}
