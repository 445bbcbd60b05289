"""Campaigns: many randomised missions, and the figures that judge the executor.

Each mission runs in a fresh world from its own seed (seeds ``first_seed`` onward),
in-process, spread over ``jobs`` worker processes; the summary is the same whatever
the number of jobs, because every mission is deterministic for its seed.
"""
from __future__ import annotations

import multiprocessing
import re
import statistics
from collections import Counter
from dataclasses import dataclass
from typing import Callable, Iterable, Optional

import numpy as np

Mission = Callable[[int], dict]


@dataclass(frozen=True)
class _InProcessMission:
    """Runs one in-process mission for a seed (picklable, for worker processes)."""

    q_matrix: np.ndarray
    faults: str

    def __call__(self, seed: int) -> dict:
        from bt_executor.harness.mission_runner import run_mission
        from bt_executor.sim.faults import FaultSet

        report = run_mission(seed, self.q_matrix, FaultSet.parse(self.faults)).report.as_dict()
        report.pop("tubes", None)
        return report


def in_process_mission(q_matrix: np.ndarray, faults: str) -> Mission:
    """Returns a mission function for ``run_campaign`` that runs in the embedded simulator."""
    return _InProcessMission(q_matrix=np.asarray(q_matrix), faults=faults)


def run_campaign(mission: Mission, seeds: Iterable[int], jobs: int = 1,
                 on_result: Optional[Callable[[dict], None]] = None) -> dict:
    """Runs ``mission`` for every seed and summarises the results.

    Args:
        mission: seed -> mission report dict (``success``, ``sim_seconds``, ``recoveries``,
            ``failure_reason``, ``collisions`` ...).
        seeds: the seeds, one mission each.
        jobs: worker processes (1 runs in this process).
        on_result: called with each report as it completes, in seed order.

    Returns:
        The summary: missions, successes, success_rate, sim seconds per mission (median,
        95th percentile), recoveries by kind, failure reasons by kind, collisions, and the
        per-mission lines.
    """
    seeds = list(seeds)
    if jobs < 1:
        raise ValueError(f"jobs must be at least 1, got {jobs}")
    reports: list[dict] = []
    if jobs == 1:
        results: Iterable[dict] = map(mission, seeds)
        for report in results:
            reports.append(report)
            if on_result:
                on_result(report)
    else:
        # Workers come from a fresh server process, not forked from this one: a fork
        # of a process that already runs DDS participants (rclpy) can crash.
        with multiprocessing.get_context("forkserver").Pool(processes=jobs) as pool:
            for report in pool.imap(mission, seeds):
                reports.append(report)
                if on_result:
                    on_result(report)
    return summarise(reports)


def summarise(reports: list[dict]) -> dict:
    """Returns the campaign figures for a list of mission reports."""
    successes = sum(1 for r in reports if r["success"])
    times = [float(r["sim_seconds"]) for r in reports]
    recoveries = Counter(rec["kind"] for r in reports for rec in r.get("recoveries", []))
    failures = Counter(failure_kind(r["failure_reason"]) for r in reports if not r["success"])
    return {
        "missions": len(reports),
        "successes": successes,
        "success_rate": successes / len(reports) if reports else 0.0,
        "sim_seconds_median": statistics.median(times) if times else None,
        "sim_seconds_p95": float(np.percentile(times, 95)) if times else None,
        "recoveries_by_kind": dict(sorted(recoveries.items())),
        "failure_reasons_by_kind": dict(sorted(failures.items())),
        "collisions": sum(int(r.get("collisions", 0)) for r in reports),
        "failed_seeds": [r.get("seed") for r in reports if not r["success"]],
    }


def failure_kind(reason: Optional[str]) -> str:
    """Returns the kind of a failure: its root cause, the innermost ``step: reason`` in a
    chain of give-ups such as ``Fetch ...: gave up after 4 attempts (Approach ...: ...)``,
    with colours and numbers left out so that like failures count together."""
    if not reason:
        return "unknown"
    cause = _innermost_cause(reason)
    cause = re.sub(r"\b(?:pink|green|blue)\b", "<colour>", cause)
    return re.sub(r"\d+(?:\.\d+)?", "<n>", cause)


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
