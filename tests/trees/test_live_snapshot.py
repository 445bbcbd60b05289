"""The live view's snapshot of a mission: the tree in pre-order with each node's
status and feedback and the running branch, the plan's states, the current target,
the sightings, and at most one snapshot per period of wall time."""
import json

import numpy as np
import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.common.latest_value import LatestValue
from bt_executor.mission.mission_state import MissionState
from bt_executor.qtable.planner import PlannedAction
from bt_executor.robot.types import CameraFrame, Odometry
from bt_executor.trees.live_snapshot import LiveFeed, camera_picture, current_target, plan_steps

Status = py_trees.common.Status


def _tree():
    done = py_trees.behaviours.Success(name="gather")
    work = py_trees.behaviours.Running(name="approach")
    later = py_trees.behaviours.Running(name="later")
    mission = py_trees.composites.Sequence(name="mission", memory=True, children=[work, later])
    return py_trees.composites.Parallel(name="root", policy=py_trees.common.ParallelPolicy.SuccessOnAll(),
                                        children=[done, mission])


def test_the_json_the_server_sends_is_the_snapshot_as_a_dict(fresh_blackboard):
    root = _tree()
    root.name = 'root "quoted" \\ t\u00e9st\n'
    feed = LiveFeed(name="test", root=root, slot=LatestValue(), steps=[_action("pink", 3)])
    root.tick_once()
    root.children[1].children[0].feedback_message = 'tag "3" at 0.4 m \u2192 line up'

    snapshot = feed.snapshot(7, 1.25)

    assert json.loads(snapshot.to_json()) == snapshot.as_dict()
    assert snapshot.shape.json_heads is snapshot.shape.json_heads  # encoded once per shape


def test_the_tree_in_preorder_with_statuses_feedback_and_the_running_branch(fresh_blackboard):
    root = _tree()
    feed = LiveFeed(name="test", root=root, slot=LatestValue(), steps=[])
    root.tick_once()
    root.children[1].children[0].feedback_message = "0.42 m to the pink tube"

    snapshot = feed.snapshot(1, 0.05)
    nodes = snapshot.as_dict()["tree"]

    assert [(n["name"], n["parent"], n["status"]) for n in nodes] == [
        ("root", -1, "RUNNING"), ("gather", 0, "SUCCESS"), ("mission", 0, "RUNNING"),
        ("approach", 2, "RUNNING"), ("later", 2, "INVALID")]
    assert nodes[3]["feedback"] == "0.42 m to the pink tube" and nodes[2]["kind"] == "Sequence"
    assert snapshot.running() == (0, 2, 3)
    root.tick_once()
    assert feed.snapshot(2, 0.1).running() == (0, 2, 3) and snapshot.statuses[4] == Status.INVALID


def _action(colour, tag):
    return PlannedAction(colour=colour, tag=tag, state_before=(0, 0, 0), state_after=(0, 0, 0), q_value=1.0)


def test_each_planned_action_is_pending_running_done_or_abandoned_and_replanned_ones_follow():
    steps = [_action("pink", 3), _action("green", 1), _action("blue", 2)]
    state = MissionState(positions=(3, 0, 0), verified=frozenset({"pink"}), active_action=("blue", 1),
                         starts=((("pink", 3), 1), (("green", 1), 2), (("blue", 1), 1)),
                         abandoned=((("green", 1), "the green tube was not found"),))

    rows = [(step.action, step.state, step.note) for step in plan_steps(steps, state)]

    assert rows == [("pink to tag 3", "done", ""), ("green to tag 1", "abandoned", "the green tube was not found"),
                    ("blue to tag 2", "pending", ""), ("blue to tag 1", "running", "start 1")]
    assert [step.state for step in plan_steps(steps, None)] == ["pending"] * 3
    # Why each planned one was chosen; the one taken up on a re-plan was not planned.
    assert [step.why for step in plan_steps(steps, state)] == ["Q 1.00; the only valid action"] * 3 + [""]


def test_the_target_is_the_tube_until_it_is_held_then_its_tag():
    assert current_target(None) is None
    assert current_target(MissionState(active_action=("pink", 3))) == ("tube", "pink")
    assert current_target(MissionState(active_action=("pink", 3), gripped="pink")) == ("tag", "3")
    assert current_target(MissionState(active_action=("pink", 3), carrying="pink")) == ("tag", "3")


def test_the_camera_picture_draws_only_detections_of_its_own_frame():
    image = np.full((40, 40, 3), 90, np.uint8)
    frame = CameraFrame(stamp=1.0, image=image, camera_matrix=np.eye(3))

    picture = camera_picture(frame, None)

    assert camera_picture(None, None) is None
    assert picture.shape == image.shape and picture is not image


class _Writer(py_trees.behaviour.Behaviour):
    """Writes a mission state and odometry, as the mission's own behaviours do."""

    def __init__(self):
        super().__init__(name="writer")
        self.bb = self.attach_blackboard_client(name="writer")
        for key in (keys.MISSION_STATE, keys.ODOMETRY):
            self.bb.register_key(key=key, access=py_trees.common.Access.WRITE)

    def update(self):
        self.bb.set(keys.MISSION_STATE, MissionState(active_action=("green", 2)))
        self.bb.set(keys.ODOMETRY, Odometry(stamp=1.0, x=0.5, y=-0.2, yaw=0.3, linear=0.0, angular=0.0))
        return Status.RUNNING


def test_the_feed_publishes_at_most_once_a_period_and_the_snapshot_reads_the_blackboard(fresh_blackboard):
    wall = [0.0]
    slot = LatestValue()
    root = _Writer()
    feed = LiveFeed(name="test", root=root, slot=slot, steps=[_action("green", 2)], period_s=0.1,
                    wall_clock=lambda: wall[0])
    root.tick_once()

    published = []
    for step in range(10):
        wall[0] = step * 0.03
        published.append(feed.after_tick(step, step * 0.1))
    assert published == [True, False, False, False, True, False, False, False, True, False]
    assert feed.after_tick(10, 1.0, force=True)

    version, snapshot = slot.get()
    assert version == 4 and snapshot.tick == 10
    state = snapshot.as_dict()
    assert state["belief"]["robot"] == {"x": 0.5, "y": -0.2, "yaw": 0.3}
    assert state["belief"]["target"] == {"kind": "tube", "name": "green"}
    assert state["plan"] == [{"action": "green to tag 2", "state": "running", "note": "start 0",
                              "why": "Q 1.00; the only valid action"}]
    assert state["camera_stamp"] is None and state["recoveries"] == [] and state["running"] == [0]
