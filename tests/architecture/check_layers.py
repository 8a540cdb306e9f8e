#!/usr/bin/env python3
"""The house rules of docs/architecture.md, checked over a source tree:

  1. layers: every #include "geomloss/..." and every geomloss:: link of a module names a
     module below it (or itself); third-party headers only where the module may use them;
  2. references: paths named in code, CMake files and docs exist; no issue numbers in code or
     CMake comments; no retired module names.

usage: check_layers.py [ROOT]      exits 1 and lists every violation; ROOT defaults to the tree
                                   this script is in.
"""
import os
import re
import sys

# Module -> the modules it may use (itself implied). Lower layers first.
ALLOWED = {
    "core": set(),
    "util": set(),
    "ceres": {"core"},
    "torch": {"core"},
    "sfm": {"core", "util"},
    "datasets": {"sfm", "core", "util"},
    "synthetic": {"datasets", "sfm", "core", "util"},
    "trainers": {"torch", "datasets", "sfm", "core", "util"},
    "localizer": {"ceres", "datasets", "sfm", "core", "util"},
    "evaluation": {"datasets", "sfm", "core", "util"},
    "experiments": {"trainers", "localizer", "evaluation", "synthetic", "datasets", "sfm", "torch",
                    "ceres", "core", "util"},
    "apps": {"experiments", "trainers", "localizer", "evaluation", "synthetic", "datasets", "sfm",
             "torch", "ceres", "core", "util"},
    # The Python package's C++ module: bindings over the libraries, beside the command line.
    "python": {"experiments", "trainers", "localizer", "evaluation", "synthetic", "datasets", "sfm",
               "torch", "ceres", "core", "util"},
}
# Everything may be used by tests, benchmarks, fuzzers and examples; test_support only by them.
TOP = {"tests", "bench", "fuzz", "examples"}
# Third-party headers (by first path component) a module may include.
EXTERNAL = {
    "opencv2": {"datasets", "synthetic", "trainers", "localizer"},
    "torch": {"torch", "trainers", "experiments", "apps", "python"},
    "ATen": {"torch", "trainers", "experiments", "apps", "python"},
    "c10": {"torch", "trainers", "experiments", "apps", "python"},
    "pybind11": {"python"},
    "ceres": {"ceres", "torch", "localizer"},
    "sqlite3.h": {"localizer"},
    "zlib.h": {"sfm"},
    "CLI": {"apps"},
}
# Third-party headers by path prefix, narrower than their first component's entry above.
EXTERNAL_PREFIXES = {
    # c10d (data-parallel training): its Gloo process group needs USE_C10D_GLOO and Gloo's own
    # headers (libgloo-dev), which CMake gives the trainers alone (trainers/src/distributed.cpp).
    "torch/csrc/distributed/": {"trainers"},
}
# Link names of third-party libraries a module may link (substring match on the token).
EXTERNAL_LINKS = {
    "gloo": {"trainers"},  # c10d's Gloo process group, as above
    "opencv_": {"datasets", "synthetic", "trainers", "localizer"},
    "TORCH_LIBRARIES": {"torch", "trainers"},
    "Ceres::ceres": {"ceres", "localizer"},
    "SQLite::SQLite3": {"localizer"},
    "ZLIB::ZLIB": {"sfm"},
    "CLI11::CLI11": {"apps"},
}
RETIRED = ["sfm_io"]  # module folders that no longer exist
# First path components of other projects' files that code and docs cite (COLMAP's
# src/base/..., Ceres' examples/..., library headers, the shared folder beside the project).
EXTERNAL_DOCS = {"src", "ceres", "torch", "ATen", "c10", "opencv2", "Eigen", "nlohmann", "fmt", "CLI", "gtest",
                 "gmock", "benchmark", "rapidcheck", "..", "usr", "proc", "sys", "tmp", "pybind11", "torchvision",
                 "arpa", "netinet",  # POSIX socket headers
                 "csrc", "include",
                 "demo-out", "build", "out",  # what the build and the demo write
                 "lib", "share"}  # the install layout (PREFIX/lib, PREFIX/share)

SOURCE_EXT = (".h", ".hpp", ".cpp", ".cc")
CODE_EXT = SOURCE_EXT + (".py", ".sh", ".cmake")


def module_of(rel):
    """The module a repository path belongs to, or a TOP name, or None."""
    parts = rel.split("/")
    if parts[0] == "libgeomloss":
        if len(parts) > 1 and parts[1] in ("util", "ceres", "torch"):
            return parts[1]
        return "core"
    if parts[0] in ALLOWED or parts[0] in TOP:
        return parts[0]
    return None


