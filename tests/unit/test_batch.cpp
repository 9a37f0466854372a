// texkit/jobs/batch.h: manifest parsing, option merging, sharding invariants,
// content-hash up-to-date checks and run_batch with an in-process fake runner.
#include <atomic>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>

#include "support/test_util.h"
#include "texkit/jobs/batch.h"

namespace {

using texkit_test::slurp;
using texkit_test::spit;

namespace fs = std::filesystem;
using texkit::BatchJob;
using texkit::BatchManifest;
using texkit::JobOption;
using texkit::JobStatus;
using texkit::ManifestFormat;
using texkit_test::TempDir;

// The rules a caller such as texgen batch gives (tools/texgen/batch_runners.cpp).
texkit::ManifestRules tool_rules() {
    texkit::ManifestRules rules;
    rules.reserved_options = {"o", "output"};
    rules.output_neutral_options = {"threads", "quiet", "q", "json", "verbose", "update"};
    return rules;
}

BatchManifest parse_ok(const std::string& text, const std::string& base = "/base") {
    auto m =
        texkit::parse_manifest(text, ManifestFormat::Json, base, "manifest", tool_rules());
    EXPECT_TRUE(m.ok()) << (m.ok() ? "" : m.error().message);
    return m.ok() ? m.value() : BatchManifest{};
}

texkit::Error parse_error(const std::string& text) {
    auto m =
        texkit::parse_manifest(text, ManifestFormat::Json, "/base", "m.json", tool_rules());
    EXPECT_FALSE(m.ok());
    return m.ok() ? texkit::Error{} : m.error();
}

// A manifest of n mipmap jobs j0..j(n-1), input in/jK.png, output out/jK.exr.
std::string n_jobs(int n) {
    nlohmann::json jobs = nlohmann::json::array();
    for (int k = 0; k < n; ++k)
        jobs.push_back(
            {{"id", std::string("j").append(std::to_string(k))},
             {"input", std::string("in/j").append(std::to_string(k)) + ".png"},
             {"output", std::string("out/j").append(std::to_string(k)) + ".exr"}});
    return nlohmann::json{{"defaults", {{"command", "mipmap"}}}, {"jobs", jobs}}.dump();
}

TEST(BatchManifest, DefaultsMergeAndOptionsRender) {
    auto m = parse_ok(R"({
      "version": 1,
      "defaults": {"command": "mipmap", "options": {"filter": "kaiser", "wrap": "clamp"},
                   "commands": {"normal": {"kernel": "sobel", "filter": null}}},
      "jobs": [
        {"input": "a.png", "output": "out/a.exr", "options": {"wrap": "repeat",
          "normal-map": true, "levels-as-files": false, "max-levels": 3}},
        {"id": "n", "command": "normal", "input": "h.png", "output": "out/n.png",
         "options": {"height-scale": 0.5}, "args": ["--two-channel"]},
        {"id": "sky", "tool": "texconv", "input": "/abs/sky.exr", "output": "out/sky.exr",
         "options": {"to": "cube", "size": [8, 8]}}
      ]})");
    ASSERT_EQ(m.jobs.size(), 3u);
    const BatchJob& a = m.jobs[0];
    EXPECT_EQ(a.id, "out/a.exr");  // the output as written
    EXPECT_EQ(a.command, "mipmap");
    EXPECT_EQ(a.inputs, std::vector<std::string>{"/base/a.png"});
    EXPECT_EQ(a.output, "/base/out/a.exr");
    EXPECT_EQ(a.outputs, std::vector<std::string>{"/base/out/a.exr"});
    // Keys in sorted order, job options over defaults, false dropped, true valueless.
    EXPECT_EQ(a.options, (std::vector<JobOption>{{"filter", {"kaiser"}},
                                                 {"max-levels", {"3"}},
                                                 {"normal-map", {}},
                                                 {"wrap", {"repeat"}}}));
    EXPECT_TRUE(a.args.empty());
    const BatchJob& n = m.jobs[1];
    // Per-command defaults apply; null removes the shared "filter" default; raw "args"
    // are kept apart, in order.
    EXPECT_EQ(n.options,
              (std::vector<JobOption>{
                  {"height-scale", {"0.5"}}, {"kernel", {"sobel"}}, {"wrap", {"clamp"}}}));
    EXPECT_EQ(n.args, std::vector<std::string>{"--two-channel"});
    const BatchJob& s = m.jobs[2];
    EXPECT_EQ(s.tool, texkit::BatchTool::Texconv);
    EXPECT_TRUE(s.command.empty());
    EXPECT_EQ(s.inputs, std::vector<std::string>{"/abs/sky.exr"});
    EXPECT_EQ(s.options, (std::vector<JobOption>{{"filter", {"kaiser"}},
                                                 {"size", {"8", "8"}},
                                                 {"to", {"cube"}},
                                                 {"wrap", {"clamp"}}}));
}

