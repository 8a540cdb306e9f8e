#!/usr/bin/env python3
"""The installed toolkit, as a user gets it.

  test_install.py prefix --build BUILD --source SOURCE --python PYTHON [--with-torch] [--with-python]
      cmake --install BUILD into a temporary prefix; check its layout and RPATHs; then, with
      SOURCE and BUILD hidden (an empty tmpfs over each in a private mount namespace, so nothing
      can read a path compiled in), run the installed programs (synth, train, eval, tables: the
      paper's numbers come from PREFIX/share/geomloss), configure and build
      examples/cpp/refine_pose against the prefix with find_package(geomloss) and run it, and run
      examples/python/train_posenet.py with only PYTHONPATH set, checking that its losses fall.
  test_install.py deb ...
      cpack's .deb (what `make package` builds): its Depends (dpkg-shlibdeps' libraries and the
      programs the toolkit starts, gnuplot-nox) and files, and its programs and Python package
      run from the unpacked tree, moved away from /usr.

Where the machine allows no mount namespace (unshare fails), the programs run with the trees in
place and the test says so.
"""
import argparse
import glob
import os
import re
import shutil
import subprocess
import sys
import tempfile


def sh(args, env=None, cwd=None, check=True):
    r = subprocess.run([str(a) for a in args], capture_output=True, text=True, env=env, cwd=cwd)
    if check and r.returncode != 0:
        raise SystemExit(f"FAILED ({r.returncode}): {' '.join(map(str, args))}\n{r.stdout}\n{r.stderr}")
    return r


def clean_env(**extra):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "GEOMLOSS_DATA_DIR", "LD_LIBRARY_PATH")}
    env.update(extra)
    return env


def expect(condition, what):
    if not condition:
        raise SystemExit(f"FAILED: {what}")
    print(f"ok: {what}", flush=True)


def runpath(binary):
    out = sh(["readelf", "-d", binary]).stdout
    m = re.search(r"\((?:RUNPATH|RPATH)\)\s+Library (?:runpath|rpath): \[([^\]]*)\]", out)
    return m.group(1) if m else ""


def python_dir(prefix):
    return os.path.join(prefix, "lib", "python3", "dist-packages")


# ---- outside the namespace ----------------------------------------------------------------

def check_layout(prefix, args):
    for rel in ["bin/geomloss", "lib/cmake/geomloss/geomlossConfig.cmake", "lib/cmake/geomloss/geomlossTargets.cmake",
                "lib/cmake/geomloss/geomlossConfigVersion.cmake", "share/geomloss/paper_results.json",
                "include/geomloss/quaternion.h", "include/geomloss/sfm/scene.h", "include/geomloss/ceres/refine_pose.h",
                "lib/libgeomloss_sfm.a", "share/doc/geomloss/README.md", "share/doc/geomloss/training.md",
                "share/doc/geomloss/examples/cpp/refine_pose/CMakeLists.txt"]:
        expect(os.path.exists(os.path.join(prefix, rel)), f"installed {rel}")
    expect(not os.path.exists(os.path.join(prefix, "include", "geomloss", "testing")), "no test-support headers")
    if args.with_torch:
        for rel in ["bin/geomloss-torch", "lib/libgeomloss_torch.so", "include/geomloss/torch/ops.h"]:
            expect(os.path.exists(os.path.join(prefix, rel)), f"installed {rel}")
        expect(runpath(os.path.join(prefix, "bin", "geomloss-torch")) == "$ORIGIN/../lib",
               "bin/geomloss-torch finds PREFIX/lib by a relative RPATH")
    if args.with_python:
        module = glob.glob(os.path.join(python_dir(prefix), "geomloss", "_geomloss*.so"))
        expect(len(module) == 1, "installed the Python module")
        expect(runpath(module[0]) == "$ORIGIN/../../..", "the Python module finds PREFIX/lib by a relative RPATH")
    for binary in glob.glob(os.path.join(prefix, "bin", "*")):
        rp = runpath(binary)
        expect(args.build not in rp and args.source not in rp, f"{os.path.basename(binary)}'s RPATH '{rp}' names no tree")


def hidden(command, trees):
    """command in a private mount namespace with an empty tmpfs over each tree, or None."""
    mounts = " && ".join(f"mount -t tmpfs geomloss-hidden '{t}'" for t in trees)
    probe = sh(["unshare", "--mount", "--map-root-user", "sh", "-c", f"{mounts} && true"], check=False)
    if probe.returncode != 0:
        return None
    quoted = " ".join("'" + str(c).replace("'", "'\\''") + "'" for c in command)
    return ["unshare", "--mount", "--map-root-user", "sh", "-c", f"{mounts} && exec {quoted}"]


