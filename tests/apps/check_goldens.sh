#!/usr/bin/env bash
# The command line's recorded behaviour against the committed goldens (scripts/goldens.py writes
# them; rerun it and commit when a change is meant):
#   check_goldens.sh help BUILD_DIR    every command's --help, both binaries  (tests/goldens/help)
#   check_goldens.sh steps BUILD_DIR   every shipped plan's step command lines, the experiment
#                                      cache's keys, byte for byte            (tests/goldens/plan_steps)
set -euo pipefail
kind="$1"
build_dir="$2"
case "$kind" in
  help) golden=help ;;
  steps) golden=plan_steps ;;
  *) echo "check_goldens.sh: unknown kind '$kind' (help or steps)" >&2; exit 2 ;;
esac
source_dir="$(cd "$(dirname "$0")/../.." && pwd)"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
python3 "$source_dir/scripts/goldens.py" "$kind" "$build_dir" "$out"
diff -ru "$source_dir/tests/goldens/$golden" "$out"
