"""A plain rclpy node in the test process that talks over DDS to a program under test."""
from __future__ import annotations

import itertools
import os
import time
from typing import Callable

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor

_domains = itertools.count()


def next_domain() -> int:
    """Returns a ROS domain id for one test.

    Ids start at an offset from the pid so that test runs in parallel processes
    spread over 100..199, the range left to the test suites by ``mission_over_dds``.

    Returns:
        The domain id, a different one on each call within a process (up to 100 calls).
    """
    return 100 + (os.getpid() + next(_domains)) % 100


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
