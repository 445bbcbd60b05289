"""The q_learning node learns Q* from a course-compatible reward simulator it cannot see.

First the reward protocol in plain Python (``RewardExchange`` against the course's
rule), then ``q_learning`` and ``reward_simulator`` as separate processes over DDS.
"""
import itertools
import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from q_learning_interfaces.msg import QLearningReward, RobotMoveObjectToTag

from bt_executor.qtable.q_learning import QLearner
from bt_executor.qtable.q_matrix_io import load_q_matrix
from bt_executor.qtable.reward_model import DEFAULT_GOAL
from bt_executor.qtable.training import train_offline
from bt_executor.qtable.world_model import COLOURS, TaskModel, action_of, state_positions
from bt_executor.ros.q_learning_node import COURSE_QOS, ExchangeError, RewardExchange, Verdict
from bt_executor.ros.reward_simulator_node import CourseRewardWorld
from dds_test_peer import DdsTestPeer, next_domain

# Real DDS traffic between nodes or processes: `make test-fast` leaves these out.
pytestmark = pytest.mark.dds

BIN = Path(sys.executable).parent
VALID = TaskModel().valid


def q_star(goal=DEFAULT_GOAL, gamma=0.8):
    return train_offline(gamma=gamma, goal=goal).q


def assert_equal_on_valid_pairs(q, expected):
    assert VALID.sum() == 63
    np.testing.assert_allclose(q[VALID], expected[VALID], rtol=0, atol=1e-9)


def new_exchange(seed=0, mode="directed", task=None, max_resyncs=10):
    learner = QLearner(task or TaskModel(), alpha=1.0, gamma=0.8, seed=seed, exploration=mode)
    return RewardExchange(learner, max_resyncs=max_resyncs)


def play(exchange, world, *, repeated=False, stamped=True, on_reward=None, limit=20000):
    """Answers the exchange's actions from ``world`` until Q has converged; returns the verdicts.

    With ``repeated``, each reward comes again just after the next action went out.
    """
    stamps = itertools.count(1)
    verdicts = []
    late = None
    for _ in range(limit):
        colour, tag = action_of(exchange.next_action())
        if late is not None:
            verdicts.append(exchange.receive(*late))
        step = world.apply(COLOURS[colour], tag)
        answer = (step.reward, step.iteration_num, next(stamps) if stamped else 0)
        verdicts.append(exchange.receive(*answer))
        late = answer if repeated else None
        if verdicts[-1] is Verdict.LEARNED and exchange.finished():
            return verdicts
        if on_reward is not None:
            world = on_reward(exchange, world)
    raise AssertionError(f"no convergence within {limit} actions")


def test_three_probe_actions_bring_a_fresh_simulator_to_its_origin_then_learning_finds_q_star():
    exchange = new_exchange()
    verdicts = play(exchange, CourseRewardWorld())
    assert verdicts[:3] == [Verdict.SYNCED] * 3
    assert set(verdicts[3:]) == {Verdict.LEARNED}
    offline = train_offline(seed=0, mode="directed")
    assert exchange.learner.stats.episodes == offline.episodes
    assert_equal_on_valid_pairs(exchange.learner.q, offline.q)


STALE_WORLDS = [state_positions(s) for s in range(64) if not all(state_positions(s))]


@pytest.mark.parametrize("stale", STALE_WORLDS, ids=str)
def test_a_simulator_left_mid_episode_is_brought_to_its_origin_before_any_reward_is_learned(stale):
    world = CourseRewardWorld()
    world.positions = list(stale)
    exchange = new_exchange(mode="random", seed=7)
    verdicts = play(exchange, world)
    assert 3 <= exchange.sync_actions <= 5 and exchange.resyncs == 0
    assert verdicts[:exchange.sync_actions] == [Verdict.SYNCED] * exchange.sync_actions
    assert exchange.learner.stats.reward_conflicts == 0
    assert_equal_on_valid_pairs(exchange.learner.q, q_star())


