// The input/output contract of every tool (docs/conventions.md, "Colour, tags and
// metadata"; issue 15): every level a file declares is present, values in OpenEXR and
// HDR are linear, the colour tag says what the values are, --update works for TIFF,
// and truncated input is refused. Each test here failed on the build before the fix
// (the same commands run against the pre-change tools).
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/test_util.h"
#include "texkit/core/color.h"
#include "texkit/io/io.h"
#include "texkit/jobs/texture.h"

namespace fs = std::filesystem;
using namespace texkit_test;
namespace OIIO = OIIO_NAMESPACE;

namespace {
const std::string kTexgen = TEXGEN_EXE;
const std::string kTexconv = TEXCONV_EXE;
const std::string kSample =
    std::string(TEXKIT_SOURCE_DIR) + "/samples/checker_gradient.png";

RunResult texgen(const std::string& args) {
    return run(quote(kTexgen) + " " + args);
}
RunResult texconv(const std::string& args) {
    return run(quote(kTexconv) + " " + args);
}

// Every mip level the file declares, read through OIIO; false if one fails to read.
bool every_declared_level_reads(const std::string& path, int* declared) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) return false;
    *declared = 0;
    while (in->seek_subimage(0, *declared)) ++*declared;
    for (int l = 0; l < *declared; ++l) {
        const OIIO::ImageSpec s = in->spec(0, l);
        std::vector<float> px(size_t(s.width) * s.height * s.nchannels);
        if (!in->read_image(0, l, 0, s.nchannels, OIIO::TypeDesc::FLOAT, px.data()))
            return false;
    }
    return true;
}

std::string oiio_attribute(const std::string& path, const std::string& name) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) return "<unreadable>";
    return in->spec().get_string_attribute(name);
}

texkit::ImageInfo texkit_info(const std::string& path) {
    auto r = texkit::ImageReader::open(path);
    EXPECT_TRUE(r) << path;
    return r ? r.value()->info() : texkit::ImageInfo{};
}

// A constant 8-bit sRGB image written by OIIO (uint8 code `code` in R, G, B).
void write_constant_png(const std::string& path, int w, int h, int code) {
    texkit::Image img(w, h, 3);
    for (size_t i = 0; i < img.size(); ++i) img.data()[i] = float(code) / 255.f;
    texkit::WriteOptions o;
    o.type = texkit::PixelType::UInt8;
    ASSERT_TRUE(texkit::write_image(path, img.cview(), o).ok()) << path;
}

double mean_of(const std::string& path, int channel) {
    auto img = texkit::read_image(path);
    EXPECT_TRUE(img) << path;
    return img ? image_mean(img->cview(), channel) : -1;
}
}  // namespace

