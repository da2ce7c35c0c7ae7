# schuler: the two set-up commands are `make demo` and `make test` (see README.md).
SHELL := /bin/bash
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
PY := $(VENV)/bin/python
export VIRTUAL_ENV := $(abspath $(VENV))
export PATH := $(abspath $(VENV))/bin:$(PATH)

.PHONY: all venv dev-venv build demo test test-rust test-py lint fmt bench docs clean

all: build

# The demo's environment: the build tool and the runtime dependencies only (requirements.txt).
$(VENV)/.installed: requirements.txt
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements.txt
	touch $@

# The tests', linters' and docs' tools on top (requirements-dev.txt).
$(VENV)/.dev-installed: requirements-dev.txt $(VENV)/.installed
	$(PY) -m pip install --quiet -r requirements-dev.txt
	touch $@

venv: $(VENV)/.installed

dev-venv: $(VENV)/.dev-installed

# Build the Rust core and the bindings in release mode and install the package into .venv.
build: venv
	$(VENV)/bin/maturin develop --release --quiet

demo: build
	$(VENV)/bin/schuler demo

test-rust:
	cargo test -p schuler -p schuler-io -p schuler-pipeline --release

test-py: build dev-venv
	$(PY) -m pytest -q

# The docs build is part of the tests: it fails on any warning (their examples run in test-py).
test: test-rust test-py docs

lint: dev-venv
	cargo fmt --all -- --check
	cargo clippy --workspace --all-targets -- -D warnings
	$(VENV)/bin/ruff check python tests
	$(VENV)/bin/ruff format --check python tests
	$(VENV)/bin/mypy --config-file pyproject.toml

fmt: dev-venv
	cargo fmt --all
	$(VENV)/bin/ruff format python tests

# The peers of bench/compare.py (pyins, numba): for `make bench` only, never `make test`.
$(VENV)/.bench-installed: requirements-bench.txt $(VENV)/.dev-installed
	$(PY) -m pip install --quiet -r requirements-bench.txt
	touch $@

# The core's and the readers' benches, then the side-by-side tables of bench/README.md
# (written to target/bench-results.md, target/bench-integration.md and
# target/bench-integrate-process.md).
bench: build $(VENV)/.bench-installed
	cargo bench -p schuler
	cargo bench -p schuler-io
	cargo bench -p schuler-pipeline
	$(PY) bench/compare.py
	$(PY) bench/integration_peers.py --markdown target/bench-integration.md
	$(PY) bench/integrate_process.py --markdown target/bench-integrate-process.md

# The documentation site (mkdocs, --strict: a warning fails) with the Python API from the
# docstrings, and rustdoc (warnings as errors) copied to site/rust/. Output: site/index.html.
docs: build dev-venv
	RUSTDOCFLAGS="-D warnings" cargo doc -p schuler -p schuler-io -p schuler-pipeline --no-deps
	NO_MKDOCS_2_WARNING=1 $(VENV)/bin/mkdocs build --strict --quiet
	rm -rf site/rust && cp -r target/doc site/rust
	@echo "docs: site/index.html"

clean:
	cargo clean
	rm -rf $(VENV)