TEST(BatchManifest, TheCallersRulesReserveKeysAndLeaveNeutralOnesOutOfTheKey) {
    const std::string with_o = R"({"jobs": [{"command": "mipmap", "input": "a",
        "output": "b", "options": {"--o": "c", "threads": 2}}]})";
    // Without rules the library gives every key the same meaning: none is refused, and
    // each is part of the key.
    auto plain = texkit::parse_manifest(with_o, ManifestFormat::Json, "/base");
    ASSERT_TRUE(plain.ok()) << plain.error().message;
    EXPECT_EQ(plain->jobs[0].options,
              (std::vector<JobOption>{{"--o", {"c"}}, {"threads", {"2"}}}));
    EXPECT_NE(plain->jobs[0].key.find("option=threads\nvalue=2\n"), std::string::npos)
        << plain->jobs[0].key;
    // The rules match keys without their dashes.
    const auto e = parse_error(with_o);
    EXPECT_EQ(e.code, texkit::ErrorCode::InvalidArgument);
    EXPECT_NE(e.message.find("'--o' is not an option"), std::string::npos) << e.message;
}

TEST(BatchManifest, KeyUsesPathsAsWrittenAndIgnoresThreads) {
    const std::string text =
        R"({"jobs": [{"command": "mipmap", "input": "a.png", "output": "a.exr",
            "options": {"threads": 4, "filter": "tent"}}]})";
    auto m1 = parse_ok(text, "/machine1/assets");
    auto m2 = parse_ok(R"({"jobs": [{"command": "mipmap", "input": "a.png",
            "output": "a.exr", "options": {"threads": 1, "filter": "tent"}}]})",
                       "/other/place");
    EXPECT_EQ(m1.jobs[0].key, m2.jobs[0].key);
    EXPECT_NE(m1.jobs[0].inputs, m2.jobs[0].inputs);
    auto m3 = parse_ok(R"({"jobs": [{"command": "mipmap", "input": "a.png",
            "output": "a.exr", "options": {"filter": "box"}}]})");
    EXPECT_NE(m1.jobs[0].key, m3.jobs[0].key);
}

TEST(BatchManifest, Errors) {
    using texkit::ErrorCode;
    EXPECT_EQ(parse_error("{\"jobs\": [\n{\"output\": }]}").code,
              ErrorCode::InputUnreadable);
    EXPECT_NE(parse_error("{\"jobs\": [\n{\"output\": }]}").message.find("line 2"),
              std::string::npos);
    EXPECT_EQ(parse_error(R"({"jobs": {}})").code, ErrorCode::InvalidArgument);
    // A number past double range is nlohmann's out_of_range, not a parse_error (it used
    // to escape as an exception: texgen batch exited 70, "internal error").
    EXPECT_EQ(parse_error(R"({"version": 1e999, "jobs": []})").code,
              ErrorCode::InputUnreadable);
    EXPECT_NE(parse_error(R"({"version": 1e999})").message.find("number overflow"),
              std::string::npos);
    // A wrong-typed value read through json::value() is nlohmann's type_error (it used
    // to escape too: exit 70).
    for (const char* m :
         {R"({"jobs": [{"command": {"wrap": "repeat"}, "input": "a", "output": "b"}]})",
          R"({"defaults": {"tool": 3}, "jobs": [{"input": "a", "output": "b"}]})"}) {
        const auto e = parse_error(m);
        EXPECT_EQ(e.code, ErrorCode::InvalidArgument) << m;
        EXPECT_NE(e.message.find("wrong type"), std::string::npos) << e.message;
    }
    EXPECT_NE(parse_error(R"({"jobs": [{"command": "mipmap", "ouptut": "x"}]})")
                  .message.find("unknown key 'ouptut'"),
              std::string::npos);
    EXPECT_NE(parse_error(R"({"jobs": [{"command": "mipmap", "input": "a"}]})")
                  .message.find("no \"output\""),
              std::string::npos);
    EXPECT_NE(parse_error(R"({"jobs": [{"input": "a", "output": "b"}]})")
                  .message.find("no \"command\""),
              std::string::npos);
    EXPECT_NE(parse_error(R"({"jobs": [{"tool": "maketx", "output": "b"}]})")
                  .message.find("unknown tool"),
              std::string::npos);
    EXPECT_NE(parse_error(R"({"defaults": {"command": "mipmap"}, "jobs": [
                  {"id": "x", "input": "a", "output": "b"},
                  {"id": "x", "input": "c", "output": "d"}]})")
                  .message.find("duplicate id 'x'"),
              std::string::npos);
    EXPECT_NE(parse_error(R"({"defaults": {"command": "mipmap"}, "jobs": [
                  {"input": "a", "output": "out/b.exr"},
                  {"id": "y", "input": "c", "output": "out/../out/b.exr"}]})")
                  .message.find("also written by job"),
              std::string::npos);
    EXPECT_NE(parse_error(R"({"defaults": {"command": "mipmap"}, "jobs": [
                  {"command": "normal", "input": "h.png", "output": "n.png"},
                  {"input": "n.png", "output": "n.exr"}]})")
                  .message.find("jobs must be independent"),
              std::string::npos);
    EXPECT_NE(parse_error(R"({"jobs": [{"command": "mipmap", "input": "a", "output": "b",
                  "options": {"o": "c"}}]})")
                  .message.find("not an option"),
              std::string::npos);
    EXPECT_EQ(parse_error(R"({"version": 2, "jobs": []})").code,
              ErrorCode::InvalidArgument);
    EXPECT_EQ(texkit::read_manifest("/nonexistent/m.json").status().code(),
              ErrorCode::InputNotFound);
}

