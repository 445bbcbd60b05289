"""Behaviour tests: a fresh blackboard for each test, the shipped parameters once."""
import py_trees
import pytest

from bt_executor.behaviours.parameters import load_parameters


@pytest.fixture(autouse=True)
def fresh_blackboard():
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()


@pytest.fixture(scope="session")
def parameters():
    return load_parameters()
