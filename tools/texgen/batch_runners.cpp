// texgen batch's job runners (batch_runners.h): in-process, and child processes with
// posix_spawn (common/spawn.h; the library spawns nothing).
#include "batch_runners.h"

#include <vector>

#include "common/spawn.h"
#include "common/subcommand.h"

namespace texgen {
namespace {

using texkit_cli::last_line;
using texkit_cli::spawn_and_wait;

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
    auto child = isolated_runner(config);
    return [config, child](const texkit::BatchJob& job) {
        if (job.tool == texkit::BatchTool::Texconv) return child(job);
        std::vector<std::string> args;
        for (auto& a : tool_arguments(job, config.threads_per_job))
            if (!stream_only_flag(a)) args.push_back(std::move(a));
        texkit::JobOutcome out;
        std::string diag;
        out.exit_code = texkit_cli::run_subcommand_in_process("texgen", args, &diag);
        if (out.exit_code != 0) {
            out.error = last_line(diag);
            if (out.error.empty())
                out.error = "texgen " + job.command + " exited with status " +
                            std::to_string(out.exit_code);
        }
        return out;
    };
}

}  // namespace texgen
