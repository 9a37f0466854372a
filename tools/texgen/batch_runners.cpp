// texgen batch's job runners (batch_runners.h): in-process, and child processes with
// posix_spawn (the only process spawning in texkit; the library spawns nothing).
#include "batch_runners.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <vector>

#include "common/subcommand.h"
#include "texconv_app.h"

extern char** environ;

namespace texgen {
namespace {

namespace fs = std::filesystem;

std::string last_line(const std::string& text) {
    size_t end = text.size();
    while (end > 0 && (text[end - 1] == '\n' || text[end - 1] == '\r')) --end;
    const size_t nl = end == 0 ? std::string::npos : text.rfind('\n', end - 1);
    const size_t begin = nl == std::string::npos ? 0 : nl + 1;
    return text.substr(begin, end - begin);
}

// [command] inputs -o output args -q [--threads N]
std::vector<std::string> tool_arguments(const texkit::BatchJob& job, int threads) {
    std::vector<std::string> args = texkit::job_arguments(job);
    args.push_back("-q");
    bool has_threads = false;
    for (const auto& a : job.args) has_threads = has_threads || a == "--threads";
    if (threads > 0 && !has_threads) {
        args.push_back("--threads");
        args.push_back(std::to_string(threads));
    }
    return args;
}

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

// Runs `exe args...` to completion; blocks the calling thread only.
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

bool stream_only_flag(const std::string& a) {
    return a == "--json" || a == "-v" || a == "--verbose";
}

}  // namespace

texkit::JobRunner isolated_runner(RunnerConfig config) {
    return [config](const texkit::BatchJob& job) {
        const bool texconv = job.tool == texkit::BatchTool::Texconv;
        return spawn_and_wait(texconv ? config.texconv_exe : config.texgen_exe,
                              tool_arguments(job, config.threads_per_job));
    };
}

texkit::JobRunner in_process_runner(RunnerConfig config) {
    return [config](const texkit::BatchJob& job) {
        const bool texconv_job = job.tool == texkit::BatchTool::Texconv;
        std::vector<std::string> args;
        for (auto& a : tool_arguments(job, config.threads_per_job))
            if (!stream_only_flag(a)) args.push_back(std::move(a));
        texkit::JobOutcome out;
        std::string diag;
        out.exit_code = texconv_job
                            ? texconv::run_in_process(args, &diag)
                            : texkit_cli::run_subcommand_in_process("texgen", args, &diag);
        if (out.exit_code != 0) {
            out.error = last_line(diag);
            if (out.error.empty())
                out.error =
                    (texconv_job ? std::string("texconv") : "texgen " + job.command) +
                    " exited with status " + std::to_string(out.exit_code);
        }
        return out;
    };
}

}  // namespace texgen
