"""A campaign's missions as Ray tasks: on a local Ray instance, or on a cluster.

The only module that imports ``ray``, and only ``mission_sim --backend ray`` (and the
bench) import it: the robot's install and every other command run without Ray.

The mission (its Q-matrix, fault set and every configuration file, a
``ShippedMission``) is put in Ray's object store once and every task reads it from
there, so a worker runs on what the campaign shipped, never on its own disk; the
world is rebuilt from the seed alone. A task whose worker process dies is run again
(up to ``retries`` times) by Ray; the reports come back as their missions finish.
"""
from __future__ import annotations

import os
from collections.abc import Iterator
from typing import Optional

import ray

from bt_executor.harness.campaign import Backend, Mission
from bt_executor.harness.campaign_errors import BackendUnavailable, CampaignTaskError

# The object store holds one mission (a Q-matrix and a few YAML files, kilobytes) and
# small reports: a local instance needs no share of the machine's memory for it.
_LOCAL_OBJECT_STORE_BYTES = 100 * 1024 * 1024


def ray_backend(address: Optional[str] = None, retries: int = 2, num_cpus: Optional[int] = None) -> Backend:
    """Returns the backend that runs each mission as a Ray task.

    Args:
        address: a running cluster's address (``host:port``) to join; ``None`` starts a
            local instance for the campaign's length (loopback, no dashboard).
        retries: how many times a task whose worker died is run again.
        num_cpus: the local instance's CPUs (default: the machine's).
    """
    if retries < 0:
        raise ValueError(f"retries must be at least 0, got {retries}")

    def results(mission: Mission, seeds: list[int]) -> Iterator[dict]:
        _connect(address, num_cpus)
        pending: dict = {}
        try:
            shipped = ray.put(mission)
            task = _mission_task.options(max_retries=retries)
            pending = {task.remote(shipped, seed): seed for seed in seeds}
            while pending:
                (done,), _ = ray.wait(list(pending), num_returns=1)
                seed = pending.pop(done)
                try:
                    yield ray.get(done)
                except ray.exceptions.RayError as error:
                    # A dead worker was retried already; a mission that raised is not.
                    raise CampaignTaskError(f"the mission of seed {seed} failed on Ray (a dead worker is retried "
                                            f"{retries} times): {_last_line(error)}") from None
        finally:
            for reference in pending:
                ray.cancel(reference, force=True)
            ray.shutdown()
    return results


def _connect(address: Optional[str], num_cpus: Optional[int]) -> None:
    if address:
        try:
            ray.init(address=address, log_to_driver=False, configure_logging=False)
        except ConnectionError as error:
            raise BackendUnavailable(f"--ray-address {address}: {_last_line(error)} (is `ray start --head` running "
                                     f"there, with the same RAY_AUTH_MODE and token as here?)") from None
        return
    # A laptop's campaign reports to no one.
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    # "local": a new instance, even where another one on this machine could be joined.
    ray.init(address="local", num_cpus=num_cpus or os.cpu_count() or 1, include_dashboard=False,
             _node_ip_address="127.0.0.1",
             object_store_memory=_LOCAL_OBJECT_STORE_BYTES, log_to_driver=False, configure_logging=False)


@ray.remote(num_cpus=1)
def _mission_task(mission: Mission, seed: int) -> dict:
    return mission(seed)


def _last_line(error: Exception) -> str:
    lines = [line.strip() for line in str(error).splitlines() if line.strip()]
    return lines[-1] if lines else type(error).__name__