TEST(BatchManifest, TomlMatchesJson) {
    const std::string toml = R"(
version = 1
[defaults]
command = "mipmap"
[defaults.options]
filter = "kaiser"
[[jobs]]
id = "a"
input = "a.png"
output = "out/a.exr"
options = { wrap = "repeat", "max-levels" = 3, "normal-map" = true }
[[jobs]]
tool = "texconv"
input = "sky.exr"
output = "out/sky.exr"
options = { to = "cube", size = [8, 8] }
)";
    auto t = texkit::parse_manifest(toml, ManifestFormat::Toml, "/base", "m.toml");
    if (!texkit::toml_manifests_supported()) {
        ASSERT_FALSE(t.ok());
        EXPECT_EQ(t.error().code, texkit::ErrorCode::UnsupportedInput);
        GTEST_SKIP() << "texkit built without toml++ (libtomlplusplus-dev)";
    }
    ASSERT_TRUE(t.ok()) << t.error().message;
    auto j = parse_ok(R"({"version": 1, "defaults": {"command": "mipmap",
        "options": {"filter": "kaiser"}}, "jobs": [
        {"id": "a", "input": "a.png", "output": "out/a.exr",
         "options": {"wrap": "repeat", "max-levels": 3, "normal-map": true}},
        {"tool": "texconv", "input": "sky.exr", "output": "out/sky.exr",
         "options": {"to": "cube", "size": [8, 8]}}]})");
    ASSERT_EQ(t->jobs.size(), j.jobs.size());
    for (size_t k = 0; k < j.jobs.size(); ++k) {
        EXPECT_EQ(t->jobs[k].options, j.jobs[k].options);
        EXPECT_EQ(t->jobs[k].inputs, j.jobs[k].inputs);
        EXPECT_EQ(t->jobs[k].key, j.jobs[k].key);
    }
    auto bad = texkit::parse_manifest("[[jobs]\n", ManifestFormat::Toml, "", "m.toml");
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().message.find("line 1"), std::string::npos) << bad.error().message;
}

