// texgen batch end to end (real child processes), N shards as separate processes, the
// CMake asset-step sample built against an installed texkit, and a job array on a
// one-node Slurm started on localhost (skipped, saying why, where Slurm is missing).
#include <OpenImageIO/imageio.h>
#include <fcntl.h>
#include <sys/stat.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "support/test_util.h"
#include "texkit/core/image.h"
#include "texkit/io/io.h"

namespace {

using texkit_test::slurp;
using texkit_test::spit;

namespace fs = std::filesystem;
using nlohmann::json;
using texkit_test::quote;
using texkit_test::run;
using texkit_test::TempDir;

const std::string kTexgen = TEXGEN_EXE;

// A small RGB image, different for every seed.
void write_input(const std::string& path, unsigned seed, int w = 24, int h = 20) {
    fs::create_directories(fs::path(path).parent_path());
    auto img = texkit_test::random_image(w, h, 3, seed);
    ASSERT_TRUE(texkit::write_image(path, img.cview()).ok()) << path;
}

int mip_levels(const std::string& path) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) return 0;
    int n = 0;
    while (in->seek_subimage(0, n)) ++n;
    return n;
}

// n jobs: mipmaps of in/tK.png into out/tK.exr, every fourth one a noise job instead.
std::string manifest_text(int n) {
    json jobs = json::array();
    for (int k = 0; k < n; ++k) {
        const std::string id = std::string("t").append(std::to_string(k));
        if (k % 4 == 3)
            jobs.push_back(
                {{"id", id},
                 {"command", "noise"},
                 {"output", "out/" + id + ".png"},
                 {"options", {{"size", "16x16"}, {"seed", k}, {"filter", nullptr}}}});
        else
            jobs.push_back({{"id", id},
                            {"input", "in/" + id + ".png"},
                            {"output", "out/" + id + ".exr"}});
    }
    return json{{"version", 1},
                {"defaults", {{"command", "mipmap"}, {"options", {{"filter", "tent"}}}}},
                {"jobs", jobs}}
        .dump(1);
}

void make_project(const TempDir& dir, int n) {
    spit(dir.file("m.json"), manifest_text(n));
    for (int k = 0; k < n; ++k)
        if (k % 4 != 3)
            write_input(dir.file("in/t" + std::to_string(k) + ".png"), unsigned(k) + 1);
}

json parse_json(const std::string& text) {
    try {
        return json::parse(text);
    } catch (const json::exception& e) {
        ADD_FAILURE() << e.what() << " in:\n" << text;
        return json::object();
    }
}

std::map<std::string, std::string> job_statuses(const json& summary) {
    std::map<std::string, std::string> m;
    for (const auto& j : summary["jobs"]) m[j["id"]] = j["status"];
    return m;
}

TEST(BatchCli, RunsSkipsUpToDateAndRedoesOnlyChangedInputs) {
    TempDir dir;
    make_project(dir, 4);
    const std::string cmd = quote(kTexgen) + " batch " + quote(dir.file("m.json"));
    auto r1 = run(cmd + " --jobs 2 --json");
    ASSERT_EQ(r1.exit_code, 0) << r1.err << r1.out;
    EXPECT_EQ(r1.err, "");
    auto s1 = parse_json(r1.out);
    EXPECT_EQ(s1["status"], "ok");
    EXPECT_EQ(s1["ran"], 4);
    for (const auto& [id, st] : job_statuses(s1)) EXPECT_EQ(st, "ok") << id;
    // 24x20 -> 24x20, 12x10, 6x5, 3x2, 1x1.
    EXPECT_EQ(mip_levels(dir.file("out/t0.exr")), 5);
    EXPECT_TRUE(fs::exists(dir.file("out/t3.png")));
    EXPECT_TRUE(fs::exists(dir.file("out/.t0.exr.texkit-batch")));
    EXPECT_EQ(s1["jobs"][0]["output"], dir.file("out/t0.exr"));

    auto r2 = run(cmd + " --json");
    ASSERT_EQ(r2.exit_code, 0) << r2.err;
    auto s2 = parse_json(r2.out);
    EXPECT_EQ(s2["up_to_date"], 4);
    EXPECT_EQ(s2["ran"], 0);

    const std::string before = slurp(dir.file("out/t1.exr"));
    write_input(dir.file("in/t2.png"), 99);
    auto r3 = run(cmd + " --json");
    ASSERT_EQ(r3.exit_code, 0) << r3.err;
    auto st3 = job_statuses(parse_json(r3.out));
    for (const auto& [id, st] : st3) EXPECT_EQ(st, id == "t2" ? "ok" : "up-to-date") << id;

    // Outputs do not depend on the thread count or the number of jobs at once.
    auto r4 = run(cmd + " --force --jobs 3 --threads 2 -q");
    ASSERT_EQ(r4.exit_code, 0) << r4.err;
    EXPECT_EQ(r4.out, "");
    EXPECT_EQ(slurp(dir.file("out/t1.exr")), before);
}

