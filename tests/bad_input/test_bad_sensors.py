"""A sensor topic that never arrives ends the mission with a reason naming the sensor,
and the robot is left stopped: zero velocity last, the arm stopped and sent to stow."""
import pytest

from bt_executor.harness.mission_runner import load_parameters, run_mission

from bad_input_support import CommandLog


def deaf_to(sensor):
    """A robot class whose ``latest_<sensor>`` never delivers anything."""
    return type(f"No{sensor.title()}", (CommandLog,), {f"latest_{sensor}": lambda self: None})


@pytest.mark.parametrize("sensor, named", [
    ("camera", "no camera received"),
    ("scan", "no scan received"),
    ("odometry", "no odometry received"),
])
def test_a_silent_sensor_fails_the_mission_and_stops_the_robot(trained_q, sensor, named):
    run = run_mission(0, trained_q, robot_factory=deaf_to(sensor))

    report = run.report
    assert not report.success and report.tree_status == "FAILURE"
    assert named in report.failure_reason
    lost_after = load_parameters().mission.sensors.lost_after_s
    assert lost_after <= report.sim_seconds < lost_after + 1.0  # given up on when the limit ran out
    robot = run.robot
    assert robot.velocities[-1] == (0.0, 0.0)
    assert robot.trajectories[-1].points[-1].positions == pytest.approx(load_parameters().arm.pose("stow"))
    assert run.world.latest_odometry().linear == 0.0 and run.world.latest_odometry().angular == 0.0


def test_without_joint_states_the_arm_is_stopped_where_it_is(trained_q):
    run = run_mission(0, trained_q, robot_factory=deaf_to("joint_states"))

    assert not run.report.success and "no joint states received" in run.report.failure_reason
    robot = run.robot
    assert robot.velocities[-1] == (0.0, 0.0)
    # No joint states: nothing to hold the arm at nor to plan a stow from, and an
    # empty trajectory would be rejected by the controller, so none is sent.
    assert robot.trajectories == []
    assert run.world.latest_odometry().linear == 0.0
