// texkit/jobs/batch.h: batch manifests, job planning, content-hash up-to-date checks and
// sharding, the engine behind `texgen batch` (docs/pipeline.md).
//
// A manifest (JSON, or TOML when texkit was built with toml++) lists independent jobs,
// each one run of a texkit tool: a texgen subcommand (mipmap, normal, ao, ripmap, sat,
// noise, ...) or texconv, with its inputs, its output and its options, plus defaults
// shared by all jobs. Relative paths are relative to the manifest's folder, so the same
// manifest gives the same jobs from any working directory or machine.
//
// A job is a pure step: its output depends only on the bytes of its inputs, its options
// and the texkit version. job_hash() is the XXH3-64 of exactly these (paths as written
// in the manifest, not absolute paths, so the hash is the same on every machine). After
// a job succeeds a stamp file beside its output records that hash and the hash of every
// output file; the job is up to date while the stamp's job hash matches and every output
// still has the recorded content (docs/pipeline.md, "Up-to-date checks").
//
// Sharding: shard I of N (0 <= I < N) holds the jobs with shard_of(job) == I. By
// default shard_of is XXH3-64(job id) mod N: stable when jobs are added, removed or
// reordered (a job never moves between shards while N is unchanged). ShardMode::Index
// uses the job's position in the manifest mod N instead: balanced to within one job,
// but it reshuffles on edits. Either way the N shards are disjoint and together hold
// every job exactly once.
//
// Running: the caller says how a job runs (a JobRunner: in the calling process, or as a
// child process: texgen batch does both); run_batch runs
// up to Executor::threads() jobs at once on the Executor. Parsing, planning and hashing
// are pure functions, safe to call from any thread.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "texkit/core/exec.h"
#include "texkit/core/export.h"
#include "texkit/core/result.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

enum class BatchTool { Texgen, Texconv };
std::string_view to_string(BatchTool tool);  // "texgen", "texconv"
std::optional<BatchTool> parse_batch_tool(std::string_view name);

// One manifest option after merging defaults: its key as the manifest writes it (with
// or without leading dashes) and its values as text (numbers in shortest round-trip
// form). A key with no values is a switch that is on (`true`, or an empty list);
// `false` and `null` options are dropped while merging. What a key means, and how it
// becomes a tool's arguments, is the caller's (texgen batch: tools/texgen/batch_runners.h).
struct JobOption {
    std::string key;
    std::vector<std::string> values;
    // The key without its leading dashes ("--key" -> "key"), the form ManifestRules
    // compare.
    std::string bare_key() const;
    bool operator==(const JobOption&) const = default;
};

struct BatchJob {
    std::string id;  // unique in the manifest; default: the output as written
    BatchTool tool = BatchTool::Texgen;
    std::string command;               // texgen subcommand ("mipmap"); empty for texconv
    std::vector<std::string> inputs;   // the job's inputs, in order; hashed
    std::vector<std::string> depends;  // hashed but not inputs (LUTs, OCIO configs, ...)
    std::string output;                // the job's (first) output
    std::vector<std::string> outputs;  // every file the job writes (default: {output})
    std::vector<JobOption> options;    // merged options, keys in sorted order
    std::vector<std::string> args;  // the manifest's raw "args" (defaults', then the job's)
    // Canonical text of tool, command, paths as written and output-changing options:
    // the part of job_hash() that is not file content.
    std::string key;
};

// What the manifest's tools make of option keys, given by the caller (the library knows
// no tool's flags). Keys are compared without their leading dashes.
struct ManifestRules {
    // Keys refused as options, e.g. the tools' own output flag (the output is the job's
    // "output"): a manifest error naming the key.
    std::vector<std::string> reserved_options;
    // Keys that never change a tool's output bytes (thread count, verbosity): left out of
    // the job key, so changing them keeps the jobs up to date.
    std::vector<std::string> output_neutral_options;
};

struct BatchManifest {
    std::string path;      // the manifest file ("" when parsed from text)
    std::string base_dir;  // relative paths in the manifest are resolved against it
    std::vector<BatchJob> jobs;
};

enum class ManifestFormat { Json, Toml };

// Whether this build of texkit reads TOML manifests (built with toml++).
bool toml_manifests_supported();

// Reads a manifest; the format follows the extension (.toml is TOML, anything else
// JSON). Errors: InputNotFound, InputUnreadable (syntax error: the message has the line),
// InvalidArgument (unknown keys or tools, missing output, duplicate ids or outputs, a
// reserved option key, a job whose input is another job's output: jobs must be
// independent to be sharded), UnsupportedInput (TOML without toml++).
Result<BatchManifest> read_manifest(const std::string& path,
                                    const ManifestRules& rules = {});
// The same from text; `name` is used in error messages, relative paths resolve against
// base_dir ("" = the current directory).
Result<BatchManifest> parse_manifest(std::string_view text, ManifestFormat format,
                                     const std::string& base_dir,
                                     const std::string& name = "manifest",
                                     const ManifestRules& rules = {});

struct Shard {
    int index = 0;
    int count = 1;
};
enum class ShardMode { Hash, Index };
std::string_view to_string(ShardMode mode);  // "hash", "index"
std::optional<ShardMode> parse_shard_mode(std::string_view name);

