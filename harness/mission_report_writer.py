"""The mission report of an in-process run: what to show a person, gathered tick by tick.

``ReportCapture`` watches a mission as ``run_mission``'s ``on_tick`` observer: it
records the running chain for the timeline and keeps the camera frame, with what
perception found drawn on it, at each key moment (an action starts, a tube is
grasped, released, slips or is knocked over, a recovery or a safety stop begins,
the mission ends), and where the tubes stood at the start. ``write`` then hands
everything to ``report.html_report``, with the world as a path scene and the tree's
overview picture.

Over DDS the executor writes its own report (``ros.belief_report``, from what the tree
knew); ``write_over_dds`` redraws it with ``world_sim``'s truth: the executor's odometry
placed at the simulator's start pose, the arena, the boards and the tubes' true start
and end, and the summary judged from the truth.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Optional

import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.harness.mission_runner import MissionRun
from bt_executor.report.html_report import KeyFrame, TreePicture, read_report, write_report
from bt_executor.report.path_plot import Board, PathScene, TubeTrack
from bt_executor.report.timeline import Span, TimelineRecorder, running_chain
from bt_executor.sim.world import SimWorld
from bt_executor.trees.live_snapshot import camera_picture
from bt_executor.trees.rendering import graphviz_available, tree_pictures
from bt_executor.trees.timeline_levels import timeline_depths

# World events worth a camera frame (the rest, e.g. pushes, show in the path).
KEY_EVENTS = frozenset({"grasp", "release", "grasp_slip", "tube_knocked", "tube_nudge", "collision"})


class ReportCapture:
    """Collects a mission's timeline and key frames; pass it as ``on_tick``."""

    def __init__(self) -> None:
        self._now = 0.0
        self._timeline = TimelineRecorder(clock=lambda: self._now)
        self._depths: Optional[list[int]] = None
        self._client: Optional[py_trees.blackboard.Client] = None
        self._world: Optional[SimWorld] = None
        self._root: Optional[py_trees.behaviour.Behaviour] = None
        self._tube_starts: dict[str, tuple[float, float]] = {}
        self._action: Optional[str] = None
        self._events_seen = 0
        self._recoveries_seen = 0
        self._trips_seen = 0
        # Moments before the first camera frame wait for it.
        self._pending: list[str] = []
        self.frames: list[KeyFrame] = []

    def __call__(self, root: py_trees.behaviour.Behaviour, world: SimWorld) -> None:
        """Notes the tick: the running chain, and a frame if something key happened."""
        if self._depths is None:
            self._depths = timeline_depths(root)
            self._client = _reader()
            self._root = root
            self._tube_starts = {name: (state.x, state.y) for name, state in world.tube_states().items()}
        self._now = world.time
        self._world = world
        self._timeline.record(root)
        self._pending += self._new_moments(root, world)
        if self._pending and self._keep_frame(world.time, "; ".join(self._pending)):
            self._pending = []

    def spans(self) -> list[Span]:
        """Returns the timeline spans at every level found in the tree."""
        return [span for depth in self._depths or () for span in self._timeline.intervals(depth)]

    def write(self, run: MissionRun, out_dir: str | Path) -> Path:
        """Writes the report folder for the finished run.

        Args:
            run: the run this capture watched.
            out_dir: the report folder; an earlier report's frames there are replaced,
                files no report wrote are left alone (see ``html_report.write_report``).

        Returns:
            The path of ``index.html``.
        """
        report = run.report
        verdict = "end: success" if report.success else "end: failed"
        self._keep_frame(report.sim_seconds, "; ".join([*self._pending, verdict]))
        recoveries = [{**record, "detail": f"{record.get('step')}: {record.get('cause')}"}
                      for record in report.recoveries]
        return write_report(out_dir, report.as_dict(), self._scene(run.world), self.spans(), recoveries,
                            self.frames, self._tree_picture())

    def write_interrupted(self, summary: dict[str, Any], out_dir: str | Path) -> Optional[Path]:
        """Writes the report folder of a run cut short, as far as the last tick watched.

        Args:
            summary: the mission JSON to show (seed, why it ended ...); ``sim_seconds`` is added.
            out_dir: the report folder, as for ``write``.

        Returns:
            The path of ``index.html``, or ``None`` when no tick was watched.
        """
        if self._world is None:
            return None
        self._keep_frame(self._now, "; ".join([*self._pending, f"end: {summary.get('failure_reason')}"]))
        return write_report(out_dir, {**summary, "sim_seconds": self._now}, self._scene(self._world),
                            self.spans(), [], self.frames, self._tree_picture())

    def _scene(self, world: SimWorld) -> PathScene:
        """The world as the path picture shows it: true positions, the tubes' from the first tick."""
        layout = world.layout
        return PathScene(
            half_x=layout.half_x, half_y=layout.half_y, path=list(world.path), robot=world.robot_pose(),
            boards=[Board(tag_id=board.tag_id, corners=tuple(board.corners())) for board in layout.boards],
            clutter=[obstacle.corners() for obstacle in layout.obstacles],
            tubes=[TubeTrack(name=name, start=self._tube_starts.get(name), end=(state.x, state.y),
                             standing=state.standing, held=state.held, placed_tag=state.placed_tag)
                   for name, state in world.tube_states().items()])

    def _tree_picture(self) -> Optional[TreePicture]:
        """The overview of the tree that ran (svg only with Graphviz)."""
        if self._root is None:
            return None
        graph = tree_pictures(self._root, level="overview", name="tree")["tree"]
        return TreePicture(dot=graph.to_string(),
                           svg=graph.create(prog="dot", format="svg") if graphviz_available() else None)

    def _new_moments(self, root: py_trees.behaviour.Behaviour, world: SimWorld) -> list[str]:
        labels = []
        chain = running_chain(root)
        action = chain[self._depths[0]] if self._depths and len(chain) > self._depths[0] else None
        if action is not None and action != self._action:
            labels.append(f"start {action}")
            self._action = action
        for event in world.events[self._events_seen:]:
            if event.kind in KEY_EVENTS:
                labels.append(event.detail)
        self._events_seen = len(world.events)
        recoveries = _read(self._client, keys.RECOVERIES) or ()
        for record in recoveries[self._recoveries_seen:]:
            labels.append(f"recovery: {record.kind} ({record.step})")
        self._recoveries_seen = len(recoveries)
        trips = _read(self._client, keys.SAFETY_TRIPS) or ()
        for trip in trips[self._trips_seen:]:
            labels.append(f"safety stop: {trip.reason}")
        self._trips_seen = len(trips)
        return labels

    def _keep_frame(self, time_s: float, label: str) -> bool:
        image = camera_picture(_read(self._client, keys.CAMERA), _read(self._client, keys.DETECTIONS))
        if image is None:
            return False
        self.frames.append(KeyFrame(time_s=time_s, label=label, image=image))
        return True


