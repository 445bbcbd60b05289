"""The reward simulator follows the course's rule and prints the handout's lines.

After each action the object is recorded at the tag and one reward is published:
100 when all three stand at their goal tags, else 0. Once all three are placed the
reward goes out, then ``iteration_num`` counts up and the world resets.
"""
import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from q_learning_interfaces.msg import QLearningReward, RobotMoveObjectToTag

from bt_executor.ros.q_learning_node import COURSE_QOS
from bt_executor.ros.reward_simulator_node import CourseRewardWorld
from dds_test_peer import DdsTestPeer, next_domain

BIN = Path(sys.executable).parent
LOG_LINE = re.compile(r"^\[INFO\] \[[0-9.]+\] \[reward_simulator\]: (.*)$")


def test_rewards_are_zero_until_all_three_stand_at_their_goal_tags():
    world = CourseRewardWorld()
    steps = [world.apply(colour, tag) for colour, tag in (("pink", 3), ("green", 1), ("blue", 2))]
    assert [s.reward for s in steps] == [0, 0, 100]
    assert [s.reset for s in steps] == [False, False, True]


def test_the_reward_of_the_last_placement_carries_the_iteration_before_the_reset():
    world = CourseRewardWorld()
    first = [world.apply(c, t) for c, t in (("blue", 3), ("pink", 2), ("green", 1))]
    second = [world.apply(c, t) for c, t in (("blue", 3), ("pink", 1), ("green", 2))]
    assert [s.iteration_num for s in first + second] == [0, 0, 0, 1, 1, 1]
    assert world.iteration_num == 2
    assert world.positions == [0, 0, 0]


def test_actions_are_not_validated_as_in_the_course_simulator():
    world = CourseRewardWorld()
    world.apply("pink", 1)
    world.apply("pink", 3)
    assert world.positions == [3, 0, 0]
    world.apply("green", 3)
    assert world.positions == [3, 3, 0]
    last = world.apply("blue", 2)
    assert (last.reward, last.reset, world.positions) == (0, True, [0, 0, 0])


def test_the_goal_is_configurable():
    world = CourseRewardWorld(goal=(1, 2, 3))
    steps = [world.apply(c, t) for c, t in (("blue", 3), ("green", 2), ("pink", 1))]
    assert [s.reward for s in steps] == [0, 0, 100]


def test_an_unknown_object_is_refused_and_nothing_is_recorded():
    world = CourseRewardWorld()
    with pytest.raises(ValueError, match="unknown colour 'red'"):
        world.apply("red", 1)
    assert world.positions == [0, 0, 0]


@pytest.fixture
def domain() -> int:
    return next_domain()


def start_simulator(domain: int, namespace: str, output: Path, *parameters: str) -> subprocess.Popen:
    """Starts the simulator with stdout and stderr into ``output`` (a bad start's error is wanted there)."""
    arguments = [str(BIN / "reward_simulator"), "--ros-args", "-p", f"robot_namespace:={namespace}"]
    for parameter in parameters:
        arguments += ["-p", parameter]
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain))
    with output.open("w") as stream:
        return subprocess.Popen(arguments, env=env, stdout=stream, stderr=subprocess.STDOUT)


@pytest.mark.dds
def test_over_dds_it_answers_the_handouts_actions_with_the_handouts_output_lines(tmp_path, domain):
    namespace = f"tbtest{domain}"
    output = tmp_path / "reward_simulator.out"
    simulator = start_simulator(domain, namespace, output)
    peer = DdsTestPeer(domain)
    rewards: list[QLearningReward] = []
    try:
        actions = peer.node.create_publisher(RobotMoveObjectToTag, f"/{namespace}/q_learning/robot_action", COURSE_QOS)
        reward_sub = peer.node.create_subscription(QLearningReward, f"/{namespace}/q_learning/reward",
                                                   rewards.append, COURSE_QOS)
        assert peer.spin_until(lambda: actions.get_subscription_count() > 0
                               and reward_sub.get_publisher_count() > 0, 20)
        # Matched on this side; a moment more for the simulator's side, as a reward its
        # publisher sends before it matches this subscription is lost.
        peer.spin_until(lambda: False, 0.5)
        sent = [("blue", 3), ("pink", 2), ("green", 1), ("blue", 3), ("pink", 1), ("green", 2),
                ("pink", 3), ("green", 1), ("blue", 2)]
        for number, (colour, tag) in enumerate(sent, start=1):
            actions.publish(RobotMoveObjectToTag(robot_object=colour, tag_id=tag))
            assert peer.spin_until(lambda: len(rewards) >= number, 5), f"no reward for action {number}"
    finally:
        peer.close()
        simulator.send_signal(signal.SIGINT)
        assert simulator.wait(timeout=10) == 0
    assert [r.reward for r in rewards] == [0, 0, 0, 0, 0, 0, 0, 0, 100]
    assert [r.iteration_num for r in rewards] == [0, 0, 0, 1, 1, 1, 2, 2, 2]
    stamps = [r.header.stamp.sec * 10**9 + r.header.stamp.nanosec for r in rewards]
    assert stamps[0] > 0 and stamps == sorted(stamps)
    lines = output.read_text().splitlines()
    assert LOG_LINE.match(lines[0]) and "goal pink->3, green->1, blue->2" in lines[0]
    handout = []
    for start in (0, 3, 6):
        for colour, tag in sent[start:start + 3]:
            handout += [f"Received action: robot_object={colour} tag_id={tag}",
                        f"Published reward:  {100 if (start, colour) == (6, 'blue') else 0}"]
        handout.append("Resetting the world")
    assert lines[1:] == handout


@pytest.mark.dds
def test_a_bad_goal_parameter_exits_2_naming_the_parameter(tmp_path, domain):
    output = tmp_path / "reward_simulator.out"
    simulator = start_simulator(domain, f"tbtest{domain}", output, "goal:=pink:3,green:3,blue:2")
    assert simulator.wait(timeout=20) == 2
    errors = output.read_text().strip().splitlines()
    assert errors == ["reward_simulator: error: parameter reward_simulator.goal: goal 'pink:3,green:3,blue:2' "
                      "puts two objects at one tag"]
