"""The mission's bookkeeping: start from the plan, announce actions, skip what is done,
compare what the camera saw with the plan and re-plan with the Q-matrix, give up."""
from __future__ import annotations

from dataclasses import replace

import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.behaviours.gripper_command import gripper_is_open
from bt_executor.behaviours.mission_behaviour import MissionBehaviour
from bt_executor.mission.mission_state import MissionState, RecoveryRecord, describe_action
from bt_executor.mission.parameters import Parameters
from bt_executor.mission.world_sightings import WorldSightings, observed_state
from bt_executor.qtable.planner import PlanError
from bt_executor.qtable.policy import Action, Policy
from bt_executor.qtable.world_model import COLOURS, Positions

_SUCCESS = py_trees.common.Status.SUCCESS
_FAILURE = py_trees.common.Status.FAILURE


class StartMission(MissionBehaviour):
    """On the first tick, writes the initial mission state (the policy's first action
    from ``start``) and empty records; succeeds at once on every tick.

    Args:
        name: the behaviour's name.
        policy: the trained Q-matrix and its task model.
        start: the believed starting positions.
    """

    def __init__(self, name: str, policy: Policy, start: Positions = (0, 0, 0)) -> None:
        super().__init__(name=name, writes=(keys.MISSION_STATE, keys.RECOVERIES, keys.STOP_REQUESTED))
        self.policy = policy
        self.start = start
        self._started = False

    def setup(self, **kwargs) -> None:
        super().setup(**kwargs)
        self._started = False
        self.write(keys.MISSION_STATE, MissionState(positions=self.start,
                                                    next_action=self.policy.next_action(self.start)))
        self.write(keys.RECOVERIES, ())
        self.write(keys.LAST_FAILURE, None)
        if self.read(keys.STOP_REQUESTED) is None:
            self.write(keys.STOP_REQUESTED, False)

    def update(self) -> py_trees.common.Status:
        return _SUCCESS


class _StateCondition(MissionBehaviour):
    """A condition on the mission state: succeeds when ``holds(state)``, else fails
    quietly (a condition failing is flow, not an error)."""

    def __init__(self, name: str) -> None:
        super().__init__(name=name, reads=(keys.MISSION_STATE,))

    def holds(self, state: MissionState) -> bool:
        raise NotImplementedError

    def update(self) -> py_trees.common.Status:
        return _SUCCESS if self.holds(self.read(keys.MISSION_STATE)) else _FAILURE


class IsNextAction(_StateCondition):
    """Succeeds when ``action`` is the one the Q-matrix picked last."""

    def __init__(self, name: str, action: Action) -> None:
        super().__init__(name=name)
        self.action = action

    def holds(self, state: MissionState) -> bool:
        return state.next_action == self.action


class IsActionDone(_StateCondition):
    """Succeeds when the tube is at the tag and the camera confirmed it."""

    def __init__(self, name: str, action: Action) -> None:
        super().__init__(name=name)
        self.action = action

    def holds(self, state: MissionState) -> bool:
        return state.is_done(*self.action)


class HasTubeFor(_StateCondition):
    """Succeeds when the robot carries the action's tube or already released it at the tag."""

    def __init__(self, name: str, action: Action) -> None:
        super().__init__(name=name)
        self.action = action

    def holds(self, state: MissionState) -> bool:
        colour, tag = self.action
        return state.carrying == colour or state.position_of(colour) == tag


class IsCarrying(_StateCondition):
    """Succeeds when the robot holds the ``colour`` tube (gripped or carrying)."""

    def __init__(self, name: str, colour: str) -> None:
        super().__init__(name=name)
        self.colour = colour

    def holds(self, state: MissionState) -> bool:
        return self.colour in (state.carrying, state.gripped)


