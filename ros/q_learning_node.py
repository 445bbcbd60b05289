"""The ``q_learning`` node: trains the Q-matrix over the course's reward topics.

It publishes ``RobotMoveObjectToTag`` on ``/<ns>/q_learning/robot_action`` and learns
from ``QLearningReward`` on ``/<ns>/q_learning/reward``, against any simulator that
follows the course's rule (it cannot see the simulator's world). ``RewardExchange``
holds the protocol in plain Python; ``QLearningNode`` only wires it to the topics
and to two timers (discovery and the per-action reward deadline).

The protocol: one action is outstanding at a time, so each reward belongs to the one
action before it. Before learning, a few actions bring the simulator's world to a
known state (a simulator left mid-episode by an earlier run would otherwise pair
every reward with the wrong state); ``iteration_num`` then tells when the world
really reset, and an unexpected change puts the exchange back in step.
"""
from __future__ import annotations

import enum
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.context import Context
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.task import Future

from q_learning_interfaces.msg import QLearningReward, RobotMoveObjectToTag

from bt_executor.qtable.course_files import load_task_model
from bt_executor.qtable.planner import describe, plan
from bt_executor.qtable.q_learning import EXPLORATION_MODES, QLearner
from bt_executor.qtable.q_matrix_io import save_q_matrix
from bt_executor.qtable.world_model import (
    COLOURS, ORIGIN_STATE, TAGS, TaskModel, action_index, action_of, state_index,
)
from bt_executor.ros.namespace import default_robot_namespace, topic
from bt_executor.ros.parameter_file import ParameterError, declare_defaults, parameter_defaults
from bt_executor.ros.ros_startup import init_ros

NODE_NAME = "q_learning"
PARAMETER_FILE = "q_learning.yaml"
ACTION_TOPIC_NAME = "q_learning/robot_action"
REWARD_TOPIC_NAME = "q_learning/reward"
# The course's nodes used rclpy's default QoS: reliable, keep last 10.
COURSE_QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST, depth=10)

# One object to each tag: however the world stood before, it resets within these three.
PROBE_ACTIONS: tuple[int, ...] = (action_index("pink", 1), action_index("green", 2), action_index("blue", 3))


class ExchangeError(RuntimeError):
    """The simulator's rewards cannot be paired with the actions sent."""


class Verdict(enum.Enum):
    """What became of one reward message."""

    LEARNED = "learned"
    SYNCED = "synced"
    DUPLICATE = "duplicate"
    OUT_OF_STEP = "out of step"


