"""A sweep's --set options: any config key as <file>.<dotted key>, several values, the
product of several options; each combination's configuration is checked by the
mission's own loaders before anything runs, and a bad one is named."""
import pytest

from bt_executor.common.config_bundle import ConfigBundle
from bt_executor.harness.sweep import Sweep, SweepError, configured, parse_sets
from bt_executor.mission.mission_config import load_mission_config


def test_several_sets_give_the_product_of_their_values_last_fastest():
    sweep = parse_sets(["mission.approach_tag.cruise_speed=0.20,0.25", "mission.search.turn_speed=0.5,0.9"])
    assert sweep.keys == ("mission.approach_tag.cruise_speed", "mission.search.turn_speed")
    assert sweep.combinations() == [
        {"mission.approach_tag.cruise_speed": 0.2, "mission.search.turn_speed": 0.5},
        {"mission.approach_tag.cruise_speed": 0.2, "mission.search.turn_speed": 0.9},
        {"mission.approach_tag.cruise_speed": 0.25, "mission.search.turn_speed": 0.5},
        {"mission.approach_tag.cruise_speed": 0.25, "mission.search.turn_speed": 0.9}]
    assert Sweep().combinations() == [{}]


@pytest.mark.parametrize("texts, words", [
    (["mission.approach_tag.cruise_speed"], "--set mission.approach_tag.cruise_speed: expected KEY=VALUE"),
    (["mission.approach_tag.cruise_speed="], "expected KEY=VALUE"),
    (["=0.2"], "expected KEY=VALUE"),
    (["mission.tick_rate_hz=10", "mission.tick_rate_hz=20"], "--set mission.tick_rate_hz is given twice"),
])
def test_a_set_that_cannot_be_read_is_refused(texts, words):
    with pytest.raises(SweepError, match=words):
        parse_sets(texts)


def test_a_combination_is_shipped_with_its_values_set():
    bundle = configured(ConfigBundle.shipped(), {"mission.approach_tag.cruise_speed": 0.3})
    with bundle.in_use():
        assert load_mission_config().approach_tag.cruise_speed == pytest.approx(0.3)


@pytest.mark.parametrize("settings, words", [
    ({"mission.approach_tag.cruise_speed": 0.5},
     "--set mission.approach_tag.cruise_speed=0.5: config/mission.yaml: approach_tag.cruise_speed: must be in "
     "(0, 0.306] m/s"),
    ({"sim.camera.width": "wide"}, "--set sim.camera.width=wide: config/sim.yaml"),
    ({"sim.randomized.arena_x": [1.0, 3.0]},
     "--set sim.randomized.arena_x=[1.0, 3.0]: config/sim.yaml: randomized.arena_x: must lie strictly between 2 and 10"),
    ({"mission.approach_tag.cruise_sped": 0.2},
     "--set mission.approach_tag.cruise_sped: config/mission.yaml has no key"),
])
def test_a_value_the_loaders_refuse_is_named_with_its_file_and_key(settings, words):
    with pytest.raises(SweepError) as error:
        configured(ConfigBundle.shipped(), settings)
    assert str(error.value).startswith(words), str(error.value)
