"""ROS parameters of ``bt_executor`` and ``world_sim`` get the check their YAML field
gets: an out-of-range, non-finite or wrong-type value exits 2 with one line naming
the parameter and its range, before the robot or the world is built; a value the
robot cannot honour (faster than the Create 3) is refused, not clamped."""
import functools
import math
import socket

import pytest
import rclpy
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rclpy.context import Context

from bt_executor.mains import executor_main, mission_sim_main, world_sim_main

from bt_executor.common.config_fields import bounds_of
from bt_executor.common.paths import config_file
from bt_executor.harness.mission_over_dds import reserved_domain
from bt_executor.mission.parameters import Parameters
from bt_executor.ros import executor_node, world_sim_node
from bt_executor.ros.executor_node import EXPOSED_FIELDS, NODE_BOUNDS, ExecutorNode, ExecutorStartError
from bt_executor.ros.parameter_file import parameter_defaults
from bt_executor.ros.world_sim_node import TRUTH_PERIOD, WorldSimNode
from bt_executor.sim.config import REAL_TIME_FACTOR, SEED, SimConfig

from bad_input_support import refused


@pytest.fixture(scope="module")
def domain():
    with reserved_domain() as reserved:
        yield reserved


@pytest.fixture
def built(monkeypatch, domain):
    """Runs with ROS_DOMAIN_ID reserved; lists every robot and world the nodes build."""
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    made = []

    def recording(factory):
        def build(*args, **kwargs):
            made.append(factory.__name__)
            return factory(*args, **kwargs)
        return build

    monkeypatch.setattr(executor_node, "RosRobot", recording(executor_node.RosRobot))
    monkeypatch.setattr(world_sim_node, "SimWorld", recording(world_sim_node.SimWorld))
    return made


@pytest.mark.parametrize("parameter, expected", [
    # From the issue: each was accepted, or ended in a traceback.
    ("max_linear_speed:=-1.0",
     "max_linear_speed must be in (0, 0.306] m/s (the Create 3's limit with safety on), got -1.0"),
    ("max_angular_speed:=0.0", "max_angular_speed must be in (0, 1.9] rad/s (the Create 3's limit), got 0.0"),
    ("tag_size_m:=-0.1", "tag_size_m must be in [0.001, 10] m, got -0.1"),
    ("sensor_lost_after_s:=0.0", "sensor_lost_after_s must be in (0, 60] s, got 0.0"),
    ("tick_rate_hz:=.inf", "tick_rate_hz must be in [2, 100] Hz, got inf"),
    ("mission_timeout_s:=-10.0", "mission_timeout_s must be in (0, 7200] s, got -10.0"),
    # Faster than the base can go: refused, not clamped.
    ("max_linear_speed:=0.5", "max_linear_speed must be in (0, 0.306] m/s"),
    ("max_angular_speed:=2.5", "max_angular_speed must be in (0, 1.9] rad/s"),
    ("tick_rate_hz:=.nan", "tick_rate_hz must be in [2, 100] Hz, got nan"),
    ("command_hold_s:=5.0", "command_hold_s must be in (0, 0.5] s, got 5.0"),
    ("cmd_vel_rate_hz:=1.0", "cmd_vel_rate_hz must be in [2, 100] Hz, got 1.0"),
    ("max_linear_speed:=fast", "max_linear_speed must be float, got 'fast'"),
    ("use_sim_time:=abc", "use_sim_time: Trying to set parameter 'use_sim_time' to 'abc'"),
    ("serve:=localhost", "serve must be HOST:PORT or PORT with a port of 0 to 65535 (0: any free port), "
                         "got 'localhost'"),
    ("serve:=:99999", "serve must be HOST:PORT or PORT"),
])
def test_a_bad_executor_parameter_exits_2_naming_its_range_before_anything_starts(built, q_path, capsys,
                                                                                   parameter, expected):
    error = refused(executor_main.main, ["--ros-args", "-p", f"q_matrix_path:={q_path}", "-p", parameter], capsys)

    assert error.startswith("bt_executor: error: parameter bt_executor.") and expected in error
    assert built == []


def test_a_live_view_address_in_use_exits_2_naming_the_parameter(built, q_path, capsys):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        error = refused(executor_main.main, ["--ros-args", "-p", f"q_matrix_path:={q_path}",
                                             "-p", f"serve:=127.0.0.1:{port}"], capsys)

    assert error.startswith(f"bt_executor: error: parameter bt_executor.serve: cannot serve the live view on "
                            f"127.0.0.1:{port}: "), error


