"""Typed, checked access to the keys of a YAML configuration file.

Every error is a ``ConfigError`` whose message names the file and the dotted key
(``config/arm.yaml: arm.max_velocity: ...``), so a typo in a shipped or user file
is reported where it is, not as a traceback deep inside a planner.
"""
from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import yaml


class ConfigError(ValueError):
    """A configuration file is missing, unreadable or malformed; the message names file and key."""


class ConfigFields:
    """One mapping of a YAML file, read key by key with type and range checks.

    Args:
        path: the file the mapping came from (for messages).
        data: the mapping itself.
        prefix: the dotted key of this mapping inside the file, ``""`` at the top.
    """

    def __init__(self, path: Path, data: Mapping[str, Any], prefix: str = "") -> None:
        self.path = Path(path)
        self._data = data
        self._prefix = prefix

    @classmethod
    def load(cls, path: Path | str) -> ConfigFields:
        """Reads a YAML file whose top level is a mapping.

        Raises:
            ConfigError: the file is missing, unreadable, not YAML or not a mapping.
        """
        path = Path(path)
        try:
            text = path.read_text()
        except FileNotFoundError:
            raise ConfigError(f"{path}: file not found") from None
        except OSError as error:
            raise ConfigError(f"{path}: cannot be read ({error.strerror})") from None
        try:
            data = yaml.safe_load(text)
        except yaml.YAMLError as error:
            mark = getattr(error, "problem_mark", None)
            where = f" at line {mark.line + 1}" if mark is not None else ""
            raise ConfigError(f"{path}: not valid YAML{where}") from None
        if not isinstance(data, Mapping):
            raise ConfigError(f"{path}: expected a mapping of keys at the top level")
        return cls(path, data)

    def key_name(self, key: str) -> str:
        """Returns the dotted name of ``key`` inside the file."""
        return f"{self._prefix}.{key}" if self._prefix else key

    def error(self, key: str, problem: str) -> ConfigError:
        """Returns an error naming the file and ``key`` (for the caller to raise)."""
        return ConfigError(f"{self.path}: {self.key_name(key)}: {problem}")

    def keys(self) -> tuple[str, ...]:
        """Returns this mapping's keys in file order."""
        return tuple(str(key) for key in self._data)

    def reject_unknown(self, allowed: Iterable[str]) -> None:
        """Raises for keys outside ``allowed``: a misspelt key would otherwise be silently ignored."""
        allowed = set(allowed)
        unknown = [str(key) for key in self._data if key not in allowed]
        if unknown:
            where = self._prefix or "the top level"
            raise ConfigError(
                f"{self.path}: unknown key(s) {', '.join(unknown)} in {where}; expected {', '.join(sorted(allowed))}"
            )

    def _value(self, key: str) -> Any:
        if key not in self._data:
            raise self.error(key, "missing")
        return self._data[key]

    def section(self, key: str) -> ConfigFields:
        """Returns the nested mapping under ``key``."""
        value = self._value(key)
        if not isinstance(value, Mapping):
            raise self.error(key, "expected a mapping of keys")
        return ConfigFields(self.path, value, self.key_name(key))

    def string(self, key: str) -> str:
        """Returns a non-empty string."""
        value = self._value(key)
        if not isinstance(value, str) or not value:
            raise self.error(key, f"expected a non-empty name, got {value!r}")
        return value

    def strings(self, key: str) -> tuple[str, ...]:
        """Returns a non-empty list of distinct non-empty strings."""
        value = self._value(key)
        if not isinstance(value, list) or not value or not all(isinstance(v, str) and v for v in value):
            raise self.error(key, f"expected a list of names, got {value!r}")
        if len(set(value)) != len(value):
            raise self.error(key, f"names must be distinct, got {value!r}")
        return tuple(value)

    def boolean(self, key: str) -> bool:
        """Returns a YAML boolean (``true``/``false``)."""
        value = self._value(key)
        if not isinstance(value, bool):
            raise self.error(key, f"expected true or false, got {value!r}")
        return value

    def number(self, key: str, *, positive: bool = False) -> float:
        """Returns a finite number, checked to be > 0 when ``positive``."""
        return self._checked_number(key, self._value(key), positive)

    def numbers(self, key: str, length: int, *, positive: bool = False) -> tuple[float, ...]:
        """Returns a list of exactly ``length`` finite numbers (each > 0 when ``positive``)."""
        value = self._value(key)
        if not isinstance(value, list):
            raise self.error(key, f"expected a list of {length} numbers, got {value!r}")
        if len(value) != length:
            raise self.error(key, f"expected {length} numbers, got {len(value)}")
        return tuple(self._checked_number(f"{key}[{index}]", item, positive) for index, item in enumerate(value))

    def _checked_number(self, key: str, value: Any, positive: bool) -> float:
        # YAML's true/false load as bool, a subclass of int: never a number here.
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise self.error(key, f"expected a finite number, got {value!r}")
        if positive and value <= 0:
            raise self.error(key, f"must be positive, got {value!r}")
        return float(value)
