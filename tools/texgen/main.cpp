// texgen: builds texture assets (mip chains, and the bakes later subcommands add).
#include <algorithm>
#include <vector>

#include "common/cli.h"
#include "subcommand.h"

namespace texgen {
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
}  // namespace texgen

int main(int argc, char** argv) {
    CLI::App app{"texgen: build texture assets (mipmaps and more) with texkit"};
    app.set_version_flag("--version", texkit_cli::version_string("texgen"));
    app.require_subcommand(1);
    app.fallthrough(false);
    texkit_cli::set_formatter(app);

    auto defs = texgen::registry();
    std::stable_sort(defs.begin(), defs.end(),
                     [](const auto& a, const auto& b) { return a.order < b.order; });
    std::vector<std::pair<CLI::App*, std::function<int()>>> runners;
    for (auto& d : defs) {
        CLI::App* sub = app.add_subcommand(d.name, d.description);
        texkit_cli::set_formatter(*sub);
        runners.emplace_back(sub, d.setup(*sub));
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return texkit_cli::handle_parse_error(app, e, "texgen");
    }
    // Libraries' own stderr chatter (libpng, libtiff) would break one-line errors.
    texkit_cli::silence_library_stderr();
    for (auto& [sub, run] : runners)
        if (sub->parsed()) return texkit_cli::run_guarded("texgen " + sub->get_name(), run);
    return texkit_cli::kExitUsage;
}