def include_module(header):
    """The module of a geomloss header named as in #include "geomloss/..."."""
    parts = header.split("/")
    if len(parts) == 2:
        return "core"
    if parts[1] == "testing":
        return "test_support"
    return parts[1]


def walk(root, exts):
    for base, dirs, files in os.walk(root):
        dirs[:] = sorted(d for d in dirs if not d.startswith(".") and not d.startswith("build")
                         and d not in ("node_modules", "__pycache__"))
        for f in sorted(files):
            if f.endswith(exts) or (exts == "cmake" and f == "CMakeLists.txt"):
                yield os.path.relpath(os.path.join(base, f), root)


def check_includes(root, problems):
    for rel in walk(root, SOURCE_EXT):
        module = module_of(rel)
        if module is None or module in TOP:
            continue
        allowed = ALLOWED[module] | {module}
        with open(os.path.join(root, rel), encoding="utf-8", errors="replace") as f:
            for n, line in enumerate(f, 1):
                m = re.match(r'\s*#\s*include\s*([<"])([^>"]+)[>"]', line)
                if not m:
                    continue
                header = m.group(2)
                if header.startswith("geomloss/"):
                    used = include_module(header)
                    if used == "test_support":
                        problems.append(f"{rel}:{n}: includes {header}: the test-support library is for "
                                        f"tests, benchmarks and fuzzers only")
                    elif used not in allowed:
                        problems.append(f"{rel}:{n}: {module} includes {header} from {used}, which is not "
                                        f"below it (docs/architecture.md)")
                    continue
                if header.startswith("../"):
                    target = os.path.normpath(os.path.join(os.path.dirname(rel), header))
                    if module_of(target) != module:
                        problems.append(f"{rel}:{n}: includes {header} across modules by a relative path")
                    continue
                first = header.split("/")[0]
                narrower = [users for prefix, users in EXTERNAL_PREFIXES.items() if header.startswith(prefix)]
                if narrower and module not in narrower[0]:
                    problems.append(f"{rel}:{n}: {module} includes <{header}>; it is for "
                                    f"{', '.join(sorted(narrower[0]))} only")
                elif first in EXTERNAL and module not in EXTERNAL[first]:
                    problems.append(f"{rel}:{n}: {module} includes <{header}>; {first} is for "
                                    f"{', '.join(sorted(EXTERNAL[first]))} only")


def cmake_calls(text, name):
    """(line, arguments) of every call of `name` in a CMake file."""
    for m in re.finditer(r"\b" + name + r"\s*\(", text):
        depth, i = 1, m.end()
        while i < len(text) and depth:
            depth += {"(": 1, ")": -1}.get(text[i], 0)
            i += 1
        args = re.sub(r"#[^\n]*", "", text[m.end():i - 1])
        yield text.count("\n", 0, m.start()) + 1, args.split()


def check_links(root, problems):
    for rel in walk(root, "cmake"):
        module = module_of(rel)
        if module is None or module in TOP:
            continue
        text = open(os.path.join(root, rel), encoding="utf-8").read()
        allowed = ALLOWED[module] | {module}
        calls = list(cmake_calls(text, "geomloss_add_library")) + list(cmake_calls(text, "target_link_libraries")) \
            + list(cmake_calls(text, "geomloss_add_executable"))
        for line, args in calls:
            for token in args[1:]:
                m = re.fullmatch(r"geomloss(?:::|_)(\w+)", token)
                if m:
                    used = m.group(1)
                    used = {"experiments_runs": "experiments", "commands": "apps",
                            "test_support_torch": "test_support"}.get(used, used)
                    if used == "test_support":
                        problems.append(f"{rel}:{line}: {module} links {token}: the test-support library is for "
                                        f"tests, benchmarks and fuzzers only")
                    elif used in ALLOWED and used not in allowed:
                        problems.append(f"{rel}:{line}: {module} links {token}, which is not below it "
                                        f"(docs/architecture.md)")
                    continue
                for prefix, users in EXTERNAL_LINKS.items():
                    if prefix in token and module not in users:
                        problems.append(f"{rel}:{line}: {module} links {token}; it is for "
                                        f"{', '.join(sorted(users))} only")
        for line, args in cmake_calls(text, "find_package"):
            problems.append(f"{rel}:{line}: find_package({' '.join(args)}) outside the top CMakeLists.txt")
        for n, l in enumerate(text.splitlines(), 1):
            if re.search(r"(?<![\w$}{])-W(all|extra)\b", l.split("#")[0]):
                problems.append(f"{rel}:{n}: warning flags outside cmake/GeomlossTargets.cmake")


