# violinhand: every target does its own set-up (Debian packages, .venv, the package build).
#   make demo    set up, then animate the bundled example
#   make test    set up, then run the C++ tests (ctest, plain and sanitized) and the Python tests
#   make bench   set up, then run the C++ micro-benchmarks and the side-by-side comparisons
#   make sweep   set up, then run every violin part of music21's corpus through finger() and
#                animate() and report what happened (long; the tests run a sample)

PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
JOBS   ?= $(shell nproc)

# Debian packages the C++ core, its tests and benchmarks build against; ffmpeg for the video
# preview.
DEBIAN_PACKAGES := g++ libglm-dev libceres-dev libeigen3-dev libgtest-dev libbenchmark-dev ffmpeg
# Python packages the build needs inside the venv (the build runs without isolation so that
# its directory, build/{wheel_tag}, is reused and a rebuild is incremental).
# pybind11 is pinned because the generated _core stubs (make stubs) print its signatures.
BUILD_REQUIREMENTS := scikit-build-core pybind11==3.1.0 cmake ninja

# Blender (bpy from PyPI) lives in its own venv: it carries its own USD, so it never shares a
# process with the package; the package drives it through a subprocess.
BLENDER_VENV := .venv-blender
BLENDER_REQUIREMENT := bpy==4.2.0
export VIOLINHAND_BLENDER ?= $(abspath $(BLENDER_VENV)/bin/python)

CMAKE := $(BIN)/cmake
CMAKE_CPP_FLAGS := -G Ninja -DCMAKE_MAKE_PROGRAM=$(abspath $(BIN)/ninja) \
  -DVIOLINHAND_BUILD_PYTHON=OFF -DVIOLINHAND_BUILD_TESTS=ON -DVIOLINHAND_BUILD_BENCH=ON

.PHONY: demo test bench sweep deps install blender cpp-test cpp-test-sanitized py-test lint stubs clean

demo: install blender
	$(BIN)/python examples/demo.py

test: install cpp-test cpp-test-sanitized py-test

deps:
	@missing=""; for p in $(DEBIAN_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  if [ "$$(id -u)" = 0 ]; then \
	    echo "installing Debian packages:$$missing"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing; \
	  else \
	    echo "violinhand needs Debian packages; run: sudo apt-get install -y$$missing"; exit 1; \
	  fi; \
	fi

$(VENV)/.ready: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q $(BUILD_REQUIREMENTS)
	touch $@

$(BLENDER_VENV)/.ready:
	$(PYTHON) -m venv $(BLENDER_VENV)
	$(BLENDER_VENV)/bin/pip install -q --upgrade pip
	$(BLENDER_VENV)/bin/pip install -q $(BLENDER_REQUIREMENT)
	touch $@

blender: $(BLENDER_VENV)/.ready

# The test environment's versions are pinned (tests/constraints.txt), so that a new release
# of a dependency cannot change what CI sees.
install: deps $(VENV)/.ready
	$(BIN)/pip install -q --no-build-isolation -c tests/constraints.txt ".[test]"

cpp-test: deps $(VENV)/.ready
	$(CMAKE) -S . -B build/cpp -DCMAKE_BUILD_TYPE=Release $(CMAKE_CPP_FLAGS)
	$(CMAKE) --build build/cpp -j $(JOBS)
	$(BIN)/ctest --test-dir build/cpp --output-on-failure -j $(JOBS)

cpp-test-sanitized: deps $(VENV)/.ready
	$(CMAKE) -S . -B build/sanitized -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVIOLINHAND_SANITIZE=ON \
	  $(CMAKE_CPP_FLAGS) -DVIOLINHAND_BUILD_BENCH=OFF
	$(CMAKE) --build build/sanitized -j $(JOBS)
	ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  $(BIN)/ctest --test-dir build/sanitized --output-on-failure -j $(JOBS)

py-test: install blender
	$(BIN)/python -m pytest

sweep: install
	$(BIN)/python tests/corpus_sweep.py --fps 10 --json build/sweep.json

bench: install cpp-test
	build/cpp/violinhand_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
	  --benchmark_out=bench/results_cpp.json --benchmark_out_format=json
	$(BIN)/python bench/usd_speed.py
	$(BIN)/python bench/animate_speed.py
	$(BIN)/python bench/compare.py --clock cpu

# Typing stubs of violinhand._core, generated from the built module, never written by hand;
# tests/test_stubs.py regenerates them with the same flags and fails if the committed file
# differs.
STUBGEN_FLAGS := --numpy-array-wrap-with-annotated --exit-code

stubs: install
	$(BIN)/python -m pybind11_stubgen violinhand._core -o python $(STUBGEN_FLAGS)

lint: install
	$(BIN)/pip install -q ruff
	$(BIN)/ruff check python tests bench examples
	$(BIN)/ruff format --check python tests bench examples

clean:
	rm -rf build out
