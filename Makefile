# The two commands a newcomer needs: `make demo` and `make test`.
VENV := .venv
PY := $(VENV)/bin/python
DEMO_OUT ?= demo_output

.PHONY: setup demo test bench clean

setup:
	@bash tools/setup_env.sh

demo: setup
	@$(PY) tools/demo.py --out $(DEMO_OUT)

test: setup
	@$(PY) -m pytest -q tests

bench: setup
	@for b in bench/bench_*.py; do echo "== $$b"; $(PY) $$b || exit 1; done

clean:
	rm -rf build install log $(VENV) $(DEMO_OUT)
