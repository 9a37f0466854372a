#include "common/cli.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <new>
#include <nlohmann/json.hpp>
#include <vector>

#include "common/limits.h"
#include "common/scripting.h"
#include "texkit/io/interrupt.h"

namespace texkit_cli {
namespace {
FILE* g_diag = nullptr;
thread_local FILE* t_capture = nullptr;  // capture_diag's buffer on this thread
}  // namespace

FILE* diag() {
    if (t_capture) return t_capture;
    return g_diag ? g_diag : stderr;
}

int capture_diag(const std::function<int()>& fn, std::string* text) {
    char* buf = nullptr;
    size_t len = 0;
    FILE* f = ::open_memstream(&buf, &len);
    if (!f) return fn();
    FILE* const outer = t_capture;
    t_capture = f;
    struct Restore {
        FILE* f;
        FILE* outer;
        char** buf;
        size_t* len;
        std::string* text;
        ~Restore() {
            t_capture = outer;
            std::fclose(f);  // sets *buf / *len
            text->assign(*buf ? *buf : "", *len);
            std::free(*buf);
        }
    } restore{f, outer, &buf, &len, text};
    return fn();
}

void silence_library_stderr() {
    if (g_diag) return;
    const char* keep = std::getenv("TEXKIT_LIBRARY_STDERR");
    if (keep && *keep && *keep != '0') return;
    std::fflush(stderr);
    const int saved = ::dup(STDERR_FILENO);
    const int null = ::open("/dev/null", O_WRONLY);
    if (saved < 0 || null < 0) return;
    g_diag = ::fdopen(saved, "w");
    if (!g_diag) return;
    std::setvbuf(g_diag, nullptr, _IOLBF, 0);
    ::dup2(null, STDERR_FILENO);
    ::close(null);
}

int exit_code_for(texkit::ErrorCode code) {
    using texkit::ErrorCode;
    switch (code) {
    case ErrorCode::Ok: return kExitOk;
    case ErrorCode::InvalidArgument: return kExitUsage;
    case ErrorCode::InputNotFound:
    case ErrorCode::InputUnreadable:
    case ErrorCode::UnsupportedInput: return kExitInput;
    case ErrorCode::NonFiniteData: return kExitData;
    case ErrorCode::OutputError: return kExitOutput;
    case ErrorCode::ResourceLimit: return kExitResource;
    case ErrorCode::Cancelled: return kExitCancelled;
    case ErrorCode::Internal: return kExitInternal;
    }
    return kExitInternal;
}

// The flag a library options field is set by, for the errors that name one
// (texkit::Error::option): the library speaks of its fields, the user typed flags.
std::string flag_for_option(const std::string& field) {
    static const std::map<std::string, std::string> kFlags = {
        {"constant_color_detect", "--constant-color-detect"},
        {"container_format", "--format"},
        {"dds_header", "--dds-header"},
        {"depth", "--size"},
        {"format", "--format"},
        {"frequency", "--frequency"},
        {"from", "--from"},
        {"from_layout", "--from-layout"},
        {"gain", "--gain"},
        {"height_channel", "--channel"},
        {"lacunarity", "--lacunarity"},
        {"layout", "--layout"},
        {"levels_as_files", "--levels-as-files"},
        {"max_levels", "--max-levels"},
        {"max_memory", "--max-memory"},
        {"mipmap", "--mipmap"},
        {"monochrome_detect", "--monochrome-detect"},
        {"nan", "--nan black|neighbors"},
        {"normal_map", "--normal-map"},
        {"octaves", "--octaves"},
        {"opaque_detect", "--opaque-detect"},
        {"origin", "--origin"},
        {"output", "-o"},
        {"output_colorspace", "--output-colorspace"},
        {"to", "--to"},
        {"type", "--type"},
        {"update", "--update"},
        {"width", "--size"},
        {"wrap", "--wrap"},
    };
    auto it = kFlags.find(field);
    return it == kFlags.end() ? std::string() : it->second;
}

int report_error(const std::string& prog, const texkit::Status& status) {
    if (status.ok()) return kExitOk;
    std::string msg = status.message();
    if (const std::string flag = flag_for_option(status.option()); !flag.empty())
        msg += " (" + flag + ")";
    for (char& c : msg)
        if (c == '\n') c = ' ';
    if (json_errors()) {
        const nlohmann::json j = {{"status", "error"},
                                  {"code", std::string(texkit::to_string(status.code()))},
                                  {"message", msg}};
        std::printf("%s\n", j.dump(2).c_str());
        std::fflush(stdout);
    }
    std::fprintf(diag(), "%s: error: %s\n", prog.c_str(), msg.c_str());
    return exit_code_for(status.code());
}

void warn(const std::string& prog, const std::string& message) {
    std::fprintf(diag(), "%s: warning: %s\n", prog.c_str(), message.c_str());
}

std::string version_string(const std::string& tool) {
    return tool + " (texkit) " TEXKIT_CLI_VERSION;
}

void set_formatter(CLI::App& app) {
    app.get_formatter()->column_width(34);
    app.option_defaults()->always_capture_default();
}

namespace {
size_t edit_distance(const std::string& a, const std::string& b) {
    std::vector<size_t> row(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
        size_t diag = row[0];
        row[0] = i;
        for (size_t j = 1; j <= b.size(); ++j) {
            const size_t up = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1])});
            diag = up;
        }
    }
    return row[b.size()];
}

