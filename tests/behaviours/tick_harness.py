"""Tick a behaviour or subtree as the mission tree would: after the data gathering
(sensors to the blackboard, perception played by ``FakeEyes``, the camera's memory),
with the scripted robot and a fake clock moving on between ticks."""
from __future__ import annotations

from typing import Callable

import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.behaviours.data_gathering import ObserveWorld, SensorsToBlackboard
from bt_executor.mission.mission_state import MissionState
from bt_executor.mission.operator_requests import OperatorDesk
from bt_executor.mission.parameters import Parameters
from scripted_robot import FakeClock, FakeEyes, Scene, ScriptedRobot

Status = py_trees.common.Status
TICK = 0.05


class Harness:
    """The subject under test, the scripted robot and the blackboard it works on.

    Args:
        subject: the behaviour or subtree under test.
        parameters: the mission's parameters.
        scene: what stands around the robot.
        state: the mission state to start from.
        operator: the operator desk given to ``setup`` (``operator: ask`` subtrees need one).
    """

    def __init__(self, subject: py_trees.behaviour.Behaviour, parameters: Parameters,
                 scene: Scene | None = None, state: MissionState | None = None,
                 operator: OperatorDesk | None = None) -> None:
        self.subject = subject
        self.parameters = parameters
        self.clock = FakeClock()
        self.robot = ScriptedRobot(self.clock, parameters, scene)
        self.eyes = FakeEyes(name="Fake eyes", robot=self.robot)
        self.root = py_trees.composites.Sequence(name="Test", memory=False, children=[
            SensorsToBlackboard(name="Sensors to blackboard", parameters=parameters),
            self.eyes,
            ObserveWorld(name="Remember what is seen", parameters=parameters),
            subject,
        ])
        self.blackboard = py_trees.blackboard.Client(name="test")
        for key in (keys.MISSION_STATE, keys.RECOVERIES, keys.LAST_FAILURE, keys.STOP_REQUESTED,
                    keys.SAFETY_TRIPS, keys.BASE_COMMAND, keys.GRIPPER_CLOSED_AT, keys.GRASP_VIEW, keys.LOOKED_FROM):
            self.blackboard.register_key(key=key, access=py_trees.common.Access.WRITE)
        self.blackboard.set(keys.MISSION_STATE, state or MissionState(next_action=("pink", 3)))
        self.blackboard.set(keys.RECOVERIES, ())
        self.blackboard.set(keys.LAST_FAILURE, None)
        self.blackboard.set(keys.STOP_REQUESTED, False)
        py_trees.trees.setup(self.root, robot=self.robot, clock=self.clock, operator=operator)

    def tick(self, count: int = 1) -> Status:
        """Moves time on by one tick period and ticks, ``count`` times; returns the subject's status."""
        for _ in range(count):
            self.robot.advance(TICK)
            self.root.tick_once()
        return self.subject.status

    def tick_until(self, done: Callable[[], bool], max_ticks: int = 2000) -> int:
        """Ticks until ``done()`` (or the subject stops running); returns the ticks taken."""
        for count in range(1, max_ticks + 1):
            self.tick()
            if done() or self.subject.status != Status.RUNNING:
                return count
        raise AssertionError(f"not done after {max_ticks} ticks; tip: {self.tip()}")

    def trace(self, *names: str, max_ticks: int = 3000, each_tick: Callable[[], None] | None = None) -> list[tuple]:
        """Ticks until the subject stops running; returns the statuses of the named nodes
        after each tick, a run of identical ticks kept once."""
        snapshots: list[tuple] = []
        for _ in range(max_ticks):
            if each_tick is not None:
                each_tick()
            self.tick()
            snapshot = tuple(self.status(name) for name in names)
            if not snapshots or snapshots[-1] != snapshot:
                snapshots.append(snapshot)
            if self.subject.status != Status.RUNNING:
                return snapshots
        raise AssertionError(f"still running after {max_ticks} ticks; tip: {self.tip()}")

    def tip(self) -> str:
        tip = self.subject.tip()
        return "none" if tip is None else f"{tip.name} ({tip.feedback_message})"

    def node(self, name: str) -> py_trees.behaviour.Behaviour:
        """The first node named ``name`` in the subject (depth first)."""
        for node in self.subject.iterate():
            if node.name == name:
                return node
        raise KeyError(f"no node named {name!r}")

    def status(self, name: str) -> Status:
        return self.node(name).status

    def statuses(self, *names: str) -> list[Status]:
        return [self.status(name) for name in names]

    @property
    def state(self) -> MissionState:
        return self.blackboard.get(keys.MISSION_STATE)

    @state.setter
    def state(self, value: MissionState) -> None:
        self.blackboard.set(keys.MISSION_STATE, value)

    @property
    def looked_from(self) -> tuple | None:
        """Where look-arounds turned (``/mission/looked_from``)."""
        return self.blackboard.get(keys.LOOKED_FROM) if self.blackboard.exists(keys.LOOKED_FROM) else None

    @looked_from.setter
    def looked_from(self, value: tuple) -> None:
        self.blackboard.set(keys.LOOKED_FROM, value)

    @property
    def last_failure(self) -> str | None:
        return self.blackboard.get(keys.LAST_FAILURE)

    @property
    def recoveries(self) -> tuple:
        return self.blackboard.get(keys.RECOVERIES)