def test_prefix(args):
    tmp = tempfile.mkdtemp(prefix="geomloss_install_")
    try:
        prefix = os.path.join(tmp, "prefix")
        sh(["cmake", "--install", args.build, "--prefix", prefix])
        check_layout(prefix, args)
        script = os.path.join(tmp, "test_install.py")
        shutil.copy(os.path.abspath(__file__), script)
        inside = [sys.executable, script, "inside", "--prefix", prefix, "--tmp", tmp, "--build", args.build,
                  "--source", args.source, "--python", args.python] + \
                 (["--with-torch"] if args.with_torch else []) + (["--with-python"] if args.with_python else [])
        # The build tree first when it lies inside the source tree (mounting over the source
        # first would hide it).
        trees = sorted({os.path.realpath(args.build), os.path.realpath(args.source)}, key=len, reverse=True)
        command = hidden(inside + ["--hidden"], trees)
        if command is None:
            print("note: no mount namespace here (unshare failed): the source and build trees stay visible")
            command = inside
        r = subprocess.run(command)
        if r.returncode != 0:
            raise SystemExit(f"FAILED: the installed toolkit (exit {r.returncode})")
    finally:
        if not os.environ.get("GEOMLOSS_KEEP_TEST_FILES"):
            shutil.rmtree(tmp, ignore_errors=True)


def test_deb(args):
    tmp = tempfile.mkdtemp(prefix="geomloss_deb_")
    try:
        sh(["cpack", "-G", "DEB", "--config", os.path.join(args.build, "CPackConfig.cmake"), "-B", tmp])
        debs = glob.glob(os.path.join(tmp, "*.deb"))
        expect(len(debs) == 1, f"cpack wrote one .deb ({[os.path.basename(d) for d in debs]})")
        deb = debs[0]
        depends = [d.strip() for d in sh(["dpkg-deb", "-f", deb, "Depends"]).stdout.split(",")]
        names = {d.split()[0].split(":")[0] for d in depends}
        print("Depends:", ", ".join(depends))
        expect("gnuplot-nox" in names, "Depends names gnuplot-nox (run by geomloss tables)")
        expect("libsqlite3-0" in names, "Depends names SQLite (from dpkg-shlibdeps: the localizer links it)")
        expect(any(n.startswith("libopencv-imgcodecs") for n in names), "Depends names OpenCV's imgcodecs")
        if args.with_torch:
            expect(any(n.startswith("libtorch") for n in names), "Depends names LibTorch")
        if args.with_python:
            expect({"python3-torch", "python3-numpy", "python3"} <= names, "Depends names python3, python3-torch, numpy")
        files = sh(["dpkg-deb", "-c", deb]).stdout
        for rel in ["usr/bin/geomloss", "usr/share/geomloss/paper_results.json",
                    "usr/lib/cmake/geomloss/geomlossConfig.cmake", "usr/share/doc/geomloss/README.md"] + \
                (["usr/lib/python3/dist-packages/geomloss/__init__.py"] if args.with_python else []):
            expect(f" ./{rel}\n" in files, f"the .deb holds /{rel}")
        root = os.path.join(tmp, "unpacked", "elsewhere")
        os.makedirs(root)
        sh(["dpkg-deb", "-x", deb, root])
        usr = os.path.join(root, "usr")
        for binary in ["geomloss"] + (["geomloss-torch"] if args.with_torch else []):
            r = sh([os.path.join(usr, "bin", binary), "--help"], env=clean_env())
            expect("Usage" in r.stdout, f"the unpacked {binary} runs")
        if args.with_python:
            r = sh([args.python, "-c", "import geomloss, torch; print(geomloss.__file__);"
                    "print(geomloss.beta_loss(torch.zeros(1, 3), torch.tensor([[1., 0, 0, 0]]), torch.ones(1, 3),"
                    " torch.tensor([[1., 0, 0, 0]])).item())"], env=clean_env(PYTHONPATH=python_dir(usr)))
            lines = r.stdout.split()
            expect(lines[0].startswith(usr) and float(lines[1]) == 3.0, "the unpacked Python package imports and computes")
    finally:
        if not os.environ.get("GEOMLOSS_KEEP_TEST_FILES"):
            shutil.rmtree(tmp, ignore_errors=True)


# ---- inside the namespace ----------------------------------------------------------------

def losses_by_stage(output):
    stages = {}
    for line in output.splitlines():
        m = re.fullmatch(r"(\w+) (\d+) loss (\S+)", line.strip())
        if m:
            stages.setdefault(m.group(1), []).append(float(m.group(3)))
    return stages


