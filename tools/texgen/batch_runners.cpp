// texgen batch's job runners (batch_runners.h): in-process, and child processes with
// posix_spawn (common/spawn.h; the library spawns nothing).
#include "batch_runners.h"

#include <algorithm>
#include <vector>

#include "common/spawn.h"
#include "common/subcommand.h"
#include "texconv_app.h"

namespace texgen {
namespace {

using texkit_cli::last_line;
using texkit_cli::spawn_and_wait;

// A manifest option key as the flag a user types: "filter" -> "--filter", "v" -> "-v";
// a key written with its dashes stays as written.
std::string option_flag(const std::string& key) {
    if (!key.empty() && key[0] == '-') return key;
    return (key.size() == 1 ? "-" : "--") + key;
}

// [command] inputs -o output options args -q [--threads N]: what a shell user would type.
std::vector<std::string> tool_arguments(const texkit::BatchJob& job, int threads) {
    std::vector<std::string> args;
    if (!job.command.empty()) args.push_back(job.command);
    args.insert(args.end(), job.inputs.begin(), job.inputs.end());
    args.push_back("-o");
    args.push_back(job.output);
    bool has_threads = false;
    for (const auto& o : job.options) {
        args.push_back(option_flag(o.key));
        args.insert(args.end(), o.values.begin(), o.values.end());
        has_threads = has_threads || o.bare_key() == "threads";
    }
    args.insert(args.end(), job.args.begin(), job.args.end());
    for (const auto& a : job.args) has_threads = has_threads || a == "--threads";
    args.push_back("-q");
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

texkit::ManifestRules manifest_rules() {
    texkit::ManifestRules rules;
    rules.reserved_options = {"o", "output"};
    rules.output_neutral_options = {"threads", "quiet", "q", "json", "verbose", "update"};
    return rules;
}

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
