// texbench stability: sweeps every sampling method into the regimes where methods fail
// (texkit::run_stability) and writes the table as Markdown and JSON. With
// --error-model it instead prints the measured error tables of Auto's model as C++
// (the initialisers lib/src/sample/method_select.cpp holds).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "common/cli.h"
#include "common/scripting.h"
#include "common/subcommand.h"
#include "engine/stability.h"
#include "texkit/io/io.h"

namespace {

struct StabilityArgs {
    std::string out_dir, json_file, markdown_file;
    bool quick = false, error_model = false, quiet = false, json = false;
    int model_samples = 2000;
    float tolerance = 0.01f, max_aniso = 16;
    int threads = 0;
};

nlohmann::json to_json(const texkit::StabilityReport& rep) {
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& r : rep.rows) {
        nlohmann::json j = {{"regime", r.regime},
                            {"case", r.param},
                            {"method", r.method},
                            {"samples", r.samples},
                            {"finite", r.finite()},
                            {"nonfinite", r.nonfinite},
                            {"min", r.min_value},
                            {"max", r.max_value},
                            {"texels_per_sample", r.texels_per_sample},
                            {"ns_per_sample", r.ns_per_sample},
                            {"breaks", r.breaks}};
        j["rms_error"] = r.rms_error < 0 ? nlohmann::json() : nlohmann::json(r.rms_error);
        j["max_error"] = r.max_error < 0 ? nlohmann::json() : nlohmann::json(r.max_error);
        j["variance_ratio"] =
            r.variance_ratio < 0 ? nlohmann::json() : nlohmann::json(r.variance_ratio);
        rows.push_back(std::move(j));
    }
    return {{"quick", rep.quick}, {"notes", rep.notes}, {"rows", rows}};
}

// Through the library's one atomic writer (texkit/io/io.h AtomicFile).
texkit::Status write_text(const std::string& path, const std::string& text) {
    texkit::AtomicFile file(path);
    {
        std::ofstream f(file.temp_path(), std::ios::binary);
        f << text;
        if (!f) return {texkit::ErrorCode::OutputError, path + ": write failed"};
    }
    return file.commit();
}

int run_stability_cmd(const StabilityArgs& a) {
    const std::string prog = "texbench stability";
    texkit::Executor exec(a.threads);
    if (a.error_model) {
        texkit::ErrorModelOptions mo;
        mo.samples_per_cell = a.model_samples;
        auto t = texkit::measure_error_model(mo, exec);
        if (!t) return texkit_cli::report_error(prog, t.status());
        std::cout << texkit::error_model_cpp(t.value());
        return texkit_cli::kExitOk;
    }
    std::string json_file = a.json_file, md_file = a.markdown_file;
    if (!a.out_dir.empty()) {
        std::error_code ec;
        std::filesystem::create_directories(a.out_dir, ec);
        if (ec)
            return texkit_cli::report_error(
                prog, {texkit::ErrorCode::OutputError,
                       "cannot create " + a.out_dir + ": " + ec.message()});
        if (json_file.empty())
            json_file = (std::filesystem::path(a.out_dir) / "stability.json").string();
        if (md_file.empty())
            md_file = (std::filesystem::path(a.out_dir) / "stability-table.md").string();
    }
    if (json_file.empty() && md_file.empty() && !a.json)
        return texkit_cli::report_error(prog,
                                        {texkit::ErrorCode::InvalidArgument,
                                         "nothing to write: give --out DIR, --json-file "
                                         "FILE, --markdown FILE or --json"});
    // Fail before the sweep, not after it, when an output's folder does not exist.
    for (const std::string& f : {md_file, json_file}) {
        if (f.empty()) continue;
        const std::filesystem::path dir = std::filesystem::path(f).parent_path();
        std::error_code ec;
        if (!dir.empty() && !std::filesystem::is_directory(dir, ec))
            return texkit_cli::report_error(
                prog, {texkit::ErrorCode::OutputError,
                       "cannot write " + f + ": " + dir.string() + " is not a directory"});
    }
    texkit::StabilityOptions so;
    so.quick = a.quick;
    so.tolerance = a.tolerance;
    so.max_aniso = a.max_aniso;
    texkit_cli::ProgressBar bar("stability", !a.quiet && !a.json);
    so.progress = bar.callback();
    auto rep = texkit::run_stability(so, exec);
    bar.finish();
    if (!rep) return texkit_cli::report_error(prog, rep.status());
    std::string cmd = "texbench stability";
    if (a.quick) cmd += " --quick";
    cmd += " --markdown docs/stability-table.md";
    if (!md_file.empty()) {
        texkit::Status st =
            write_text(md_file, texkit::stability_markdown(rep.value(), cmd));
        if (!st) return texkit_cli::report_error(prog, st);
    }
    if (!json_file.empty()) {
        texkit::Status st = write_text(json_file, to_json(rep.value()).dump(1) + "\n");
        if (!st) return texkit_cli::report_error(prog, st);
    }
    if (a.json) {
        nlohmann::json j = to_json(rep.value());
        j["status"] = "ok";
        j["outputs"] = nlohmann::json::array();
        for (const std::string& f : {md_file, json_file})
            if (!f.empty()) j["outputs"].push_back(f);
        std::cout << j.dump(1) << "\n";
    } else if (!a.quiet) {
        size_t broken = 0;
        for (const auto& r : rep->rows) broken += r.breaks.rfind("ok", 0) != 0;
        std::fprintf(stdout, "%zu rows (%zu not ok)%s%s%s%s\n", rep->rows.size(), broken,
                     md_file.empty() ? "" : ", wrote ", md_file.c_str(),
                     json_file.empty() ? "" : ", wrote ", json_file.c_str());
    }
    return texkit_cli::kExitOk;
}

std::function<int()> setup_stability(CLI::App& sub) {
    auto a = std::make_shared<StabilityArgs>();
    sub.add_option("-o,--out", a->out_dir,
                   "Write DIR/stability-table.md and DIR/stability.json");
    sub.add_option("--json-file", a->json_file, "Write the table as JSON to FILE");
    sub.add_option("--markdown", a->markdown_file, "Write the table as Markdown to FILE");
    sub.add_flag("--quick", a->quick,
                 "Test-suite size: 256^2 texture, 600 queries per case, no 4096^2/16384^2 "
                 "cases (~10 s)");
    sub.add_option("--tolerance", a->tolerance, "SampleOptions::tolerance for auto")
        ->check(CLI::Range(0.0, 1e6));
    sub.add_option("--max-aniso", a->max_aniso, "Aniso probe limit / EWA eccentricity")
        ->check(CLI::Range(1.0, 1e6));
    sub.add_flag("--error-model", a->error_model,
                 "Print the measured error tables of auto's model (C++) and exit");
    sub.add_option("--model-samples", a->model_samples,
                   "Footprints per cell for --error-model")
        ->check(CLI::Range(1, 1000000));
    sub.add_flag("-q,--quiet", a->quiet, "No progress bar or summary line");
    texkit_cli::add_json_flag(sub, &a->json);  // the table (or the error) on stdout
    texkit_cli::add_threads_option(sub, &a->threads);
    return [a] { return run_stability_cmd(*a); };
}

const bool registered = texkit_cli::register_subcommand(
    {"stability",
     "Sweep every sampling method into the regimes where methods fail; write the table",
     setup_stability,
     20,
     {"texbench stability --quick -o out/stability",
      "texbench stability --markdown docs/stability-table.md --json-file "
      "out/stability.json",
      "texbench stability --error-model"}});

}  // namespace
