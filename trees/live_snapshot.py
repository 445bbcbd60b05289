"""What the live view shows, taken from the tree at tick time: a snapshot.

The host publishes a ``LiveSnapshot`` into a ``LatestValue`` slot after a tick (at
most every ``SNAPSHOT_PERIOD_S`` of wall time) and a server, on its own thread,
reads the newest one. A snapshot holds only frozen records and copies, so the tree
may go on changing its blackboard while the server reads: the tree (each node's
status and feedback message, the running branch), the newest camera frame and
perception's findings in it, the belief (the robot's odometry pose, tubes and tags
where the camera last saw them, the current target), the plan with each action's
state, and the recoveries so far. Nothing here reads the simulator: only what the
tree itself knows.
"""
from __future__ import annotations

import functools
import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from json.encoder import encode_basestring
from typing import Any, Optional

import numpy as np
import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.common.latest_value import LatestValue
from bt_executor.mission.detections import FrameDetections
from bt_executor.mission.mission_state import Action, MissionState, describe_action
from bt_executor.mission.world_sightings import WorldSightings
from bt_executor.perception.annotation import draw_detections
from bt_executor.qtable.planner import PlannedAction
from bt_executor.robot.types import CameraFrame, Odometry
from bt_executor.trees.mission_records import MissionRecords

# Wall seconds between snapshots: half the page's update period (live.server), so
# each update shows a fresh one, while a snapshot on every tick of a fast
# in-process run would cost the tree more than the page is worth.
SNAPSHOT_PERIOD_S = 0.2
_RUNNING = py_trees.common.Status.RUNNING


@dataclass(frozen=True)
class TreeShape:
    """The tree's nodes in pre-order: names, kinds and parents (-1 for the root).

    The mission tree's shape is fixed once built (its factories build every subtree
    up front), so it is read once and each snapshot takes only statuses and feedback.
    """

    names: tuple[str, ...]
    kinds: tuple[str, ...]
    parents: tuple[int, ...]

    @functools.cached_property
    def json_heads(self) -> tuple[str, ...]:
        """Each node's fixed JSON members (parent, name, kind), encoded once for every snapshot."""
        return tuple(f'{{"parent": {parent}, "name": {encode_basestring(name)}, "kind": {encode_basestring(kind)}, '
                     for parent, name, kind in zip(self.parents, self.names, self.kinds))


@dataclass(frozen=True)
class Sighting:
    """Where the camera last saw a tube or a tag, in the odometry frame, and when."""

    kind: str
    name: str
    x: float
    y: float
    stamp: float


@dataclass(frozen=True)
class PlanStep:
    """An action of the plan and how far it got: pending, running, done or abandoned;
    ``why`` it was planned (``PlannedAction.why``; empty for an action beyond the plan)."""

    action: str
    state: str
    note: str = ""
    why: str = ""