// toml++ 3.3 asserts (or, under NDEBUG with clang, assumes) that a table header starts
// with a key character, and reaches __builtin_unreachable on some non-ASCII bytes
// outside strings; texkit checks both first (fuzz_manifest found `[[\x01` and `[\n`).
// Bad input gets a located parse error; brackets, key-like and non-ASCII bytes inside
// strings, comments and multi-line arrays must still parse.
TEST(BatchManifest, TomlBadTableHeadersAreParseErrorsNotCrashes) {
    if (!texkit::toml_manifests_supported()) GTEST_SKIP() << "built without toml++";
    const std::pair<std::string, std::string> bad[] = {
        {"[[\x01jobs]]\n", "line 1, column 3"},
        {"version = 1\n[\xc3\xa9]\n", "line 2, column 2"},
        {"version = 1\n  [[ =]]\n", "line 2, column 6"},
        {"# c\n[\x7f]\n", "line 2, column 2"},
        {"version = 1\n[\n", "line 2, column 2"},
        {"[#\n", "line 1, column 2"},
        {"\xc3\xa9 = 1\n", "only ASCII is allowed outside strings and comments"},
        {"a = \"x\"\nb = 1\x01\n", "line 2, column 6"},
    };
    for (const auto& [text, where] : bad) {
        auto m = texkit::parse_manifest(text, ManifestFormat::Toml, "", "m.toml");
        ASSERT_FALSE(m.ok());
        EXPECT_EQ(m.error().code, texkit::ErrorCode::InputUnreadable);
        EXPECT_NE(m.error().message.find(where), std::string::npos) << m.error().message;
        EXPECT_EQ(m.error().message.find('\n'), std::string::npos);
    }
    // Inputs toml++ itself asserts on ('}' where an array element starts): with its
    // asserts off they are ordinary parse errors (the ASan build checks no UB).
    for (const char* text : {"a = [}\n", "a = [ [}\n", "a = {b = [ [}\n"}) {
        auto m = texkit::parse_manifest(text, ManifestFormat::Toml, "", "m.toml");
        ASSERT_FALSE(m.ok()) << text;
        EXPECT_EQ(m.error().code, texkit::ErrorCode::InputUnreadable) << text;
    }
    // Valid TOML whose only fault is an unknown top-level key: the scan must let it
    // through to toml++ and on to the manifest check.
    const std::string tricky =
        "version = 1\n"
        "extra = [\n"
        "  [\n"
        "    1, 2 ],\n"
        "[\"\xc3\xa9\"],  # [\xc3\xa9 in a comment\n"
        "]\n"
        "s = \"\"\"\n"
        "[\xc3\xa9 in a multi-line string\n"
        "\"\"\"\n"
        "l = '''\n"
        "[\t'''\n"
        "p = \"t\xc3\xa9xture.png\"  # \xc3\xa9 in a comment\n"
        "[\"quoted key]\".x]\n"
        "[ a ]\n";
    auto m = texkit::parse_manifest(tricky, ManifestFormat::Toml, "", "m.toml");
    ASSERT_FALSE(m.ok());
    EXPECT_NE(m.error().message.find("unknown key"), std::string::npos)
        << m.error().message;
}

// toml++ only ever sees ASCII (batch.cpp): non-ASCII text in every string form must
// reach the jobs unchanged, byte for byte, as the JSON manifest gives it.
TEST(BatchManifest, TomlNonAsciiStringsRoundTripLikeJson) {
    if (!texkit::toml_manifests_supported()) GTEST_SKIP() << "built without toml++";
    const std::string toml =
        "version = 1  # caf\xc3\xa9\n"
        "[defaults]\n"
        "command = \"mipmap\"\n"
        "[[jobs]]\n"
        "input = \"t\xc3\xabxture \\\"\xe2\x82\xac\\\".png\"\n"
        "output = 'out\\d\xc3\xafr/\"\xf0\x9f\x98\x80\".exr'\n"
        "[[jobs]]\n"
        "input = '''\n"
        "\xd0\xba\xd0\xb8\xd1\x80''.png'''\n"
        "output = \"\"\"\xce\xb1\\\n"
        "   \xce\xb2.exr\"\"\"\n";
    const std::string json = R"({"version": 1, "defaults": {"command": "mipmap"}, "jobs": [
        {"input": "t\u00ebxture \"\u20ac\".png",
         "output": "out\\d\u00efr/\"\ud83d\ude00\".exr"},
        {"input": "\u043a\u0438\u0440''.png", "output": "\u03b1\u03b2.exr"}]})";
    auto t = texkit::parse_manifest(toml, ManifestFormat::Toml, "", "m.toml");
    ASSERT_TRUE(t.ok()) << t.error().message;
    auto j = texkit::parse_manifest(json, ManifestFormat::Json, "", "m.json");
    ASSERT_TRUE(j.ok()) << j.error().message;
    ASSERT_EQ(t->jobs.size(), 2u);
    for (size_t k = 0; k < 2; ++k) EXPECT_EQ(t->jobs[k].inputs, j->jobs[k].inputs);
    // Invalid UTF-8 and unterminated strings are located errors.
    for (const char* bad : {"a = \"\xc3\x28\"\n", "a = \"\xed\xa0\x80\"\n", "a = 'x\n"}) {
        auto m = texkit::parse_manifest(bad, ManifestFormat::Toml, "", "m.toml");
        ASSERT_FALSE(m.ok()) << bad;
        EXPECT_NE(m.error().message.find("line 1"), std::string::npos) << m.error().message;
    }
}

