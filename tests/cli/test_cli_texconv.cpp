// texconv end to end: every layout written and read back through OIIO, the direction
// convention checked against OIIO's own TextureSystem::environment() and maketx, the
// report, and the bad-input suite (exit codes, one-line messages, no clobbered output).
#include <Imath/ImathVec.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/texture.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "texkit/envmap/envmap.h"

namespace fs = std::filesystem;
using texkit::Dir3;

namespace {

struct CmdResult {
    int code = -1;
    std::string out, err;
};

class TexconvTest : public ::testing::Test {
protected:
    fs::path dir;
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir = fs::temp_directory_path() / ("texconv_test_" + std::string(info->name()) +
                                           "_" + std::to_string(::getpid()));
        fs::remove_all(dir);
        fs::create_directories(dir);
    }
    void TearDown() override { fs::remove_all(dir); }
    std::string p(const std::string& name) const { return (dir / name).string(); }

    CmdResult texconv(const std::string& args) const {
        const std::string out = p("stdout.txt"), err = p("stderr.txt");
        const std::string cmd =
            std::string(TEXCONV_EXE) + " " + args + " >" + out + " 2>" + err;
        CmdResult r;
        const int status = std::system(cmd.c_str());
        r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        r.out = slurp(out);
        r.err = slurp(err);
        return r;
    }
    static std::string slurp(const std::string& path) {
        std::ifstream f(path);
        std::stringstream ss;
        ss << f.rdbuf();
        return ss.str();
    }
};

double smooth(Dir3 d) {
    return 0.5 + 0.3 * d.x + 0.2 * d.y * d.y - 0.25 * d.z * d.y + 0.1 * d.z;
}

// Writes a float image with f, 2f and 1-f at the texel-centre directions of `dir_of`.
void write_fn(const std::string& path, int w, int h,
              const std::function<Dir3(int, int)>& dir_of,
              const std::function<double(Dir3)>& f, int channels = 3) {
    OIIO::ImageSpec spec(w, h, channels, OIIO::TypeDesc::FLOAT);
    std::vector<float> px(size_t(w) * h * channels);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double v = f(dir_of(x, y));
            float* q = &px[(size_t(y) * w + x) * channels];
            q[0] = float(v);
            if (channels >= 3) {
                q[1] = float(2 * v);
                q[2] = float(1 - v);
            }
            if (channels >= 4) q[3] = 1.f;
        }
    auto out = OIIO::ImageOutput::create(path);
    ASSERT_TRUE(out && out->open(path, spec));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
    out->close();
}

void write_latlong(const std::string& path, int w, const std::function<double(Dir3)>& f) {
    write_fn(
        path, w, w / 2,
        [&](int x, int y) {
            return texkit::latlong_direction((x + 0.5) / w, (y + 0.5) / (w / 2));
        },
        f);
}

struct Pixels {
    int w = 0, h = 0, c = 0;
    std::vector<float> v;
    float at(int x, int y, int ch) const { return v[(size_t(y) * w + x) * c + ch]; }
};
Pixels read_px(const std::string& path, int subimage = 0) {
    Pixels p;
    auto in = OIIO::ImageInput::open(path);
    EXPECT_TRUE(in) << path;
    if (!in) return p;
    if (subimage) {
        EXPECT_TRUE(in->seek_subimage(subimage, 0));
    }
    const auto& s = in->spec();
    p.w = s.width;
    p.h = s.height;
    p.c = s.nchannels;
    p.v.resize(size_t(p.w) * p.h * p.c);
    EXPECT_TRUE(in->read_image(subimage, 0, 0, p.c, OIIO::TypeDesc::FLOAT, p.v.data()));
    return p;
}

std::string face_name(const std::string& base, int f) {
    return base + "_" + std::string(texkit::face_suffix(f)) + ".exr";
}

}  // namespace

