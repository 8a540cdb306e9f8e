#!/usr/bin/env python3
"""check_layers.py must pass on the tree and fail on each planted violation: an upward include,
an upward link, OpenCV in sfm/, c10d outside the trainers, a find_package or warning flag outside
the top CMakeLists, a reference to a file that does not exist, an issue number in a comment,
pybind11 below python/, the Python package linking the command line."""
import os
import shutil
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import check_layers  # noqa: E402

ROOT = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", ".."))


def copy_tree(dst):
    def ignore(directory, names):
        return [n for n in names if n.startswith(".") or n.startswith("build") or n in ("demo-out", "__pycache__")]
    shutil.copytree(ROOT, dst, ignore=ignore)


def append(path, text):
    with open(path, "a") as f:
        f.write(text)


PLANTS = [
    ("an upward include", "sfm/src/scene.cpp", '\n#include "geomloss/trainers/posenet.h"\n',
     'sfm includes geomloss/trainers/posenet.h from trainers'),
    ("an upward link", "sfm/CMakeLists.txt", "\ntarget_link_libraries(geomloss_sfm PUBLIC geomloss::evaluation)\n",
     "sfm links geomloss::evaluation"),
    ("a sibling link", "evaluation/CMakeLists.txt", "\ntarget_link_libraries(geomloss_evaluation PRIVATE geomloss::localizer)\n",
     "evaluation links geomloss::localizer"),
    ("OpenCV in sfm", "sfm/src/scene.cpp", "\n#include <opencv2/core.hpp>\n", "sfm includes <opencv2/core.hpp>"),
    ("the test-support library in a module", "datasets/src/dataset.cpp", '\n#include "geomloss/testing/files.h"\n',
     "the test-support library is for tests"),
    ("find_package in a module", "datasets/CMakeLists.txt", "\nfind_package(PNG REQUIRED)\n",
     "find_package(PNG REQUIRED) outside the top CMakeLists.txt"),
    ("a warning flag in a module", "localizer/CMakeLists.txt",
     "\ntarget_compile_options(geomloss_localizer PRIVATE -Wall)\n", "warning flags outside"),
    ("a reference to a missing file", "trainers/src/training.cpp", "\n// See docs/no_such_page.md.\n",
     "refers to docs/no_such_page.md, which does not exist"),
    ("a bare name of a missing document", "synthetic/include/geomloss/synthetic/types.h", "\n// See DESIGN.md.\n",
     "refers to DESIGN.md, which no file of the project is called"),
    ("an issue number", "evaluation/src/tables.cpp", "\n// Added for issue #14.\n", "an issue number in code"),
    ("pybind11 below the Python package", "datasets/src/dataset.cpp", "\n#include <pybind11/pybind11.h>\n",
     "datasets includes <pybind11/pybind11.h>"),
    ("the Python package linking the command line", "python/CMakeLists.txt",
     "\ntarget_link_libraries(geomloss_python PRIVATE geomloss_commands)\n", "python links geomloss_commands"),
    ("c10d outside the trainers", "experiments/src/run_evaluation.cpp",
     "\n#include <torch/csrc/distributed/c10d/TCPStore.hpp>\n",
     "experiments includes <torch/csrc/distributed/c10d/TCPStore.hpp>; it is for trainers only"),
]


def main():
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        clean = os.path.join(tmp, "clean")
        copy_tree(clean)
        problems = check_layers.check(clean)
        if problems:
            failures.append("the tree itself has problems:\n  " + "\n  ".join(problems))
        for what, rel, text, expected in PLANTS:
            planted = os.path.join(tmp, "planted")
            shutil.rmtree(planted, ignore_errors=True)
            copy_tree(planted)
            append(os.path.join(planted, rel), text)
            problems = check_layers.check(planted)
            hits = [p for p in problems if p.startswith(rel) and expected in p]
            if not hits:
                failures.append(f"{what} in {rel} was not caught (expected '{expected}'; got {problems})")
            else:
                print(f"caught {what}: {hits[0]}")
    for f in failures:
        print("FAIL:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