TEST(BatchCli, ManifestOptionsBecomeTheToolsOwnFlags) {
    TempDir dir;
    write_input(dir.file("in/a.png"), 7, 32, 32);
    // "max-levels": 2 -> --max-levels 2; "q": true -> -q; false drops --levels-as-files;
    // raw args come after the options.
    spit(dir.file("m.json"), R"({"jobs": [{"command": "mipmap", "input": "in/a.png",
        "output": "out/a.tif", "options": {"max-levels": 2, "q": true,
        "levels-as-files": false}, "args": ["--filter", "box"]}]})");
    auto r = run(quote(kTexgen) + " batch " + quote(dir.file("m.json")) + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(mip_levels(dir.file("out/a.tif")), 2);
    // A flag the subcommand does not have fails the job with the subcommand's message.
    spit(dir.file("bad.json"), R"({"jobs": [{"command": "mipmap", "input": "in/a.png",
        "output": "out/b.exr", "options": {"no-such-flag": 1}}]})");
    auto b = run(quote(kTexgen) + " batch " + quote(dir.file("bad.json")) + " --json");
    EXPECT_EQ(b.exit_code, 2) << b.err;
    EXPECT_NE(b.out.find("no-such-flag"), std::string::npos) << b.out;
    EXPECT_FALSE(fs::exists(dir.file("out/b.exr")));
}

TEST(BatchCli, FailedJobsGiveNonZeroExitOneLineAndTheirErrors) {
    TempDir dir;
    make_project(dir, 3);
    fs::remove(dir.file("in/t1.png"));
    spit(dir.file("in/t2.png"), "not a png");
    const std::string cmd = quote(kTexgen) + " batch " + quote(dir.file("m.json"));
    // Without --keep-going, one job at a time: the jobs after the first failure do not run.
    auto r = run(cmd + " --jobs 1 --json");
    EXPECT_EQ(r.exit_code, 3) << r.err;
    EXPECT_EQ(texkit_test::count_lines(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find("texgen batch: error: 1 of 3 jobs failed; first: t1"),
              std::string::npos)
        << r.err;
    auto st = job_statuses(parse_json(r.out));
    EXPECT_EQ(st["t0"], "ok");
    EXPECT_EQ(st["t1"], "failed");
    EXPECT_EQ(st["t2"], "not-run");

    auto k = run(cmd + " --keep-going --json --summary " + quote(dir.file("summary.json")));
    EXPECT_EQ(k.exit_code, 3) << k.err;
    auto s = parse_json(k.out);
    EXPECT_EQ(parse_json(slurp(dir.file("summary.json"))), s);
    EXPECT_EQ(s["status"], "error");
    EXPECT_EQ(s["failed"], 2);
    EXPECT_EQ(s["up_to_date"], 1);
    const json& t2 = s["jobs"][2];
    EXPECT_EQ(t2["status"], "failed");
    EXPECT_EQ(t2["exit_code"], 3);  // the tool's own exit code: unreadable input
    EXPECT_NE(t2["error"].get<std::string>().find("texgen mipmap: error:"),
              std::string::npos)
        << t2["error"];
    EXPECT_FALSE(fs::exists(dir.file("out/t2.exr")));
    EXPECT_FALSE(fs::exists(dir.file("out/.t2.exr.texkit-batch")));

    // Manifest errors are usage/input errors of batch itself.
    spit(dir.file("bad.json"), R"({"jobs": [{"command": "mipmap", "input": "a.png"}]})");
    auto b = run(quote(kTexgen) + " batch " + quote(dir.file("bad.json")));
    EXPECT_EQ(b.exit_code, 2);
    EXPECT_NE(b.err.find("no \"output\""), std::string::npos) << b.err;
    // texgen's rules: the output is the job's "output", never an option.
    spit(dir.file("o.json"), R"({"jobs": [{"command": "mipmap", "input": "in/t0.png",
        "output": "out/o.exr", "options": {"output": "elsewhere.exr"}}]})");
    auto o = run(quote(kTexgen) + " batch " + quote(dir.file("o.json")));
    EXPECT_EQ(o.exit_code, 2);
    EXPECT_EQ(texkit_test::count_lines(o.err), 1u) << o.err;
    EXPECT_NE(o.err.find("'output' is not an option"), std::string::npos) << o.err;
    EXPECT_FALSE(fs::exists(dir.file("out/o.exr")));
    auto n = run(quote(kTexgen) + " batch " + quote(dir.file("none.json")));
    EXPECT_EQ(n.exit_code, 3);
    auto sh = run(quote(kTexgen) + " batch " + quote(dir.file("m.json")) + " --shard 3/3");
    EXPECT_EQ(sh.exit_code, 2);
    EXPECT_NE(sh.err.find("0 <= I < N"), std::string::npos) << sh.err;
}

