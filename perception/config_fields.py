"""Checked reading of the perception YAML file and atomic writing of files.

Every problem is a ``PerceptionConfigError`` whose message names the file and the
dotted key (``config/perception.yaml: colours.pink.hue: ...``), so a typo is
reported where it is, not as a traceback inside OpenCV.
"""
from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import yaml


class PerceptionConfigError(ValueError):
    """A perception configuration file is missing, unreadable or malformed."""


def read_yaml_mapping(path: Path | str) -> dict[str, Any]:
    """Reads a YAML file whose top level is a mapping.

    Args:
        path: the file to read.

    Returns:
        The parsed mapping.

    Raises:
        PerceptionConfigError: the file is missing, unreadable, not YAML or not a mapping.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise PerceptionConfigError(f"{path}: file not found") from None
    except (OSError, UnicodeDecodeError) as error:
        reason = getattr(error, "strerror", None) or str(error)
        raise PerceptionConfigError(f"{path}: cannot be read ({reason})") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        raise PerceptionConfigError(f"{path}: not valid YAML{where}") from None
    if not isinstance(data, Mapping):
        raise PerceptionConfigError(f"{path}: expected a mapping of keys at the top level")
    return dict(data)


class Fields:
    """One mapping of a YAML file, read key by key with type and range checks.

    Args:
        path: the file the mapping came from (for messages).
        data: the mapping itself.
        prefix: the dotted key of this mapping inside the file, ``""`` at the top.
    """

    def __init__(self, path: Path | str, data: Mapping[str, Any], prefix: str = "") -> None:
        self.path = Path(path)
        self._data = data
        self._prefix = prefix

    def name(self, key: str) -> str:
        """Returns the dotted name of ``key`` inside the file."""
        return f"{self._prefix}.{key}" if self._prefix else key

    def error(self, key: str, problem: str) -> PerceptionConfigError:
        """Returns an error naming the file and ``key``, for the caller to raise."""
        return PerceptionConfigError(f"{self.path}: {self.name(key)}: {problem}")

    def keys(self) -> tuple[str, ...]:
        """Returns the keys of this mapping in file order."""
        return tuple(str(key) for key in self._data)

    def reject_unknown(self, allowed: Iterable[str], what: str = "key") -> None:
        """Raises for keys outside ``allowed``; a misspelt key would otherwise be ignored."""
        allowed = tuple(allowed)
        unknown = [str(key) for key in self._data if key not in allowed]
        if unknown:
            where = self._prefix or "the top level"
            raise PerceptionConfigError(
                f"{self.path}: unknown {what} {', '.join(unknown)} in {where}; expected {', '.join(allowed)}"
            )

    def _value(self, key: str) -> Any:
        if key not in self._data:
            raise self.error(key, "missing")
        return self._data[key]

    def section(self, key: str) -> Fields:
        """Returns the nested mapping under ``key``."""
        value = self._value(key)
        if not isinstance(value, Mapping):
            raise self.error(key, "expected a mapping")
        return Fields(self.path, value, self.name(key))

    def number(self, key: str, low: float = -math.inf, high: float = math.inf) -> float:
        """Returns a finite number in ``[low, high]``."""
        value = self._value(key)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise self.error(key, f"expected a number, got {value!r}")
        if not low <= value <= high:
            raise self.error(key, f"{value} is outside {low:g}..{high:g}")
        return float(value)

    def integer(self, key: str, low: int, high: int) -> int:
        """Returns an integer in ``[low, high]``."""
        value = self._value(key)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(key, f"expected an integer, got {value!r}")
        if not low <= value <= high:
            raise self.error(key, f"{value} is outside {low}..{high}")
        return value

    def integer_pair(self, key: str, low: int, high: int) -> tuple[int, int]:
        """Returns ``[a, b]`` as a tuple of two integers, each in ``[low, high]``."""
        value = self._value(key)
        if not isinstance(value, (list, tuple)) or len(value) != 2:
            raise self.error(key, f"expected a pair [low, high], got {value!r}")
        pair = []
        for item in value:
            if isinstance(item, bool) or not isinstance(item, int):
                raise self.error(key, f"expected integers, got {item!r}")
            if not low <= item <= high:
                raise self.error(key, f"{item} is outside {low}..{high}")
            pair.append(item)
        return pair[0], pair[1]

    def integer_list(self, key: str, low: int, high: int) -> tuple[int, ...]:
        """Returns a non-empty list of integers, each in ``[low, high]``."""
        value = self._value(key)
        if not isinstance(value, (list, tuple)) or not value:
            raise self.error(key, f"expected a non-empty list, got {value!r}")
        for item in value:
            if isinstance(item, bool) or not isinstance(item, int) or not low <= item <= high:
                raise self.error(key, f"expected integers in {low}..{high}, got {item!r}")
        return tuple(value)
