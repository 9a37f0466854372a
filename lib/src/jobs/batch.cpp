// Batch manifests, planning, up-to-date stamps, sharding and running jobs on an
// Executor, described in texkit/jobs/batch.h. No process is spawned here: how a job
// runs is the caller's JobRunner (texgen batch: tools/texgen/batch_runners.h).
#include "texkit/jobs/batch.h"

#include <xxhash.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "texkit/io/io.h"
#include "texkit/jobs/texture.h"
#include "texkit/version.h"

#if __has_include(<toml++/toml.h>)
// Header-only use of toml++ (Debian's libtomlplusplus-dev): nothing to link.
// toml++ 3.3 asserts some grammar facts it has not checked (a table header starts
// with a key character, an array element is not '}'), and with NDEBUG it tells the
// optimiser to assume them (__builtin_assume under clang): undefined behaviour on a
// malformed manifest (found by fuzz_manifest). Its asserts are made no-ops and NDEBUG
// is hidden while it is included, so no build assumes them; the parser then reports
// those inputs as errors, which fuzz_manifest checks under ASan and UBSan.
#define TOML_HEADER_ONLY 1
#define TOML_ASSERT(expr) static_cast<void>(0)
#pragma push_macro("NDEBUG")
#undef NDEBUG
#include <toml++/toml.h>
#pragma pop_macro("NDEBUG")
#define TEXKIT_HAVE_TOML 1
#else
#define TEXKIT_HAVE_TOML 0
#endif

namespace texkit {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string hex64(uint64_t v) {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", (unsigned long long)v);
    return buf;
}

Error invalid(const std::string& where, const std::string& what) {
    return Error{ErrorCode::InvalidArgument, where + ": " + what};
}

bool listed(const std::vector<std::string>& keys, const std::string& bare) {
    return std::find(keys.begin(), keys.end(), bare) != keys.end();
}

std::string scalar_text(const json& v) {
    if (v.is_string()) return v.get<std::string>();
    return v.dump();  // numbers: shortest round-trip text ("0.5", "3")
}

// {"filter": "kaiser", "normal-map": true, "size": [256, 128]} as JobOptions, keys in
// sorted order (nlohmann::json objects are ordered maps): true -> no values, false and
// null -> dropped, arrays -> each element. *keyed receives the key's lines for the
// options that are not output-neutral.
Status collect_options(const json& options, const std::string& where,
                       const ManifestRules& rules, std::vector<JobOption>* out,
                       std::vector<std::string>* keyed) {
    for (const auto& [key, v] : options.items()) {
        const std::string bare = JobOption{key, {}}.bare_key();
        if (listed(rules.reserved_options, bare))
            return invalid(where, "'" + key +
                                      "' is not an option here (the output is the "
                                      "job's \"output\")");
        if (v.is_null() || (v.is_boolean() && !v.get<bool>())) continue;
        JobOption o{key, {}};
        if (v.is_object()) return invalid(where, "option '" + key + "' is an object");
        if (v.is_array()) {
            for (const auto& e : v) {
                if (e.is_object() || e.is_array() || e.is_null())
                    return invalid(where, "option '" + key + "' must hold scalars");
                o.values.push_back(scalar_text(e));
            }
        } else if (!v.is_boolean()) {
            o.values.push_back(scalar_text(v));
        }
        if (!listed(rules.output_neutral_options, bare)) {
            keyed->push_back("option=" + key);
            for (const auto& value : o.values) keyed->push_back("value=" + value);
        }
        out->push_back(std::move(o));
    }
    return {};
}

Result<std::vector<std::string>> string_list(const json& j, const std::string& where,
                                             const std::string& key) {
    std::vector<std::string> out;
    if (j.is_string()) {
        out.push_back(j.get<std::string>());
        return out;
    }
    if (!j.is_array()) return invalid(where, "'" + key + "' must be a string or a list");
    for (const auto& e : j) {
        if (!e.is_string()) return invalid(where, "'" + key + "' must list strings");
        out.push_back(e.get<std::string>());
    }
    return out;
}

std::string resolve(const std::string& base, const std::string& p) {
    fs::path path(p);
    if (path.is_relative() && !base.empty()) path = fs::path(base) / path;
    return path.lexically_normal().string();
}

Status check_keys(const json& obj, const std::string& where,
                  std::initializer_list<const char*> allowed) {
    for (const auto& [key, v] : obj.items()) {
        bool ok = false;
        for (const char* a : allowed) ok = ok || key == a;
        if (!ok) return invalid(where, "unknown key '" + key + "'");
    }
    return {};
}

#if TEXKIT_HAVE_TOML
json toml_to_json(const toml::node& n) {
    if (auto* t = n.as_table()) {
        json o = json::object();
        for (const auto& [k, v] : *t) o[std::string(k.str())] = toml_to_json(v);
        return o;
    }
    if (auto* a = n.as_array()) {
        json arr = json::array();
        for (const auto& v : *a) arr.push_back(toml_to_json(v));
        return arr;
    }
    if (auto* s = n.as_string()) return s->get();
    if (auto* i = n.as_integer()) return i->get();
    if (auto* f = n.as_floating_point()) return f->get();
    if (auto* b = n.as_boolean()) return b->get();
    std::ostringstream os;  // dates and times: their TOML text
    n.visit([&](const auto& v) { os << v; });
    return os.str();
}
#endif

#if TEXKIT_HAVE_TOML
// What texkit does to a TOML manifest before toml++ 3.3 (Debian 12) sees it, because
// toml++ mis-handles some input:
// - it reaches __builtin_unreachable (undefined behaviour in every build) when it asks
//   whether a non-ASCII character in U+00A1..U+0499 or U+FB66..U+FEFE is whitespace,
//   which its look-ahead does for such a character anywhere after a bare value on a
//   malformed line (found by fuzz_manifest: `1="*""[\xcb\x9a`). So toml++ is only ever
//   given ASCII: non-ASCII characters in basic strings become \uXXXX / \UXXXXXXXX
//   escapes (toml++ decodes them back to the same UTF-8), literal strings ('...',
//   '''...''') become the equivalent basic strings, non-ASCII bytes in comments become
//   '?', and outside strings and comments they are an error (TOML allows none there);
// - it asserts, rather than checks, that a table header starts with a key character
//   ('[' then a newline, '#', '=' ...): that is an error here, with a clear message.
// Control bytes other than tab, CR and LF outside strings and comments are errors too.
// Strings and comments are found the way the TOML grammar defines them; a '[' that
// starts a line while no array or inline-table value is open begins a header. Line
// numbers in toml++'s messages stay right; columns count the rewritten line. Cost: one
// pass. Returns the error in toml++'s "line L, column C" form, else fills *ascii.
class TomlAsciiRewriter {
public:
    explicit TomlAsciiRewriter(std::string_view text) : t(text) {}

