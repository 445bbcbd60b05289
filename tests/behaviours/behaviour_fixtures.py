"""Fixtures of the behaviour and tree tests; each folder's conftest imports them, so
they apply there alone."""
from typing import Iterator

import py_trees
import pytest

from bt_executor.mission.parameters import Parameters, load_parameters


@pytest.fixture(autouse=True)
def fresh_blackboard() -> Iterator[None]:
    """Clears py_trees' blackboard before and after each test.

    Yields:
        Nothing; the test runs in between.
    """
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()


@pytest.fixture(scope="session")
def parameters() -> Parameters:
    """Returns the shipped parameters, read from their four files once per session rather than per test."""
    return load_parameters()
