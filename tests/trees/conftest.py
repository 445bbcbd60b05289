"""Tree tests drive the scripted robot of the behaviour tests (tests/behaviours), with
a fresh blackboard for each test and the shipped parameters."""
import sys
from pathlib import Path

import py_trees
import pytest

from bt_executor.behaviours.parameters import load_parameters

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "behaviours"))


@pytest.fixture(autouse=True)
def fresh_blackboard():
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()


@pytest.fixture(scope="session")
def parameters():
    return load_parameters()
