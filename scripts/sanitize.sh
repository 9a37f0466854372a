#!/usr/bin/env bash
# The hardening run (docs/security.md), what CI runs after scripts/test.sh:
#  1. configures build-asan with clang++ at -O1 -gline-tables-only, AddressSanitizer +
#     UndefinedBehaviorSanitizer on every target (TEXKIT_SANITIZE) and the libFuzzer
#     targets (TEXKIT_FUZZ); benchmarks are not built;
#  2. runs the whole ctest suite under the sanitizers; any report fails the run (UB is
#     fatal, every report is also logged to build-asan/sanitizer-logs/ and a non-empty
#     log directory fails the run even if a test tolerated the exit status);
#  3. runs every fuzz target for FUZZ_SECONDS (default 15; 60 is the documented full
#     run) from its seed corpus in tests/corpus/NAME/ and prints executions per target.
#     New crash inputs are left in build-asan/fuzz-artifacts/.
# Environment: BUILD_DIR (default build-asan), FUZZ_SECONDS, JOBS (default nproc),
# SKIP_TESTS=1 / SKIP_FUZZ=1 to run one half.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
BUILD=${BUILD_DIR:-build-asan}
FUZZ_SECONDS=${FUZZ_SECONDS:-15}
JOBS=${JOBS:-$(nproc)}
start=$(date +%s)

cmake -S . -B "$BUILD" -G Ninja \
  -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_FLAGS_RELEASE="-O1 -gline-tables-only" \
  -DTEXKIT_SANITIZE=ON -DTEXKIT_FUZZ=ON -DTEXKIT_BUILD_BENCH=OFF >/dev/null
nice ninja -C "$BUILD" -j"$JOBS"
built=$(date +%s)
echo "sanitize.sh: build took $((built - start)) s"

LOGS=$ROOT/$BUILD/sanitizer-logs
rm -rf "$LOGS"
mkdir -p "$LOGS"
SUPP=$ROOT/fuzz/lsan.supp
# new_delete_type_mismatch=0: OIIO 2.4's own TextureSystem::destroy deletes through the
# base type (seen in cli.TexgenMipmap.SampleBecomesATiledMipmappedTextureOiioReads); it
# is inside Debian's library, not texkit.
export ASAN_OPTIONS="new_delete_type_mismatch=0:detect_leaks=1:halt_on_error=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=0:check_initialization_order=1:log_path=$LOGS/asan:log_exe_name=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:log_path=$LOGS/ubsan:log_exe_name=1"
export LSAN_OPTIONS="suppressions=$SUPP:print_suppressions=0"

status=0
if [ "${SKIP_TESTS:-0}" != 1 ]; then
  # Excluded: the CMake consumer test links a plain (uninstrumented) executable against
  # the installed, instrumented libtexkit, which cannot link without -fsanitize.
  ctest --test-dir "$BUILD" --output-on-failure -j"$JOBS" --timeout 900 \
    -E 'CmakeAssetStep' || status=1
  tested=$(date +%s)
  echo "sanitize.sh: ctest under ASan+UBSan took $((tested - built)) s"
  if [ -n "$(ls -A "$LOGS")" ]; then
    echo "sanitize.sh: sanitizer reports during the test suite:" >&2
    for f in "$LOGS"/*; do echo "== $f" >&2; head -40 "$f" >&2; done
    status=1
  fi
fi

if [ "${SKIP_FUZZ:-0}" != 1 ]; then
  ART=$ROOT/$BUILD/fuzz-artifacts
  mkdir -p "$ART"
  # libFuzzer prints its own reports on stderr; keep them there, not in the log dir.
  export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:abort_on_error=0"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  printf '%-22s %10s %8s %s\n' target executions exec/s result
  for exe in "$BUILD"/fuzz/fuzz_*; do
    [ -x "$exe" ] || continue
    name=$(basename "$exe")
    corpus_seed=$ROOT/tests/corpus/${name#fuzz_}
    work=$ROOT/$BUILD/fuzz-corpus/${name#fuzz_}
    mkdir -p "$work"
    log=$ROOT/$BUILD/fuzz-$name.log
    rc=0
    "$exe" -max_total_time="$FUZZ_SECONDS" -timeout=10 -rss_limit_mb=2048 \
      -max_len=65536 -print_final_stats=1 -artifact_prefix="$ART/$name-" \
      "$work" "$corpus_seed" >"$log" 2>&1 || rc=$?
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
    eps=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
    if [ "$rc" -eq 0 ]; then res=ok; else res="FAILED (exit $rc, see $log)"; status=1; fi
    printf '%-22s %10s %8s %s\n' "$name" "${execs:-?}" "${eps:-?}" "$res"
    [ "$rc" -eq 0 ] || grep -m5 -E "ERROR|SUMMARY|runtime error" "$log" >&2 || true
  done
fi

echo "sanitize.sh: total $(( $(date +%s) - start )) s, status $status"
exit $status
