#!/usr/bin/env bash
# Quick start, step 2, and what CI runs (.ci/run): install the dependencies, then run the
# whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer and a short fuzz
# run of every fuzz target (scripts/sanitize.sh: clang, build-asan/, about 20 minutes
# on 2 cores from a clean tree, docs/security.md).
#
#   bash scripts/test.sh            # the hardened run above (FUZZ_SECONDS, default 20)
#   bash scripts/test.sh --release  # the same suite on the Release build in ./build
#                                   # (gcc, what quickstart.sh builds; about 8 minutes)
#
# If this machine cannot run sanitized programs at all (sanitize.sh exits 77: ASan
# cannot start), the Release suite runs instead and a warning says so.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh

release_suite() {
  bash scripts/build.sh
  ctest --test-dir build --output-on-failure -j"$(nproc)" --timeout 600
}

if [ "${1:-}" = "--release" ]; then
  release_suite
  exit
fi
rc=0
FUZZ_SECONDS=${FUZZ_SECONDS:-20} bash scripts/sanitize.sh || rc=$?
if [ "$rc" -eq 77 ]; then
  echo "test.sh: WARNING: sanitizers cannot run on this machine; running the Release suite instead" >&2
  release_suite
  exit
fi
exit "$rc"
