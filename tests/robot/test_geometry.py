"""The robot's geometry: one checked file, whose camera, lidar and arm both the tree and the
simulator take."""
import math
from pathlib import Path

import pytest
import yaml

from bt_executor.common.paths import config_file
from bt_executor.mission.parameters import load_parameters
from bt_executor.perception.lidar_range import range_at_bearing
from bt_executor.robot.geometry import GeometryError, load_robot_geometry
from bt_executor.sim.arm import gripper_pose
from bt_executor.sim.config import SimConfig, SimConfigError
from bt_executor.sim.world import SimWorld


def _write(tmp_path: Path, change) -> Path:
    data = yaml.safe_load(config_file("robot_geometry.yaml").read_text())
    change(data)
    path = tmp_path / "robot_geometry.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_the_shipped_file_has_a_stock_turtlebot4s_camera_behind_the_centre_and_create3_cliff_sensors():
    geometry = load_robot_geometry()
    # turtlebot4_description: bracket -0.118 + OAK-D 0.0584 ahead; 0.0642 + 0.03 + 0.05257 + 0.09676 up.
    assert geometry.camera.forward == pytest.approx(-0.118 + 0.0584, abs=1e-4)
    assert geometry.camera.height == pytest.approx(0.0642 + 0.03 + 0.05257 + 0.09676, abs=1e-4)
    assert geometry.camera.tilt == 0.0
    # The same file: the RPLIDAR turned by pi/2 on the shell, so the robot's front is at -pi/2 in the scan.
    assert geometry.lidar_yaw == pytest.approx(math.pi / 2)
    assert geometry.scan_front_angle == pytest.approx(-math.pi / 2)
    # create3_sim's create3.urdf.xacro: front pair at (0.16, +-0.045), side pair at (0.06, +-0.145).
    assert geometry.cliff_sensors == {"cliff_front_left": (0.16, 0.045), "cliff_front_right": (0.16, -0.045),
                                      "cliff_side_left": (0.06, 0.145), "cliff_side_right": (0.06, -0.145)}


def test_the_tree_and_the_simulator_take_the_same_measured_file(tmp_path):
    def measured(data):
        data["camera"].update(forward=0.05, height=0.21)
        data["lidar"]["height"] = 0.17
        data["arm"].update(base_forward=0.04, base_height=0.12)

    path = _write(tmp_path, measured)
    tree = load_parameters(geometry_path=path).geometry
    sim = SimConfig.load(geometry_path=path)
    assert (tree.camera.forward, tree.camera.height) == (sim.camera.mount_forward, sim.camera.mount_height) \
        == (0.05, 0.21)
    assert sim.lidar.height == tree.lidar_height == 0.17
    assert (sim.arm.mount.base_forward, sim.arm.mount.base_height) == (tree.arm.base_forward, tree.arm.base_height) == (0.04, 0.12)
    # The arm base's place moves the simulated gripper with it.
    shipped = SimConfig.load()
    grasp = sim.arm.limits.poses["grasp"]
    assert gripper_pose(grasp, sim.arm.mount).x - gripper_pose(grasp, shipped.arm.mount).x == pytest.approx(0.04)
    assert gripper_pose(grasp, sim.arm.mount).z - gripper_pose(grasp, shipped.arm.mount).z == pytest.approx(0.02)


@pytest.mark.parametrize("change, message", [
    (lambda d: d["camera"].update(tilt=0.3), "camera.tilt: must be 0"),
    (lambda d: d["camera"].update(height=-0.1), "camera.height"),
    (lambda d: d["camera"].update(mount="front"), "unknown key mount in camera; expected forward, height, tilt"),
    (lambda d: d["arm"].pop("link3"), "arm.link3"),
    (lambda d: d.pop("lidar"), "lidar"),
    (lambda d: d["lidar"].pop("yaw"), "lidar.yaw"),
    (lambda d: d.update(cliff_sensors={}), "cliff_sensors: must name at least one sensor"),
])
def test_a_bad_geometry_file_is_refused_naming_the_file_and_key(tmp_path, change, message):
    path = _write(tmp_path, change)
    with pytest.raises(GeometryError, match=message) as refused:
        load_robot_geometry(path)
    assert str(refused.value).startswith(str(path))
    with pytest.raises(SimConfigError, match=message):
        SimConfig.load(geometry_path=path)


def test_the_tree_reads_the_scan_where_the_simulator_turned_the_lidar(tmp_path):
    # A lidar mounted facing forward (yaw 0): the simulator's scan puts the robot's front
    # at angle 0 and the tree looks for it there, both from the one geometry file.
    path = _write(tmp_path, lambda data: data["lidar"].update(yaw=0.0))
    tree = load_parameters(geometry_path=path)
    sim_config = SimConfig.load(geometry_path=path)
    assert sim_config.lidar.mount_yaw == 0.0 == -tree.geometry.scan_front_angle
    world = SimWorld(sim_config, seed=0)
    world.set_robot_pose(0.0, 0.0, 0.0)
    for name, (x, y) in zip(("pink", "green", "blue"), ((0.8, 0.0), (0.0, 1.2), (-1.0, -1.0))):
        world.set_tube(name, x, y)
    world.step(1.0 / sim_config.lidar.rate_hz + 0.02)
    window = tree.perception.lidar.window_rad
    ahead = range_at_bearing(world.latest_scan(), 0.0, window, tree.geometry.scan_front_angle)
    left = range_at_bearing(world.latest_scan(), math.pi / 2, window, tree.geometry.scan_front_angle)
    assert ahead == pytest.approx(0.8 - sim_config.tubes.radius, abs=0.02)
    assert left == pytest.approx(1.2 - sim_config.tubes.radius, abs=0.02)
