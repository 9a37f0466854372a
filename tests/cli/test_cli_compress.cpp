// texgen mipmap / texconv with block formats end to end: --report and --json give a
// PSNR per level, the KTX2 files are read by an independent reader (ktx-parse, npm,
// installed into the build tree on first use; skipped when node/npm or the network is
// missing), and bad requests fail with one line, exit 2 and no file.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support/ktx_parse_util.h"
#include "support/test_util.h"
#include "texkit/compress/compress.h"
#include "texkit/io/io.h"

namespace {

using texkit_test::quote;
using texkit_test::run;
using texkit_test::TempDir;

const std::string kTexgen = TEXGEN_EXE;
const std::string kTexconv = TEXCONV_EXE;
const std::string kNpmDir = TEXKIT_NPM_DIR;

// A smooth RGB(A) image: a photograph-like gradient with a little texture.
texkit::Image smooth_image(int w, int h, int c) {
    texkit::Image img(w, h, c);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int k = 0; k < c; ++k)
                img.view().at(x, y, k) =
                    0.5f + 0.4f * std::sin(0.11f * float(x) + 0.07f * float(y) + float(k));
    return img;
}

std::string write_png(const TempDir& d, const std::string& name, const texkit::Image& img) {
    texkit::WriteOptions wo;
    wo.type = texkit::PixelType::UInt8;
    if (img.channels() == 4) wo.alpha_channel = 3;
    const std::string p = d.file(name);
    EXPECT_TRUE(texkit::write_image(p, img.cview(), wo).ok());
    return p;
}

