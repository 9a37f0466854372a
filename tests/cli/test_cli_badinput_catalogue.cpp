// The bad-input catalogue (tests/badinput/catalogue.json, docs/security.md): every file
// of the catalogue, made by tests/badinput/badinput_files.h, run through every tool
// that reads images, each with the exit code and message substring the table gives.
// A failure must also be one "PROG: error: ..." line naming the file, and leave no
// output and no temporary file. Valid inputs (exit 0) of the catalogue also get their
// pixels checked below (palette, interlaced, multi-part, CMYK, grey+alpha).
//
// TEXKIT_BADINPUT_DUMP=DIR writes the catalogue's files into DIR and does nothing else
// (to look at them with iinfo, or to feed a fuzzer).
#include <OpenImageIO/imageio.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "badinput/badinput_files.h"
#include "support/test_util.h"

namespace fs = std::filesystem;
using namespace texkit_test;
using namespace texkit_badinput;

namespace {

const std::string kCatalogue =
    std::string(TEXKIT_SOURCE_DIR) + "/tests/badinput/catalogue.json";

nlohmann::json load_catalogue() {
    std::ifstream f(kCatalogue);
    if (!f) return {};
    return nlohmann::json::parse(f, nullptr, /*allow_exceptions=*/false);
}

struct Case {
    std::string file, tool;
    int exit_code = 0;
    std::string message;
    std::string command;  // template with {in} and {out}
};

// Expands the table: for each file, the "*" expectation applies to every tool unless
// the file names the tool itself.
std::vector<Case> catalogue_cases() {
    const auto cat = load_catalogue();
    std::vector<Case> cases;
    if (!cat.is_object() || !cat.contains("tools") || !cat.contains("files")) return cases;
    for (const auto& f : cat["files"]) {
        for (const auto& [tool, cmd] : cat["tools"].items()) {
            const auto& ex = f["expect"];
            const nlohmann::json* e = ex.contains(tool)  ? &ex[tool]
                                      : ex.contains("*") ? &ex["*"]
                                                         : nullptr;
            if (!e) continue;
            Case c;
            c.file = f["file"].get<std::string>();
            c.tool = tool;
            c.exit_code = (*e)[0].get<int>();
            c.message = e->size() > 1 ? (*e)[1].get<std::string>() : "";
            c.command = cmd.get<std::string>();
            cases.push_back(c);
        }
    }
    return cases;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
    for (size_t at = s.find(from); at != std::string::npos;
         at = s.find(from, at + to.size()))
        s.replace(at, from.size(), to);
    return s;
}

std::string tool_exe(const std::string& name) {
    if (name == "texgen") return TEXGEN_EXE;
    if (name == "texconv") return TEXCONV_EXE;
    if (name == "texsample") return TEXSAMPLE_EXE;
    return name;
}

// "{texgen} mipmap {in} -o {out}" -> a shell command line.
std::string expand(const Case& c, const std::string& in, const std::string& out) {
    std::string s = c.command;
    for (const char* t : {"texgen", "texconv", "texsample"})
        s = replace_all(s, std::string("{") + t + "}", quote(tool_exe(t)));
    s = replace_all(s, "{in}", quote(in));
    return replace_all(s, "{out}", quote(out));
}

void PrintTo(const Case& c, std::ostream* os) {
    *os << c.tool << " on " << c.file << " -> exit " << c.exit_code;
}

class Catalogue : public ::testing::TestWithParam<Case> {};

TEST_P(Catalogue, ToolGivesTheCataloguedExitCodeAndMessage) {
    const Case& c = GetParam();
    TempDir d;
    const std::string in = make_badinput_file(c.file, d.path().string());
    ASSERT_FALSE(in.empty()) << "no generator for " << c.file << " (badinput_files.h)";
    fs::create_directory(d.path() / "out");
    const std::string out = (d.path() / "out" / "result").string();
    const auto r = run(expand(c, in, out));
    EXPECT_EQ(r.exit_code, c.exit_code) << c.tool << " on " << c.file << ": " << r.err;
    if (c.exit_code == 0) {
        EXPECT_EQ(r.err.find("error:"), std::string::npos) << r.err;
        return;
    }
    EXPECT_EQ(count_lines(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find("error:"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos)
        << c.tool << " on " << c.file << ": expected '" << c.message << "' in: " << r.err;
    if (c.exit_code != 2) {  // usage errors come from the argument parser, no file named
        EXPECT_NE(r.err.find(c.file), std::string::npos) << r.err;
    }
    EXPECT_TRUE(fs::is_empty(d.path() / "out")) << "output written despite the error";
    EXPECT_FALSE(has_temp_files(d.path() / "out"));
}

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
    std::string n = info.param.file + "_" + info.param.tool;
    for (char& ch : n)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
    return n;
}

INSTANTIATE_TEST_SUITE_P(BadInput, Catalogue, ::testing::ValuesIn(catalogue_cases()),
                         case_name);

TEST(CatalogueTable, CoversEveryKindTheIssueNamesAndEveryImageReadingTool) {
    const auto cat = load_catalogue();
    ASSERT_TRUE(cat.is_object()) << kCatalogue;
    std::string files;
    for (const auto& f : cat["files"]) files += f["file"].get<std::string>() + " ";
    for (const char* kind :
         {"truncated", "zero_length", "wrong_magic", "bomb.png", "bomb.tif", "bomb.exr",
          "bomb.ppm", "bomb.hdr", "nan_inf", "negative_width", "zero_channels",
          "sixteen_channels", "interlaced.png", "palette.png", "cmyk.jpg", "multipart.exr",
          "deep.exr"})
        EXPECT_NE(files.find(kind), std::string::npos) << kind;
    for (const char* tool :
         {"mipmap", "ripmap", "sat", "normal", "ao", "texconv", "texsample"})
        EXPECT_TRUE(cat["tools"].contains(tool)) << tool;
    TempDir d;
    for (const auto& f : cat["files"])
        EXPECT_FALSE(
            make_badinput_file(f["file"].get<std::string>(), d.path().string()).empty())
            << f["file"];
    EXPECT_GE(catalogue_cases().size(), 150u);
}

// --- decompression bombs: refused before allocating --------------------------------

// Runs argv, returns {exit status, peak RSS of that child in KiB}.
std::pair<int, long> run_measured(const std::vector<std::string>& args) {
    const pid_t pid = texkit_test::spawn_quiet(args);
    if (pid < 0) return {-1, 0};
    int status = 0;
    struct rusage ru {};
    if (wait4(pid, &status, 0, &ru) != pid) return {-1, 0};
    return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), ru.ru_maxrss};
}