def test_a_report_dir_that_is_a_file_or_holds_frames_of_the_users_exits_2_naming_it(tmp_path, built, q_path, capsys):
    a_file = tmp_path / "report"
    a_file.write_text("not a folder\n")
    theirs = tmp_path / "theirs"
    (theirs / "frames").mkdir(parents=True)
    (theirs / "frames" / "00_holiday.png").write_bytes(b"the user's")

    as_file = refused(executor_main.main, ["--ros-args", "-p", f"q_matrix_path:={q_path}",
                                           "-p", f"report_dir:={a_file}"], capsys)
    over_theirs = refused(executor_main.main, ["--ros-args", "-p", f"q_matrix_path:={q_path}",
                                               "-p", f"report_dir:={theirs}"], capsys)

    assert as_file.startswith(f"bt_executor: error: parameter bt_executor.report_dir {a_file} is a file"), as_file
    assert over_theirs.startswith(f"bt_executor: error: parameter bt_executor.report_dir {theirs}: "
                                  f"{theirs / 'frames' / '00_holiday.png'} was not written by a mission report")
    assert (theirs / "frames" / "00_holiday.png").read_bytes() == b"the user's" and built == []


def test_a_file_value_and_a_parameter_value_get_the_same_check(tmp_path, built, q_path, capsys):
    mission = tmp_path / "mission.yaml"
    mission.write_text(config_file("mission.yaml").read_text().replace("tick_rate_hz: 20.0", "tick_rate_hz: 1000.0"))

    from_file = refused(executor_main.main, ["--ros-args", "-p", f"q_matrix_path:={q_path}",
                                             "-p", f"mission_config:={mission}"], capsys)
    from_parameter = refused(executor_main.main, ["--ros-args", "-p", f"q_matrix_path:={q_path}",
                                                  "-p", "tick_rate_hz:=1000.0"], capsys)

    assert f"{mission}: tick_rate_hz: must be in [2, 100] Hz, got 1000.0" in from_file
    assert "parameter bt_executor.tick_rate_hz must be in [2, 100] Hz, got 1000.0" in from_parameter
    assert built == []


@pytest.mark.parametrize("parameter, expected", [
    # From the issue: an AttributeError traceback each.
    ("seed:=abc", "parameter world_sim.seed must be int, got 'abc'"),
    ("seed:=1.5", "parameter world_sim.seed must be int, got 1.5"),
    ("real_time_factor:=fast", "parameter world_sim.real_time_factor must be float, got 'fast'"),
    # Too large for a ROS 2 integer: it arrives as a float.
    ("seed:=99999999999999999999", "parameter world_sim.seed must be int"),
    ("seed:=-1", "parameter world_sim.seed must be in [0, 9223372036854775807] (a ROS 2 integer parameter), got -1"),
    ("real_time_factor:=.inf", "parameter world_sim.real_time_factor must be in (0, 20], got inf"),
    ("real_time_factor:=0.0", "parameter world_sim.real_time_factor must be in (0, 20], got 0.0"),
    ("truth_period_s:=.nan", "parameter world_sim.truth_period_s must be in (0, 600] s, got nan"),
    ("cmd_vel_stamped:=1", "parameter world_sim.cmd_vel_stamped must be bool, got 1"),
    ("world:=moon", "parameter world_sim.world: must be one of nominal, randomized, got 'moon'"),
    ("use_sim_time:=3", "parameter world_sim.use_sim_time: Trying to set parameter 'use_sim_time' to '3'"),
])
def test_a_bad_world_sim_parameter_exits_2_naming_it_before_the_world_is_built(built, capsys, parameter,
                                                                               expected):
    error = refused(world_sim_main.main, ["--ros-args", "-p", parameter, "-p", "robot_namespace:=tbbad"], capsys)

    assert error.startswith("world_sim: error: ") and expected in error
    assert built == []


def test_mission_sim_refuses_a_seed_world_sim_cannot_take_before_starting_it(q_path, robots, monkeypatch,
                                                                             capsys):
    started = []
    monkeypatch.setattr(mission_sim_main, "run_mission_over_dds", lambda *args, **kwargs: started.append(args))

    error = refused(mission_sim_main.main, ["--ros", "--seed", "99999999999999999999", "--q-matrix", str(q_path)],
                    capsys)

    assert "--seed must be in [0, 9223372036854775807] (a ROS 2 integer parameter), got 99999999999999999999" in error
    assert started == [] and robots == []


# The property: any value for any parameter is refused in one line naming it, or lands
# within its range. Values as they are typed after `-p name:=`.
_WRONG_TYPES = st.sampled_from(["abc", "''", "true", "false", "[1.0, 2.0]", "['a']", "3", "-3", "2.5", "1e400",
                                "99999999999999999999"])
_NON_FINITE = st.sampled_from([".nan", ".inf", "-.inf"])
# Text for a path or a topic is refused by what reads it, naming the file or the name
# rather than the parameter.
_TEXT = {"abc", "''"}


def _yaml_number(value: float) -> str:
    if math.isnan(value):
        return ".nan"
    if math.isinf(value):
        return ".inf" if value > 0 else "-.inf"
    return repr(value)