    // The whole rewrite; returns the error, else fills *ascii.
    std::optional<std::string> run(std::string* ascii) {
        out.clear();
        out.reserve(t.size() + t.size() / 8);
        for (size_t i = 0; i < t.size(); ++i)
            if (auto e = step(&i)) return e;
        *ascii = std::move(out);
        return std::nullopt;
    }

private:
    std::string_view t;
    std::string out;
    size_t line = 1, line_start = 0;
    int depth = 0;  // open '[' / '{' of values (not of headers)
    bool at_line_start = true, in_header = false;

    static bool bare(unsigned char c) {
        return std::isalnum(c) || c == '_' || c == '-' || c == '"' || c == '\'';
    }

    std::string error_at(size_t at, const std::string& what) const {
        const unsigned char b = at < t.size() ? static_cast<unsigned char>(t[at]) : 0;
        char shown[16];
        if (at >= t.size())
            std::snprintf(shown, sizeof shown, "the end");
        else if (b >= 0x20 && b < 0x7f)
            std::snprintf(shown, sizeof shown, "'%c'", b);
        else
            std::snprintf(shown, sizeof shown, "byte 0x%02x", b);
        return "parse error at line " + std::to_string(line) + ", column " +
               std::to_string(at - line_start + 1) + ": " + what + ", saw " + shown;
    }

    // Decodes the UTF-8 sequence at t[i] (a byte >= 0x80) into out as an escape;
    // returns its length, 0 if it is not valid UTF-8 (overlong, surrogate, > U+10FFFF).
    size_t escape_utf8(size_t i) {
        const unsigned char b0 = static_cast<unsigned char>(t[i]);
        const size_t len = b0 >= 0xf0 ? 4 : b0 >= 0xe0 ? 3 : b0 >= 0xc0 ? 2 : 0;
        if (len == 0 || b0 > 0xf4 || i + len > t.size()) return 0;
        uint32_t cp = b0 & (0x7f >> len);
        for (size_t k = 1; k < len; ++k) {
            const unsigned char b = static_cast<unsigned char>(t[i + k]);
            if ((b & 0xc0) != 0x80) return 0;
            cp = cp << 6 | (b & 0x3f);
        }
        static constexpr uint32_t kMin[] = {0, 0, 0x80, 0x800, 0x10000};
        if (cp < kMin[len] || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) return 0;
        char e[12];
        if (cp <= 0xffff)
            std::snprintf(e, sizeof e, "\\u%04X", unsigned(cp));
        else
            std::snprintf(e, sizeof e, "\\U%08X", unsigned(cp));
        out += e;
        return len;
    }

    void new_line(size_t next) {
        ++line;
        line_start = next;
    }

    // One token starting at t[*i]; *i is left on its last byte.
    std::optional<std::string> step(size_t* i) {
        const char c = t[*i];
        if (c == '\n') {
            new_line(*i + 1);
            at_line_start = depth == 0 && !in_header;
            out += c;
            return std::nullopt;
        }
        if (c == ' ' || c == '\t' || c == '\r') {
            out += c;
            return std::nullopt;
        }
        if (c == '#') return copy_comment(i);
        if (c == '"' || c == '\'') return copy_string(i);
        if (c == '[' && at_line_start && depth == 0) return copy_header_start(i);
        const unsigned char b = static_cast<unsigned char>(c);
        if (b >= 0x80 || b < 0x20 || b == 0x7f)
            return error_at(*i, "only ASCII is allowed outside strings and comments");
        out += c;
        at_line_start = false;
        if (in_header) {
            if (c == ']') in_header = false;
            return std::nullopt;
        }
        if (c == '[' || c == '{') ++depth;
        if ((c == ']' || c == '}') && depth > 0) --depth;
        return std::nullopt;
    }

