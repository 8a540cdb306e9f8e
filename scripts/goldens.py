#!/usr/bin/env python3
"""Records and checks the command line's observable behaviour, so that a change meant to move
code without changing behaviour can show it: every command's --help text, and every file
`geomloss demo --quick` writes, with times and absolute paths masked.

  goldens.py help BUILD_DIR OUT_DIR          write each command's --help into OUT_DIR
  goldens.py demo BUILD_DIR DEMO_DIR MANIFEST run `geomloss demo --quick --out DEMO_DIR` and
                                             write the masked manifest (one line per file:
                                             sha256 of the masked content, path)
  goldens.py mask DEMO_DIR MANIFEST          the manifest of an existing demo directory
  goldens.py steps BUILD_DIR OUT_DIR         write each shipped plan's `experiment --show-plan`
                                             (schedules and every step's command line, the
                                             experiment cache's keys) into OUT_DIR

Checkpoints (*.pt) are listed without a hash: LibTorch's archive keys optimiser state by
memory address, so two identical runs write different bytes; the evaluations made from them
are compared instead. Compare two manifests with diff.
"""
import csv
import hashlib
import io
import json
import os
import re
import subprocess
import sys

TIME_KEY = re.compile(r"(seconds|_ms$|per_s$|elapsed|^time$|images_per_s)")
# Numbers in prose that come from clocks: "35 s", "0.93 ms", "(8x slower)", "12 img/s".
TIME_TEXT = [
    (re.compile(r"\b\d+(\.\d+)? (s|ms)\b"), r"<T> \2"),
    (re.compile(r"\(\d+x slower\)"), "(<T>x slower)"),
    (re.compile(r"\b\d+(\.\d+)? (img/s|images/s)\b"), r"<T> \2"),
]


def mask_json(value):
    if isinstance(value, dict):
        return {k: ("<T>" if TIME_KEY.search(k) else mask_json(v)) for k, v in value.items()}
    if isinstance(value, list):
        return [mask_json(v) for v in value]
    if isinstance(value, str):
        return mask_text(value)
    return value


def mask_text(text):
    for pattern, repl in TIME_TEXT:
        text = pattern.sub(repl, text)
    return text


def mask_csv(text):
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        return text
    timed = [i for i, name in enumerate(rows[0]) if TIME_KEY.search(name)]
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    for n, row in enumerate(rows):
        if n > 0:
            row = ["<T>" if i in timed else v for i, v in enumerate(row)]
        writer.writerow(row)
    return out.getvalue()


def masked_bytes(path, roots):
    data = open(path, "rb").read()
    name = os.path.basename(path)
    if name.endswith((".png", ".jpg", ".bin")):
        return data
    text = data.decode("utf-8")
    for root, tag in roots:
        text = text.replace(root, tag)
    if name.endswith(".json"):
        return json.dumps(mask_json(json.loads(text)), indent=1, sort_keys=True).encode()
    if name.endswith(".jsonl"):
        lines = [json.dumps(mask_json(json.loads(l)), sort_keys=True) for l in text.splitlines() if l]
        return "\n".join(lines).encode()
    if name.endswith(".csv"):
        return mask_csv(text).encode()
    return mask_text(text).encode()


def manifest(demo_dir, roots):
    lines = []
    for base, dirs, files in os.walk(demo_dir):
        dirs.sort()
        for f in sorted(files):
            path = os.path.join(base, f)
            rel = os.path.relpath(path, demo_dir)
            if f.endswith(".pt"):
                lines.append(f"{'-' * 64}  {rel}")
                continue
            digest = hashlib.sha256(masked_bytes(path, roots)).hexdigest()
            lines.append(f"{digest}  {rel}")
    return "\n".join(lines) + "\n"


def source_root():
    return os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))


def roots_for(demo_dir, build_dir=None):
    roots = [(os.path.abspath(demo_dir), "<OUT>")]
    if build_dir:
        roots.append((os.path.abspath(build_dir), "<BUILD>"))
    roots.append((source_root(), "<SRC>"))
    return roots


HELP_COMMANDS = ["", "inspect", "convert", "import", "reconstruct", "synth", "tables", "localize", "train",
                 "eval", "predict", "export", "pretrain", "experiment", "demo", "sweep-beta", "launch"]


def write_help(build_dir, out_dir):
    os.makedirs(out_dir, exist_ok=True)
    for binary in ["geomloss", "geomloss-torch"]:
        exe = os.path.join(build_dir, "apps", binary)
        for command in HELP_COMMANDS:
            args = [exe] + ([command] if command else []) + ["--help"]
            r = subprocess.run(args, capture_output=True, text=True)
            name = f"{binary}{'_' + command if command else ''}.txt"
            text = f"exit {r.returncode}\n--- stdout\n{r.stdout}--- stderr\n{r.stderr}"
            # Defaults naming the build's data files (share/geomloss) hold its resolved path.
            text = text.replace(exe, binary).replace(os.path.realpath(build_dir), "<BUILD>")
            text = text.replace(source_root(), "<SRC>")
            with open(os.path.join(out_dir, name), "w") as f:
                f.write(text)


SHIPPED_PLANS = ["demo", "demo-quick", "demo-extended", "paper-table2", "reprojection-study"]


def write_steps(build_dir, out_dir):
    os.makedirs(out_dir, exist_ok=True)
    exe = os.path.abspath(os.path.join(build_dir, "apps", "geomloss"))
    for plan in SHIPPED_PLANS:
        # From / so that a plan's relative dataset folder (paper-table2's) reads the same anywhere.
        r = subprocess.run([exe, "experiment", "--plan", plan, "--out", "/EXP", "--show-plan"],
                           capture_output=True, text=True, check=True, cwd="/")
        with open(os.path.join(out_dir, plan + ".txt"), "w") as f:
            f.write(r.stdout)


def main(argv):
    if len(argv) >= 3 and argv[0] == "help":
        write_help(argv[1], argv[2])
    elif len(argv) >= 4 and argv[0] == "demo":
        build, demo, out = argv[1], argv[2], argv[3]
        # The networks' thread count changes their sums' order: the manifest is the default's
        # (every core), whatever OMP_NUM_THREADS the shell has.
        env = {k: v for k, v in os.environ.items() if k != "OMP_NUM_THREADS"}
        subprocess.run([os.path.join(build, "apps", "geomloss"), "demo", "--quick", "--out", demo],
                       check=True, env=env)
        open(out, "w").write(manifest(demo, roots_for(demo, build)))
    elif len(argv) >= 3 and argv[0] == "steps":
        write_steps(argv[1], argv[2])
    elif len(argv) >= 3 and argv[0] == "mask":
        open(argv[2], "w").write(manifest(argv[1], roots_for(argv[1])))
    else:
        sys.exit(__doc__)


if __name__ == "__main__":
    main(sys.argv[1:])
