"""The ``reward_simulator`` node: a stand-in for the course's terminal reward simulator.

Same topics, same rule, same output lines as the handout shows (on stdout, bare,
as the course's simulator prints them; start-up and warnings go to the ROS log). ``CourseRewardWorld``
holds the rule in plain Python; ``RewardSimulatorNode`` wires it to the topics.
"""
from __future__ import annotations

import sys
from dataclasses import dataclass
from typing import Optional

import rclpy
from rclpy.context import Context
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node

from q_learning_interfaces.msg import QLearningReward, RobotMoveObjectToTag

from bt_executor.qtable.reward_model import DEFAULT_GOAL, RewardModel, parse_goal
from bt_executor.qtable.world_model import COLOURS, TAGS, Positions, colour_index
from bt_executor.ros.namespace import default_robot_namespace, topic
from bt_executor.ros.parameter_file import ParameterError, declare_defaults, parameter_defaults
from bt_executor.ros.q_learning_node import (
    ACTION_TOPIC_NAME, COURSE_QOS, PARAMETER_FILE, REWARD_TOPIC_NAME,
)
from bt_executor.ros.ros_startup import init_ros

NODE_NAME = "reward_simulator"


@dataclass(frozen=True)
class RewardStep:
    """The answer to one action: the reward, the iteration it belongs to, whether the world reset."""

    reward: int
    iteration_num: int
    reset: bool


class CourseRewardWorld:
    """The course simulator's rule: record the action, reward 100 at the goal, reset when all are placed.

    Actions are not validated: an object already placed moves to the new tag, and two
    objects may share a tag, as in the course's simulator.

    Args:
        goal: the goal tag of (pink, green, blue).
    """

    def __init__(self, goal: Positions = DEFAULT_GOAL) -> None:
        self.rewards = RewardModel(tuple(goal))
        self.positions = [0, 0, 0]
        self.iteration_num = 0

    def apply(self, robot_object: str, tag_id: int) -> RewardStep:
        """Records ``robot_object`` at ``tag_id`` and returns the reward to publish.

        Raises:
            ValueError: for an object that is not pink, green or blue, or a tag that is not
                1, 2 or 3 (nothing is recorded).
        """
        colour = colour_index(robot_object)
        if tag_id not in TAGS:
            raise ValueError(f"tag {tag_id} is not one of {', '.join(map(str, TAGS))}")
        self.positions[colour] = tag_id
        step = RewardStep(reward=self.rewards.reward((self.positions[0], self.positions[1], self.positions[2])),
                          iteration_num=self.iteration_num, reset=all(self.positions))
        if step.reset:
            self.iteration_num += 1
            self.positions = [0, 0, 0]
        return step


class RewardSimulatorNode(Node):
    """Answers each action on ``/<ns>/q_learning/robot_action`` with one reward.

    Args:
        context: the rclpy context to create the node in.

    Raises:
        ParameterError, ParameterFileError: for a bad parameter or parameter file.
        ValueError: for a robot namespace that is not a ROS 2 name.
    """

    def __init__(self, *, context: Optional[Context] = None) -> None:
        super().__init__(NODE_NAME, context=context)
        values = declare_defaults(self, parameter_defaults(NODE_NAME, PARAMETER_FILE))
        try:
            goal = parse_goal(values["goal"])
        except ValueError as error:
            raise ParameterError(f"parameter {NODE_NAME}.goal: {error}") from None
        namespace = values["robot_namespace"] or default_robot_namespace()
        self.world = CourseRewardWorld(goal)
        self.action_topic = topic(namespace, ACTION_TOPIC_NAME)
        self.reward_topic = topic(namespace, REWARD_TOPIC_NAME)
        self._publisher = self.create_publisher(QLearningReward, self.reward_topic, COURSE_QOS)
        self._subscription = self.create_subscription(RobotMoveObjectToTag, self.action_topic, self._on_action,
                                                      COURSE_QOS)
        self.get_logger().info(
            f"Answering actions on {self.action_topic} with rewards on {self.reward_topic}; goal "
            + ", ".join(f"{colour}->{tag}" for colour, tag in zip(COLOURS, goal)))

    def _on_action(self, message: RobotMoveObjectToTag) -> None:
        # The course's simulator prints these three lines bare on stdout; so does this one, so
        # that what a student compares against the handout is the same text.
        print(f"Received action: robot_object={message.robot_object} tag_id={message.tag_id}", flush=True)
        try:
            step = self.world.apply(message.robot_object, message.tag_id)
        except ValueError as error:
            # Still one reward per action, so a trainer waiting for it does not stall.
            self.get_logger().warning(f"{self.action_topic}: {error}; nothing recorded")
            step = RewardStep(reward=0, iteration_num=self.world.iteration_num, reset=False)
        reward = QLearningReward(reward=step.reward, iteration_num=step.iteration_num)
        reward.header.stamp = self.get_clock().now().to_msg()
        self._publisher.publish(reward)
        print("Published reward: ", step.reward, flush=True)
        if step.reset:
            print("Resetting the world", flush=True)


def run(program: str, argv: list[str]) -> int:
    """Runs the node as the ``reward_simulator`` process until interrupted.

    Args:
        program: the executable's name, for rclpy and the error lines.
        argv: the arguments after the program name.

    Returns:
        The exit code: 0 when interrupted, 2 for a bad parameter.
    """
    if not init_ros(program, argv):
        return 2
    try:
        node = RewardSimulatorNode()
    except ValueError as error:
        rclpy.try_shutdown()
        print(f"{program}: error: {error}", file=sys.stderr)
        return 2
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    return 0

