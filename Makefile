# Every target creates .venv if missing and installs redkin (with numba and the test extras) into it.
PY      := .venv/bin/python
STAMP   := .venv/.installed
OUT     ?= out

.PHONY: run test bench clean

$(STAMP): pyproject.toml
	test -x $(PY) || python3 -m venv .venv
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[fast,test]'
	touch $(STAMP)

run: $(STAMP)
	.venv/bin/redkin report --out $(OUT)

test: $(STAMP)
	.venv/bin/lint-imports
	$(PY) -m pytest

bench: $(STAMP)
	$(PY) benchmarks/run.py

clean:
	rm -rf .venv $(OUT) .pytest_cache
