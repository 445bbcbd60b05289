"""Messages become plain records at the edge, and bad messages are named, not crashed on."""
import math

import cv2
import numpy as np
import pytest
from builtin_interfaces.msg import Time
from irobot_create_msgs.msg import HazardDetection, HazardDetectionVector
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CameraInfo, CompressedImage, Image, JointState, LaserScan

from bt_executor.robot.types import Hazard, Hazards, JointTrajectory, TrajectoryPoint
from bt_executor.ros import message_records as records
from bt_executor.ros.ros_conversions import hazards_msg

TOPIC = "/tb01/some_topic"


def test_seconds_and_duration_round_trip():
    assert records.seconds(Time(sec=12, nanosec=500_000_000)) == pytest.approx(12.5)
    d = records.duration(1.9999999999)
    assert (d.sec, d.nanosec) == (2, 0)
    d = records.duration(0.25)
    assert (d.sec, d.nanosec) == (0, 250_000_000)


def test_camera_info_without_focal_length_is_refused():
    with pytest.raises(records.MessageError, match=f"{TOPIC}: camera_info has no positive focal length"):
        records.camera_matrix_from_info(CameraInfo(), TOPIC)


def test_compressed_jpeg_decodes_to_the_image_sent():
    image = np.zeros((250, 250, 3), np.uint8)
    image[:, 125:] = (200, 90, 30)
    ok, data = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, 95])
    msg = CompressedImage(format="jpeg", data=data.tobytes())
    msg.header.stamp = Time(sec=3, nanosec=0)
    k = np.array([[180.0, 0, 125], [0, 180.0, 125], [0, 0, 1]])
    frame = records.camera_frame_from_msg(msg, k, TOPIC)
    assert frame.stamp == 3.0 and frame.image.shape == (250, 250, 3)
    assert np.abs(frame.image[125, 200].astype(int) - (200, 90, 30)).max() < 12
    assert np.abs(frame.image[125, 20].astype(int)).max() < 12


@pytest.mark.parametrize("data, message", [(b"", "empty image data"), (b"\xff\xd8garbage", TOPIC)])
def test_empty_or_corrupt_images_name_the_topic(data, message):
    with pytest.raises(records.MessageError, match=message):
        records.camera_frame_from_msg(CompressedImage(format="jpeg", data=data), np.eye(3), TOPIC)


def test_a_raw_rgb_image_becomes_a_bgr_frame_with_the_given_intrinsics():
    pixels = np.zeros((250, 250, 3), np.uint8)
    pixels[:, 125:] = (30, 90, 200)
    msg = Image(height=250, width=250, encoding="rgb8", step=750, data=pixels.tobytes())
    msg.header.stamp = Time(sec=4, nanosec=500_000_000)
    k = np.array([[180.0, 0, 125], [0, 180.0, 125], [0, 0, 1]])
    frame = records.camera_frame_from_image(msg, k, TOPIC)
    assert frame.stamp == 4.5 and frame.camera_matrix is k
    assert tuple(frame.image[125, 200]) == (200, 90, 30) and tuple(frame.image[125, 20]) == (0, 0, 0)


def test_a_raw_depth_image_is_refused_naming_the_topic():
    msg = Image(height=2, width=2, encoding="16UC1", step=4, data=bytes(8))
    with pytest.raises(records.MessageError, match=f"{TOPIC}: raw encoding '16UC1' is not one of"):
        records.camera_frame_from_image(msg, np.eye(3), TOPIC)


def test_scan_converts_and_bad_scans_are_named():
    msg = LaserScan(angle_min=-math.pi, angle_increment=0.01, range_min=0.15, range_max=12.0,
                    ranges=[1.0, float("inf"), 0.5])
    scan = records.scan_from_msg(msg, TOPIC)
    assert scan.ranges.shape == (3,) and math.isinf(scan.ranges[1])
    with pytest.raises(records.MessageError, match="empty scan"):
        records.scan_from_msg(LaserScan(angle_increment=0.01), TOPIC)
    with pytest.raises(records.MessageError, match="angle_increment"):
        records.scan_from_msg(LaserScan(angle_increment=0.0, ranges=[1.0]), TOPIC)


def test_odometry_yaw_comes_from_the_quaternion():
    msg = Odometry()
    msg.pose.pose.orientation.z = math.sin(0.6 / 2)
    msg.pose.pose.orientation.w = math.cos(0.6 / 2)
    msg.pose.pose.position.x = 1.5
    msg.twist.twist.angular.z = 0.3
    odom = records.odometry_from_msg(msg, TOPIC)
    assert odom.yaw == pytest.approx(0.6) and odom.x == 1.5 and odom.angular == pytest.approx(0.3)
    msg.pose.pose.orientation.w = 0.0
    msg.pose.pose.orientation.z = 0.0
    with pytest.raises(records.MessageError, match="quaternion"):
        records.odometry_from_msg(msg, TOPIC)


def test_joint_states_map_names_to_positions():
    msg = JointState(name=["joint1", "gripper_left_joint"], position=[0.5, 0.01], velocity=[0.1, 0.0])
    states = records.joint_states_from_msg(msg, TOPIC)
    assert states.positions == {"joint1": 0.5, "gripper_left_joint": 0.01}
    assert states.velocities["joint1"] == 0.1
    with pytest.raises(records.MessageError, match="2 joint names but 1 positions"):
        records.joint_states_from_msg(JointState(name=["a", "b"], position=[0.0]), TOPIC)


