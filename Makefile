# The README's two commands: `make demo` (set up, then render the demo video) and `make test`
# (set up, then lint, the test suite and the installed-wheel check). CI runs `make test`.
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed-stamp
export MUJOCO_GL ?= egl

.PHONY: demo test bench clean

$(STAMP): pyproject.toml
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet -e ".[dev]"
	touch $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/ari-twin demo --out ari_demo.mp4

test: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	$(PY) -m pytest
	PYTHON=$(PY) bash scripts/check_wheel.sh

bench: $(STAMP)
	$(PY) -m benchmarks.run_all
	$(PY) -m benchmarks.foundation_accuracy
	$(PY) -m benchmarks.gesture_retarget
	$(PY) -m benchmarks.world
	$(PY) -m benchmarks.learning
	$(PY) -m benchmarks.social_envs

clean:
	rm -rf $(VENV) build *.egg-info