TEST(BatchShard, Parse) {
    auto s = texkit::parse_shard("2/5");
    ASSERT_TRUE(s.ok());
    EXPECT_EQ(s->index, 2);
    EXPECT_EQ(s->count, 5);
    for (const char* bad : {"5/5", "-1/3", "1/0", "1", "1/2/3", "a/b", "1/2x", ""})
        EXPECT_FALSE(texkit::parse_shard(bad).ok()) << bad;
}

TEST(BatchShard, DisjointAndCoveringForEveryCount) {
    auto m = parse_ok(n_jobs(100));
    for (auto mode : {texkit::ShardMode::Hash, texkit::ShardMode::Index})
        for (int n = 1; n <= 9; ++n) {
            std::vector<int> seen(m.jobs.size(), 0);
            for (int i = 0; i < n; ++i)
                for (size_t k : texkit::jobs_in_shard(m, {i, n}, mode)) ++seen[k];
            for (size_t k = 0; k < seen.size(); ++k)
                ASSERT_EQ(seen[k], 1) << "job " << k << " n " << n;
        }
    // Index mode balances to within one job.
    for (int i = 0; i < 7; ++i) {
        const size_t c = texkit::jobs_in_shard(m, {i, 7}, texkit::ShardMode::Index).size();
        EXPECT_TRUE(c == 14 || c == 15) << c;
    }
    // Hash mode spreads 100 jobs over 4 shards: none empty, none with over half.
    for (int i = 0; i < 4; ++i) {
        const size_t c = texkit::jobs_in_shard(m, {i, 4}).size();
        EXPECT_GT(c, 0u);
        EXPECT_LT(c, 50u);
    }
}

TEST(BatchShard, HashModeIsStableWhenJobsAreAddedAndReordered) {
    auto small = parse_ok(n_jobs(40));
    auto big = parse_ok(n_jobs(60));
    std::map<std::string, int> where;
    for (size_t k = 0; k < small.jobs.size(); ++k)
        where[small.jobs[k].id] =
            texkit::shard_of(small.jobs[k], k, 5, texkit::ShardMode::Hash);
    // The same ids at other positions (reversed) in a bigger manifest keep their shard.
    for (size_t k = 0; k < big.jobs.size(); ++k) {
        const auto& job = big.jobs[big.jobs.size() - 1 - k];
        if (where.count(job.id)) {
            EXPECT_EQ(texkit::shard_of(job, k, 5, texkit::ShardMode::Hash), where[job.id]);
        }
    }
}

// A fake tool: "runs" a job by writing its inputs' bytes plus its arguments to every
// output, counting calls per job id.
struct FakeRunner {
    std::mutex mutex;
    std::map<std::string, int> calls;
    std::set<std::string> fail_ids;
    texkit::JobRunner runner() {
        return [this](const BatchJob& job) {
            {
                std::lock_guard<std::mutex> lock(mutex);
                ++calls[job.id];
            }
            texkit::JobOutcome out;
            if (fail_ids.count(job.id)) {
                out.exit_code = 3;
                out.error = "texgen mipmap: error: " + job.id + ": corrupt";
                return out;
            }
            std::string content;
            for (const auto& in : job.inputs) content += slurp(in);
            for (const auto& o : job.options) {
                content += o.key + " ";
                for (const auto& v : o.values) content += v + " ";
            }
            for (const auto& o : job.outputs) spit(o, content);
            out.exit_code = 0;
            return out;
        };
    }
};

