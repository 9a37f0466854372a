// Shared helpers for texkit's tests: tiny images from ASCII rows, temporary
// directories, and running a tool with its exit code and output captured.
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "texkit/core/image.h"

namespace texkit_test {

// One-channel image from rows of digits: "0" -> 0.0, "9" -> 1.0 (value = d / 9).
// Rows are separated by spaces: from_ascii("010 111 010").
inline texkit::Image from_ascii(const std::string& rows) {
    std::vector<std::string> r;
    std::string cur;
    for (char c : rows) {
        if (c == ' ') {
            if (!cur.empty()) r.push_back(cur);
            cur.clear();
        } else {
            cur += c;
        }
    }
    if (!cur.empty()) r.push_back(cur);
    texkit::Image img(int(r[0].size()), int(r.size()), 1);
    for (size_t y = 0; y < r.size(); ++y)
        for (size_t x = 0; x < r[y].size(); ++x)
            img.at(int(x), int(y), 0) = float(r[y][x] - '0') / 9.f;
    return img;
}

// Image filled with uniform random values in [lo, hi) from a fixed seed.
inline texkit::Image random_image(int w, int h, int c, unsigned seed = 1, float lo = 0.f,
                                  float hi = 1.f) {
    texkit::Image img(w, h, c);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> d(lo, hi);
    for (size_t i = 0; i < img.size(); ++i) img.data()[i] = d(rng);
    return img;
}

inline double image_mean(texkit::ConstImageView v, int channel) {
    double s = 0;
    for (int y = 0; y < v.height; ++y)
        for (int x = 0; x < v.width; ++x) s += v.at(x, y, channel);
    return s / double(v.pixel_count());
}

// A fresh directory under the system temp dir, removed when the object dies.
class TempDir {
public:
    TempDir() {
        std::random_device rd;
        m_path = std::filesystem::temp_directory_path() /
                 ("texkit-test-" + std::to_string(::getpid()) + "-" + std::to_string(rd()));
        std::filesystem::create_directories(m_path);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(m_path, ec);
    }
    std::string file(const std::string& name) const { return (m_path / name).string(); }
    const std::filesystem::path& path() const { return m_path; }

private:
    std::filesystem::path m_path;
};

// Starts argv[0] (a path, no shell) with stdout and stderr on /dev/null; returns its
// pid, or -1 if it could not be started. The caller waits for it.
inline pid_t spawn_quiet(const std::vector<std::string>& args) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    pid_t pid = -1;
    const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    return rc == 0 ? pid : -1;
}

struct RunResult {
    int exit_code = -1;
    std::string out, err;
};

// Runs a shell command line, capturing stdout and stderr separately.
inline RunResult run(const std::string& cmdline) {
    TempDir tmp;
    const std::string o = tmp.file("stdout"), e = tmp.file("stderr");
    const std::string full = cmdline + " >" + o + " 2>" + e + " </dev/null";
    const int status = std::system(full.c_str());
    RunResult r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    auto slurp = [](const std::string& p) {
        std::ifstream f(p);
        return std::string(std::istreambuf_iterator<char>(f), {});
    };
    r.out = slurp(o);
    r.err = slurp(e);
    return r;
}

inline bool have_program(const std::string& name) {
    return std::system(("command -v " + name + " >/dev/null 2>&1").c_str()) == 0;
}

inline std::string quote(const std::string& s) {
    return "'" + s + "'";
}

// A JPEG's bytes without its APP1 (Exif, XMP) and APP13 (IPTC) markers: a plain JFIF
// file as most non-camera encoders write, which texkit reads natively (docs/io.md).
inline std::string strip_jpeg_app_markers(const std::string& in) {
    std::string out = in.substr(0, 2);
    for (size_t at = 2; at + 4 <= in.size();) {
        const auto m = uint8_t(in[at + 1]);
        if (m == 0xda) return out + in.substr(at);  // the scan and everything after
        const size_t len = size_t(uint8_t(in[at + 2])) << 8 | uint8_t(in[at + 3]);
        if (m != 0xe1 && m != 0xed) out += in.substr(at, 2 + len);
        at += 2 + len;
    }
    return out;
}

inline size_t count_lines(const std::string& s) {
    size_t n = 0;
    for (char c : s) n += c == '\n';
    return n;
}

}  // namespace texkit_test
