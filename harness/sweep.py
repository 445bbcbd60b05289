"""A parameter sweep: the same campaign for each combination of configuration values.

``--set mission.approach_tag.cruise_speed=0.20,0.25,0.30`` names a key as
``<file stem>.<dotted key>`` of the ``config/`` files and the values to try; several
``--set`` give the product of their values. Each combination's configuration is the
shipped one with those keys set, checked by the same loaders a mission uses before any
mission runs, and shipped to the workers by value.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any

from bt_executor.common.config_bundle import ConfigBundle, parse_value
from bt_executor.mission.parameters import load_parameters
from bt_executor.sim.config import SimConfig, load_randomized_ranges


class SweepError(ValueError):
    """A ``--set`` that cannot be read, names no key, or gives a value the loaders refuse."""


@dataclass(frozen=True)
class Sweep:
    """The swept keys and, for each, its values in the order given.

    Args:
        keys: ``<file stem>.<dotted key>`` names.
        values: one tuple of values per key.
    """

    keys: tuple[str, ...] = ()
    values: tuple[tuple[Any, ...], ...] = ()

    def combinations(self) -> list[dict[str, Any]]:
        """Returns every combination of the values, the last key varying fastest
        (one empty combination when nothing is swept)."""
        return [dict(zip(self.keys, chosen)) for chosen in itertools.product(*self.values)]


def parse_sets(texts: list[str]) -> Sweep:
    """Reads ``--set KEY=V1,V2,...`` options (values as YAML reads them).

    Raises:
        SweepError: no ``=``, no value, or a key given twice.
    """
    keys, values = [], []
    for text in texts:
        key, equals, listed = text.partition("=")
        key = key.strip()
        chosen = tuple(parse_value(part.strip()) for part in listed.split(",") if part.strip())
        if not equals or not key or not chosen:
            raise SweepError(f"--set {text}: expected KEY=VALUE[,VALUE...], e.g. "
                             f"mission.approach_tag.cruise_speed=0.20,0.25")
        if key in keys:
            raise SweepError(f"--set {key} is given twice: list its values in one --set")
        keys.append(key)
        values.append(chosen)
    return Sweep(keys=tuple(keys), values=tuple(values))


def configured(shipped: ConfigBundle, settings: dict[str, Any]) -> ConfigBundle:
    """Returns the bundle with ``settings`` applied, checked by the mission's and the
    simulator's loaders.

    Raises:
        SweepError: a key names no value, or a loader refuses a value (its message, with
            the file named as in ``config/``).
    """
    bundle = shipped
    for key, value in settings.items():
        try:
            bundle = bundle.with_setting(key, value)
        except ValueError as error:
            raise SweepError(f"--set {error}") from None
    with bundle.in_use() as folder:
        try:
            load_parameters()
            SimConfig.load()
            load_randomized_ranges()
        except ValueError as error:
            shown = ", ".join(f"{key}={value}" for key, value in settings.items())
            # The files were extracted into a temporary folder: name them as the user knows them.
            raise SweepError(f"--set {shown}: {str(error).replace(str(folder), 'config')}") from None
    return bundle
