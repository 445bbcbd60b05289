"""Fixtures of the behaviour and tree tests; each folder's conftest imports them, so
they apply there alone."""
from dataclasses import replace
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


@pytest.fixture(scope="session")
def parameters_without_arena_search(parameters: Parameters) -> Parameters:
    """Returns the shipped parameters with no arena search (``search.arena_spots`` 0): the
    scripted robot's walls stay ``wall_range`` off wherever it drives, so in a test of
    what follows a failed find an arena search would only wander off."""
    search = replace(parameters.mission.search, arena_spots=0)
    return replace(parameters, mission=replace(parameters.mission, search=search))