// Faces follow the REFERENCE.md table: each face texel holds f at cube_direction().
TEST_F(TexconvTest, LatLongToFacesFollowsTheCubeTable) {
    write_latlong(p("sky.exr"), 256, smooth);
    const CmdResult r = texconv(p("sky.exr") + " -o " + p("cube.exr") +
                                " --to cube --face-size 32 --type float");
    ASSERT_EQ(r.code, 0) << r.err;
    for (int f = 0; f < 6; ++f) {
        const Pixels px = read_px(face_name(p("cube"), f));
        ASSERT_EQ(px.w, 32);
        ASSERT_EQ(px.h, 32);
        double worst = 0;
        for (int y = 0; y < 32; ++y)
            for (int x = 0; x < 32; ++x) {
                const double want =
                    smooth(texkit::cube_direction(f, (x + 0.5) / 32, (y + 0.5) / 32));
                worst = std::max(worst, std::fabs(px.at(x, y, 0) - want));
                EXPECT_NEAR(px.at(x, y, 1), 2 * px.at(x, y, 0), 1e-5);
            }
        EXPECT_LT(worst, 4e-3) << "face " << texkit::face_suffix(f);
    }
}

// Every cube layout: written, detected from its shape on the way back, and the
// round trip to a lat-long stays close to the source.
TEST_F(TexconvTest, EveryLayoutRoundTrips) {
    write_latlong(p("sky.exr"), 128, smooth);
    const Pixels src = read_px(p("sky.exr"));
    struct Case {
        const char* layout;
        const char* file;
        int w, h;
    };
    const Case cases[] = {{"faces", "c.exr", 24, 24},     {"strip-h", "sh.exr", 144, 24},
                          {"strip-v", "sv.exr", 24, 144}, {"cross-h", "ch.exr", 96, 72},
                          {"cross-v", "cv.exr", 72, 96},  {"subimages", "si.exr", 24, 24}};
    for (const Case& c : cases) {
        CmdResult r =
            texconv(p("sky.exr") + " -o " + p(c.file) +
                    " --to cube --face-size 24 --layout " + c.layout + " --type float");
        ASSERT_EQ(r.code, 0) << c.layout << ": " << r.err;
        const std::string written =
            std::string(c.layout) == "faces" ? face_name(p("c"), 0) : p(c.file);
        const Pixels px = read_px(written);
        EXPECT_EQ(px.w, c.w) << c.layout;
        EXPECT_EQ(px.h, c.h) << c.layout;
        const std::string in =
            std::string(c.layout) == "faces" ? face_name(p("c"), 3) : p(c.file);
        r = texconv(in + " -o " + p("back.exr") + " --to latlong --width 128 --type float");
        ASSERT_EQ(r.code, 0) << c.layout << ": " << r.err;
        const Pixels back = read_px(p("back.exr"));
        ASSERT_EQ(back.w, 128);
        double worst = 0;
        for (int y = 0; y < 64; ++y)
            for (int x = 0; x < 128; ++x)
                worst =
                    std::max(worst, double(std::fabs(back.at(x, y, 0) - src.at(x, y, 0))));
        EXPECT_LT(worst, 0.02) << c.layout;
    }
}

// A lat-long OpenEXR in every codec OpenEXR offers: the Core API writes most, OpenEXR's
// C++ library the b44/dwa ones (its Core API cannot); OIIO reads each back near the
// float one, with the envmap attribute (OIIO: textureformat "LatLong Environment").
TEST_F(TexconvTest, LatLongExrInEveryCodec) {
    write_latlong(p("sky.exr"), 64, smooth);
    ASSERT_EQ(texconv(p("sky.exr") + " -o " + p("ref.exr") +
                      " --to latlong --width 64 --type float --compression none")
                  .code,
              0);
    const Pixels ref = read_px(p("ref.exr"));
    for (const char* comp :
         {"none", "rle", "zips", "zip", "piz", "pxr24", "b44", "b44a", "dwaa", "dwab"}) {
        const std::string out = p(std::string("ll_") + comp + ".exr");
        CmdResult r = texconv(p("sky.exr") + " -o " + out +
                              " --to latlong --width 64 --type half --compression " + comp);
        ASSERT_EQ(r.code, 0) << comp << ": " << r.err;
        auto in = OIIO::ImageInput::open(out);
        ASSERT_TRUE(in) << comp;
        EXPECT_EQ(in->spec().get_string_attribute("textureformat"),
                  std::string("LatLong Environment"))
            << comp;
        EXPECT_EQ(in->spec().get_string_attribute("compression"), std::string(comp))
            << comp;
        const Pixels px = read_px(out);
        ASSERT_EQ(px.w, 64) << comp;
        double worst = 0;
        for (int y = 0; y < 32; ++y)
            for (int x = 0; x < 64; ++x)
                worst =
                    std::max(worst, double(std::fabs(px.at(x, y, 0) - ref.at(x, y, 0))));
        // half storage; b44/dwa are lossy codecs.
        EXPECT_LT(worst, std::string(comp).rfind("b44", 0) == 0 ||
                                 std::string(comp).rfind("dwa", 0) == 0
                             ? 0.05
                             : 2e-3)
            << comp;
    }
}

