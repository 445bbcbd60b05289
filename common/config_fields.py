"""Typed, checked access to the keys of a YAML configuration file.

One reader, with one set of words, serves every configuration file: the tree's, the
arm's, perception's, the robot geometry's and the simulator's. Each package subclasses
:class:`YamlFields` only to raise its own subclass of :class:`ConfigFileError`, so its
callers keep catching the error they know. Every message names the file and the dotted
key (``config/arm.yaml: arm.max_velocity: ...``), so a typo is reported where it is, not
as a traceback deep inside a planner, OpenCV or the simulator.

A number's allowed range is a :class:`Bounds`, declared beside the record field it fills
(:func:`bounded`): the file's reader and a node's ROS parameter of the same value check
it with the same words, and the message states the range.
"""
from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar, Self, get_type_hints

import yaml

from bt_executor.common.input_files import read_input_text


# libyaml's parser when PyYAML was built with it (the wheels are): the same YAML 1.1
# rules, a tenth of the time of the pure-Python one.
_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def load_yaml(text: str) -> Any:
    """Parses YAML text as ``yaml.safe_load`` does."""
    return yaml.load(text, Loader=_LOADER)


def text_number_hint(value: object) -> str:
    """Returns why a number written in a YAML file arrived as text, or "" when it did not.

    PyYAML follows YAML 1.1, where a float with an exponent needs a dot and a signed
    exponent: ``1.0e6`` and ``1e6`` load as strings, ``1.0e+6`` as a number. A message
    saying only "not a number" leaves the user puzzled at a value that plainly is one.
    """
    # A value YAML would read as a number unquoted was quoted on purpose: no hint.
    if not isinstance(value, str) or not _EXPONENT_FORM.fullmatch(value) or not isinstance(yaml.safe_load(value), str):
        return ""
    number = float(value)
    mantissa, exponent = f"{number:e}".split("e")
    mantissa = mantissa.rstrip("0") + ("0" if mantissa.rstrip("0").endswith(".") else "")
    plain = f" or {number!r}" if "e" not in repr(number) else ""
    return f" (YAML 1.1 reads {value} as text: write {mantissa}e{int(exponent):+d}{plain})"


# A number with an exponent, as Python reads one (YAML 1.1 reads some of these as text).
_EXPONENT_FORM = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+")


def check_choice(value: str, choices: tuple[str, ...]) -> str:
    """Returns ``value`` if it is one of ``choices``.

    Raises:
        ValueError: naming the values allowed, for the caller to prefix with the option or key.
    """
    if value not in choices:
        raise ValueError(f"must be one of {', '.join(choices)}, got {value!r}")
    return value


class ConfigFileError(ValueError):
    """A configuration file is missing, unreadable or malformed; the message names the
    file and the dotted key. Each package's own error type derives from it."""


@dataclass(frozen=True, kw_only=True)
class Bounds:
    """The values a number may take: a finite number from ``low`` to ``high``.

    Args:
        low: the lowest value, itself allowed unless ``low_open``.
        high: the highest value allowed.
        low_open: ``low`` itself is refused (``(0, 1]``: positive, at most 1).
        whole: only integers are allowed.
        unit: the unit the message gives after the range (``"m/s"``).
        why: why the range is what it is, for the message (``"the Create 3's limit"``).
    """

    low: float
    high: float
    low_open: bool = False
    whole: bool = False
    unit: str = ""
    why: str = ""

    def describe(self) -> str:
        """Returns the range as a message states it: ``(0, 0.306] m/s (the Create 3's limit)``."""
        def shown(end: float) -> str:
            return str(int(end)) if self.whole else f"{end:g}"
        text = f"{'(' if self.low_open else '['}{shown(self.low)}, {shown(self.high)}]"
        if self.unit:
            text += f" {self.unit}"
        return f"{text} ({self.why})" if self.why else text

    def problem(self, value: float) -> str | None:
        """Returns what is wrong with ``value`` (a number) for a message, ``None`` when it is allowed.

        Non-finite values are refused: NaN passes no comparison and infinity none of the uses.
        """
        allowed = (math.isfinite(value) and (value > self.low if self.low_open else value >= self.low)
                   and value <= self.high and (not self.whole or float(value).is_integer()))
        return None if allowed else f"must be in {self.describe()}, got {value!r}"