def test_inside(args):
    if args.hidden:
        gone = [not os.path.exists(t) or not os.listdir(t) for t in (args.source, args.build)]
        expect(all(gone), "the source and build trees are hidden")
    prefix, tmp = args.prefix, args.tmp
    geomloss = os.path.join(prefix, "bin", "geomloss")
    env = clean_env()
    data = os.path.join(tmp, "street")
    sh([geomloss, "synth", "--preset", "street", "--out", data, "--train", 16, "--test", 4, "--width", 96,
        "--height", 72, "--points", 3000, "--quiet"], env=env)
    if args.with_torch:
        run = os.path.join(tmp, "run")
        sh([geomloss, "train", "--data", data, "--out", run, "--loss", "beta", "--backbone", "compact",
            "--iterations", 4, "--batch", 4, "--resize", 64, "--crop", 48, "--workers", 1, "--quiet"], env=env)
        evals = [os.path.join(tmp, "eval"), os.path.join(tmp, "mean")]
        sh([geomloss, "eval", "--data", data, "--run", run, "--out", evals[0], "--quiet"], env=env)
        sh([geomloss, "eval", "--data", data, "--mean-pose", "--out", evals[1]], env=env)
        expect(os.path.exists(os.path.join(evals[0], "summary.json")), "installed train and eval (geomloss-torch)")
        # The paper's numbers: the installed data file by default, found from the binary.
        report = os.path.join(tmp, "report")
        sh([geomloss, "tables", "--out", report, "--paper-scenes", "--quiet"] + evals, env=env)
        installed = os.path.join(prefix, "share", "geomloss", "paper_results.json")
        expect(f"--paper TEXT:FILE={installed}" in sh([geomloss, "tables", "--help"], env=env).stdout,
               "tables reads PREFIX/share/geomloss/paper_results.json by default")
        nodata = os.path.join(tmp, "nodata")
        r = sh([geomloss, "tables", "--out", report, "--quiet"] + evals, env=clean_env(GEOMLOSS_DATA_DIR=nodata),
               check=False)
        expect(r.returncode != 0 and os.path.join(nodata, "paper_results.json") in r.stderr,
               "GEOMLOSS_DATA_DIR moves the data files (tables then names the missing file)")

    # The C++ example, configured from the installed copy against the prefix alone.
    example = os.path.join(prefix, "share", "doc", "geomloss", "examples", "cpp", "refine_pose")
    build = os.path.join(tmp, "refine_pose_build")
    configure = ["cmake", "-S", example, "-B", build, "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release",
                 f"-DCMAKE_PREFIX_PATH={prefix}"]
    if shutil.which("ccache"):
        configure.append("-DCMAKE_CXX_COMPILER_LAUNCHER=ccache")
    sh(configure, env=env)
    sh(["cmake", "--build", build], env=env)
    r = sh([os.path.join(build, "refine_pose"), os.path.join(data, "model")], env=env)
    print(r.stdout)
    errors = {m.group(1): (float(m.group(2)), float(m.group(3)))
              for m in re.finditer(r"^(start|refined): position error (\S+), rotation error (\S+) deg$", r.stdout, re.M)}
    expect(errors["start"][0] > 0.1 and errors["start"][1] > 1.5, "the example perturbed the camera")
    expect(errors["refined"][0] < 0.01 * errors["start"][0] and errors["refined"][1] < 0.01 * errors["start"][1],
           "the example built with find_package(geomloss) refined the camera back")

    if args.with_python:
        penv = clean_env(PYTHONPATH=python_dir(prefix))
        r = sh([args.python, "-c", "import geomloss; print(geomloss.__file__)"], env=penv)
        expect(r.stdout.strip().startswith(prefix), "import geomloss takes the installed package")
        script = os.path.join(prefix, "share", "doc", "geomloss", "examples", "python", "train_posenet.py")
        # Batch 8 and 60 steps a stage: with 4 and 30 the reprojection stage's five-step means were
        # noise (on the 16-image street it rose as often as it fell).
        r = sh([args.python, script, "--data", data, "--iterations", 60, "--batch", 8, "--resize", 64, "--crop", 64,
                "--lr", 1e-3], env=penv)
        stages = losses_by_stage(r.stdout)
        for stage in ["sigma", "reprojection"]:
            values = stages.get(stage, [])
            first, last = sum(values[:5]) / 5, sum(values[-5:]) / 5
            expect(len(values) == 60 and last < first,
                   f"train_posenet.py's {stage} loss falls (first five {first:.4g}, last five {last:.4g})")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("mode", choices=["prefix", "deb", "inside"])
    for name in ["--build", "--source", "--python", "--prefix", "--tmp"]:
        p.add_argument(name)
    for name in ["--with-torch", "--with-python", "--hidden"]:
        p.add_argument(name, action="store_true")
    args = p.parse_args()
    args.build, args.source = os.path.realpath(args.build), os.path.realpath(args.source)
    {"prefix": test_prefix, "deb": test_deb, "inside": test_inside}[args.mode](args)


if __name__ == "__main__":
    main()
