// Child processes for the tools (texgen batch --isolate, texbench encode's peers):
// posix_spawn, the only process spawning in texkit (the library spawns nothing).
#pragma once

#include <string>
#include <vector>

#include "texkit/jobs/batch.h"

namespace texkit_cli {

// The last non-empty line of `text` (trailing newlines dropped).
std::string last_line(const std::string& text);

// Runs `exe args...` to completion; blocks the calling thread only. stdin and stdout
// are /dev/null; stderr is read (the first 64 KiB), and its last line is the outcome's
// error when the exit code is not 0. Exit code 128 + signal when the child was killed,
// -1 when it could not be started (error says why).
texkit::JobOutcome spawn_and_wait(const std::string& exe, std::vector<std::string> args);

// The path of program `name` on $PATH (a name with a '/' is checked as it is), or ""
// when it is not there or not executable.
std::string find_program(const std::string& name);

}  // namespace texkit_cli
