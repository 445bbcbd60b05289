"""The local pool: missions in worker processes, reports as they finish; a worker that
dies costs its seed a retry in a new worker, not the campaign; a seed that keeps killing
its worker, or a mission that raises, ends the campaign with the reason."""
import os
import signal
from dataclasses import dataclass
from pathlib import Path

import pytest

from bt_executor.harness.campaign_errors import CampaignTaskError, MissionCrashed
from bt_executor.harness.local_pool import pool_results


def report(seed):
    return {"seed": seed, "success": True, "sim_seconds": 10.0 + seed, "pid": os.getpid()}


@dataclass(frozen=True)
class DiesOnce:
    """Kills its own worker the first ``times`` times it runs ``seed`` (marks in ``folder``)."""

    folder: Path
    seed: int
    times: int = 1

    def __call__(self, seed):
        if seed == self.seed:
            runs = len(list(self.folder.glob("run_*")))
            (self.folder / f"run_{runs}").touch()
            if runs < self.times:
                os.kill(os.getpid(), signal.SIGKILL)
        return report(seed)


@dataclass(frozen=True)
class Raises:
    def __call__(self, seed):
        if seed == 2:
            raise ValueError("no tube in this world")
        return report(seed)


def test_every_seed_comes_back_from_the_workers():
    reports = list(pool_results(report, list(range(6)), jobs=2, retries=0))
    assert sorted(r["seed"] for r in reports) == list(range(6))
    assert len({r["pid"] for r in reports}) <= 2 and all(r["pid"] != os.getpid() for r in reports)


def test_a_worker_killed_in_a_mission_costs_a_retry(tmp_path):
    reports = list(pool_results(DiesOnce(tmp_path, seed=3), list(range(6)), jobs=2, retries=1))
    assert sorted(r["seed"] for r in reports) == list(range(6))
    assert len(list(tmp_path.glob("run_*"))) == 2, "seed 3 ran twice: killed once, then done"


def test_a_seed_that_kills_every_worker_ends_the_campaign_naming_it(tmp_path):
    with pytest.raises(CampaignTaskError, match="the worker running seed 1 died 3 times"):
        list(pool_results(DiesOnce(tmp_path, seed=1, times=99), list(range(4)), jobs=2, retries=2))


def test_a_mission_that_raises_ends_the_campaign_naming_its_seed_and_the_error():
    with pytest.raises(MissionCrashed, match=r"the mission of seed 2 stopped with ValueError: no tube in this world") \
            as stopped:
        list(pool_results(Raises(), list(range(4)), jobs=2, retries=2))
    assert isinstance(stopped.value.__cause__, ValueError)