// The closest of `names` to `word` when it is close enough to be a typo ("" if none).
std::string closest(const std::string& word, const std::vector<std::string>& names) {
    std::string best;
    size_t best_d = std::max<size_t>(2, word.size() / 3) + 1;
    for (const auto& n : names) {
        const size_t d = edit_distance(word, n);
        if (d < best_d) {
            best_d = d;
            best = n;
        }
    }
    return best;
}

// The deepest subcommand the parser entered (the app itself if none).
CLI::App* parsed_leaf(CLI::App& app) {
    for (CLI::App* sub : app.get_subcommands())
        if (sub->parsed()) return parsed_leaf(*sub);
    return &app;
}

// Every long and short flag name of `app` ("--filter", "-o").
std::vector<std::string> flag_names(const CLI::App& app) {
    std::vector<std::string> names;
    for (const CLI::Option* o : app.get_options()) {
        for (const auto& l : o->get_lnames()) names.push_back("--" + l);
        for (const auto& s : o->get_snames()) names.push_back("-" + s);
    }
    return names;
}

// A parse error in words a user can act on: an unknown subcommand or flag is named,
// with the closest existing one.
std::string parse_error_message(CLI::App& app, const CLI::ParseError& e) {
    CLI::App* leaf = parsed_leaf(app);
    const std::vector<std::string> extra = leaf->remaining();
    const auto all_subs = app.get_subcommands([](CLI::App*) { return true; });
    if (leaf == &app && !all_subs.empty() && !extra.empty() &&
        extra[0].rfind("-", 0) != 0) {
        std::vector<std::string> subs;
        for (const CLI::App* s : all_subs) subs.push_back(s->get_name());
        const std::string near = closest(extra[0], subs);
        return "unknown subcommand '" + extra[0] + "'" +
               (near.empty() ? "" : "; did you mean '" + near + "'?");
    }
    for (const auto& x : extra) {
        if (x.rfind("-", 0) != 0 || x == "-" || x == "--json") continue;
        const std::string flag = x.substr(0, x.find('='));
        const std::string near = closest(flag, flag_names(*leaf));
        return "unknown option '" + flag + "'" +
               (near.empty() ? "" : "; did you mean '" + near + "'?");
    }
    std::string what = e.what();
    for (char& c : what)
        if (c == '\n') c = ' ';
    return what;
}

bool json_requested(CLI::App& app) {
    if (json_errors()) return true;
    for (CLI::App* a = &app;;) {
        for (const auto& x : a->remaining())
            if (x == "--json") return true;
        if (const CLI::Option* o = a->get_option_no_throw("--json"); o && o->count())
            return true;
        CLI::App* next = nullptr;
        for (CLI::App* sub : a->get_subcommands())
            if (sub->parsed()) next = sub;
        if (!next) return false;
        a = next;
    }
}
}  // namespace

int handle_parse_error(CLI::App& app, const CLI::ParseError& e, const std::string& prog) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    const std::string msg = parse_error_message(app, e);
    if (json_requested(app)) {
        // "a script always reads one JSON object", usage errors included.
        const nlohmann::json j = {
            {"status", "error"},
            {"code", std::string(texkit::to_string(texkit::ErrorCode::InvalidArgument))},
            {"message", msg}};
        std::printf("%s\n", j.dump(2).c_str());
        std::fflush(stdout);
    }
    std::fprintf(diag(), "%s: error: %s (see --help)\n", prog.c_str(), msg.c_str());
    return kExitUsage;
}

