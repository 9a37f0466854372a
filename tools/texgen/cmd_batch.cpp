// texgen batch MANIFEST: runs a manifest's jobs (any texgen subcommand or texconv),
// skipping up-to-date ones, optionally one shard of N (texkit/jobs/batch.h,
// docs/pipeline.md). texgen jobs run in this process unless --isolate
// (batch_runners.h).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "batch_runners.h"
#include "common/cli.h"
#include "subcommand.h"
#include "texkit/io/io.h"
#include "texkit/jobs/batch.h"

namespace {

namespace fs = std::filesystem;

struct BatchArgs {
    std::string manifest;
    int jobs = 1;
    int threads = 0;  // per job; 0: cores / jobs
    std::string shard = "0/1";
    std::string shard_mode = "hash";
    std::string summary;
    std::string texconv;
    bool keep_going = false, force = false, dry_run = false, json = false, quiet = false;
    bool isolate = false;
};

// The tools' documented exit codes pass through; anything else is internal.
int batch_exit_code(int job_exit) {
    switch (job_exit) {
    case 2:
    case 3:
    case 4:
    case 5:
    case 6:
    case 7:
    case 70: return job_exit;
    default: return texkit_cli::kExitInternal;
    }
}

texkit::Status write_summary(const std::string& path, const std::string& text) {
    std::error_code ec;
    const fs::path dir = fs::path(path).parent_path();
    if (!dir.empty() && !fs::is_directory(dir, ec))
        return {texkit::ErrorCode::OutputError, path + ": no such directory"};
    texkit::AtomicFile file(path);
    {
        std::ofstream f(file.temp_path(), std::ios::binary | std::ios::trunc);
        f << text << "\n";
        if (!f.flush()) return {texkit::ErrorCode::OutputError, path + ": cannot write"};
    }
    return file.commit();
}

// The runner config: threads per job (default cores / jobs at once), this texgen and
// the texconv beside it (or --texconv).
texgen::RunnerConfig runner_config(const BatchArgs& a) {
    const int cores = int(std::max(1u, std::thread::hardware_concurrency()));
    texgen::RunnerConfig c;
    c.threads_per_job =
        a.threads > 0 ? a.threads
                      : std::max(1, cores / std::max(1, a.jobs == 0 ? cores : a.jobs));
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    c.texgen_exe = self.string();
    c.texconv_exe =
        !a.texconv.empty() ? a.texconv : (self.parent_path() / "texconv").string();
    return c;
}

void print_report(const texkit::BatchReport& r) {
    for (const auto& j : r.jobs) {
        if (j.status == texkit::JobStatus::Failed)
            std::printf("%-10s %s: %s\n", "failed", j.id.c_str(), j.error.c_str());
        else
            std::printf("%-10s %s (%.2f s)\n",
                        std::string(texkit::to_string(j.status)).c_str(), j.id.c_str(),
                        j.seconds);
    }
    std::printf(
        "%zu ran, %zu up to date, %zu failed, %zu not run; shard %d/%d holds %zu of "
        "%zu jobs (%.2f s)\n",
        r.ran, r.up_to_date, r.failed, r.not_run, r.shard.index, r.shard.count,
        r.jobs.size(), r.manifest_jobs, r.seconds);
}

// 0 when every job succeeded; else one line naming the first failed job, and its
// tool's exit code.
int report_exit_code(const std::string& prog, const texkit::BatchReport& r) {
    if (r.ok()) return texkit_cli::kExitOk;
    for (const auto& j : r.jobs)
        if (j.status == texkit::JobStatus::Failed) {
            std::fprintf(texkit_cli::diag(),
                         "%s: error: %zu of %zu jobs failed; first: %s: %s\n", prog.c_str(),
                         r.failed, r.jobs.size(), j.id.c_str(), j.error.c_str());
            return batch_exit_code(j.exit_code);
        }
    return texkit_cli::kExitInternal;
}

int run_batch_cmd(const BatchArgs& a) {
    const std::string prog = "texgen batch";
    auto fail = [&](const texkit::Status& s) {
        if (a.json) {
            nlohmann::json j = {{"status", "error"},
                                {"code", std::string(texkit::to_string(s.code()))},
                                {"message", s.message()},
                                {"input", a.manifest}};
            std::cout << j.dump(2) << "\n";
        }
        return texkit_cli::report_error(prog, s);
    };
    using texkit::ErrorCode;
    auto shard =
        texkit::resolve_shard(a.shard, [](const char* n) { return std::getenv(n); });
    if (!shard)
        return fail({ErrorCode::InvalidArgument, "--shard: " + shard.error().message});
    auto mode = texkit::parse_shard_mode(a.shard_mode);
    if (!mode)
        return fail({ErrorCode::InvalidArgument,
                     "unknown --shard-mode '" + a.shard_mode + "' (hash|index)"});
    if (a.jobs < 0) return fail({ErrorCode::InvalidArgument, "--jobs must be >= 0"});
    auto manifest = texkit::read_manifest(a.manifest, texgen::manifest_rules());
    if (!manifest) return fail(manifest.status());

    texkit::BatchOptions opt;
    opt.shard = shard.value();
    opt.shard_mode = *mode;
    opt.keep_going = a.keep_going;
    opt.force = a.force;
    opt.dry_run = a.dry_run;
    const texgen::RunnerConfig config = runner_config(a);
    const texkit::JobRunner runner =
        a.isolate ? texgen::isolated_runner(config) : texgen::in_process_runner(config);
    auto report =
        texkit::run_batch(manifest.value(), opt, runner, texkit::Executor(a.jobs));
    if (!report) return fail(report.status());
    const auto& r = report.value();
    const std::string json_text = texkit::batch_report_json(r);
    if (!a.summary.empty())
        if (auto s = write_summary(a.summary, json_text); !s) return fail(s);
    if (a.json)
        std::cout << json_text << "\n";
    else if (!a.quiet)
        print_report(r);
    std::fflush(stdout);
    return report_exit_code(prog, r);
}

std::function<int()> setup_batch(CLI::App& sub) {
    auto a = std::make_shared<BatchArgs>();
    sub.add_option("manifest", a->manifest,
                   "Manifest (.json, or .toml): jobs and shared defaults; relative paths "
                   "are relative to the manifest's folder (docs/pipeline.md)")
        ->required();
    sub.add_option("-j,--jobs", a->jobs,
                   "Jobs run at once (0: one per core; at most one per core)");
    sub.add_option("--threads", a->threads,
                   "Threads per job (default: cores / --jobs, at least 1); outputs are "
                   "identical for any value");
    sub.add_option("--shard", a->shard,
                   "Run only slice I of N (0-based), e.g. --shard $SLURM_ARRAY_TASK_ID/8: "
                   "the N slices are disjoint, stable and together hold every job once. "
                   "auto: I and N of this Slurm array task; auto/N: of a Kubernetes "
                   "Indexed Job (JOB_COMPLETION_INDEX) with N completions");
    sub.add_option("--shard-mode", a->shard_mode,
                   "hash: by XXH3 of the job id (stable when jobs are added; default) or "
                   "index: by position mod N (balanced)");
    sub.add_flag("-k,--keep-going", a->keep_going,
                 "Run the remaining jobs after a failure");
    sub.add_flag("--force", a->force, "Run every job even if it is up to date");
    sub.add_flag("-n,--dry-run", a->dry_run, "Only report what would run");
    sub.add_option("--summary", a->summary, "Also write the JSON summary to this file");
    sub.add_flag("--isolate", a->isolate,
                 "Run every job as a child process (a crash stays in its job) instead of "
                 "in this process; slower by the tools' start-up per job");
    sub.add_option("--texconv", a->texconv,
                   "texconv to run texconv jobs with under --isolate (default: the one "
                   "beside texgen)");
    sub.add_flag("--json", a->json, "Print the JSON summary on stdout");
    sub.add_flag("-q,--quiet", a->quiet, "Print nothing but errors");
    sub.footer(
        "Examples:\n"
        "  texgen batch textures.json --jobs 4 --keep-going\n"
        "  texgen batch textures.json --shard 2/8 --summary summary-2.json\n"
        "  sbatch --array=0-7 --wrap 'texgen batch textures.json "
        "--shard $SLURM_ARRAY_TASK_ID/8'");
    return [a] { return run_batch_cmd(*a); };
}

const bool registered = texgen::register_subcommand(
    {"batch",
     "Run a manifest of texgen/texconv jobs (parallel, cached, shardable)",
     setup_batch,
     90,
     {"texgen batch textures.json --jobs 4",
      "texgen batch textures.toml --shard 1/8 --keep-going --json"}});

}  // namespace
