"""Typed, checked access to the keys of a YAML configuration file.

One reader serves the motion, perception and simulator configurations. Each package
subclasses :class:`YamlFields` with its own exception type and :class:`Wording`, so its
callers keep catching the error they know and its messages keep the words its tests and
users match (``config/arm.yaml: arm.max_velocity: ...``). Every message names the file
and the dotted key, so a typo is reported where it is, not as a traceback deep inside a
planner, OpenCV or the simulator.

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


@dataclass(frozen=True, kw_only=True)
class Wording:
    """The phrases of one package's messages, as ``str.format`` templates.

    The defaults are the phrases the motion and perception readers share or that only
    one of them uses; the two readers word a section that is no mapping and a value that
    is no number (``not_number`` may use {value}) differently, so those have no default.
    """

    not_mapping: str
    not_number: str
    # Stands between the dotted key and the problem: "arm.x: missing" or "arm.x is missing".
    after_key: str = ": "
    # The file as a whole; may use {reason} (why it cannot be read), {at_line}
    # (" at line 4" or "") and {error} (the YAML error).
    file_not_found: str = "file not found"
    unreadable: str = "cannot be read ({reason})"
    # May use {reason} (the decoder's) and {start} (the first bad byte).
    not_text: str = "not UTF-8 text ({reason} at byte {start})"
    not_yaml: str = "not valid YAML{at_line}"
    top_not_mapping: str = "expected a mapping of keys at the top level"
    # One key; may use {value}, the value read.
    missing: str = "missing"
    not_string: str = "expected a non-empty name, got {value!r}"
    not_boolean: str = "expected true or false, got {value!r}"
    not_positive: str = "must be positive, got {value!r}"
    not_integer: str = "expected an integer, got {value!r}"
    # A bound; may use {value}, {minimum} and {maximum}.
    number_too_low: str = "{value} is outside {minimum:g}..{maximum:g}"
    number_too_high: str = "{value} is outside {minimum:g}..{maximum:g}"
    integer_too_low: str = "{value} is outside {minimum}..{maximum}"
    integer_too_high: str = "{value} is outside {minimum}..{maximum}"
    # A list of numbers; may use {value}, {numbers} ("3 numbers" or "numbers"),
    # {length} (wanted) and {count} (found).
    not_list: str = "expected a list of {numbers}, got {value!r}"
    wrong_length: str = "expected {length} numbers, got {count}"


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

    A subclass sets ``error_type`` (the exception every check raises) and ``wording``.

    Args:
        path: the file the mapping came from (for messages).
        data: the mapping itself.
        prefix: the dotted key of this mapping inside the file, ``""`` at the top.
    """

    error_type: ClassVar[type[ValueError]]
    wording: ClassVar[Wording]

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
        words = cls.wording
        try:
            text = read_input_text(path)
        except FileNotFoundError as error:
            raise cls.error_type(f"{path}: {words.file_not_found.format(reason=error.strerror)}") from None
        except UnicodeDecodeError as error:
            raise cls.error_type(f"{path}: {words.not_text.format(reason=error.reason, start=error.start)}") from None
        except OSError as error:
            raise cls.error_type(f"{path}: {words.unreadable.format(reason=error.strerror)}") from None
        try:
            data = load_yaml(text)
        except yaml.YAMLError as error:
            mark = getattr(error, "problem_mark", None)
            at_line = f" at line {mark.line + 1}" if mark is not None else ""
            raise cls.error_type(f"{path}: {words.not_yaml.format(at_line=at_line, error=error)}") from None
        if not isinstance(data, Mapping):
            raise cls.error_type(f"{path}: {words.top_not_mapping}")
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
        return self.error_type(f"{self.path}: {self.key_name(key)}{self.wording.after_key}{problem}")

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
            raise self.error(key, self.wording.missing)
        return self._data[key]

    def section(self, key: str) -> Self:
        """Returns the nested mapping under ``key``.

        Raises:
            error_type: ``key`` is missing or not a mapping.
        """
        value = self.value(key)
        if not isinstance(value, Mapping):
            raise self.error(key, self.wording.not_mapping)
        return type(self)(self.path, value, self.key_name(key))

    def string(self, key: str) -> str:
        """Returns a non-empty string.

        Raises:
            error_type: ``key`` is missing or not a non-empty string.
        """
        value = self.value(key)
        if not isinstance(value, str) or not value:
            raise self.error(key, self.wording.not_string.format(value=value))
        return value

    def boolean(self, key: str) -> bool:
        """Returns a YAML boolean (``true``/``false``).

        Raises:
            error_type: ``key`` is missing or not a boolean.
        """
        value = self.value(key)
        if not isinstance(value, bool):
            raise self.error(key, self.wording.not_boolean.format(value=value))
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
        words = self.wording
        # YAML's true/false load as bool, a subclass of int: never a number here.
        if isinstance(value, bool) or not isinstance(value, int if bounds.whole else (int, float)):
            raise self.error(key, (words.not_integer if bounds.whole else words.not_number).format(value=value)
                             + text_number_hint(value))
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
        words = self.wording
        wanted = f"{length} numbers" if length is not None else "numbers"
        if not isinstance(value, list):
            raise self.error(key, words.not_list.format(value=value, numbers=wanted))
        if length is not None and len(value) != length:
            raise self.error(
                key, words.wrong_length.format(value=value, numbers=wanted, length=length, count=len(value))
            )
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
        words = self.wording
        # YAML's true/false load as bool, a subclass of int: never an integer here.
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(key, words.not_integer.format(value=value))
        if value < minimum:
            raise self.error(key, words.integer_too_low.format(value=value, minimum=minimum, maximum=maximum))
        if value > maximum:
            raise self.error(key, words.integer_too_high.format(value=value, minimum=minimum, maximum=maximum))
        return value

    def _checked_number(self, key: str, value: Any, minimum: float, maximum: float, positive: bool) -> float:
        words = self.wording
        # YAML's true/false load as bool, a subclass of int: never a number here.
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise self.error(key, words.not_number.format(value=value) + text_number_hint(value))
        if positive and value <= 0:
            raise self.error(key, words.not_positive.format(value=value))
        if value < minimum:
            raise self.error(key, words.number_too_low.format(value=value, minimum=minimum, maximum=maximum))
        if value > maximum:
            raise self.error(key, words.number_too_high.format(value=value, minimum=minimum, maximum=maximum))
        return float(value)