TEST(BatchRun, SkipsUpToDateAndRedoesExactlyWhatChanged) {
    TempDir tmp;
    for (int k = 0; k < 6; ++k)
        spit(tmp.file(std::string("in/j").append(std::to_string(k)) + ".png"),
             std::string("pixels").append(std::to_string(k)));
    spit(tmp.file("m.json"), n_jobs(6));
    auto m = texkit::read_manifest(tmp.file("m.json"));
    ASSERT_TRUE(m.ok()) << m.error().message;
    FakeRunner fake;
    texkit::BatchOptions opt;
    const texkit::Executor exec(3);  // jobs at once
    auto r1 = texkit::run_batch(m.value(), opt, fake.runner(), exec);
    ASSERT_TRUE(r1.ok());
    EXPECT_TRUE(r1->ok());
    EXPECT_EQ(r1->ran, 6u);
    for (const auto& j : r1->jobs) {
        EXPECT_EQ(j.status, JobStatus::Ok);
        EXPECT_EQ(j.hash.size(), 16u);
        EXPECT_TRUE(fs::exists(texkit::stamp_path(m->jobs[std::stoi(j.id.substr(1))])));
    }
    // Output directories are created; stamps sit beside the outputs.
    EXPECT_TRUE(fs::exists(tmp.file("out/.j0.exr.texkit-batch")));

    auto r2 = texkit::run_batch(m.value(), opt, fake.runner(), exec);
    ASSERT_TRUE(r2.ok());
    EXPECT_EQ(r2->up_to_date, 6u);
    EXPECT_EQ(r2->ran, 0u);

    // Same bytes rewritten (new mtime): still up to date. New bytes: rerun that one.
    spit(tmp.file("in/j1.png"), "pixels1");
    spit(tmp.file("in/j2.png"), "pixels2 changed");
    // An output edited by hand is redone too.
    spit(tmp.file("out/j4.exr"), "tampered");
    auto r3 = texkit::run_batch(m.value(), opt, fake.runner(), exec);
    ASSERT_TRUE(r3.ok());
    EXPECT_EQ(r3->ran, 2u);
    EXPECT_EQ(r3->up_to_date, 4u);
    EXPECT_EQ(r3->jobs[2].status, JobStatus::Ok);
    EXPECT_EQ(r3->jobs[4].status, JobStatus::Ok);
    EXPECT_EQ(fake.calls["j0"], 1);
    EXPECT_EQ(fake.calls["j1"], 1);
    EXPECT_EQ(fake.calls["j2"], 2);
    EXPECT_EQ(fake.calls["j4"], 2);

    // A changed option changes the hash of the jobs that get it.
    auto m2 = texkit::parse_manifest(
        R"({"defaults": {"command": "mipmap"}, "jobs": [
            {"id": "j0", "input": "in/j0.png", "output": "out/j0.exr",
             "options": {"filter": "kaiser"}},
            {"id": "j3", "input": "in/j3.png", "output": "out/j3.exr",
             "options": {"threads": 7}}]})",
        ManifestFormat::Json, tmp.path().string(), "manifest", tool_rules());
    ASSERT_TRUE(m2.ok());
    auto r4 = texkit::run_batch(m2.value(), opt, fake.runner(), exec);
    ASSERT_TRUE(r4.ok());
    EXPECT_EQ(r4->jobs[0].status, JobStatus::Ok);        // filter changed
    EXPECT_EQ(r4->jobs[1].status, JobStatus::UpToDate);  // threads do not change bytes

    opt.force = true;
    auto r5 = texkit::run_batch(m.value(), opt, fake.runner(), exec);
    ASSERT_TRUE(r5.ok());
    EXPECT_EQ(r5->ran, 6u);
}