// White furnace through the CLI, for every layout and projection, HDR formats included.
TEST_F(TexconvTest, WhiteStaysWhite) {
    write_latlong(p("white.exr"), 64, [](Dir3) { return 1.0; });
    const char* targets[][3] = {{"cube", "cross-v", "w1.exr"},
                                {"cube", "strip-h", "w2.hdr"},
                                {"octahedral", "octahedral", "w3.exr"},
                                {"latlong", "latlong", "w4.exr"}};
    for (auto& t : targets) {
        CmdResult r = texconv(p("white.exr") + " -o " + p(t[2]) + " --to " + t[0] +
                              " --layout " + t[1] + " --type float --rotate 33 --up z");
        ASSERT_EQ(r.code, 0) << t[2] << ": " << r.err;
        const Pixels px = read_px(p(t[2]));
        int face_px = 0;
        for (int y = 0; y < px.h; ++y)
            for (int x = 0; x < px.w; ++x) {
                if (std::string(t[1]).rfind("cross", 0) == 0 && px.at(x, y, 0) == 0)
                    continue;
                ++face_px;
                // .hdr is RGBE: 8-bit mantissas.
                const double tol =
                    std::string(t[2]).find(".hdr") != std::string::npos ? 1e-2 : 1e-5;
                ASSERT_NEAR(px.at(x, y, 0), 1.0, tol) << t[2] << " " << x << "," << y;
                ASSERT_NEAR(px.at(x, y, 1), 2.0, 2 * tol);
            }
        EXPECT_GT(face_px, 0);
    }
}

// OIIO's own lat-long lookup (TextureSystem::environment with oiio:updirection y, set
// by the envmap attribute texconv writes) agrees with texkit's direction convention,
// on a map texconv wrote and on maketx --envlatl of it.
TEST_F(TexconvTest, OiioEnvironmentLookupAgrees) {
    // A cube source, converted by texconv to a lat-long.
    for (int f = 0; f < 6; ++f)
        write_fn(
            face_name(p("src"), f), 64, 64,
            [&](int x, int y) {
                return texkit::cube_direction(f, (x + 0.5) / 64, (y + 0.5) / 64);
            },
            smooth);
    CmdResult r = texconv(face_name(p("src"), 0) + " -o " + p("ll.exr") +
                          " --to latlong --width 256 --type float");
    ASSERT_EQ(r.code, 0) << r.err;
    {
        auto in = OIIO::ImageInput::open(p("ll.exr"));
        ASSERT_TRUE(in);
        EXPECT_EQ(in->spec().get_string_attribute("textureformat"), "LatLong Environment");
        EXPECT_EQ(in->spec().get_string_attribute("oiio:updirection"), "y");
    }
    const int maketx = std::system(
        ("maketx --envlatl " + p("ll.exr") + " -o " + p("ll.tx") + " >/dev/null 2>&1")
            .c_str());
    auto ts = OIIO::TextureSystem::create(false);
    OIIO::TextureOpt opt;
    std::mt19937 rng(7);
    std::normal_distribution<double> N;
    for (const std::string& file : {p("ll.exr"), p("ll.tx")}) {
        if (file == p("ll.tx") && maketx != 0) continue;
        double worst = 0;
        for (int i = 0; i < 300; ++i) {
            const Dir3 d = texkit::normalize({N(rng), 0.8 * N(rng), N(rng)});
            float res[3] = {0, 0, 0};
            const Imath::V3f R(float(d.x), float(d.y), float(d.z)), zero(0, 0, 0);
            ASSERT_TRUE(ts->environment(OIIO::ustring(file), opt, R, zero, zero, 3, res))
                << ts->geterror();
            worst = std::max(worst, std::fabs(res[0] - smooth(d)));
        }
        EXPECT_LT(worst, 0.01) << file;
    }
    OIIO::TextureSystem::destroy(ts);
}

