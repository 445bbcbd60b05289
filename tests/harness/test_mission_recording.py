"""mission_sim --record writes the run's topics to an MCAP file in the rosbag2 layout:
what the robot saw and was told, under its namespace, at the times it happened, as CDR
messages that deserialise with rclpy."""
import contextlib
import io
import json
from collections import Counter, defaultdict

import cv2
import numpy as np
import py_trees
import pytest
from geometry_msgs.msg import TwistStamped
from mcap.reader import make_reader
from nav_msgs.msg import Odometry
from q_learning_interfaces.msg import RobotMoveObjectToTag
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import CameraInfo, CompressedImage, JointState, LaserScan
from trajectory_msgs.msg import JointTrajectory

from bt_executor.mains import mission_sim_main
from bt_executor.mission.parameters import load_parameters
from bt_executor.qtable.q_matrix_io import save_q_matrix
from bt_executor.qtable.training import train_offline
from bt_executor.robot.types import ARM_JOINTS, GRIPPER_JOINT
from bt_executor.sim.config import SimConfig

# Its module fixture records a whole mission.
pytestmark = pytest.mark.slow

TYPES = {
    "/tb07/oakd/rgb/preview/image_raw/compressed": CompressedImage,
    "/tb07/oakd/rgb/preview/camera_info": CameraInfo,
    "/tb07/scan": LaserScan,
    "/tb07/odom": Odometry,
    "/joint_states": JointState,  # the arm's names are in the root namespace, as on the robot
    "/tb07/cmd_vel": TwistStamped,
    "/arm_controller/joint_trajectory": JointTrajectory,
    "/tb07/q_learning/robot_action": RobotMoveObjectToTag,
}


def type_name(cls):
    return f"{cls.__module__.split('.')[0]}/msg/{cls.__name__}"


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    """One fault-free mission recorded; returns its report, stdout and messages by topic (in file order)."""
    folder = tmp_path_factory.mktemp("recording")
    q_path = save_q_matrix(folder / "q.txt", train_offline().q)
    path = folder / "bags" / "run.mcap"
    py_trees.blackboard.Blackboard.clear()
    stdout = io.StringIO()
    with contextlib.redirect_stdout(stdout):
        code = mission_sim_main.main(["--seed", "1", "--q-matrix", str(q_path), "--record", str(path),
                                      "--namespace", "tb07", "--json"])
    lines = stdout.getvalue().strip().splitlines()
    report = json.loads(lines[-1])
    assert code == 0 and report["success"], report["failure_reason"]
    messages = defaultdict(list)
    order = []
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        header = reader.get_header()
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            assert schema.encoding == "ros2msg" and channel.message_encoding == "cdr"
            assert schema.name == type_name(TYPES[channel.topic]), channel.topic
            order.append(message.log_time)
            messages[channel.topic].append((message.log_time * 1e-9,
                                            deserialize_message(message.data, TYPES[channel.topic])))
    return {"path": path, "report": report, "lines": lines, "header": header, "messages": messages,
            "order": order, "folder": folder}


def test_every_topic_is_there_under_the_namespace_in_time_order(bag):
    assert bag["header"].profile == "ros2"
    assert set(bag["messages"]) == set(TYPES)
    assert bag["order"] == sorted(bag["order"])
    total = sum(len(m) for m in bag["messages"].values())
    assert f"wrote {bag['path']} ({total} messages)" in bag["lines"]
    assert not [p for p in bag["path"].parent.iterdir() if p.name.endswith(".partial")]


