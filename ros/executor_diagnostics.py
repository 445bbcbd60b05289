"""The executor's health on ``/diagnostics``, as ``rqt_robot_monitor`` shows it.

One ``diagnostic_msgs/DiagnosticStatus`` per concern, named ``<node>: <concern>`` as
diagnostic_updater names its tasks, with the figures as key-value pairs:

- ``tick rate``: achieved against configured, and the ticks skipped (overruns); WARN
  when the host fell behind in the last period.
- ``sensors``: each watched topic's age; ERROR when one is silent for the watchdog's
  ``sensor_watchdog_s`` (the mission would end) or never heard from, WARN when older
  than the tree's ``sensor_lost_after_s``.
- ``arm controllers``: whether the arm's trajectory topic has a subscriber and the
  gripper's action server answers; ERROR when either is not seen.
- ``mission``: what runs, and the last error; WARN after a mission that failed.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Optional

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue

# Below this share of the configured rate, the host is not keeping up.
_RATE_SHARE_OK = 0.9


@dataclass(frozen=True)
class ExecutorHealth:
    """What the node measured over its last diagnostics period.

    Args:
        mission: what the node does, e.g. ``"idle"``, ``"waiting for sensors"``, ``"running pink->3, ..."``.
        ticking: whether the tree was ticked in the period.
        configured_rate_hz: the tick rate asked for.
        achieved_rate_hz: ticks made per second of the node's clock in the period.
        overruns: ticks skipped since the mission started.
        overruns_in_period: ticks skipped in the period.
        sensor_ages_s: each sensor topic's age in wall seconds (``None``: never heard from).
        silent_after_s: the watchdog's limit (ERROR).
        stale_after_s: the tree's staleness limit (WARN).
        controllers: each arm controller's name (topic or action) to whether it is seen.
        last_error: why the last mission failed; empty when it did not.
    """

    mission: str
    ticking: bool
    configured_rate_hz: float
    achieved_rate_hz: float
    overruns: int
    overruns_in_period: int
    sensor_ages_s: Mapping[str, Optional[float]]
    silent_after_s: float
    stale_after_s: float
    controllers: Mapping[str, bool]
    last_error: str


def _status(level: bytes, node: str, concern: str, message: str, hardware_id: str,
            values: Mapping[str, object]) -> DiagnosticStatus:
    return DiagnosticStatus(level=level, name=f"{node}: {concern}", message=message, hardware_id=hardware_id,
                            values=[KeyValue(key=key, value=str(value)) for key, value in values.items()])


def tick_rate_status(health: ExecutorHealth, node: str, hardware_id: str) -> DiagnosticStatus:
    """OK while the tree keeps its rate (or is not ticking), WARN when it fell behind in the period."""
    values = {"configured (Hz)": f"{health.configured_rate_hz:g}", "achieved (Hz)": f"{health.achieved_rate_hz:.1f}",
              "overruns (ticks skipped)": health.overruns, "overruns in the last period": health.overruns_in_period}
    if not health.ticking:
        return _status(DiagnosticStatus.OK, node, "tick rate", f"not ticking: {health.mission}", hardware_id, values)
    if health.overruns_in_period or health.achieved_rate_hz < _RATE_SHARE_OK * health.configured_rate_hz:
        return _status(DiagnosticStatus.WARN, node, "tick rate",
                       f"fell behind: {health.achieved_rate_hz:.1f} of {health.configured_rate_hz:g} Hz, "
                       f"{health.overruns_in_period} ticks skipped", hardware_id, values)
    return _status(DiagnosticStatus.OK, node, "tick rate", f"{health.achieved_rate_hz:.1f} Hz", hardware_id, values)


def sensors_status(health: ExecutorHealth, node: str, hardware_id: str) -> DiagnosticStatus:
    """ERROR naming the silent sensors, WARN naming the stale ones, else OK."""
    ages = health.sensor_ages_s
    values = {f"age of {name} (s)": "never heard from" if age is None else f"{age:.2f}" for name, age in ages.items()}
    silent = [name for name, age in ages.items() if age is None or age > health.silent_after_s]
    if silent:
        return _status(DiagnosticStatus.ERROR, node, "sensors", f"silent: {', '.join(silent)}", hardware_id, values)
    stale = [name for name, age in ages.items() if age is not None and age > health.stale_after_s]
    if stale:
        return _status(DiagnosticStatus.WARN, node, "sensors", f"stale: {', '.join(stale)}", hardware_id, values)
    return _status(DiagnosticStatus.OK, node, "sensors", "every sensor is heard from", hardware_id, values)


def controllers_status(health: ExecutorHealth, node: str, hardware_id: str) -> DiagnosticStatus:
    """ERROR naming the arm controllers not seen, else OK."""
    values = {name: "seen" if seen else "not seen" for name, seen in health.controllers.items()}
    missing = [name for name, seen in health.controllers.items() if not seen]
    if missing:
        return _status(DiagnosticStatus.ERROR, node, "arm controllers", f"not seen: {', '.join(missing)}",
                       hardware_id, values)
    return _status(DiagnosticStatus.OK, node, "arm controllers", "arm and gripper controllers seen", hardware_id,
                   values)


def mission_status(health: ExecutorHealth, node: str, hardware_id: str) -> DiagnosticStatus:
    """WARN after a failed mission, naming why; else OK with what the node does."""
    values = {"mission": health.mission, "last error": health.last_error or "none"}
    if health.last_error:
        return _status(DiagnosticStatus.WARN, node, "mission", f"last mission failed: {health.last_error}",
                       hardware_id, values)
    return _status(DiagnosticStatus.OK, node, "mission", health.mission, hardware_id, values)


def diagnostic_statuses(health: ExecutorHealth, node: str, hardware_id: str) -> list[DiagnosticStatus]:
    """Every concern's status, in the order above.

    Args:
        health: what the node measured.
        node: the node's name, which starts each status's name.
        hardware_id: the robot the node drives (its namespace).
    """
    return [check(health, node, hardware_id)
            for check in (tick_rate_status, sensors_status, controllers_status, mission_status)]
