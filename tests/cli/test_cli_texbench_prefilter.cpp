// texbench prefilter end to end at a tiny size: one row per method and sample count,
// finite errors that fall as the sample count grows, the files, a lat-long file input,
// and bad input as one line with a non-zero exit. No timing is asserted.
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "support/test_util.h"
#include "texkit/io/io.h"

namespace {

using texkit_test::quote;
using texkit_test::run;
using texkit_test::TempDir;

const std::string kTexbench = TEXBENCH_EXE;
const std::string kSmall =
    " --face-size 16 --levels 3 --samples 4,64,1024 --directions 24 --repeats 1 "
    "--warmup 0 --threads 2";

nlohmann::json read_json(const std::string& text) {
    try {
        return nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
        ADD_FAILURE() << e.what() << " in:\n" << text;
        return nlohmann::json::object();
    }
}

const nlohmann::json* row(const nlohmann::json& j, const std::string& label) {
    for (const auto& r : j["rows"])
        if (r["label"] == label) return &r;
    return nullptr;
}

TEST(TexbenchPrefilter, RowsErrorsAndFilesOnTheBuiltInSky) {
    TempDir dir;
    auto r = run(quote(kTexbench) + " prefilter -o " + quote(dir.file("out")) + kSmall +
                 " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = read_json(r.out);
    EXPECT_EQ(j["rows"].size(), 8u);  // 2 methods x (3 counts + auto)
    EXPECT_EQ(j["roughness"], (nlohmann::json{0.0, 0.5, 1.0}));
    for (const auto& x : j["rows"]) {
        EXPECT_EQ(x["level_error"].size(), 2u) << x.dump();
        EXPECT_TRUE(std::isfinite(x["error"].get<double>())) << x.dump();
        EXPECT_GT(x["error"].get<double>(), 0) << x.dump();
        EXPECT_GE(x["seconds"].get<double>(), x["seconds_min"].get<double>());
    }
    for (const char* method : {"importance", "filtered"}) {
        const auto* few = row(j, std::string(method) + " 4");
        const auto* many = row(j, std::string(method) + " 1024");
        ASSERT_TRUE(few && many) << method;
        EXPECT_GT((*few)["error"].get<double>(), 3 * (*many)["error"].get<double>())
            << method;
        EXPECT_EQ((*many)["level_samples"], (nlohmann::json{1024, 1024}));
    }
    // At 4 samples the filtered lookups read blurred mips instead of aliasing on the sun.
    EXPECT_LT((*row(j, "filtered 4"))["error"].get<double>(),
              (*row(j, "importance 4"))["error"].get<double>());
    int front = 0;
    for (const auto& x : j["rows"]) front += x["pareto"].get<bool>();
    EXPECT_GE(front, 1);
    for (const char* f : {"results.json", "chart.svg", "chart.png", "index.html"})
        EXPECT_TRUE(std::filesystem::exists(dir.file(std::string("out/") + f))) << f;
    EXPECT_EQ(read_json(texkit_test::slurp(dir.file("out/results.json"))), j);
}

TEST(TexbenchPrefilter, AFileInputAndBadInput) {
    TempDir dir;
    // A constant environment: every level is that constant (white furnace), so the
    // errors are rounding only.
    texkit::Image img(64, 32, 3);
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 64; ++x)
            for (int c = 0; c < 3; ++c) img.view().at(x, y, c) = 0.25f * float(c + 1);
    texkit::WriteOptions wo;
    wo.type = texkit::PixelType::Float;
    ASSERT_TRUE(texkit::write_image(dir.file("flat.exr"), img.cview(), wo).ok());
    auto r = run(quote(kTexbench) + " prefilter " + quote(dir.file("flat.exr")) + " -o " +
                 quote(dir.file("out")) + kSmall + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = read_json(r.out);
    EXPECT_EQ(j["input"], dir.file("flat.exr"));
    for (const auto& x : j["rows"]) EXPECT_LT(x["error"].get<double>(), 1e-5) << x.dump();

    auto missing = run(quote(kTexbench) + " prefilter " + quote(dir.file("none.exr")) +
                       " -o " + quote(dir.file("o2")) + kSmall);
    EXPECT_EQ(missing.exit_code, 3) << missing.err;
    EXPECT_EQ(texkit_test::count_lines(missing.err), 1u) << missing.err;
    auto bad = run(quote(kTexbench) + " prefilter -o " + quote(dir.file("o3")) +
                   " --face-size 2 --levels 3");
    EXPECT_EQ(bad.exit_code, 2) << bad.err;
    EXPECT_EQ(texkit_test::count_lines(bad.err), 1u) << bad.err;
    EXPECT_FALSE(std::filesystem::exists(dir.file("o3")));
}

}  // namespace
