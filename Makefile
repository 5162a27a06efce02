# venosus: every target sets itself up on a fresh machine.
VENV    ?= .venv
PY      := $(VENV)/bin/python
STAMP   := $(VENV)/.installed
PYTHON312 := $(shell ./.ci/find-python)

.PHONY: setup demo test test-all bench clean

$(STAMP): pyproject.toml
	@test -n "$(PYTHON312)" || { echo "error: no Python >= 3.12 found (tried python3.12, pyenv versions 3.12*/3.13*). Install Python 3.12 and retry." >&2; exit 1; }
	@test -x $(PY) || $(PYTHON312) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[dev,threed]'
	@touch $(STAMP)

setup: $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/venosus demo --out demo-out

test: $(STAMP)
	$(PY) -m pytest -q

test-all: $(STAMP)
	$(PY) -m pytest -q -m "slow or not slow"

bench: $(STAMP)
	$(PY) benchmarks/oned_speed.py

clean:
	rm -rf $(VENV) demo-out .pytest_cache