TEST(CliCompress, ReportAndJsonGiveAnErrorPerLevel) {
    TempDir d;
    const std::string in = write_png(d, "in.png", smooth_image(64, 32, 3));
    auto r = run(kTexgen + " mipmap " + quote(in) + " -o " + quote(d.file("a.dds")) +
                 " --format bc1 --report");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(texkit_test::count_lines(r.out), 7u + 1u);  // 7 levels + the summary line
    EXPECT_NE(r.out.find("level 0: PSNR "), std::string::npos) << r.out;
    r = run(kTexgen + " mipmap " + quote(in) + " -o " + quote(d.file("a.ktx2")) +
            " --format bc1-srgb --effort max --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["container_format"], "bc1-srgb");
    EXPECT_EQ(j["effort"], "max");
    ASSERT_EQ(j["level_errors"].size(), 7u);
    // A smooth gradient compresses well: level 0 above 35 dB, no texel off by > 24.
    EXPECT_GT(j["level_errors"][0]["psnr"].get<double>(), 35.0);
    EXPECT_LE(j["level_errors"][0]["max_error"].get<double>(), 24.0);
}

TEST(CliCompress, NormalMapBc5ReportsAngles) {
    TempDir d;
    texkit::Image n(32, 32, 3);
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            const float nx = 0.3f * std::sin(0.2f * float(x)),
                        ny = 0.3f * std::cos(0.3f * float(y));
            const float nz = std::sqrt(1.f - nx * nx - ny * ny);
            n.view().at(x, y, 0) = 0.5f * nx + 0.5f;
            n.view().at(x, y, 1) = 0.5f * ny + 0.5f;
            n.view().at(x, y, 2) = 0.5f * nz + 0.5f;
        }
    const std::string in = write_png(d, "n.png", n);
    auto r = run(kTexgen + " mipmap " + quote(in) + " -o " + quote(d.file("n.dds")) +
                 " --format bc5 --normal-map --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    const auto& e0 = j["level_errors"][0];
    // 8-bit storage alone costs ~0.2 degrees; BC5's 8 steps per block a little more.
    EXPECT_LT(e0["mean_angle_deg"].get<double>(), 1.0);
    EXPECT_LT(e0["max_angle_deg"].get<double>(), 5.0);
    // Without --normal-map a 3-channel image does not fit bc5.
    r = run(kTexgen + " mipmap " + quote(in) + " -o " + quote(d.file("m.dds")) +
            " --format bc5");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_FALSE(std::filesystem::exists(d.file("m.dds")));
}

TEST(CliCompress, BadRequestsAreOneLineUsageErrors) {
    TempDir d;
    const std::string in = write_png(d, "in.png", smooth_image(16, 16, 3));
    std::vector<std::string> bad = {
        " -o " + quote(d.file("x.dds")) + " --format bc4",  // 3 channels into 1
        " -o " + quote(d.file("x.dds")) + " --format bc1 --zstd 3",
        " -o " + quote(d.file("x.ktx2")) + " --format bc1 --effort best",
        " -o " + quote(d.file("x.ktx2")) + " --format bc9",
        // The automatic format: ASTC in DDS, an angle bound without --normal-map, a
        // negative bound.
        " -o " + quote(d.file("x.dds")) + " --format auto-astc --max-error 4",
        " -o " + quote(d.file("x.ktx2")) + " --format auto --max-angle 2",
        " -o " + quote(d.file("x.ktx2")) + " --format auto --max-error -1"};
    if (!texkit::compress::block_format_available(texkit::compress::BlockFormat::BC7))
        bad.push_back(" -o " + quote(d.file("x.ktx2")) + " --format bc7");
    for (const std::string& args : bad) {
        const auto r = run(kTexgen + " mipmap " + quote(in) + args);
        EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
        EXPECT_EQ(texkit_test::count_lines(r.err), 1u) << r.err;
        EXPECT_FALSE(std::filesystem::exists(d.file("x.dds")));
        EXPECT_FALSE(std::filesystem::exists(d.file("x.ktx2")));
    }
}

TEST(CliCompress, TexconvCubeInBlockFormats) {
    TempDir d;
    texkit::WriteOptions wo;
    wo.type = texkit::PixelType::Half;
    ASSERT_TRUE(
        texkit::write_image(d.file("sky.exr"), smooth_image(64, 32, 3).cview(), wo).ok());
    auto r =
        run(kTexconv + " " + quote(d.file("sky.exr")) +
            " --to cube --face-size 16 --mipmap --format bc1 -o " + quote(d.file("c.dds")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // 6 faces x (16x16: 16 blocks + 8x8: 4 + 4x4, 2x2, 1x1: 1 each) x 8 bytes + header.
    EXPECT_EQ(std::filesystem::file_size(d.file("c.dds")),
              128u + 6u * (16 + 4 + 1 + 1 + 1) * 8u);
    r = run(kTexconv + " " + quote(d.file("sky.exr")) +
            " --to cube --face-size 16 --format bc3 --zstd 19 -o " +
            quote(d.file("c.ktx2")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // Cube maps hold colour: an angle bound is refused with its reason, nothing written.
    for (const std::string fmt : {"auto", "bc7"}) {
        r = run(kTexconv + " " + quote(d.file("sky.exr")) +
                " --to cube --face-size 16 --format " + fmt + " --max-angle 2 -o " +
                quote(d.file("n.ktx2")));
        EXPECT_EQ(r.exit_code, 2) << r.err;
        EXPECT_EQ(texkit_test::count_lines(r.err), 1u) << r.err;
        EXPECT_NE(r.err.find("--max-angle"), std::string::npos) << r.err;
        EXPECT_NE(r.err.find("not normal maps"), std::string::npos) << r.err;
        EXPECT_FALSE(std::filesystem::exists(d.file("n.ktx2")));
    }
}

TEST(CliCompress, AutoFormatMeetsItsBoundAndPicksCheaperWhenLoose) {
    TempDir d;
    const std::string in = write_png(d, "in.png", smooth_image(64, 64, 3));
    auto pick = [&](const std::string& bound, const std::string& extra = "") {
        const auto r =
            run(kTexgen + " mipmap " + quote(in) + " -o " + quote(d.file("auto.ktx2")) +
                " --format auto " + bound + extra + " --json");
        EXPECT_EQ(r.exit_code, 0) << r.err;
        return nlohmann::json::parse(r.out.empty() ? "{}" : r.out);
    };
    // Loose: BC1 (4 bits per texel) meets 30 dB on a smooth image, and its measured
    // level-0 PSNR is reported and meets the bound.
    auto j = pick("--min-psnr 30");
    EXPECT_EQ(j["container_format"], "bc1-srgb");
    ASSERT_FALSE(j["level_errors"].empty());
    EXPECT_GE(j["level_errors"][0]["psnr"].get<double>(), 30.0);
    // Tight: no block format reaches 70 dB: the uncompressed format (32 bits).
    j = pick("--min-psnr 70");
    EXPECT_EQ(j["container_format"], "rgba8-srgb");
    // Normal maps: BC5 within 5 degrees mean, and uncompressed for 0.001 degrees.
    texkit::Image n(32, 32, 3);
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            const float nx = 0.4f * std::sin(0.5f * float(x + y)),
                        nz = std::sqrt(1 - nx * nx);
            n.view().at(x, y, 0) = 0.5f * nx + 0.5f;
            n.view().at(x, y, 1) = 0.5f;
            n.view().at(x, y, 2) = 0.5f * nz + 0.5f;
        }
    const std::string nm = write_png(d, "n.png", n);
    for (auto [bound, want] : {std::pair{"5", "bc5"}, {"0.001", "rgba8"}}) {
        const auto r =
            run(kTexgen + " mipmap " + quote(nm) + " -o " + quote(d.file("n.ktx2")) +
                " --normal-map --format auto --max-angle " + bound + " --json");
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const auto jn = nlohmann::json::parse(r.out);
        EXPECT_EQ(jn["container_format"], want) << bound;
        if (std::string(want) == "bc5") {
            EXPECT_LE(jn["level_errors"][0]["mean_angle_deg"].get<double>(), 5.0);
        }
    }
    // auto without a bound is a usage error.
    const auto r = run(kTexgen + " mipmap " + quote(in) + " -o " + quote(d.file("x.ktx2")) +
                       " --format auto");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_FALSE(std::filesystem::exists(d.file("x.ktx2")));
}

std::string file_bytes(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// The "format_choice" JSON: the chosen trial's measured error meets the bound.
const nlohmann::json* chosen_trial(const nlohmann::json& j) {
    for (const auto& t : j["format_choice"]["trials"])
        if (t["format"] == j["format_choice"]["chosen"]) return &t;
    return nullptr;
}

TEST(CliCompress, AutoFormatMaxErrorAndAstcSizes) {
    TempDir d;
    const std::string in = write_png(d, "in.png", smooth_image(64, 64, 3));
    auto pick = [&](const std::string& args, const std::string& out = "auto.ktx2") {
        const auto r = run(kTexgen + " mipmap " + quote(in) + " -o " + quote(d.file(out)) +
                           " " + args + " --json");
        EXPECT_EQ(r.exit_code, 0) << r.err;
        return nlohmann::json::parse(r.out.empty() ? "{}" : r.out);
    };
    // Loose RMSE: the cheapest of each family; the trial reports its error.
    auto j = pick("--format auto --max-error 20");
    EXPECT_EQ(j["container_format"], "bc1-srgb");
    ASSERT_NE(chosen_trial(j), nullptr) << j.dump();
    EXPECT_LE((*chosen_trial(j))["rmse"].get<double>(), 20.0);
    EXPECT_EQ(j["format_choice"]["family"], "bc");
    EXPECT_EQ(j["format_choice"]["met"], true);
    EXPECT_EQ(j["format_choice"]["bound"]["max_error"], 20.0);
    const double bc1_rmse = (*chosen_trial(j))["rmse"].get<double>();
    // Tighter than BC1 reaches: a dearer format (BC7, or rgba8 if even BC7 misses).
    j = pick("--format auto --max-error " + std::to_string(0.5 * bc1_rmse));
    EXPECT_NE(j["container_format"], "bc1-srgb");
    j = pick("--format auto-astc --max-error 20");
    EXPECT_EQ(j["container_format"], "astc-12x12-srgb");
    EXPECT_EQ(j["format_choice"]["family"], "astc");
    const double loose_bits = (*chosen_trial(j))["bits_per_texel"].get<double>();
    EXPECT_NEAR(loose_bits, 128.0 / 144.0, 1e-9);
    // A tight PSNR: a smaller block, measured to meet it.
    j = pick("--format auto-astc --min-psnr 45", "a1.ktx2");
    const std::string astc = j["container_format"];
    EXPECT_EQ(astc.rfind("astc-", 0), 0u) << astc;
    ASSERT_NE(chosen_trial(j), nullptr) << j.dump();
    EXPECT_GE((*chosen_trial(j))["psnr"].get<double>(), 45.0);
    EXPECT_GT((*chosen_trial(j))["bits_per_texel"].get<double>(), loose_bits);
    // Deterministic: the same bytes again.
    pick("--format auto-astc --min-psnr 45", "a2.ktx2");
    EXPECT_EQ(file_bytes(d.file("a1.ktx2")), file_bytes(d.file("a2.ktx2")));
    // Grey: BC4 (4 bits) when it meets the bound.
    texkit::Image grey(32, 32, 1);
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) grey.view().at(x, y, 0) = float(x + y) / 62.f;
    const std::string g = write_png(d, "g.png", grey);
    auto r = run(kTexgen + " mipmap " + quote(g) + " -o " + quote(d.file("g.ktx2")) +
                 " --format auto --min-psnr 35 --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out)["container_format"], "bc4");
}

TEST(CliCompress, AutoAstcForNormalMapsMeetsTheAngle) {
    // --format auto-astc --normal-map --max-angle: the ASTC sizes are tried in
    // astcenc -normal's coding (x, y as luminance + alpha, z rebuilt), the chosen size
    // meets the mean angle, the next cheaper one tried does not, and --report measures
    // the stored level in the same coding (the same angle as its trial).
    TempDir d;
    texkit::Image n(48, 40, 3);
    for (int y = 0; y < 40; ++y)
        for (int x = 0; x < 48; ++x) {
            const float nx = 0.45f * std::sin(0.4f * float(x)) * std::cos(0.3f * float(y));
            const float ny = 0.35f * std::sin(0.25f * float(x + 2 * y));
            const float nn[3] = {nx, ny, std::sqrt(1.f - nx * nx - ny * ny)};
            for (int k = 0; k < 3; ++k) n.view().at(x, y, k) = 0.5f * nn[k] + 0.5f;
        }
    const std::string nm = write_png(d, "n.png", n);
    const auto r = run(kTexgen + " mipmap " + quote(nm) + " -o " + quote(d.file("n.ktx2")) +
                       " --normal-map --format auto-astc --max-angle 4 --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    const std::string chosen = j["format_choice"]["chosen"];
    EXPECT_EQ(chosen.rfind("astc-", 0), 0u) << chosen;
    const nlohmann::json* t = chosen_trial(j);
    ASSERT_NE(t, nullptr);
    const double angle = (*t)["mean_angle_deg"].get<double>();
    EXPECT_GT(angle, 0.0);
    EXPECT_LE(angle, 4.0);
    EXPECT_NEAR(j["level_errors"][0]["mean_angle_deg"].get<double>(), angle, 1e-9);
    bool cheaper_fails = false;
    for (const auto& tr : j["format_choice"]["trials"])
        if (tr["bits_per_texel"].get<double>() < (*t)["bits_per_texel"].get<double>())
            cheaper_fails |= tr["mean_angle_deg"].get<double>() > 4.0;
    EXPECT_TRUE(cheaper_fails || chosen == "astc-12x12") << r.out;
}

TEST(CliCompress, TexconvCubeAutoFormat) {
    TempDir d;
    texkit::WriteOptions wo;
    wo.type = texkit::PixelType::Half;
    texkit::Image sky = smooth_image(64, 32, 3);
    for (size_t i = 0; i < sky.size(); ++i) sky.data()[i] *= 4.f;  // HDR: values above 1
    ASSERT_TRUE(texkit::write_image(d.file("sky.exr"), sky.cview(), wo).ok());
    auto cube = [&](const std::string& args) {
        const auto r = run(kTexconv + " " + quote(d.file("sky.exr")) +
                           " --to cube --face-size 16 --mipmap " + args + " --json");
        EXPECT_EQ(r.exit_code, 0) << r.err;
        return nlohmann::json::parse(r.out.empty() ? "{}" : r.out);
    };
    auto j = cube("--format auto --min-psnr 30 -o " + quote(d.file("c.ktx2")));
    EXPECT_EQ(j["container_format"], "bc6h");
    ASSERT_NE(chosen_trial(j), nullptr) << j.dump();
    EXPECT_GE((*chosen_trial(j))["psnr"].get<double>(), 30.0);
    j = cube("--format auto-astc --max-error 0.01 -o " + quote(d.file("a.ktx2")));
    const std::string f = j["container_format"];
    EXPECT_TRUE(f.rfind("astc-", 0) == 0 && f.size() > 4 &&
                f.substr(f.size() - 4) == "-hdr")
        << f;
    ASSERT_NE(chosen_trial(j), nullptr) << j.dump();
    EXPECT_LE((*chosen_trial(j))["rmse"].get<double>(), 0.01);
    // Out of reach: the uncompressed float format.
    j = cube("--format auto --min-psnr 200 -o " + quote(d.file("u.dds")));
    EXPECT_EQ(j["container_format"], "rgba16f");
    EXPECT_EQ(j["format_choice"]["met"], false);
    // No bound: a usage error, no file.
    const auto r =
        run(kTexconv + " " + quote(d.file("sky.exr")) +
            " --to cube --face-size 16 --format auto -o " + quote(d.file("x.ktx2")));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_FALSE(std::filesystem::exists(d.file("x.ktx2")));
}

TEST(CliCompress, KtxParseReadsWhatWeMeant) {
    const std::string script = texkit_test::ktx_parse_script(kNpmDir);
    if (script.empty())
        GTEST_SKIP()
            << "ktx-parse unavailable (needs node, and npm with network access once)";
    TempDir d;
    const std::string rgb = write_png(d, "rgb.png", smooth_image(40, 24, 3));
    const std::string rgba = write_png(d, "rgba.png", smooth_image(40, 24, 4));
    struct Case {
        std::string input, format, extra;
        int vk, model, transfer, levels, scheme;
    } cases[] = {
        {rgb, "bc1", "", 131, 128, 1, 6, 0},
        {rgb, "bc1-srgb", " --max-levels 3", 132, 128, 2, 3, 0},
        {rgba, "bc1a-srgb", " --zstd 3", 134, 128, 2, 6, 2},
        {rgba, "bc3", "", 137, 130, 1, 6, 0},
        {rgba, "bc3-srgb", " --zstd 10 --max-levels 1", 138, 130, 2, 1, 2},
        {rgba, "bc7-srgb", "", 146, 134, 2, 6, 0},
        {rgb, "bc7", " --zstd 3", 145, 134, 1, 6, 2},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.format);
        const std::string out = d.file(c.format + ".ktx2");
        auto r = run(kTexgen + " mipmap " + quote(c.input) + " -o " + quote(out) +
                     " --format " + c.format + c.extra);
        ASSERT_EQ(r.exit_code, 0) << r.err;
        r = run("node " + quote(script) + " " + quote(out));
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const auto j = nlohmann::json::parse(r.out);
        EXPECT_EQ(j["vkFormat"], c.vk);
        EXPECT_EQ(j["colorModel"], c.model);
        EXPECT_EQ(j["transfer"], c.transfer);
        EXPECT_EQ(j["levels"], c.levels);
        EXPECT_EQ(j["scheme"], c.scheme);
        EXPECT_EQ(j["block"], nlohmann::json::array({3, 3, 0, 0}));
    }
    // Grey (bc4) and normal-map (bc5) single-channel and two-channel models.
    texkit::Image grey(20, 20, 1);
    for (size_t i = 0; i < grey.size(); ++i) grey.data()[i] = float(i % 20) / 19.f;
    const std::string g = write_png(d, "g.png", grey);
    auto r = run(kTexgen + " mipmap " + quote(g) + " -o " + quote(d.file("g.ktx2")) +
                 " --format bc4 --colorspace data");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = run("node " + quote(script) + " " + quote(d.file("g.ktx2")));
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["vkFormat"], 139);
    EXPECT_EQ(j["colorModel"], 131);
}

}  // namespace
