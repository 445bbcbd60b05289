"""The motion configuration files' reader: the shared YAML reader, raising motion's error.

Every error is a ``ConfigError`` whose message names the file and the dotted key
(``config/arm.yaml: arm.max_velocity: ...``).
"""
from __future__ import annotations

from bt_executor.common.config_fields import ConfigFileError, YamlFields


class ConfigError(ConfigFileError):
    """A motion configuration file is missing, unreadable or malformed; the message names file and key."""


class ConfigFields(YamlFields):
    """One mapping of a motion YAML file, read key by key; see ``YamlFields``."""

    error_type = ConfigError
