// texsample, texgen ripmap and texgen sat end to end: outputs read back, box averages
// against brute force, query files, and the bad-input suite.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/test_util.h"
#include "texkit/io/io.h"
#include "texkit/jobs/texture_files.h"

using namespace texkit_test;

namespace {
const std::string kTexgen = TEXGEN_EXE;
const std::string kTexsample = TEXSAMPLE_EXE;

RunResult texgen(const std::string& a) {
    return run(quote(kTexgen) + " " + a);
}
RunResult texsample(const std::string& a) {
    return run(quote(kTexsample) + " " + a);
}

std::vector<double> numbers(const std::string& line) {
    std::istringstream in(line);
    std::vector<double> v;
    double d;
    while (in >> d) v.push_back(d);
    return v;
}

// A 50 x 30 RGB float EXR with random values in [0, 4).
texkit::Image write_input(const std::string& path) {
    texkit::Image img = random_image(50, 30, 3, 17, 0.f, 4.f);
    texkit::WriteOptions o;
    o.type = texkit::PixelType::Float;
    EXPECT_TRUE(texkit::write_image(path, img.cview(), o).ok());
    return img;
}

double box_mean(const texkit::Image& img, int x0, int y0, int x1, int y1, int c) {
    double s = 0;
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) s += img.at(x, y, c);
    return s / ((x1 - x0) * (y1 - y0));
}

class TexsampleCli : public ::testing::Test {
protected:
    void SetUp() override {
        in = tmp.file("in.exr");
        img = write_input(in);
    }
    TempDir tmp;
    std::string in;
    texkit::Image img;
};

}  // namespace

TEST_F(TexsampleCli, SatBoxEqualsBruteForce) {
    const std::string sat = tmp.file("in.sat.exr");
    auto r = texgen("sat " + quote(in) + " -o " + quote(sat) + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["size"][0], 50);
    EXPECT_EQ(j["channels"], 3);
    for (auto box : {std::array{0, 0, 50, 30}, std::array{49, 29, 50, 30},
                     std::array{3, 7, 41, 22}, std::array{16, 16, 17, 32 - 2}}) {
        const std::string b = std::to_string(box[0]) + "," + std::to_string(box[1]) + "," +
                              std::to_string(box[2]) + "," + std::to_string(box[3]);
        auto s = texsample(quote(sat) + " --box " + b);
        ASSERT_EQ(s.exit_code, 0) << s.err;
        const auto v = numbers(s.out);
        ASSERT_EQ(v.size(), 3u);
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(v[size_t(c)], box_mean(img, box[0], box[1], box[2], box[3], c),
                        4e-6)
                << b;
    }
    auto js = texsample(quote(sat) + " --box 1,2,3,4 --json");
    ASSERT_EQ(js.exit_code, 0);
    auto jj = nlohmann::json::parse(js.out);
    EXPECT_EQ(jj["source"], "sat");
    EXPECT_TRUE(jj["exact"].get<bool>());
    // A box outside the image: usage error naming the file.
    auto bad = texsample(quote(sat) + " --box 0,0,51,30");
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_NE(bad.err.find("outside"), std::string::npos) << bad.err;
    EXPECT_EQ(count_lines(bad.err), 1u);
    EXPECT_EQ(texsample(quote(sat) + " --box 0,0,5").exit_code, 2);
    EXPECT_EQ(texsample(quote(sat) + " --box 0,0,5.5,3").exit_code, 2);
}

