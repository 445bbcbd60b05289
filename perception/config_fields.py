"""The perception YAML file's reader: the shared YAML reader, raising perception's error.

Every problem is a ``PerceptionConfigError`` whose message names the file and the
dotted key (``config/perception.yaml: colours.pink.hue: ...``), so a typo is
reported where it is, not as a traceback inside OpenCV.
"""
from __future__ import annotations

from bt_executor.common.config_fields import ConfigFileError, YamlFields


class PerceptionConfigError(ConfigFileError):
    """A perception configuration file is missing, unreadable or malformed."""


class Fields(YamlFields):
    """One mapping of a perception YAML file, read key by key; see ``YamlFields``."""

    error_type = PerceptionConfigError
