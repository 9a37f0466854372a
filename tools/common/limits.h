// --max-pixels / --max-memory for every texkit tool (docs/security.md).
//
// Both bound what one run may allocate, checked from the file header before any pixel
// memory is allocated, so a tiny file that declares a 10^6 x 10^6 image (a
// "decompression bomb") is refused with exit 6 at once:
//   --max-pixels N     refuse images with more than N pixels (default 2^32 = 65536^2)
//   --max-memory SIZE  the memory budget of the run, with a unit ("8GiB", "512MB",
//                      "4g"; k/m/g are powers of 1024), 0 = unlimited. Default: 3/4
//                      of the physical memory. An input whose decoded float image
//                      (W*H*C*4 bytes) is over half the budget is refused (every job
//                      holds at least an input and an output of that size), and the
//                      process's data segment is capped at the budget (RLIMIT_DATA), so
//                      any larger allocation fails as "out of memory" (exit 6) instead
//                      of waking the OOM killer. The cap is not set in sanitizer builds
//                      (their shadow memory counts against it).
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>

#include "texkit/io/io.h"

namespace texkit_cli {

// The defaults above, for this machine.
uint64_t default_max_memory();
texkit::ReadLimits default_read_limits();

// Adds --max-pixels and --max-memory to `app`, parsed into *limits (which must outlive
// parsing and the run; it is first set to default_read_limits()).
void add_limit_options(CLI::App& app, texkit::ReadLimits* limits);

// Caps the data segment at the --max-memory given on the command line (the default
// when none was). Called by run_guarded before the job.
void apply_memory_cap();

}  // namespace texkit_cli
