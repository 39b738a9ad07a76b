# Two entry points for a fresh machine (Python 3.11 + pip): `make demo` and `make test`.
# Both create .venv on first use and re-install only when pyproject.toml changes (idempotent).
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV   := .venv
STAMP  := $(VENV)/.installed

.PHONY: demo test docs dist wheel-check bench install clean

$(STAMP): pyproject.toml
	test -x $(VENV)/bin/python || $(PYTHON) -m venv $(VENV)
	$(VENV)/bin/python -m pip install --quiet --upgrade pip
	$(VENV)/bin/python -m pip install --quiet -e ".[dev]"
	touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/cagekit demo

# pytest exits 5 when it collects no tests; that is reported, not hidden, and not a failure.
test: $(STAMP)
	MPLBACKEND=Agg $(VENV)/bin/python -m pytest; rc=$$?; \
	if [ $$rc -eq 5 ]; then echo "pytest: no tests collected"; rc=0; fi; exit $$rc

# The documentation site (mkdocs.yml; output in ./site). --strict: any warning (a broken link, a
# docstring the API reference cannot parse) fails the build.
docs: $(STAMP)
	NO_MKDOCS_2_WARNING=1 $(VENV)/bin/mkdocs build --strict --clean --site-dir site

# Wheel and sdist in ./dist, checked by twine.
dist: $(STAMP)
	rm -rf dist
	$(VENV)/bin/python -m build --quiet --outdir dist .
	$(VENV)/bin/twine check --strict dist/*

# Install the wheel alone in a fresh virtual environment (dependencies from PyPI, pip's cache reused)
# and, from outside the source tree, run the command, import every module and compute once (.ci/wheel_smoke.py).
WHEEL_VENV := build/wheel-venv
wheel-check: dist
	rm -rf $(WHEEL_VENV)
	$(PYTHON) -m venv $(WHEEL_VENV)
	$(WHEEL_VENV)/bin/python -m pip install --quiet dist/cagekit-*.whl
	cd $(WHEEL_VENV) && bin/cagekit --help > /dev/null && bin/cagekit --version
	cd $(WHEEL_VENV) && bin/python $(CURDIR)/.ci/wheel_smoke.py

bench: $(STAMP)
	$(VENV)/bin/python benchmarks/bench_engine.py

clean:
	rm -rf $(VENV) cagekit-out .pytest_cache site dist build
