"""An HSV (perception) file with a hue outside OpenCV's 0..180 is refused with one line
naming the file and the key, before the robot moves."""
import pytest

from bt_executor.common.paths import config_file
from bt_executor.mains import mission_sim_main
from bt_executor.perception.config_fields import PerceptionConfigError
from bt_executor.perception.perception_config import load_perception_config

from bad_input_support import refused


def perception_file(tmp_path, old, new):
    text = config_file("perception.yaml").read_text()
    assert old in text
    path = tmp_path / "perception.yaml"
    path.write_text(text.replace(old, new))
    return path


@pytest.mark.parametrize("hue", ["[140, 200]", "[-5, 171]"])
def test_a_hue_out_of_range_is_refused_by_mission_sim(tmp_path, q_path, robots, capsys, hue):
    path = perception_file(tmp_path, "hue: [140, 171]", f"hue: {hue}")

    error = refused(mission_sim_main.main, ["--q-matrix", str(q_path), "--hsv", str(path)], capsys)

    assert str(path) in error and "pink" in error and "hue" in error
    assert robots == []


def test_the_loader_names_the_colour_and_the_range(tmp_path):
    path = perception_file(tmp_path, "hue: [90, 128]", "hue: [90, 181]")

    with pytest.raises(PerceptionConfigError) as raised:
        load_perception_config(path)

    message = str(raised.value)
    assert str(path) in message and "blue" in message and "181" in message
