# arkin: the user's entry points. Every target bootstraps the Debian packages it needs first.
#   make demo        the realtime loop on the demo scene: out/demo.mp4, out/summary.json, out/latency.png
#                    (ARGS="--http 127.0.0.1:8080": and the live view in a browser)
#   make test        everything CI runs: unit + integration (release), sanitizers, vcan sandbox, aarch64 under qemu
#   make bench       side-by-side benchmarks against the reference libraries
#   make cross-test  the realtime core for aarch64 and armhf, unit tests under qemu-user
#   make package     Debian packages of the host program: build/release/packages/*.deb
#   make package-arm the firmware build (no OpenCV) for boards: build/{aarch64,armhf}/packages/*_{arm64,armhf}.deb
#   make firmware-compare  the firmware build under qemu-aarch64 against x86-64: frame hashes, frame lines, summary
#   make board-test  the arm64 packages on an emulated aarch64 board (Debian kernel + debootstrap rootfs under
#                    qemu-system-aarch64): vcan0, dpkg, the service, arkin-arm; lockstep frames equal to x86-64's
#                    (long; not part of make test; FRAMES=.. VCAN_SECONDS=..; the rootfs is cached in build/board)
#   make format      clang-format the sources in place
#   make lint        clang-tidy + cppcheck on project code
SHELL := /bin/bash
.SHELLFLAGS := -o pipefail -c
JOBS ?= $(shell nproc)
export CCACHE_BASEDIR := $(CURDIR)
export CCACHE_NOHASHDIR := 1
CTEST_JOBS ?= $(JOBS)
SOURCES = $(shell git ls-files '*.cpp' '*.hpp' 2>/dev/null)

.PHONY: all bootstrap build demo package package-arm firmware-compare board-test test test-release test-asan test-fuzz test-tsan cross-test test-aarch64 test-armhf bench format lint clean

all: build

bootstrap:
	@toolchain/bootstrap

build/release/build.ninja: CMakeLists.txt CMakePresets.json | bootstrap
	cmake --preset release

build: bootstrap build/release/build.ninja
	cmake --build --preset release -j $(JOBS)

# The synthetic camera, the seed arm following marker 1, the in-process virtual arm on the loopback bus.
# ARGS passes options on: `make demo ARGS="--http 127.0.0.1:8080"` opens the live view (docs/LIVE_VIEW.md).
demo: build
	build/release/bin/arkin demo $(ARGS)

package: build
	cd build/release && cpack -G DEB -B packages

# The firmware build of arkin cross-compiled (the aarch64 / armhf presets), packaged for dpkg --add-architecture-free
# installs on the board (docs/DEPLOY.md).
package-arm: bootstrap
	for arch in aarch64 armhf; do \
	  cmake --preset $$arch > /dev/null && cmake --build --preset $$arch -j $(JOBS) --target arkin arkin-arm && \
	  (cd build/$$arch && cpack -G DEB -B packages) || exit 1; \
	done

# N lockstep demo frames: the x86-64 firmware build and the aarch64 one under qemu-user give the same frame hashes,
# frame lines and summary (tests/cross/compare_runs.sh; docs/DEPLOY.md says how far they agree today).
FRAMES ?= 240
firmware-compare: bootstrap
	cmake --preset firmware > /dev/null && cmake --build --preset firmware -j $(JOBS) --target arkin
	cmake --preset aarch64 > /dev/null && cmake --build --preset aarch64 -j $(JOBS) --target arkin
	tests/cross/compare_runs.sh build/firmware/bin/arkin build/aarch64/bin/arkin $(FRAMES) build/compare

# An emulated aarch64 board (toolchain/board/, docs/DEPLOY.md "make board-test"): the first run builds and caches
# the root file system in build/board (debootstrap's second stage runs inside the VM), later runs boot a snapshot of it.
BOARD_FRAMES ?= 120
VCAN_SECONDS ?= 20
board-test: bootstrap
	@toolchain/bootstrap board
	cmake --preset firmware > /dev/null && cmake --build --preset firmware -j $(JOBS) --target arkin
	cmake --preset aarch64 > /dev/null && cmake --build --preset aarch64 -j $(JOBS) --target arkin arkin-arm
	cd build/aarch64 && cpack -G DEB -B packages > /dev/null
	toolchain/board/run-board.sh build/aarch64/packages build/firmware/bin/arkin \
	  $(if $(filter command line,$(origin FRAMES)),$(FRAMES),$(BOARD_FRAMES)) build/board $(VCAN_SECONDS)

test: bootstrap
	@$(MAKE) --no-print-directory test-release
	@$(MAKE) --no-print-directory test-asan
	@$(MAKE) --no-print-directory test-aarch64
	@$(MAKE) --no-print-directory test-fuzz
	@echo "make test: all suites passed"

# Unit, CLI, integration and vcan-sandbox tests on the host build.
test-release: build
	ctest --preset release -j $(CTEST_JOBS)

# The unit tests again under AddressSanitizer + UndefinedBehaviorSanitizer.
test-asan: bootstrap
	cmake --preset asan
	cmake --build --preset asan -j $(JOBS)
	ctest --preset asan -j $(CTEST_JOBS) -L unit

# libFuzzer on the file parsers, a bounded time per target, leak detection on.
test-fuzz: bootstrap
	cmake --preset fuzz
	@targets=$$(cmake --build --preset fuzz --target help | sed -n 's/^\([a-z_]*_fuzz\):.*/\1/p' | tr '\n' ' '); \
	  if [ -z "$$targets" ]; then echo "no fuzz targets"; exit 0; fi; \
	  cmake --build --preset fuzz -j $(JOBS) --target $$targets
	ctest --preset fuzz -j $(CTEST_JOBS)

test-tsan: bootstrap
	cmake --preset tsan
	cmake --build --preset tsan -j $(JOBS)
	ctest --preset tsan -j $(CTEST_JOBS) -L unit

# The realtime core cross-built for a board; its unit tests run under qemu-user (CMAKE_CROSSCOMPILING_EMULATOR).
test-aarch64: bootstrap
	cmake --preset aarch64
	cmake --build --preset aarch64 -j $(JOBS)
	@echo "running the core tests under: $$(grep CMAKE_CROSSCOMPILING_EMULATOR build/aarch64/CMakeCache.txt | cut -d= -f2)"
	ctest --preset aarch64 -j $(CTEST_JOBS) -L core -V 2>&1 | tee build/aarch64/ctest.log \
	  | grep -E "Test command:|PASSED|FAILED|tests passed|Test +#"

test-armhf: bootstrap
	cmake --preset armhf
	cmake --build --preset armhf -j $(JOBS)
	ctest --preset armhf -j $(CTEST_JOBS) -L core

cross-test: test-aarch64 test-armhf

bench: build
	bench/run-all.sh build/release

format:
	clang-format -i $(SOURCES)

# clang-tidy reads the compile commands of build/lint, configured without the subcommands' unity batches so that
# each subcommand's file has its own. cppcheck's passedByValue takes image views and small structs for costly
# copies; clang-tidy's performance-unnecessary-value-param, which knows the types, checks the same.
lint: bootstrap
	cmake --preset release -B build/lint -DARKIN_UNITY_COMMANDS=OFF > /dev/null
	clang-tidy -p build/lint --quiet --extra-arg=-Wno-unknown-warning-option $(filter %.cpp,$(SOURCES))
	cppcheck --enable=warning,performance,portability --inline-suppr --suppress=passedByValue --error-exitcode=1 --quiet \
	  --std=c++20 -I . $(filter-out tests/% bench/%,$(filter %.cpp,$(SOURCES)))

clean:
	rm -rf build