// maketx --lightprobe reads our light-probe output back into the same lat-long.
TEST_F(TexconvTest, LightProbeMatchesMaketx) {
    write_latlong(p("sky.exr"), 256, smooth);
    CmdResult r = texconv(p("sky.exr") + " -o " + p("probe.exr") +
                          " --to lightprobe --size 128 --type float");
    ASSERT_EQ(r.code, 0) << r.err;
    if (std::system(("maketx --lightprobe " + p("probe.exr") + " -o " + p("probe_ll.exr") +
                     " >/dev/null 2>&1")
                        .c_str()) != 0)
        GTEST_SKIP() << "maketx not available";
    const Pixels ll = read_px(p("probe_ll.exr"));
    ASSERT_EQ(ll.w, 2 * ll.h);
    double worst = 0;
    for (int y = ll.h / 8; y < ll.h - ll.h / 8; ++y)
        for (int x = 0; x < ll.w; ++x) {
            const Dir3 d = texkit::latlong_direction((x + 0.5) / ll.w, (y + 0.5) / ll.h);
            if (d.z < -0.8) continue;  // the probe's rim: poor resolution there
            worst = std::max(worst, std::fabs(ll.at(x, y, 0) - smooth(d)));
        }
    EXPECT_LT(worst, 0.02);
}

TEST_F(TexconvTest, ReportAndJson) {
    write_latlong(p("sky.exr"), 128, smooth);
    CmdResult r = texconv(p("sky.exr") + " --to cube --report --face-size 16");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("distortion"), std::string::npos);
    EXPECT_NE(r.out.find("fillable"), std::string::npos);
    EXPECT_FALSE(fs::exists(face_name(p("sky"), 0)));  // report only: nothing written
    r = texconv(p("sky.exr") + " -o " + p("c.exr") + " --to cube --json");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_NEAR(j["output"]["total_solid_angle"].get<double>(), 4 * M_PI, 1e-6);
    EXPECT_NEAR(j["input"]["total_solid_angle"].get<double>(), 4 * M_PI, 1e-6);
    EXPECT_NEAR(j["output"]["distortion"].get<double>(), 5.0, 0.3);  // ~3 sqrt(3)
    EXPECT_EQ(j["size"].get<int>(), 37);  // auto: round(sqrt(128*64/6))
    EXPECT_EQ(j["output"]["files"].size(), 6u);
    EXPECT_EQ(j["input"]["layout"], "latlong");
}

TEST_F(TexconvTest, SrgbInputFilteredInLinearLight) {
    // An 8-bit sRGB lat-long of alternating black/white columns: a coarse cube averages
    // in linear light (0.5 linear = 188 in sRGB, not 128).
    OIIO::ImageSpec spec(512, 256, 3, OIIO::TypeDesc::UINT8);
    std::vector<unsigned char> px(512 * 256 * 3);
    for (int y = 0; y < 256; ++y)
        for (int x = 0; x < 512; ++x)
            for (int c = 0; c < 3; ++c) px[(y * 512 + x) * 3 + c] = (x % 2) ? 255 : 0;
    auto out = OIIO::ImageOutput::create(p("stripes.png"));
    ASSERT_TRUE(out && out->open(p("stripes.png"), spec));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, px.data()));
    out->close();
    CmdResult r =
        texconv(p("stripes.png") + " -o " + p("s.png") + " --to cube --face-size 4");
    ASSERT_EQ(r.code, 0) << r.err;
    const Pixels f = read_px(p("s_pz.png"));
    ASSERT_EQ(f.w, 4);
    // The texel covers ~40 columns: linear 0.5 +- 1/80.
    EXPECT_NEAR(f.at(1, 1, 0) * 255, 188, 4);
}

