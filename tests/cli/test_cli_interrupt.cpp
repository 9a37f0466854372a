// Interrupted and concurrent runs (texkit/io/interrupt.h, docs/security.md):
//  - SIGINT / SIGTERM / SIGHUP while a large job is writing leave the previous output
//    byte-identical and no temporary file, and the tool dies of that signal;
//  - two processes writing the same output at once leave a valid file equal to one of
//    the two results (rename is atomic; each writer has its own temporary);
//  - the temporary-file registry itself (register, sweep, unregister, overflow).
#include <OpenImageIO/imageio.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "support/test_util.h"
#include "texkit/io/interrupt.h"
#include "texkit/io/io.h"

namespace fs = std::filesystem;
using namespace texkit_test;
namespace OIIO = OIIO_NAMESPACE;

namespace {

// A float image large enough that building its mip chain takes a while (a second or
// more in a Release build), written once per test binary.
const std::string& big_input(const TempDir& d) {
    static std::string path;
    path = d.file("big.exr");
    texkit::Image img = random_image(2048, 2048, 4, 7);
    texkit::WriteOptions o;
    o.type = texkit::PixelType::Half;
    o.compression = "none";
    EXPECT_TRUE(texkit::write_image(path, img.cview(), o).ok());
    return path;
}

class Interrupt : public ::testing::TestWithParam<int> {};

TEST_P(Interrupt, MidWriteSignalKeepsPreviousOutputAndRemovesTemporaries) {
    const int sig = GetParam();
    TempDir d;
    const std::string big = big_input(d);
    const std::string out = d.file("out.exr");
    const std::string sample =
        std::string(TEXKIT_SOURCE_DIR) + "/samples/checker_gradient.png";
    ASSERT_EQ(
        run(quote(TEXGEN_EXE) + " mipmap " + quote(sample) + " -o " + quote(out) + " -q")
            .exit_code,
        0);
    const std::string before = slurp(out);
    ASSERT_FALSE(before.empty());

    const pid_t pid =
        texkit_test::spawn_quiet({TEXGEN_EXE, "mipmap", big, "-o", out, "--filter",
                                  "lanczos3", "--type", "float", "--threads", "1"});
    ASSERT_GT(pid, 0);
    // Wait until the temporary exists (the write has begun), then let it grow a little.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    bool seen = false;
    int status = 0;
    bool exited = false;
    while (std::chrono::steady_clock::now() < deadline) {
        if (count_temp_files(d.path()) > 0) {
            seen = true;
            break;
        }
        if (waitpid(pid, &status, WNOHANG) == pid) {
            exited = true;
            break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    ASSERT_FALSE(exited) << "the job ended before its temporary file appeared";
    ASSERT_TRUE(seen) << "no temporary file within 120 s";
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    ASSERT_EQ(kill(pid, sig), 0);
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    if (WIFEXITED(status)) {
        // Only if the job finished between the check above and the signal (it must not:
        // the input is large); then the new output must at least be complete.
        ADD_FAILURE() << "the job exited with " << WEXITSTATUS(status)
                      << " before the signal";
    } else {
        ASSERT_TRUE(WIFSIGNALED(status));
        EXPECT_EQ(WTERMSIG(status), sig) << "the tool re-raises the signal it got";
        EXPECT_EQ(slurp(out), before) << "the previous output changed";
    }
    EXPECT_EQ(count_temp_files(d.path()), 0u) << "temporary file left behind";
}

INSTANTIATE_TEST_SUITE_P(Signals, Interrupt, ::testing::Values(SIGINT, SIGTERM, SIGHUP),
                         [](const auto& info) {
                             return std::string(info.param == SIGINT    ? "SIGINT"
                                                : info.param == SIGTERM ? "SIGTERM"
                                                                        : "SIGHUP");
                         });

TEST(ConcurrentWriters, TwoProcessesOnOneOutputLeaveOneOfTheTwoResults) {
    TempDir d;
    // Two different inputs; reference outputs made one at a time.
    texkit::WriteOptions o;
    o.type = texkit::PixelType::Half;
    const std::string a = d.file("a.exr"), b = d.file("b.exr");
    ASSERT_TRUE(texkit::write_image(a, random_image(1024, 1024, 3, 1).cview(), o).ok());
    ASSERT_TRUE(texkit::write_image(b, random_image(1024, 1024, 3, 2).cview(), o).ok());
    const std::string ra = d.file("ref_a.exr"), rb = d.file("ref_b.exr");
    for (auto [in, ref] : {std::pair{a, ra}, std::pair{b, rb}})
        ASSERT_EQ(run(quote(TEXGEN_EXE) + " mipmap " + quote(in) + " -o " + quote(ref) +
                      " -q --threads 1")
                      .exit_code,
                  0);
    // Byte-identical outputs for identical jobs (no timestamps in the file), so "equal
    // to one of the results" can be checked on bytes.
    ASSERT_EQ(run(quote(TEXGEN_EXE) + " mipmap " + quote(a) + " -o " +
                  d.file("ref_a2.exr") + " -q --threads 1")
                  .exit_code,
              0);
    ASSERT_EQ(slurp(ra), slurp(d.file("ref_a2.exr")));
    const std::string ea = slurp(ra), eb = slurp(rb);
    ASSERT_NE(ea, eb);
    const std::string out = d.file("shared.exr");
    for (int round = 0; round < 4; ++round) {
        const pid_t p1 = texkit_test::spawn_quiet(
            {TEXGEN_EXE, "mipmap", a, "-o", out, "-q", "--threads", "1"});
        const pid_t p2 = texkit_test::spawn_quiet(
            {TEXGEN_EXE, "mipmap", b, "-o", out, "-q", "--threads", "1"});
        ASSERT_GT(p1, 0);
        ASSERT_GT(p2, 0);
        int s1 = 0, s2 = 0;
        ASSERT_EQ(waitpid(p1, &s1, 0), p1);
        ASSERT_EQ(waitpid(p2, &s2, 0), p2);
        EXPECT_TRUE(WIFEXITED(s1) && WEXITSTATUS(s1) == 0);
        EXPECT_TRUE(WIFEXITED(s2) && WEXITSTATUS(s2) == 0);
        const std::string got = slurp(out);
        EXPECT_TRUE(got == ea || got == eb)
            << "round " << round << ": a mix of two writers";
        auto in = OIIO::ImageInput::open(out);
        ASSERT_TRUE(in) << "round " << round;
        EXPECT_EQ(in->spec().width, 1024);
        EXPECT_EQ(count_temp_files(d.path()), 0u);
    }
}

TEST(TempFileRegistry, SweepRemovesRegisteredFilesAndUnregisterForgetsThem) {
    TempDir d;
    const size_t before = texkit::pending_temp_files();
    const std::string f1 = d.file("t1"), f2 = d.file("t2");
    std::ofstream(f1) << "x";
    std::ofstream(f2) << "y";
    const int s1 = texkit::register_temp_file(f1.c_str());
    const int s2 = texkit::register_temp_file(f2.c_str());
    ASSERT_GE(s1, 0);
    ASSERT_GE(s2, 0);
    EXPECT_NE(s1, s2);
    EXPECT_EQ(texkit::pending_temp_files(), before + 2);
    texkit::unregister_temp_file(s2);
    EXPECT_EQ(texkit::pending_temp_files(), before + 1);
    EXPECT_EQ(texkit::remove_pending_temp_files(), 1);
    EXPECT_FALSE(fs::exists(f1));
    EXPECT_TRUE(fs::exists(f2)) << "an unregistered file is not touched";
    texkit::unregister_temp_file(s1);
    EXPECT_EQ(texkit::pending_temp_files(), before);
    // Too long a path is not registered (-1), and -1 is ignored by unregister.
    const std::string longp(texkit::kMaxTempPathLength + 5, 'a');
    EXPECT_EQ(texkit::register_temp_file(longp.c_str()), -1);
    texkit::unregister_temp_file(-1);
    // A full registry refuses further paths without failing the writers.
    std::vector<int> slots;
    for (size_t i = 0; i < texkit::kMaxPendingTempFiles + 3; ++i)
        slots.push_back(texkit::register_temp_file(f2.c_str()));
    EXPECT_EQ(std::count(slots.begin(), slots.end(), -1), 3 + long(before));
    for (int s : slots) texkit::unregister_temp_file(s);
    EXPECT_EQ(texkit::pending_temp_files(), before);
}

TEST(TempFileRegistry, AtomicFileRegistersItsTemporaryUntilCommitOrDestruction) {
    TempDir d;
    const size_t before = texkit::pending_temp_files();
    {
        texkit::AtomicFile f(d.file("x.exr"));
        EXPECT_EQ(texkit::pending_temp_files(), before + 1);
        std::ofstream(f.temp_path()) << "data";
        ASSERT_TRUE(f.commit().ok());
        EXPECT_EQ(slurp(d.file("x.exr")), "data");
    }
    EXPECT_EQ(texkit::pending_temp_files(), before);
    {
        texkit::AtomicFile f(d.file("y.exr"));
        std::ofstream(f.temp_path()) << "data";
        // The signal-time sweep removes it (what the handler does).
        EXPECT_EQ(texkit::remove_pending_temp_files(), 1);
        EXPECT_FALSE(fs::exists(f.temp_path()));
        EXPECT_FALSE(f.commit().ok()) << "nothing left to rename";
    }
    EXPECT_FALSE(fs::exists(d.file("y.exr")));
    EXPECT_EQ(texkit::pending_temp_files(), before);
}

}  // namespace
