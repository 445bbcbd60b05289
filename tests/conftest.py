"""Shared pytest configuration: tests mirror the package folders."""
import pytest


def pytest_collection_modifyitems(config, items):
    """Under pytest-xdist's ``--dist loadgroup`` a module's tests share one worker, so
    its module fixtures (a recorded mission, a generated frame suite) are built once;
    the DDS tests, which mostly wait on their robot, spread over every worker."""
    for item in items:
        if item.get_closest_marker("dds") is None:
            item.add_marker(pytest.mark.xdist_group(item.nodeid.split("::")[0]))
