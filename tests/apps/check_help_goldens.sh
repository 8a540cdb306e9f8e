#!/usr/bin/env bash
# Every command's --help, from both binaries, equals the committed text in tests/goldens/help/
# (scripts/goldens.py help writes them; rerun it and commit when a help text changes on purpose).
set -euo pipefail
build_dir="$1"
source_dir="$(cd "$(dirname "$0")/../.." && pwd)"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
python3 "$source_dir/scripts/goldens.py" help "$build_dir" "$out"
diff -ru "$source_dir/tests/goldens/help" "$out"
