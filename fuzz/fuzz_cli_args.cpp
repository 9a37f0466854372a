// Fuzzes texgen's command line: the same CLI11 app as `texgen` (every registered
// subcommand's options, common/subcommand.h) parses an argv made from the input (NUL
// or newline separated words, at most 32), and nothing is run. Checks that no option
// set-up or validator (ranges, --max-memory sizes, enum names) crashes or throws
// anything but a CLI11 parse error.
#include <CLI/CLI.hpp>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common/cli.h"
#include "common/subcommand.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::vector<std::string> words{"texgen"};
    std::string cur;
    for (size_t i = 0; i < size && words.size() < 32; ++i) {
        const char c = char(data[i]);
        if (c == '\0' || c == '\n') {
            words.push_back(cur);
            cur.clear();
        } else {
            cur += c;
        }
    }
    if (!cur.empty() && words.size() < 32) words.push_back(cur);
    std::vector<char*> argv;
    for (auto& w : words) argv.push_back(w.data());
    argv.push_back(nullptr);

    CLI::App app{"texgen"};
    app.set_version_flag("--version", texkit_cli::version_string("texgen"));
    app.require_subcommand(1);
    texkit_cli::set_formatter(app);
    std::vector<std::function<int()>> runners;
    for (const auto& d : texkit_cli::registered_subcommands()) {
        CLI::App* sub = app.add_subcommand(d.name, d.description);
        texkit_cli::set_formatter(*sub);
        runners.push_back(d.setup(*sub));
    }
    try {
        app.parse(int(words.size()), argv.data());
    } catch (const CLI::ParseError& e) {
        (void)e.get_exit_code();
        // --help renders every option's description and default: fuzz that too.
        if (e.get_exit_code() == 0) (void)app.help();
    }
    return 0;
}