    // A comment, to the end of the line: non-ASCII bytes become '?'.
    std::optional<std::string> copy_comment(size_t* i) {
        size_t j = *i;
        for (; j < t.size() && t[j] != '\n'; ++j)
            out += static_cast<unsigned char>(t[j]) >= 0x80 ? '?' : t[j];
        *i = j - 1;
        return std::nullopt;
    }

    // A basic or literal string, with the """ / ''' multi-line forms, as a basic string.
    std::optional<std::string> copy_string(size_t* i) {
        const char c = t[*i];
        const bool literal = c == '\'';
        const bool triple = t.substr(*i, 3) == std::string(3, c);
        const size_t open = *i;
        const std::string quote(triple ? 3 : 1, '"');
        out += quote;
        size_t j = open + quote.size();
        bool closed = false;
        for (; j < t.size(); ++j) {
            if (t[j] == c && (!triple || t.substr(j, 3) == std::string(3, c))) {
                // A multi-line string may end with one or two more quotes (content).
                size_t extra = 0;
                while (triple && extra < 2 && j + 3 < t.size() && t[j + 3] == c) {
                    out += c;
                    ++j, ++extra;
                }
                j += quote.size() - 1;
                closed = true;
                break;
            }
            if (t[j] == '\n') {
                if (!triple) break;
                new_line(j + 1);
            }
            if (auto e = copy_string_byte(literal, &j)) return e;
        }
        if (!closed) return error_at(open, "unterminated string");
        out += quote;
        *i = j;
        at_line_start = false;
        return std::nullopt;
    }

    // One byte (or UTF-8 sequence, or escape) of string content at t[*j].
    std::optional<std::string> copy_string_byte(bool literal, size_t* j) {
        const unsigned char b = static_cast<unsigned char>(t[*j]);
        if (b >= 0x80) {
            const size_t n = escape_utf8(*j);
            if (n == 0) return error_at(*j, "invalid UTF-8 in a string");
            *j += n - 1;
        } else if (literal && (t[*j] == '\\' || t[*j] == '"')) {
            out += '\\';  // literal -> basic: escape what basic strings interpret
            out += t[*j];
        } else if (!literal && t[*j] == '\\' && *j + 1 < t.size()) {
            if (static_cast<unsigned char>(t[*j + 1]) >= 0x80)
                return error_at(*j + 1, "invalid escape sequence in a string");
            out += t[*j];
            out += t[++*j];
            if (t[*j] == '\n')
                new_line(*j + 1);  // line-ending backslash, multi-line string
        } else {
            out += t[*j];
        }
        return std::nullopt;
    }

    // '[' or '[[' at the start of a line: a table header, which must start with a key.
    std::optional<std::string> copy_header_start(size_t* i) {
        size_t j = *i + 1;
        if (j < t.size() && t[j] == '[') ++j;
        while (j < t.size() && (t[j] == ' ' || t[j] == '\t')) ++j;
        if (j < t.size() && !bare(static_cast<unsigned char>(t[j])) && t[j] != ']')
            return error_at(j, "expected a bare key or a quoted key in the table header");
        out.append(t.substr(*i, j - *i));
        in_header = true;
        at_line_start = false;
        *i = j - 1;
        return std::nullopt;
    }
};

std::optional<std::string> toml_to_ascii(std::string_view t, std::string* ascii) {
    ascii->clear();
    return TomlAsciiRewriter(t).run(ascii);
}
#endif

Result<json> parse_text(std::string_view text, ManifestFormat format,
                        const std::string& name) {
    if (format == ManifestFormat::Json) {
        try {
            return json::parse(text.begin(), text.end());
        } catch (const json::parse_error& e) {
            std::string what = e.what();
            const auto pos = what.find("parse error");
            return Error{
                ErrorCode::InputUnreadable,
                name + ": " + (pos == std::string::npos ? what : what.substr(pos))};
        } catch (const json::exception& e) {
            // out_of_range 406: a number too large for a double ("1e999"; found by
            // fuzz_manifest), which nlohmann reports apart from syntax errors.
            std::string what = e.what();
            const auto pos = what.find("] ");
            return Error{
                ErrorCode::InputUnreadable,
                name + ": " + (pos == std::string::npos ? what : what.substr(pos + 2))};
        }
    }
#if TEXKIT_HAVE_TOML
    std::string ascii;
    if (auto problem = toml_to_ascii(text, &ascii))
        return Error{ErrorCode::InputUnreadable, name + ": " + *problem};
    try {
        toml::table t = toml::parse(ascii, name);
        return toml_to_json(t);
    } catch (const toml::parse_error& e) {
        const auto& b = e.source().begin;
        return Error{ErrorCode::InputUnreadable, name + ": parse error at line " +
                                                     std::to_string(b.line) + ", column " +
                                                     std::to_string(b.column) + ": " +
                                                     std::string(e.description())};
    }
#else
    return Error{ErrorCode::UnsupportedInput,
                 name +
                     ": this texkit was built without TOML support (toml++, Debian "
                     "package libtomlplusplus-dev); use a JSON manifest"};
#endif
}

// Merges option objects: later keys win; a null value removes the key (kept as null so
// that collect_options drops it).
void merge_into(json* dst, const json& src) {
    for (const auto& [k, v] : src.items()) (*dst)[k] = v;
}

uint64_t xxh3(std::string_view s) {
    return XXH3_64bits(s.data(), s.size());
}

Status hash_file(XXH3_state_t* st, const std::string& path) {
    std::error_code ec;
    if (!fs::exists(path, ec) || fs::is_directory(path, ec))
        return {ErrorCode::InputNotFound, path + ": no such file"};
    std::ifstream f(path, std::ios::binary);
    if (!f) return {ErrorCode::InputUnreadable, path + ": cannot open"};
    std::vector<char> buf(1 << 20);
    uint64_t total = 0;
    while (f) {
        f.read(buf.data(), std::streamsize(buf.size()));
        const auto got = f.gcount();
        if (got > 0) XXH3_64bits_update(st, buf.data(), size_t(got));
        total += uint64_t(got);
    }
    if (f.bad()) return {ErrorCode::InputUnreadable, path + ": read error"};
    // The length ends the file's bytes, so no two file lists hash alike by shifting bytes.
    XXH3_64bits_update(st, &total, sizeof total);
    return {};
}

Result<std::string> file_hash(const std::string& path) {
    XXH3_state_t* st = XXH3_createState();
    XXH3_64bits_reset(st);
    Status s = hash_file(st, path);
    const uint64_t h = XXH3_64bits_digest(st);
    XXH3_freeState(st);
    if (!s) return s;
    return hex64(h);
}

}  // namespace

