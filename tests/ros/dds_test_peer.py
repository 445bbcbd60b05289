"""A plain rclpy node in the test process that talks over DDS to a program under test."""
from __future__ import annotations

import fcntl
import itertools
import os
import tempfile
import time
from pathlib import Path
from typing import Callable

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

_domains = itertools.count()
_held: list = []
_LOCKS = Path(tempfile.gettempdir()) / "bt_executor_test_domains"
RELIABLE = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
# The executor keeps its actions for listeners that join late.
ACTION_HISTORY = QoSProfile(depth=20, reliability=ReliabilityPolicy.RELIABLE,
                            durability=DurabilityPolicy.TRANSIENT_LOCAL)


def next_domain() -> int:
    """Returns a ROS domain id for one test, held until this process asks for the next.

    Ids start at an offset from the pid and move on with each call, so parallel test
    processes spread over 100..199 (the range ``mission_over_dds`` leaves to the test
    suites) and a test does not meet what the previous one left running; a lock file
    per id keeps two processes from ever holding the same one (two xdist workers whose
    pids differ by 3 used to meet on their first and fourth domains).

    Returns:
        The domain id.

    Raises:
        RuntimeError: every id of the range is held by another process.
    """
    for handle in _held:
        handle.close()
    _held.clear()
    _LOCKS.mkdir(parents=True, exist_ok=True)
    for _ in range(100):
        domain = 100 + (os.getpid() + next(_domains)) % 100
        handle = open(_LOCKS / f"test_domain_{domain}.lock", "w")
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.close()
            continue
        _held.append(handle)
        return domain
    raise RuntimeError(f"every test domain 100..199 is held by another process (locks under {_LOCKS})")


class DdsTestPeer:
    """An rclpy node in its own context on the test's domain, spun only by the test.

    Args:
        domain: the test's ROS domain id.
        name: the node's name.
        spin_slice_s: the longest wall time one spin waits for work; the condition of
            ``spin_until`` is checked at least this often.
    """

    def __init__(self, domain: int, name: str = "test_peer", spin_slice_s: float = 0.05) -> None:
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._spin_slice_s = spin_slice_s

    def spin_until(self, condition: Callable[[], bool], timeout: float) -> bool:
        """Spins the node until ``condition()`` holds or ``timeout`` wall seconds pass.

        Args:
            condition: checked before each spin.
            timeout: wall seconds at the most.

        Returns:
            True when the condition held in time, False at the deadline.
        """
        deadline = time.monotonic() + timeout
        while not condition():
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return False
            self.executor.spin_once(timeout_sec=min(remaining, self._spin_slice_s))
        return True

    def close(self) -> None:
        """Destroys the node and shuts its context down, so it leaves the graph before the next test."""
        self.executor.shutdown()
        self.node.destroy_node()
        self.context.try_shutdown()


class Peer:
    """A plain rclpy node in the test process, on the test's domain, that records what
    it hears with the wall time of arrival."""

    def __init__(self, domain: int, name: str = "executor_test_peer", arguments: list[str] | None = None) -> None:
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain, args=["peer", *(arguments or [])])
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.nodes = [self.node]
        self.heard: dict[str, list[tuple[float, object]]] = {}

    def add_node(self, name: str):
        """Returns a further node in the same context, spun with the peer."""
        node = rclpy.create_node(name, context=self.context)
        self.executor.add_node(node)
        self.nodes.append(node)
        return node

    def record(self, kind, topic: str, qos: QoSProfile = RELIABLE) -> list[tuple[float, object]]:
        """Subscribes and returns the list ``(arrival, message)`` that fills as messages come."""
        heard = self.heard.setdefault(topic, [])
        self.node.create_subscription(kind, topic, lambda msg: heard.append((time.monotonic(), msg)), qos)
        return heard

    def spin_until(self, condition: Callable[[], bool], timeout: float) -> bool:
        """Spins until ``condition()`` holds (True) or ``timeout`` wall seconds pass (False)."""
        deadline = time.monotonic() + timeout
        while not condition():
            if time.monotonic() > deadline:
                return False
            self.executor.spin_once(timeout_sec=0.02)
        return True

    def drain(self, limit: float = 3.0) -> None:
        """Spins until nothing more arrives (a publisher that exited sent its last message)."""
        deadline = time.monotonic() + limit
        count, idle = -1, 0
        while idle < 10 and time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.01)
            now_count = sum(len(heard) for heard in self.heard.values())
            idle = idle + 1 if now_count == count else 0
            count = now_count

    def close(self) -> None:
        """Destroys the nodes at once, so their publishers leave the graph before the next test."""
        self.executor.shutdown()
        for node in self.nodes:
            node.destroy_node()
        self.context.try_shutdown()
