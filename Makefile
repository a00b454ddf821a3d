# The two commands: `make demo` and `make test`. Both install what they need on a fresh
# Debian 12 machine (system packages with sudo when not root, a .venv), build, then run.

SHELL := /bin/bash
VENV := .venv
PY := $(VENV)/bin/python
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
DEB_PACKAGES := build-essential cmake ninja-build pkg-config git iproute2 \
	python3 python3-dev python3-venv \
	libmujoco-dev libqhull-dev liblcm-dev liblcm-bin liblcm-java libglib2.0-dev \
	libeigen3-dev libyaml-cpp-dev libgtest-dev default-jdk-headless libopencv-dev \
	nlohmann-json3-dev libssl-dev \
	libegl1 libegl-mesa0 libgl1-mesa-dri libosmesa6 tmux xvfb default-jre \
	clang libclang-rt-14-dev
# Python packages come from pyproject.toml only: its build requirements first (the build runs
# without isolation, in the venv), then the package with its [dev] extra.
BUILD_REQUIRES = $(shell python3 -c "import tomllib; print(' '.join(repr(r) for r in tomllib.load(open('pyproject.toml', 'rb'))['build-system']['requires']))")
BUILD_DIR := build/pip

.PHONY: demo test deps venv build wheel cpp-test py-test fuzz-test bench figures figures-rerun clean

demo: build
	$(VENV)/bin/ttbot run --clock fast --duration 20 --log out/demo.lcmlog
	$(VENV)/bin/ttbot run --clock fast --duration 60 --opponent A --pose middle --log out/demo-rallies.lcmlog
	$(VENV)/bin/ttbot rallies --duration 60
	$(VENV)/bin/ttbot replay out/demo-rallies.lcmlog --video out/demo-rallies.mp4 --to 20

test: build cpp-test py-test fuzz-test

deps: .stamp-deps
.stamp-deps: Makefile
	@missing=$$(for p in $(DEB_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	  echo "Installing Debian packages: $$missing"; \
	  $(SUDO) apt-get update -qq && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq $$missing; \
	fi
	@touch $@

venv: deps $(VENV)/.stamp
$(VENV)/.stamp: pyproject.toml
	[ -x $(PY) ] || python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q $(BUILD_REQUIRES)
	@touch $@

# One build: pip builds the extension, ttbot-rt and the C++ tests in build/<wheel tag>.
build: venv
	$(PY) -m pip install -q --no-build-isolation \
	  --config-settings=cmake.define.TTBOT_BUILD_TESTS=ON '.[dev]'

# The wheel `pip install` would build, from the same build folder (the packaging test installs
# it into a fresh venv outside the repository).
WHEEL_DIR := build/wheel
wheel: build
	rm -rf $(WHEEL_DIR)
	$(PY) -m pip wheel -q --no-build-isolation --no-deps -w $(WHEEL_DIR) \
	  --config-settings=cmake.define.TTBOT_BUILD_TESTS=ON .

cpp-test: build
	ctest --test-dir $(BUILD_DIR) --output-on-failure -j2 --no-tests=error

py-test: build wheel
	TTBOT_WHEEL_DIR=$(WHEEL_DIR) $(VENV)/bin/pytest -q tests/python

# The libFuzzer targets (tests/fuzz/), a short run of each from its seeds: a second build with
# clang, ASan + UBSan (no Python module). `ttbot fuzz` is the nightly-size run, in the same folder.
FUZZ_DIR := build/fuzz
fuzz-test: deps
	cmake -S . -B $(FUZZ_DIR) -G Ninja -DTTBOT_FUZZ=ON -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
	  -DTTBOT_BUILD_PYTHON=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo
	cmake --build $(FUZZ_DIR) --target ttbot_fuzz -j2
	ctest --test-dir $(FUZZ_DIR) -L fuzz --output-on-failure -j2 --no-tests=error

bench: build
	$(VENV)/bin/ttbot bench

# Every PNG of docs/figures redrawn from its saved result (docs/figures/data/*.json), seconds.
figures: build
	$(VENV)/bin/ttbot figures

# The same after re-running the evaluations that take minutes (~16 min on one worker; needs the
# data set in data/, `ttbot dataset build --out data`); the learning jobs' results are kept.
figures-rerun: build
	$(VENV)/bin/ttbot figures --rerun --dataset data --workers 1

clean:
	rm -rf build build-* out .stamp-deps $(VENV)