std::string JobOption::bare_key() const {
    return key.substr(std::min(key.find_first_not_of('-'), key.size()));
}

std::string_view to_string(BatchTool tool) {
    return tool == BatchTool::Texconv ? "texconv" : "texgen";
}
std::optional<BatchTool> parse_batch_tool(std::string_view name) {
    if (name == "texgen") return BatchTool::Texgen;
    if (name == "texconv") return BatchTool::Texconv;
    return std::nullopt;
}

std::string_view to_string(ShardMode mode) {
    return mode == ShardMode::Index ? "index" : "hash";
}
std::optional<ShardMode> parse_shard_mode(std::string_view name) {
    if (name == "hash") return ShardMode::Hash;
    if (name == "index") return ShardMode::Index;
    return std::nullopt;
}

std::string_view to_string(JobStatus status) {
    switch (status) {
    case JobStatus::Ok: return "ok";
    case JobStatus::UpToDate: return "up-to-date";
    case JobStatus::Failed: return "failed";
    case JobStatus::NotRun: return "not-run";
    case JobStatus::Planned: return "planned";
    }
    return "failed";
}

bool toml_manifests_supported() {
    return TEXKIT_HAVE_TOML != 0;
}

namespace {

// The manifest's top level: its keys, version, and defaults (tool, command, options,
// args, commands).
Status check_manifest_root(const json& root, const std::string& name, json* defaults) {
    if (!root.is_object()) return invalid(name, "a manifest is an object with \"jobs\"");
    if (auto s = check_keys(root, name, {"version", "defaults", "jobs"}); !s) return s;
    if (root.contains("version") && root["version"] != 1)
        return invalid(name, "unsupported manifest version " + root["version"].dump() +
                                 " (this texkit reads version 1)");
    *defaults = root.value("defaults", json::object());
    if (!defaults->is_object()) return invalid(name, "\"defaults\" must be an object");
    if (auto s = check_keys(*defaults, name + ": defaults",
                            {"tool", "command", "options", "args", "commands"});
        !s)
        return s;
    if (!defaults->value("commands", json::object()).is_object())
        return invalid(name, "defaults.commands maps a command to its default options");
    if (!root.contains("jobs") || !root["jobs"].is_array())
        return invalid(name, "\"jobs\" must be a list of jobs");
    return {};
}

// The job's tool and (texgen) subcommand, from the job or the defaults.
Status read_job_tool(const json& j, const json& defaults, const std::string& where,
                     BatchJob* job) {
    const std::string tool = j.value("tool", defaults.value("tool", std::string("texgen")));
    auto t = parse_batch_tool(tool);
    if (!t) return invalid(where, "unknown tool '" + tool + "' (texgen|texconv)");
    job->tool = *t;
    if (job->tool == BatchTool::Texconv) {
        if (j.contains("command"))
            return invalid(where, "texconv has no subcommands; drop \"command\"");
        return {};
    }
    job->command = j.value("command", defaults.value("command", std::string()));
    if (job->command.empty())
        return invalid(where, "no \"command\" (a texgen subcommand such as mipmap)");
    if (job->command.find_first_of(" /\\") != std::string::npos || job->command[0] == '-')
        return invalid(where, "bad command '" + job->command + "'");
    if (job->command == "batch") return invalid(where, "a batch job cannot run batch");
    return {};
}

// A job's paths as the manifest writes them (relative to its directory).
struct WrittenPaths {
    std::string output;
    std::vector<std::string> inputs, depends, outputs;
};

Status read_job_output(const json& j, const std::string& where, WrittenPaths* w) {
    if (!j.contains("output") || !j["output"].is_string() ||
        j["output"].get<std::string>().empty())
        return invalid(where, "no \"output\"");
    w->output = j["output"].get<std::string>();
    return {};
}

// "input"/"inputs", "depends" and "outputs" (which defaults to "output").
Status read_job_paths(const json& j, const std::string& where, WrittenPaths* w) {
    if (j.contains("input") && j.contains("inputs"))
        return invalid(where, "give \"input\" or \"inputs\", not both");
    for (const char* key : {"input", "inputs"})
        if (j.contains(key)) {
            auto l = string_list(j[key], where, key);
            if (!l) return l.error();
            w->inputs = l.value();
        }
    if (j.contains("depends")) {
        auto l = string_list(j["depends"], where, "depends");
        if (!l) return l.error();
        w->depends = l.value();
    }
    w->outputs = {w->output};
    if (j.contains("outputs")) {
        auto l = string_list(j["outputs"], where, "outputs");
        if (!l) return l.error();
        w->outputs = l.value();
        if (w->outputs.empty()) return invalid(where, "\"outputs\" is empty");
    }
    return {};
}

// The job's options: defaults.options, then defaults.commands[command] (and
// ["texconv"]), then the job's options, merged key by key; then defaults' and the job's
// "args". *keyed receives what the job key records of them.
Status read_job_args(const json& j, const json& defaults, const std::string& where,
                     const std::string& name, const ManifestRules& rules, BatchJob* job,
                     std::vector<std::string>* keyed) {
    const json commands = defaults.value("commands", json::object());
    json options = defaults.value("options", json::object());
    if (!options.is_object()) return invalid(name, "defaults.options must be an object");
    if (commands.contains(job->command)) merge_into(&options, commands[job->command]);
    if (job->tool == BatchTool::Texconv && commands.contains("texconv"))
        merge_into(&options, commands["texconv"]);
    if (j.contains("options")) {
        if (!j["options"].is_object())
            return invalid(where, "\"options\" must be an object");
        merge_into(&options, j["options"]);
    }
    if (auto s = collect_options(options, where, rules, &job->options, keyed); !s) return s;
    for (const json* extra : std::initializer_list<const json*>{&defaults, &j}) {
        if (!extra->contains("args")) continue;
        auto l = string_list((*extra)["args"], where, "args");
        if (!l) return l.error();
        job->args.insert(job->args.end(), l.value().begin(), l.value().end());
        for (const auto& a : l.value()) keyed->push_back("arg=" + a);
    }
    return {};
}

// The key: everything but file content, with paths as written (one field a line).
std::string job_key(const BatchJob& job, const WrittenPaths& w,
                    const std::vector<std::string>& keyed) {
    std::string k =
        "tool=" + std::string(to_string(job.tool)) + "\ncommand=" + job.command + "\n";
    for (const auto& p : w.inputs) k += "input=" + p + "\n";
    for (const auto& p : w.depends) k += "depends=" + p + "\n";
    k += "output=" + w.output + "\n";
    for (const auto& p : w.outputs) k += "outputs=" + p + "\n";
    for (const auto& line : keyed) k += line + "\n";
    return k;
}

// What the jobs so far have claimed: ids, and resolved output -> job id.
struct ManifestClaims {
    std::set<std::string> ids;
    std::map<std::string, std::string> output_owner;
};

Result<BatchJob> read_job(const json& j, const json& defaults, const std::string& where,
                          const std::string& name, const std::string& base_dir,
                          const ManifestRules& rules, ManifestClaims* claims) {
    if (!j.is_object()) return invalid(where, "a job is an object");
    if (auto s = check_keys(j, where,
                            {"id", "tool", "command", "input", "inputs", "depends",
                             "output", "outputs", "options", "args"});
        !s)
        return s;
    BatchJob job;
    if (auto s = read_job_tool(j, defaults, where, &job); !s) return s;
    WrittenPaths w;
    if (auto s = read_job_output(j, where, &w); !s) return s;
    job.id = j.value("id", w.output);
    if (job.id.empty()) return invalid(where, "empty \"id\"");
    if (!claims->ids.insert(job.id).second)
        return invalid(where, "duplicate id '" + job.id + "'");
    if (auto s = read_job_paths(j, where, &w); !s) return s;
    std::vector<std::string> keyed;
    if (auto s = read_job_args(j, defaults, where, name, rules, &job, &keyed); !s) return s;
    for (const auto& p : w.inputs) job.inputs.push_back(resolve(base_dir, p));
    for (const auto& p : w.depends) job.depends.push_back(resolve(base_dir, p));
    job.output = resolve(base_dir, w.output);
    for (const auto& p : w.outputs) {
        job.outputs.push_back(resolve(base_dir, p));
        auto [it, fresh] = claims->output_owner.emplace(job.outputs.back(), job.id);
        if (!fresh)
            return invalid(
                where, "output '" + p + "' is also written by job '" + it->second + "'");
    }
    job.key = job_key(job, w, keyed);
    return job;
}

// Jobs are independent: none reads what another writes (shards run them anywhere, in
// any order).
Status check_jobs_independent(const BatchManifest& m, const ManifestClaims& claims,
                              const std::string& name) {
    for (const auto& job : m.jobs)
        for (const auto* list : {&job.inputs, &job.depends})
            for (const auto& p : *list)
                if (auto it = claims.output_owner.find(p); it != claims.output_owner.end())
                    return invalid(name, "job '" + job.id + "' reads '" + p +
                                             "', the output of job '" + it->second +
                                             "'; jobs must be independent (use two "
                                             "manifests, one after the other)");
    return {};
}

Result<BatchManifest> parse_manifest_checked(std::string_view text, ManifestFormat format,
                                             const std::string& base_dir,
                                             const std::string& name,
                                             const ManifestRules& rules) {
    auto parsed = parse_text(text, format, name);
    if (!parsed) return parsed.error();
    const json& root = parsed.value();
    json defaults;
    if (auto s = check_manifest_root(root, name, &defaults); !s) return s;
    BatchManifest m;
    m.base_dir = base_dir;
    ManifestClaims claims;
    size_t position = 0;
    for (const json& j : root["jobs"]) {
        const std::string where = name + ": job " + std::to_string(position++);
        auto job = read_job(j, defaults, where, name, base_dir, rules, &claims);
        if (!job) return job.error();
        m.jobs.push_back(std::move(job.value()));
    }
    if (auto s = check_jobs_independent(m, claims, name); !s) return s;
    return m;
}

}  // namespace

