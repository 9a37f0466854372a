#include "common/scripting.h"

#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>

#include "common/cli.h"
#include "texkit/core/result.h"
#include "texkit/io/interrupt.h"

namespace texkit_cli {
namespace {

bool g_verbose = false;
bool g_json_errors = false;

bool is_help_like(const CLI::Option* o) {
    const std::string n = o->get_name();
    return n == "--help" || n == "--version" || n == "--help-all";
}

// Markdown table cells hold no '|' or newline.
std::string cell(std::string s) {
    std::string r;
    for (char c : s) {
        if (c == '|')
            r += "\\|";
        else if (c == '\n')
            r += ' ';
        else
            r += c;
    }
    return r;
}

void append_app(std::string& md, const CLI::App& app, const std::string& title, int depth) {
    md += std::string(size_t(depth), '#') + " `" + title + "`\n\n";
    if (!app.get_description().empty()) md += app.get_description() + "\n\n";
    const auto subs =
        app.get_subcommands([](const CLI::App* s) { return !s->get_group().empty(); });
    // Usage line: positionals in order, then [OPTIONS] or SUBCOMMAND.
    std::string usage = title;
    for (const CLI::Option* o : app.get_options())
        if (o->get_positional() && !o->nonpositional())
            usage += o->get_required() ? " " + o->get_name(true)
                                       : " [" + o->get_name(true) + "]";
    usage += " [OPTIONS]";
    if (!subs.empty()) usage += " SUBCOMMAND";
    md += "```\n" + usage + "\n```\n\n";
    const auto opts = app.get_options(
        [](const CLI::Option* o) { return !o->get_group().empty() && !is_help_like(o); });
    if (!opts.empty()) {
        md += "| option | value | default | description |\n|---|---|---|---|\n";
        for (const CLI::Option* o : opts) {
            const bool positional = !o->nonpositional();
            std::string name = positional ? o->get_name(true) : o->get_name(false, true);
            const bool flag = o->get_type_size() == 0;
            std::string value = flag ? "" : o->get_type_name();
            std::string def = flag ? "" : o->get_default_str();
            // Defaults computed from the machine would make the reference differ
            // between machines; name the rule instead.
            if (o->get_name() == "--max-memory") def = "3/4 of RAM";
            if (o->get_required()) def = "required";
            md += "| `" + cell(name) + "` | " + cell(value) + " | " +
                  (def.empty() ? "" : "`" + cell(def) + "`") + " | " +
                  cell(o->get_description()) + " |\n";
        }
        md += "\n";
    }
    if (!subs.empty()) {
        md += "| subcommand | what it does |\n|---|---|\n";
        for (const CLI::App* s : subs)
            md += "| `" + s->get_name() + "` | " + cell(s->get_description()) + " |\n";
        md += "\n";
    }
    const std::string footer = app.get_footer();
    if (!footer.empty())
        md += "```\n" + footer + (footer.back() == '\n' ? "" : "\n") + "```\n\n";
    for (const CLI::App* s : subs)
        append_app(md, *s, title + " " + s->get_name(), depth + 1);
}

}  // namespace

void add_verbose_flag(CLI::App& app) {
    if (app.get_option_no_throw("--verbose")) return;
    app.add_flag("-v,--verbose", g_verbose,
                 "Extra detail on stderr: options in effect, chosen sizes, timings "
                 "(never on stdout, so --json output stays one JSON object)");
}

void add_json_flag(CLI::App& app, bool* json) {
    app.add_flag_callback(
        "--json",
        [json] {
            *json = true;
            g_json_errors = true;
            // Interrupted (SIGINT/SIGTERM/SIGHUP): the handler prints this object.
            static const std::string note =
                nlohmann::json{
                    {"status", "error"},
                    {"code", std::string(texkit::to_string(texkit::ErrorCode::Cancelled))},
                    {"message", "interrupted by a signal"}}
                    .dump() +
                "\n";
            texkit::set_interrupt_note(1, note.c_str());
        },
        "Print one JSON object on stdout (the result, or the error: docs/cli.md)");
}

bool json_errors() {
    return g_json_errors;
}

bool verbose() {
    return g_verbose;
}

void verbose_line(const std::string& prog, const std::string& message) {
    if (g_verbose) std::fprintf(diag(), "%s: verbose: %s\n", prog.c_str(), message.c_str());
}

void log_options(const std::string& prog, const CLI::App& app) {
    if (!g_verbose) return;
    for (const CLI::Option* o : app.get_options()) {
        if (is_help_like(o) || o->get_name() == "--verbose") continue;
        std::string value;
        bool given = o->count() > 0;
        if (given) {
            for (const auto& r : o->results()) value += (value.empty() ? "" : ",") + r;
            if (o->get_type_size() == 0 && value.empty()) value = "on";
        } else {
            // Every option in effect, those without a default too (docs/cli.md).
            value = o->get_default_str();
            if (value.empty()) value = o->get_type_size() == 0 ? "off" : "(none)";
        }
        const std::string name = o->nonpositional() ? o->get_name() : o->get_name(true);
        verbose_line(prog, "option " + name + " = " + value + (given ? "" : " (default)"));
    }
}

void set_examples(CLI::App& app, const std::vector<std::string>& examples) {
    std::string f = "Examples:\n";
    for (const auto& e : examples) f += "  " + e + "\n";
    f += "Exit codes: 0 ok, 2 usage, 3 input, 4 data (NaN/Inf), 5 output, 6 resource "
         "limit, 7 cancelled, 70 internal (docs/cli.md).";
    app.footer(f);
}

std::string help_markdown(const CLI::App& app, const std::string& title) {
    std::string md;
    append_app(md, app, title, 2);
    return md;
}

bool maybe_print_help_markdown(const CLI::App& app, const std::string& title, int argc,
                               char** argv) {
    for (int i = 1; i < argc; ++i)
        if (std::strcmp(argv[i], "--help-markdown") == 0) {
            std::fputs(help_markdown(app, title).c_str(), stdout);
            return true;
        }
    return false;
}

}  // namespace texkit_cli
