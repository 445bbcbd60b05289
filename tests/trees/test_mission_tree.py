"""The mission tree: one subtree per planned action, a safety guard over everything,
re-planning from what is seen, and a mission time limit, ticked against the scripted
robot (perception played by FakeEyes)."""
import dataclasses

import py_trees
import pytest

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.qtable.policy import Policy
from bt_executor.qtable.training import train_offline
from bt_executor.trees.mission_tree import create_mission_tree, create_root
from scripted_robot import FakeClock, FakeEyes, Scene, SceneTag, SceneTube, ScriptedRobot

Status = py_trees.common.Status
TICK = 0.05


@pytest.fixture(scope="session")
def q_matrix():
    return train_offline().q


def _scene():
    return Scene(tubes=[SceneTube("pink", 0.9, 0.5), SceneTube("green", -0.6, 0.8), SceneTube("blue", 0.2, -0.9)],
                 tags=[SceneTag(1, -1.4, 0.0), SceneTag(2, 0.0, 1.4), SceneTag(3, 1.4, -0.6)])


class Mission:
    """The mission tree over the scripted robot, with FakeEyes in place of perception."""

    def __init__(self, parameters, q_matrix, scene=None):
        self.clock = FakeClock()
        self.robot = ScriptedRobot(self.clock, parameters, scene or _scene())
        self.root = create_mission_tree(parameters, Policy(q_matrix))
        gather = self.node("Gather data")
        gather.replace_child(self.node("Detect tubes and tags"), FakeEyes(name="Fake eyes", robot=self.robot))
        py_trees.trees.setup(self.root, robot=self.robot, clock=self.clock)
        self.blackboard = py_trees.blackboard.Client(name="test")
        for key in (keys.STOP_REQUESTED, keys.MISSION_STATE, keys.LAST_FAILURE, keys.RECOVERIES, keys.SAFETY_TRIPS):
            self.blackboard.register_key(key=key, access=py_trees.common.Access.WRITE)

    def node(self, name):
        return next(node for node in self.root.iterate() if node.name == name)

    def tick(self):
        self.robot.advance(TICK)
        self.root.tick_once()
        return self.root.status

    def run_until(self, done, max_ticks=20000):
        for _ in range(max_ticks):
            self.tick()
            if done() or self.root.status != Status.RUNNING:
                return
        raise AssertionError("mission still running")


def test_one_subtree_per_planned_action_named_for_a_person(parameters, q_matrix):
    root = create_mission_tree(parameters, Policy(q_matrix))
    choose = next(node for node in root.iterate() if node.name == "Run the next planned action")

    assert [child.name for child in choose.children] == [
        "When pink to tag 3 is next", "When green to tag 1 is next", "When blue to tag 2 is next", "No subtree for the re-planned action"]
    assert [child.children[1].name for child in choose.children[:3]] == ["pink to tag 3", "green to tag 1",
                                                                         "blue to tag 2"]
    assert root.name == f"Mission (at most {parameters.mission.timeouts.mission_s:.0f} s)"
    assert [child.name for child in root.children[0].children] == [
        "Gather data", "Sensors alive?", "Mission state from the plan", "Safety first"]


def test_a_whole_scripted_mission_places_every_tube_and_announces_each_action(parameters, q_matrix):
    mission = Mission(parameters, q_matrix)

    mission.run_until(lambda: False)

    assert mission.root.status == Status.SUCCESS
    assert mission.robot.announced == [("pink", 3), ("green", 1), ("blue", 2)]
    state = mission.blackboard.get(keys.MISSION_STATE)
    assert state.positions == (3, 1, 2) and state.verified == {"pink", "green", "blue"}
    assert all(tube.standing for tube in mission.robot.scene.tubes)


def test_a_stop_request_mid_approach_stops_the_base_cancels_the_arm_and_terminates(parameters, q_matrix):
    mission = Mission(parameters, q_matrix)
    approach = mission.node("Approach the pink tube")
    mission.run_until(lambda: approach.status == Status.RUNNING and mission.robot.last_velocity()[0] > 0.05)
    terminated = []
    original_terminate = approach.terminate
    approach.terminate = lambda status: (terminated.append(status), original_terminate(status))
    trajectories_before = len(mission.robot.arm_trajectories)

    mission.blackboard.set(keys.STOP_REQUESTED, True)
    mission.tick()

    assert (mission.node("Hazard?").status, mission.node("Stop safely").status) == (Status.SUCCESS, Status.RUNNING)
    assert approach.status == Status.INVALID and terminated == [Status.INVALID]
    assert mission.node("Until every tube is placed").status == Status.INVALID
    assert mission.robot.last_velocity() == (0.0, 0.0)
    hold, stow = (trajectory for _t, trajectory in mission.robot.arm_trajectories[trajectories_before:])
    assert len(hold.points) == 1 and set(hold.points[0].velocities) == {0.0}
    assert stow.points[-1].positions == pytest.approx(parameters.arm.pose("stow"))

    for _ in range(20):
        assert mission.tick() == Status.RUNNING
        assert mission.robot.last_velocity() == (0.0, 0.0)

    mission.blackboard.set(keys.STOP_REQUESTED, False)
    mission.run_until(lambda: False)
    assert mission.root.status == Status.SUCCESS
    assert [trip.reason for trip in mission.blackboard.get(keys.SAFETY_TRIPS)] == ["stop requested"]