def _near_and_beyond(bounds) -> st.SearchStrategy[str]:
    """The range's ends, just past them, and far from them."""
    edges = [bounds.low, bounds.high, -bounds.high, 0.0]
    numbers = st.one_of(
        st.sampled_from(edges),
        st.sampled_from(edges).map(lambda edge: math.nextafter(edge, math.inf)),
        st.sampled_from(edges).map(lambda edge: math.nextafter(edge, -math.inf)),
        st.floats(allow_nan=False, allow_infinity=False, width=64),
    )
    if bounds.whole:
        return st.one_of(numbers.map(_yaml_number),
                         st.integers(min_value=-2**63, max_value=2**63 - 1).map(str),
                         st.sampled_from([bounds.low - 1, bounds.high + 1]).map(lambda n: str(int(n))))
    return numbers.map(_yaml_number)


def _values(bounds) -> st.SearchStrategy[str]:
    return st.one_of(_WRONG_TYPES, _NON_FINITE, *([_near_and_beyond(bounds)] if bounds is not None else []))


EXECUTOR_BOUNDS = {**{name: None for name in parameter_defaults("bt_executor", "bt_executor.yaml")},
                   "use_sim_time": None, **NODE_BOUNDS,
                   **{name: bounds_of(Parameters, *path) for name, path in EXPOSED_FIELDS.items()}}
WORLD_SIM_BOUNDS = {"sim_config": None, "robot_namespace": None, "seed": SEED, "faults": None,
                    "real_time_factor": REAL_TIME_FACTOR, "cmd_vel_stamped": None, "truth_path": None,
                    "truth_period_s": TRUTH_PERIOD, "use_sim_time": None}
# Each example starts a node (world_sim builds its world): a few dozen cover every
# parameter with several kinds of value each.
PROPERTY = settings(max_examples=30, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.function_scoped_fixture])


def _parameter_and_value(table):
    return st.sampled_from(sorted(table)).flatmap(
        lambda name: st.tuples(st.just(name), _values(table[name])))


def _build(node_type, refusal, arguments, domain):
    """Builds ``node_type`` with ``arguments``; returns the node, or the refusal's message."""
    context = Context()
    rclpy.init(context=context, domain_id=domain, args=["node", "--ros-args", *arguments])
    try:
        return node_type(context=context), context
    except refusal as error:
        context.try_shutdown()
        return str(error), None


def _assert_refused_naming(message, node_name, name, value):
    assert "\n" not in message and "Traceback" not in message, message
    if value not in _TEXT:
        assert f"parameter {node_name}.{name}" in message, message


@PROPERTY
@given(change=_parameter_and_value(EXECUTOR_BOUNDS))
def test_any_executor_parameter_value_is_refused_in_one_line_or_within_its_range(
        tmp_path, monkeypatch, domain, q_path, change):
    name, value = change
    monkeypatch.chdir(tmp_path)  # a render_tree_dir or path given as text stays here
    arguments = ["-p", f"q_matrix_path:={q_path}"] if name != "q_matrix_path" else []
    node, context = _build(ExecutorNode, ExecutorStartError, [*arguments, "-p", f"{name}:={value}"], domain)
    if context is None:
        _assert_refused_naming(node, "bt_executor", name, value)
        return
    try:
        for parameter, bounds in NODE_BOUNDS.items():
            assert bounds.problem(node.get_parameter(parameter).value) is None, parameter
        for parameter, path in EXPOSED_FIELDS.items():
            in_force = functools.reduce(getattr, path, node.parameters)
            assert bounds_of(Parameters, *path).problem(in_force) is None, (parameter, in_force)
        assert isinstance(node.get_parameter("cmd_vel_stamped").value, bool)
    finally:
        node.destroy_node()
        context.try_shutdown()


@PROPERTY
@given(change=_parameter_and_value(WORLD_SIM_BOUNDS))
def test_any_world_sim_parameter_value_is_refused_in_one_line_or_within_its_range(
        tmp_path, monkeypatch, domain, change):
    name, value = change
    monkeypatch.chdir(tmp_path)  # a truth_path given as text is written here
    node, context = _build(WorldSimNode, ValueError, ["-p", f"{name}:={value}", "-p", "robot_namespace:=tbprop"]
                           if name != "robot_namespace" else ["-p", f"{name}:={value}"], domain)
    if context is None:
        _assert_refused_naming(node, "world_sim", name, value)
        return
    try:
        assert SEED.problem(node.world.seed) is None and isinstance(node.world.seed, int)
        assert REAL_TIME_FACTOR.problem(node.get_parameter("real_time_factor").value) is None
        assert TRUTH_PERIOD.problem(node.get_parameter("truth_period_s").value) is None
        assert isinstance(node.get_parameter("cmd_vel_stamped").value, bool)
    finally:
        node.destroy_node()
        context.try_shutdown()


def test_the_shipped_defaults_lie_within_their_ranges():
    defaults = parameter_defaults("bt_executor", "bt_executor.yaml")
    assert all(bounds.problem(defaults[name]) is None for name, bounds in NODE_BOUNDS.items())
    node = SimConfig.load().node
    assert SEED.problem(node.seed) is None and REAL_TIME_FACTOR.problem(node.real_time_factor) is None
    assert TRUTH_PERIOD.problem(world_sim_node.TRUTH_PERIOD_S) is None
