"""Asking a person, where the tree would give up on something they fix in seconds.

``AskOperator`` stops the robot (zero velocity on every tick, the arm held where it
is), posts a request on the ``OperatorDesk`` given to ``setup(operator=...)`` and
waits for the answer: ``done`` succeeds (the step is tried again), ``skip`` gives the
action up as ``AbandonAction`` does (the action selector moves on next tick),
``abort`` marks the mission aborted (``OperatorNotAborted`` fails it next tick).
A safety stop in between leaves the request open; the mission host withdraws it once
the action moves on without it (``MissionHost.tick``).
Built only with ``operator: ask``; with ``none`` the tree is as it always was.
"""
from __future__ import annotations

import math
from typing import Any, Optional

import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.behaviours.arm_motion import hold_arm
from bt_executor.behaviours.base_motion import BaseCommand
from bt_executor.behaviours.mission_behaviour import MissionBehaviour, SetupError
from bt_executor.behaviours.mission_steps import give_up_action
from bt_executor.mission.mission_state import describe_action
from bt_executor.mission.operator_requests import KINDS, OperatorDesk, OperatorRequest
from bt_executor.mission.parameters import Parameters
from bt_executor.qtable.policy import Action, Policy

_RUNNING = py_trees.common.Status.RUNNING


class AskOperator(MissionBehaviour):
    """Stops the robot, asks a person to fix ``kind`` for ``action``'s tube (``fallen``
    instead when the camera saw it lying), and waits.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
        policy: the trained Q-matrix, to pick the next action after ``skip``.
        action: ``(colour, tag)``, the action asking.
        kind: one of ``operator_requests.KINDS`` (whoever runs the ask may set it to
            what the give-up was about before it starts).
    """

    def __init__(self, name: str, parameters: Parameters, policy: Policy, action: Action, kind: str) -> None:
        super().__init__(name=name, reads=(keys.WORLD_SIGHTINGS, keys.ODOMETRY, keys.JOINT_STATES),
                         writes=(keys.BASE_COMMAND, keys.MISSION_STATE, keys.RECOVERIES, keys.OPERATOR_ABORT),
                         needs_robot=True)
        if kind not in KINDS:
            raise ValueError(f"operator request kind must be one of {', '.join(KINDS)}, got {kind!r}")
        self.parameters = parameters
        self.policy = policy
        self.action = action
        self.kind = kind
        self.desk: Optional[OperatorDesk] = None
        self.request: Optional[OperatorRequest] = None

    def setup(self, **kwargs: Any) -> None:
        """Takes ``clock``, ``robot`` and ``operator`` (the ``OperatorDesk``).

        Raises:
            SetupError: one of them is missing.
        """
        super().setup(**kwargs)
        self.desk = kwargs.get("operator")
        if self.desk is None:
            raise SetupError(f"behaviour '{self.name}' needs setup(operator=...) with operator: ask; "
                             f"pass an OperatorDesk to BehaviourTree.setup")

    def initialise(self) -> None:
        # Started again after a safety stop, the same question stands (and an answer given
        # meanwhile counts): only a request used up or withdrawn gives way to a new one.
        if self.request is not None and self.desk.answer_to(self.request.request_id) != "withdrawn":
            self._stop()
            return
        colour = self.action[0]
        sightings = self.read(keys.WORLD_SIGHTINGS)
        # A search finds no lying tube: when the camera saw it lying, the person is
        # asked to stand it up, not to put it in view, and told where it lay (also
        # where a tube never seen standing was taken for fallen).
        fallen = sightings is not None and (
            self.kind == "fallen" or sightings.seen_fallen(colour, self.parameters.mission.tubes.fallen_frames))
        # Where it lay, else (too near for the floor under it to show) where it last stood.
        seen = None if sightings is None else ((sightings.lying_at.get(colour) if fallen else None)
                                               or sightings.landmarks.get(("tube", colour)))
        odometry = self.read(keys.ODOMETRY)
        self._stop()
        hold_arm(self.robot, self.parameters, self.read(keys.JOINT_STATES))
        self.request = self.desk.post(
            kind="fallen" if fallen else self.kind, colour=colour, action=describe_action(self.action), step=self.name,
            where=(math.nan, math.nan) if seen is None else (seen.x, seen.y),
            robot=(math.nan, math.nan) if odometry is None else (odometry.x, odometry.y))

    def update(self) -> py_trees.common.Status:
        self._stop()
        answer = self.desk.answer_to(self.request.request_id)
        if answer is None:
            self.feedback_message = f"waiting for the operator: {self.request.describe()}"
            return _RUNNING
        if answer == "done":
            self.feedback_message = f"the operator fixed it ({self.request.kind}); trying again"
            self.request = None
            return py_trees.common.Status.SUCCESS
        if answer == "skip":
            if self.read(keys.MISSION_STATE).active_action == self.action:
                give_up_action(self, self.policy, self.action,
                               f"the operator answered skip to request #{self.request.request_id} ({self.kind})")
            return _RUNNING
        reason = f"the operator answered abort to request #{self.request.request_id}: {self.request.describe()}"
        self.write(keys.OPERATOR_ABORT, reason)
        self.write(keys.LAST_FAILURE, f"{self.name}: {reason}")
        self.feedback_message = reason
        return _RUNNING

    def _stop(self) -> None:
        self.robot.send_velocity(0.0, 0.0)
        self.write(keys.BASE_COMMAND, BaseCommand(0.0, 0.0, self.now()))


class OperatorNotAborted(MissionBehaviour):
    """Fails the mission, with the reason, once an operator answered ``abort``;
    succeeds otherwise.

    Args:
        name: the behaviour's name.
    """

    def __init__(self, name: str) -> None:
        super().__init__(name=name, reads=(keys.OPERATOR_ABORT,))

    def update(self) -> py_trees.common.Status:
        reason = self.read(keys.OPERATOR_ABORT)
        if reason is not None:
            return self.fail(reason)
        return py_trees.common.Status.SUCCESS
