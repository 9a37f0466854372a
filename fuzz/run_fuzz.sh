#!/usr/bin/env bash
# One short libFuzzer run, as a ctest test (fuzz/CMakeLists.txt registers fuzz.NAME for
# every target): run_fuzz.sh EXE SECONDS SEED_DIR WORK_DIR ARTIFACT_DIR.
# libFuzzer first runs every file of the seed corpus (tests/corpus/NAME/, which keeps
# the inputs of past crashes as regressions), then mutates for SECONDS; new coverage
# goes to WORK_DIR (the seed directory is never written), a crashing input to
# ARTIFACT_DIR. Prints one summary line, "fuzz_NAME: N executions (R/s) in S s, ok", and
# fails on any crash, leak, timeout (10 s per input) or out-of-memory (2 GiB, 4 GiB for
# the image targets).
set -uo pipefail
exe=$1 seconds=$2 seed=$3 work=$4 art=$5
name=$(basename "$exe")
mkdir -p "$work" "$art"
log=$art/$name.log
# The image targets run OIIO and the codecs:
# - their leaks are suppressed by library name (fuzz/lsan.supp), and ASan's fast
#   unwinder stops at the first frame without a frame pointer (libstdc++), which would
#   hide those names: use the full unwinder;
# - OIIO keeps every distinct metadata name it has seen (ustring table, never freed)
#   and ASan keeps freed blocks in quarantine, so the process grows over thousands of
#   fuzzed files while each one needs about 220 MB: a smaller quarantine and a 4 GiB
#   RSS limit (each input's own allocations stay bounded by the target's limits).
rss=2048
case $name in
  fuzz_image_read | fuzz_texture_files)
    export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}fast_unwind_on_malloc=0:quarantine_size_mb=64"
    rss=4096 ;;
esac
start=$(date +%s)
"$exe" -max_total_time="$seconds" -timeout=10 -rss_limit_mb="$rss" -max_len=65536 \
  -print_final_stats=1 -artifact_prefix="$art/$name-" "$work" "$seed" >"$log" 2>&1
rc=$?
execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
eps=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
if [ "$rc" -eq 0 ]; then
  echo "$name: ${execs:-?} executions (${eps:-?}/s) in $(( $(date +%s) - start )) s, ok"
else
  echo "$name: FAILED, exit $rc after ${execs:-?} executions; crash input in $art/, log $log"
  grep -m8 -E "ERROR|SUMMARY|runtime error|Test unit written" "$log"
fi
exit "$rc"
