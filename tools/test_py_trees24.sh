#!/usr/bin/env bash
# Runs the behaviour and tree tests against py_trees 2.4 (what a stock ROS 2 Jazzy
# robot has from apt), next to the venv's py_trees 2.6, so the tree only uses API
# both have. Installs 2.4 into its own folder once; later runs reuse it.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
venv="$root/.venv"
target="$venv/py_trees24"
version="2.4.0"

if ! PYTHONPATH="$target" "$venv/bin/python" -c "import sys, py_trees.version as v; sys.exit(v.__version__ != '$version')" \
     2>/dev/null; then
  echo "test_py_trees24: installing py_trees $version into $target"
  "$venv/bin/pip" install --quiet --disable-pip-version-check --target "$target" --no-deps --upgrade \
    "py_trees==$version" 2>&1 | grep -v "^WARNING: Location '" || true
  PYTHONPATH="$target" "$venv/bin/python" -c "import sys, py_trees.version as v; sys.exit(v.__version__ != '$version')" \
    || { echo "test_py_trees24: py_trees $version did not install into $target" >&2; exit 1; }
fi

cd "$root"
EXPECTED_PY_TREES_VERSION="$version" PYTHONPATH="$target" \
  "$venv/bin/python" -m pytest -q tests/behaviours tests/trees "$@"