TEST_F(TexconvTest, BadInput) {
    // Not 2:1 and no --from-layout.
    write_fn(
        p("odd.exr"), 100, 60,
        [](int, int) {
            return Dir3{0, 0, 1};
        },
        smooth);
    CmdResult r = texconv(p("odd.exr") + " -o " + p("o.exr") + " --to cube");
    EXPECT_EQ(r.code, 3);
    EXPECT_NE(r.err.find(p("odd.exr")), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--from-layout"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    // A cross whose size does not divide.
    r = texconv(p("odd.exr") + " -o " + p("o.exr") + " --to latlong --from-layout cross-h");
    EXPECT_EQ(r.code, 3);
    EXPECT_NE(r.err.find("4N x 3N"), std::string::npos) << r.err;
    // A missing face file.
    for (int f = 0; f < 5; ++f)
        write_fn(
            face_name(p("cube"), f), 8, 8,
            [](int, int) {
                return Dir3{0, 0, 1};
            },
            smooth);
    r = texconv(face_name(p("cube"), 0) + " -o " + p("o.exr") + " --to latlong");
    EXPECT_EQ(r.code, 3);
    EXPECT_NE(r.err.find("cube_nz.exr"), std::string::npos) << r.err;
    // Faces of different sizes.
    write_fn(
        face_name(p("cube"), 5), 16, 16,
        [](int, int) {
            return Dir3{0, 0, 1};
        },
        smooth);
    r = texconv(face_name(p("cube"), 0) + " -o " + p("o.exr") + " --to latlong");
    EXPECT_EQ(r.code, 3);
    EXPECT_NE(r.err.find("cube_nz.exr"), std::string::npos) << r.err;
    // A missing input file.
    r = texconv(p("nothere.exr") + " -o " + p("o.exr") + " --to cube");
    EXPECT_EQ(r.code, 3);
    EXPECT_NE(r.err.find("nothere.exr"), std::string::npos) << r.err;
    // Usage errors.
    write_latlong(p("sky.exr"), 32, smooth);
    EXPECT_EQ(texconv(p("sky.exr") + " -o " + p("o.exr") + " --to sphere").code, 2);
    EXPECT_EQ(texconv(p("sky.exr") + " -o " + p("o.exr") + " --to latlong --width 33").code,
              2);
    EXPECT_EQ(
        texconv(p("sky.exr") + " -o " + p("o.exr") + " --to cube --face-size -4").code, 2);
    EXPECT_EQ(texconv(p("sky.exr") + " -o " + p("o.exr") + " --to cube --up x").code, 2);
    EXPECT_EQ(
        texconv(p("sky.exr") + " -o " + p("o.exr") + " --to cube --layout latlong").code,
        2);
    // Output directory missing: exit 5, nothing written.
    r = texconv(p("sky.exr") + " -o " + p("nodir/o.exr") + " --to latlong");
    EXPECT_EQ(r.code, 5);
    // A failing run never clobbers an existing output.
    {
        std::ofstream keep(p("keep.exr"));
        keep << "precious";
    }
    r = texconv(p("odd.exr") + " -o " + p("keep.exr") + " --to latlong");
    EXPECT_EQ(r.code, 3);
    EXPECT_EQ(slurp(p("keep.exr")), "precious");
    // NaN refused by default (exit 4), repaired on request.
    write_latlong(p("nan.exr"), 32, [](Dir3 d) { return d.x > 0.9 ? std::nan("") : 1.0; });
    r = texconv(p("nan.exr") + " -o " + p("n.exr") + " --to latlong");
    EXPECT_EQ(r.code, 4) << r.err;
    EXPECT_EQ(
        texconv(p("nan.exr") + " -o " + p("n.exr") + " --to latlong --nan black").code, 0);
    // No temporaries left behind.
    for (const auto& e : fs::directory_iterator(dir))
        EXPECT_EQ(e.path().filename().string().find(".texconv-tmp"), std::string::npos);
}

// --prefilter: outputs for each kind, their headers and a white-furnace value check.
namespace {
uint32_t le32(const std::string& b, size_t at) {
    uint32_t v = 0;
    for (int i = 3; i >= 0; --i) v = (v << 8) | uint8_t(b[at + size_t(i)]);
    return v;
}
uint64_t le64(const std::string& b, size_t at) {
    return uint64_t(le32(b, at)) | (uint64_t(le32(b, at + 4)) << 32);
}
}  // namespace

TEST_F(TexconvTest, PrefilterRadianceKtx2) {
    write_latlong(p("white.exr"), 64, [](Dir3) { return 1.0; });  // channels 1, 2, 0
    CmdResult r =
        texconv(p("white.exr") + " --prefilter radiance --face-size 16 --levels 4 " +
                "--format rgba32f -o " + p("env.ktx2") + " --json");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j["roughness"].size(), 4u);
    EXPECT_DOUBLE_EQ(j["roughness"][0].get<double>(), 0.0);
    EXPECT_NEAR(j["roughness"][1].get<double>(), 1.0 / 3, 1e-12);
    EXPECT_DOUBLE_EQ(j["roughness"][3].get<double>(), 1.0);
    const std::string b = slurp(p("env.ktx2"));
    ASSERT_GT(b.size(), 200u);
    EXPECT_EQ(le32(b, 12), 109u);  // VK_FORMAT_R32G32B32A32_SFLOAT
    EXPECT_EQ(le32(b, 20), 16u);   // pixelWidth
    EXPECT_EQ(le32(b, 36), 6u);    // faceCount
    EXPECT_EQ(le32(b, 40), 4u);    // levelCount: 16, 8, 4, 2
    for (size_t l = 0; l < 4; ++l) {
        const uint64_t n = 16 >> l, off = le64(b, 80 + 24 * l), len = le64(b, 88 + 24 * l);
        ASSERT_EQ(len, 6 * n * n * 16) << "level " << l;
        ASSERT_LE(off + len, b.size());
        // White furnace: every texel of every level is (1, 2, 0, 1).
        for (uint64_t t = 0; t < 6 * n * n; ++t) {
            float px[4];
            std::memcpy(px, b.data() + off + 16 * t, 16);
            ASSERT_NEAR(px[0], 1.f, 1e-5f) << "level " << l;
            ASSERT_NEAR(px[1], 2.f, 2e-5f) << "level " << l;
            ASSERT_NEAR(px[3], 1.f, 0.f);
        }
    }
}

