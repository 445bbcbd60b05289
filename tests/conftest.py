"""Shared pytest configuration: tests mirror the package folders."""
import pytest

# Tests that take a minute or more of wall time each: started first, they run beside
# the many short ones instead of after them, which would leave one worker busy at the end.
_LONG_MARKERS = ("dds", "build", "slow")


def _shares_a_module_fixture(item: pytest.Item) -> bool:
    definitions = getattr(item, "_fixtureinfo", None)
    if definitions is None:
        return False
    return any(fixture.scope in ("module", "class", "package")
               for fixtures in definitions.name2fixturedefs.values() for fixture in fixtures)


def _long(item: pytest.Item) -> bool:
    return any(item.get_closest_marker(marker) for marker in _LONG_MARKERS)


def pytest_collection_modifyitems(config, items):
    """Under pytest-xdist's ``--dist loadgroup`` the tests of a module that share a
    module fixture (a recorded mission, a mission over DDS, a generated frame suite)
    run on one worker, which builds it once: spread over several, each worker would
    run the fixture's mission again. Every other test spreads over every worker. The
    long ones go first here; pytest-xdist then hands out the groups with the most
    tests before the single tests (its ``--loadscope-reorder``, on by default), so
    this order holds among the single tests."""
    for item in items:
        if _shares_a_module_fixture(item):
            item.add_marker(pytest.mark.xdist_group(item.nodeid.split("::")[0]))
    items.sort(key=lambda item: not _long(item))