Result<BatchManifest> parse_manifest(std::string_view text, ManifestFormat format,
                                     const std::string& base_dir, const std::string& name,
                                     const ManifestRules& rules) {
    try {
        return parse_manifest_checked(text, format, base_dir, name, rules);
    } catch (const json::exception& e) {
        // A value of the wrong type where the checks above read it with json::value()
        // or get<>() (`command = { ... }`; found by fuzz_manifest): nlohmann throws
        // type_error. One line, the manifest's name first; never an escaped exception.
        std::string what = e.what();
        const auto pos = what.find("] ");
        return invalid(name, "a value has the wrong type (" +
                                 (pos == std::string::npos ? what : what.substr(pos + 2)) +
                                 ")");
    }
}

Result<BatchManifest> read_manifest(const std::string& path, const ManifestRules& rules) {
    std::error_code ec;
    if (!fs::exists(path, ec) || fs::is_directory(path, ec))
        return Error{ErrorCode::InputNotFound, path + ": no such manifest"};
    std::ifstream f(path, std::ios::binary);
    if (!f) return Error{ErrorCode::InputUnreadable, path + ": cannot open"};
    const std::string text((std::istreambuf_iterator<char>(f)), {});
    const std::string ext = fs::path(path).extension().string();
    const ManifestFormat fmt = ext == ".toml" ? ManifestFormat::Toml : ManifestFormat::Json;
    std::string base = fs::path(path).parent_path().string();
    auto m = parse_manifest(text, fmt, base, path, rules);
    if (m) m->path = path;
    return m;
}

