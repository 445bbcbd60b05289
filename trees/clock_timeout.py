"""A timeout decorator on the tree's injected clock.

py_trees' own ``decorators.Timeout`` reads wall time, which is wrong in simulation
(sim time runs faster) and in tests (which tick through minutes without sleeping).
"""
from __future__ import annotations

from typing import Any

import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.behaviours.mission_behaviour import Clock, required_setup


class ClockTimeout(py_trees.decorators.Decorator):
    """Fails the child (stopping it) when it runs longer than ``duration`` seconds of
    the clock given at ``setup(clock=...)``; otherwise passes its status through.

    On a timeout the reason goes to ``/mission/last_failure``.

    Args:
        name: the decorator's name.
        child: the subtree to bound.
        duration: seconds on the injected clock.
    """

    def __init__(self, name: str, child: py_trees.behaviour.Behaviour, duration: float) -> None:
        super().__init__(name=name, child=child)
        if not duration > 0.0:
            raise ValueError(f"ClockTimeout '{name}': duration must be positive, got {duration}")
        self.duration = duration
        self.clock: Clock | None = None
        self._deadline = 0.0
        self.blackboard = self.attach_blackboard_client(name=name)
        self.blackboard.register_key(key=keys.LAST_FAILURE, access=py_trees.common.Access.WRITE)

    def setup(self, **kwargs: Any) -> None:
        """Takes ``clock``.

        Raises:
            SetupError: no clock given.
        """
        self.clock = required_setup(kwargs, "clock", f"decorator '{self.name}'")

    def initialise(self) -> None:
        self._deadline = self.clock() + self.duration

    def update(self) -> py_trees.common.Status:
        if self.decorated.status == py_trees.common.Status.RUNNING and self.clock() > self._deadline:
            self.feedback_message = f"timed out after {self.duration:.0f} s"
            self.blackboard.set(keys.LAST_FAILURE, f"{self.name}: timed out after {self.duration:.0f} s",
                                overwrite=True)
            return py_trees.common.Status.FAILURE
        self.feedback_message = self.decorated.feedback_message
        return self.decorated.status