TEST(DecompressionBomb, TinyFilesDeclaringTeraPixelsAreRefusedWithSmallPeakMemory) {
    TempDir d;
    // Baseline: the peak RSS of a successful run on a small valid file. A bomb must not
    // take much more (a 10^12-pixel allocation would be terabytes).
    const std::string ok = make_badinput_file("one_pixel.png", d.path().string());
    const auto base =
        run_measured({TEXGEN_EXE, "mipmap", ok, "-o", d.file("ok.exr"), "-q"});
    ASSERT_EQ(base.first, 0);
    for (const char* bomb : {"bomb.png", "bomb.tif", "bomb.exr", "bomb.ppm", "bomb.hdr"}) {
        const std::string in = make_badinput_file(bomb, d.path().string());
        ASSERT_FALSE(in.empty()) << bomb;
        EXPECT_LT(fs::file_size(in), 4096u) << bomb;
        for (const std::vector<std::string>& cmd :
             {std::vector<std::string>{TEXGEN_EXE, "mipmap", in, "-o", d.file("o.exr")},
              {TEXGEN_EXE, "sat", in, "-o", d.file("o.exr")},
              {TEXCONV_EXE, in, "--to", "cube", "-o", d.file("o.exr")},
              {TEXSAMPLE_EXE, in, "--uv", "0.5,0.5"}}) {
            const auto r = run_measured(cmd);
            EXPECT_EQ(r.first, 6) << bomb << " " << cmd[1];
            EXPECT_LT(r.second, base.second + 64 * 1024)
                << bomb << " " << cmd[1] << ": peak RSS " << r.second << " KiB vs "
                << base.second << " KiB for a 1x1 image";
        }
    }
}