class RewardExchange:
    """Pairs each action sent with the one reward the simulator answers it with.

    Args:
        learner: the learner the rewards of learning actions go to.
        max_resyncs: how often the simulator may go out of step before it is an error.
    """

    def __init__(self, learner: QLearner, max_resyncs: int) -> None:
        self.learner = learner
        self.max_resyncs = max_resyncs
        self.outstanding: Optional[int] = None
        self.duplicates = 0
        self.resyncs = 0
        self.sync_actions = 0
        self._world: Optional[list[int]] = None
        self._iteration: Optional[int] = None
        self._probes_answered = 0
        self._probe_iteration: Optional[int] = None
        self._last_reward: Optional[tuple[int, int, int]] = None
        self._learning = False

    def next_action(self) -> int:
        """Returns the action to publish now and marks it outstanding.

        Raises:
            RuntimeError: while the previous action still waits for its reward.
        """
        if self.outstanding is not None:
            raise RuntimeError(f"action {self.outstanding} still waits for its reward")
        if self._world is None:
            action = PROBE_ACTIONS[self._probes_answered]
        elif self._learning:
            action = self.learner.choose_action()
        else:
            action = _completing_action(self._world)
        self.outstanding = action
        return action

    def receive(self, reward: int, iteration_num: int, stamp_ns: int) -> Verdict:
        """Takes one reward message and returns what became of it.

        A reward with no action outstanding, or a repeat of the last one (same stamp,
        iteration and value), is a duplicate. A stamp of 0 is not used to match
        repeats, since a simulator that never stamps would make every reward equal.

        Raises:
            ExchangeError: when the simulator went out of step more than ``max_resyncs``
                times, or its world disagrees with the learner's action matrix.
        """
        key = (stamp_ns, iteration_num, reward)
        if self.outstanding is None or (stamp_ns != 0 and key == self._last_reward):
            self.duplicates += 1
            return Verdict.DUPLICATE
        self._last_reward = key
        action, self.outstanding = self.outstanding, None
        if self._world is None:
            self.sync_actions += 1
            self._probe_answered(action, iteration_num)
            return Verdict.SYNCED
        if iteration_num != self._iteration:
            self._resync(action, iteration_num)
            return Verdict.OUT_OF_STEP
        if not self._learning:
            self.sync_actions += 1
            self._place(action)
            self._start_learning_at_origin()
            return Verdict.SYNCED
        self.learner.observe(action, reward)
        self._place(action)
        if self.learner.state != state_index((self._world[0], self._world[1], self._world[2])):
            raise ExchangeError(
                f"the learner's action matrix and the simulator disagree: after action {action} the learner "
                f"is in state {self.learner.state} but the simulator's world is {tuple(self._world)}")
        return Verdict.LEARNED

    def finished(self) -> bool:
        """True when an episode has just ended and Q equals Q* on every valid pair."""
        learner = self.learner
        return (self._learning and learner.state == ORIGIN_STATE and learner.stats.episodes > 0
                and learner.converged())

    def _probe_answered(self, action: int, iteration_num: int) -> None:
        if self._probes_answered == 0:
            self._probe_iteration = iteration_num
        self._probes_answered += 1
        if iteration_num != self._probe_iteration:
            # The world reset after the previous probe: it now holds this probe's object alone.
            self._world = [0, 0, 0]
            self._iteration = iteration_num
            self._place(action)
        elif self._probes_answered == len(PROBE_ACTIONS):
            # No reset before the last probe, so it placed the last object and the world reset.
            self._world = [0, 0, 0]
            self._iteration = iteration_num + 1
        else:
            return
        self._start_learning_at_origin()

    def _resync(self, action: int, iteration_num: int) -> None:
        self.resyncs += 1
        if self.resyncs > self.max_resyncs:
            raise ExchangeError(
                f"the simulator's iteration_num went out of step with the actions sent {self.resyncs} times "
                f"(last: expected {self._iteration}, got {iteration_num}); another node may be publishing actions, "
                "or the simulator does not count iteration_num as the course's does")
        # The world reset before this action (the simulator restarted, or someone else completed
        # an episode), so it holds this action's object alone; the learner's episode is abandoned.
        self._world = [0, 0, 0]
        self._iteration = iteration_num
        self._place(action)
        self._learning = False
        self.learner.state = ORIGIN_STATE

    def _place(self, action: int) -> None:
        colour, tag = action_of(action)
        self._world[colour] = tag
        if all(self._world):
            self._world = [0, 0, 0]
            self._iteration += 1

    def _start_learning_at_origin(self) -> None:
        if not any(self._world):
            self._learning = True
            self.learner.state = ORIGIN_STATE


def _completing_action(world: list[int]) -> int:
    """Returns the action placing the first unplaced object at the lowest free tag."""
    return action_index(world.index(0), next(tag for tag in TAGS if tag not in world))


@dataclass(frozen=True)
class QLearningSettings:
    """The ``q_learning`` node's parameters, checked."""

    robot_namespace: str
    alpha: float
    gamma: float
    exploration: str
    seed: int
    max_episodes: int
    q_matrix_path: Path
    matrices_dir: Optional[Path]
    discovery_timeout_s: float
    discovery_poll_s: float
    reward_timeout_s: float
    max_resyncs: int
    progress_every_episodes: int

    @classmethod
    def from_parameters(cls, values: Mapping[str, object]) -> "QLearningSettings":
        """Builds the settings from parameter values.

        Raises:
            ParameterError: naming the first parameter out of range.
        """
        def check(name: str, ok: bool, wanted: str) -> None:
            if not ok:
                raise ParameterError(f"parameter {NODE_NAME}.{name} must be {wanted}, got {values[name]!r}")

        check("alpha", 0.0 < values["alpha"] <= 1.0, "in (0, 1]")
        check("gamma", 0.0 <= values["gamma"] < 1.0, "in [0, 1)")
        check("exploration", values["exploration"] in EXPLORATION_MODES, " or ".join(EXPLORATION_MODES))
        check("q_matrix_path", bool(values["q_matrix_path"]), "a file path")
        for name in ("max_episodes", "progress_every_episodes"):
            check(name, values[name] > 0, "a positive integer")
        check("max_resyncs", values["max_resyncs"] >= 0, "0 or more")
        for name in ("discovery_timeout_s", "discovery_poll_s", "reward_timeout_s"):
            check(name, values[name] > 0.0, "a positive number of seconds")
        namespace = values["robot_namespace"] or default_robot_namespace()
        return cls(robot_namespace=namespace, alpha=values["alpha"], gamma=values["gamma"],
                   exploration=values["exploration"], seed=values["seed"], max_episodes=values["max_episodes"],
                   q_matrix_path=Path(values["q_matrix_path"]),
                   matrices_dir=Path(values["matrices_dir"]) if values["matrices_dir"] else None,
                   discovery_timeout_s=values["discovery_timeout_s"], discovery_poll_s=values["discovery_poll_s"],
                   reward_timeout_s=values["reward_timeout_s"], max_resyncs=values["max_resyncs"],
                   progress_every_episodes=values["progress_every_episodes"])


