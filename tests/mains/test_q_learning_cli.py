"""The q_learning command line: --offline trains in-process; exit 0 saved, 1 not converged, 2 bad input."""
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from bt_executor.common.paths import config_file, matrices_dir
from bt_executor.mains.q_learning_main import main
from bt_executor.qtable.q_matrix_io import load_q_matrix
from bt_executor.qtable.training import train_offline
from bt_executor.qtable.world_model import TaskModel, action_index
from bt_executor.ros.parameter_file import ParameterFileError, parameter_defaults

VALID = TaskModel().valid
PINK_TO_3 = action_index("pink", 3)


def run(capsys, *argv):
    code = main(list(argv))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def summary_of(out: str) -> dict:
    return json.loads(out.strip().splitlines()[-1])


def test_offline_training_saves_q_star_and_prints_a_json_summary_last(capsys, tmp_path):
    q_file = tmp_path / "q_matrix.txt"
    code, out, _err = run(capsys, "--offline", "--out", str(q_file))
    assert code == 0
    summary = summary_of(out)
    expected = train_offline()
    assert summary["converged"] is True
    assert (summary["episodes"], summary["actions"]) == (expected.episodes, expected.actions)
    assert summary["path"] == str(q_file) and summary["seconds"] > 0
    assert summary["plan"] == "pink->3, green->1, blue->2"
    q = load_q_matrix(q_file)
    np.testing.assert_allclose(q[VALID], expected.q[VALID], rtol=0, atol=1e-9)
    assert q[0, PINK_TO_3] == pytest.approx(64.0)


def test_gamma_sets_the_discount_of_the_values_saved(capsys, tmp_path):
    q_file = tmp_path / "q.txt"
    assert run(capsys, "--offline", "--gamma", "0.5", "--out", str(q_file))[0] == 0
    assert load_q_matrix(q_file)[0, PINK_TO_3] == pytest.approx(25.0)


def test_random_exploration_takes_longer_but_learns_the_same_q(capsys, tmp_path):
    q_file = tmp_path / "q.txt"
    code, out, _err = run(capsys, "--offline", "--mode", "random", "--seed", "4", "--out", str(q_file))
    assert code == 0
    assert summary_of(out)["episodes"] == train_offline(mode="random", seed=4).episodes
    np.testing.assert_allclose(load_q_matrix(q_file)[VALID], train_offline().q[VALID], rtol=0, atol=1e-9)


def test_the_goal_and_the_course_matrix_files_can_be_given(capsys, tmp_path):
    code, out, _err = run(capsys, "--offline", "--goal", "pink:1,green:2,blue:3", "--matrices", str(matrices_dir()),
                          "--out", str(tmp_path / "q.txt"))
    assert code == 0
    assert summary_of(out)["plan"] == "pink->1, green->2, blue->3"


def test_a_run_that_does_not_converge_exits_1_with_one_line_and_saves_nothing(capsys, tmp_path):
    q_file = tmp_path / "q.txt"
    code, out, err = run(capsys, "--offline", "--max-episodes", "1", "--out", str(q_file))
    assert code == 1 and out == ""
    assert err.splitlines() == ["q_learning: error: Q-learning did not converge within 1 episodes (largest Bellman "
                                "residual inf); raise the episode cap or alpha"]
    assert not q_file.exists()


@pytest.mark.parametrize("argv, named", [
    (["--offline", "--gamma", "1.5"], "gamma must be in [0, 1), got 1.5"),
    (["--offline", "--alpha", "0"], "alpha must be in (0, 1], got 0.0"),
    (["--offline", "--gamma", "abc"], "argument --gamma: invalid float value: 'abc'"),
    (["--offline", "--mode", "sideways"], "argument --mode: invalid choice: 'sideways'"),
    (["--offline", "--goal", "pink:3"], "goal 'pink:3' names no tag for green, blue"),
    (["--bogus"], "unrecognized arguments: --bogus"),
    (["--gamma", "0.5", "--seed", "2"], "--gamma, --seed apply only with --offline"),
])
def test_bad_arguments_exit_2_with_an_error_naming_them(capsys, argv, named):
    code, _out, err = run(capsys, *argv)
    assert code == 2
    assert err.splitlines()[-1].startswith("q_learning: error: ")
    assert named in err