@dataclass(frozen=True)
class LiveSnapshot:
    """The mission as the tree saw it after one tick.

    Args:
        tick: ticks so far.
        time: the tree's clock, in seconds.
        shape: the tree's nodes, parents before children (pre-order).
        statuses: each node's status, in the shape's order.
        feedback: each node's feedback message, in the shape's order.
        frame: the newest camera frame (its image is never written to after it arrived).
        detections: perception's findings in the newest analysed frame.
        pose: the robot's newest odometry pose.
        sightings: tubes and tags where last seen.
        target: the landmark the running action heads for (``("tube", "pink")``), if any.
        plan: the plan's actions, with the ones started on a re-plan after them.
        recoveries: recoveries and safety stops so far (``MissionRecords.as_report``).
    """

    tick: int
    time: float
    shape: TreeShape
    statuses: tuple[py_trees.common.Status, ...]
    feedback: tuple[str, ...]
    frame: Optional[CameraFrame]
    detections: Optional[FrameDetections]
    pose: Optional[Odometry]
    sightings: tuple[Sighting, ...]
    target: Optional[tuple[str, str]]
    plan: tuple[PlanStep, ...]
    recoveries: tuple[dict, ...]

    def running(self) -> tuple[int, ...]:
        """The indices of the running branch, root first: the first running child at each level."""
        branch: list[int] = []
        for index, (parent, status) in enumerate(zip(self.shape.parents, self.statuses)):
            if status == _RUNNING and (parent == -1 if not branch else parent == branch[-1]):
                branch.append(index)
        return tuple(branch)

    def as_dict(self) -> dict[str, Any]:
        """Returns the snapshot as JSON-ready values (the camera frame as its stamp only)."""
        shape = self.shape
        return {
            **self._head(),
            "tree": [{"parent": parent, "name": name, "kind": kind, "status": status.name, "feedback": feedback}
                     for parent, name, kind, status, feedback
                     in zip(shape.parents, shape.names, shape.kinds, self.statuses, self.feedback)],
            **self._tail(),
        }

    def to_json(self) -> bytes:
        """Returns ``as_dict()`` as JSON, built a quarter as fast: the tree's fixed members
        are encoded once per shape (the live view's server sends this 2.5 times a second,
        on a thread that shares the interpreter with the tree)."""
        nodes = ",".join(f'{head}"status": "{status.name}", "feedback": {encode_basestring(feedback)}}}'
                         for head, status, feedback in zip(self.shape.json_heads, self.statuses, self.feedback))
        return (json.dumps(self._head())[:-1] + f', "tree": [{nodes}], ' + json.dumps(self._tail())[1:]).encode()

    def _head(self) -> dict[str, Any]:
        return {
            "tick": self.tick,
            "time": round(self.time, 3),
            "status": self.statuses[0].name,
            "running": list(self.running()),
        }

    def _tail(self) -> dict[str, Any]:
        return {
            "camera_stamp": None if self.frame is None else round(self.frame.stamp, 3),
            "belief": {
                "robot": None if self.pose is None else
                {"x": round(self.pose.x, 3), "y": round(self.pose.y, 3), "yaw": round(self.pose.yaw, 3)},
                "seen": [{"kind": seen.kind, "name": seen.name, "x": round(seen.x, 3), "y": round(seen.y, 3),
                          "stamp": round(seen.stamp, 3)} for seen in self.sightings],
                "target": None if self.target is None else {"kind": self.target[0], "name": self.target[1]},
            },
            "plan": [{"action": step.action, "state": step.state, "note": step.note, "why": step.why}
                     for step in self.plan],
            "recoveries": list(self.recoveries),
        }


def camera_picture(frame: Optional[CameraFrame], detections: Optional[FrameDetections]) -> Optional[np.ndarray]:
    """Returns the frame with perception's findings drawn on it (none drawn when they
    belong to another frame), or ``None`` before the first frame."""
    if frame is None:
        return None
    if detections is None or detections.stamp != frame.stamp:
        return draw_detections(frame.image, (), ())
    return draw_detections(frame.image, detections.tubes, detections.tags)


def preorder(root: py_trees.behaviour.Behaviour) -> tuple[list[py_trees.behaviour.Behaviour], TreeShape]:
    """Returns the tree's nodes in pre-order and their shape."""
    nodes: list[py_trees.behaviour.Behaviour] = []
    parents: list[int] = []
    todo: list[tuple[py_trees.behaviour.Behaviour, int]] = [(root, -1)]
    while todo:
        node, parent = todo.pop()
        parents.append(parent)
        nodes.append(node)
        todo.extend((child, len(nodes) - 1) for child in reversed(getattr(node, "children", ())))
    return nodes, TreeShape(names=tuple(node.name for node in nodes), kinds=tuple(type(node).__name__ for node in nodes),
                            parents=tuple(parents))


