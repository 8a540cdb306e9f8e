"""What the Python tests share: the built programs and small synthetic datasets made with them.

GEOMLOSS_BIN_DIR names the folder of `geomloss` (ctest sets it to BUILD/apps)."""
import os
import shutil
import subprocess
import tempfile


def binary(name="geomloss"):
    folder = os.environ.get("GEOMLOSS_BIN_DIR")
    if not folder:
        raise RuntimeError("set GEOMLOSS_BIN_DIR to the folder of the geomloss binary")
    return os.path.join(folder, name)


def run(*args, check=True):
    """Runs `geomloss ARGS...`; returns the CompletedProcess (stdout and stderr as text)."""
    r = subprocess.run([binary(), *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"geomloss {' '.join(map(str, args))} exited {r.returncode}:\n{r.stdout}\n{r.stderr}")
    return r


class TempDir:
    """A temporary folder removed at close() (kept when GEOMLOSS_KEEP_TEST_FILES is set)."""

    def __init__(self, prefix):
        self.path = tempfile.mkdtemp(prefix=prefix)

    def close(self):
        if not os.environ.get("GEOMLOSS_KEEP_TEST_FILES"):
            shutil.rmtree(self.path, ignore_errors=True)


def synthetic_street(out, train=12, test=4, width=96, height=72, points=3000):
    """A small synthetic street dataset at `out` (a few seconds on two cores)."""
    run("synth", "--preset", "street", "--out", out, "--train", train, "--test", test, "--width", width,
        "--height", height, "--points", points, "--quiet")
    return out