Result<Shard> parse_shard(std::string_view text) {
    const std::string s(text);
    int i = -1, n = -1;
    char slash = 0, extra = 0;
    if (std::sscanf(s.c_str(), "%d%c%d%c", &i, &slash, &n, &extra) != 3 || slash != '/')
        return Error{ErrorCode::InvalidArgument, "bad shard '" + s + "' (I/N, e.g. 0/4)"};
    if (n < 1 || i < 0 || i >= n)
        return Error{ErrorCode::InvalidArgument,
                     "bad shard '" + s + "': need N >= 1 and 0 <= I < N (0-based)"};
    return Shard{i, n};
}

namespace {

// A whole decimal integer (optionally negative), else nullopt.
std::optional<long long> env_integer(const EnvLookup& env, const char* name) {
    const char* v = env(name);
    if (!v || !*v) return std::nullopt;
    char* end = nullptr;
    errno = 0;
    const long long n = std::strtoll(v, &end, 10);
    if (errno != 0 || *end != '\0') return std::nullopt;
    return n;
}

Result<Shard> shard_in_range(long long index, long long count, const std::string& from) {
    if (count < 1 || count > (1 << 30) || index < 0 || index >= count)
        return Error{ErrorCode::InvalidArgument,
                     "shard auto: " + from + " gives index " + std::to_string(index) +
                         " of " + std::to_string(count) + " (need 0 <= I < N)"};
    return Shard{int(index), int(count)};
}

}  // namespace

