// texbench stability and texbench plan end to end: files written and parsed, the
// table's documented verdicts, the plan's JSON figures, and one-line errors with the
// documented exit codes.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "test_util.h"

using namespace texkit_test;

namespace {

const std::string kTexbench = TEXBENCH_EXE;

std::string slurp(const std::string& p) {
    std::ifstream f(p);
    return std::string(std::istreambuf_iterator<char>(f), {});
}

size_t lines(const std::string& s) {
    return count_lines(s);
}

}  // namespace

TEST(TexbenchStability, QuickWritesMarkdownAndJsonWithEveryMethodAndRegime) {
    TempDir d;
    const auto r =
        run(kTexbench + " stability --quick -q --threads 2 -o " + quote(d.file("out")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string md = slurp(d.file("out/stability-table.md"));
    const auto j =
        nlohmann::json::parse(slurp(d.file("out/stability.json")), nullptr, false);
    ASSERT_FALSE(j.is_discarded());
    EXPECT_TRUE(j["quick"].get<bool>());
    std::set<std::string> regimes, methods;
    for (const auto& row : j["rows"]) {
        regimes.insert(row["regime"].get<std::string>());
        methods.insert(row["method"].get<std::string>());
        EXPECT_FALSE(row["breaks"].get<std::string>().empty());
        EXPECT_TRUE(row.contains("texels_per_sample") && row.contains("ns_per_sample"));
    }
    EXPECT_EQ(regimes.size(), 8u);
    for (const char* m : {"nearest", "bilinear", "bicubic", "point", "supersample",
                          "mip-nearest", "trilinear", "aniso", "ripmap", "sat", "ewa",
                          "auto", "bicubic/bspline", "float32 prefix sums"})
        EXPECT_TRUE(methods.count(m)) << m;
    // Spot checks of the documented verdicts through the JSON.
    for (const auto& row : j["rows"]) {
        const std::string g = row["regime"], c = row["case"], m = row["method"];
        const std::string b = row["breaks"];
        if (g == "hdr-spike" && m == "bicubic") {
            EXPECT_EQ(b.rfind("rings", 0), 0u) << b;
        }
        if (g == "hdr-spike" && m == "bicubic/bspline") {
            EXPECT_EQ(b.rfind("ok", 0), 0u) << b;
        }
        if (g == "angle" && c == "89.9 deg" && m == "point") {
            EXPECT_EQ(b.rfind("aliases", 0), 0u) << b;
        }
        if (g == "derivatives") {
            EXPECT_TRUE(row["finite"].get<bool>()) << m << " " << c;
        }
        if (g == "sat-precision" && m == "sat") {
            EXPECT_LT(row["max_error"].get<double>(), 1e-6);
        }
    }
    EXPECT_NE(md.find("texbench stability --quick --markdown docs/stability-table.md"),
              std::string::npos);
    EXPECT_GT(lines(md), j["rows"].size());  // one table line per row plus the summary
}

TEST(TexbenchStability, JsonAndMarkdownFilesAndUsageErrors) {
    TempDir d;
    auto r =
        run(kTexbench + " stability --quick -q --json-file " + quote(d.file("s.json")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto file = nlohmann::json::parse(slurp(d.file("s.json")), nullptr, false);
    EXPECT_FALSE(file.is_discarded());
    // --json is the flag of every other tool: the same table, one object on stdout.
    r = run(kTexbench + " stability --quick --json --threads 2");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto out = nlohmann::json::parse(r.out, nullptr, false);
    ASSERT_FALSE(out.is_discarded()) << r.out;
    EXPECT_EQ(out.value("status", ""), "ok");
    EXPECT_EQ(out["rows"].size(), file["rows"].size());
    // Nothing to write: usage error, one line.
    r = run(kTexbench + " stability --quick");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find("texbench stability: error:"), std::string::npos);
    // Unwritable output: exit 5.
    r = run(kTexbench + " stability --quick -q --markdown /nonexistent-dir/x/t.md");
    EXPECT_EQ(r.exit_code, 5) << r.err;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    r = run(kTexbench + " stability --max-aniso 0.5 --json-file x.json");
    EXPECT_EQ(r.exit_code, 2);
}

TEST(TexbenchPlan, GrazingPlaneJsonReportsLevelsAnisotropyAndAMethodThatMeetsIt) {
    const std::string scene = std::string(TEXKIT_SOURCE_DIR) + "/samples/scenes/plane.json";
    const auto r = run(kTexbench + " plan " + quote(scene) +
                       " --width 128 --height 128 --tolerance 0.02 --json --threads 2");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << r.out;
    EXPECT_EQ(j["reference"], "analytic");
    EXPECT_GT(j["anisotropy"]["p90"].get<double>(), 4);
    EXPECT_GE(j["recommended_max_aniso"].get<double>(),
              j["anisotropy"]["p99"].get<double>());
    ASSERT_TRUE(j["tolerance_met"].get<bool>());
    const std::string rec = j["recommended_method"];
    bool found = false;
    double rec_texels = 0;
    for (const auto& m : j["methods"]) {
        EXPECT_NE(m["method"], "supersample");  // the reference, not a candidate
        if (m["method"] == rec) {
            found = true;
            EXPECT_TRUE(m["meets_tolerance"].get<bool>());
            EXPECT_LE(m["rms_error"].get<double>(), 0.02);
            rec_texels = m["texels_per_pixel"];
        }
    }
    ASSERT_TRUE(found);
    // The cheapest that meets it.
    for (const auto& m : j["methods"]) {
        if (m["meets_tolerance"].get<bool>()) {
            EXPECT_GE(m["texels_per_pixel"].get<double>(), rec_texels) << m["method"];
        }
    }
    // The level histogram covers every hit pixel.
    uint64_t sum = 0;
    for (const auto& c : j["level_histogram"]) sum += c.get<uint64_t>();
    EXPECT_EQ(sum, j["hit_pixels"].get<uint64_t>());
}

TEST(TexbenchPlan, TextOutputAndErrors) {
    const std::string scene = std::string(TEXKIT_SOURCE_DIR) + "/samples/scenes/plane.json";
    auto r = run(kTexbench + " plan " + quote(scene) +
                 " --width 64 --height 64 --methods trilinear,aniso,auto -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("texgen ripmap --max-aniso"), std::string::npos) << r.out;
    // The plan ends with an actionable answer: a method and a texture size.
    EXPECT_NE(r.out.find("answer: use "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("with the texture at "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("trilinear"), std::string::npos);
    r = run(kTexbench + " plan /nonexistent/scene.json");
    EXPECT_EQ(r.exit_code, 3);
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    r = run(kTexbench + " plan " + quote(scene) + " --methods trilinear,bogus");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("unknown method 'bogus'"), std::string::npos) << r.err;
    r = run(kTexbench + " plan " + quote(scene) + " --tolerance -1");
    EXPECT_EQ(r.exit_code, 2);
}
