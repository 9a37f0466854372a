#include "common/subcommand.h"

#include <algorithm>
#include <vector>

#include "common/cli.h"
#include "common/scripting.h"

namespace texkit_cli {
namespace {
std::vector<SubcommandDef>& registry() {
    static std::vector<SubcommandDef> defs;
    return defs;
}
}  // namespace

bool register_subcommand(SubcommandDef def) {
    registry().push_back(std::move(def));
    return true;
}

const std::vector<SubcommandDef>& registered_subcommands() {
    return registry();
}

namespace {

using Runners = std::vector<std::pair<CLI::App*, std::function<int()>>>;

// Adds every registered subcommand (sorted by order) to `app`, with -v/--verbose and
// its examples footer; returns each one's run function.
Runners add_subcommands(CLI::App& app, const std::string& tool) {
    app.set_version_flag("--version", version_string(tool));
    app.require_subcommand(1);
    app.fallthrough(false);
    set_formatter(app);
    auto defs = registry();
    std::stable_sort(defs.begin(), defs.end(),
                     [](const auto& a, const auto& b) { return a.order < b.order; });
    Runners runners;
    for (auto& d : defs) {
        CLI::App* sub = app.add_subcommand(d.name, d.description);
        set_formatter(*sub);
        runners.emplace_back(sub, d.setup(*sub));
        add_verbose_flag(*sub);
        if (!d.examples.empty()) {
            const std::string own = sub->get_footer();  // e.g. batch's manifest notes
            set_examples(*sub, d.examples);
            if (!own.empty()) sub->footer(own + "\n" + sub->get_footer());
        }
    }
    return runners;
}

}  // namespace

int run_subcommand_tool(const std::string& tool, const std::string& description, int argc,
                        char** argv, const std::vector<std::string>& examples) {
    CLI::App app{description};
    Runners runners = add_subcommands(app, tool);
    if (!examples.empty()) set_examples(app, examples);
    if (maybe_print_help_markdown(app, tool, argc, argv)) return kExitOk;
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return handle_parse_error(app, e, tool);
    }
    // Libraries' own stderr chatter (libpng, libtiff) would break one-line errors.
    silence_library_stderr();
    for (auto& [sub, run] : runners) {
        if (!sub->parsed()) continue;
        const std::string prog = tool + " " + sub->get_name();
        log_options(prog, *sub);
        const Stopwatch clock;
        const int code = run_guarded(prog, run);
        verbose_line(prog, "exit " + std::to_string(code) + " after " +
                               std::to_string(clock.seconds()) + " s");
        return code;
    }
    return kExitUsage;
}

int run_subcommand_in_process(const std::string& tool, const std::vector<std::string>& args,
                              std::string* diag_text) {
    return capture_diag(
        [&] {
            CLI::App app{tool};
            Runners runners = add_subcommands(app, tool);
            try {
                app.parse(std::vector<std::string>(args.rbegin(), args.rend()));
            } catch (const CLI::ParseError& e) {
                return handle_parse_error(app, e, tool);
            }
            for (auto& [sub, run] : runners)
                if (sub->parsed()) return run_catching(tool + " " + sub->get_name(), run);
            return kExitUsage;
        },
        diag_text);
}

}  // namespace texkit_cli
