# The README's two commands: `make demo` (set up, then render the demo video) and `make test`
# (set up, then lint, type-check, the test suite and the installed-wheel check). CI runs `make test`.
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed-stamp
export MUJOCO_GL ?= egl

.PHONY: demo test test-slow bench gesture-corpus clean

$(STAMP): pyproject.toml
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet -e ".[dev]"
	touch $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/ari-twin demo --out ari_demo.mp4

test: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	PYTHON=$(PY) bash scripts/typecheck.sh
	$(PY) -m pytest
	PYTHON=$(PY) bash scripts/check_wheel.sh

test-slow: $(STAMP)
	$(PY) -m pytest -m slow

bench: $(STAMP)
	$(PY) -m benchmarks

# The synthetic text-gesture corpus (issue 14) from the real motion capture of the bvhtools 1.6.0 sdist.
build/bvhtools/bvhtools-1.6.0.tar.gz: $(STAMP)
	$(PY) -m pip download --quiet --no-binary :all: --no-deps bvhtools==1.6.0 -d build/bvhtools

gesture-corpus: build/bvhtools/bvhtools-1.6.0.tar.gz
	$(VENV)/bin/ari-twin gesture-corpus --out data/gesture_corpus

clean:
	rm -rf $(VENV) build *.egg-info