def plan_steps(steps: list[PlannedAction], state: Optional[MissionState]) -> tuple[PlanStep, ...]:
    """Returns each planned action's state, then the actions started that the plan lacked."""
    actions: list[Action] = [(step.colour, step.tag) for step in steps]
    why = {(step.colour, step.tag): step.why for step in steps}
    if state is not None:
        actions += [action for action, _count in state.starts if action not in actions]
    abandoned = dict(state.abandoned) if state is not None else {}
    result = []
    for action in actions:
        reason = why.get(action, "")
        if state is None:
            result.append(PlanStep(describe_action(action), "pending", why=reason))
        elif state.is_done(*action):
            result.append(PlanStep(describe_action(action), "done", why=reason))
        elif action in abandoned:
            result.append(PlanStep(describe_action(action), "abandoned", abandoned[action], why=reason))
        elif state.active_action == action:
            result.append(PlanStep(describe_action(action), "running", f"start {state.starts_of(action)}", why=reason))
        else:
            result.append(PlanStep(describe_action(action), "pending", why=reason))
    return tuple(result)


def current_target(state: Optional[MissionState]) -> Optional[tuple[str, str]]:
    """The landmark the running action heads for: its tag while the tube is carried, else its tube."""
    if state is None or state.active_action is None:
        return None
    colour, tag = state.active_action
    if colour in (state.carrying, state.gripped):
        return ("tag", str(tag))
    return ("tube", colour)


def sightings_of(sightings: Optional[WorldSightings]) -> tuple[Sighting, ...]:
    """Tubes and tags where last seen, tags first, each by name."""
    if sightings is None:
        return ()
    # A copy of the dict's items: the observer adds to it on the tree's next tick.
    seen = [Sighting(kind, str(name), place.x, place.y, place.stamp)
            for (kind, name), place in list(sightings.landmarks.items())]
    return tuple(sorted(seen, key=lambda s: (s.kind != "tag", s.name)))


class LiveFeed:
    """Puts a snapshot of the mission into ``slot`` after a tick, at most every ``period_s`` of wall time.

    Create it once the tree is built and the mission's blackboard cleared: it reads
    the blackboard through a client of its own.

    Args:
        name: the blackboard client's name.
        root: the tree.
        slot: where the newest snapshot goes.
        steps: the plan.
        period_s: the least wall time between two snapshots.
        wall_clock: the wall clock, in seconds.
    """

    KEYS = (keys.CAMERA, keys.DETECTIONS, keys.ODOMETRY, keys.WORLD_SIGHTINGS, keys.MISSION_STATE)

    def __init__(self, *, name: str, root: py_trees.behaviour.Behaviour, slot: LatestValue[LiveSnapshot],
                 steps: list[PlannedAction], period_s: float = SNAPSHOT_PERIOD_S,
                 wall_clock: Callable[[], float] = time.monotonic) -> None:
        self._nodes, self.shape = preorder(root)
        self.slot = slot
        self.steps = steps
        self.period_s = period_s
        self._wall_clock = wall_clock
        self._last = -math.inf
        self._client = py_trees.blackboard.Client(name=name)
        for key in self.KEYS:
            self._client.register_key(key=key, access=py_trees.common.Access.READ)
        self._records = MissionRecords(name=f"{name} records")

    def after_tick(self, tick: int, time_s: float, force: bool = False) -> bool:
        """Publishes a snapshot when ``period_s`` has passed since the last one (or ``force``).

        Returns:
            Whether a snapshot was published.
        """
        now = self._wall_clock()
        if not force and now - self._last < self.period_s:
            return False
        self._last = now
        self.slot.put(self.snapshot(tick, time_s))
        return True

    def snapshot(self, tick: int, time_s: float) -> LiveSnapshot:
        """Returns the mission as it stands now."""
        state: Optional[MissionState] = keys.read_or_none(self._client, keys.MISSION_STATE)
        return LiveSnapshot(
            tick=tick, time=time_s, shape=self.shape, statuses=tuple(node.status for node in self._nodes),
            feedback=tuple(node.feedback_message for node in self._nodes),
            frame=keys.read_or_none(self._client, keys.CAMERA),
            detections=keys.read_or_none(self._client, keys.DETECTIONS),
            pose=keys.read_or_none(self._client, keys.ODOMETRY),
            sightings=sightings_of(keys.read_or_none(self._client, keys.WORLD_SIGHTINGS)),
            target=current_target(state), plan=plan_steps(self.steps, state),
            recoveries=tuple(self._records.as_report()))