int run_guarded(const std::string& prog, const std::function<int()>& fn) {
    // SIGINT/SIGTERM/SIGHUP remove in-flight temporaries and end the process with the
    // signal (texkit/io/interrupt.h); the data segment is capped at --max-memory.
    texkit::install_interrupt_cleanup();
    apply_memory_cap();
    return run_catching(prog, fn);
}

int run_catching(const std::string& prog, const std::function<int()>& fn) {
    try {
        return fn();
    } catch (const std::bad_alloc&) {
        std::fprintf(diag(), "%s: error: out of memory\n", prog.c_str());
        return kExitResource;
    } catch (const std::exception& e) {
        std::fprintf(diag(), "%s: error: internal error: %s\n", prog.c_str(), e.what());
        return kExitInternal;
    }
}

ProgressBar::ProgressBar(std::string label, bool enabled)
    : m_label(std::move(label)),
      m_enabled(enabled && isatty(STDERR_FILENO)),
      m_start(std::chrono::steady_clock::now()) {}

ProgressBar::~ProgressBar() {
    finish();
}

bool ProgressBar::update(float fraction) {
    if (!m_enabled) return true;
    const int percent = int(std::clamp(fraction, 0.f, 1.f) * 100.f);
    if (percent == m_last_percent) return true;
    const auto elapsed = std::chrono::steady_clock::now() - m_start;
    if (!m_drawn && elapsed < std::chrono::milliseconds(500)) return true;
    m_last_percent = percent;
    m_drawn = true;
    constexpr int kWidth = 30;
    const int filled = percent * kWidth / 100;
    std::string bar(size_t(filled), '#');
    bar.append(size_t(kWidth - filled), '.');
    std::fprintf(diag(), "\r%s [%s] %3d%%", m_label.c_str(), bar.c_str(), percent);
    std::fflush(diag());
    return true;
}

void ProgressBar::finish() {
    if (m_enabled && m_drawn) {
        std::fprintf(diag(), "\r\033[K");
        std::fflush(diag());
        m_drawn = false;
    }
}

std::function<bool(float)> ProgressBar::callback() {
    return [this](float f) { return update(f); };
}

texkit::Status parse_filter_option(const std::string& value, texkit::FilterKind* out) {
    if (value.empty()) return {};
    auto f = texkit::parse_filter(value);
    if (!f) {
        std::string names;
        for (auto k : texkit::all_filters())
            names += (names.empty() ? "" : "|") + std::string(texkit::to_string(k));
        return {texkit::ErrorCode::InvalidArgument,
                "unknown --filter '" + value + "' (" + names + ")"};
    }
    *out = *f;
    return {};
}

texkit::Status parse_wrap_options(const std::string& wrap, const std::string& swrap,
                                  const std::string& twrap, texkit::WrapMode* s,
                                  texkit::WrapMode* t) {
    auto one = [](const std::string& v, texkit::WrapMode* m) -> texkit::Status {
        if (v.empty()) return {};
        auto w = texkit::parse_wrap_mode(v);
        if (!w)
            return {texkit::ErrorCode::InvalidArgument,
                    "unknown wrap mode '" + v + "' (black|clamp|repeat|mirror)"};
        *m = *w;
        return {};
    };
    for (auto [v, m] : {std::pair{&wrap, s}, {&wrap, t}, {&swrap, s}, {&twrap, t}})
        if (auto st = one(*v, m); !st) return st;
    return {};
}

texkit::Status parse_nan_option(const std::string& value, texkit::NanPolicy* out) {
    if (value.empty()) return {};
    auto n = texkit::parse_nan_policy(value);
    if (!n)
        return {texkit::ErrorCode::InvalidArgument,
                "unknown --nan '" + value + "' (refuse|black|neighbors)"};
    *out = *n;
    return {};
}

void add_threads_option(CLI::App& app, int* threads) {
    app.add_option(
           "--threads", *threads,
           "Worker threads (0 = one per core). Results are identical for any value.")
        ->check(CLI::Range(0, 1024));
}

}  // namespace texkit_cli
