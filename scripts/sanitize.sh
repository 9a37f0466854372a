#!/usr/bin/env bash
# The hardening run (docs/security.md), what CI runs after scripts/test.sh:
#  1. configures build-asan with clang++ at -O1 -gline-tables-only, AddressSanitizer +
#     UndefinedBehaviorSanitizer on every target (TEXKIT_SANITIZE) and the libFuzzer
#     targets (TEXKIT_FUZZ); benchmarks are not built;
#  2. runs the whole ctest suite under the sanitizers; any report fails the run (UB is
#     fatal, every report is also logged to build-asan/sanitizer-logs/ and a non-empty
#     log directory fails the run even if a test tolerated the exit status);
#  3. runs the fuzz.* ctest tests (fuzz/run_fuzz.sh): every fuzz target on its seed
#     corpus in tests/corpus/NAME/, then FUZZ_SECONDS of mutation (default 60, the
#     documented full run), and prints executions per target. New crash inputs are
#     left in build-asan/fuzz/artifacts/.
# Environment: BUILD_DIR (default build-asan), FUZZ_SECONDS, JOBS (default nproc),
# SKIP_TESTS=1 / SKIP_FUZZ=1 to run one half.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
BUILD=${BUILD_DIR:-build-asan}
FUZZ_SECONDS=${FUZZ_SECONDS:-60}
JOBS=${JOBS:-$(nproc)}
start=$(date +%s)

# Can this machine run sanitized programs at all? A 5-line program that leaks once,
# built the same way, run 8 times (each under a timeout):
# - ASan must start. clang 14's ASan crashes at random, or loops printing DEADLYSIGNAL,
#   when the kernel randomises more than 28 bits of the address space
#   (vm.mmap_rnd_bits = 32 on recent distributions; llvm-project#57653,
#   google/sanitizers#1614). Then everything sanitized runs with ASLR off for the
#   process tree (setarch -R), and if even that fails, exit 77 so that
#   scripts/test.sh falls back to the Release suite.
# - LeakSanitizer must report the leak (it cannot where ptrace is forbidden, e.g. some
#   containers); if it cannot, the run carries on without leak checks and says so.
probe_dir=$(mktemp -d)
trap 'rm -rf "$probe_dir"' EXIT
printf '#include <cstdlib>\nint* p;\nint main() { p = new int[4]; p = nullptr; return 0; }\n' \
  >"$probe_dir/p.cpp"
if ! clang++ -fsanitize=address,undefined -O1 "$probe_dir/p.cpp" -o "$probe_dir/p" \
  2>"$probe_dir/cc.log"; then
  echo "sanitize.sh: clang++ cannot build a sanitized program: $(head -1 "$probe_dir/cc.log")" >&2
  exit 77
fi
asan_runs() {  # asan_runs PREFIX...: 8 clean runs without leak checking
  for _ in 1 2 3 4 5 6 7 8; do
    ASAN_OPTIONS=detect_leaks=0 timeout 20 "$@" "$probe_dir/p" >/dev/null 2>"$probe_dir/run0.log" ||
      return 1
  done
}
NORAND=()
if ! asan_runs; then
  NORAND=(setarch "$(uname -m)" -R)
  if asan_runs "${NORAND[@]}"; then
    echo "sanitize.sh: ASan fails with this kernel's address-space randomisation (vm.mmap_rnd_bits = $(cat /proc/sys/vm/mmap_rnd_bits 2>/dev/null || echo ?)); running sanitized programs with ASLR off (setarch -R)" >&2
  else
    echo "sanitize.sh: AddressSanitizer cannot run on this machine: $(head -1 "$probe_dir/run0.log")" >&2
    exit 77
  fi
fi
LEAKS=1
ASAN_OPTIONS=detect_leaks=1 timeout 20 "${NORAND[@]}" "$probe_dir/p" >/dev/null \
  2>"$probe_dir/run1.log" || true
if ! grep -q "detected memory leaks" "$probe_dir/run1.log"; then
  LEAKS=0
  echo "sanitize.sh: warning: LeakSanitizer does not work here ($(head -1 "$probe_dir/run1.log")); running without leak checks" >&2
fi

cmake -S . -B "$BUILD" -G Ninja \
  -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_FLAGS_RELEASE="-O1 -gline-tables-only" \
  -DTEXKIT_SANITIZE=ON -DTEXKIT_FUZZ=ON -DTEXKIT_FUZZ_SECONDS="$FUZZ_SECONDS" \
  -DTEXKIT_BUILD_BENCH=OFF >/dev/null
