"""Escalating recovery, as Nav2's recovery node does it: try, then fix, then try again.

``EscalatingRecovery`` ticks its task; when the task fails it runs the next of its
recoveries (each used once, in order, so they escalate), then tries the task again.
When the task fails after the last recovery, the node gives up with the reason of
the last failure. Each recovery used is recorded on the blackboard (kind, step,
time, cause) so a mission report can say what it took.
"""
from __future__ import annotations

import typing
from typing import Any

import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.behaviours.mission_behaviour import Clock, required_setup
from bt_executor.mission.mission_state import RecoveryRecord

_RUNNING = py_trees.common.Status.RUNNING
_SUCCESS = py_trees.common.Status.SUCCESS
_FAILURE = py_trees.common.Status.FAILURE
_INVALID = py_trees.common.Status.INVALID


class EscalatingRecovery(py_trees.composites.Composite):
    """Task first, then each recovery once in turn with the task retried after each.

    The kind of a recovery, as recorded and reported, is its (sub)tree's name. A
    recovery that fails is still counted as used; the task is tried again anyway.

    Args:
        name: the node's name (the step, e.g. ``"Fetch pink tube"``).
        task: the behaviour or subtree to get done.
        recoveries: fixes to try between attempts, mildest first.
    """

    def __init__(self, name: str, task: py_trees.behaviour.Behaviour,
                 recoveries: typing.Sequence[py_trees.behaviour.Behaviour]) -> None:
        super().__init__(name=name, children=[task, *recoveries])
        self.clock: Clock | None = None
        self._next_recovery = 1
        self.blackboard = self.attach_blackboard_client(name=name)
        self.blackboard.register_key(key=keys.RECOVERIES, access=py_trees.common.Access.WRITE)
        self.blackboard.register_key(key=keys.LAST_FAILURE, access=py_trees.common.Access.WRITE)

    @property
    def task(self) -> py_trees.behaviour.Behaviour:
        return self.children[0]

    def setup(self, **kwargs: Any) -> None:
        """Takes ``clock`` (for the time of each recovery).

        Raises:
            SetupError: no clock given.
        """
        self.clock = required_setup(kwargs, "clock", f"'{self.name}'")

    def tick(self) -> typing.Iterator[py_trees.behaviour.Behaviour]:
        """Ticks the current child and moves between task and recoveries."""
        if self.status != _RUNNING:
            self.current_child = self.task
            self._next_recovery = 1
            self.initialise()
        child = self.current_child
        for node in child.tick():
            yield node
        if child is self.task:
            if child.status == _SUCCESS:
                self.stop(_SUCCESS)
            elif child.status == _FAILURE:
                self._after_task_failure()
            else:
                self.status = _RUNNING
        elif child.status != _RUNNING:
            self.current_child = self.task
            self.status = _RUNNING
        else:
            self.status = _RUNNING
        self.feedback_message = self.current_child.feedback_message if self.current_child else ""
        yield self

    def _after_task_failure(self) -> None:
        cause = keys.read_or_none(self.blackboard, keys.LAST_FAILURE) or f"{self.task.name} failed"
        if self._next_recovery >= len(self.children):
            attempts = len(self.children)
            self.blackboard.set(keys.LAST_FAILURE,
                                f"{self.name}: gave up after {attempts} attempt{'s' if attempts > 1 else ''}"
                                f" ({cause})", overwrite=True)
            self.stop(_FAILURE)
            return
        recovery = self.children[self._next_recovery]
        self._next_recovery += 1
        recoveries = keys.read_or_none(self.blackboard, keys.RECOVERIES) or ()
        self.blackboard.set(keys.RECOVERIES,
                            (*recoveries, RecoveryRecord(recovery.name, self.name, self.clock(), cause)),
                            overwrite=True)
        self.current_child = recovery
        self.status = _RUNNING

    def stop(self, new_status: py_trees.common.Status = _INVALID) -> None:
        """Stops a child still running (on an interrupt or when done)."""
        for child in self.children:
            if child.status == _RUNNING:
                child.stop(_INVALID)
        super().stop(new_status)