def write_over_dds(executor_report: str | Path, truth: dict, summary: dict[str, Any], out_dir: str | Path) -> Path:
    """Writes the report of a mission over DDS: the executor's, with the simulator's truth.

    Args:
        executor_report: the folder the executor wrote its report into (``report_dir``).
        truth: ``world_sim``'s last ground truth.
        summary: the judged mission (``MissionReport.as_dict()``), as in-process.
        out_dir: the report folder, as for ``ReportCapture.write``.

    Returns:
        The path of ``index.html``.

    Raises:
        OSError, ValueError: the executor's report is missing or not one.
    """
    parts = read_report(executor_report)
    x0, y0, yaw0 = truth["odometry_origin"]
    cos, sin = math.cos(yaw0), math.sin(yaw0)

    def in_world(x: float, y: float) -> tuple[float, float]:
        return (x0 + cos * x - sin * y, y0 + sin * x + cos * y)

    robot = parts.scene.robot
    starts = truth["tube_starts"]
    scene = PathScene(
        half_x=truth["arena"][0], half_y=truth["arena"][1], path=[in_world(x, y) for x, y in parts.scene.path],
        robot=None if robot is None else (*in_world(robot[0], robot[1]), robot[2] + yaw0),
        boards=[Board(tag_id=board["tag_id"], corners=tuple(tuple(corner) for corner in board["corners"]))
                for board in truth["boards"]],
        tubes=[TubeTrack(name=name, start=tuple(starts[name]) if name in starts else None, end=(tube["x"], tube["y"]),
                         standing=tube["standing"], held=tube["held"], placed_tag=tube["placed_tag"])
               for name, tube in truth["tubes"].items()],
        caption="The path: the odometry the executor received, placed at the simulator's start pose; the boards "
                "and the tubes' start and end: the simulator's truth.")
    return write_report(out_dir, summary, scene, parts.spans, parts.recoveries, parts.frames, parts.tree)


def _reader() -> py_trees.blackboard.Client:
    client = py_trees.blackboard.Client(name="mission report")
    for key in (keys.CAMERA, keys.DETECTIONS, keys.RECOVERIES, keys.SAFETY_TRIPS):
        client.register_key(key=key, access=py_trees.common.Access.READ)
    return client


def _read(client: Optional[py_trees.blackboard.Client], key: str) -> Any:
    if client is None:
        return None
    try:
        return client.get(key)
    except KeyError:
        return None
