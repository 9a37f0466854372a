// A subcommand registry for the tools made of subcommands (texgen, texbench). Each
// cmd_*.cpp defines one subcommand and registers it with a static object, so adding a
// subcommand touches no other file:
//   const bool registered = texkit_cli::register_subcommand({"sat", "...", setup, 60});
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace texkit_cli {

// setup() adds its options to `sub` and returns the function that runs it after
// parsing; that function returns the process exit code (see common/cli.h).
struct SubcommandDef {
    std::string name;
    std::string description;
    std::function<std::function<int()>(CLI::App& sub)> setup;
    int order = 100;  // position in `TOOL --help`
};

bool register_subcommand(SubcommandDef def);

// The whole main() of a subcommand tool: builds the CLI11 app from the registered
// subcommands (sorted by order), parses, silences library stderr chatter, and runs the
// chosen subcommand under run_guarded. Returns the process exit code.
int run_subcommand_tool(const std::string& tool, const std::string& description,
                        int argc, char** argv);

}  // namespace texkit_cli
