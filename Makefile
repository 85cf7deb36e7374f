# csynth: every target sets up its own virtual environment (.venv) on first use.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
CSYNTH := $(VENV)/bin/csynth
STAMP  := $(VENV)/.installed-test
BSTAMP := $(VENV)/.installed-bench
# The suite in parallel processes (pytest-xdist): one per CPU, at most 4; the tests that share a
# module's expensive fixture stay on one worker (tests/conftest.py). JOBS=0 runs it in this process.
JOBS   ?= auto
XDIST  := $(if $(filter 0,$(JOBS)),-p no:xdist,-n $(JOBS) --maxprocesses 4 --dist loadgroup)

.PHONY: test test-latest quick demo bench diagrams schemas clean

$(STAMP): pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -c constraints.txt -e '.[test]'
	$(PY) -m compileall -q cli compliance_synth schemas > /dev/null
	touch $@

$(BSTAMP): $(STAMP)
	$(PY) -m pip install --quiet -c constraints.txt -e '.[test,bench]'
	touch $@

## test: the whole test suite
test: $(STAMP)
	$(PY) -m pytest -q $(XDIST)

## test-latest: the suite against the newest release of every dependency (no constraints file), in
## .venv-latest; tests that compare bytes committed with the pinned versions skip, saying so. The
## versions used and the result are written to docs/compatibility.md.
LVENV  := .venv-latest
test-latest:
	rm -rf $(LVENV)
	$(PYTHON) -m venv $(LVENV)
	$(LVENV)/bin/python -m pip install --quiet --upgrade pip
	$(LVENV)/bin/python -m pip install --quiet --upgrade -e '.[test]'
	CSYNTH_UNPINNED=1 $(LVENV)/bin/python -m pytest -q -rs $(XDIST) > $(LVENV)/pytest.log 2>&1; \
	  status=$$?; cat $(LVENV)/pytest.log; \
	  { echo "# Compatibility: the suite against the newest releases (make test-latest)"; echo; \
	    echo "Written by \`make test-latest\` on $$(date -u +%Y-%m-%d) (Python $$($(LVENV)/bin/python -c 'import platform; print(platform.python_version())')):"; \
	    echo "the newest release of every dependency pip found, no constraints file; the tests that compare"; \
	    echo "bytes committed with the pinned versions (constraints.txt) skip there, saying so."; echo; \
	    echo "Result: \`$$(tail -1 $(LVENV)/pytest.log)\`"; echo; echo '```'; \
	    $(LVENV)/bin/python -m pip freeze --exclude-editable; echo '```'; } > docs/compatibility.md; \
	  exit $$status

## quick: the suite without the tests marked slow (large populations, fuzzing), while working
quick: $(STAMP)
	$(PY) -m pytest -q $(XDIST) -m "not slow"

## demo: synthesize every shipped example into out/
demo: $(STAMP)
	$(CSYNTH) batch examples --out out --report out/report.json --junit out/junit.xml
	@echo "Mechanisms and diagrams are in out/ (report: out/report.json, JUnit: out/junit.xml)"

## bench: benchmarks against scipy least squares; writes BENCHMARKS.md
bench: $(BSTAMP)
	$(PY) benchmarks/run.py

## diagrams: regenerate the README's diagrams of the paper examples and the drawings of docs/spatial/
diagrams: $(STAMP)
	$(CSYNTH) serial examples/paper-serial.yaml -o docs/paper-serial.mechanism.yaml --svg docs/paper-serial.svg
	$(CSYNTH) parallel examples/paper-parallel.yaml -o docs/paper-parallel.mechanism.yaml --svg docs/paper-parallel.svg
	$(CSYNTH) draw docs/spatial/rcc.mechanism.yaml -o docs/spatial/rcc.svg
	$(CSYNTH) draw docs/spatial/wrist.mechanism.yaml -o docs/spatial/wrist.svg

## schemas: re-export the JSON Schemas in schemas/
schemas: $(STAMP)
	$(CSYNTH) schema --out schemas

clean:
	rm -rf $(VENV) out
