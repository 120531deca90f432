# r1opt: `make demo` runs the main job on the bundled demo, `make test` runs the test suite.
# Both create the virtual environment .venv on first use (CPU only; never a CUDA build of torch: torch==2.13.0,
# the CPU wheel, is installed first, then the package with its dev, track, cluster and gpu extras: CI runs the Ray
# test and the MuJoCo Warp backend's tests on the CPU).

PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.r1opt-installed
export MUJOCO_GL ?= egl

.PHONY: setup demo test lint clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet torch==2.13.0
	$(PY) -m pip install --quiet -e ".[dev,track,cluster,gpu]"
	touch $(STAMP)

setup: $(STAMP)

demo: setup
	$(PY) -m r1opt.retarget --demo -o out/demo_r1pro.pkl --reference out/demo_ref.npz
	$(PY) -m r1opt.eval out/demo_r1pro.pkl -o out/demo_metrics
	$(PY) -m r1opt.export out/demo_r1pro.pkl --format gmr -o out/demo_gmr.pkl
	$(PY) -m r1opt.view out/demo_r1pro.pkl --human demo --sheet 3x4 --width 320 --height 240 -o out/demo_sheet.png

test: setup
	$(PY) -m pytest -q

lint: setup  # ruff check (pycodestyle, pyflakes, isort; settings in pyproject.toml); prints nothing when clean
	$(VENV)/bin/ruff check --quiet .

clean:
	rm -rf $(VENV) .pytest_cache .hypothesis
