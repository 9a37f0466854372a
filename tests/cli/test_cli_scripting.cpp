// Scripted use of every tool: the generated CLI reference matches the committed
// docs/cli-reference.md, --help shows examples and exit codes, --verbose goes to
// stderr only (stdout stays one JSON object under --json), --json reports errors as
// JSON too, and --quiet prints nothing on stdout.
#include <filesystem>
#include <nlohmann/json.hpp>

#include "support/test_util.h"
#include "texkit/io/io.h"

namespace {

using texkit_test::slurp;

using texkit_test::quote;
using texkit_test::run;
using texkit_test::TempDir;

const std::string kTexgen = TEXGEN_EXE;
const std::string kTexconv = TEXCONV_EXE;
const std::string kTexsample = TEXSAMPLE_EXE;
const std::string kTexbench = TEXBENCH_EXE;
const std::string kSource = TEXKIT_SOURCE_DIR;

TEST(CliReference, CommittedReferenceMatchesTheTools) {
    TempDir d;
    // The tools live in BUILD/tools/; the script takes BUILD.
    const std::string build =
        std::filesystem::path(kTexgen).parent_path().parent_path().string();
    const std::string fresh = d.file("cli-reference.md");
    const auto r = run("bash " + quote(kSource + "/scripts/gen-cli-docs.sh") + " " +
                       quote(build) + " " + quote(fresh));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string committed = slurp(kSource + "/docs/cli-reference.md");
    const std::string generated = slurp(fresh);
    ASSERT_FALSE(generated.empty());
    EXPECT_NE(generated.find("### `texgen mipmap`"), std::string::npos);
    EXPECT_NE(generated.find("## `texconv`"), std::string::npos);
    EXPECT_TRUE(committed == generated)
        << "docs/cli-reference.md is out of date; regenerate it with:\n  bash " << kSource
        << "/scripts/gen-cli-docs.sh " << build;
}

TEST(CliScripting, HelpShowsExamplesAndExitCodes) {
    std::vector<std::string> cmds = {kTexconv, kTexsample, kTexgen};
    for (const char* sub : {"mipmap", "ripmap", "sat", "noise", "normal", "ao", "batch"})
        cmds.push_back(kTexgen + " " + sub);
    cmds.push_back(kTexbench);
    for (const char* sub : {"chart", "stability", "plan"})
        cmds.push_back(kTexbench + " " + sub);
    for (const auto& c : cmds) {
        const auto r = run(c + " --help");
        EXPECT_EQ(r.exit_code, 0) << c;
        EXPECT_NE(r.out.find("Examples:"), std::string::npos) << c;
        EXPECT_NE(r.out.find("Exit codes: 0 ok, 2 usage"), std::string::npos) << c;
        if (c != kTexgen && c != kTexbench) {  // these only dispatch to subcommands
            EXPECT_NE(r.out.find("--verbose"), std::string::npos) << c;
            EXPECT_NE(r.out.find("--json"), std::string::npos) << c;
        }
        EXPECT_EQ(r.out.find("--help-markdown"), std::string::npos) << c << " (hidden)";
    }
}

TEST(CliScripting, VerboseGoesToStderrAndJsonStaysOneObject) {
    TempDir d;
    const texkit::Image img = texkit_test::random_image(9, 7, 3, 4);
    ASSERT_TRUE(texkit::write_image(d.file("in.png"), img.cview()).ok());
    auto r = run(kTexgen + " mipmap " + quote(d.file("in.png")) + " -o " +
                 quote(d.file("out.exr")) + " --json --verbose --filter tent");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);  // throws (fails) on anything extra
    EXPECT_EQ(j["status"], "ok");
    EXPECT_NE(r.err.find("texgen mipmap: verbose: option --filter = tent"),
              std::string::npos)
        << r.err;
    // Every option in effect, those without a default too (issue 15).
    EXPECT_NE(r.err.find("option --wrap = (none)"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("option --nan = refuse (default)"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("texgen mipmap: verbose: exit 0 after"), std::string::npos);
    // The sizes chosen and the library's timing.
    EXPECT_NE(r.err.find("texgen mipmap: verbose: 4 levels: 9x7 4x3 2x1 1x1"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("read + filter + write:"), std::string::npos) << r.err;
    // Without --verbose, nothing of that.
    r = run(kTexgen + " mipmap " + quote(d.file("in.png")) + " -o " +
            quote(d.file("out2.exr")) + " --json");
    EXPECT_EQ(r.err, "");
    // texconv and texsample log their options too.
    r = run(kTexsample + " " + quote(d.file("in.png")) + " --uv 0.5,0.5 --json -v");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(nlohmann::json::accept(r.out)) << r.out;
    EXPECT_NE(r.err.find("texsample: verbose: option --uv = 0.5,0.5"), std::string::npos)
        << r.err;
}

TEST(CliScripting, JsonErrorsAndQuiet) {
    TempDir d;
    // ao, normal and noise print JSON for success and for failure.
    auto r = run(kTexgen + " ao " + quote(d.file("missing.png")) + " -o " +
                 quote(d.file("ao.png")) + " --json");
    EXPECT_EQ(r.exit_code, 3);
    auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["status"], "error");
    EXPECT_EQ(j["code"], "input-not-found");
    EXPECT_EQ(texkit_test::count_lines(r.err), 1u);
    r = run(kTexgen + " noise -o " + quote(d.file("n.png")) + " --size 16x16 --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["status"], "ok");
    EXPECT_EQ(j["size"][0], 16);
    r = run(kTexgen + " normal " + quote(d.file("n.png")) + " -o " +
            quote(d.file("nrm.png")) + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out)["output"], d.file("nrm.png"));
    // --quiet: nothing on stdout.
    r = run(kTexgen + " noise -o " + quote(d.file("q.png")) + " --size 16x16 -q");
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_EQ(r.out, "");
    EXPECT_TRUE(std::filesystem::exists(d.file("q.png")));
    r = run(kTexsample + " " + quote(d.file("q.png")) + " --uv 0.5,0.5 -q");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "");
    r = run(kTexsample + " " + quote(d.file("q.png")) + " --uv 0.5,0.5");
    EXPECT_NE(r.out, "");  // the value, without -q
}

}  // namespace
