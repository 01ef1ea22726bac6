#!/usr/bin/env bash
# Runs every libFuzzer target of a fuzz build for SECONDS each (make fuzz).
#   [FUZZ_SEED=N] tests/fuzz/run.sh BUILD_DIR SECONDS TARGET...
# Each target starts from its seed corpus (tests/fuzz/corpus/NAME, read only) and the
# corpus it grew in earlier runs (BUILD_DIR/fuzz-corpus/NAME). A crash, a sanitizer report,
# a leak, an input slower than 10 s or over the memory limit fails the run; the input is
# kept in BUILD_DIR/fuzz-artifacts/NAME/ (minimise it with the target's -minimize_crash=1
# and add it to tests/fuzz/regressions/NAME/, which ctest replays). A table of executions
# per target goes to BUILD_DIR/fuzz-summary.md. FUZZ_JOBS targets (default: the number of
# cores) run at a time, each on one core, so a target gets its SECONDS in any case.
set -uo pipefail
build=$1 seconds=$2
shift 2
root=$(cd "$(dirname "$0")/../.." && pwd)
export ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1
export LSAN_OPTIONS=suppressions=$root/.ci/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export TMPDIR=$build/fuzz-tmp
mkdir -p "$TMPDIR"
summary=$build/fuzz-summary.md
{
  echo "| target | seconds | executions | exec/s | corpus | result |"
  echo "|---|---:|---:|---:|---:|---|"
} > "$summary"
jobs=${FUZZ_JOBS:-$(nproc)}
# One target: its log in BUILD_DIR/fuzz-NAME.log, its summary row in BUILD_DIR/fuzz-NAME.row.
fuzz_one() {
  local name=$1
  local bin=$build/tests/fuzz/fuzz_$name
  local corpus=$build/fuzz-corpus/$name artifacts=$build/fuzz-artifacts/$name
  mkdir -p "$corpus" "$artifacts"
  local log=$build/fuzz-$name.log
  echo "fuzz: $name for ${seconds}s"
  local seed=()
  [ -n "${FUZZ_SEED:-}" ] && seed=(-seed="$FUZZ_SEED")
  local dict=()
  [ -f "$root/tests/fuzz/dict/$name.dict" ] && dict=(-dict="$root/tests/fuzz/dict/$name.dict")
  "$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=3072 -malloc_limit_mb=3072 -max_len=65536 \
    -print_final_stats=1 -artifact_prefix="$artifacts/" "${seed[@]}" "${dict[@]}" "$corpus" "$root/tests/fuzz/corpus/$name" \
    > "$log" 2>&1
  local rc=$?
  local execs rate size result
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  size=$(ls "$corpus" | wc -l)
  if [ $rc -eq 0 ]; then
    result="no crash"
  else
    result="FAILED (exit $rc): $(grep -m1 -E 'ERROR: |SUMMARY: |==[0-9]+== *ERROR|deadly signal|timeout|out-of-memory|uncaught' "$log" | cut -c1-120)"
    echo "fuzz: $name FAILED; log $log, input(s) in $artifacts/"
    grep -E 'ERROR|SUMMARY|#[0-9]+ 0x' "$log" | head -25
  fi
  echo "| $name | $seconds | ${execs:-?} | ${rate:-?} | $size | $result |" > "$build/fuzz-$name.row"
  return $rc
}
running=0
for name in "$@"; do
  rm -f "$build/fuzz-$name.row"
  if [ "$running" -ge "$jobs" ]; then
    wait -n
    running=$((running - 1))
  fi
  fuzz_one "$name" &
  running=$((running + 1))
done
wait
failed=()
for name in "$@"; do
  row=$(cat "$build/fuzz-$name.row" 2>/dev/null) || row="| $name | $seconds | ? | ? | ? | FAILED (no result) |"
  echo "$row" >> "$summary"
  case $row in *"| no crash |") ;; *) failed+=("$name") ;; esac
  rm -f "$build/fuzz-$name.row"
done
cat "$summary"
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: failed: ${failed[*]}"
  exit 1
fi
echo "fuzz: all targets ran ${seconds}s without a crash, hang or leak"
