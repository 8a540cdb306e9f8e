# Thin wrapper over CMake + Ninja. `make test` and `make demo` work on a fresh Debian 12
# machine: each first installs whatever Debian packages are missing (scripts/install-deps.sh).
BUILD_DIR ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: all deps configure build test test-fast demo bench check-time package install clean

all: build

deps:
	@bash scripts/install-deps.sh

configure: deps
	@if [ ! -f $(BUILD_DIR)/build.ninja ]; then \
	  cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS); \
	fi

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

# The whole suite, slow labels included (that is what CI runs).
test: build
	ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS)

# Everything but the tests labelled slow, for a quick local loop.
test-fast: build
	ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS) -LE slow

# The main job: the paper's experiment on the embedded synthetic scenes (docs/reproducing.md).
# Steps are cached by their command line, so a second `make demo` reuses them.
DEMO_DIR ?= demo-out
demo: build
	$(BUILD_DIR)/apps/geomloss demo --out $(DEMO_DIR)

# The benchmarks (bench/) are not built by `make build` / `make test` (they cost minutes of a
# newcomer's first build); this target turns them on in the build folder, builds and runs one.
bench: configure
	cmake -S . -B $(BUILD_DIR) -DGEOMLOSS_BUILD_BENCH=ON
	cmake --build $(BUILD_DIR) -j $(JOBS)
	$(BUILD_DIR)/bench/reprojection_op_bench

# Build from scratch into a fresh folder, run the tests and the demo, print where the time goes.
check-time:
	@bash scripts/check-time.sh

# The .deb (CPack): $(BUILD_DIR)/geomloss_VERSION_ARCH.deb, Depends from dpkg-shlibdeps plus the
# programs geomloss starts (gnuplot-nox) and the Python side (README, "Use geomloss from your code").
package: build
	cmake --build $(BUILD_DIR) --target package

# cmake --install into PREFIX (default /usr/local).
PREFIX ?= /usr/local
install: build
	cmake --install $(BUILD_DIR) --prefix $(PREFIX)

clean:
	rm -rf $(BUILD_DIR)