def test_sensor_counts_follow_their_rates_over_the_run(bag):
    config, report, messages = SimConfig.load(), bag["report"], bag["messages"]
    seconds = report["sim_seconds"]
    camera = messages["/tb07/oakd/rgb/preview/image_raw/compressed"]
    assert len(camera) == len(messages["/tb07/oakd/rgb/preview/camera_info"])
    assert len(camera) == pytest.approx(seconds * config.camera.rate_hz, rel=0.05)
    assert len(messages["/tb07/scan"]) == pytest.approx(seconds * config.lidar.rate_hz, rel=0.05)
    assert len(messages["/tb07/odom"]) == pytest.approx(report["ticks"], rel=0.05)
    sent = [(logged, msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9)
            for logged, msg in messages["/tb07/cmd_vel"]]
    assert all(logged == pytest.approx(stamp, abs=1e-6) for logged, stamp in sent)  # stamped when sent
    assert sent[-1][0] == pytest.approx(seconds, abs=0.1)  # the final stop, when the tree ended
    for topic in ("/tb07/oakd/rgb/preview/image_raw/compressed", "/tb07/scan", "/tb07/odom", "/joint_states"):
        stamps = [msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9 for _, msg in messages[topic]]
        assert stamps == sorted(stamps) and len(set(stamps)) == len(stamps), topic  # each record once
        assert all(stamp <= logged + 1e-9 for stamp, (logged, _) in zip(stamps, messages[topic]))


def test_messages_carry_what_the_robot_saw(bag):
    messages = bag["messages"]
    _, image_msg = messages["/tb07/oakd/rgb/preview/image_raw/compressed"][10]
    image = cv2.imdecode(np.frombuffer(bytes(image_msg.data), np.uint8), cv2.IMREAD_COLOR)
    _, info = messages["/tb07/oakd/rgb/preview/camera_info"][10]
    assert image_msg.format == "jpeg" and image.shape == (info.height, info.width, 3)
    assert info.header.stamp == image_msg.header.stamp and info.k[0] > 0
    _, scan = messages["/tb07/scan"][5]
    assert scan.header.frame_id == "rplidar_link" and len(scan.ranges) > 100 and scan.angle_increment > 0
    _, joints = messages["/joint_states"][-1]
    assert set(joints.name) == {*ARM_JOINTS, GRIPPER_JOINT}
    final = dict(zip(joints.name, joints.position))
    stow = load_parameters().arm.pose("stow")
    assert [final[j] for j in ARM_JOINTS] == pytest.approx(stow, abs=0.02)  # recorded after the stow settled


def test_commands_are_what_the_robot_was_told(bag):
    messages, report = bag["messages"], bag["report"]
    actions = [(msg.robot_object, msg.tag_id) for _, msg in messages["/tb07/q_learning/robot_action"]]
    assert actions == [tuple(action) for action in report["actions"]]
    velocities = [(msg.twist.linear.x, msg.twist.angular.z) for _, msg in messages["/tb07/cmd_vel"]]
    assert velocities[-1] == (0.0, 0.0) and any(linear > 0.05 for linear, _ in velocities)
    assert Counter(msg.header.frame_id for _, msg in messages["/tb07/cmd_vel"]) == {"base_link": len(velocities)}
    _, last_arm = messages["/arm_controller/joint_trajectory"][-1]
    assert list(last_arm.joint_names) == list(ARM_JOINTS)
    assert list(last_arm.points[-1].positions) == pytest.approx(load_parameters().arm.pose("stow"))


def test_an_interrupted_run_keeps_what_was_recorded(bag, monkeypatch, capsys):
    from bt_executor.sim.world import SimWorld

    step = SimWorld.step

    def interrupted(world, dt):
        if world.time > 3.0:
            raise KeyboardInterrupt
        step(world, dt)

    monkeypatch.setattr(SimWorld, "step", interrupted)
    path = bag["folder"] / "interrupted.mcap"
    assert mission_sim_main.main(["--seed", "1", "--q-matrix", str(bag["folder"] / "q.txt"),
                                  "--record", str(path)]) == 130
    with open(path, "rb") as stream:
        summary = make_reader(stream).get_summary()
    topics = {channel.topic: summary.statistics.channel_message_counts[cid]
              for cid, channel in summary.channels.items()}
    assert topics["/tb10/cmd_vel"] > 0 and topics["/tb10/odom"] == pytest.approx(60, abs=3)
    assert "interrupted" in capsys.readouterr().err
