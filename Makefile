# Every target creates .venv if missing and installs redkin with every extra (numba, MuJoCo, python-can, yourdfpy, viser, Dask, toppra + ruckig and the test tools) into it.
PY      := .venv/bin/python
STAMP   := .venv/.installed
OUT     ?= out
PYTEST_ARGS ?= -n 2 --dist loadgroup
EXTRAS  := fast,sim,hardware,urdf,viewer,study,motion,docs,test
# Python writes its bytecode caches (__pycache__, gitignored) in this checkout: with PYTHONDONTWRITEBYTECODE set
# (as on some CI images) every process of the suite (pytest's workers, the CLI subprocesses, Dask's workers) would
# compile redkin's ~130 modules again (about 0.4 s of CPU each), and pytest's workers would rewrite every test
# module's asserts in every run (about 12 s of CPU per worker; with the caches only in the first run).
export PYTHONDONTWRITEBYTECODE :=

.PHONY: run test bench screenshots docs dist clean

$(STAMP): pyproject.toml
	test -x $(PY) || python3 -m venv .venv
	$(PY) -m pip install -q --upgrade pip 'setuptools>=77' wheel
	$(PY) -m pip install -q -e '.[$(EXTRAS)]'
	.venv/bin/redkin compile --quiet    # the Numba kernels, compiled once into the cache for every later process
	touch $(STAMP)

run: $(STAMP)
	.venv/bin/redkin report --out $(OUT)

# mypy (every module of the package, [tool.mypy] in pyproject.toml; ~30 s of CPU on a fresh clone, under 1 s with
# its .mypy_cache: /usr/bin/time .venv/bin/mypy) runs beside pytest, on the core pytest leaves idle; its output is
# printed after pytest's, and either one failing fails the target.
# pytest runs in two pytest-xdist workers by default (the browser tests share one: xdist_group "browser");
# PYTEST_ARGS= (empty) runs it serially, PYTEST_ARGS="-x tests/planning" narrows it.
test: $(STAMP)
	.venv/bin/lint-imports
	@log=$$(mktemp); .venv/bin/mypy >"$$log" 2>&1 & pid=$$!; \
	echo "$(PY) -m pytest --durations=15 $(PYTEST_ARGS)    (mypy in the background)"; \
	$(PY) -m pytest --durations=15 $(PYTEST_ARGS); tests=$$?; \
	wait $$pid; types=$$?; echo "mypy: $$(cat "$$log")"; rm -f "$$log"; \
	test $$tests -eq 0 && test $$types -eq 0

bench: $(STAMP)
	$(PY) benchmarks/run.py

# the README's viewer screenshots, made by the browser test's code (tests/viz/browser.py; needs chromium)
screenshots: $(STAMP)
	PYTHONPATH=src $(PY) tests/viz/browser.py docs/img

# the documentation site, in site/ (strict: a warning fails; the gallery runs the report's sections)
docs: $(STAMP)
	NO_MKDOCS_2_WARNING=1 .venv/bin/mkdocs build --strict

# the sdist and the wheel, in dist/ (the venv's setuptools; no download)
dist: $(STAMP)
	$(PY) -m build --sdist --wheel --no-isolation --outdir dist .

clean:
	rm -rf .venv $(OUT) .pytest_cache dist build site
