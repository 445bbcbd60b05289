"""Campaigns: many randomised missions, and the figures that judge the executor.

Each mission runs in a fresh world from its own seed (seeds ``first_seed`` onward),
in-process, here or spread over ``jobs`` worker processes (or a Ray cluster, see
``ray_backend``); the summary is the same wherever the missions ran, because every
mission is deterministic for its seed and runs on the configuration the campaign
ships with it, by value. Reports stream back as missions finish, in any order.
"""
from __future__ import annotations

import re
import statistics
from collections import Counter
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from bt_executor.common.config_bundle import ConfigBundle
from bt_executor.harness.campaign_errors import MissionCrashed
from bt_executor.harness.local_pool import pool_results

Mission = Callable[[int], dict]
# Runs a mission for every seed and yields each report as its mission finishes.
Backend = Callable[[Mission, list[int]], Iterator[dict]]


@dataclass(frozen=True)
class ShippedMission:
    """Runs one in-process mission for a seed on the configuration it carries
    (picklable: it travels to worker processes and Ray tasks whole).

    Args:
        q_matrix: the trained 64x9 Q-matrix.
        faults: the fault set, as ``FaultSet.parse`` reads it.
        config: every configuration file's contents; the worker's own ``config/`` is not read.
        world: the world kind, ``nominal`` or ``randomized``.
        operator: ``none``, or ``scripted`` for ``ScriptedOperator`` answering (the tree then asks).
    """

    q_matrix: np.ndarray
    faults: str
    config: ConfigBundle
    world: str = "nominal"
    operator: str = "none"

    def __call__(self, seed: int) -> dict:
        from bt_executor.harness.mission_runner import run_mission
        from bt_executor.harness.scripted_operator import ScriptedOperator, asking
        from bt_executor.mission.parameters import load_parameters
        from bt_executor.sim.faults import FaultSet

        with self.config.in_use():
            scripted = self.operator == "scripted"
            report = run_mission(seed, self.q_matrix, FaultSet.parse(self.faults), world=self.world,
                                 parameters=asking(load_parameters()) if scripted else None,
                                 operator=ScriptedOperator if scripted else None).report.as_dict()
        report.pop("tubes", None)
        return report


def in_process_mission(q_matrix: np.ndarray, faults: str, config: Optional[ConfigBundle] = None,
                       world: str = "nominal", operator: str = "none") -> ShippedMission:
    """Returns a mission function for ``run_campaign`` that runs in the embedded simulator,
    on ``config`` (default: the configuration files as they are now), in a ``world`` kind,
    with ``operator`` (``none`` or ``scripted``) answering the tree's requests."""
    return ShippedMission(q_matrix=np.asarray(q_matrix), faults=faults, config=config or ConfigBundle.shipped(),
                          world=world, operator=operator)


def local_backend(jobs: int, retries: int = 2) -> Backend:
    """Returns the backend that runs the missions in this process (``jobs`` 1) or in
    ``jobs`` worker processes, where a mission whose worker died runs again, up to
    ``retries`` times."""
    if jobs < 1:
        raise ValueError(f"jobs must be at least 1, got {jobs}")

    def in_this_process(mission: Mission, seeds: list[int]) -> Iterator[dict]:
        for seed in seeds:
            try:
                report = mission(seed)
            except Exception as error:
                raise MissionCrashed(seed, error) from error
            yield report

    def results(mission: Mission, seeds: list[int]) -> Iterator[dict]:
        if jobs == 1:
            return in_this_process(mission, seeds)
        return pool_results(mission, seeds, jobs, retries)
    return results


def run_campaign(mission: Mission, seeds: Iterable[int], jobs: int = 1,
                 on_result: Optional[Callable[[dict], None]] = None, backend: Optional[Backend] = None,
                 earlier: Iterable[dict] = ()) -> dict:
    """Runs ``mission`` for every seed and summarises the results.

    Args:
        mission: seed -> mission report dict (``success``, ``sim_seconds``, ``recoveries``,
            ``failure_reason``, ``collisions`` ...).
        seeds: the seeds, one mission each.
        jobs: worker processes of the local backend (1 runs in this process).
        on_result: called with each report as its mission finishes.
        backend: where the missions run (default: ``local_backend(jobs)``).
        earlier: reports of missions run before (a resumed campaign), counted in the summary.

    Returns:
        The summary: missions, successes, success_rate, sim seconds per mission (median,
        95th percentile), recoveries by kind, failure reasons by kind, collisions (in all, by seed,
        by kind and the step that ran), failed seeds.
    """
    reports = list(earlier)
    for report in (backend or local_backend(jobs))(mission, list(seeds)):
        reports.append(report)
        if on_result:
            on_result(report)
    return summarise(reports)


def summarise(reports: list[dict]) -> dict:
    """Returns the campaign figures for a list of mission reports (in any order)."""
    reports = sorted(reports, key=lambda r: r.get("seed", 0))
    successes = sum(1 for r in reports if r["success"])
    times = [float(r["sim_seconds"]) for r in reports]
    recoveries = Counter(rec["kind"] for r in reports for rec in r.get("recoveries", []))
    failures = Counter(failure_kind(r["failure_reason"]) for r in reports if not r["success"])
    # Where each collision happened: the kind, and the leaf that ran.
    contacts = Counter(f'{event["kind"]} during {_generic(event["running"])}'
                       for r in reports for event in r.get("collision_events", []))
    return {
        "missions": len(reports),
        "successes": successes,
        "success_rate": successes / len(reports) if reports else 0.0,
        "sim_seconds_median": statistics.median(times) if times else None,
        "sim_seconds_p95": float(np.percentile(times, 95)) if times else None,
        "recoveries_by_kind": dict(sorted(recoveries.items())),
        "failure_reasons_by_kind": dict(sorted(failures.items())),
        "collisions": sum(int(r.get("collisions", 0)) for r in reports),
        "collisions_by_seed": {str(r.get("seed")): int(r["collisions"]) for r in reports if r.get("collisions")},
        "collisions_by_step": dict(sorted(contacts.items())),
        "failed_seeds": [r.get("seed") for r in reports if not r["success"]],
    }


def failure_kind(reason: Optional[str]) -> str:
    """Returns the kind of a failure: its root cause, the innermost ``step: reason`` in a
    chain of give-ups such as ``Fetch ...: gave up after 4 attempts (Approach ...: ...)``,
    with colours and numbers left out so that like failures count together."""
    if not reason:
        return "unknown"
    cause = _innermost_cause(reason)
    return _generic(cause)


def _generic(text: str) -> str:
    """``text`` with colours and numbers left out, so that like steps count together."""
    return re.sub(r"\d+(?:\.\d+)?", "<n>", re.sub(r"\b(?:pink|green|blue)\b", "<colour>", text))


def _innermost_cause(reason: str) -> str:
    opened: list[int] = []
    deepest, best = 0, reason
    for index, character in enumerate(reason):
        if character == "(":
            opened.append(index)
        elif character == ")" and opened:
            depth = len(opened)
            start = opened.pop()
            group = reason[start + 1:index]
            if depth > deepest and ": " in group and "(" not in group:
                deepest, best = depth, group
    return best


def mission_line(report: dict) -> str:
    """Returns the one-line account of a mission printed as a campaign runs."""
    verdict = "ok  " if report["success"] else "FAIL"
    text = (f"seed {report.get('seed')}: {verdict} {float(report['sim_seconds']):7.1f} sim s, "
            f"{len(report.get('recoveries', []))} recoveries")
    if not report["success"]:
        text += f": {report.get('failure_reason')}"
    return text