// Checks that the summaries of N shards together ran every job of `manifest` exactly
// once with status ok, and that every output exists.
void expect_exactly_once(const TempDir& dir, int n_jobs,
                         const std::vector<json>& summaries) {
    std::map<std::string, int> ran;
    size_t total = 0;
    for (const auto& s : summaries) {
        EXPECT_EQ(s["status"], "ok");
        EXPECT_EQ(s["manifest_jobs"], n_jobs);
        for (const auto& j : s["jobs"]) {
            EXPECT_EQ(j["status"], "ok") << j.dump();
            ++ran[j["id"]];
            ++total;
            EXPECT_TRUE(fs::exists(j["output"].get<std::string>())) << j["output"];
        }
    }
    EXPECT_EQ(total, size_t(n_jobs));
    EXPECT_EQ(ran.size(), size_t(n_jobs));
    for (int k = 0; k < n_jobs; ++k)
        EXPECT_EQ(ran[std::string("t").append(std::to_string(k))], 1) << k;
    (void)dir;
}

TEST(BatchCli, ShardsAsSeparateProcessesDoEveryJobExactlyOnce) {
    const int kJobs = 6, kShards = 3;
    TempDir dir;
    make_project(dir, kJobs);
    // All shards at once, as separate processes (as on separate machines).
    std::string script;
    for (int i = 0; i < kShards; ++i)
        script += quote(kTexgen) + " batch " + quote(dir.file("m.json")) + " -q --shard " +
                  std::to_string(i) + "/" + std::to_string(kShards) + " --summary " +
                  quote(dir.file("s" + std::to_string(i) + ".json")) + " & ";
    script += "wait";
    spit(dir.file("shards.sh"), script + "\n");
    auto r = run("sh " + quote(dir.file("shards.sh")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::vector<json> summaries;
    for (int i = 0; i < kShards; ++i) {
        summaries.push_back(parse_json(slurp(dir.file("s" + std::to_string(i) + ".json"))));
        EXPECT_EQ(summaries.back()["shard"],
                  std::to_string(i) + "/" + std::to_string(kShards));
    }
    expect_exactly_once(dir, kJobs, summaries);

    // The same manifest unsharded in another folder (relative paths) gives the same bytes.
    TempDir other;
    make_project(other, kJobs);
    auto whole = run(quote(kTexgen) + " batch " + quote(other.file("m.json")) + " -q -j 2");
    ASSERT_EQ(whole.exit_code, 0) << whole.err;
    for (int k = 0; k < kJobs; ++k) {
        const std::string name =
            "out/t" + std::to_string(k) + (k % 4 == 3 ? ".png" : ".exr");
        EXPECT_EQ(slurp(dir.file(name)), slurp(other.file(name))) << name;
    }
    // Shards see the others' finished work as up to date: nothing runs twice.
    auto again = run(quote(kTexgen) + " batch " + quote(dir.file("m.json")) + " --json");
    ASSERT_EQ(again.exit_code, 0) << again.err;
    EXPECT_EQ(parse_json(again.out)["up_to_date"], kJobs);
}

TEST(BatchCli, InProcessAndIsolatedJobsWriteTheSameBytes) {
    const int kJobs = 5;
    TempDir in_process, isolated;
    make_project(in_process, kJobs);
    make_project(isolated, kJobs);
    auto a =
        run(quote(kTexgen) + " batch " + quote(in_process.file("m.json")) + " -q -j 2");
    ASSERT_EQ(a.exit_code, 0) << a.err;
    auto b = run(quote(kTexgen) + " batch " + quote(isolated.file("m.json")) +
                 " -q -j 2 --isolate");
    ASSERT_EQ(b.exit_code, 0) << b.err;
    for (int k = 0; k < kJobs; ++k) {
        const std::string name =
            "out/t" + std::to_string(k) + (k % 4 == 3 ? ".png" : ".exr");
        ASSERT_TRUE(fs::exists(in_process.file(name))) << name;
        EXPECT_EQ(slurp(in_process.file(name)), slurp(isolated.file(name))) << name;
    }
    // A failing job gives the same one-line error either way (its tool's own line).
    spit(in_process.file("in/t1.png"), "not a png");
    spit(isolated.file("in/t1.png"), "not a png");
    auto fa =
        run(quote(kTexgen) + " batch " + quote(in_process.file("m.json")) + " --json");
    auto fb = run(quote(kTexgen) + " batch " + quote(isolated.file("m.json")) +
                  " --json --isolate");
    EXPECT_EQ(fa.exit_code, 3) << fa.err;
    EXPECT_EQ(fb.exit_code, 3) << fb.err;
    const json ja = parse_json(fa.out)["jobs"][1], jb = parse_json(fb.out)["jobs"][1];
    EXPECT_EQ(ja["exit_code"], 3);
    EXPECT_NE(ja["error"].get<std::string>().find("texgen mipmap: error: "),
              std::string::npos)
        << ja["error"];
    EXPECT_EQ(ja["error"].get<std::string>().substr(0, 22),
              jb["error"].get<std::string>().substr(0, 22));
    EXPECT_EQ(texkit_test::count_lines(fa.err), 1u) << fa.err;
}

TEST(BatchCli, ShardAutoReadsTheJobArrayEnvironment) {
    const int kJobs = 6;
    TempDir dir;
    make_project(dir, kJobs);
    std::vector<json> summaries;
    // A Slurm array --array=1-3 (1-based task ids): tasks 1, 2, 3 are shards 0, 1, 2.
    for (int task = 1; task <= 3; ++task) {
        const std::string env = "env SLURM_ARRAY_TASK_ID=" + std::to_string(task) +
                                " SLURM_ARRAY_TASK_MIN=1 SLURM_ARRAY_TASK_COUNT=3 ";
        auto r = run(env + quote(kTexgen) + " batch " + quote(dir.file("m.json")) +
                     " --shard auto --json");
        ASSERT_EQ(r.exit_code, 0) << r.err;
        summaries.push_back(parse_json(r.out));
        EXPECT_EQ(summaries.back()["shard"], std::to_string(task - 1) + "/3");
    }
    expect_exactly_once(dir, kJobs, summaries);
    // Kubernetes: the index from JOB_COMPLETION_INDEX, the count on the command line.
    auto k = run("env JOB_COMPLETION_INDEX=1 " + quote(kTexgen) + " batch " +
                 quote(dir.file("m.json")) + " --shard auto/2 --dry-run --json");
    ASSERT_EQ(k.exit_code, 0) << k.err;
    EXPECT_EQ(parse_json(k.out)["shard"], "1/2");
    auto none = run("env -u SLURM_ARRAY_TASK_ID -u JOB_COMPLETION_INDEX " + quote(kTexgen) +
                    " batch " + quote(dir.file("m.json")) + " --shard auto");
    EXPECT_EQ(none.exit_code, 2);
    EXPECT_EQ(texkit_test::count_lines(none.err), 1u) << none.err;
    EXPECT_NE(none.err.find("--shard"), std::string::npos) << none.err;
}

// The build folder holding the texgen under test: <build>/tools/texgen.
fs::path build_dir() {
    return fs::path(kTexgen).parent_path().parent_path();
}

struct Stamp {
    ino_t inode = 0;
    int64_t mtime_ns = 0;
    bool operator==(const Stamp& o) const {
        return inode == o.inode && mtime_ns == o.mtime_ns;
    }
};
Stamp stamp_of(const std::string& p) {
    struct stat st {};
    if (::stat(p.c_str(), &st) != 0) return {};
    return {st.st_ino, int64_t(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec};
}

TEST(CmakeAssetStep, ConsumerBuildsAgainstInstalledTexkitAndRebuildsOnlyWhatChanged) {
    TempDir dir;
    const std::string prefix = dir.file("prefix");
    auto inst = run("cmake --install " + quote(build_dir().string()) + " --prefix " +
                    quote(prefix));
    ASSERT_EQ(inst.exit_code, 0) << inst.out << inst.err;
    ASSERT_TRUE(fs::exists(prefix + "/lib/cmake/texkit/texkitTextures.cmake"));

    const fs::path sample = fs::path(TEXKIT_SOURCE_DIR) / "samples" / "cmake-asset-step";
    for (const std::string gen : {"Ninja", "Unix Makefiles"}) {
        SCOPED_TRACE(gen);
        const std::string proj =
            dir.file("proj-" + std::string(gen == "Ninja" ? "ninja" : "make"));
        const std::string bld = proj + "/build";
        fs::copy(sample, proj, fs::copy_options::recursive);
        const std::string configure = "cmake -S " + quote(proj) + " -B " + quote(bld) +
                                      " -G " + quote(gen) +
                                      " -DCMAKE_PREFIX_PATH=" + quote(prefix) +
                                      // the compiler texkit was built with (a
                                      // sanitizer build's runtime must match)
                                      " -DCMAKE_CXX_COMPILER=" + quote(TEXKIT_CXX_COMPILER);
        const std::string build = "cmake --build " + quote(bld) + " -j 2";
        auto c = run(configure);
        ASSERT_EQ(c.exit_code, 0) << c.out << c.err;
        auto b = run(build);
        ASSERT_EQ(b.exit_code, 0) << b.out << b.err;
        const std::vector<std::string> outs = {"brick.exr", "grass.exr", "sky.exr",
                                               "bumps_n.png"};
        std::map<std::string, Stamp> t0;
        for (const auto& o : outs) {
            t0[o] = stamp_of(bld + "/textures/" + o);
            ASSERT_NE(t0[o].inode, 0u) << o << " not built:\n" << b.out;
        }
        EXPECT_EQ(mip_levels(bld + "/textures/brick.exr"), 6);  // 32x32 -> 1x1
        auto info = run(quote(bld + "/texkit_info"));
        EXPECT_EQ(info.exit_code, 0) << info.err;
        EXPECT_EQ(info.out.rfind("texkit 0.", 0), 0u) << info.out;

        // Nothing changed: nothing runs.
        auto noop = run(build);
        ASSERT_EQ(noop.exit_code, 0);
        for (const auto& o : outs) EXPECT_EQ(stamp_of(bld + "/textures/" + o), t0[o]) << o;

        // Touch one input: only its texture is redone (a new file: the tool renames
        // a finished temporary into place).
        auto t = run("touch " + quote(proj + "/textures/grass.png"));
        ASSERT_EQ(t.exit_code, 0);
        auto b2 = run(build);
        ASSERT_EQ(b2.exit_code, 0) << b2.out << b2.err;
        for (const auto& o : outs) {
            const bool redone = !(stamp_of(bld + "/textures/" + o) == t0[o]);
            EXPECT_EQ(redone, o == "grass.exr") << o << "\n" << b2.out;
        }
        EXPECT_NE(b2.out.find("texkit mipmap grass.exr"), std::string::npos) << b2.out;
        EXPECT_EQ(b2.out.find("texkit mipmap brick.exr"), std::string::npos) << b2.out;

        // Change the albedo textures' option: those three are redone, the normal map not.
        std::map<std::string, Stamp> t1;
        for (const auto& o : outs) t1[o] = stamp_of(bld + "/textures/" + o);
        auto c3 = run(configure + " -DALBEDO_FILTER=tent");
        ASSERT_EQ(c3.exit_code, 0) << c3.err;
        auto b3 = run(build);
        ASSERT_EQ(b3.exit_code, 0) << b3.out << b3.err;
        for (const auto& o : outs) {
            const bool redone = !(stamp_of(bld + "/textures/" + o) == t1[o]);
            EXPECT_EQ(redone, o != "bumps_n.png") << o << "\n" << b3.out;
        }
    }
}

// ---- Slurm: a one-node cluster on localhost, configured and started by the test ----

bool is_root() {
    return ::geteuid() == 0;
}

std::string sh_out(const std::string& cmd) {
    auto r = run(cmd);
    return r.out;
}

class LocalSlurm {
public:
    // Starts munged, slurmctld and slurmd with every path under `dir`. On failure
    // returns false and sets why.
    bool start(const TempDir& dir, std::string* why) {
        m_dir = dir.path().string();
        for (const char* sub : {"state", "spool", "log", "run", "munge"})
            fs::create_directories(dir.path() / sub);
        const std::string key = "/etc/munge/munge.key";
        if (!fs::exists(key)) {
            *why = key + " is missing (the Debian munge package creates it)";
            return false;
        }
        m_socket = m_dir + "/munge/munge.socket";
        auto m = run("munged --force --socket=" + quote(m_socket) + " --key-file=" + key +
                     " --pid-file=" + quote(m_dir + "/munge/munged.pid") +
                     " --log-file=" + quote(m_dir + "/log/munged.log") +
                     " --seed-file=" + quote(m_dir + "/munge/seed"));
        if (m.exit_code != 0) {
            *why = "munged did not start: " + m.err + slurp(m_dir + "/log/munged.log");
            return false;
        }
        m_munged_pid = std::atoi(slurp(m_dir + "/munge/munged.pid").c_str());
        const std::string host = [] {
            std::string h = sh_out("hostname -s");
            while (!h.empty() && (h.back() == '\n' || h.back() == ' ')) h.pop_back();
            return h;
        }();
        // Ports from the pid so that concurrent runs do not collide.
        const int port = 20000 + int(::getpid() % 20000) * 2 % 20000;
        m_conf = m_dir + "/slurm.conf";
        spit(m_conf,
             "ClusterName=texkit\n"
             "SlurmctldHost=" +
                 host +
                 "(127.0.0.1)\n"
                 "SlurmctldPort=" +
                 std::to_string(port) +
                 "\n"
                 "SlurmdPort=" +
                 std::to_string(port + 1) +
                 "\n"
                 "AuthType=auth/munge\nCredType=cred/munge\n"
                 "AuthInfo=socket=" +
                 m_socket +
                 "\n"
                 "SlurmUser=root\nSlurmdUser=root\n"
                 "StateSaveLocation=" +
                 m_dir +
                 "/state\n"
                 "SlurmdSpoolDir=" +
                 m_dir +
                 "/spool\n"
                 "SlurmctldPidFile=" +
                 m_dir +
                 "/run/slurmctld.pid\n"
                 "SlurmdPidFile=" +
                 m_dir +
                 "/run/slurmd.pid\n"
                 "SlurmctldLogFile=" +
                 m_dir +
                 "/log/slurmctld.log\n"
                 "SlurmdLogFile=" +
                 m_dir +
                 "/log/slurmd.log\n"
                 "ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\n"
                 "MpiDefault=none\nSwitchType=switch/none\n"
                 "SchedulerType=sched/backfill\nSelectType=select/cons_tres\n"
                 "SelectTypeParameters=CR_Core\nReturnToService=2\n"
                 "JobCompType=jobcomp/none\nAccountingStorageType=accounting_storage/none\n"
                 "SlurmctldTimeout=30\nSlurmdTimeout=30\nInactiveLimit=0\nMinJobAge=300\n"
                 "NodeName=" +
                 host +
                 " NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN\n"
                 "PartitionName=texkit Nodes=" +
                 host + " Default=YES MaxTime=INFINITE State=UP\n");
        setenv("SLURM_CONF", m_conf.c_str(), 1);
        m_ctld_pid = spawn("slurmctld -D -i -f " + quote(m_conf));
        m_slurmd_pid = spawn("slurmd -D -f " + quote(m_conf));
        // Wait (up to 30 s) for the node to be idle.
        for (int i = 0; i < 60; ++i) {
            const std::string state = sh_out("sinfo -h -o %T 2>/dev/null");
            if (state.find("idle") != std::string::npos) return true;
            ::usleep(500000);
        }
        *why = "the node did not become idle; slurmctld log:\n" +
               slurp(m_dir + "/log/slurmctld.log") + "\nslurmd log:\n" +
               slurp(m_dir + "/log/slurmd.log");
        return false;
    }

    ~LocalSlurm() {
        for (int pid : {m_slurmd_pid, m_ctld_pid, m_munged_pid})
            if (pid > 0) ::kill(pid, SIGTERM);
        for (int pid : {m_slurmd_pid, m_ctld_pid})
            if (pid > 0) ::waitpid(pid, nullptr, 0);
        unsetenv("SLURM_CONF");
    }

private:
    // Starts a daemon in the foreground mode as our own child; returns its pid.
    static int spawn(const std::string& cmd) {
        const pid_t pid = ::fork();
        if (pid == 0) {
            ::setsid();
            const int null = ::open("/dev/null", O_RDWR);
            ::dup2(null, 0);
            ::dup2(null, 1);
            ::dup2(null, 2);
            ::execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), (char*)nullptr);
            ::_exit(127);
        }
        return int(pid);
    }

    std::string m_dir, m_socket, m_conf;
    int m_munged_pid = 0, m_ctld_pid = 0, m_slurmd_pid = 0;
};

TEST(BatchSlurm, JobArrayOnLocalhostDoesEveryJobExactlyOnce) {
    for (const char* p : {"munged", "slurmctld", "slurmd", "sbatch", "sinfo"})
        if (!texkit_test::have_program(p))
            GTEST_SKIP() << "SKIPPED: Slurm is not installed (no " << p
                         << "); Debian packages: slurmctld slurmd slurm-client munge";
    if (!is_root()) GTEST_SKIP() << "SKIPPED: starting slurmctld/slurmd here needs root";
    const int kJobs = 6, kShards = 3;
    TempDir dir;
    make_project(dir, kJobs);
    LocalSlurm slurm;
    std::string why;
    if (!slurm.start(dir, &why)) GTEST_SKIP() << "SKIPPED: Slurm could not start: " << why;

    spit(dir.file("array.sh"),
         "#!/bin/sh\nexec " + quote(kTexgen) + " batch " + quote(dir.file("m.json")) +
             " -q --shard \"$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT\" --summary " +
             quote(dir.file("summary-")) + "\"$SLURM_ARRAY_TASK_ID\".json\n");
    // sbatch --wait polls only every ~10 s; poll squeue twice a second instead.
    auto r =
        run("sbatch --parsable --array=0-" + std::to_string(kShards - 1) +
            " --ntasks=1 --cpus-per-task=1 --output=" + quote(dir.file("task-%a.log")) +
            " " + quote(dir.file("array.sh")));
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    const std::string job_id = r.out.substr(0, r.out.find_first_of(";\n"));
    bool done = false;
    for (int i = 0; i < 120 && !done; ++i) {
        done = sh_out("squeue -h -j " + job_id + " -o %T 2>/dev/null").empty();
        if (!done) ::usleep(500000);
    }
    ASSERT_TRUE(done) << "array job " << job_id << " still queued after 60 s";
    std::vector<json> summaries;
    for (int i = 0; i < kShards; ++i) {
        const std::string p = dir.file("summary-" + std::to_string(i) + ".json");
        ASSERT_TRUE(fs::exists(p))
            << p << ": " << slurp(dir.file("task-" + std::to_string(i) + ".log"));
        summaries.push_back(parse_json(slurp(p)));
        EXPECT_EQ(summaries.back()["shard"],
                  std::to_string(i) + "/" + std::to_string(kShards));
    }
    expect_exactly_once(dir, kJobs, summaries);
}

}  // namespace
