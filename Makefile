# nnvsic: every routine action is a target here; CI runs the same ones (.ci/run).
# The first target that needs Python creates .venv and installs the package into it.

PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
NNVSIC := $(VENV)/bin/nnvsic
INSTALLED := $(VENV)/.installed
GEN_DIR := generated
BUILD_DIR := build
DEMO_DIR ?= demo_out

.PHONY: all venv generate generate-check build runtime-tests test demo bench lint docs clean

all: build

$(INSTALLED): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install --quiet --upgrade pip
	$(VENV)/bin/pip install --quiet -e '.[dev]'
	touch $@

venv: $(INSTALLED)

## generate: rewrite generated/ from the default config (byte for byte reproducible)
generate: $(INSTALLED)
	$(NNVSIC) generate --out $(GEN_DIR)

## generate-check: regenerate into memory and fail with a diff when generated/ is stale
generate-check: $(INSTALLED)
	$(NNVSIC) generate --out $(GEN_DIR) --check

## build: compile generated/ + runtime/ into build/libnnvsic.a and build/libnnvsic.so
build: $(INSTALLED)
	$(MAKE) --no-print-directory -f runtime/Makefile GEN_DIR=$(GEN_DIR) BUILD_DIR=$(BUILD_DIR)

## runtime-tests: the C API tests and a bounded fuzz run under -fsanitize=address,undefined
runtime-tests: generate-check
	$(MAKE) --no-print-directory -s -f runtime/tests/Makefile GEN_DIR=$(GEN_DIR) check

## test: install, check generated/ is fresh, build, C runtime tests, every Python test suite
test: generate-check build runtime-tests firmware-check
	$(PY) -m pytest -q

## demo: generate, build, print the tool poses, then the campaign on the circle (4 objects x
## 4 methods, C backend, about 2 minutes): table.md, results.json and figures in demo_out/
demo: generate build
	$(NNVSIC) poses
	$(NNVSIC) campaign --out $(DEMO_DIR) --trajectories circle --no-variants --jobs 2
	@echo "demo: table and figures in $(DEMO_DIR)/"

## bench: timing of the compiled functions (medians and ratios, one run)
bench: build
	$(NNVSIC) bench

## lint: ruff and mypy over the package, the tests and the benchmarks
lint: $(INSTALLED)
	$(VENV)/bin/ruff check modelgen tests bench firmware
	$(VENV)/bin/mypy

## docs: rewrite docs/config.md from the config schema
docs: $(INSTALLED)
	$(PY) -c "from modelgen.config import reference_markdown as m; open('docs/config.md', 'w').write(m())"

clean:
	rm -rf $(BUILD_DIR) $(DEMO_DIR) .pytest_cache .mypy_cache .ruff_cache

## firmware-check: cross-compile the library for Cortex-M7 (double) and Cortex-M4F (float32), all methods and each single-method build; print sizes, flash goals and the worst stack of nnvsic_step, fail on undefined symbols beyond libm
.PHONY: firmware-check
firmware-check: $(INSTALLED)
	$(PYTHON) firmware/check.py --nnvsic $(NNVSIC)