class IsSeenAtTag(MissionBehaviour):
    """Succeeds when the camera has seen the action's tube standing at its tag, in a
    frame that showed the tag, since the mission last placed it (someone put it there,
    or an earlier placement stuck after all): the state records the placement,
    verified, and the re-plan is recorded; fails quietly otherwise, and while the
    gripper is not open: closed on the tube in a grasp not yet checked, the tube seen
    at the tag may be the one in the fingers, which taking it as placed would carry off.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters (the gripper's open position).
        action: ``(colour, tag)``.
    """

    def __init__(self, name: str, parameters: Parameters, action: Action) -> None:
        super().__init__(name=name, reads=(keys.WORLD_SIGHTINGS, keys.JOINT_STATES),
                         writes=(keys.MISSION_STATE, keys.RECOVERIES))
        self.parameters = parameters
        self.action = action

    def update(self) -> py_trees.common.Status:
        state: MissionState = self.read(keys.MISSION_STATE)
        sightings: WorldSightings = self.read(keys.WORLD_SIGHTINGS)
        colour, tag = self.action
        if colour in (state.carrying, state.gripped) or not gripper_is_open(self.parameters,
                                                                              self.read(keys.JOINT_STATES)):
            return _FAILURE
        if not sightings.seen_at(colour, tag, state.changed_since(colour), tag_in_view=True):
            return _FAILURE
        now = self.now()
        placed = state.with_position(colour, tag, now)
        self.write(keys.MISSION_STATE, replace(placed, verified=placed.verified | {colour}))
        recoveries = self.read(keys.RECOVERIES) or ()
        self.write(keys.RECOVERIES, (*recoveries, RecoveryRecord("re-plan", self.name, now,
                                                                 f"{colour} is already at tag {tag}")))
        self.feedback_message = f"the {colour} tube already stands at tag {tag}"
        return _SUCCESS


class IsReleasedAt(_StateCondition):
    """Succeeds when the action's tube was released at its tag (verified or not)."""

    def __init__(self, name: str, action: Action) -> None:
        super().__init__(name=name)
        self.action = action

    def holds(self, state: MissionState) -> bool:
        colour, tag = self.action
        return state.position_of(colour) == tag and state.carrying != colour


class IsMissionComplete(_StateCondition):
    """Succeeds when every tube is believed at a tag and each placement was seen."""

    def holds(self, state: MissionState) -> bool:
        return all(state.positions) and state.verified == frozenset(COLOURS)


class AnnounceAction(MissionBehaviour):
    """Announces the action to the robot interface as it starts (once per start) and
    marks it under way; fails when the action was already started too often (its
    placements keep failing to stick).

    Args:
        name: the behaviour's name.
        action: ``(colour, tag)``.
        max_starts: how many times the action may be started in one mission.
    """

    def __init__(self, name: str, action: Action, max_starts: int) -> None:
        super().__init__(name=name, writes=(keys.MISSION_STATE,), needs_robot=True)
        self.action = action
        self.max_starts = max_starts

    def update(self) -> py_trees.common.Status:
        state: MissionState = self.read(keys.MISSION_STATE)
        if state.active_action != self.action:
            starts = state.starts_of(self.action)
            if starts >= self.max_starts:
                return self.fail(f"{describe_action(self.action)} was started {starts} times without success")
            self.robot.announce_action(*self.action)
            self.write(keys.MISSION_STATE, state.with_start(self.action))
        self.feedback_message = f"{describe_action(self.action)} under way"
        return _SUCCESS


class CheckWorldAndReplan(MissionBehaviour):
    """Compares the world the camera saw with the state the plan expects; when they
    differ (a tube already at a tag, a dropped or moved tube, a placement not seen)
    records a re-plan, then picks the next action with the policy from the observed
    state.

    Args:
        name: the behaviour's name.
        policy: the trained Q-matrix and its task model.
        finished_action: the action just carried out, whose placement must have been
            seen to count.
    """

    def __init__(self, name: str, policy: Policy, finished_action: Action) -> None:
        super().__init__(name=name, reads=(keys.WORLD_SIGHTINGS,), writes=(keys.MISSION_STATE, keys.RECOVERIES))
        self.policy = policy
        self.finished_action = finished_action

    def update(self) -> py_trees.common.Status:
        state: MissionState = self.read(keys.MISSION_STATE)
        sightings: WorldSightings = self.read(keys.WORLD_SIGHTINGS)
        now = self.now()
        observation = observed_state(state, sightings, now)
        observed, changes = observation.state, list(observation.changes)
        colour, tag = self.finished_action
        if observed.position_of(colour) == tag and colour not in observed.verified:
            observed = observed.with_position(colour, 0, now)
            changes.append(f"{colour} is not seen standing at tag {tag} after its release")
        if changes:
            cause = "; ".join(changes)
            recoveries = self.read(keys.RECOVERIES) or ()
            self.write(keys.RECOVERIES, (*recoveries, RecoveryRecord("re-plan", self.name, now, cause)))
            observed = replace(observed, replans=observed.replans + 1)
        try:
            next_action = self.policy.next_action(observed.positions, observed.abandoned_colours)
        except (PlanError, ValueError) as error:
            return self.fail(f"cannot re-plan from {observed.positions}: {error}")
        self.write(keys.MISSION_STATE, replace(observed, next_action=next_action, active_action=None))
        self.feedback_message = ("next: " + describe_action(next_action)) if next_action else "all tubes placed"
        return _SUCCESS