def test_a_repeated_reward_is_ignored_even_after_the_next_action_went_out():
    exchange = new_exchange()
    verdicts = play(exchange, CourseRewardWorld(), repeated=True)
    assert verdicts[1::2] == [Verdict.DUPLICATE] * (len(verdicts) // 2)
    assert exchange.duplicates == len(verdicts) // 2
    assert exchange.learner.stats.reward_conflicts == 0
    assert_equal_on_valid_pairs(exchange.learner.q, q_star())


def test_a_reward_while_no_action_is_outstanding_is_a_duplicate():
    exchange = new_exchange()
    assert exchange.receive(reward=100, iteration_num=0, stamp_ns=5) is Verdict.DUPLICATE
    assert exchange.duplicates == 1
    assert exchange.learner.stats.actions == 0


def test_unstamped_rewards_are_not_mistaken_for_duplicates():
    exchange = new_exchange()
    play(exchange, CourseRewardWorld(), stamped=False)
    assert exchange.duplicates == 0
    assert_equal_on_valid_pairs(exchange.learner.q, q_star())


def test_only_one_action_is_outstanding_at_a_time():
    exchange = new_exchange()
    exchange.next_action()
    with pytest.raises(RuntimeError, match="still waits for its reward"):
        exchange.next_action()


def test_a_simulator_restarted_mid_training_puts_the_exchange_back_in_step():
    def restart_mid_episode_five(exchange, world):
        stats = exchange.learner.stats
        if stats.episodes == 5 and exchange.learner.state != 0 and exchange.resyncs == 0 and world.iteration_num:
            return CourseRewardWorld()
        return world

    exchange = new_exchange(mode="random", seed=3)
    verdicts = play(exchange, CourseRewardWorld(), on_reward=restart_mid_episode_five)
    assert verdicts.count(Verdict.OUT_OF_STEP) == 1
    assert exchange.learner.stats.reward_conflicts == 0
    assert_equal_on_valid_pairs(exchange.learner.q, q_star())


class UncountedWorld(CourseRewardWorld):
    """A simulator that follows the reward rule but never counts iteration_num."""

    def apply(self, robot_object, tag_id):
        step = super().apply(robot_object, tag_id)
        self.iteration_num = 0
        return step


def test_a_simulator_that_never_counts_iterations_is_reported_not_learned_from():
    with pytest.raises(ExchangeError, match="does not count iteration_num"):
        play(new_exchange(max_resyncs=3), UncountedWorld())


def test_an_action_matrix_that_disagrees_with_the_simulator_is_reported():
    matrix = TaskModel().action_matrix.copy()
    matrix[0, 1], matrix[0, 2] = matrix[0, 2], matrix[0, 1]  # pink->1 and pink->2 swapped
    with pytest.raises(ExchangeError, match="action matrix and the simulator disagree"):
        play(new_exchange(mode="random", task=TaskModel(matrix)), CourseRewardWorld())


# Over DDS: separate processes, each test on its own domain and namespace.

@pytest.fixture
def domain() -> int:
    return next_domain()


def start(executable: str, domain: int, namespace: str, *parameters: str, stdout=subprocess.PIPE,
          stderr=subprocess.PIPE) -> subprocess.Popen:
    arguments = [str(BIN / executable), "--ros-args", "-p", f"robot_namespace:={namespace}"]
    for parameter in parameters:
        arguments += ["-p", parameter]
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain))
    return subprocess.Popen(arguments, env=env, stdout=stdout, stderr=stderr, text=True)


def finished(process: subprocess.Popen, timeout: float = 60) -> tuple[int, str, str]:
    try:
        out, err = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        process.kill()
        out, err = process.communicate()
        raise AssertionError(f"{process.args[0]} did not finish within {timeout} s:\n{err}") from None
    return process.returncode, out, err


def stop(process: subprocess.Popen) -> int:
    process.send_signal(signal.SIGINT)
    return process.wait(timeout=10)


def test_q_learning_started_before_the_simulator_waits_for_it_and_saves_q_star(tmp_path, domain):
    namespace = f"tbtest{domain}"
    q_file = tmp_path / "q_matrix.txt"
    simulator_output = tmp_path / "reward_simulator.out"
    learner = start("q_learning", domain, namespace, f"q_matrix_path:={q_file}")
    with simulator_output.open("w") as stream:
        simulator = start("reward_simulator", domain, namespace, stdout=stream, stderr=subprocess.DEVNULL)
    try:
        code, out, err = finished(learner)
    finally:
        assert stop(simulator) == 0
    assert code == 0, err
    summary = json.loads(out.strip().splitlines()[-1])
    assert summary["converged"] is True and summary["path"] == str(q_file)
    assert summary["plan"] == "pink->3, green->1, blue->2"
    assert_equal_on_valid_pairs(load_q_matrix(q_file), q_star())
    log = simulator_output.read_text()
    # Every action sent reached the simulator exactly once: none lost before matching, none repeated.
    assert log.count("Received action:") == summary["actions"] + summary["sync_actions"]
    assert log.count("Resetting the world") == summary["episodes"] + 1
    assert "Reward simulator matched" in err and "Converged after" in err