Result<Shard> resolve_shard(std::string_view text, const EnvLookup& env) {
    if (text != "auto" && text.substr(0, 5) != "auto/") return parse_shard(text);
    std::optional<long long> given;
    if (text.size() > 5) {
        auto n = parse_shard("0" + std::string(text.substr(4)));
        if (!n)
            return Error{ErrorCode::InvalidArgument,
                         "bad shard '" + std::string(text) + "' (auto or auto/N)"};
        given = n->count;
    }
    if (const char* id = env("SLURM_ARRAY_TASK_ID"); id && *id) {
        const auto task = env_integer(env, "SLURM_ARRAY_TASK_ID");
        const auto min = env("SLURM_ARRAY_TASK_MIN")
                             ? env_integer(env, "SLURM_ARRAY_TASK_MIN")
                             : std::optional<long long>(0);
        const auto step = env("SLURM_ARRAY_TASK_STEP")
                              ? env_integer(env, "SLURM_ARRAY_TASK_STEP")
                              : std::optional<long long>(1);
        const auto count = env_integer(env, "SLURM_ARRAY_TASK_COUNT");
        if (!task || !min || !step || *step < 1 || (!count && !given))
            return Error{ErrorCode::InvalidArgument,
                         "shard auto: SLURM_ARRAY_TASK_ID/_MIN/_STEP/_COUNT are not "
                         "integers (or _COUNT is unset)"};
        if (given && count && *given != *count)
            return Error{ErrorCode::InvalidArgument,
                         "shard auto/" + std::to_string(*given) +
                             ": SLURM_ARRAY_TASK_COUNT is " + std::to_string(*count)};
        if ((*task - *min) % *step != 0)
            return Error{ErrorCode::InvalidArgument,
                         "shard auto: SLURM_ARRAY_TASK_ID is not MIN + k * STEP"};
        return shard_in_range((*task - *min) / *step, given ? *given : *count,
                              "SLURM_ARRAY_TASK_ID");
    }
    if (const char* k = env("JOB_COMPLETION_INDEX"); k && *k) {
        const auto index = env_integer(env, "JOB_COMPLETION_INDEX");
        if (!index)
            return Error{ErrorCode::InvalidArgument,
                         "shard auto: JOB_COMPLETION_INDEX is not an integer"};
        if (!given)
            return Error{ErrorCode::InvalidArgument,
                         "shard auto: Kubernetes gives JOB_COMPLETION_INDEX but not the "
                         "count; use auto/N with N = the Job's completions"};
        return shard_in_range(*index, *given, "JOB_COMPLETION_INDEX");
    }
    return Error{ErrorCode::InvalidArgument,
                 "shard auto: neither SLURM_ARRAY_TASK_ID (Slurm job array) nor "
                 "JOB_COMPLETION_INDEX (Kubernetes Indexed Job) is set"};
}

int shard_of(const BatchJob& job, size_t position, int count, ShardMode mode) {
    if (count <= 1) return 0;
    if (mode == ShardMode::Index) return int(position % size_t(count));
    return int(xxh3(job.id) % uint64_t(count));
}

std::vector<size_t> jobs_in_shard(const BatchManifest& manifest, Shard shard,
                                  ShardMode mode) {
    std::vector<size_t> idx;
    for (size_t i = 0; i < manifest.jobs.size(); ++i)
        if (shard_of(manifest.jobs[i], i, shard.count, mode) == shard.index)
            idx.push_back(i);
    return idx;
}

Result<std::string> job_hash(const BatchJob& job) {
    XXH3_state_t* st = XXH3_createState();
    XXH3_64bits_reset(st);
    const std::string head = std::string("texkit=") + version() + "\n" + job.key;
    XXH3_64bits_update(st, head.data(), head.size());
    Status s;
    for (const auto* list : {&job.inputs, &job.depends})
        for (const auto& p : *list)
            if (s.ok()) s = hash_file(st, p);
    const uint64_t h = XXH3_64bits_digest(st);
    XXH3_freeState(st);
    if (!s) return s;
    return hex64(h);
}

std::string stamp_path(const BatchJob& job) {
    const fs::path p(job.output);
    // Built with += (GCC 12 warns falsely, -Wrestrict, on "." + std::string).
    std::string name = ".";
    name += p.filename().string();
    name += ".texkit-batch";
    return (p.parent_path() / name).string();
}

bool job_up_to_date(const BatchJob& job, const std::string& hash) {
    std::ifstream f(stamp_path(job));
    if (!f) return false;
    json st;
    try {
        st = json::parse(f);
    } catch (const json::exception&) {
        return false;
    }
    if (!st.is_object() || st.value("hash", std::string()) != hash) return false;
    const json outs = st.value("outputs", json::array());
    if (!outs.is_array() || outs.size() != job.outputs.size()) return false;
    for (size_t i = 0; i < job.outputs.size(); ++i) {
        auto h = file_hash(job.outputs[i]);
        if (!h || !outs[i].is_object() || outs[i].value("xxh3", std::string()) != h.value())
            return false;
    }
    return true;
}