// OpenImageIO 2.4 (Debian 12) reads no float DDS at all (legacy FourCC 113/116 or DX10:
// "Unsupported compression type"), so the DDS header is checked field by field here
// and the KTX2 test above checks the texel values.
TEST_F(TexconvTest, PrefilterRadianceDds) {
    write_latlong(p("sky.exr"), 128, smooth);
    CmdResult r = texconv(p("sky.exr") + " --prefilter radiance --face-size 32 " +
                          "--roughness-map filament -o " + p("env.dds") + " --json");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j["levels"].get<int>(), 4);  // default: down to faces of 4
    const double r1 = j["roughness"][1].get<double>();
    EXPECT_NEAR(3 * r1 * (2 - r1), 1.0, 1e-9);  // Filament: lod = (L-1) r (2 - r)
    const std::string b = slurp(p("env.dds"));
    ASSERT_EQ(b.substr(0, 4), "DDS ");
    EXPECT_EQ(le32(b, 12), 32u);          // height
    EXPECT_EQ(le32(b, 16), 32u);          // width
    EXPECT_EQ(le32(b, 28), 4u);           // mipMapCount
    EXPECT_EQ(le32(b, 112), 0xFE00u);     // DDSCAPS2_CUBEMAP | all six faces
    EXPECT_EQ(le32(b, 84), 0x30315844u);  // FourCC "DX10"
    EXPECT_EQ(le32(b, 128), 10u);         // DXGI_FORMAT_R16G16B16A16_FLOAT
    // Header (4 + 124 + 20 bytes), then per face the levels 32, 16, 8, 4 in rgba16f.
    EXPECT_EQ(b.size(), size_t(148 + 6 * (32 * 32 + 16 * 16 + 8 * 8 + 4 * 4) * 8));
}