def test_matrix_files_that_are_missing_exit_2_naming_the_file(capsys, tmp_path):
    code, _out, err = run(capsys, "--offline", "--matrices", str(tmp_path), "--out", str(tmp_path / "q.txt"))
    assert code == 2
    assert err.splitlines() == [f"q_learning: error: {tmp_path / 'actions.txt'}: file not found"]


def test_an_output_path_that_cannot_be_written_exits_2_naming_it_before_training(capsys, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    code, out, err = run(capsys, "--offline", "--out", str(blocker / "q.txt"))
    assert code == 2 and "Converged" not in out
    assert err == f"q_learning: error: --out {blocker / 'q.txt'}: {blocker} is a file, not a folder\n"


def test_help_exits_0(capsys):
    code, out, _err = run(capsys, "--help")
    assert code == 0 and "--offline" in out


def test_the_installed_executable_trains_offline(tmp_path):
    q_file = tmp_path / "q.txt"
    result = subprocess.run([str(Path(sys.executable).parent / "q_learning"), "--offline", "--out", str(q_file)],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert summary_of(result.stdout)["path"] == str(q_file) and q_file.exists()


@pytest.fixture
def test_domain(monkeypatch):
    domain = 100 + (os.getpid() + 57) % 100
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    return domain


@pytest.mark.parametrize("parameter, named", [
    ("alpha:=2.0", "parameter q_learning.alpha must be in (0, 1], got 2.0"),
    ("alpha:=fast", "parameter q_learning.alpha must be float, got 'fast'"),
    ("exploration:=greedy", "parameter q_learning.exploration must be random or directed, got 'greedy'"),
    ("reward_timeout_s:=0", "parameter q_learning.reward_timeout_s must be a positive number of seconds, got 0.0"),
    ("robot_namespace:=tb-1", "robot namespace 'tb-1' is not a valid ROS 2 name"),
])
def test_a_bad_ros_parameter_exits_2_naming_it(capsys, test_domain, parameter, named):
    code, _out, err = run(capsys, "--ros-args", "-p", parameter)
    assert code == 2
    assert err.splitlines()[-1].startswith(f"q_learning: error: {named}")


def test_unparsable_ros_arguments_exit_2(capsys, test_domain):
    code, _out, err = run(capsys, "--ros-args", "-p", "alpha")
    assert code == 2
    assert err.splitlines()[-1].startswith("q_learning: error: the ROS arguments are not valid: ")


def test_an_integer_for_a_float_parameter_is_accepted(capsys, test_domain, tmp_path):
    # Accepted: the run gets as far as looking for a simulator, which is not there.
    code, _out, err = run(capsys, "--ros-args", "-p", "alpha:=1", "-p", "discovery_timeout_s:=0.2",
                          "-p", f"robot_namespace:=tbtest{test_domain}", "-p", f"q_matrix_path:={tmp_path / 'q.txt'}")
    assert code == 1
    assert "no reward simulator found within 0.2 s" in err.splitlines()[-1]


def test_defaults_come_from_the_shipped_parameter_file_with_the_shared_section_first():
    defaults = parameter_defaults("q_learning", "q_learning.yaml")
    assert config_file("q_learning.yaml").is_file()
    assert (defaults["robot_namespace"], defaults["alpha"], defaults["gamma"]) == ("", 1.0, 0.8)
    assert "goal" not in defaults
    assert parameter_defaults("reward_simulator", "q_learning.yaml")["goal"] == "pink:3,green:1,blue:2"


@pytest.mark.parametrize("text, named", [
    ("a: [unclosed", "not valid YAML"),
    ("- just\n- a list\n", "expected sections such as '/**:' and 'q_learning:'"),
    ("q_learning:\n  alpha: 1.0\n", "section 'q_learning' has no 'ros__parameters:' mapping"),
])
def test_a_malformed_parameter_file_is_named_in_the_error(tmp_path, text, named):
    path = tmp_path / "q_learning.yaml"
    path.write_text(text)
    with pytest.raises(ParameterFileError, match=f"^{path}: .*") as error:
        parameter_defaults("q_learning", path)
    assert named in str(error.value)
