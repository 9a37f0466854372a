// Scripted use, shared by every texkit tool: --verbose, help examples, and the
// Markdown reference generated from the CLI11 option definitions themselves
// (docs/cli-reference.md, scripts/gen-cli-docs.sh), so the docs cannot drift.
//
// Streams: stdout carries only the result (the summary line, or the one JSON object of
// --json); --verbose detail and errors go to stderr (diag()), never to stdout.
#pragma once

#include <CLI/CLI.hpp>
#include <chrono>
#include <string>
#include <vector>

namespace texkit_cli {

// -v,--verbose on `app`: extra detail on stderr (options in effect, chosen sizes,
// per-stage timings). Process-wide; verbose() reads it.
void add_verbose_flag(CLI::App& app);
bool verbose();
// "PROG: verbose: MESSAGE" on stderr when --verbose is on; nothing otherwise.
void verbose_line(const std::string& prog, const std::string& message);
// One verbose line per option of `app` that has a value: given on the command line or
// its default ("--filter box (default)"). Help/version flags are skipped.
void log_options(const std::string& prog, const CLI::App& app);

// --json on `app` for tools that print their own JSON result: sets *json and makes
// report_error (common/cli.h) also print {"status": "error", "code", "message"} on
// stdout, so a script always gets one JSON object, for success and for failure.
void add_json_flag(CLI::App& app, bool* json);
bool json_errors();

// Wall-clock time since construction, for verbose per-stage timings.
class Stopwatch {
public:
    Stopwatch() : m_start(std::chrono::steady_clock::now()) {}
    double seconds() const {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - m_start)
            .count();
    }

private:
    std::chrono::steady_clock::time_point m_start;
};

// Sets the --help footer: "Examples:" with one command line per entry, then the exit
// codes (the same for every tool, docs/cli.md).
void set_examples(CLI::App& app, const std::vector<std::string>& examples);

// The Markdown reference of `app` and its subcommands: usage, description, every
// option with its type, default and description, and the footer (examples). `title`
// is the command path ("texgen", "texgen mipmap"). Deterministic (option order as
// defined), so the generated file can be compared with the committed one.
std::string help_markdown(const CLI::App& app, const std::string& title);

// When argv holds the hidden flag --help-markdown: prints help_markdown(app) on stdout
// and returns true (the caller exits 0). Call after all options are defined.
bool maybe_print_help_markdown(const CLI::App& app, const std::string& title, int argc,
                               char** argv);

}  // namespace texkit_cli
