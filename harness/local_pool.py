"""A campaign's worker processes on this machine, each running one mission at a time.

``multiprocessing.Pool`` loses the task of a worker that dies (killed, out of memory)
and then waits for it for ever; here each worker is handed one seed at a time over its
own pipe, so the seed a dead worker held is known: it goes back to the queue, for a new
worker, up to ``retries`` times. Reports come back as their missions finish.
"""
from __future__ import annotations

import multiprocessing
from collections import Counter, deque
from collections.abc import Iterator
from dataclasses import dataclass
from multiprocessing.connection import Connection, wait
from multiprocessing.process import BaseProcess
from typing import Callable, Optional

from bt_executor.harness.campaign_errors import CampaignTaskError, MissionCrashed

Mission = Callable[[int], dict]

# Seconds a worker gets to exit once told to stop, before it is killed.
_STOP_GRACE_S = 5.0


@dataclass
class _Worker:
    process: BaseProcess
    connection: Connection
    seed: Optional[int] = None


def pool_results(mission: Mission, seeds: list[int], jobs: int, retries: int) -> Iterator[dict]:
    """Runs ``mission`` for every seed in ``jobs`` worker processes; yields each report as
    its mission finishes.

    Raises:
        CampaignTaskError: a seed's worker died ``retries`` + 1 times.
        MissionCrashed: a mission raised (from what it raised).
    """
    # Workers come from a fresh server process, not forked from this one: a fork of a
    # process that already runs DDS participants (rclpy) can crash.
    context = multiprocessing.get_context("forkserver")
    waiting = deque(seeds)
    deaths: Counter[int] = Counter()
    workers: list[_Worker] = []

    def started() -> _Worker:
        ours, theirs = context.Pipe()
        process = context.Process(target=_serve, args=(mission, theirs), daemon=True)
        process.start()
        theirs.close()
        return _Worker(process=process, connection=ours)

    def hand_out(worker: _Worker) -> None:
        worker.seed = waiting.popleft() if waiting else None
        if worker.seed is not None:
            worker.connection.send(worker.seed)

    try:
        workers = [started() for _ in range(min(jobs, len(waiting)))]
        for worker in workers:
            hand_out(worker)
        while busy := [worker for worker in workers if worker.seed is not None]:
            ready = set(wait([w.connection for w in busy] + [w.process.sentinel for w in busy]))
            for index, worker in enumerate(workers):
                if worker not in busy or not ready & {worker.connection, worker.process.sentinel}:
                    continue
                try:
                    seed, report, error = worker.connection.recv()
                except (EOFError, OSError):
                    seed = worker.seed
                    deaths[seed] += 1
                    if deaths[seed] > retries:
                        raise CampaignTaskError(f"the worker running seed {seed} died {deaths[seed]} times "
                                         f"(exit code {worker.process.exitcode})") from None
                    waiting.appendleft(seed)
                    worker.process.join()
                    workers[index] = started()
                    hand_out(workers[index])
                    continue
                if error is not None:
                    raise MissionCrashed(seed, error) from error
                hand_out(worker)
                yield report
    finally:
        _stop(workers)


def _serve(mission: Mission, connection: Connection) -> None:
    """A worker's life: run the seeds it is sent until told to stop (None)."""
    try:
        while (seed := connection.recv()) is not None:
            try:
                connection.send((seed, mission(seed), None))
            except Exception as error:  # the campaign's process raises it, with the seed's report lost
                connection.send((seed, None, error))
    except (EOFError, KeyboardInterrupt):
        # The campaign ended or was interrupted (a terminal's Ctrl-C reaches every worker).
        pass


def _stop(workers: list[_Worker]) -> None:
    for worker in workers:
        if worker.process.is_alive():
            if worker.seed is None:
                try:
                    worker.connection.send(None)
                except OSError:
                    pass
            else:
                worker.process.terminate()
    for worker in workers:
        worker.process.join(_STOP_GRACE_S)
        if worker.process.is_alive():
            worker.process.kill()
            worker.process.join()
        worker.connection.close()
