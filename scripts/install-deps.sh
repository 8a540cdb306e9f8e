#!/usr/bin/env bash
# Installs every Debian 12 package geomloss needs to build, test, benchmark and run its demo.
# Idempotent: packages already present are left alone, and `apt-get update` runs only when
# something is missing and the package lists are absent or stale (older than a day).
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config clang-14 libclang-rt-14-dev
  # maths and geometry
  libeigen3-dev libceres-dev libgoogle-glog-dev
  # deep learning (LibTorch for C++, python3-torch for interop tests and weight export)
  libtorch-dev python3-torch python3-torchvision
  # the Python package geomloss (pybind11 module; numpy across the boundary; PIL in its tests)
  pybind11-dev python3-dev python3-numpy python3-pil
  # make package: CPack's .deb reads its library Depends with dpkg-shlibdeps
  dpkg-dev
  # data-parallel training: c10d's Gloo process group builds against Gloo's headers
  libgloo-dev
  # images, features, SfM peer
  libopencv-dev colmap libsqlite3-dev sqlite3
  # gzip-compressed SIFT key files (.key.gz)
  zlib1g-dev
  # command line, formatting, JSON
  libcli11-dev libfmt-dev nlohmann-json3-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev librapidcheck-dev
  # plots
  gnuplot-nox
  # headless browser: the report test opens index.html in it
  chromium
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi

echo "install-deps: installing ${#missing[@]} missing packages: ${missing[*]}"
lists=/var/lib/apt/lists
if [ -z "$(find "$lists" -maxdepth 1 -name '*_Packages*' -mtime -1 2>/dev/null | head -n 1)" ]; then
  $sudo apt-get update
fi
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y --no-install-recommends "${missing[@]}"