TEST_F(TexconvTest, PrefilterIrradianceAndSh9) {
    const Dir3 d = texkit::normalize({0.2, 0.9, -0.3});
    write_latlong(p("lin.exr"), 128,
                  [&](Dir3 w) { return 0.6 + 0.3 * (w.x * d.x + w.y * d.y + w.z * d.z); });
    CmdResult r = texconv(p("lin.exr") + " --prefilter irradiance --face-size 8 -o " +
                          p("irr.exr") + " --json");
    ASSERT_EQ(r.code, 0) << r.err;
    for (int f = 0; f < 6; ++f) {
        const Pixels px = read_px(face_name(p("irr"), f));
        ASSERT_EQ(px.w, 8);
        for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x) {
                const Dir3 n = texkit::cube_direction(f, (x + 0.5) / 8, (y + 0.5) / 8);
                const double want = 0.6 + 0.2 * (n.x * d.x + n.y * d.y + n.z * d.z);
                ASSERT_NEAR(px.at(x, y, 0), want, 2e-3) << f;  // half float output
            }
    }
    r = texconv(p("lin.exr") + " --prefilter irradiance -o " + p("irr.ktx2"));
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string b = slurp(p("irr.ktx2"));
    EXPECT_EQ(le32(b, 12), 97u);  // rgba16f by default
    EXPECT_EQ(le32(b, 36), 6u);
    EXPECT_EQ(le32(b, 40), 1u);
    r = texconv(p("lin.exr") + " --prefilter sh9 -o " + p("sh.json"));
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(slurp(p("sh.json")));
    ASSERT_EQ(j["coefficients"].size(), 9u);
    // c_00 = 0.6 * 2 sqrt(pi); c_1m = 0.3 * sqrt(4 pi / 3) * (d.y, d.z, d.x).
    const double k1 = 0.3 * std::sqrt(4 * M_PI / 3);
    EXPECT_NEAR(j["coefficients"][0][0].get<double>(), 0.6 * 2 * std::sqrt(M_PI), 1e-3);
    EXPECT_NEAR(j["coefficients"][1][0].get<double>(), k1 * d.y, 1e-3);
    EXPECT_NEAR(j["coefficients"][2][0].get<double>(), k1 * d.z, 1e-3);
    EXPECT_NEAR(j["coefficients"][3][0].get<double>(), k1 * d.x, 1e-3);
    EXPECT_NEAR(j["coefficients"][3][1].get<double>(), 2 * k1 * d.x, 2e-3);
    for (int i = 4; i < 9; ++i) EXPECT_NEAR(j["coefficients"][i][0].get<double>(), 0, 1e-3);
}

TEST_F(TexconvTest, PrefilterBadInput) {
    write_latlong(p("sky.exr"), 32, smooth);
    const std::string in = p("sky.exr") + " ";
    // Radiance needs a container; a mip chain cannot go to one EXR.
    CmdResult r = texconv(in + "--prefilter radiance -o " + p("r.exr"));
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(texconv(in + "--prefilter specular -o " + p("r.ktx2")).code, 2);
    EXPECT_EQ(texconv(in + "--prefilter radiance --format rgba8 -o " + p("r.ktx2")).code,
              2);
    EXPECT_EQ(
        texconv(in + "--prefilter radiance --roughness-map cmft -o " + p("r.ktx2")).code,
        2);
    EXPECT_EQ(texconv(in + "--prefilter sh9 -o " + p("sh.exr")).code, 2);
    EXPECT_EQ(texconv(in + "--prefilter irradiance -o " + p("irr.png")).code, 2);
    r = texconv(in + "--prefilter radiance --face-size 8 --levels 9 -o " + p("r.ktx2"));
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("levels"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(p("r.ktx2")));
    EXPECT_FALSE(fs::exists(p("r.exr")));
    EXPECT_EQ(texconv(in + "-o " + p("x.exr")).code, 2);  // neither --to nor --prefilter
}

TEST_F(TexconvTest, BrdfLut) {
    const std::string out = p("dfg.exr"), so = p("stdout.txt"), se = p("stderr.txt");
    int st = std::system(
        (std::string(TEXGEN_EXE) + " brdf-lut --size 16 -o " + out + " >" + so + " 2>" + se)
            .c_str());
    ASSERT_EQ(WEXITSTATUS(st), 0) << slurp(se);
    const Pixels px = read_px(out);
    ASSERT_EQ(px.w, 16);
    ASSERT_EQ(px.h, 16);
    ASSERT_EQ(px.c, 2);
    // Smooth surface seen head-on (last column, first row): scale ~1, bias ~0.
    EXPECT_GT(px.at(15, 0, 0), 0.95f);
    EXPECT_LT(px.at(15, 0, 1), 0.01f);
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) EXPECT_LE(px.at(x, y, 0) + px.at(x, y, 1), 1.001f);
    st = std::system(
        (std::string(TEXGEN_EXE) + " brdf-lut -o " + p("dfg.png") + " >" + so + " 2>" + se)
            .c_str());
    EXPECT_EQ(WEXITSTATUS(st), 2);
    EXPECT_FALSE(fs::exists(p("dfg.png")));
}