// Defect 1: `--max-levels 3 -o X.exr` wrote an OpenEXR declaring 10 levels and holding
// 3 (exit 0). A mip-mapped OpenEXR holds the whole chain: a shorter one is a usage error;
// TIFF holds exactly the levels asked for; the default chain reads at every level.
TEST(IoContract, EveryDeclaredLevelIsPresentAndMaxLevelsOnExrIsRefused) {
    TempDir d;
    const std::string exr = d.file("m3.exr");
    auto r = texgen("mipmap " + quote(kSample) + " -o " + exr + " --max-levels 3");
    EXPECT_EQ(r.exit_code, 2) << r.err << r.out;
    EXPECT_EQ(count_lines(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find("whole chain"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(exr));

    const std::string tif = d.file("m3.tif");
    r = texgen("mipmap " + quote(kSample) + " -o " + tif + " --max-levels 3 -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    int declared = 0;
    EXPECT_TRUE(every_declared_level_reads(tif, &declared));
    EXPECT_EQ(declared, 3);

    const std::string full = d.file("full.exr");
    ASSERT_EQ(texgen("mipmap " + quote(kSample) + " -o " + full + " -q").exit_code, 0);
    EXPECT_TRUE(every_declared_level_reads(full, &declared));
    EXPECT_EQ(declared, 10);  // 1000x750 -> 1x1

    r = texgen("mipmap " + quote(kSample) + " -o " + d.file("neg.tif") +
               " --max-levels -3");
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_FALSE(fs::exists(d.file("neg.tif")));
}

// Defect 2: texconv wrote sRGB-encoded values into an EXR tagged Linear (8-bit sRGB in).
// EXR and HDR hold linear light: a constant sRGB code 128 becomes 0.2158 there.
TEST(IoContract, TexconvWritesLinearValuesIntoExrAndHdr) {
    TempDir d;
    const std::string sky = d.file("sky.png");
    write_constant_png(sky, 64, 32, 128);
    const double linear = texkit::srgb_to_linear(128.0 / 255.0);  // 0.2158
    auto r = texconv(sky + " --to cube -o " + d.file("cube.exr"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string face = d.file("cube_pz.exr");
    EXPECT_NEAR(mean_of(face, 0), linear, 0.002);
    EXPECT_EQ(oiio_attribute(face, "oiio:ColorSpace"), "Linear");
    EXPECT_EQ(oiio_attribute(face, "texkit:colorspace"), "linear");
    r = texconv(sky + " --to latlong -o " + d.file("sky.hdr"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NEAR(mean_of(d.file("sky.hdr"), 0), linear, 0.004);
    // PNG output keeps the input's encoding: the code comes back.
    r = texconv(sky + " --to cube -o " + d.file("cube.png"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NEAR(mean_of(d.file("cube_pz.png"), 0), 128.0 / 255.0, 0.003);
}

// Defect 3: the colour tag must say what the values are. sRGB into EXR is refused (OIIO
// reads every EXR as linear); linear 8-bit TIFF says so (in its ImageDescription, the
// only place a TIFF keeps it); EXR normal maps are tagged Raw (data), not Linear.
TEST(IoContract, ColourTagsSayWhatTheValuesAre) {
    TempDir d;
    auto r = texgen("mipmap " + quote(kSample) + " --output-colorspace srgb -o " +
                    d.file("s.exr"));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_FALSE(fs::exists(d.file("s.exr")));

    const std::string tif = d.file("lin.tif");
    r = texgen("mipmap " + quote(kSample) + " --output-colorspace linear -o " + tif +
               " -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(oiio_attribute(tif, "ImageDescription").find("oiio:ColorSpace=Linear"),
              std::string::npos);
    const texkit::ImageInfo ti = texkit_info(tif);
    EXPECT_EQ(ti.attribute("texkit:colorspace"), "linear");
    EXPECT_EQ(texkit::default_colorspace(ti), "linear");

    const std::string nrm = d.file("n.exr");
    r = texgen("mipmap " + quote(kSample) + " --normal-map -o " + nrm + " -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(oiio_attribute(nrm, "oiio:ColorSpace"), "Raw");
    EXPECT_EQ(oiio_attribute(nrm, "texkit:colorspace"), "data");
    EXPECT_EQ(texkit::default_colorspace(texkit_info(nrm)), "data");
}

// Defect 4: TIFF outputs carried no texkit:* attribute, so --update never skipped one.
TEST(IoContract, UpdateSkipsAnUpToDateTiff) {
    TempDir d;
    const std::string tif = d.file("u.tif");
    ASSERT_EQ(texgen("mipmap " + quote(kSample) + " -o " + tif + " -q").exit_code, 0);
    EXPECT_FALSE(texkit_info(tif).attribute("texkit:hash").empty());
    const auto t0 = fs::last_write_time(tif);
    auto r = texgen("mipmap " + quote(kSample) + " -o " + tif + " --update --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("up-to-date"), std::string::npos) << r.out;
    EXPECT_EQ(fs::last_write_time(tif), t0);
    r = texgen("mipmap " + quote(kSample) + " -o " + tif +
               " --update --json --filter kaiser");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("\"status\": \"ok\""), std::string::npos) << r.out;
}

// Defect 5: a JPEG cut after its header decoded "successfully" into grey (exit 0).
TEST(IoContract, TruncatedJpegIsExitThreeWithOneLine) {
    TempDir d;
    const std::string jpg = d.file("full.jpg");
    {
        auto img = random_image(512, 256, 3, 7);  // 2:1, a lat-long for texconv
        texkit::WriteOptions o;
        o.type = texkit::PixelType::UInt8;
        ASSERT_TRUE(texkit::write_image(jpg, img.cview(), o).ok());
    }
    std::ifstream f(jpg, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(f)), {});
    ASSERT_GT(bytes.size(), 4000u);
    const std::string cut = d.file("cut.jpg");
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    for (const std::string& cmd :
         {"mipmap " + cut + " -o " + d.file("o.exr"),
          "ripmap " + cut + " -o " + d.file("r.exr"),
          "normal " + cut + " --channel r -o " + d.file("n.png")}) {
        const auto r = texgen(cmd);
        EXPECT_EQ(r.exit_code, 3) << cmd << ": " << r.err;
        EXPECT_EQ(count_lines(r.err), 1u) << r.err;
        EXPECT_NE(r.err.find("cut.jpg"), std::string::npos) << r.err;
    }
    const auto r = texconv(cut + " --to cube -o " + d.file("c.exr"));
    EXPECT_EQ(r.exit_code, 3) << r.err;
    EXPECT_FALSE(fs::exists(d.file("c_px.exr")));
}

// Usage errors: exit 2, one line naming the unknown word and the closest existing one;
// with --json, exactly one JSON object on stdout as for every other outcome.
TEST(IoContract, UsageErrorsNameTheTypoAndPrintOneJsonObject) {
    TempDir d;
    auto r = texgen("mipmop " + quote(kSample) + " -o " + d.file("x.exr"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("unknown subcommand 'mipmop'; did you mean 'mipmap'?"),
              std::string::npos)
        << r.err;
    r = texgen("mipmap " + quote(kSample) + " -o " + d.file("x.exr") + " --filtr box");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(count_lines(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find("unknown option '--filtr'; did you mean '--filter'?"),
              std::string::npos)
        << r.err;
    for (const std::string& cmd :
         {quote(kTexgen) + " mipmap " + quote(kSample) + " -o x.exr --filtr box --json",
          quote(kTexgen) + " mipmop --json", quote(kTexgen) + " normal --json",
          quote(kTexconv) + " --json --bogus 1",
          quote(kTexconv) + " " + quote(kSample) + " -o " + d.file("c.exr") +
              " --to cube --json --face-size -4"}) {
        r = run(cmd);
        EXPECT_EQ(r.exit_code, 2) << cmd << ": " << r.err;
        const auto j = nlohmann::json::parse(r.out, nullptr, false);
        ASSERT_FALSE(j.is_discarded())
            << cmd << ": stdout is not one JSON object: " << r.out;
        EXPECT_EQ(j.value("status", ""), "error") << cmd;
        EXPECT_EQ(j.value("code", ""), "invalid-argument") << cmd;
    }
    // An unknown output extension is a usage error too.
    r = texgen("mipmap " + quote(kSample) + " -o " + d.file("x.unknownext"));
    EXPECT_EQ(r.exit_code, 2) << r.err;
}

// Defect 8: --type auto kept float input as float in texgen mipmap but texconv wrote
// half; --type half into a TIFF stored float while --json said "half".
TEST(IoContract, TheReportedTypeIsTheStoredType) {
    TempDir d;
    const std::string sky = d.file("sky.exr");
    {
        auto img = random_image(64, 32, 3, 3);
        texkit::WriteOptions o;
        o.type = texkit::PixelType::Float;
        ASSERT_TRUE(texkit::write_image(sky, img.cview(), o).ok());
    }
    ASSERT_EQ(texconv(sky + " --to cube -o " + d.file("c.exr") + " -q").exit_code, 0);
    EXPECT_EQ(texkit_info(d.file("c_px.exr")).type, texkit::PixelType::Float);

    const std::string tif = d.file("h.tif");
    auto r = texgen("mipmap " + quote(kSample) + " -o " + tif + " --type half --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j.value("type", ""), std::string(texkit::to_string(texkit_info(tif).type)));
    EXPECT_EQ(j.value("type", ""), "float");
    EXPECT_NE(r.err.find("warning"), std::string::npos) << r.err;
}

// Defect 9: HDR into an 8-bit output clipped silently; now a warning with the count.
TEST(IoContract, HdrIntoEightBitWarnsWithTheClippedCount) {
    TempDir d;
    const std::string hdr = d.file("hot.exr");
    texkit::Image img(8, 8, 3);
    for (size_t i = 0; i < img.size(); ++i) img.data()[i] = 0.5f;
    for (int c = 0; c < 3; ++c) img.at(2, 3, c) = 4.f;  // 3 values over 1
    texkit::WriteOptions o;
    o.type = texkit::PixelType::Float;
    ASSERT_TRUE(texkit::write_image(hdr, img.cview(), o).ok());
    auto r = texgen("mipmap " + hdr + " -o " + d.file("o.tif") + " --type uint8 --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_TRUE(j.contains("warnings"));
    bool found = false;
    for (const auto& w : j["warnings"])
        found |= w.get<std::string>().find("3 values of level 0 are outside [0, 1]") !=
                 std::string::npos;
    EXPECT_TRUE(found) << r.out;
    r = texgen("mipmap " + hdr + " -o " + d.file("o.exr") + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out.find("clipped"), std::string::npos) << r.out;
}

// Defect 10: the cube-face writer staged faces in its own ".texconv-tmp-PID-*" files,
// outside the interrupt registry. Now every face goes through AtomicFile: an
// interrupted run leaves no temporary of either kind.
TEST(IoContract, InterruptedCubeFaceWriteLeavesNoTemporary) {
    TempDir d;
    const std::string sky = d.file("big.exr");
    {
        auto img = random_image(4096, 2048, 3, 5);
        texkit::WriteOptions o;
        o.type = texkit::PixelType::Half;
        o.compression = "none";
        ASSERT_TRUE(texkit::write_image(sky, img.cview(), o).ok());
    }
    auto temporaries = [&] {
        size_t n = 0;
        for (auto& e : fs::directory_iterator(d.path())) {
            const std::string f = e.path().filename().string();
            n += f.find(".texkit-tmp") != std::string::npos ||
                 f.find(".texconv-tmp") != std::string::npos;
        }
        return n;
    };
    const pid_t pid = spawn_quiet({kTexconv, sky, "--to", "cube", "--face-size", "1024",
                                   "--mipmap", "-o", d.file("c.tif"), "--threads", "1"});
    ASSERT_GT(pid, 0);
    // Wait until one face is staged whole and the next is being written (two
    // temporaries), then interrupt.
    bool seen = false;
    int status = 0;
    for (int i = 0; i < 120000 && !seen; ++i) {
        if (waitpid(pid, &status, WNOHANG) == pid) break;
        seen = temporaries() >= 2;
        if (!seen) usleep(1000);
    }
    if (seen) kill(pid, SIGINT);
    if (seen) waitpid(pid, &status, 0);
    if (!seen) GTEST_SKIP() << "texconv finished before a temporary was seen";
    EXPECT_TRUE(WIFSIGNALED(status)) << status;
    EXPECT_EQ(temporaries(), 0u);
    for (int f = 0; f < 6; ++f) {
        static const char* kFace[] = {"px", "nx", "py", "ny", "pz", "nz"};
        EXPECT_FALSE(fs::exists(d.file(std::string("c_") + kFace[f] + ".tif")));
    }
}

// Defect 6, texbench: chart and plan errors printed nothing on stdout with --json.
TEST(IoContract, TexbenchErrorsAreOneJsonObject) {
    TempDir d;
    for (const std::string sub : {"chart", "plan"}) {
        const std::string extra = sub == "chart" ? " -o " + d.file("chart") : "";
        const auto r = run(quote(TEXBENCH_EXE) + " " + sub + " " + d.file("missing.json") +
                           extra + " --json");
        EXPECT_EQ(r.exit_code, 3) << sub << ": " << r.err;
        const auto j = nlohmann::json::parse(r.out, nullptr, false);
        ASSERT_FALSE(j.is_discarded()) << sub << ": " << r.out;
        EXPECT_EQ(j.value("status", ""), "error") << sub;
    }
}

// The input's own metadata (copyright, author, date, description) is carried over, as
// maketx does; a description's texkit tag lines are not (they describe the input).
TEST(IoContract, InputMetadataIsCarriedOver) {
    TempDir d;
    const std::string in = d.file("in.tif");
    {
        auto img = random_image(16, 8, 3, 2);
        texkit::WriteOptions o;
        o.type = texkit::PixelType::UInt8;
        o.attributes = {{"Copyright", "(c) 2026 texkit tests"},
                        {"Artist", "someone"},
                        {"DateTime", "2026:12:16 12:00:00"},
                        {"ImageDescription", "a scanned brick wall"}};
        ASSERT_TRUE(texkit::write_image(in, img.cview(), o).ok());
    }
    for (const std::string& out : {d.file("o.exr"), d.file("o.tif")}) {
        ASSERT_EQ(texgen("mipmap " + in + " -o " + out + " -q").exit_code, 0) << out;
        const texkit::ImageInfo info = texkit_info(out);
        EXPECT_EQ(info.attribute("Copyright"), "(c) 2026 texkit tests") << out;
        EXPECT_EQ(info.attribute("Artist"), "someone") << out;
        EXPECT_EQ(info.attribute("DateTime"), "2026:12:16 12:00:00") << out;
        EXPECT_EQ(info.attribute("ImageDescription").rfind("a scanned brick wall", 0), 0u)
            << out;
    }
    // A texkit TIFF as input: its hash line does not become the output's.
    const std::string again = d.file("again.tif");
    ASSERT_EQ(texgen("mipmap " + d.file("o.tif") + " -o " + again + " -q").exit_code, 0);
    const std::string desc = oiio_attribute(again, "ImageDescription");
    EXPECT_EQ(desc.find("texkit:hash="), desc.rfind("texkit:hash=")) << desc;
    EXPECT_NE(texkit_info(again).attribute("texkit:hash"),
              texkit_info(d.file("o.tif")).attribute("texkit:hash"));
}

// Defect 9, texconv: HDR into an 8-bit output warns with the count of clipped values,
// in texgen mipmap's wording (one shared function, clipped_warning); EXR keeps them.
TEST(IoContract, TexconvWarnsWithTheClippedCountLikeMipmap) {
    TempDir d;
    const std::string hot = d.file("hot.exr");
    {
        texkit::Image img(32, 16, 3);
        for (size_t i = 0; i < img.size(); ++i) img.data()[i] = 2.f;  // linear 2.0
        texkit::WriteOptions o;
        o.type = texkit::PixelType::Float;
        ASSERT_TRUE(texkit::write_image(hot, img.cview(), o).ok());
    }
    auto r = texconv(hot + " --to cube --face-size 4 -o " + d.file("c.png") + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_TRUE(j.contains("warnings")) << r.out;
    // A constant 2.0 stays 2.0 in every texel of the six 4x4 faces: 6 * 16 * 3 values.
    const std::string want =
        "288 values of level 0 are outside [0, 1] and were clipped "
        "to fit uint8 (write .exr, or a half or float output type, to keep them)";
    ASSERT_EQ(j["warnings"].size(), 1u) << r.out;
    EXPECT_EQ(j["warnings"][0].get<std::string>(), want);
    EXPECT_NE(r.err.find("texconv: warning: " + want), std::string::npos) << r.err;
    r = texconv(hot + " --to cube --face-size 4 -o " + d.file("c.exr") + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(nlohmann::json::parse(r.out)["warnings"].empty()) << r.out;
    EXPECT_EQ(r.err.find("clipped"), std::string::npos) << r.err;
}

// --face-size auto-pow2: the automatic size rounded to the nearest power of two (ties
// up); auto (unrounded) stays the default, and docs/envmap.md says both.
TEST(IoContract, FaceSizeAutoPow2RoundsTheAutomaticSize) {
    TempDir d;
    auto face_size = [&](int w, int h, const std::string& flag) {
        const std::string in = d.file("sky" + std::to_string(w) + ".exr");
        if (!fs::exists(in)) {
            texkit::Image img(w, h, 3);
            for (size_t i = 0; i < img.size(); ++i) img.data()[i] = 0.25f;
            texkit::WriteOptions o;
            o.type = texkit::PixelType::Half;
            EXPECT_TRUE(texkit::write_image(in, img.cview(), o).ok());
        }
        // No -o: a dry run that reports the size it would use.
        const auto r = texconv(in + " --to cube --json" + flag);
        EXPECT_EQ(r.exit_code, 0) << r.err;
        return nlohmann::json::parse(r.out).value("size", -1);
    };
    EXPECT_EQ(face_size(1024, 512, ""), 296);  // auto, the default: not rounded
    EXPECT_EQ(face_size(1024, 512, " --face-size auto"), 296);
    EXPECT_EQ(face_size(1024, 512, " --face-size auto-pow2"), 256);
    // Non-power automatic sizes go to the nearer power of two: past the midpoint 384,
    // up (1400 x 700 -> about 405 -> 512).
    const int a = face_size(1400, 700, "");
    const int p = face_size(1400, 700, " --face-size auto-pow2");
    EXPECT_GT(a, 384);
    EXPECT_LT(a, 512);
    EXPECT_EQ(p, 512) << "auto " << a;
    std::ifstream doc(std::string(TEXKIT_SOURCE_DIR) + "/docs/envmap.md");
    const std::string text((std::istreambuf_iterator<char>(doc)), {});
    EXPECT_NE(text.find("`--face-size auto` is the default"), std::string::npos);
    EXPECT_NE(text.find("`--face-size auto-pow2`"), std::string::npos);
}

// maketx's oiio:AverageColor (every channel of level 0 as stored, "v0,v1,...") on
// every output of the one output path, and oiio:ConstantColor for a constant image;
// OIIO reads both back (TIFF: from the ImageDescription, as maketx writes them).
TEST(IoContract, AverageAndConstantColourAsMaketxWritesThem) {
    TempDir d;
    const std::string flat = d.file("flat.png"), two = d.file("two.png");
    write_constant_png(flat, 4, 4, 51);  // 51/255 = 0.2 in every channel
    {
        texkit::Image img(2, 1, 3);  // one black, one white texel: mean 0.5
        for (int c = 0; c < 3; ++c) img.at(1, 0, c) = 1.f;
        texkit::WriteOptions o;
        o.type = texkit::PixelType::UInt8;
        ASSERT_TRUE(texkit::write_image(two, img.cview(), o).ok());
    }
    for (const std::string ext : {".png", ".tif"}) {
        const std::string out = d.file("f" + ext);
        ASSERT_EQ(
            texgen("mipmap " + flat + " -o " + out + " --levels-as-files -q").exit_code, 0);
        const std::string mip0 = texkit::level_file_name(out, 0);
        // Three values (one per channel), each the stored 51/255 (to float precision).
        for (const char* name : {"oiio:ConstantColor", "oiio:AverageColor"}) {
            const std::string list = oiio_attribute(mip0, name);
            std::istringstream in(list);
            std::string v;
            int n = 0;
            for (; std::getline(in, v, ','); ++n)
                EXPECT_NEAR(std::stod(v), 51.0 / 255.0, 1e-6) << name << " " << list;
            EXPECT_EQ(n, 3) << name << " " << list;
        }
        const std::string out2 = d.file("t" + ext);
        ASSERT_EQ(
            texgen("mipmap " + two + " -o " + out2 + " --levels-as-files -q").exit_code, 0);
        const std::string t0 = texkit::level_file_name(out2, 0);
        EXPECT_EQ(oiio_attribute(t0, "oiio:ConstantColor"), "") << t0;
        EXPECT_EQ(oiio_attribute(t0, "oiio:AverageColor"), "0.5,0.5,0.5") << t0;
        // The 1x1 level is one texel: constant by definition.
        EXPECT_FALSE(
            oiio_attribute(texkit::level_file_name(out2, 1), "oiio:ConstantColor").empty());
    }
    // OpenEXR holds linear values: the statistics are of those (sRGB 0.2 -> 0.0331).
    ASSERT_EQ(texgen("mipmap " + flat + " -o " + d.file("f.exr") + " --levels-as-files -q")
                  .exit_code,
              0);
    const std::string avg = oiio_attribute(d.file("f.mip0.exr"), "oiio:AverageColor");
    EXPECT_NEAR(std::stod(avg.substr(0, avg.find(','))), texkit::srgb_to_linear(0.2), 1e-6)
        << avg;
    // The one-file chain (streamed: its header is written before level 0 is read, the
    // statistics are added when the chain is complete): OpenEXR (the Core writer; piz:
    // the C++ writer), TIFF (the streaming writer; lzw and --alpha-coverage: OIIO's
    // tiled writer). AverageColor is the mean of level 0 as read back by OIIO (float
    // storage: float rounding; 8-bit TIFF: the stored codes), ConstantColor only for
    // the constant input.
    const std::string rgba = d.file("rgba.png");
    {
        texkit::Image img(37, 21, 4);
        for (int y = 0; y < 21; ++y)
            for (int x = 0; x < 37; ++x)
                for (int c = 0; c < 4; ++c)
                    img.at(x, y, c) = float((x * 13 + y * 7 + c * 50) % 256) / 255.f;
        texkit::WriteOptions o;
        o.type = texkit::PixelType::UInt8;
        o.alpha_channel = 3;
        ASSERT_TRUE(texkit::write_image(rgba, img.cview(), o).ok());
    }
    for (const std::string args :
         {"-o C.exr --type float", "-o C.exr --type float --compression piz",
          "-o C.exr --type float --alpha-coverage 0.5", "-o C.tif", "-o C.tif --type float",
          "-o C.tif --compression lzw", "-o C.tif --alpha-coverage 0.5"}) {
        const std::string out = d.file(args.substr(3, 5));
        fs::remove(out);
        ASSERT_EQ(texgen("mipmap " + rgba + " " + args.substr(0, 3) + out + args.substr(8) +
                         " -q")
                      .exit_code,
                  0)
            << args;
        const std::string avg = oiio_attribute(out, "oiio:AverageColor");
        EXPECT_EQ(oiio_attribute(out, "oiio:ConstantColor"), "") << args;
        auto level0 = texkit::read_image(out);
        ASSERT_TRUE(level0) << args;
        std::istringstream in(avg);
        std::string v;
        int c = 0;
        for (; std::getline(in, v, ','); ++c) {
            const double m = image_mean(level0->cview(), c);
            EXPECT_NEAR(std::stod(v), m, 1e-6 * std::max(1.0, std::fabs(m)))
                << args << " channel " << c << ": " << avg;
        }
        EXPECT_EQ(c, 4) << args << ": '" << avg << "'";
        // The chain is still whole and every level reads.
        int declared = 0;
        EXPECT_TRUE(every_declared_level_reads(out, &declared)) << args;
        EXPECT_EQ(declared, texkit::mip_level_count(37, 21)) << args;
        ASSERT_EQ(texgen("mipmap " + flat + " " + args.substr(0, 3) + out + args.substr(8) +
                         " -q")
                      .exit_code,
                  0)
            << args;
        EXPECT_NE(oiio_attribute(out, "oiio:ConstantColor"), "") << args;
        EXPECT_EQ(oiio_attribute(out, "oiio:ConstantColor"),
                  oiio_attribute(out, "oiio:AverageColor"))
            << args;
    }
    // texconv's faces go through the same path.
    const std::string sky = d.file("sky.png");
    write_constant_png(sky, 8, 4, 51);
    ASSERT_EQ(
        texconv(sky + " --to cube --face-size 2 -o " + d.file("c.exr") + " -q").exit_code,
        0);
    EXPECT_FALSE(oiio_attribute(d.file("c_px.exr"), "oiio:AverageColor").empty());
}

namespace {

// A w x h image of `channels` channels, every texel `value`, written as `path` (8-bit
// PNG, or float OpenEXR for .exr).
texkit::Image flat_image(int w, int h, std::vector<float> value) {
    texkit::Image img(w, h, int(value.size()));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (size_t c = 0; c < value.size(); ++c) img.at(x, y, int(c)) = value[c];
    return img;
}
void write_test_image(const std::string& path, const texkit::Image& img) {
    texkit::WriteOptions o;
    const bool exr = path.size() > 4 && path.substr(path.size() - 4) == ".exr";
    o.type = exr ? texkit::PixelType::Float : texkit::PixelType::UInt8;
    if (img.channels() == 4) o.alpha_channel = 3;
    ASSERT_TRUE(texkit::write_image(path, img.cview(), o).ok()) << path;
}

struct Shape {
    int width = 0, height = 0, channels = 0, levels = 0;
    std::string names, constant;
};
Shape shape_of(const std::string& path) {
    Shape s;
    auto in = OIIO::ImageInput::open(path);
    if (!in) return s;
    const OIIO::ImageSpec spec = in->spec();
    s.width = spec.width;
    s.height = spec.height;
    s.channels = spec.nchannels;
    for (const auto& n : spec.channelnames) s.names += (s.names.empty() ? "" : ",") + n;
    s.constant = spec.get_string_attribute("oiio:ConstantColor");
    while (in->seek_subimage(0, s.levels)) ++s.levels;
    return s;
}

}  // namespace

// maketx's --constant-color-detect / --opaque-detect / --monochrome-detect (issue 15):
// the same channel counts, sizes and names as maketx on the same tiny inputs, and the
// near misses (one texel a code or an ulp off, alpha 254/255) left alone. "Equal" is
// exact equality of the decoded input values: 8-bit codes, float bits.
TEST(IoContract, DetectionFlagsAsMaketxDoes) {
    TempDir d;
    const float k = 128.f / 255.f, a254 = 254.f / 255.f, off = 129.f / 255.f;
    struct Case {
        std::string name;
        texkit::Image img;
        std::string flags;
        int width, height, channels;  // expected, also maketx's
        std::string names;
    };
    std::vector<Case> cases;
    auto add = [&](std::string name, texkit::Image img, std::string flags, int w, int h,
                   int c, std::string names) {
        cases.push_back(
            {std::move(name), std::move(img), std::move(flags), w, h, c, names});
    };
    // 20 x 12 with 16 x 16 tiles: a constant input becomes min(16, 20) x min(16, 12).
    add("const.png", flat_image(20, 12, {0.2f, 0.4f, k, 1.f}), "--constant-color-detect",
        16, 12, 4, "R,G,B,A");
    texkit::Image near = flat_image(20, 12, {0.2f, 0.4f, k, 1.f});
    near.at(19, 11, 2) = off;  // one texel one code off
    add("near.png", texkit::Image::copy_of(near.cview()), "--constant-color-detect", 20, 12,
        4, "R,G,B,A");
    add("opaque.png", flat_image(20, 12, {0.2f, 0.4f, k, 1.f}), "--opaque-detect", 20, 12,
        3, "R,G,B");
    texkit::Image semi = flat_image(20, 12, {0.2f, 0.4f, k, 1.f});
    semi.at(5, 5, 3) = a254;
    add("semi.png", texkit::Image::copy_of(semi.cview()), "--opaque-detect", 20, 12, 4,
        "R,G,B,A");
    texkit::Image grey(20, 12, 3);
    for (int y = 0; y < 12; ++y)
        for (int x = 0; x < 20; ++x)
            for (int c = 0; c < 3; ++c) grey.at(x, y, c) = float((x * 7 + y) % 256) / 255.f;
    add("grey.png", texkit::Image::copy_of(grey.cview()), "--monochrome-detect", 20, 12, 1,
        "Y");
    texkit::Image tint = texkit::Image::copy_of(grey.cview());
    tint.at(0, 0, 1) += 1.f / 255.f;
    add("tint.png", texkit::Image::copy_of(tint.cview()), "--monochrome-detect", 20, 12, 3,
        "R,G,B");
    // Grey with alpha is not monochrome (maketx: RGB only) until the alpha is dropped.
    texkit::Image ga = flat_image(20, 12, {k, k, k, 1.f});
    for (int x = 0; x < 20; ++x)
        for (int c = 0; c < 3; ++c) ga.at(x, 3, c) = float(x) / 255.f;
    add("ga.png", texkit::Image::copy_of(ga.cview()), "--monochrome-detect", 20, 12, 4,
        "R,G,B,A");
    add("ga2.png", texkit::Image::copy_of(ga.cview()),
        "--opaque-detect --monochrome-detect", 20, 12, 1, "Y");
    // Float input: bits decide. An ulp off is not constant; alpha one ulp under 1 stays.
    add("fconst.exr", flat_image(20, 12, {0.3f, 0.7f, 2.5f, 1.f}),
        "--constant-color-detect --opaque-detect", 16, 12, 3, "R,G,B");
    texkit::Image fnear = flat_image(20, 12, {0.3f, 0.7f, 2.5f, 1.f});
    fnear.at(7, 2, 0) = std::nextafter(0.3f, 1.f);
    fnear.at(7, 2, 3) = std::nextafter(1.f, 0.f);
    add("fnear.exr", texkit::Image::copy_of(fnear.cview()),
        "--constant-color-detect --opaque-detect", 20, 12, 4, "R,G,B,A");
    const bool maketx = have_program("maketx");
    for (const Case& c : cases) {
        const std::string in = d.file(c.name);
        write_test_image(in, c.img);
        for (const std::string ext : {".exr", ".tif"}) {
            const std::string out = d.file(c.name + ext);
            const RunResult r =
                texgen("mipmap " + in + " -o " + out + " --tile 16 -q " + c.flags);
            ASSERT_EQ(r.exit_code, 0) << c.name << ": " << r.err;
            const Shape s = shape_of(out);
            EXPECT_EQ(s.width, c.width) << c.name << ext;
            EXPECT_EQ(s.height, c.height) << c.name << ext;
            EXPECT_EQ(s.channels, c.channels) << c.name << ext;
            EXPECT_EQ(s.names, c.names) << c.name << ext;
            EXPECT_EQ(s.levels, texkit::mip_level_count(c.width, c.height)) << c.name;
            if (!maketx || ext != ".exr") continue;
            const std::string mx = d.file(c.name + ".maketx.exr");
            ASSERT_EQ(
                run("maketx --tile 16 16 " + c.flags + " " + in + " -o " + mx).exit_code,
                0);
            const Shape m = shape_of(mx);
            EXPECT_EQ(m.width, s.width) << c.name << " maketx";
            EXPECT_EQ(m.height, s.height) << c.name << " maketx";
            EXPECT_EQ(m.channels, s.channels) << c.name << " maketx";
            EXPECT_EQ(m.names, s.names) << c.name << " maketx";
            EXPECT_EQ(m.constant.empty(), s.constant.empty()) << c.name << " maketx";
        }
    }
    // The constant texture holds the value at every level (float in, float out).
    auto lv = texkit::read_image(d.file("fconst.exr.exr"), nullptr, {}, 0, 4);
    ASSERT_TRUE(lv) << lv.error().message;
    EXPECT_EQ(lv->width(), 1);
    EXPECT_FLOAT_EQ(lv->at(0, 0, 2), 2.5f);
    // The JSON report says what was found; KTX2 and normal maps refuse what does not apply.
    const RunResult j = texgen("mipmap " + d.file("ga2.png") + " -o " + d.file("j.exr") +
                               " --opaque-detect --monochrome-detect --json");
    ASSERT_EQ(j.exit_code, 0) << j.err;
    const auto report = nlohmann::json::parse(j.out);
    EXPECT_EQ(report["detected"]["opaque"], true);
    EXPECT_EQ(report["detected"]["monochrome"], true);
    EXPECT_EQ(report["detected"]["constant_color"], false);
    const RunResult k2 = texgen("mipmap " + d.file("opaque.png") + " -o " +
                                d.file("o.ktx2") + " --opaque-detect -q");
    EXPECT_EQ(k2.exit_code, 2);
    EXPECT_NE(k2.err.find("--opaque-detect"), std::string::npos) << k2.err;
    EXPECT_FALSE(fs::exists(d.file("o.ktx2")));
    EXPECT_EQ(texgen("mipmap " + d.file("grey.png") + " -o " + d.file("n.exr") +
                     " --normal-map --monochrome-detect -q")
                  .exit_code,
              2);
}
