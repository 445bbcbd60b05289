"""Fixtures for the perception tests: the shipped configuration, as read and as text."""
from __future__ import annotations

import pytest

from bt_executor.common.paths import config_file
from bt_executor.perception.perception_config import PerceptionConfig, load_perception_config


@pytest.fixture(scope="session")
def perception_config() -> PerceptionConfig:
    """The shipped ``config/perception.yaml``."""
    return load_perception_config(config_file("perception.yaml"))


@pytest.fixture(scope="session")
def shipped_yaml_text() -> str:
    """The text of the shipped perception YAML, to derive broken copies from."""
    return config_file("perception.yaml").read_text(encoding="utf-8")
