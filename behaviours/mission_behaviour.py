"""The base of the mission's leaves: injected clock and robot, declared blackboard keys,
and failures that say why.

``__init__`` takes configuration only; ``setup(robot=..., clock=...)`` takes the
robot interface and the clock (a callable returning seconds), as py_trees
distributes ``BehaviourTree.setup(**kwargs)`` to every behaviour.
"""
from __future__ import annotations

from typing import Any, Callable

import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.robot.interface import RobotInterface

Clock = Callable[[], float]


class SetupError(RuntimeError):
    """A behaviour was set up without something it needs (the message names both)."""


class MissionBehaviour(py_trees.behaviour.Behaviour):
    """A leaf of the mission tree.

    Args:
        name: the behaviour's name, as a person reads it in the rendered tree.
        reads: blackboard keys this behaviour reads.
        writes: blackboard keys this behaviour writes, and may read (``/mission/last_failure``
            is always writable, for the reason of a failure).
        needs_robot: whether ``setup`` must be given a robot.
    """

    def __init__(self, name: str, reads: tuple[str, ...] = (), writes: tuple[str, ...] = (),
                 needs_robot: bool = False) -> None:
        super().__init__(name=name)
        self.needs_robot = needs_robot
        self.robot: RobotInterface | None = None
        self.clock: Clock | None = None
        self.blackboard = self.attach_blackboard_client(name=name)
        for key in reads:
            self.blackboard.register_key(key=key, access=py_trees.common.Access.READ)
        for key in (*writes, keys.LAST_FAILURE):
            self.blackboard.register_key(key=key, access=py_trees.common.Access.WRITE)

    def setup(self, **kwargs: Any) -> None:
        """Takes ``clock`` (and ``robot`` when the behaviour drives the robot).

        Raises:
            SetupError: a needed keyword argument is missing.
        """
        self.clock = required_setup(kwargs, "clock", f"behaviour '{self.name}'")
        if self.needs_robot:
            self.robot = required_setup(kwargs, "robot", f"behaviour '{self.name}'")

    def now(self) -> float:
        """The injected clock's time, seconds."""
        return self.clock()

    def read(self, key: str) -> Any:
        """Returns the value of ``key``, or ``None`` when nothing wrote it yet."""
        return keys.read_or_none(self.blackboard, key)

    def write(self, key: str, value: Any) -> None:
        """Sets ``key`` to ``value``."""
        self.blackboard.set(key, value, overwrite=True)

    def fail(self, reason: str) -> py_trees.common.Status:
        """Records why this behaviour failed and returns FAILURE.

        Args:
            reason: what went wrong, in words (``"lost sight of the pink tube"``).
        """
        self.feedback_message = reason
        self.write(keys.LAST_FAILURE, f"{self.name}: {reason}")
        return py_trees.common.Status.FAILURE


def required_setup(kwargs: dict[str, Any], name: str, node: str) -> Any:
    """The ``setup`` keyword argument ``name``, for the tree node described as ``node``
    (``"behaviour 'Approach'"``).

    Raises:
        SetupError: it was not given.
    """
    value = kwargs.get(name)
    if value is None:
        raise SetupError(f"{node} needs setup({name}=...); pass it to BehaviourTree.setup")
    return value
