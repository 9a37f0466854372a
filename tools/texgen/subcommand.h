// texgen's subcommand registry. Each cmd_*.cpp defines one subcommand and registers it
// with a static TexgenSubcommand object, so adding a subcommand touches no other file.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace texgen {

// setup() adds its options to `sub` and returns the function that runs it after
// parsing; that function returns the process exit code (see common/cli.h).
struct SubcommandDef {
    std::string name;
    std::string description;
    std::function<std::function<int()>(CLI::App& sub)> setup;
    int order = 100;  // position in `texgen --help`
};

bool register_subcommand(SubcommandDef def);

}  // namespace texgen