TEST_F(TexsampleCli, RipmapFileAndBox) {
    const std::string rip = tmp.file("in.rip.exr");
    auto r = texgen("ripmap " + quote(in) + " -o " + quote(rip) + " --type float --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["levels"][0], 6);  // 50 25 12 6 3 1
    EXPECT_EQ(j["levels"][1], 5);  // 30 15 7 3 1
    EXPECT_EQ(j["levels_kept"], 30);
    // Level 0 box of 1 texel is exact; 2x2 aligned is exact (box filter, even sizes).
    auto s = texsample(quote(rip) + " --box 10,6,12,8 --json");
    ASSERT_EQ(s.exit_code, 0) << s.err;
    auto jj = nlohmann::json::parse(s.out);
    EXPECT_EQ(jj["source"], "ripmap");
    EXPECT_EQ(jj["level"][0], 1);
    for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(jj["value"][c].get<double>(), box_mean(img, 10, 6, 12, 8, c), 1e-5);
    // --max-aniso 2 keeps fewer levels; the band is readable.
    auto r2 = texgen("ripmap " + quote(in) + " -o " + quote(tmp.file("r2.exr")) +
                     " --max-aniso 2 --json");
    ASSERT_EQ(r2.exit_code, 0) << r2.err;
    EXPECT_LT(nlohmann::json::parse(r2.out)["levels_kept"].get<int>(), 30);
    auto rr = texkit::read_ripmap_exr(tmp.file("r2.exr"));
    ASSERT_TRUE(rr.ok());
    EXPECT_TRUE(rr->has_level(1, 0));
    EXPECT_FALSE(rr->has_level(3, 0));
    // Sampling a rip-map file with the ripmap method.
    auto q =
        texsample(quote(rip) + " --uv 0.5,0.5 --dx 0.08,0 --dy 0,0.02 --method ripmap");
    EXPECT_EQ(q.exit_code, 0) << q.err;
    EXPECT_EQ(numbers(q.out).size(), 3u);
}

TEST_F(TexsampleCli, MethodsOnAPlainImage) {
    // One method per structure the tool builds in memory (level 0, mip chain, rip-map,
    // SAT); the unit tests cover every method.
    for (const char* m : {"bicubic", "trilinear", "ripmap", "sat", "ewa"}) {
        auto r = texsample(quote(in) + " --uv 0.41,0.63 --dx 0.03,0.01 --dy -0.004,0.02 " +
                           "--method " + m + " --json");
        ASSERT_EQ(r.exit_code, 0) << m << ": " << r.err;
        auto j = nlohmann::json::parse(r.out);
        EXPECT_EQ(j["method"], m);
        ASSERT_EQ(j["value"].size(), 3u);
        for (int c = 0; c < 3; ++c) {
            const double v = j["value"][c].get<double>();
            EXPECT_GE(v, -0.5) << m;  // bicubic may ring a little below 0
            EXPECT_LE(v, 4.5) << m;
        }
        EXPECT_GT(j["texels_read"].get<int>(), 0);
    }
    // Nearest at a texel centre returns that texel.
    auto n = texsample(quote(in) + " --uv " + std::to_string(7.5 / 50) + "," +
                       std::to_string(3.5 / 30) + " --method nearest");
    const auto v = numbers(n.out);
    ASSERT_EQ(v.size(), 3u);
    EXPECT_NEAR(v[1], img.at(7, 3, 1), 1e-6);
}

TEST_F(TexsampleCli, QueriesFromFileAndStdin) {
    const std::string q = tmp.file("q.txt");
    {
        std::ofstream f(q);
        f << "# u v [dudx dvdx dudy dvdy]\n0.1 0.2\n\n0.5,0.5,0.01,0,0,0.01\n0.9 0.9 0 0 0 "
             "0\n";
    }
    auto r = texsample(quote(in) + " --queries " + quote(q) + " --method trilinear");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(count_lines(r.out), 3u);
    auto s = run("( cat " + quote(q) + " | " + quote(kTexsample) + " " + quote(in) +
                 " --queries - --json )");
    ASSERT_EQ(s.exit_code, 0) << s.err;
    EXPECT_EQ(count_lines(s.out), 3u);
    std::istringstream lines(s.out);
    std::string line;
    std::getline(lines, line);
    EXPECT_NEAR(nlohmann::json::parse(line)["u"].get<double>(), 0.1, 1e-12);
    // Malformed line 3: an error with the line number, nothing on stdout.
    {
        std::ofstream f(q);
        f << "0.1 0.2\n0.3 0.4\n0.5 zebra\n0.6 0.6\n";
    }
    auto bad = texsample(quote(in) + " --queries " + quote(q));
    EXPECT_EQ(bad.exit_code, 3);
    EXPECT_NE(bad.err.find("q.txt:3:"), std::string::npos) << bad.err;
    EXPECT_EQ(count_lines(bad.err), 1u);
    EXPECT_TRUE(bad.out.empty());
    {
        std::ofstream f(q);
        f << "0.1 0.2 0.3\n";  // 3 numbers
    }
    EXPECT_EQ(texsample(quote(in) + " --queries " + quote(q)).exit_code, 3);
    EXPECT_EQ(texsample(quote(in) + " --queries " + quote(tmp.file("none.txt"))).exit_code,
              3);
}

TEST_F(TexsampleCli, BadInput) {
    // --box on a plain image: not a SAT or rip-map.
    auto b = texsample(quote(in) + " --box 0,0,2,2");
    EXPECT_EQ(b.exit_code, 3);
    EXPECT_NE(b.err.find("summed-area table or a rip-map"), std::string::npos) << b.err;
    EXPECT_NE(b.err.find("in.exr"), std::string::npos);
    EXPECT_EQ(count_lines(b.err), 1u);
    // Unknown method, malformed --uv, no query at all, two queries at once.
    EXPECT_EQ(texsample(quote(in) + " --uv 0.5,0.5 --method blurry").exit_code, 2);
    EXPECT_EQ(texsample(quote(in) + " --uv 0.5").exit_code, 2);
    EXPECT_EQ(texsample(quote(in) + " --uv 0.5,x").exit_code, 2);
    EXPECT_EQ(texsample(quote(in)).exit_code, 2);
    EXPECT_EQ(texsample(quote(in) + " --uv 0.5,0.5 --box 0,0,1,1").exit_code, 2);
    // Missing, empty and corrupt files.
    auto m = texsample(quote(tmp.file("nope.exr")) + " --uv 0.5,0.5");
    EXPECT_EQ(m.exit_code, 3);
    EXPECT_NE(m.err.find("nope.exr"), std::string::npos);
    { std::ofstream f(tmp.file("empty.exr")); }
    EXPECT_EQ(texsample(quote(tmp.file("empty.exr")) + " --uv 0.5,0.5").exit_code, 3);
    {
        std::ofstream f(tmp.file("junk.png"), std::ios::binary);
        f << "\x89PNG\r\n\x1a\n not really";
    }
    EXPECT_EQ(texsample(quote(tmp.file("junk.png")) + " --uv 0.5,0.5").exit_code, 3);
    // Non-finite derivatives on the command line are fine (documented, finite output).
    auto nan = texsample(quote(in) + " --uv 0.5,0.5 --dx nan,0 --dy inf,0 --method ewa");
    EXPECT_EQ(nan.exit_code, 0) << nan.err;
    for (double v : numbers(nan.out)) EXPECT_TRUE(std::isfinite(v));
}

TEST_F(TexsampleCli, TexgenBadInputNeverClobbers) {
    // Output equal to input: refused, input intact.
    const auto before = texkit::read_image(in);
    auto r = texgen("ripmap " + quote(in) + " -o " + quote(in));
    EXPECT_NE(r.exit_code, 0);
    EXPECT_EQ(count_lines(r.err), 1u);
    auto after = texkit::read_image(in);
    ASSERT_TRUE(after.ok());
    EXPECT_EQ(after->at(3, 3, 1), before->at(3, 3, 1));
    // Output directory missing.
    EXPECT_EQ(
        texgen("sat " + quote(in) + " -o " + quote(tmp.file("no/dir/x.exr"))).exit_code, 5);
    // Bad options.
    EXPECT_EQ(
        texgen("ripmap " + quote(in) + " -o " + quote(tmp.file("o.exr")) + " --type uint8")
            .exit_code,
        2);
    EXPECT_EQ(
        texgen("ripmap " + quote(in) + " -o " + quote(tmp.file("o.exr")) + " --filter nope")
            .exit_code,
        2);
    EXPECT_FALSE(std::filesystem::exists(tmp.file("o.exr")));
    // NaN texels are refused (exit 4) with a count and position, or repaired.
    texkit::Image nanimg = random_image(8, 8, 1, 1);
    nanimg.at(2, 5, 0) = std::nanf("");
    texkit::WriteOptions o;
    o.type = texkit::PixelType::Float;
    ASSERT_TRUE(texkit::write_image(tmp.file("nan.exr"), nanimg.cview(), o).ok());
    auto n =
        texgen("sat " + quote(tmp.file("nan.exr")) + " -o " + quote(tmp.file("s.exr")));
    EXPECT_EQ(n.exit_code, 4);
    EXPECT_NE(n.err.find("x=2 y=5"), std::string::npos) << n.err;
    EXPECT_FALSE(std::filesystem::exists(tmp.file("s.exr")));
    EXPECT_EQ(texgen("sat " + quote(tmp.file("nan.exr")) + " -o " +
                     quote(tmp.file("s.exr")) + " --nan black")
                  .exit_code,
              0);
    EXPECT_EQ(
        texgen("ripmap " + quote(tmp.file("nan.exr")) + " -o " + quote(tmp.file("r.exr")))
            .exit_code,
        4);
    // Corrupt input.
    {
        std::ofstream f(tmp.file("bad.exr"), std::ios::binary);
        f << "v/1\x01 truncated";
    }
    EXPECT_EQ(
        texgen("sat " + quote(tmp.file("bad.exr")) + " -o " + quote(tmp.file("b.exr")))
            .exit_code,
        3);
}