# An upper-case document name written without a folder (DESIGN.md), not part of a path.
BARE_DOC = re.compile(r"(?<![\w./-])([A-Z][A-Z_]*\.md)\b")
PLACEHOLDER_DOCS = {"STEM.md", "NAME.md", "FILE.md"}  # names standing for any file (tables_report.h)
PATH_TOKEN = re.compile(r"(?<![\w./${}-])((?:[A-Za-z0-9_.-]+/)+[A-Za-z0-9_.-]*[A-Za-z0-9_])")


def check_references(root, problems):
    tops = {d for d in os.listdir(root) if os.path.isdir(os.path.join(root, d)) and not d.startswith(".")
            and not d.startswith("build")}
    include_roots = [os.path.join(root, d) for d in
                     ["libgeomloss/include", "libgeomloss/util/include", "libgeomloss/ceres/include",
                      "libgeomloss/torch/include", "tests/support/include"]]
    include_roots += [os.path.join(root, m, "include") for m in ALLOWED]
    include_roots.append(os.path.join(root, "trainers", "settings", "include"))  # geomloss::train_settings
    files = list(walk(root, CODE_EXT)) + list(walk(root, "cmake")) + list(walk(root, (".md",)))
    basenames = {os.path.basename(f) for f in walk(root, (".md", ".txt", ".json"))}
    for rel in files:
        is_code = not rel.endswith(".md")
        if rel.startswith("tests/architecture/"):
            continue  # this checker names retired and planted paths on purpose
        text = open(os.path.join(root, rel), encoding="utf-8", errors="replace").read()
        for n, line in enumerate(text.splitlines(), 1):
            for retired in RETIRED:
                if re.search(r"\b" + retired + r"\b", line):
                    problems.append(f"{rel}:{n}: names {retired}, a module that no longer exists")
            if is_code and re.search(r"(?i)\bissues?\s*#\s*\d+|\(#\d+\)", line):
                problems.append(f"{rel}:{n}: an issue number in code: say what and why instead")
            for token in PATH_TOKEN.findall(line):
                token = token.rstrip(".")
                first = token.split("/")[0]
                candidates = []
                if any(re.fullmatch(r"[A-Z_]+", part) for part in token.split("/")):
                    continue  # a placeholder such as fuzz/corpus/NAME
                if first in tops:
                    candidates.append(os.path.join(root, token))
                    rest = token.split("/", 1)[1] if "/" in token else ""
                    # A module's header by its short name (trainers/memory.h), a built program
                    # by its source (bench/reprojection_op_bench).
                    candidates.append(os.path.join(root, first, "include", "geomloss", first, rest))
                    candidates.append(os.path.join(root, token + ".cpp"))
                    if first == "libgeomloss":
                        candidates.append(os.path.join(root, "libgeomloss", "include", "geomloss", rest))
                elif first == "geomloss" and re.search(r"\.(h|hpp)$", token):
                    candidates += [os.path.join(r, token) for r in include_roots]
                elif re.search(r"\.(md|h|hpp|cpp|py|sh|cmake)$", token) and first not in EXTERNAL_DOCS:
                    # A repository file named from somewhere else (notes/x.md): beside the file,
                    # or at the root.
                    candidates += [os.path.join(root, os.path.dirname(rel), token), os.path.join(root, token)]
                else:
                    continue
                if not any(os.path.exists(c) for c in candidates):
                    problems.append(f"{rel}:{n}: refers to {token}, which does not exist")
            # A bare document name (DESIGN.md, CHANGELOG.md): some file of that name in the tree.
            for name in BARE_DOC.findall(line):
                if name not in basenames and name not in PLACEHOLDER_DOCS:
                    problems.append(f"{rel}:{n}: refers to {name}, which no file of the project is called")


def check(root):
    problems = []
    check_includes(root, problems)
    check_links(root, problems)
    check_references(root, problems)
    return problems


def main(argv):
    root = os.path.abspath(argv[0]) if argv else os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
    problems = check(root)
    for p in problems:
        print(p)
    if problems:
        print(f"check_layers: {len(problems)} problem(s) in {root}")
        return 1
    print(f"check_layers: {root} keeps its layers; every referenced path exists")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
