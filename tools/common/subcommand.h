// A subcommand registry for the tools made of subcommands (texgen, texbench). Each
// cmd_*.cpp defines one subcommand and registers it with a static object, so adding a
// subcommand touches no other file:
//   const bool registered = texkit_cli::register_subcommand({"sat", "...", setup, 60});
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace texkit_cli {

// setup() adds its options to `sub` and returns the function that runs it after
// parsing; that function returns the process exit code (see common/cli.h).
struct SubcommandDef {
    std::string name;
    std::string description;
    std::function<std::function<int()>(CLI::App& sub)> setup;
    int order = 100;  // position in `TOOL --help`
    // 2-3 real command lines shown under "Examples:" in --help and in
    // docs/cli-reference.md (set_examples in common/scripting.h).
    std::vector<std::string> examples = {};
};

bool register_subcommand(SubcommandDef def);
// Every registered subcommand, in registration order (fuzz/fuzz_cli_args.cpp builds
// the same app without running a job).
const std::vector<SubcommandDef>& registered_subcommands();

// The whole main() of a subcommand tool: builds the CLI11 app from the registered
// subcommands (sorted by order), gives every subcommand -v/--verbose and its examples
// footer, answers the hidden --help-markdown (docs/cli-reference.md), parses,
// silences library stderr chatter, logs the options in effect under --verbose, and
// runs the chosen subcommand under run_guarded (with its total time under --verbose).
// `examples` is the tool's own --help footer. Returns the process exit code.
int run_subcommand_tool(const std::string& tool, const std::string& description, int argc,
                        char** argv, const std::vector<std::string>& examples = {});

// Runs one registered subcommand in this process as `TOOL ARGS...` would from a shell
// (args[0] is the subcommand name), with its diag() lines (errors, warnings, --verbose)
// collected into *diag_text. Unlike run_subcommand_tool it installs no signal handler
// and sets no memory cap (the caller's run_guarded did) and leaves stderr alone; the
// subcommand still prints its result on stdout unless args say -q. Each call builds
// its own CLI11 app, so calls on several threads at once are as safe as the
// subcommands themselves (texgen's are: their state is per call, texgen batch runs
// them so). Returns the exit code.
int run_subcommand_in_process(const std::string& tool, const std::vector<std::string>& args,
                              std::string* diag_text);

}  // namespace texkit_cli