class AbandonAction(MissionBehaviour):
    """The last resort of an action: records that it was given up on (with the reason
    of the last failure) and picks the next action among the other tubes, so the
    mission goes on with what it can still do; always succeeds.

    Args:
        name: the behaviour's name.
        policy: the trained Q-matrix and its task model.
        action: ``(colour, tag)``.
    """

    def __init__(self, name: str, policy: Policy, action: Action) -> None:
        super().__init__(name=name, writes=(keys.MISSION_STATE, keys.RECOVERIES))
        self.policy = policy
        self.action = action

    def update(self) -> py_trees.common.Status:
        reason = self.read(keys.LAST_FAILURE) or f"{describe_action(self.action)} failed"
        give_up_action(self, self.policy, self.action, reason)
        return _SUCCESS


def give_up_action(behaviour: MissionBehaviour, policy: Policy, action: Action, reason: str) -> None:
    """Records, through ``behaviour``'s blackboard client (which writes the mission state
    and the recoveries), that ``action`` was given up on for ``reason``, and picks the
    next action among the other tubes."""
    state: MissionState = behaviour.read(keys.MISSION_STATE)
    colour, tag = action
    abandoned = replace(state, abandoned=(*state.abandoned, (action, reason)), active_action=None,
                        carrying=None if state.carrying == colour else state.carrying)
    if abandoned.position_of(colour) == tag and colour not in abandoned.verified:
        abandoned = abandoned.with_position(colour, 0, behaviour.now())
    next_action = policy.next_action(abandoned.positions, abandoned.abandoned_colours)
    behaviour.write(keys.MISSION_STATE, replace(abandoned, next_action=next_action))
    recoveries = behaviour.read(keys.RECOVERIES) or ()
    behaviour.write(keys.RECOVERIES, (*recoveries, RecoveryRecord("give up", describe_action(action),
                                                                  behaviour.now(), reason)))
    behaviour.feedback_message = f"gave up on {describe_action(action)}: {reason}"


class NoSubtreeFor(MissionBehaviour):
    """The last resort of the action selector: fails quietly when the next action is
    one of the tree's (that action's subtree failed and said why), and with the
    reason when the Q-matrix picked an action the tree has no subtree for.

    Args:
        name: the behaviour's name.
        actions: the actions the mission tree has subtrees for.
    """

    def __init__(self, name: str, actions: tuple[Action, ...]) -> None:
        super().__init__(name=name, reads=(keys.MISSION_STATE,))
        self.actions = actions

    def update(self) -> py_trees.common.Status:
        state: MissionState = self.read(keys.MISSION_STATE)
        if state.next_action in self.actions:
            return _FAILURE
        if state.next_action is None and state.abandoned:
            given_up = "; ".join(f"{describe_action(action)} ({reason})" for action, reason in state.abandoned)
            return self.fail(f"placed what could be placed, but gave up on {given_up}")
        if state.next_action is None:
            return self.fail(f"the Q-matrix has no action from {state.positions}, yet not every placement was seen")
        return self.fail(f"the Q-matrix picks {describe_action(state.next_action)} from {state.positions}, "
                         f"which the mission tree has no subtree for")