nice ninja -C "$BUILD" -j"$JOBS"
built=$(date +%s)
echo "sanitize.sh: build took $((built - start)) s"

LOGS=$ROOT/$BUILD/sanitizer-logs
rm -rf "$LOGS" "$LOGS.tracer"
mkdir -p "$LOGS"
SUPP=$ROOT/fuzz/lsan.supp
# new_delete_type_mismatch=0: OIIO 2.4's own TextureSystem::destroy deletes through the
# base type (seen in cli.TexgenMipmap.SampleBecomesATiledMipmappedTextureOiioReads); it
# is inside Debian's library, not texkit.
export ASAN_OPTIONS="new_delete_type_mismatch=0:intercept_tls_get_addr=0:detect_leaks=$LEAKS:halt_on_error=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=0:check_initialization_order=1:log_path=$LOGS/asan:log_exe_name=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:log_path=$LOGS/ubsan:log_exe_name=1"
export LSAN_OPTIONS="suppressions=$SUPP:print_suppressions=0"

# True when every log in $1 is a LeakSanitizer tracer crash and nothing else.
lsan_tracer_crashes_only() {
  local f
  for f in "$1"/*; do
    grep -q "LeakSanitizer has encountered a fatal error" "$f" || return 1
    if grep -qE "ERROR: AddressSanitizer|runtime error|detected memory leaks" "$f"; then
      return 1
    fi
  done
  return 0
}

status=0
if [ "${SKIP_TESTS:-0}" != 1 ]; then
  "${NORAND[@]}" ctest --test-dir "$BUILD" --output-on-failure -j"$JOBS" --timeout 900 \
    -LE fuzz || status=1
  tested=$(date +%s)
  echo "sanitize.sh: ctest under ASan+UBSan took $((tested - built)) s"
  # LeakSanitizer's own tracer could die (SIGSEGV inside StopTheWorld) at the exit of a
  # process with no finding. The cause (found by Mudlet, github.com/Mudlet/Mudlet #9809,
  # #9930): up to LLVM 16 the __tls_get_addr interceptor takes a dynamic TLS block (our
  # dlopen()ed modules, TBB) whose address % 4096 happens to equal the size of glibc
  # 2.19's TLS header for such a header, and hands the tracer a garbage range; malloc
  # placement (the environment's size) decides. intercept_tls_get_addr=0 above removes
  # it: the three tests that crashed every time pass with it. Kept as a fallback: when
  # every log is only such a crash, the failed tests run once more with leak checks off
  # (ASan and UBSan stay on) and must pass; any other report fails the run as before.
  if [ $status = 1 ] && [ -n "$(ls -A "$LOGS")" ] && lsan_tracer_crashes_only "$LOGS"; then
    echo "sanitize.sh: LeakSanitizer's tracer crashed in: $(ls "$LOGS" | tr '\n' ' ')" >&2
    echo "sanitize.sh: rerunning the failed tests once with detect_leaks=0" >&2
    mkdir -p "$LOGS.tracer"
    mv "$LOGS"/* "$LOGS.tracer"/
    status=0
    ASAN_OPTIONS=${ASAN_OPTIONS/detect_leaks=$LEAKS/detect_leaks=0} "${NORAND[@]}" \
      ctest --test-dir "$BUILD" --output-on-failure -j"$JOBS" --timeout 900 \
      --rerun-failed || status=1
  fi
  if [ -n "$(ls -A "$LOGS")" ]; then
    echo "sanitize.sh: sanitizer reports during the test suite:" >&2
    for f in "$LOGS"/*; do echo "== $f" >&2; head -40 "$f" >&2; done
    status=1
  fi
fi

if [ "${SKIP_FUZZ:-0}" != 1 ]; then
  # The fuzz.* ctest tests (fuzz/run_fuzz.sh): each target's seed corpus, then
  # FUZZ_SECONDS of mutation. libFuzzer prints its own reports; keep them in its log.
  export ASAN_OPTIONS="intercept_tls_get_addr=0:detect_leaks=$LEAKS:halt_on_error=1:abort_on_error=0"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  "${NORAND[@]}" ctest --test-dir "$BUILD" -L fuzz -j"$JOBS" -V >"$BUILD/fuzz-ctest.log" 2>&1 ||
    status=1
  grep -E '^[0-9]+: fuzz_|^[0-9]+: +[A-Z]|tests passed|tests failed' "$BUILD/fuzz-ctest.log" || true
fi

echo "sanitize.sh: total $(( $(date +%s) - start )) s, status $status"
exit $status
