"""The mission host: one mission's life cycle over any robot.

The ROS node ticks it on a timer of its clock, the in-process runner after each
step of the simulator; both get the same life cycle from here: a fresh blackboard,
the plan, the tree built and set up, ticks until the tree ends, and a stop that
leaves the robot safe (zero velocity, the arm held and sent to stow) whatever
ended the mission. Given a live slot, the host also puts a snapshot of the mission
there after its ticks, for the live view (``live_snapshot``).
"""
from __future__ import annotations

from collections.abc import Callable
from typing import Optional

import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.behaviours.arm_motion import hold_arm, plan_to_pose
from bt_executor.common.latest_value import LatestValue
from bt_executor.mission.mission_state import describe_action
from bt_executor.mission.operator_requests import OperatorDesk
from bt_executor.mission.parameters import Parameters
from bt_executor.qtable.planner import PlannedAction, describe
from bt_executor.qtable.policy import Policy
from bt_executor.robot.interface import RobotInterface
from bt_executor.trees.live_snapshot import LiveFeed, LiveSnapshot, PlanStep, plan_steps
from bt_executor.trees.mission_records import MissionRecords
from bt_executor.trees.mission_tree import create_mission_tree

_DONE = (py_trees.common.Status.SUCCESS, py_trees.common.Status.FAILURE)


def hold_robot(robot: RobotInterface, parameters: Parameters) -> None:
    """Zero velocity, and the arm held where its joint states say it is (a carried tube stays put)."""
    robot.send_velocity(0.0, 0.0)
    hold_arm(robot, parameters, robot.latest_joint_states())


def stop_robot(robot: RobotInterface, parameters: Parameters) -> None:
    """Zero velocity, and the arm held where it is and sent to stow (planned from there).

    Raises:
        ValueError: the stow cannot be planned from the measured joint states.
    """
    hold_robot(robot, parameters)
    joint_states = robot.latest_joint_states()
    if joint_states is not None:
        robot.send_arm_trajectory(plan_to_pose(parameters, joint_states, "stow").to_joint_trajectory())


