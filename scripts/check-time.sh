#!/usr/bin/env bash
# Where a newcomer's time goes: builds the project from scratch into a fresh folder (Ninja,
# Release, the benchmarks off as for `make test`), runs the whole test suite and the demo there,
# and prints the build, test and demo wall times, the ten slowest translation units (from
# .ninja_log) and the ten slowest tests (from ctest's log). Run it on an idle machine; numbers
# quoted in docs/architecture.md come from it.
#
# usage: scripts/check-time.sh [DIR]    DIR defaults to a new folder under /tmp (kept, printed)
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${1:-$(mktemp -d /tmp/geomloss-check-time.XXXXXX)}"
mkdir -p "$dir"
jobs="$(nproc)"
bash scripts/install-deps.sh
echo "check-time: building into $dir/build with $jobs jobs (load average $(cut -d' ' -f1-3 /proc/loadavg))"

seconds() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.0f", b - a }'; }

t0=$(seconds)
cmake -S . -B "$dir/build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DGEOMLOSS_BUILD_BENCH=OFF > "$dir/configure.log"
cmake --build "$dir/build" -j "$jobs" > "$dir/build.log"
t1=$(seconds)
if [ -d ../shared/realdata ]; then export GEOMLOSS_REALDATA="$(cd ../shared/realdata && pwd)"; fi
ctest --test-dir "$dir/build" -j "$jobs" --output-on-failure > "$dir/test.log" 2>&1 || echo "check-time: some tests failed (see $dir/test.log)"
t2=$(seconds)
"$dir/build/apps/geomloss" demo --out "$dir/demo-out" > "$dir/demo.log" 2>&1 || echo "check-time: the demo failed (see $dir/demo.log)"
t3=$(seconds)

echo
echo "build $(elapsed "$t0" "$t1") s, tests $(elapsed "$t1" "$t2") s, demo $(elapsed "$t2" "$t3") s (wall clock, $jobs jobs)"
echo
echo "ten slowest translation units (seconds, .ninja_log):"
# .ninja_log v5: start_ms end_ms mtime output hash; the last entry per output counts.
awk 'NR > 1 && $4 ~ /\.o$/ { t[$4] = ($2 - $1) / 1000 } END { for (o in t) printf "%8.1f  %s\n", t[o], o }' \
  "$dir/build/.ninja_log" | sort -rn | head -10
echo
echo "ten slowest tests (seconds, ctest):"
grep -E '^ *[0-9]+/[0-9]+ Test +#[0-9]+: ' "$dir/test.log" |
  sed -E 's/^.*Test +#[0-9]+: ([^ ]+) .* ([0-9.]+) sec$/\2  \1/' | sort -rn | head -10
echo
echo "logs and the build: $dir"
