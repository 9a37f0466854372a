#include "common/spawn.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>

extern char** environ;

namespace texkit_cli {
namespace {

namespace fs = std::filesystem;

// Reads fd to end-of-file, keeping the first 64 KiB.
std::string read_all(int fd) {
    std::string text;
    char buf[4096];
    for (;;) {
        const ssize_t n = ::read(fd, buf, sizeof buf);
        if (n > 0) {
            if (text.size() < (1u << 16)) text.append(buf, size_t(n));
        } else if (n == 0 || errno != EINTR) {
            return text;
        }
    }
}

}  // namespace

texkit::JobOutcome spawn_and_wait(const std::string& exe, std::vector<std::string> args) {
    texkit::JobOutcome out;
    std::error_code ec;
    if (exe.empty() || !fs::exists(exe, ec)) {
        out.error = "cannot run '" + exe + "': not found";
        return out;
    }
    args.insert(args.begin(), exe);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    // O_CLOEXEC: children started meanwhile by other threads must not inherit this
    // pipe, or its end-of-file would wait for them too. dup2 onto fd 2 clears the flag.
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) {
        out.error = std::string("cannot create a pipe: ") + std::strerror(errno);
        return out;
    }
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_adddup2(&fa, fds[1], 2);
    pid_t pid = -1;
    const int rc = ::posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    ::close(fds[1]);
    if (rc != 0) {
        ::close(fds[0]);
        out.error = "cannot start " + exe + ": " + std::strerror(rc);
        return out;
    }
    const std::string err = read_all(fds[0]);
    ::close(fds[0]);
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    out.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (out.exit_code != 0) {
        out.error = last_line(err);
        if (out.error.empty())
            out.error = exe + " exited with status " + std::to_string(out.exit_code);
    }
    return out;
}

std::string last_line(const std::string& text) {
    size_t end = text.size();
    while (end > 0 && (text[end - 1] == '\n' || text[end - 1] == '\r')) --end;
    const size_t nl = end == 0 ? std::string::npos : text.rfind('\n', end - 1);
    const size_t begin = nl == std::string::npos ? 0 : nl + 1;
    return text.substr(begin, end - begin);
}

std::string find_program(const std::string& name) {
    if (name.find('/') != std::string::npos)
        return ::access(name.c_str(), X_OK) == 0 ? name : std::string();
    const char* path = std::getenv("PATH");
    std::string dirs = path ? path : "/usr/bin:/bin";
    size_t b = 0;
    while (b <= dirs.size()) {
        size_t e = dirs.find(':', b);
        if (e == std::string::npos) e = dirs.size();
        const std::string p = dirs.substr(b, e - b) + "/" + name;
        if (e > b && ::access(p.c_str(), X_OK) == 0) return p;
        b = e + 1;
    }
    return "";
}

}  // namespace texkit_cli
