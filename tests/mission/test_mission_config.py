"""mission.yaml: the shipped file loads; bad files are refused naming the file and key."""
import pytest

from bt_executor.common.paths import config_file
from bt_executor.mission.mission_config import MissionConfigError, load_mission_config


def _write(tmp_path, text):
    path = tmp_path / "mission.yaml"
    path.write_text(text)
    return path


def test_the_shipped_file_loads():
    config = load_mission_config()
    assert config.tick_period == pytest.approx(1.0 / config.tick_rate_hz)
    assert config.approach_tube.stop_range < config.approach_tag.stop_range
    assert isinstance(config.search.confirm_frames, int)


def test_a_missing_file_is_named(tmp_path):
    with pytest.raises(MissionConfigError, match="nope.yaml: file not found"):
        load_mission_config(tmp_path / "nope.yaml")


def test_a_missing_key_is_named(tmp_path):
    text = config_file("mission.yaml").read_text().replace("  stop_range: 0.46\n", "")
    with pytest.raises(MissionConfigError, match=r"mission.yaml: approach_tag.stop_range: missing"):
        load_mission_config(_write(tmp_path, text))


def test_an_unknown_key_is_named(tmp_path):
    text = config_file("mission.yaml").read_text() + "\nspeed_of_light: 3.0e8\n"
    with pytest.raises(MissionConfigError, match="unknown key speed_of_light"):
        load_mission_config(_write(tmp_path, text))


@pytest.mark.parametrize("value, problem", [("-1", r"must be in \[1, 100\] frames, got -1"),
                                            ("fast", "expected an integer, got 'fast'"),
                                            ("2.5", "expected an integer, got 2.5")])
def test_a_bad_value_is_named(tmp_path, value, problem):
    text = config_file("mission.yaml").read_text().replace("  confirm_frames: 2\n", f"  confirm_frames: {value}\n")
    with pytest.raises(MissionConfigError, match=f"search.confirm_frames: {problem}"):
        load_mission_config(_write(tmp_path, text))


def test_invalid_yaml_is_reported(tmp_path):
    with pytest.raises(MissionConfigError, match="not valid YAML"):
        load_mission_config(_write(tmp_path, "tick_rate_hz: [1, 2\n"))


def test_a_carry_pose_the_arm_does_not_know_is_refused(tmp_path):
    from bt_executor.mission.parameters import load_parameters

    text = config_file("mission.yaml").read_text().replace("  carry_pose: stow\n", "  carry_pose: juggle\n")
    with pytest.raises(MissionConfigError, match="arm.carry_pose 'juggle' is not a pose of the arm config"):
        load_parameters(mission_path=_write(tmp_path, text))


def test_every_number_is_declared_with_a_range_that_holds_the_shipped_value():
    import dataclasses
    from typing import get_type_hints

    from bt_executor.mission.mission_config import MissionConfig
    from bt_executor.common.config_fields import bounds_of

    def check(record, record_type):
        hints = get_type_hints(record_type)
        for field in dataclasses.fields(record_type):
            value = getattr(record, field.name)
            if dataclasses.is_dataclass(hints[field.name]):
                check(value, hints[field.name])
            elif hints[field.name] is not str:
                bounds = bounds_of(record_type, field.name)
                assert bounds.problem(value) is None, (field.name, value)
                assert bounds.whole == (hints[field.name] is int), field.name
                assert type(value) is hints[field.name], field.name

    check(load_mission_config(), MissionConfig)


def test_the_operator_is_none_by_default_and_a_word_other_than_none_or_ask_is_refused(tmp_path):
    assert load_mission_config().operator == "none"
    text = config_file("mission.yaml").read_text().replace("\noperator: none\n", "\noperator: maybe\n")
    with pytest.raises(MissionConfigError, match="mission.yaml: operator: must be one of none, ask, got 'maybe'"):
        load_mission_config(_write(tmp_path, text))
