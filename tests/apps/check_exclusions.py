#!/usr/bin/env python3
"""The options of each command that exclude each other, by hand, against what every --help shows
(CLI11's "Excludes: ..."): a pair the table names must be declared both ways, and no command may
declare one the table does not list, so a silent choice between two given options cannot come back.

  check_exclusions.py BUILD_DIR
"""
import os
import re
import subprocess
import sys

# command -> pairs of options that exclude each other
EXCLUSIONS = {
    "import": [("--test-list", "--test-every"), ("--scale", "--scale-from")],
    "reconstruct": [("--test-list", "--test-every"), ("--scale", "--scale-from")],
    "eval": [("--run", "--predictions"), ("--mean-pose", "--predictions"), ("--mean-pose", "--run")],
    "localize": [("--retrieval", o) for o in ("--map", "--database", "--max-correspondences", "--ratio",
                                              "--active-neighbours", "--no-guided", "--threshold",
                                              "--min-inliers", "--max-features")],
    "predict": [("--split", "--images"), ("--kapture", "--images"), ("--kapture", "--split")],
    "train": [("--iterations", "--epochs"), ("--resume", "--overwrite")],
    "sweep-beta": [("--iterations", "--epochs")],
    "demo": [("--quick", "--extended")],
}
COMMANDS = ["inspect", "convert", "import", "reconstruct", "synth", "tables", "localize", "train", "eval", "predict",
            "export", "pretrain", "experiment", "demo", "sweep-beta", "launch"]


def declared(help_text):
    """(option, excluded) pairs from CLI11's help lines."""
    pairs = set()
    for line in help_text.splitlines():
        m = re.match(r"\s+(--[\w-]+)\b.*?Excludes:((?:\s+--[\w-]+)+)", line)
        if m:
            for other in m.group(2).split():
                pairs.add((m.group(1), other))
    return pairs


def main(build_dir):
    exe = os.path.join(build_dir, "apps", "geomloss-torch")
    failures = []
    for command in COMMANDS:
        text = subprocess.run([exe, command, "--help"], capture_output=True, text=True).stdout
        found = declared(text)
        wanted = set()
        for a, b in EXCLUSIONS.get(command, []):
            wanted |= {(a, b), (b, a)}
        for a, b in sorted(wanted - found):
            failures.append(f"{command}: {a} should exclude {b} (--help does not say so)")
        for a, b in sorted(found - wanted):
            failures.append(f"{command}: {a} excludes {b}, which the table here does not list")
    for f in failures:
        print(f)
    if failures:
        sys.exit(1)
    print(f"{sum(len(v) for v in EXCLUSIONS.values())} exclusions checked on {len(COMMANDS)} commands")


if __name__ == "__main__":
    main(sys.argv[1])
