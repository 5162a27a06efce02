# venosus: every target sets itself up on a fresh machine.
VENV    ?= .venv
PY      := $(VENV)/bin/python
STAMP   := $(VENV)/.installed
PYTHON312 := $(shell ./.ci/find-python)
# the tests run on this many processes (pytest-xdist; one test file per process, so a file's fixtures are
# built once); 'auto' is one per core, at most TEST_MAX_WORKERS
TEST_WORKERS ?= auto
TEST_MAX_WORKERS ?= 4
PYTEST_PAR := -n $(TEST_WORKERS) --maxprocesses $(TEST_MAX_WORKERS) --dist loadfile

.PHONY: setup demo test test-all bench docs clean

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
	$(PY) -m pytest -q $(PYTEST_PAR)

test-all: $(STAMP)
	@command -v chromium >/dev/null 2>&1 || command -v chromium-browser >/dev/null 2>&1 || \
	  { echo "installing chromium (Debian package) for the report browser test"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium; } || \
	  echo "warning: could not install chromium (not root?); tests/fetal/test_report_browser.py will skip" >&2
	$(PY) -m pytest -q $(PYTEST_PAR) -m "slow or not slow"

bench: $(STAMP)
	$(PY) benchmarks/oned_speed.py

# the user guide (docs/) and the API reference (the docstrings) into site/; any warning fails the build
docs: $(STAMP)
	$(VENV)/bin/mkdocs build --strict --clean --config-file mkdocs.yml --site-dir site

clean:
	rm -rf $(VENV) demo-out .pytest_cache site