// Parses "I/N" with 0 <= I < N (0-based like Slurm array and Kubernetes completion
// indices). InvalidArgument otherwise.
Result<Shard> parse_shard(std::string_view text);
// Looks up an environment variable: its value, or nullptr when unset (std::getenv).
using EnvLookup = std::function<const char*(const char*)>;
// This task's shard of a cluster job array. `text` is "I/N" (parse_shard), "auto", or
// "auto/N". auto reads, in this order:
// - Slurm: index (SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN) / SLURM_ARRAY_TASK_STEP
//   (MIN defaults to 0, STEP to 1), so --array=0-7, 1-8 and 0-14:2 all give 0..7; count
//   SLURM_ARRAY_TASK_COUNT, or N when given (they must then agree);
// - Kubernetes Indexed Jobs: index JOB_COMPLETION_INDEX; count N, which is required
//   (Kubernetes does not export the completion count: give auto/$COMPLETIONS).
// InvalidArgument when neither is set, a value is not an integer, or the index is not
// in 0..count-1 (e.g. a Slurm array with gaps, --array=1,5,9). Pure: reads only `env`.
Result<Shard> resolve_shard(std::string_view text, const EnvLookup& env);
// The shard (0..count-1) of the job at `position` in the manifest.
int shard_of(const BatchJob& job, size_t position, int count, ShardMode mode);
// Indices of the manifest's jobs in `shard`, in manifest order.
std::vector<size_t> jobs_in_shard(const BatchManifest& manifest, Shard shard,
                                  ShardMode mode = ShardMode::Hash);

// Hex XXH3-64 of the texkit version, job.key and the bytes of every input and depends
// file. Errors: InputNotFound / InputUnreadable naming the file. Cost: reads the inputs.
Result<std::string> job_hash(const BatchJob& job);
// The stamp file of a job: DIR/.NAME.texkit-batch beside its output DIR/NAME.
std::string stamp_path(const BatchJob& job);
// True when the stamp records `hash` and every output exists with the recorded content.
bool job_up_to_date(const BatchJob& job, const std::string& hash);
// Records `hash` and the content hash of every output (atomically). OutputError if an
// output is missing (the tool did not write what the job says it writes).
Status write_stamp(const BatchJob& job, const std::string& hash);

// What running one job produced. exit_code is the tool's exit status (0 = success; for
// a child process 128 + signal when killed, -1 when it could not be started).
struct JobOutcome {
    int exit_code = -1;
    std::string error;  // the tool's last error line, or why it could not start
};
// Runs one job to completion and returns how it went. run_batch calls it from up to
// Executor::threads() threads at once, each call with a different job, so it must be
// safe to call concurrently. It must write job.outputs (run_batch has created their
// folders) and should write them atomically. The library holds no runner of its own:
// what a job's command and arguments mean is the caller's (texgen batch maps them onto
// its subcommands in-process, or runs them as child processes with --isolate).
using JobRunner = std::function<JobOutcome(const BatchJob& job)>;

enum class JobStatus {
    Ok,        // ran and succeeded, stamp written
    UpToDate,  // stamp matched: not run
    Failed,    // the tool failed, or its inputs could not be hashed
    NotRun,    // not started because an earlier job failed (no keep_going)
    Planned,   // dry run: would run
};
std::string_view to_string(JobStatus status);  // "ok", "up-to-date", "failed", ...

struct BatchOptions {
    Shard shard;
    ShardMode shard_mode = ShardMode::Hash;
    bool keep_going = false;  // run the remaining jobs after a failure
    bool force = false;       // ignore stamps, run every job of the shard
    bool dry_run = false;     // hash and check only; report Planned / UpToDate
};

struct JobResult {
    std::string id;
    JobStatus status = JobStatus::NotRun;
    std::vector<std::string> outputs;
    std::string hash;
    int exit_code = 0;
    std::string error;
    double seconds = 0;
};

struct BatchReport {
    Shard shard;
    ShardMode shard_mode = ShardMode::Hash;
    size_t manifest_jobs = 0;     // jobs in the whole manifest
    std::vector<JobResult> jobs;  // the shard's jobs, in manifest order
    size_t ran = 0, up_to_date = 0, failed = 0, not_run = 0;
    double seconds = 0;
    bool ok() const { return failed == 0; }
};

// Runs one job: hashes it (job_hash), reports UpToDate if its stamp matches (unless
// force), Planned under dry_run, otherwise creates its outputs' folders, calls `runner`
// and writes the stamp when it succeeds. Failures (inputs that cannot be hashed: exit
// code 3; the runner's failure; a declared output not written: exit code 5) are in the
// result, status Failed. Never NotRun. Thread-safe for distinct jobs.
JobResult run_job(const BatchJob& job, const BatchOptions& options,
                  const JobRunner& runner);

// Runs the shard's jobs with run_job, exec.threads() at a time, started in manifest
// order (Executor(1) runs them one after the other on the calling thread). A job's
// failure is recorded in its JobResult, never returned as an error; without keep_going
// the jobs not yet started when a job fails are NotRun (with one job at a time: exactly
// those after it). Which jobs run, and so the outputs, do not depend on the thread
// count; only which are NotRun after a failure does. Errors: InvalidArgument (bad
// shard).
Result<BatchReport> run_batch(const BatchManifest& manifest, const BatchOptions& options,
                              const JobRunner& runner, const Executor& exec);

// The report as a JSON object (docs/pipeline.md, "Summary").
std::string batch_report_json(const BatchReport& report, int indent = 2);

}  // namespace texkit
TEXKIT_PUBLIC_END
