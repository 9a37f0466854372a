// texbench encode end to end on a tiny image with the peers disabled: the rows (every
// format x effort for texkit, every peer skipped with its reason), finite errors
// ordered as the formats' bits say (BC7 >= BC1, ASTC 4x4 >= 8x8), the files, and bad
// input as one line with exit 2. No timing is asserted.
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

// A 24x20 RGB image of texel(x, y, channel) written as `name` in `type`.
template <class F>
std::string write_rgb(const TempDir& d, const char* name, texkit::PixelType type, F texel) {
    texkit::Image img(24, 20, 3);
    for (int y = 0; y < 20; ++y)
        for (int x = 0; x < 24; ++x)
            for (int k = 0; k < 3; ++k)
                img.view().at(x, y, k) = texel(float(x), float(y), k);
    texkit::WriteOptions wo;
    wo.type = type;
    const std::string p = d.file(name);
    EXPECT_TRUE(texkit::write_image(p, img.cview(), wo).ok());
    return p;
}

std::string write_photo(const TempDir& d) {
    return write_rgb(d, "photo.png", texkit::PixelType::UInt8, [](float x, float y, int k) {
        return 0.5f + 0.3f * std::sin(0.3f * x + 0.2f * y + float(k)) +
               0.15f * std::sin(2.1f * x * float(k + 1) + 1.3f * y);
    });
}

TEST(CliTexbenchEncode, RowsErrorsAndFilesWithPeersDisabled) {
    TempDir d;
    const std::string in = write_photo(d);
    const std::string out = d.file("enc");
    const auto r = run(kTexbench + " encode " + quote(in) + " -o " + quote(out) +
                       " --formats bc1,bc7,astc-4x4,astc-8x8 --efforts fast,normal "
                       "--no-peers --threads 2 --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    std::map<std::string, double> psnr;  // "format effort" -> PSNR
    size_t texkit_rows = 0, peer_rows = 0;
    for (const auto& row : j["rows"]) {
        if (row["encoder"] == "texkit") {
            ++texkit_rows;
            ASSERT_FALSE(row.contains("skipped")) << row.dump();
            const double p = row["psnr"].get<double>(), rmse = row["rmse"].get<double>();
            EXPECT_TRUE(std::isfinite(p) && p > 15.0 && p < 80.0) << row.dump();
            EXPECT_TRUE(rmse > 0.0 && rmse < 40.0) << row.dump();
            EXPECT_NEAR(p, 20.0 * std::log10(255.0 / rmse), 1e-6);
            EXPECT_GE(row["ms_per_megapixel"].get<double>(), 0.0);
            psnr[row["format"].get<std::string>() + " " +
                 row["effort"].get<std::string>()] = p;
        } else {
            ++peer_rows;
            EXPECT_EQ(row["skipped"], "peers disabled") << row.dump();
        }
    }
    EXPECT_EQ(texkit_rows, 8u);
    EXPECT_EQ(peer_rows, 5u);  // rgbcx -L8, -L18, bc7enc, nvcompress, astcenc
    for (const std::string e : {"fast", "normal"}) {
        EXPECT_GE(psnr["bc7 " + e], psnr["bc1 " + e]) << e;
        EXPECT_GE(psnr["astc-4x4 " + e], psnr["astc-8x8 " + e]) << e;
    }
    EXPECT_GE(psnr["bc1 normal"], psnr["bc1 fast"] - 0.05);
    // The files: the page, the JSON, the chart per image.
    for (const char* f :
         {"index.html", "results.json", "photo/chart.svg", "photo/chart.png"})
        EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
    EXPECT_FALSE(std::filesystem::exists(out + "/peer_input0.png"));
}

// A float EXR with values up to ~8 (an HDR gradient with detail).
std::string write_hdr(const TempDir& d) {
    return write_rgb(d, "sky.exr", texkit::PixelType::Float, [](float x, float y, int k) {
        return std::exp2(3.0f * std::sin(0.25f * x + 0.4f * y * float(k + 1))) +
               0.2f * float(k);
    });
}

TEST(CliTexbenchEncode, HdrImagesInTheHdrFormatsWithATonemappedError) {
    TempDir d;
    const std::string in = write_hdr(d);
    const auto r = run(kTexbench + " encode " + quote(in) + " -o " + quote(d.file("h")) +
                       " --efforts fast --no-peers --threads 2 --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["hdr"], true);
    std::map<std::string, double> psnr;
    size_t peer_rows = 0;
    for (const auto& row : j["rows"]) {
        if (row["encoder"] != "texkit") {
            ++peer_rows;
            EXPECT_EQ(row["format"], "astc-4x4-hdr") << row.dump();
            EXPECT_EQ(row["skipped"], "peers disabled") << row.dump();
            continue;
        }
        // Tone-mapped x/(1+x): RMSE in those units, PSNR against a peak of 1.
        const double p = row["psnr"].get<double>(), rmse = row["rmse"].get<double>();
        EXPECT_TRUE(std::isfinite(p) && p > 15.0 && p < 90.0) << row.dump();
        EXPECT_TRUE(rmse > 0.0 && rmse < 0.2) << row.dump();
        EXPECT_NEAR(p, 20.0 * std::log10(1.0 / rmse), 1e-6);
        psnr[row["format"].get<std::string>()] = p;
    }
    EXPECT_EQ(peer_rows, 1u);  // astcenc -ch (NVTT 2.0.8 has no BC6H)
    ASSERT_EQ(psnr.size(), 5u);
    for (const char* f : {"bc6h", "bc6h-signed", "astc-4x4-hdr", "astc-6x6-hdr"})
        EXPECT_TRUE(psnr.count(f)) << f;
    // 8 bits per texel beat 2.
    EXPECT_GE(psnr["astc-4x4-hdr"], psnr["astc-8x8-hdr"]);
    EXPECT_GE(psnr["bc6h"], psnr["astc-8x8-hdr"]);
    // LDR formats do not measure an HDR image: a usage error, nothing created.
    const auto bad = run(kTexbench + " encode " + quote(in) + " -o " + quote(d.file("x")) +
                         " --formats bc7 --no-peers");
    EXPECT_EQ(bad.exit_code, 2) << bad.err;
    EXPECT_EQ(texkit_test::count_lines(bad.err), 1u) << bad.err;
    EXPECT_FALSE(std::filesystem::exists(d.file("x")));
}

TEST(CliTexbenchEncode, BadInputIsOneLineAndExit2) {
    TempDir d;
    const std::string in = write_photo(d);
    for (const std::string args :
         {" --formats bc9", " --formats bc6h", " --efforts slow"}) {
        const auto r = run(kTexbench + " encode " + quote(in) + " -o " +
                           quote(d.file("x")) + " --no-peers" + args);
        EXPECT_EQ(r.exit_code, 2) << args << r.err;
        EXPECT_EQ(texkit_test::count_lines(r.err), 1u) << r.err;
    }
    const auto r = run(kTexbench + " encode " + quote(d.file("missing.png")) + " -o " +
                       quote(d.file("y")) + " --no-peers");
    EXPECT_NE(r.exit_code, 0);
    EXPECT_EQ(texkit_test::count_lines(r.err), 1u) << r.err;
    EXPECT_FALSE(std::filesystem::exists(d.file("x")));
    EXPECT_FALSE(std::filesystem::exists(d.file("y")));
}

}  // namespace