TEST(BatchRun, FailuresStopOrKeepGoingAndAreReported) {
    TempDir tmp;
    for (int k = 0; k < 5; ++k)
        spit(tmp.file(std::string("in/j").append(std::to_string(k)) + ".png"),
             std::string("p").append(std::to_string(k)));
    spit(tmp.file("m.json"), n_jobs(5));
    std::filesystem::remove(tmp.file("in/j3.png"));  // j3's input is missing
    auto m = texkit::read_manifest(tmp.file("m.json"));
    ASSERT_TRUE(m.ok());
    FakeRunner fake;
    fake.fail_ids = {"j1"};
    texkit::BatchOptions opt;
    auto r = texkit::run_batch(m.value(), opt, fake.runner(), texkit::Executor(1));
    ASSERT_TRUE(r.ok());
    EXPECT_FALSE(r->ok());
    EXPECT_EQ(r->jobs[0].status, JobStatus::Ok);
    EXPECT_EQ(r->jobs[1].status, JobStatus::Failed);
    EXPECT_EQ(r->jobs[1].exit_code, 3);
    EXPECT_EQ(r->jobs[1].error, "texgen mipmap: error: j1: corrupt");
    for (int k = 2; k < 5; ++k) EXPECT_EQ(r->jobs[k].status, JobStatus::NotRun);
    EXPECT_FALSE(fs::exists(texkit::stamp_path(m->jobs[1])));

    opt.keep_going = true;
    auto k = texkit::run_batch(m.value(), opt, fake.runner(), texkit::Executor(2));
    ASSERT_TRUE(k.ok());
    EXPECT_EQ(k->failed, 2u);
    EXPECT_EQ(k->jobs[0].status, JobStatus::UpToDate);
    EXPECT_EQ(k->jobs[2].status, JobStatus::Ok);
    EXPECT_EQ(k->jobs[3].status, JobStatus::Failed);
    EXPECT_NE(k->jobs[3].error.find("j3.png"), std::string::npos);
    EXPECT_EQ(k->jobs[4].status, JobStatus::Ok);
    EXPECT_EQ(fake.calls.count("j3"), 0u);  // never started: its input is missing

    auto j = nlohmann::json::parse(texkit::batch_report_json(k.value()));
    EXPECT_EQ(j["status"], "error");
    EXPECT_EQ(j["failed"], 2);
    EXPECT_EQ(j["manifest_jobs"], 5);
    ASSERT_EQ(j["jobs"].size(), 5u);
    EXPECT_EQ(j["jobs"][1]["status"], "failed");
    EXPECT_EQ(j["jobs"][1]["exit_code"], 3);
    EXPECT_EQ(j["jobs"][2]["status"], "ok");
    EXPECT_EQ(j["jobs"][2]["output"], m->jobs[2].output);
    EXPECT_TRUE(j["jobs"][2]["seconds"].is_number());
    EXPECT_FALSE(j["jobs"][2].contains("error"));
}

TEST(BatchRun, DryRunRunsNothing) {
    TempDir tmp;
    for (int k = 0; k < 3; ++k)
        spit(tmp.file(std::string("in/j").append(std::to_string(k)) + ".png"), "x");
    spit(tmp.file("m.json"), n_jobs(3));
    auto m = texkit::read_manifest(tmp.file("m.json"));
    ASSERT_TRUE(m.ok());
    FakeRunner fake;
    texkit::BatchOptions opt;
    const texkit::Executor exec(2);
    opt.dry_run = true;
    opt.shard = {1, 2};
    auto r = texkit::run_batch(m.value(), opt, fake.runner(), exec);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->jobs.size(), texkit::jobs_in_shard(m.value(), {1, 2}).size());
    for (const auto& j : r->jobs) EXPECT_EQ(j.status, JobStatus::Planned);
    EXPECT_TRUE(fake.calls.empty());
    opt.shard = {2, 2};
    EXPECT_FALSE(texkit::run_batch(m.value(), opt, fake.runner(), exec).ok());
}

TEST(BatchRun, MissingDeclaredOutputFailsTheJob) {
    TempDir tmp;
    spit(tmp.file("a.png"), "x");
    auto m = texkit::parse_manifest(
        R"({"jobs": [{"command": "mipmap", "input": "a.png", "output": "a.exr",
            "outputs": ["a.exr", "a.extra"]}]})",
        ManifestFormat::Json, tmp.path().string());
    ASSERT_TRUE(m.ok());
    texkit::JobRunner writes_one = [](const BatchJob& job) {
        spit(job.output, "data");
        return texkit::JobOutcome{0, {}};
    };
    auto r = texkit::run_batch(m.value(), {}, writes_one, texkit::Executor(1));
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->jobs[0].status, JobStatus::Failed);
    EXPECT_NE(r->jobs[0].error.find("a.extra"), std::string::npos);
}