class MissionHost:
    """Builds the mission tree for a plan and ticks it against ``robot``.

    Args:
        name: who hosts the mission, for the blackboard client that reads its records.
        parameters: the tree's parameters.
        policy: the trained Q-matrix and its task model, for re-planning when the world surprises the tree.
        steps: the plan from it (``policy.plan()``), checked by the caller.
        robot: the robot the tree drives.
        clock: the tree's clock, in seconds.
        live: where to put the snapshots for the live view (none are taken without it).
    """

    def __init__(self, *, name: str, parameters: Parameters, policy: Policy, steps: list[PlannedAction],
                 robot: RobotInterface, clock: Callable[[], float],
                 live: Optional[LatestValue[LiveSnapshot]] = None) -> None:
        self.parameters = parameters
        self.robot = robot
        self.steps = steps
        py_trees.blackboard.Blackboard.clear()
        self.root = create_mission_tree(parameters, policy, self.steps)
        self.tree = py_trees.trees.BehaviourTree(self.root)
        # Requests to a person, with operator: ask; answered from any thread.
        self.operator = OperatorDesk(clock) if parameters.mission.operator == "ask" else None
        self.tree.setup(robot=robot, clock=clock, operator=self.operator)
        self.records = MissionRecords(name=name)
        self._state_client = py_trees.blackboard.Client(name=f"{name} plan progress")
        self._state_client.register_key(key=keys.MISSION_STATE, access=py_trees.common.Access.READ)
        self.ticks = 0
        self._clock = clock
        self._noted_recoveries = 0
        self._noted_action: Optional[tuple[str, int]] = None
        self._noted_asks: set[int] = set()
        self._noted_answers: set[int] = set()
        self.live = None if live is None else LiveFeed(name=f"{name} live view", root=self.root, slot=live,
                                                       steps=steps)
        if self.live is not None:
            self.live.after_tick(0, clock(), force=True)

    @property
    def plan_text(self) -> str:
        """The plan as a person reads it, e.g. ``pink->3, green->1, blue->2``."""
        return describe(self.steps)

    @property
    def done(self) -> bool:
        """Whether the tree has ended, in success or failure."""
        return self.root.status in _DONE

    def tick(self) -> py_trees.common.Status:
        """Ticks the tree once and returns its status."""
        # BehaviourTree.tick walks every node after each tick for its visitors;
        # with none attached, ticking the root alone does the same work faster.
        self.root.tick_once()
        self.ticks += 1
        if self.operator is not None:
            # A request outlives a safety stop, not its action: once the tree moved on, nobody waits on it.
            state = keys.read_or_none(self._state_client, keys.MISSION_STATE)
            active = None if state is None or state.active_action is None else describe_action(state.active_action)
            self.operator.withdraw_unless_for(None if self.done else active)
        if self.live is not None:
            # The last tick's snapshot always goes out: the page ends on how the mission ended.
            self.live.after_tick(self.ticks, self._clock(), force=self.done)
        return self.root.status

    def tick_notes(self) -> list[str]:
        """What began since the last call, in words, for the tick log: an action, with
        why it was planned, each recovery, with the condition that fired it, and each
        operator request and answer."""
        notes = []
        state = keys.read_or_none(self._state_client, keys.MISSION_STATE)
        action = None if state is None else state.active_action
        if action is not None and action != self._noted_action:
            why = {(step.colour, step.tag): step.why for step in self.steps}.get(action, "taken up on a re-plan")
            notes.append(f"start {describe_action(action)} ({why})")
        self._noted_action = action
        recoveries = self.records.recoveries()
        notes += [f"recovery {record.kind} for {record.step}, because {record.cause}"
                  for record in recoveries[self._noted_recoveries:]]
        self._noted_recoveries = len(recoveries)
        for entry in self.operator_requests():
            if entry["id"] not in self._noted_asks:
                self._noted_asks.add(entry["id"])
                notes.append(f"operator request #{entry['id']} {entry['kind']}: {entry['what']} ({entry['where']})")
            answer = entry["answer"]
            if answer is not None and entry["id"] not in self._noted_answers:
                self._noted_answers.add(entry["id"])
                notes.append(f"operator request #{entry['id']} answered {answer['answer']} by {answer['by']}")
        return notes

    def operator_requests(self) -> list[dict]:
        """Every operator request so far with its answer (none without an operator)."""
        return [] if self.operator is None else self.operator.history()

    def operator_aborted(self) -> bool:
        """Whether an operator's abort ended the mission."""
        return self.records.operator_abort() is not None

    def failure(self) -> str:
        """Why the tree failed, in words."""
        return self.records.last_failure() or "the mission tree failed"

    def stop_tree(self) -> None:
        """Stops a running tree, so every running behaviour's ``terminate`` undoes what it
        started, and withdraws an open operator request."""
        if self.root.status == py_trees.common.Status.RUNNING:
            self.root.stop(py_trees.common.Status.INVALID)
        if self.operator is not None:
            self.operator.withdraw_unless_for(None)

    def stop_robot(self) -> None:
        """Zero velocity, arm held and sent to stow; see ``stop_robot``."""
        stop_robot(self.robot, self.parameters)

    def hold_robot(self) -> None:
        """Zero velocity, arm held where it is; see ``hold_robot``."""
        hold_robot(self.robot, self.parameters)

    def plan_progress(self) -> tuple[PlanStep, ...]:
        """Each planned action's state (pending, running, done, abandoned), as the live view shows it."""
        return plan_steps(self.steps, keys.read_or_none(self._state_client, keys.MISSION_STATE))

    def failing_node(self) -> str:
        """The name of the behaviour the tree failed at (the deepest one of the failed branch)."""
        tip = self.root.tip()
        return "" if tip is None else tip.name