def test_stale_joint_states_mid_arm_motion_cancel_the_trajectory_then_the_mission_picks_up(parameters, q_matrix):
    mission = Mission(parameters, q_matrix)
    reach = mission.node("Arm down to grasp")
    mission.run_until(lambda: reach.status == Status.RUNNING)
    sent = len(mission.robot.arm_trajectories)

    mission.robot.frozen.add("joint_states")
    mission.run_until(lambda: mission.node("Stop safely").status == Status.RUNNING)

    assert reach.status == Status.INVALID
    # Held at the last measured position: one point at rest.
    (held,) = mission.robot.arm_trajectories[sent][1].points
    assert set(held.velocities) == {0.0}
    assert mission.robot.last_velocity() == (0.0, 0.0)
    mission.robot.frozen.clear()
    mission.run_until(lambda: False)
    assert mission.root.status == Status.SUCCESS
    assert mission.blackboard.get(keys.SAFETY_TRIPS)[0].reason.startswith("joint states stale for")


def test_the_mission_time_limit_ends_it_with_the_reason(parameters, q_matrix):
    short = dataclasses.replace(parameters, mission=dataclasses.replace(
        parameters.mission, timeouts=dataclasses.replace(parameters.mission.timeouts, mission_s=5.0)))
    mission = Mission(short, q_matrix)

    mission.run_until(lambda: False)

    assert mission.root.status == Status.FAILURE
    assert mission.clock() == pytest.approx(5.0 + TICK, abs=TICK)
    assert mission.blackboard.get(keys.LAST_FAILURE) == "Mission (at most 5 s): timed out after 5 s"
    assert mission.robot.last_velocity() == (0.0, 0.0)


def test_a_tube_already_at_its_tag_is_noticed_and_re_planned_around(parameters, q_matrix):
    scene = _scene()
    green = scene.tube("green")
    green.x, green.y = -1.25, 0.0  # already standing in front of tag 1
    mission = Mission(parameters, q_matrix, scene)

    mission.run_until(lambda: False)

    assert mission.root.status == Status.SUCCESS
    # Green's action starts, but the search for it shows it standing at tag 1: never picked up.
    assert mission.robot.announced == [("pink", 3), ("green", 1), ("blue", 2)]
    assert (green.x, green.y) == (-1.25, 0.0)
    assert "green is already at tag 1" in [record.cause for record in mission.blackboard.get(keys.RECOVERIES)]


def test_a_fallen_tube_is_given_up_on_the_rest_is_placed_and_the_mission_says_why(parameters_without_arena_search, q_matrix):
    parameters = parameters_without_arena_search
    scene = _scene()
    mission = Mission(parameters, q_matrix, scene)
    mission.blackboard.register_key(key=keys.WORLD_SIGHTINGS, access=py_trees.common.Access.READ)
    # Knocked over once seen standing: the camera then sees it lying where it stood.
    mission.run_until(lambda: ("tube", "pink") in mission.blackboard.get(keys.WORLD_SIGHTINGS).landmarks)
    scene.tube("pink").standing = False

    mission.run_until(lambda: False)

    assert mission.root.status == Status.FAILURE
    state = mission.blackboard.get(keys.MISSION_STATE)
    assert state.positions == (0, 1, 2) and state.verified == {"green", "blue"}
    assert mission.robot.announced[-2:] == [("green", 1), ("blue", 2)]
    reason = mission.blackboard.get(keys.LAST_FAILURE)
    assert reason.startswith("No subtree for the re-planned action: placed what could be placed, but gave up on "
                             "pink to tag 3")
    assert "the pink tube lies fallen over on the floor" in reason
    assert "give up" in [record.kind for record in mission.blackboard.get(keys.RECOVERIES)]


def test_the_default_tree_builds_without_arguments_for_py_trees_render():
    root = create_root()
    assert root.name.startswith("Mission (at most")
    assert sum(1 for _ in root.iterate()) > 100
