#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/) and runs each for SECONDS (default 600), two at a time,
# then prints per fuzzer: runs (libFuzzer's final "Done N runs"), execs/s and new findings.
#
#   scripts/run-fuzzers.sh [SECONDS] [FUZZER...]     e.g. scripts/run-fuzzers.sh 60 nvm bundler
#
# Environment: BUILD_DIR (default build-fuzz), LOG_DIR (default /tmp/fuzz-logs), PARALLEL
# (default 2), CC/CXX (default clang-14/clang++-14), EXTRA_FLAGS (more libFuzzer flags).
# Per fuzzer NAME: LOG_DIR/NAME/fuzz-0.log (libFuzzer's output), LOG_DIR/NAME/corpus (the
# inputs it found; fuzz/corpus/NAME is only read), LOG_DIR/NAME/artifacts (crash-*, leak-*,
# timeout-*, oom-*, slow-unit-*). Exit status 1 when any fuzzer found something.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
SECONDS_EACH="${1:-600}"
shift || true
BUILD_DIR="${BUILD_DIR:-$ROOT/build-fuzz}"
LOG_DIR="${LOG_DIR:-/tmp/fuzz-logs}"
PARALLEL="${PARALLEL:-2}"
ALL_FUZZERS=(colmap_text colmap_binary nvm bundler lowe_keys cambridge_labels seven_scenes dataset_metadata kapture)
if [ "$#" -gt 0 ]; then FUZZERS=("$@"); else FUZZERS=("${ALL_FUZZERS[@]}"); fi

if [ ! -f "$BUILD_DIR/build.ninja" ]; then
  CC="${CC:-clang-14}" CXX="${CXX:-clang++-14}" cmake -S "$ROOT" -B "$BUILD_DIR" -G Ninja \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGEOMLOSS_BUILD_FUZZERS=ON -DGEOMLOSS_WITH_TORCH=OFF \
    -DGEOMLOSS_BUILD_TESTS=OFF -DGEOMLOSS_BUILD_BENCH=OFF
fi
targets=()
for f in "${FUZZERS[@]}"; do targets+=("${f}_fuzzer"); done
cmake --build "$BUILD_DIR" -j 2 --target "${targets[@]}"

export ASAN_OPTIONS="${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:allocator_may_return_null=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

run_one() {
  local name="$1" dir="$LOG_DIR/$1"
  mkdir -p "$dir/corpus" "$dir/artifacts"
  rm -f "$dir/fuzz-0.log" "$dir/seconds"
  local start=$SECONDS
  # -jobs=1 -workers=1: one fuzzing process, its output in ./fuzz-0.log (hence the cd).
  ( cd "$dir" && "$BUILD_DIR/fuzz/${name}_fuzzer" -jobs=1 -workers=1 \
      -max_total_time="$SECONDS_EACH" -rss_limit_mb=2048 -malloc_limit_mb=512 -timeout=10 \
      -print_final_stats=1 -artifact_prefix="$dir/artifacts/" ${EXTRA_FLAGS:-} \
      "$dir/corpus" "$ROOT/fuzz/corpus/$name" > "$dir/driver.log" 2>&1 ) || true
  echo $((SECONDS - start)) > "$dir/seconds"
}

mkdir -p "$LOG_DIR"
declare -A before
for f in "${FUZZERS[@]}"; do
  mkdir -p "$LOG_DIR/$f/artifacts"
  before[$f]=$(find "$LOG_DIR/$f/artifacts" -type f | wc -l)
done
echo "running ${#FUZZERS[@]} fuzzer(s) for ${SECONDS_EACH}s each, $PARALLEL at a time; logs in $LOG_DIR"
running=0
for f in "${FUZZERS[@]}"; do
  if [ "$running" -ge "$PARALLEL" ]; then wait -n || true; running=$((running - 1)); fi
  run_one "$f" &
  running=$((running + 1))
done
wait || true

status=0
printf '%-18s %8s %12s %10s %9s\n' fuzzer seconds runs execs/s findings
for f in "${FUZZERS[@]}"; do
  log="$LOG_DIR/$f/fuzz-0.log"
  # runs: libFuzzer's final "Done N runs in S second(s)"; after a finding there is no Done
  # line, and the final stats (-print_final_stats=1) give the count. Seconds: wall clock.
  runs=$(sed -nE 's/^Done ([0-9]+) runs in [0-9]+ second.*/\1/p' "$log" 2>/dev/null | tail -1)
  [ -n "$runs" ] || runs=$(sed -nE 's/^stat::number_of_executed_units: *([0-9]+)/\1/p' "$log" 2>/dev/null | tail -1)
  rate=$(sed -nE 's/^stat::average_exec_per_sec: *([0-9]+)/\1/p' "$log" 2>/dev/null | tail -1)
  secs=$(cat "$LOG_DIR/$f/seconds" 2>/dev/null || true)
  after=$(find "$LOG_DIR/$f/artifacts" -type f ! -name 'slow-unit-*' | wc -l)
  new=$((after - ${before[$f]}))
  printf '%-18s %8s %12s %10s %9s\n' "$f" "${secs:-?}" "${runs:-?}" "${rate:-?}" "$new"
  if [ "$new" -gt 0 ] || grep -qE '==ERROR|runtime error|deadly signal|Timeout|out-of-memory|malloc\(' "$log" 2>/dev/null; then
    status=1
    grep -hE 'ERROR: |runtime error|deadly signal|Timeout|out-of-memory|malloc\(|Test unit written' "$log" | head -5 | sed 's/^/    /'
  fi
done
exit "$status"
