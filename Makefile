# The two commands a newcomer needs: `make demo` and `make test`.
VENV := .venv
PY := $(VENV)/bin/python
DEMO_OUT ?= demo_output

.PHONY: setup demo test test-fast bench clean

setup:
	@bash tools/setup_env.sh

demo: setup
	@$(PY) tools/demo.py --out $(DEMO_OUT)

# The whole suite on the venv (py_trees 2.6, OpenCV 4.7+), then the tree tests on
# py_trees 2.4 and the perception tests on OpenCV 4.6, what a stock Jazzy robot has.
# Four workers on any machine: tests sharing a module fixture stay together
# (tests/conftest.py); pytest-xdist hands out the groups with the most tests first,
# then the single tests, the long ones first among them; and a DDS mission, run at
# the robot's own speed, mostly waits, so while one runs the other workers go on
# with the tests that need the processor. The 15 slowest tests are listed at the
# end, to see where the time goes.
XDIST := -n 4 --dist loadgroup
# The py_trees 2.4 and OpenCV 4.6 runs wait on nothing: every test keeps a core busy,
# so one worker per core finishes them as soon as four do, and each worker fewer is
# one start-up (imports and collection) fewer. On 2 cores, at a load of about 10,
# -n 2 took 83 + 29 CPU s (84 + 30 s wall), -n 4 95 + 32 to 41 CPU s.
OLD_LIBRARIES_XDIST := -n $(shell nproc) --dist loadgroup
test: setup
	@$(PY) -m pytest -q $(XDIST) --durations=15 tests
	@bash tools/test_py_trees24.sh $(OLD_LIBRARIES_XDIST)
	@bash tools/test_opencv46.sh $(OLD_LIBRARIES_XDIST)

# While developing: everything that starts no DDS nodes or processes, builds no
# workspace and runs no whole mission.
test-fast: setup
	@$(PY) -m pytest -q $(XDIST) -m "not dds and not build and not slow" tests

bench: setup
	@for b in bench/bench_*.py; do echo "== $$b"; $(PY) $$b || exit 1; done

clean:
	rm -rf build install log $(VENV) $(DEMO_OUT)