def test_duplicate_rewards_over_dds_are_ignored(tmp_path, domain):
    namespace = f"tbtest{domain}"
    q_file = tmp_path / "q_matrix.txt"
    peer = DdsTestPeer(domain)
    world = CourseRewardWorld()
    rewards = peer.node.create_publisher(QLearningReward, f"/{namespace}/q_learning/reward", COURSE_QOS)

    def answer_twice(action: RobotMoveObjectToTag) -> None:
        step = world.apply(action.robot_object, action.tag_id)
        reward = QLearningReward(reward=step.reward, iteration_num=step.iteration_num)
        reward.header.stamp = peer.node.get_clock().now().to_msg()
        rewards.publish(reward)
        rewards.publish(reward)

    peer.node.create_subscription(RobotMoveObjectToTag, f"/{namespace}/q_learning/robot_action", answer_twice,
                                  COURSE_QOS)
    learner = start("q_learning", domain, namespace, f"q_matrix_path:={q_file}")
    try:
        peer.spin_until(lambda: learner.poll() is not None, 60)
        code, out, err = finished(learner, timeout=5)
    finally:
        peer.close()
    assert code == 0, err
    summary = json.loads(out.strip().splitlines()[-1])
    # Every reward but the last came twice; the last one's copy arrived after training ended.
    assert summary["duplicates_ignored"] == summary["actions"] + summary["sync_actions"] - 1
    assert err.count("Ignoring a duplicate reward") == 1
    assert_equal_on_valid_pairs(load_q_matrix(q_file), q_star())


def test_without_a_simulator_q_learning_gives_the_discovery_timeout_and_exits_1(tmp_path, domain):
    namespace = f"tbtest{domain}"
    q_file = tmp_path / "q_matrix.txt"
    code, _out, err = finished(start("q_learning", domain, namespace, f"q_matrix_path:={q_file}",
                                     "discovery_timeout_s:=0.5"))
    assert code == 1
    assert err.strip().splitlines()[-1] == (
        f"q_learning: error: no reward simulator found within 0.5 s (no subscriber on "
        f"/{namespace}/q_learning/robot_action and no publisher on /{namespace}/q_learning/reward); "
        f"is it running with robot_namespace {namespace} and the same ROS_DOMAIN_ID?")
    assert not q_file.exists()


def test_a_simulator_that_stops_answering_gives_the_reward_timeout_and_exits_1(tmp_path, domain):
    namespace = f"tbtest{domain}"
    q_file = tmp_path / "q_matrix.txt"
    peer = DdsTestPeer(domain)
    received = []
    peer.node.create_publisher(QLearningReward, f"/{namespace}/q_learning/reward", COURSE_QOS)
    peer.node.create_subscription(RobotMoveObjectToTag, f"/{namespace}/q_learning/robot_action",
                                  lambda m: received.append((m.robot_object, m.tag_id)), COURSE_QOS)
    learner = start("q_learning", domain, namespace, f"q_matrix_path:={q_file}", "reward_timeout_s:=0.5")
    try:
        peer.spin_until(lambda: learner.poll() is not None, 60)
        code, _out, err = finished(learner, timeout=5)
    finally:
        peer.close()
    assert code == 1
    assert err.strip().splitlines()[-1] == (
        f"q_learning: error: no reward on /{namespace}/q_learning/reward within 0.5 s of the action pink->1 on "
        f"/{namespace}/q_learning/robot_action; the reward simulator stopped answering")
    assert received == [("pink", 1)]
    assert not q_file.exists()


def test_a_simulator_left_mid_episode_by_an_earlier_run_still_yields_q_star_for_its_goal(tmp_path, domain):
    namespace = f"tbtest{domain}"
    q_file = tmp_path / "q_matrix.txt"
    simulator = start("reward_simulator", domain, namespace, "goal:=pink:1,green:2,blue:3",
                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    peer = DdsTestPeer(domain)
    try:
        answers = []
        actions = peer.node.create_publisher(RobotMoveObjectToTag, f"/{namespace}/q_learning/robot_action",
                                             COURSE_QOS)
        reward_sub = peer.node.create_subscription(QLearningReward, f"/{namespace}/q_learning/reward",
                                                   answers.append, COURSE_QOS)
        assert peer.spin_until(lambda: actions.get_subscription_count() > 0
                               and reward_sub.get_publisher_count() > 0, 20)
        # Matched on this side; a moment more for the simulator's side, as a reward its
        # publisher sends before it matches this subscription is lost.
        peer.spin_until(lambda: False, 0.5)
        for number, (colour, tag) in enumerate((("green", 2), ("blue", 3)), start=1):
            actions.publish(RobotMoveObjectToTag(robot_object=colour, tag_id=tag))
            assert peer.spin_until(lambda: len(answers) >= number, 5)
        peer.close()
        code, out, err = finished(start("q_learning", domain, namespace, f"q_matrix_path:={q_file}"))
    finally:
        assert stop(simulator) == 0
    assert code == 0, err
    summary = json.loads(out.strip().splitlines()[-1])
    # pink->1 completes the stale world; green->2 tells of the reset; pink->1, blue->3 finish that one.
    assert summary["sync_actions"] == 4 and summary["resyncs"] == 0
    assert summary["plan"] == "pink->1, green->2, blue->3"
    assert_equal_on_valid_pairs(load_q_matrix(q_file), q_star(goal=(1, 2, 3)))