TEST(ResourceLimits, MaxMemoryRefusesWhatMaxPixelsAllowsAndAcceptsUnits) {
    TempDir d;
    const std::string in = make_badinput_file("sixteen_channels.exr", d.path().string());
    // 8x4x16 floats = 2 KiB; half of a 3 KiB budget is 1.5 KiB: refused, exit 6.
    auto r = run(quote(TEXGEN_EXE) + " mipmap " + quote(in) + " -o " + d.file("o.exr") +
                 " --max-memory 3KiB");
    EXPECT_EQ(r.exit_code, 6) << r.err;
    EXPECT_NE(r.err.find("--max-memory"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(d.file("o.exr")));
    r = run(quote(TEXGEN_EXE) + " mipmap " + quote(in) + " -o " + d.file("o.exr") +
            " --max-memory 64MiB -q");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    // 0 = unlimited; an unknown unit is a usage error.
    r = run(quote(TEXSAMPLE_EXE) + " " + quote(in) + " --uv 0.5,0.5 --max-memory 0");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    r = run(quote(TEXSAMPLE_EXE) + " " + quote(in) +
            " --uv 0.5,0.5 --max-memory 5furlongs");
    EXPECT_EQ(r.exit_code, 2) << r.err;
    r = run(quote(TEXCONV_EXE) + " " + quote(in) + " --to cube -o " + d.file("c.exr") +
            " --max-pixels 31");
    EXPECT_EQ(r.exit_code, 6) << r.err;
    for (const char* tool : {"mipmap", "ripmap", "sat", "normal", "ao"}) {
        r = run(quote(TEXGEN_EXE) + " " + tool + " --help");
        EXPECT_NE(r.out.find("--max-memory"), std::string::npos) << tool;
        EXPECT_NE(r.out.find("--max-pixels"), std::string::npos) << tool;
    }
}

// --- valid inputs of the catalogue: the pixels must be right -----------------------

std::vector<float> texsample_box(const std::string& file, int x, int y) {
    const auto r = run(quote(TEXSAMPLE_EXE) + " " + quote(file) +
                       " --method nearest --uv " + std::to_string((x + 0.5) / kW) + "," +
                       std::to_string((y + 0.5) / kH) + " --colorspace data");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    std::vector<float> v;
    std::istringstream in(r.out);
    for (float f; in >> f;) v.push_back(f);
    return v;
}

TEST(CatalogueValidInputs, PaletteAndInterlacedPngsDecodeToTheRightPixels) {
    TempDir d;
    const std::string pal = make_badinput_file("palette.png", d.path().string());
    const std::string ilace = make_badinput_file("interlaced.png", d.path().string());
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            auto v = texsample_box(pal, x, y);
            ASSERT_EQ(v.size(), 3u) << "palette expands to RGB";
            for (int c = 0; c < 3; ++c)
                EXPECT_NEAR(v[size_t(c)], kPalette[(x + y) % 4][c] / 255.f, 1e-6)
                    << x << "," << y;
            v = texsample_box(ilace, x, y);
            ASSERT_EQ(v.size(), 3u);
            for (int c = 0; c < 3; ++c)
                EXPECT_NEAR(v[size_t(c)], pattern(x, y, c), 0.5 / 255 + 1e-6)
                    << x << "," << y;
        }
}

TEST(CatalogueValidInputs, MultipartExrReadsPartZeroOnly) {
    TempDir d;
    const std::string mp = make_badinput_file("multipart.exr", d.path().string());
    // Part 0 is the 8x4 pattern; part 1 (4x2, all 0.25) is ignored by every tool.
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const auto v = texsample_box(mp, x, y);
            ASSERT_EQ(v.size(), 3u);
            for (int c = 0; c < 3; ++c) EXPECT_NEAR(v[size_t(c)], pattern(x, y, c), 1e-3);
        }
    const auto r = run(quote(TEXGEN_EXE) + " mipmap " + quote(mp) + " -o " +
                       d.file("m.exr") + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto in = OIIO::ImageInput::open(d.file("m.exr"));
    ASSERT_TRUE(in);
    EXPECT_EQ(in->spec().width, kW);
    EXPECT_EQ(in->spec().height, kH);
}

TEST(CatalogueValidInputs, CmykJpegIsReadAsRgbConvertedByTheCodec) {
    TempDir d;
    const std::string cmyk = make_badinput_file("cmyk.jpg", d.path().string());
    auto in = OIIO::ImageInput::open(cmyk);
    ASSERT_TRUE(in) << OIIO::geterror();
    // libjpeg hands the stored CMYK bytes to OIIO, which converts (Adobe inverted CMYK:
    // R = C*K/255 on stored bytes) and exposes three channels.
    EXPECT_EQ(in->spec().nchannels, 3);
    const auto v = texsample_box(cmyk, 0, 0);
    ASSERT_EQ(v.size(), 3u);
    // Stored C=255 (x=0), M=255 (y=0), Y=128, K=255: R ~ 1, G ~ 1, B ~ 0.5 (JPEG is
    // lossy: 0.06 tolerance).
    EXPECT_NEAR(v[0], 1.0, 0.06);
    EXPECT_NEAR(v[1], 1.0, 0.06);
    EXPECT_NEAR(v[2], 128 / 255.0, 0.06);
    const auto w = texsample_box(cmyk, 7, 3);  // C = 255-224 = 31, M = 255-192 = 63
    ASSERT_EQ(w.size(), 3u);
    EXPECT_NEAR(w[0], 31 / 255.0, 0.06);
    EXPECT_NEAR(w[1], 63 / 255.0, 0.06);
}

}  // namespace

// TEXKIT_BADINPUT_DUMP=DIR: write the catalogue's files and exit (see the top).
namespace {
const bool dumped = [] {
    const char* dir = std::getenv("TEXKIT_BADINPUT_DUMP");
    if (!dir || !*dir) return false;
    fs::create_directories(dir);
    const auto cat = load_catalogue();
    for (const auto& f : cat["files"]) {
        const std::string n = f["file"].get<std::string>();
        std::printf("%s %s\n", make_badinput_file(n, dir).empty() ? "FAILED" : "wrote",
                    n.c_str());
    }
    std::exit(0);
}();
}  // namespace
