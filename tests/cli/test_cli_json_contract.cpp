// `--json` (docs/cli.md, issue 15 defect 6): every tool and subcommand prints exactly
// one JSON object on stdout on every outcome: success, bad input, a usage error, and an
// interrupt. Each case is a command line; stdout must parse as one JSON object whose
// `status` says the outcome, and the exit code must be the documented one.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "test_util.h"
#include "texkit/io/io.h"

using namespace texkit_test;

namespace {

struct Case {
    std::string tool_args;  // after the executable
    int exit_code;
    std::string status;  // "ok" or "error"
};

class JsonContract : public ::testing::Test {
protected:
    void SetUp() override {
        auto img = random_image(32, 16, 3, 7);
        texkit::WriteOptions o;
        o.type = texkit::PixelType::UInt8;
        ASSERT_TRUE(texkit::write_image(png, img.cview(), o).ok());
        auto grey = random_image(16, 16, 1, 8);
        ASSERT_TRUE(texkit::write_image(height, grey.cview(), o).ok());
        o.type = texkit::PixelType::Half;
        ASSERT_TRUE(texkit::write_image(sky, img.cview(), o).ok());
        std::ofstream(bad) << "not an image at all\n";
        std::ofstream(manifest) << nlohmann::json{{"version", 1},
                                                  {"jobs",
                                                   {{{"id", "a"},
                                                     {"command", "mipmap"},
                                                     {"input", png},
                                                     {"output", d.file("b.exr")}}}}}
                                       .dump();
    }
    // Runs one case and checks the one-object rule, the status and the exit code.
    void check(const std::string& exe, const Case& c) {
        const std::string cmd = quote(exe) + " " + c.tool_args + " --json";
        const RunResult r = run(cmd);
        EXPECT_EQ(r.exit_code, c.exit_code) << cmd << "\nstderr: " << r.err;
        const auto j = nlohmann::json::parse(r.out, nullptr, false);
        ASSERT_FALSE(j.is_discarded()) << cmd << ": stdout is not one JSON value:\n"
                                       << r.out;
        ASSERT_TRUE(j.is_object()) << cmd << ": " << r.out;
        EXPECT_EQ(j.value("status", ""), c.status) << cmd << ": " << r.out;
        if (c.status == "error") {
            EXPECT_FALSE(j.value("code", "").empty()) << cmd;
            EXPECT_FALSE(j.value("message", "").empty()) << cmd;
        }
    }
    TempDir d;
    const std::string png = d.file("in.png"), height = d.file("h.png"),
                      sky = d.file("sky.exr"), bad = d.file("bad.png"),
                      manifest = d.file("m.json");
    const std::string scene = std::string(TEXKIT_SOURCE_DIR) + "/samples/scenes/plane.json";
};

TEST_F(JsonContract, EveryTexgenSubcommandOnSuccessBadInputAndUsageError) {
    const std::string o = " -o " + d.file("out");
    const std::vector<Case> cases = {
        {"mipmap " + png + o + ".exr", 0, "ok"},
        {"mipmap " + bad + o + ".exr", 3, "error"},
        {"mipmap " + png + o + ".exr --filtr box", 2, "error"},
        {"ripmap " + png + o + ".rip.exr", 0, "ok"},
        {"ripmap " + bad + o + ".rip.exr", 3, "error"},
        {"ripmap " + png + o + ".rip.exr --max-aniso x", 2, "error"},
        {"sat " + png + o + ".sat.exr", 0, "ok"},
        {"sat " + bad + o + ".sat.exr", 3, "error"},
        {"sat " + png, 2, "error"},
        {"normal " + height + o + ".n.png", 0, "ok"},
        {"normal " + bad + o + ".n.png", 3, "error"},
        {"normal " + height, 2, "error"},
        {"ao " + height + o + ".ao.png", 0, "ok"},
        {"ao " + bad + o + ".ao.png", 3, "error"},
        {"ao " + height + o + ".ao.png --bogus", 2, "error"},
        {"noise --size 16x16" + o + ".noise.png", 0, "ok"},
        {"noise --at 1,2,3 --at 0.5,0.5,0.5", 0, "ok"},
        {"noise --size 16xx" + o + ".noise.png", 2, "error"},
        {"batch " + manifest, 0, "ok"},
        {"batch " + d.file("missing.json"), 3, "error"},
        {"batch", 2, "error"},
        {"brdf-lut --size 8 --samples 16" + o + ".lut.exr", 0, "ok"},
        {"brdf-lut --size 8" + o + ".lut.png", 2, "error"},
        {"brdf-lut", 2, "error"},
        {"mipmop " + png, 2, "error"},
    };
    for (const Case& c : cases) check(TEXGEN_EXE, c);
}

TEST_F(JsonContract, TexconvConversionAndPrefilterTexsampleAndTexbench) {
    const std::vector<Case> texconv = {
        {sky + " --to cube --face-size 8 -o " + d.file("c.exr"), 0, "ok"},
        {bad + " --to cube -o " + d.file("c.exr"), 3, "error"},
        {sky + " -o " + d.file("c.exr"), 2, "error"},
        {sky + " --prefilter irradiance -o " + d.file("irr.exr"), 0, "ok"},
        {bad + " --prefilter irradiance -o " + d.file("irr.exr"), 3, "error"},
        {sky + " --prefilter bogus -o " + d.file("irr.exr"), 2, "error"},
    };
    for (const Case& c : texconv) check(TEXCONV_EXE, c);
    const std::vector<Case> texsample = {
        {png + " --uv 0.5,0.5", 0, "ok"},
        {bad + " --uv 0.5,0.5", 3, "error"},
        {png + " --uv 0.5", 2, "error"},
    };
    for (const Case& c : texsample) check(TEXSAMPLE_EXE, c);
    const std::string tiny = " --threads 2";
    const std::vector<Case> texbench = {
        {"plan " + scene + " --width 16 --height 16 --reference-spp 4" + tiny, 0, "ok"},
        {"plan " + d.file("missing.json"), 3, "error"},
        {"plan", 2, "error"},
        {"chart " + scene + " -o " + d.file("chart") +
             " --size 16x16 --repeats 1 --warmup 0" + tiny,
         0, "ok"},
        {"chart " + d.file("missing.json") + " -o " + d.file("chart2"), 3, "error"},
        {"chart", 2, "error"},
        // stability's --json is the flag of every other tool (the table on stdout); the
        // file it used to take is --json-file.
        {"stability --quick" + tiny, 0, "ok"},
        {"stability --quick --max-aniso 0.5", 2, "error"},
        {"stability --quick --json-file /nonexistent-dir/x/s.json", 5, "error"},
    };
    for (const Case& c : texbench) check(TEXBENCH_EXE, c);
}

// Interrupted: the signal handler prints the error object the tool registered, then
// the process ends by the signal as before.
TEST_F(JsonContract, AnInterruptedRunPrintsOneErrorObject) {
    const std::string big = d.file("big.exr");
    {
        auto img = random_image(2048, 1024, 3, 5);
        texkit::WriteOptions o;
        o.type = texkit::PixelType::Half;
        o.compression = "none";
        ASSERT_TRUE(texkit::write_image(big, img.cview(), o).ok());
    }
    const std::string out = d.file("stdout.txt");
    const std::string cmd = "exec " + quote(TEXCONV_EXE) + " " + big +
                            " --to cube --face-size 1024 --mipmap --threads 1 -o " +
                            d.file("c.tif") + " --json >" + out + " 2>/dev/null";
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
        execl("/bin/sh", "sh", "-c", cmd.c_str(), (char*)nullptr);
        _exit(127);
    }
    // Interrupt once a face is being written (a temporary exists): the handlers are
    // installed long before that.
    auto writing = [&] {
        for (const auto& e : std::filesystem::directory_iterator(d.path()))
            if (e.path().filename().string().find(".texkit-tmp") != std::string::npos)
                return true;
        return false;
    };
    int status = 0;
    bool seen = false;
    for (int i = 0; i < 120000 && !seen; ++i) {
        if (waitpid(pid, &status, WNOHANG) == pid) GTEST_SKIP() << "finished before SIGINT";
        seen = writing();
        if (!seen) usleep(1000);
    }
    kill(pid, SIGINT);
    waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << status;
    std::ifstream f(out);
    const std::string text((std::istreambuf_iterator<char>(f)), {});
    const auto j = nlohmann::json::parse(text, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << text;
    EXPECT_EQ(j.value("status", ""), "error");
    EXPECT_EQ(j.value("code", ""), "cancelled");
}

}  // namespace
