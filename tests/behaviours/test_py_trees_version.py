"""The tree is tested with the py_trees of a stock Jazzy robot (2.4, from apt) and of
PyPI (2.6): tools/test_py_trees24.sh names the version it installed, and this test
proves the run used it."""
import os

import py_trees.version


def test_the_py_trees_in_use_is_the_one_asked_for():
    expected = os.environ.get("EXPECTED_PY_TREES_VERSION")
    version = py_trees.version.__version__
    if expected:
        assert version == expected
    else:
        assert version.split(".")[:2] in (["2", "4"], ["2", "6"])
