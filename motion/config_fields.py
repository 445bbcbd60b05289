"""The motion configuration files' reader: the shared YAML reader with motion's error and words.

Every error is a ``ConfigError`` whose message names the file and the dotted key
(``config/arm.yaml: arm.max_velocity: ...``).
"""
from __future__ import annotations

from collections.abc import Iterable

from bt_executor.common.config_fields import Wording, YamlFields


class ConfigError(ValueError):
    """A configuration file is missing, unreadable or malformed; the message names file and key."""


class ConfigFields(YamlFields):
    """One mapping of a motion YAML file, read key by key; see ``YamlFields``."""

    error_type = ConfigError
    wording = Wording(not_mapping="expected a mapping of keys", not_number="expected a finite number, got {value!r}")

    def reject_unknown(self, allowed: Iterable[str], what: str = "key(s)") -> None:
        """Raises for keys outside ``allowed``, listing the allowed keys sorted.

        Raises:
            ConfigError: the mapping holds a key outside ``allowed``.
        """
        super().reject_unknown(sorted(set(allowed)), what)

    def strings(self, key: str) -> tuple[str, ...]:
        """Returns a non-empty list of distinct non-empty strings.

        Raises:
            ConfigError: ``key`` is missing, not such a list or holds a name twice.
        """
        value = self.value(key)
        if not isinstance(value, list) or not value or not all(isinstance(v, str) and v for v in value):
            raise self.error(key, f"expected a list of names, got {value!r}")
        if len(set(value)) != len(value):
            raise self.error(key, f"names must be distinct, got {value!r}")
        return tuple(value)
