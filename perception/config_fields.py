"""The perception YAML file's reader: the shared YAML reader with perception's error and words.

Every problem is a ``PerceptionConfigError`` whose message names the file and the
dotted key (``config/perception.yaml: colours.pink.hue: ...``), so a typo is
reported where it is, not as a traceback inside OpenCV.
"""
from __future__ import annotations

from bt_executor.common.config_fields import Wording, YamlFields


class PerceptionConfigError(ValueError):
    """A perception configuration file is missing, unreadable or malformed."""


class Fields(YamlFields):
    """One mapping of a perception YAML file, read key by key; see ``YamlFields``."""

    error_type = PerceptionConfigError
    wording = Wording(not_mapping="expected a mapping", not_number="expected a number, got {value!r}")

    def integer_pair(self, key: str, low: int, high: int) -> tuple[int, int]:
        """Returns ``[a, b]`` as a tuple of two integers, each in ``[low, high]``.

        Raises:
            PerceptionConfigError: ``key`` is missing, not a pair or holds a bad integer.
        """
        value = self.value(key)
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
        """Returns a non-empty list of integers, each in ``[low, high]``.

        Raises:
            PerceptionConfigError: ``key`` is missing, not a non-empty list or holds a bad integer.
        """
        value = self.value(key)
        if not isinstance(value, (list, tuple)) or not value:
            raise self.error(key, f"expected a non-empty list, got {value!r}")
        for item in value:
            if isinstance(item, bool) or not isinstance(item, int) or not low <= item <= high:
                raise self.error(key, f"expected integers in {low}..{high}, got {item!r}")
        return tuple(value)