_BOUNDS = "bounds"


def bounded(bounds: Bounds) -> Any:
    """Returns a dataclass field declared with its allowed range, for :func:`bounds_of` to find."""
    return dataclasses.field(metadata={_BOUNDS: bounds})


def bounds_of(record_type: type, *path: str) -> Bounds:
    """Returns the range declared for a field of the dataclass ``record_type``.

    Args:
        record_type: the dataclass.
        path: the field's name, after the names of the nested records holding it
            (``"timeouts", "mission_s"``).

    Raises:
        KeyError: the field was declared without a range (a programming error).
    """
    *records, name = path
    for record in records:
        record_type = get_type_hints(record_type)[record]
    return next(field for field in dataclasses.fields(record_type) if field.name == name).metadata[_BOUNDS]


class YamlFields:
    """One mapping of a YAML file, read key by key with type and range checks.

    A subclass may set ``error_type``, the exception every check raises (a subclass of
    :class:`ConfigFileError`).

    Args:
        path: the file the mapping came from (for messages).
        data: the mapping itself.
        prefix: the dotted key of this mapping inside the file, ``""`` at the top.
    """

    error_type: ClassVar[type[ConfigFileError]] = ConfigFileError

    def __init__(self, path: Path | str, data: Mapping[str, Any], prefix: str = "") -> None:
        self.path = Path(path)
        self._data = data
        self._prefix = prefix

    @classmethod
    def read_mapping(cls, path: Path | str) -> dict[str, Any]:
        """Reads a YAML file whose top level is a mapping.

        Args:
            path: the file to read.

        Returns:
            The parsed mapping.

        Raises:
            error_type: the file is missing, unreadable, not YAML or not a mapping.
        """
        path = Path(path)
        try:
            text = read_input_text(path)
        except FileNotFoundError:
            raise cls.error_type(f"{path}: file not found") from None
        except UnicodeDecodeError as error:
            raise cls.error_type(f"{path}: not UTF-8 text ({error.reason} at byte {error.start})") from None
        except OSError as error:
            raise cls.error_type(f"{path}: cannot be read ({error.strerror})") from None
        try:
            data = load_yaml(text)
        except yaml.YAMLError as error:
            mark = getattr(error, "problem_mark", None)
            at_line = f" at line {mark.line + 1}" if mark is not None else ""
            raise cls.error_type(f"{path}: not valid YAML{at_line}") from None
        if not isinstance(data, Mapping):
            raise cls.error_type(f"{path}: expected a mapping of keys at the top level")
        return dict(data)

    @classmethod
    def load(cls, path: Path | str) -> Self:
        """Reads a YAML file whose top level is a mapping, for key-by-key access.

        Args:
            path: the file to read.

        Returns:
            The fields of the file's top level.

        Raises:
            error_type: the file is missing, unreadable, not YAML or not a mapping.
        """
        return cls(path, cls.read_mapping(path))

    def key_name(self, key: str) -> str:
        """Returns the dotted name of ``key`` inside the file."""
        return f"{self._prefix}.{key}" if self._prefix else key

    def item_key(self, key: str, index: int) -> str:
        """Returns the name a message gives item ``index`` of the list under ``key``."""
        return f"{key}[{index}]"

    def error(self, key: str, problem: str) -> ValueError:
        """Returns an ``error_type`` naming the file and ``key``, for the caller to raise."""
        return self.error_type(f"{self.path}: {self.key_name(key)}: {problem}")

    def keys(self) -> tuple[str, ...]:
        """Returns this mapping's keys in file order."""
        return tuple(str(key) for key in self._data)

    def reject_unknown(self, allowed: Iterable[str], what: str = "key") -> None:
        """Raises for keys outside ``allowed``: a misspelt key would otherwise be silently ignored.

        Args:
            allowed: the keys this mapping may hold, in the order the message lists them.
            what: what a key is, for the message (``"colour"``, ``"section"``).

        Raises:
            error_type: the mapping holds a key outside ``allowed``.
        """
        allowed = tuple(allowed)
        unknown = [str(key) for key in self._data if key not in allowed]
        if unknown:
            where = self._prefix or "the top level"
            raise self.error_type(
                f"{self.path}: unknown {what} {', '.join(unknown)} in {where}; expected {', '.join(allowed)}"
            )

    def value(self, key: str) -> Any:
        """Returns the unchecked value under ``key``.

        Raises:
            error_type: ``key`` is missing.
        """
        if key not in self._data:
            raise self.error(key, "missing")
        return self._data[key]

    def section(self, key: str) -> Self:
        """Returns the nested mapping under ``key``.

        Raises:
            error_type: ``key`` is missing or not a mapping.
        """
        value = self.value(key)
        if not isinstance(value, Mapping):
            raise self.error(key, "expected a mapping of keys")
        return type(self)(self.path, value, self.key_name(key))

    def string(self, key: str) -> str:
        """Returns a non-empty string.

        Raises:
            error_type: ``key`` is missing or not a non-empty string.
        """
        value = self.value(key)
        if not isinstance(value, str) or not value:
            raise self.error(key, f"expected a non-empty name, got {value!r}")
        return value

    def boolean(self, key: str) -> bool:
        """Returns a YAML boolean (``true``/``false``).

        Raises:
            error_type: ``key`` is missing or not a boolean.
        """
        value = self.value(key)
        if not isinstance(value, bool):
            raise self.error(key, f"expected true or false, got {value!r}")
        return value

    def number(self, key: str, minimum: float = -math.inf, maximum: float = math.inf, *,
               positive: bool = False) -> float:
        """Returns a finite number in ``[minimum, maximum]``, checked to be > 0 when ``positive``.

        Raises:
            error_type: ``key`` is missing, not a finite number or out of bounds.
        """
        return self._checked_number(key, self.value(key), minimum, maximum, positive)

    def bounded(self, key: str, bounds: Bounds) -> float | int:
        """Returns a number (an integer when ``bounds.whole``) within ``bounds``.

        Raises:
            error_type: ``key`` is missing, of the wrong type or outside ``bounds``.
        """
        value = self.value(key)
        # YAML's true/false load as bool, a subclass of int: never a number here.
        if isinstance(value, bool) or not isinstance(value, int if bounds.whole else (int, float)):
            expected = "an integer" if bounds.whole else "a finite number"
            raise self.error(key, f"expected {expected}, got {value!r}{text_number_hint(value)}")
        problem = bounds.problem(value)
        if problem is not None:
            raise self.error(key, problem)
        return value if bounds.whole else float(value)

    def numbers(self, key: str, length: int | None = None, *, positive: bool = False) -> tuple[float, ...]:
        """Returns a list of finite numbers (each > 0 when ``positive``).

        Args:
            key: the key of the list.
            length: how many numbers the list must hold; ``None`` for any number.
            positive: whether each number must be > 0.

        Returns:
            The numbers, as floats.

        Raises:
            error_type: ``key`` is missing, not a list, of the wrong length or holds a bad number.
        """
        value = self.value(key)
        wanted = f"{length} numbers" if length is not None else "numbers"
        if not isinstance(value, list):
            raise self.error(key, f"expected a list of {wanted}, got {value!r}")
        if length is not None and len(value) != length:
            raise self.error(key, f"expected {length} numbers, got {len(value)}")
        return tuple(
            self._checked_number(self.item_key(key, index), item, -math.inf, math.inf, positive)
            for index, item in enumerate(value)
        )

    def integer(self, key: str, minimum: float = -math.inf, maximum: float = math.inf) -> int:
        """Returns an integer in ``[minimum, maximum]``.

        Raises:
            error_type: ``key`` is missing, not an integer or out of bounds.
        """
        value = self.value(key)
        # YAML's true/false load as bool, a subclass of int: never an integer here.
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(key, f"expected an integer, got {value!r}")
        if not minimum <= value <= maximum:
            raise self.error(key, f"{value} is outside {minimum}..{maximum}")
        return value

    def _checked_number(self, key: str, value: Any, minimum: float, maximum: float, positive: bool) -> float:
        # YAML's true/false load as bool, a subclass of int: never a number here.
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise self.error(key, f"expected a finite number, got {value!r}{text_number_hint(value)}")
        if positive and value <= 0:
            raise self.error(key, f"must be positive, got {value!r}")
        if not minimum <= value <= maximum:
            raise self.error(key, f"{value} is outside {minimum:g}..{maximum:g}")
        return float(value)

    def strings(self, key: str) -> tuple[str, ...]:
        """Returns a non-empty list of distinct non-empty strings.

        Raises:
            error_type: ``key`` is missing, not such a list or holds a name twice.
        """
        value = self.value(key)
        if not isinstance(value, list) or not value or not all(isinstance(v, str) and v for v in value):
            raise self.error(key, f"expected a list of names, got {value!r}")
        if len(set(value)) != len(value):
            raise self.error(key, f"names must be distinct, got {value!r}")
        return tuple(value)

    def integer_pair(self, key: str, low: int, high: int) -> tuple[int, int]:
        """Returns ``[a, b]`` as a tuple of two integers, each in ``[low, high]``.

        Raises:
            error_type: ``key`` is missing, not a pair or holds a bad integer.
        """
        value = self.value(key)
        if not isinstance(value, (list, tuple)) or len(value) != 2:
            raise self.error(key, f"expected a pair [low, high], got {value!r}")
        first, second = self._integers(key, value, low, high)
        return first, second

    def integer_list(self, key: str, low: int, high: int) -> tuple[int, ...]:
        """Returns a non-empty list of integers, each in ``[low, high]``.

        Raises:
            error_type: ``key`` is missing, not a non-empty list or holds a bad integer.
        """
        value = self.value(key)
        if not isinstance(value, (list, tuple)) or not value:
            raise self.error(key, f"expected a non-empty list, got {value!r}")
        return self._integers(key, value, low, high)

    def probability(self, key: str) -> float:
        """Returns a number in ``[0, 1]``.

        Raises:
            error_type: ``key`` is missing, not a number or outside ``[0, 1]``.
        """
        return self.number(key, minimum=0.0, maximum=1.0)

    def range(self, key: str, *, minimum: float | None = None) -> tuple[float, float]:
        """Returns ``[low, high]`` with ``low <= high`` (and ``low >= minimum`` when given).

        Raises:
            error_type: ``key`` is missing or not such a pair.
        """
        low, high = self.numbers(key, 2)
        if low > high or (minimum is not None and low < minimum):
            bound = f" and at least {minimum}" if minimum is not None else ""
            raise self.error(key, f"must be [low, high] with low <= high{bound}, got {[low, high]!r}")
        return (low, high)

    def colour(self, key: str) -> tuple[int, int, int]:
        """Returns a BGR triple of integers 0..255.

        Raises:
            error_type: ``key`` is missing or not such a triple.
        """
        value = self.value(key)
        if (not isinstance(value, list) or len(value) != 3
                or not all(isinstance(c, int) and not isinstance(c, bool) and 0 <= c <= 255 for c in value)):
            raise self.error(key, f"expected a BGR triple of integers 0..255, got {value!r}")
        return (value[0], value[1], value[2])

    def _integers(self, key: str, items: list | tuple, low: int, high: int) -> tuple[int, ...]:
        for item in items:
            if isinstance(item, bool) or not isinstance(item, int):
                raise self.error(key, f"expected integers, got {item!r}")
            if not low <= item <= high:
                raise self.error(key, f"{item} is outside {low}..{high}")
        return tuple(items)
