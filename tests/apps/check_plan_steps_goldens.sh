#!/usr/bin/env bash
# Every shipped plan's steps, as `geomloss experiment --show-plan` prints them, equal the committed
# text in tests/goldens/plan_steps/: their command lines are the experiment cache's keys, so a change
# meant to keep behaviour must keep them byte for byte (scripts/goldens.py steps writes them; rerun it
# and commit when a plan changes on purpose).
set -euo pipefail
build_dir="$1"
source_dir="$(cd "$(dirname "$0")/../.." && pwd)"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
python3 "$source_dir/scripts/goldens.py" steps "$build_dir" "$out"
diff -ru "$source_dir/tests/goldens/plan_steps" "$out"
