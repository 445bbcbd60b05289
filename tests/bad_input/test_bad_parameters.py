"""Malformed parameters (a mission.yaml with a bad value, a fault that does not exist,
a negative seed, impossible campaign sizes, a bad namespace) are refused with one line
naming the file or option and the problem, before the robot moves."""
import pytest

from bt_executor.common.paths import config_file
from bt_executor.mains import mission_sim_main

from bad_input_support import refused


@pytest.mark.parametrize("old, new, expected", [
    ("tick_rate_hz: 20.0", "tick_rate_hz: fast", "tick_rate_hz: expected a finite number, got 'fast'"),
    ("tick_rate_hz: 20.0", "tick_rate_hz: -3", "tick_rate_hz: must be in [2, 100] Hz, got -3"),
    # A rate the simulator would step for ever, one that wastes the mission between ticks.
    ("tick_rate_hz: 20.0", "tick_rate_hz: 1000000.0", "tick_rate_hz: must be in [2, 100] Hz, got 1000000.0"),
    ("tick_rate_hz: 20.0", "tick_rate_hz: 0.01", "tick_rate_hz: must be in [2, 100] Hz, got 0.01"),
    ("tick_rate_hz: 20.0", "tick_rate_hz: .nan", "tick_rate_hz: must be in [2, 100] Hz, got nan"),
    ("glimpse_turn_fraction: 0.4", "glimpse_turn_fraction: 7.0",
     "search.glimpse_turn_fraction: must be in (0, 1], got 7.0"),
    ("cruise_speed: 0.30", "cruise_speed: 0.5",
     "approach_tube.cruise_speed: must be in (0, 0.306] m/s (the Create 3's limit with safety on), got 0.5"),
    ("turn_speed: 1.5", "turn_speed: 3.0", "search.turn_speed: must be in (0, 1.9] rad/s (the Create 3's limit)"),
    ("mission_s: 1500.0", "mission_s: -10.0", "timeouts.mission_s: must be in (0, 7200] s, got -10.0"),
    ("confirm_frames: 2", "confirm_frames: 2.5", "search.confirm_frames: expected an integer, got 2.5"),
    ("tick_rate_hz: 20.0", "tick_rate_hz: [20", "not valid YAML"),
])
def test_a_mission_yaml_with_a_bad_value_names_the_file_and_key(tmp_path, q_path, robots, capsys, old, new,
                                                                 expected):
    text = config_file("mission.yaml").read_text()
    assert old in text
    path = tmp_path / "mission.yaml"
    path.write_text(text.replace(old, new))

    error = refused(mission_sim_main.main, ["--q-matrix", str(q_path), "--mission-config", str(path)], capsys)

    assert str(path) in error and expected in error
    assert robots == []


@pytest.mark.parametrize("argv, expected", [
    (["--faults", "gremlins"], "unknown fault 'gremlins'; valid faults: grasp_slip"),
    (["--faults", "grasp_slip,all"], "unknown fault 'all'"),
    (["--seed", "-1"], "--seed must be in [0, 9223372036854775807] (a ROS 2 integer parameter), got -1"),
    # world_sim takes the seed as a ROS 2 integer: a larger one is refused before anything starts.
    (["--ros", "--seed", "99999999999999999999"], "--seed must be in [0, 9223372036854775807]"),
    (["--seed", "9223372036854775808"], "--seed must be in [0, 9223372036854775807]"),
    (["--campaign", "3", "--first-seed", "9223372036854775806"],
     "--first-seed 9223372036854775806 with --campaign 3 runs seeds beyond [0, 9223372036854775807]"),
    (["--seed", "three"], "argument --seed: invalid int value: 'three'"),
    (["--campaign", "0"], "--campaign must be at least 1 mission, got 0"),
    (["--campaign", "3", "--first-seed", "-4"], "--first-seed must be in [0, 9223372036854775807]"),
    (["--campaign", "3", "--jobs", "0"], "--jobs must be at least 1, got 0"),
    (["--campaign", "3", "--record"], "--record, --hsv and --mission-config apply to a single mission"),
    (["--namespace", "9lives", "--record"], "robot namespace '9lives' is not a valid ROS 2 name"),
    (["--ros", "--jobs", "2", "--campaign", "2"], "--ros runs with the shipped configuration and --jobs 1"),
    (["--speed", "11"], "unrecognized arguments: --speed 11"),
    (["--backend", "ray"], "--backend, --ray-address, --resume and --set apply to --campaign"),
    (["--campaign", "2", "--ray-address", "127.0.0.1:6379"], "--ray-address needs --backend ray"),
    (["--campaign", "2", "--backend", "ray", "--jobs", "2"], "--backend ray runs in-process missions"),
    (["--campaign", "2", "--backend", "dask"], "argument --backend: invalid choice: 'dask'"),
    (["--campaign", "2", "--resume"], "--resume needs --out"),
    (["--set", "mission.tick_rate_hz=10"], "--backend, --ray-address, --resume and --set apply to --campaign"),
    (["--campaign", "2", "--ros", "--set", "mission.tick_rate_hz=10"], "--ros runs the shipped one"),
    (["--campaign", "2", "--backend", "ray", "--retries", "-1"], "--retries must be at least 0, got -1"),
])
def test_a_bad_option_is_refused_in_one_line(q_path, robots, capsys, argv, expected):
    error = refused(mission_sim_main.main, [*argv, "--q-matrix", str(q_path)], capsys)

    assert error.startswith("mission_sim: bad input: ") and expected in error
    assert robots == []
