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
	nlohmann-json3-dev
PY_PACKAGES := numpy scipy lcm pyyaml tqdm 'dask[distributed]' matplotlib scikit-learn pytest scikit-build-core pybind11 ninja
BUILD_DIR := build/pip

.PHONY: demo test deps venv build cpp-test py-test bench clean

demo: build
	$(VENV)/bin/ttbot run --clock fast --duration 20 --log out/demo.lcmlog
	$(VENV)/bin/ttbot run --clock fast --duration 60 --opponent A --pose middle --log out/demo-rallies.lcmlog
	$(VENV)/bin/ttbot rallies --duration 60

test: build cpp-test py-test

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
	$(PY) -m pip install -q $(PY_PACKAGES)
	@touch $@

# One build: pip builds the extension, ttbot-rt and the C++ tests in build/<wheel tag>.
build: venv
	$(PY) -m pip install -q --no-build-isolation --no-deps \
	  --config-settings=cmake.define.TTBOT_BUILD_TESTS=ON .

cpp-test: build
	ctest --test-dir $(BUILD_DIR) --output-on-failure -j2 --no-tests=error

py-test: build
	$(VENV)/bin/pytest -q tests/python

bench: build
	$(VENV)/bin/ttbot bench

clean:
	rm -rf build build-* out .stamp-deps $(VENV)
