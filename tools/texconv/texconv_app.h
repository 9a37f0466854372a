// texconv's command line as a library of the tools: the program (main.cpp) and texgen
// batch's in-process runner build the same app, so a texconv job's flags mean the same
// in a manifest as in a shell.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace texconv {

extern const char* const kDescription;

// Adds every texconv flag to `app`; the returned function runs the conversion (or
// prefilter) with the parsed flags and returns the exit code (common/cli.h).
std::function<int()> setup_app(CLI::App& app);

// Runs `texconv ARGS...` in this process, as a shell would, with its diag() lines
// (errors, warnings, --verbose) collected into *diag_text. No signal handler, no memory
// cap and no stderr redirection: the caller (texgen batch under run_guarded) owns
// those. Each call builds its own app, so calls on several threads at once are safe.
int run_in_process(const std::vector<std::string>& args, std::string* diag_text);

}  // namespace texconv