def test_velocity_message_is_stamped_or_plain():
    stamped = records.velocity_msg(0.2, -0.5, True, Time(sec=1))
    assert stamped.twist.linear.x == 0.2 and stamped.twist.angular.z == -0.5 and stamped.header.stamp.sec == 1
    plain = records.velocity_msg(0.2, -0.5, False, Time(sec=1))
    assert not hasattr(plain, "header") and plain.linear.x == 0.2


def test_joint_trajectory_keeps_points_and_times():
    trajectory = JointTrajectory(joint_names=("joint1", "joint2"), points=(
        TrajectoryPoint(0.02, (0.1, 0.2), (1.0, 0.0), (0.0, 0.0)),
        TrajectoryPoint(1.5, (0.3, 0.4), (0.0, 0.0), (0.0, 0.0))))
    msg = records.joint_trajectory_msg(trajectory)
    assert msg.joint_names == ["joint1", "joint2"]
    assert [(p.time_from_start.sec, p.time_from_start.nanosec) for p in msg.points] == [(0, 20_000_000), (1, 500_000_000)]
    assert list(msg.points[1].positions) == [0.3, 0.4]
    assert msg.header.stamp.sec == 0 and msg.header.stamp.nanosec == 0  # start now


def test_gripper_goal_and_robot_action():
    goal = records.gripper_goal(0.019, 1.0)
    assert goal.command.position == 0.019 and goal.command.max_effort == 1.0
    action = records.robot_action_msg("blue", 2)
    assert action.robot_object == "blue" and action.tag_id == 2


def test_hazard_types_are_the_create3_constants():
    assert [HazardDetection.BACKUP_LIMIT, HazardDetection.BUMP, HazardDetection.CLIFF, HazardDetection.STALL,
            HazardDetection.WHEEL_DROP, HazardDetection.OBJECT_PROXIMITY] == [0, 1, 2, 3, 4, 5]
    msg = HazardDetectionVector()
    msg.header.stamp = Time(sec=7, nanosec=500_000_000)
    for kind, frame_id in ((HazardDetection.BUMP, "bump_front_left"), (HazardDetection.CLIFF, "cliff_side_right"),
                           (HazardDetection.BACKUP_LIMIT, "base_link")):
        detection = HazardDetection(type=kind)
        detection.header.frame_id = frame_id
        msg.detections.append(detection)

    hazards = records.hazards_from_msg(msg, "/tb01/hazard_detection")

    assert hazards == Hazards(7.5, (Hazard("bump", "bump_front_left"), Hazard("cliff", "cliff_side_right"),
                                    Hazard("backup_limit", "base_link")))
    assert hazards.has("cliff") and not hazards.has("stall")


def test_an_empty_hazard_vector_means_no_hazard_and_an_unknown_type_is_named():
    assert records.hazards_from_msg(HazardDetectionVector(), "/tb01/hazard_detection").detections == ()
    msg = HazardDetectionVector(detections=[HazardDetection(type=9)])
    with pytest.raises(records.MessageError, match="/tb01/hazard_detection: unknown hazard type 9"):
        records.hazards_from_msg(msg, "/tb01/hazard_detection")


def test_hazards_round_trip_through_the_message():
    hazards = Hazards(3.25, (Hazard("bump", "bump_front_center"), Hazard("backup_limit", "base_link")))

    msg = hazards_msg(hazards)

    assert (msg.header.stamp.sec, msg.header.stamp.nanosec, msg.header.frame_id) == (3, 250_000_000, "base_link")
    assert [(d.type, d.header.frame_id) for d in msg.detections] == [(1, "bump_front_center"), (0, "base_link")]
    assert records.hazards_from_msg(msg, "hazard_detection") == hazards


def test_camera_info_distortion_is_taken_for_the_models_opencv_undistorts():
    rational = CameraInfo(distortion_model="rational_polynomial", d=[-4.09, 9.19, 0.0013, -0.001, -8.92, -4.19, 9.56, -9.30])
    plumb_bob = CameraInfo(distortion_model="plumb_bob", d=[-0.1, 0.03, 0.0, 0.0, 0.0])

    assert records.distortion_from_info(rational, TOPIC) == pytest.approx(tuple(rational.d))
    assert records.distortion_from_info(plumb_bob, TOPIC) == pytest.approx((-0.1, 0.03, 0.0, 0.0, 0.0))
    assert records.distortion_from_info(CameraInfo(distortion_model="plumb_bob", d=[0.0] * 5), TOPIC) == ()
    assert records.distortion_from_info(CameraInfo(), TOPIC) == ()


@pytest.mark.parametrize("info, problem", [
    (CameraInfo(distortion_model="equidistant", d=[0.1, 0.0, 0.0, 0.0]), "distortion_model 'equidistant' is not supported"),
    (CameraInfo(distortion_model="plumb_bob", d=[0.1, 0.0, 0.0]), "must be 4, 5, 8, 12, 14 finite numbers"),
    (CameraInfo(distortion_model="plumb_bob", d=[math.nan, 0.0, 0.0, 0.0, 0.0]), "must be 4, 5, 8, 12, 14 finite"),
])
def test_a_distortion_the_tree_cannot_undo_is_refused_by_name(info, problem):
    with pytest.raises(records.MessageError, match=f"{TOPIC}: camera_info {problem}" if "model" in problem
                       else f"{TOPIC}: camera_info D of a plumb_bob camera {problem}"):
        records.distortion_from_info(info, TOPIC)
