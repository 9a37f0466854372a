// How texgen batch runs one manifest job (texkit::JobRunner, texkit/jobs/batch.h).
//
// Both runners give a job the arguments a shell user would type: [command] inputs... -o
// output, each option as its flag ("filter" -> --filter, a one-letter key -> -k) then
// its values, the manifest's raw "args", then "-q" and, unless the job sets --threads
// itself, "--threads threads_per_job" (0 leaves the tool's default). The manifest's
// options are texgen's own flags, so each subcommand's flag -> options mapping is the one
// that runs (docs/pipeline.md, "How a job runs"), and a job's output bytes are the same
// either way.
#pragma once

#include <string>

#include "texkit/jobs/batch.h"

namespace texgen {

struct RunnerConfig {
    std::string texgen_exe;   // this texgen (for --isolate)
    std::string texconv_exe;  // the texconv that texconv jobs run
    int threads_per_job = 0;
};

// Every job runs in this process, parsed and run on the calling thread: texgen jobs
// through the registered subcommand (common/subcommand.h, run_subcommand_in_process),
// texconv jobs through texconv's own command line (tools/texconv/texconv_app.h); the
// last diagnostic line is the outcome's error. --json and -v/--verbose are dropped
// from the job's arguments (they only change what a tool prints, and batch prints its
// own summary). Requires silence_library_stderr() to have run (libraries' stderr
// chatter is dropped).
texkit::JobRunner in_process_runner(RunnerConfig config);

// texgen's and texconv's reading of manifest option keys: -o/--output is refused (the
// output is the job's "output"), and --threads, -q/--quiet, --json, --verbose and
// --update are output-neutral (left out of the job key).
texkit::ManifestRules manifest_rules();

// Every job is a child process (posix_spawn) of texgen_exe or texconv_exe: a crash or
// a leak stays in the job, at the cost of the tool's start-up per job. stdin and stdout
// are /dev/null; stderr is read, and its last line is the outcome's error. Exit code
// 128 + signal when the child was killed, -1 when it could not be started.
texkit::JobRunner isolated_runner(RunnerConfig config);

}  // namespace texgen
