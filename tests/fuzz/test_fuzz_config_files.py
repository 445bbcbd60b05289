"""Fuzzing the YAML config loaders (perception/HSV, mission, arm, robot geometry): any text, and any one
value of a shipped file changed to anything, gives a checked config or a ValueError
naming the file, never another exception.

Cases hypothesis found while this was written are kept below as explicit examples.
"""
import pytest
import yaml
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from bt_executor.common.paths import config_file
from bt_executor.mission.mission_config import load_mission_config
from bt_executor.motion.arm_config import load_arm_config
from bt_executor.perception.perception_config import load_perception_config
from bt_executor.robot.geometry import load_robot_geometry

LOADERS = {
    "perception.yaml": load_perception_config,
    "mission.yaml": load_mission_config,
    "arm.yaml": load_arm_config,
    "robot_geometry.yaml": load_robot_geometry,
}
FUZZ = settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])

ANY_VALUE = st.one_of(
    st.none(), st.booleans(), st.integers(min_value=-10**12, max_value=10**12),
    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=6),
    st.lists(st.integers(min_value=-400, max_value=400), max_size=6),
    st.dictionaries(st.text(max_size=4), st.integers(), max_size=2),
)


def leaf_paths(node, prefix=()):
    """Every path to a scalar or a list in a parsed YAML document."""
    if isinstance(node, dict):
        for key, value in node.items():
            yield from leaf_paths(value, (*prefix, key))
    elif isinstance(node, list):
        yield prefix
        for index, value in enumerate(node):
            yield from leaf_paths(value, (*prefix, index))
    else:
        yield prefix


SHIPPED = {name: yaml.safe_load(config_file(name).read_text()) for name in LOADERS}
PATHS = [(name, path) for name, data in SHIPPED.items() for path in leaf_paths(data) if path]


def replaced(data, path, value):
    copy = yaml.safe_load(yaml.safe_dump(data))
    node = copy
    for key in path[:-1]:
        node = node[key]
    if value is DELETE:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return copy


DELETE = object()


def load_or_refuse(name, path):
    """Loads ``path`` with the loader for ``name``; a refusal must name the file."""
    try:
        return LOADERS[name](path)
    except ValueError as error:
        assert str(path) in str(error), str(error)
        assert "Traceback" not in str(error)
        return None


@FUZZ
@given(target=st.sampled_from(PATHS), value=st.one_of(ANY_VALUE, st.just(DELETE)))
@example(target=("perception.yaml", ("colours", "pink", "hue", 1)), value=181)
@example(target=("perception.yaml", ("colours", "pink", "hue")), value=[float("nan"), 10.0])
@example(target=("mission.yaml", ("tick_rate_hz",)), value=float("inf"))
@example(target=("arm.yaml", ("arm", "poses", "stow")), value=[0.0, 0.0, 0.0])
@example(target=("arm.yaml", ("arm", "max_velocity", 0)), value=-0.0)
def test_one_changed_value_loads_or_is_refused_naming_the_file(tmp_path, target, value):
    name, path = target
    changed = tmp_path / name
    try:
        text = yaml.safe_dump(replaced(SHIPPED[name], path, value))
    except (KeyError, IndexError, TypeError):
        return  # the path no longer exists after an earlier change of shape
    changed.write_text(text)
    loaded = load_or_refuse(name, changed)
    if loaded is not None and name == "perception.yaml":
        # What loads is usable: every bound an integer on OpenCV's HSV scale.
        for colour_range in loaded.hsv.ranges:
            for bounds, top in ((colour_range.hue, 180), (colour_range.saturation, 255), (colour_range.value, 255)):
                assert all(isinstance(b, int) and 0 <= b <= top for b in bounds), colour_range


@FUZZ
@given(name=st.sampled_from(sorted(LOADERS)), text=st.text(max_size=200))
@example(name="mission.yaml", text="tick_rate_hz: [20")
@example(name="perception.yaml", text="- a list\n- not a mapping\n")
@example(name="arm.yaml", text="\x00")
@example(name="mission.yaml", text="")
def test_any_text_loads_or_is_refused_naming_the_file(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    load_or_refuse(name, path)


@pytest.mark.parametrize("name", sorted(LOADERS))
def test_the_shipped_files_load(name):
    assert LOADERS[name](config_file(name)) is not None