@dataclass(frozen=True)
class TrainingOutcome:
    """How a training run ended: ``error`` is None when it converged and saved."""

    error: Optional[str]
    summary: dict[str, object] = field(default_factory=dict)


class QLearningNode(Node):
    """Trains over the reward topics; ``outcome`` completes on convergence or failure.

    Args:
        context: the rclpy context to create the node in.

    Raises:
        ParameterError, ParameterFileError: for a bad parameter or parameter file.
        CourseFileError: for a bad ``matrices_dir``.
        ValueError: for a robot namespace that is not a ROS 2 name.
    """

    def __init__(self, *, context: Optional[Context] = None) -> None:
        super().__init__(NODE_NAME, context=context)
        self.settings = QLearningSettings.from_parameters(declare_defaults(self, parameter_defaults(NODE_NAME, PARAMETER_FILE)))
        settings = self.settings
        self.task = load_task_model(settings.matrices_dir) if settings.matrices_dir else TaskModel()
        learner = QLearner(self.task, alpha=settings.alpha, gamma=settings.gamma, seed=settings.seed,
                           exploration=settings.exploration,
                           # train_offline's tolerance, so online and offline runs stop at the same Q.
                           tolerance=1e-9 if settings.alpha == 1.0 else 1e-6)
        self.exchange = RewardExchange(learner, max_resyncs=settings.max_resyncs)
        self.action_topic = topic(settings.robot_namespace, ACTION_TOPIC_NAME)
        self.reward_topic = topic(settings.robot_namespace, REWARD_TOPIC_NAME)
        self.outcome = Future()
        self._publisher = self.create_publisher(RobotMoveObjectToTag, self.action_topic, COURSE_QOS)
        self._subscription = self.create_subscription(QLearningReward, self.reward_topic, self._on_reward,
                                                      COURSE_QOS)
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._created = time.monotonic()
        self._training_started = self._created
        self._discovery_seconds = 0.0
        self._next_progress = settings.progress_every_episodes
        self._discovery_timer = self.create_timer(settings.discovery_poll_s, self._check_discovery, clock=steady)
        self._reward_deadline = self.create_timer(settings.reward_timeout_s, self._on_reward_timeout,
                                                  clock=steady, autostart=False)

    def _check_discovery(self) -> None:
        simulator_listens = self._publisher.get_subscription_count() > 0
        simulator_talks = self._subscription.get_publisher_count() > 0
        if simulator_listens and simulator_talks:
            self._discovery_timer.cancel()
            self._training_started = time.monotonic()
            self._discovery_seconds = self._training_started - self._created
            self.get_logger().info(f"Reward simulator matched on {self.action_topic} and {self.reward_topic} "
                                   f"after {self._discovery_seconds:.2f} s; training")
            self._send_next_action()
        elif time.monotonic() - self._created > self.settings.discovery_timeout_s:
            missing = [f"no subscriber on {self.action_topic}"] if not simulator_listens else []
            if not simulator_talks:
                missing.append(f"no publisher on {self.reward_topic}")
            self._fail(f"no reward simulator found within {self.settings.discovery_timeout_s:g} s "
                       f"({' and '.join(missing)}); is it running with robot_namespace "
                       f"{self.settings.robot_namespace} and the same ROS_DOMAIN_ID?")

    def _on_reward(self, message: QLearningReward) -> None:
        if self.outcome.done():
            return
        stamp_ns = message.header.stamp.sec * 1_000_000_000 + message.header.stamp.nanosec
        try:
            verdict = self.exchange.receive(message.reward, message.iteration_num, stamp_ns)
        except ExchangeError as error:
            self._fail(f"{self.reward_topic}: {error}")
            return
        if verdict is Verdict.DUPLICATE:
            if self.exchange.duplicates == 1:
                self.get_logger().warning(
                    f"Ignoring a duplicate reward on {self.reward_topic} (iteration_num {message.iteration_num}); "
                    "further duplicates are counted in the summary")
            return
        if verdict is Verdict.OUT_OF_STEP:
            self.get_logger().warning(
                f"The simulator's world reset out of step (iteration_num {message.iteration_num}); "
                "abandoning this episode and bringing the world back to its origin")
        if verdict is Verdict.LEARNED and self._training_over_at_episode_end():
            return
        self._send_next_action()

    def _training_over_at_episode_end(self) -> bool:
        """At the end of an episode, finishes, fails or logs progress; returns True when training is over."""
        stats = self.exchange.learner.stats
        if self.exchange.learner.state != ORIGIN_STATE:
            return False
        if self.exchange.finished():
            self._finish()
            return True
        if stats.episodes >= self.settings.max_episodes:
            self._fail(f"Q-learning did not converge within {self.settings.max_episodes} episodes (largest Bellman "
                       f"residual {self.exchange.learner.bellman_residual():.3g}); raise max_episodes")
            return True
        if stats.episodes >= self._next_progress:
            self._next_progress += self.settings.progress_every_episodes
            self.get_logger().info(f"Episode {stats.episodes}: {stats.actions} actions, largest Bellman residual "
                                   f"{self.exchange.learner.bellman_residual():.3g}")
        return False

    def _send_next_action(self) -> None:
        colour, tag = action_of(self.exchange.next_action())
        self._publisher.publish(RobotMoveObjectToTag(robot_object=COLOURS[colour], tag_id=tag))
        self._reward_deadline.reset()

    def _on_reward_timeout(self) -> None:
        colour, tag = action_of(self.exchange.outstanding)
        self._fail(f"no reward on {self.reward_topic} within {self.settings.reward_timeout_s:g} s of the action "
                   f"{COLOURS[colour]}->{tag} on {self.action_topic}; the reward simulator stopped answering")

    def _finish(self) -> None:
        self._reward_deadline.cancel()
        learner = self.exchange.learner
        path = self.settings.q_matrix_path
        try:
            save_q_matrix(path, learner.q)
        except OSError as error:
            self._fail(f"{path}: the converged Q-matrix cannot be saved ({error.strerror})")
            return
        seconds = time.monotonic() - self._training_started
        steps = describe(plan(learner.q, task=self.task))
        self.get_logger().info(f"Converged after {learner.stats.episodes} episodes ({learner.stats.actions} actions) "
                               f"in {seconds:.3f} s; saved {path}; plan {steps}")
        self.outcome.set_result(TrainingOutcome(error=None, summary={
            "episodes": learner.stats.episodes, "actions": learner.stats.actions, "converged": True,
            "seconds": seconds, "path": str(path), "plan": steps,
            "sync_actions": self.exchange.sync_actions, "duplicates_ignored": self.exchange.duplicates,
            "resyncs": self.exchange.resyncs, "discovery_seconds": self._discovery_seconds,
        }))

    def _fail(self, message: str) -> None:
        self._discovery_timer.cancel()
        self._reward_deadline.cancel()
        if not self.outcome.done():
            self.outcome.set_result(TrainingOutcome(error=message))


def run(program: str, argv: list[str]) -> tuple[Optional[dict], Optional[str], int]:
    """Runs the node as the ``q_learning`` process until it converges, fails or is interrupted.

    Args:
        program: the executable's name, for rclpy and the error lines.
        argv: the arguments after the program name.

    Returns:
        ``(summary, error, code)``: the JSON summary when it converged (code 0), else the
        error line's text with code 1 (not converged), 2 (bad parameter) or 130
        (interrupted); no text when rclpy already printed why the arguments are bad.
    """
    if not init_ros(program, argv):
        return None, None, 2
    try:
        node = QLearningNode()
    except ValueError as error:
        rclpy.try_shutdown()
        return None, str(error), 2
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        executor.spin_until_future_complete(node.outcome)
    except (KeyboardInterrupt, ExternalShutdownException):
        return None, "interrupted before convergence; nothing saved", 130
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    outcome = node.outcome.result()
    if outcome.error is not None:
        return None, outcome.error, 1
    return outcome.summary, None, 0
