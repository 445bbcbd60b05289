"""Q-learning converges to the exact Q*, which the test computes by dynamic programming."""
import numpy as np
import pytest

from bt_executor.qtable import world_model as wm
from bt_executor.qtable.q_learning import NotConvergedError, QLearner
from bt_executor.qtable.reward_model import RewardModel, parse_goal
from bt_executor.qtable.training import train_offline


def exact_q_star(gamma, goal=(3, 1, 2)):
    """Q* by backward induction over the number of objects placed (independent of the learner)."""
    q = np.zeros((64, 9))
    states_by_placed = sorted(range(64), key=lambda s: -sum(p != 0 for p in wm.state_positions(s)))
    for s in states_by_placed:
        positions = wm.state_positions(s)
        for a in range(9):
            after = wm.apply_action(positions, a)
            if after is None:
                continue
            reward = 100.0 if after == goal else 0.0
            successors = [q[wm.state_index(after), b] for b in range(9)
                          if wm.apply_action(after, b) is not None]
            q[s, a] = reward + gamma * (max(successors) if successors else 0.0)
    return q


def valid_mask():
    return wm.TaskModel().valid


@pytest.mark.parametrize("mode", ["random", "directed"])
@pytest.mark.parametrize("gamma", [0.5, 0.8, 0.95])
@pytest.mark.parametrize("seed", [0, 1, 7])
def test_converged_matrix_equals_q_star_on_every_valid_pair(mode, gamma, seed):
    result = train_offline(gamma=gamma, seed=seed, mode=mode)
    mask = valid_mask()
    assert result.converged
    np.testing.assert_allclose(result.q[mask], exact_q_star(gamma)[mask], rtol=0, atol=1e-9)
    assert np.all(result.q[~mask] == 0.0)


def test_origin_values_match_the_course_figure():
    q = train_offline(gamma=0.8, seed=3).q
    assert q[0, wm.action_index("pink", 3)] == pytest.approx(64.0)
    assert q[0, wm.action_index("green", 1)] == pytest.approx(64.0)
    assert q[0, wm.action_index("blue", 2)] == pytest.approx(64.0)
    assert np.count_nonzero(q) == 12


def test_a_configured_goal_is_learned():
    goal = parse_goal("pink:1,green:2,blue:3")
    result = train_offline(goal=goal, seed=2)
    mask = valid_mask()
    np.testing.assert_allclose(result.q[mask], exact_q_star(0.8, goal)[mask], atol=1e-9)


def test_directed_exploration_needs_fewer_episodes_than_random():
    random_episodes = np.median([train_offline(seed=s, mode="random").episodes for s in range(15)])
    directed_episodes = np.median([train_offline(seed=s, mode="directed").episodes for s in range(15)])
    assert directed_episodes < random_episodes
    assert directed_episodes >= 18  # each of the 18 last-step pairs needs its own episode


def test_the_same_seed_gives_the_same_run():
    a, b = train_offline(seed=11, mode="random"), train_offline(seed=11, mode="random")
    assert (a.episodes, a.actions) == (b.episodes, b.actions)


def test_alpha_below_one_converges_within_tolerance():
    result = train_offline(alpha=0.5, seed=0, mode="directed", max_episodes=20000)
    mask = valid_mask()
    np.testing.assert_allclose(result.q[mask], exact_q_star(0.8)[mask], atol=1e-4)


def test_an_episode_cap_ends_with_did_not_converge():
    with pytest.raises(NotConvergedError, match="did not converge within 5 episodes"):
        train_offline(seed=0, max_episodes=5)


def test_convergence_is_not_declared_while_a_pair_is_untried():
    learner = QLearner(wm.TaskModel(), seed=0)
    rewards = RewardModel()
    for _ in range(30):
        action = learner.choose_action()
        after = wm.state_positions(int(learner.task.next_state[learner.state, action]))
        learner.observe(action, rewards.reward(after))
    assert not learner.converged()
    assert learner.bellman_residual() == float("inf")


def test_an_invalid_action_is_refused():
    learner = QLearner(wm.TaskModel())
    learner.observe(wm.action_index("pink", 1), 0)
    with pytest.raises(ValueError, match="not valid"):
        learner.observe(wm.action_index("green", 1), 0)


@pytest.mark.parametrize("kwargs, message", [({"alpha": 0.0}, "alpha"), ({"gamma": 1.0}, "gamma"),
                                             ({"exploration": "greedy"}, "exploration")])
def test_bad_parameters_are_named(kwargs, message):
    with pytest.raises(ValueError, match=message):
        QLearner(wm.TaskModel(), **kwargs)


@pytest.mark.parametrize("text", ["pink:3,green:1", "pink:3,green:3,blue:2", "red:1,green:2,blue:3",
                                  "pink:4,green:1,blue:2"])
def test_bad_goals_are_rejected(text):
    with pytest.raises(ValueError):
        parse_goal(text)
