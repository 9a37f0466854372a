// Helpers shared by every texkit CLI: exit codes, error lines, --threads, progress bar.
// --verbose, --json errors, help examples and the generated Markdown reference are in
// common/scripting.h.
//
// Exit codes (docs/cli.md), the same for every tool:
//   0 success (or nothing to do: output up to date)
//   2 usage: bad flag or option value          3 input: missing, unreadable, unsupported
//   4 data: NaN/Inf texels refused             5 output: cannot write the output
//   6 resource limit: too large for the limits 7 cancelled
//  70 internal error (a bug)
#pragma once

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <functional>
#include <string>

#include "texkit/core/exec.h"
#include "texkit/core/filter.h"
#include "texkit/core/result.h"
#include "texkit/core/wrap.h"
#include "texkit/mip/mipmap.h"

namespace texkit_cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitUsage = 2;
inline constexpr int kExitInput = 3;
inline constexpr int kExitData = 4;
inline constexpr int kExitOutput = 5;
inline constexpr int kExitResource = 6;
inline constexpr int kExitCancelled = 7;
inline constexpr int kExitInternal = 70;

int exit_code_for(texkit::ErrorCode code);

// Where texkit's own diagnostics go: stderr, or (after silence_library_stderr) the
// saved original stderr.
FILE* diag();
// Points file descriptor 2 at /dev/null for the rest of the process, so that messages
// libraries print on their own (libpng's "libpng error: ...", libtiff warnings) do not
// add lines to the tool's one-line errors; texkit's messages keep going to the
// original stderr through diag(). Set TEXKIT_LIBRARY_STDERR=1 to keep them.
void silence_library_stderr();
// Runs fn with this thread's diag() lines collected into *text instead of printed
// (other threads are unaffected): how texgen batch keeps the error line of a job it
// runs in-process. Returns fn's result.
int capture_diag(const std::function<int()>& fn, std::string* text);

// Prints "PROG: error: MESSAGE" on stderr (one line) and returns the exit code.
int report_error(const std::string& prog, const texkit::Status& status);
// Prints "PROG: warning: MESSAGE" on stderr.
void warn(const std::string& prog, const std::string& message);

std::string version_string(const std::string& tool);
void set_formatter(CLI::App& app);
// CLI11 parse errors: --help/--version print and return 0, others one line + exit 2.
int handle_parse_error(CLI::App& app, const CLI::ParseError& e, const std::string& prog);
// Runs fn, turning an escaped exception into an internal-error line (exit 70) or
// std::bad_alloc into a resource-limit line (exit 6).
// Before fn, installs the interrupt cleanup and the memory cap of --max-memory.
int run_guarded(const std::string& prog, const std::function<int()>& fn);
// run_guarded without the process-wide set-up (for a job run inside another command).
int run_catching(const std::string& prog, const std::function<int()>& fn);

// A progress bar on stderr, drawn only when stderr is a terminal and the job has run
// for more than half a second. update() is cheap and thread-compatible (call it from
// one thread). Returns true (never cancels).
class ProgressBar {
public:
    explicit ProgressBar(std::string label, bool enabled = true);
    ~ProgressBar();
    bool update(float fraction);
    void finish();
    std::function<bool(float)> callback();

private:
    std::string m_label;
    bool m_enabled;
    bool m_drawn = false;
    int m_last_percent = -1;
    std::chrono::steady_clock::time_point m_start;
};

// Option values shared by several tools, parsed into the library's enums with one
// error message each (InvalidArgument -> exit 2). An empty string leaves *out alone.
texkit::Status parse_filter_option(const std::string& value, texkit::FilterKind* out);
// --wrap sets both axes, then --swrap / --twrap override one each.
texkit::Status parse_wrap_options(const std::string& wrap, const std::string& swrap,
                                  const std::string& twrap, texkit::WrapMode* s,
                                  texkit::WrapMode* t);
texkit::Status parse_nan_option(const std::string& value, texkit::NanPolicy* out);

// Adds --threads N (0 = all cores) to app, stored in *threads.
void add_threads_option(CLI::App& app, int* threads);

}  // namespace texkit_cli