TEST(BatchRun, RunJobHashesRunsStampsAndThenIsUpToDate) {
    TempDir tmp;
    spit(tmp.file("a.png"), "pixels");
    auto m = texkit::parse_manifest(
        R"({"jobs": [{"command": "mipmap", "input": "a.png", "output": "sub/a.exr"}]})",
        ManifestFormat::Json, tmp.path().string());
    ASSERT_TRUE(m.ok());
    FakeRunner fake;
    const BatchJob& job = m->jobs[0];
    auto r = texkit::run_job(job, {}, fake.runner());
    EXPECT_EQ(r.status, JobStatus::Ok) << r.error;
    EXPECT_EQ(r.hash, texkit::job_hash(job).value());
    EXPECT_EQ(slurp(tmp.file("sub/a.exr")), "pixels");  // its folder was created
    EXPECT_EQ(texkit::run_job(job, {}, fake.runner()).status, JobStatus::UpToDate);
    texkit::BatchOptions force;
    force.force = true;
    EXPECT_EQ(texkit::run_job(job, force, fake.runner()).status, JobStatus::Ok);
    EXPECT_EQ(fake.calls["sub/a.exr"], 2);
    fs::remove(tmp.file("a.png"));
    auto missing = texkit::run_job(job, force, fake.runner());
    EXPECT_EQ(missing.status, JobStatus::Failed);
    EXPECT_EQ(missing.exit_code, 3);
    EXPECT_EQ(fake.calls["sub/a.exr"], 2);  // not run
}

// An environment made of a map (resolve_shard reads nothing else).
texkit::EnvLookup env_of(std::map<std::string, std::string> vars) {
    return [vars = std::move(vars)](const char* name) -> const char* {
        auto it = vars.find(name);
        return it == vars.end() ? nullptr : it->second.c_str();
    };
}

TEST(BatchShard, AutoReadsSlurmArraysOfAnyBaseAndStep) {
    using Env = std::map<std::string, std::string>;
    auto shard = [](const Env& e, const char* text = "auto") {
        auto s = texkit::resolve_shard(text, env_of(e));
        return s ? std::to_string(s->index) + "/" + std::to_string(s->count)
                 : "error: " + s.error().message;
    };
    // --array=0-7, task 3; --array=1-8, task 4 (the same fourth task); --array=0-14:2.
    EXPECT_EQ(shard({{"SLURM_ARRAY_TASK_ID", "3"},
                     {"SLURM_ARRAY_TASK_COUNT", "8"},
                     {"SLURM_ARRAY_TASK_MIN", "0"}}),
              "3/8");
    EXPECT_EQ(shard({{"SLURM_ARRAY_TASK_ID", "4"},
                     {"SLURM_ARRAY_TASK_COUNT", "8"},
                     {"SLURM_ARRAY_TASK_MIN", "1"}}),
              "3/8");
    EXPECT_EQ(shard({{"SLURM_ARRAY_TASK_ID", "6"},
                     {"SLURM_ARRAY_TASK_COUNT", "8"},
                     {"SLURM_ARRAY_TASK_MIN", "0"},
                     {"SLURM_ARRAY_TASK_STEP", "2"}}),
              "3/8");
    EXPECT_EQ(
        shard({{"SLURM_ARRAY_TASK_ID", "2"}, {"SLURM_ARRAY_TASK_COUNT", "4"}}, "auto/4"),
        "2/4");
    // A count that disagrees, an array with gaps (--array=1,5,9), garbage: errors.
    EXPECT_NE(
        shard({{"SLURM_ARRAY_TASK_ID", "2"}, {"SLURM_ARRAY_TASK_COUNT", "4"}}, "auto/5")
            .find("error: "),
        std::string::npos);
    EXPECT_NE(shard({{"SLURM_ARRAY_TASK_ID", "9"},
                     {"SLURM_ARRAY_TASK_COUNT", "3"},
                     {"SLURM_ARRAY_TASK_MIN", "1"}})
                  .find("0 <= I < N"),
              std::string::npos);
    EXPECT_NE(shard({{"SLURM_ARRAY_TASK_ID", "x"}, {"SLURM_ARRAY_TASK_COUNT", "3"}})
                  .find("not integers"),
              std::string::npos);
    // Kubernetes Indexed Jobs: the index from the environment, the count given.
    EXPECT_EQ(shard({{"JOB_COMPLETION_INDEX", "5"}}, "auto/6"), "5/6");
    EXPECT_NE(shard({{"JOB_COMPLETION_INDEX", "5"}}).find("auto/N"), std::string::npos);
    EXPECT_NE(shard({{"JOB_COMPLETION_INDEX", "6"}}, "auto/6").find("0 <= I < N"),
              std::string::npos);
    EXPECT_NE(shard({}).find("neither"), std::string::npos);
    EXPECT_NE(shard({}, "auto/x").find("auto/N"), std::string::npos);
    // Explicit I/N ignores the environment.
    EXPECT_EQ(shard({{"JOB_COMPLETION_INDEX", "5"}}, "1/3"), "1/3");
}

}  // namespace
