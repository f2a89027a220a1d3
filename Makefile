# adaptive_guide — every target depends on one idempotent set-up (scripts/setup), tracked by
# stamp files so that a second `make test` installs and rebuilds nothing.
SHELL := /bin/bash
.DEFAULT_GOAL := help
VENV := .venv
PY := $(VENV)/bin/python
STAMPS := build/stamps
CPP_SOURCES := CMakeLists.txt pyproject.toml $(shell find cpp_controller -type f \( -name '*.cpp' -o -name '*.hpp' -o -name 'CMakeLists.txt' \))
CPP_FORMAT := $(shell find cpp_controller bench -type f \( -name '*.cpp' -o -name '*.hpp' \))
ARGS ?=

export ROS_PACKAGE_PATH := $(CURDIR)

.PHONY: help setup demo test test-cpp test-py lint format bench experiment clean

help:
	@echo "make demo        run the default scenario headless and print a summary"
	@echo "make test        every test: lint, C++ (ctest) and pytest"
	@echo "make bench       the benchmarks (JSON lines)"
	@echo "make experiment  the paper's validation study (ARGS=... passes options)"

$(STAMPS)/system: scripts/setup
	scripts/setup system
	@mkdir -p $(STAMPS) && touch $@

$(STAMPS)/venv: requirements.txt $(STAMPS)/system
	scripts/setup venv
	@touch $@

$(STAMPS)/build: $(CPP_SOURCES) $(STAMPS)/venv
	scripts/setup build
	@touch $@

setup: $(STAMPS)/build

lint: setup
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	clang-format --dry-run -Werror $(CPP_FORMAT)

format: setup
	$(VENV)/bin/ruff format .
	$(VENV)/bin/ruff check --fix .
	clang-format -i $(CPP_FORMAT)

test-cpp: setup
	ctest --test-dir build/cpp --output-on-failure

test-py: setup
	$(VENV)/bin/pytest -q

test: lint test-cpp test-py

demo: setup
	$(PY) -m adaptive_guide.demo_controller $(ARGS)

bench: setup
	$(PY) bench/run.py $(ARGS)

experiment: setup
	@echo "The validation study needs the emulator and the guidance chain (issues 3-7)." >&2
	@exit 2

clean:
	rm -rf build runs
