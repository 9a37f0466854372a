// Full disks and read-only destinations (docs/security.md): the tool exits 5 with one
// clear line, the previous output is byte-identical and no temporary is left behind.
//
// A full disk is a 64 KiB tmpfs mounted in a private mount namespace (root or
// CAP_SYS_ADMIN; the mount disappears with the test process). Without that permission
// the same failure is produced with RLIMIT_FSIZE (writes past the limit fail with EFBIG,
// SIGXFSZ ignored). A read-only destination is the same tmpfs remounted read-only: a
// chmod 0555 directory means nothing to root (which ignores mode bits), so it is only
// tested when not running as root, and skipped with a message otherwise.
#include <gtest/gtest.h>
#include <sched.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "support/test_util.h"
#include "texkit/io/io.h"

namespace fs = std::filesystem;
using namespace texkit_test;

namespace {

const std::string kSample =
    std::string(TEXKIT_SOURCE_DIR) + "/samples/checker_gradient.png";

// A small tmpfs at dir, in a mount namespace of this process's own (made once).
bool mount_small_tmpfs(const std::string& dir, const char* size) {
    static const bool private_ns = [] {
        if (unshare(CLONE_NEWNS) != 0) return false;
        return mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) == 0;
    }();
    if (!private_ns) return false;
    return mount("tmpfs", dir.c_str(), "tmpfs", 0, (std::string("size=") + size).c_str()) ==
           0;
}

// An input whose outputs are far larger than 64 KiB (random data does not compress),
// 2:1 so that texconv reads it as a lat-long map.
std::string big_input(const TempDir& d) {
    const std::string p = d.file("noise.exr");
    texkit::WriteOptions o;
    o.type = texkit::PixelType::Half;
    EXPECT_TRUE(texkit::write_image(p, random_image(512, 256, 3, 3).cview(), o).ok());
    return p;
}

struct Cmd {
    const char* name;
    std::string line;  // {in} -> input, {out} -> output
};
std::vector<Cmd> writers(const std::string& in, const std::string& out) {
    const std::string i = quote(in), o = quote(out);
    return {
        {"mipmap", quote(TEXGEN_EXE) + " mipmap " + i + " -o " + o + " --type float"},
        {"sat", quote(TEXGEN_EXE) + " sat " + i + " -o " + o},
        {"ripmap", quote(TEXGEN_EXE) + " ripmap " + i + " -o " + o},
        {"texconv", quote(TEXCONV_EXE) + " " + i + " --to cube --layout cross-h -o " + o}};
}

TEST(DiskFull, SmallTmpfsGivesExitFiveAndKeepsThePreviousOutput) {
    TempDir d;
    const std::string in = big_input(d);
    const std::string mnt = d.file("full");
    fs::create_directory(mnt);
    std::string prefix;  // shell prefix for the RLIMIT_FSIZE fallback
    const bool mounted = mount_small_tmpfs(mnt, "64k");
    if (!mounted) prefix = "trap '' XFSZ; ulimit -f 64; ";  // 64 blocks of 1 KiB
    // The previous output: small enough to fit.
    const std::string small = d.file("small.exr");
    ASSERT_TRUE(texkit::write_image(small, random_image(16, 16, 3, 9).cview()).ok());
    const std::string out = mnt + "/tex.exr";
    ASSERT_EQ(
        run(quote(TEXGEN_EXE) + " mipmap " + quote(small) + " -o " + quote(out) + " -q")
            .exit_code,
        0);
    ASSERT_LT(fs::file_size(out), 48u * 1024) << "previous output must fit in the tmpfs";
    const std::string before = slurp(out);
    for (const auto& c : writers(in, out)) {
        const auto r = run("sh -c " + quote(prefix + c.line));
        EXPECT_EQ(r.exit_code, 5)
            << c.name << (mounted ? " (tmpfs)" : " (ulimit -f)") << ": " << r.err;
        EXPECT_EQ(count_lines(r.err), 1u) << c.name << ": " << r.err;
        EXPECT_NE(r.err.find("tex.exr"), std::string::npos) << c.name << ": " << r.err;
        EXPECT_EQ(slurp(out), before) << c.name << " changed the previous output";
        EXPECT_FALSE(has_temp_files(mnt)) << c.name << " left a temporary on the full disk";
    }
    if (mounted) {
        // The space of the failed temporaries came back.
        const auto sp = fs::space(mnt);
        EXPECT_GT(sp.available, 64u * 1024 - fs::file_size(out) - 8192);
        umount(mnt.c_str());
    }
}

TEST(DiskFull, DevFullIsRefusedWithoutReplacingTheDevice) {
    // /dev/full has no image extension: refused before any work as a usage error (an
    // unknown output extension is exit 2, docs/cli.md), and the device is never renamed
    // over.
    struct stat st {};
    if (stat("/dev/full", &st) != 0) GTEST_SKIP() << "no /dev/full";
    const auto r = run(quote(TEXGEN_EXE) + " mipmap " + quote(kSample) + " -o /dev/full");
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(count_lines(r.err), 1u) << r.err;
    struct stat after {};
    ASSERT_EQ(stat("/dev/full", &after), 0);
    EXPECT_TRUE(S_ISCHR(after.st_mode)) << "/dev/full was replaced";
}

TEST(ReadOnly, ReadOnlyMountGivesExitFiveWithAClearMessage) {
    TempDir d;
    const std::string mnt = d.file("ro");
    fs::create_directory(mnt);
    if (!mount_small_tmpfs(mnt, "1m"))
        GTEST_SKIP() << "cannot mount a tmpfs here (needs root or CAP_SYS_ADMIN)";
    const std::string out = mnt + "/tex.exr";
    ASSERT_EQ(
        run(quote(TEXGEN_EXE) + " mipmap " + quote(kSample) + " -o " + quote(out) + " -q")
            .exit_code,
        0);
    const std::string before = slurp(out);
    ASSERT_EQ(mount(nullptr, mnt.c_str(), nullptr, MS_REMOUNT | MS_RDONLY, nullptr), 0);
    for (const auto& c : writers(kSample, out)) {
        const auto r = run(c.line);
        EXPECT_EQ(r.exit_code, 5) << c.name << ": " << r.err;
        EXPECT_EQ(count_lines(r.err), 1u) << r.err;
        EXPECT_NE(r.err.find("not writable"), std::string::npos) << c.name << ": " << r.err;
        EXPECT_EQ(slurp(out), before);
    }
    // A new file in a read-only place: the same.
    const auto r = run(quote(TEXGEN_EXE) + " mipmap " + quote(kSample) + " -o " +
                       quote(mnt + "/new.exr"));
    EXPECT_EQ(r.exit_code, 5) << r.err;
    EXPECT_FALSE(fs::exists(mnt + "/new.exr"));
    umount(mnt.c_str());
}

TEST(ReadOnly, Mode0555DirectoryForNonRoot) {
    if (geteuid() == 0)
        GTEST_SKIP() << "running as root, which ignores directory mode bits: chmod 0555 "
                        "cannot make a destination read-only (the read-only mount test "
                        "covers it)";
    TempDir d;
    const std::string dir = d.file("locked");
    fs::create_directory(dir);
    fs::permissions(dir, fs::perms(0555));
    const auto r = run(quote(TEXGEN_EXE) + " mipmap " + quote(kSample) + " -o " +
                       quote(dir + "/o.exr"));
    fs::permissions(dir, fs::perms(0755));
    EXPECT_EQ(r.exit_code, 5) << r.err;
    EXPECT_NE(r.err.find("not writable"), std::string::npos) << r.err;
}

}  // namespace