Status write_stamp(const BatchJob& job, const std::string& hash) {
    json outs = json::array();
    for (const auto& o : job.outputs) {
        auto h = file_hash(o);
        if (!h)
            return {ErrorCode::OutputError,
                    o + ": the job succeeded but did not write this output (list every "
                        "file it writes in \"outputs\")"};
        outs.push_back({{"file", fs::path(o).filename().string()}, {"xxh3", h.value()}});
    }
    const json st = {{"texkit-batch-stamp", 1},
                     {"job", job.id},
                     {"hash", hash},
                     {"texkit", version()},
                     {"outputs", outs}};
    AtomicFile file(stamp_path(job));
    {
        std::ofstream f(file.temp_path(), std::ios::binary | std::ios::trunc);
        f << st.dump(1) << "\n";
        if (!f.flush())
            return {ErrorCode::OutputError, file.path() + ": cannot write the stamp"};
    }
    return file.commit();
}

JobResult run_job(const BatchJob& job, const BatchOptions& options,
                  const JobRunner& runner) {
    using clock = std::chrono::steady_clock;
    const auto t0 = clock::now();
    JobResult r;
    r.id = job.id;
    r.outputs = job.outputs;
    auto done = [&](JobStatus s) {
        r.status = s;
        r.seconds = std::chrono::duration<double>(clock::now() - t0).count();
        return r;
    };
    auto h = job_hash(job);
    if (!h) {
        r.error = h.error().message;
        r.exit_code = 3;  // what the tools themselves return for a missing input
        return done(JobStatus::Failed);
    }
    r.hash = h.value();
    if (!options.force && job_up_to_date(job, r.hash)) return done(JobStatus::UpToDate);
    if (options.dry_run) return done(JobStatus::Planned);
    for (const auto& o : job.outputs) {
        std::error_code ec;
        const fs::path dir = fs::path(o).parent_path();
        if (!dir.empty()) fs::create_directories(dir, ec);
    }
    const JobOutcome out = runner(job);
    r.exit_code = out.exit_code;
    if (out.exit_code != 0) {
        r.error = out.error;
        return done(JobStatus::Failed);
    }
    if (auto s = write_stamp(job, r.hash); !s) {
        r.error = s.message();
        r.exit_code = 5;  // the tools' exit code for output errors
        return done(JobStatus::Failed);
    }
    return done(JobStatus::Ok);
}

Result<BatchReport> run_batch(const BatchManifest& manifest, const BatchOptions& options,
                              const JobRunner& runner, const Executor& exec) {
    if (options.shard.count < 1 || options.shard.index < 0 ||
        options.shard.index >= options.shard.count)
        return Error{ErrorCode::InvalidArgument, "bad shard: need 0 <= I < N"};
    const auto t0 = std::chrono::steady_clock::now();
    BatchReport report;
    report.shard = options.shard;
    report.shard_mode = options.shard_mode;
    report.manifest_jobs = manifest.jobs.size();
    const std::vector<size_t> idx =
        jobs_in_shard(manifest, options.shard, options.shard_mode);
    report.jobs.resize(idx.size());

    // One worker per executor thread; each takes the next job in manifest order until
    // none is left, so jobs start in manifest order whatever the scheduling. After a
    // failure (without keep_going) the jobs not yet taken are NotRun.
    std::atomic<size_t> next{0};
    std::atomic<bool> failed{false};
    const size_t workers = std::min(idx.size(), size_t(std::max(1, exec.threads())));
    exec.parallel_for(0, workers, 1, [&](size_t, size_t) {
        for (size_t k; (k = next.fetch_add(1)) < idx.size();) {
            const BatchJob& job = manifest.jobs[idx[k]];
            JobResult& r = report.jobs[k];
            if (failed.load() && !options.keep_going) {
                r.id = job.id;
                r.outputs = job.outputs;
                r.status = JobStatus::NotRun;
                continue;
            }
            r = run_job(job, options, runner);
            if (r.status == JobStatus::Failed) failed = true;
        }
    });

    for (const auto& r : report.jobs) {
        report.ran += r.status == JobStatus::Ok;
        report.up_to_date += r.status == JobStatus::UpToDate;
        report.failed += r.status == JobStatus::Failed;
        report.not_run += r.status == JobStatus::NotRun;
    }
    report.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return report;
}

std::string batch_report_json(const BatchReport& report, int indent) {
    json jobs = json::array();
    for (const auto& r : report.jobs) {
        json j = {{"id", r.id},
                  {"status", std::string(to_string(r.status))},
                  {"output", r.outputs.empty() ? std::string() : r.outputs[0]},
                  {"outputs", r.outputs},
                  {"hash", r.hash},
                  {"seconds", r.seconds}};
        if (r.status == JobStatus::Failed) {
            j["exit_code"] = r.exit_code;
            j["error"] = r.error;
        }
        jobs.push_back(std::move(j));
    }
    const json j = {{"status", report.ok() ? "ok" : "error"},
                    {"shard", std::to_string(report.shard.index) + "/" +
                                  std::to_string(report.shard.count)},
                    {"shard_mode", std::string(to_string(report.shard_mode))},
                    {"manifest_jobs", report.manifest_jobs},
                    {"shard_jobs", report.jobs.size()},
                    {"ran", report.ran},
                    {"up_to_date", report.up_to_date},
                    {"failed", report.failed},
                    {"not_run", report.not_run},
                    {"seconds", report.seconds},
                    {"texkit", version()},
                    {"jobs", jobs}};
    return j.dump(indent);
}

}  // namespace texkit
