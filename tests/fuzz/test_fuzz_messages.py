"""Fuzzing the message parsers at the ROS edge: any bytes as a compressed image, any
scan, joint-state or camera-info contents give a record or a clear error naming the
topic (``ImageDecodeError``, ``MessageError``), never another exception.

Cases hypothesis found while this was written are kept below as explicit examples.
"""
import cv2
import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from sensor_msgs.msg import CameraInfo, CompressedImage, JointState
from sensor_msgs.msg import LaserScan as LaserScanMsg

from bt_executor.perception.image_decode import ImageDecodeError, decode_compressed
from bt_executor.ros.message_records import (MessageError, camera_frame_from_msg, camera_matrix_from_info,
                                         joint_states_from_msg, scan_from_msg)

FUZZ = settings(max_examples=150, deadline=None)
TOPIC = "/tb10/fuzzed"
FLOATS = st.floats(allow_nan=True, allow_infinity=True, width=32)
K = np.array([[200.0, 0.0, 125.0], [0.0, 200.0, 125.0], [0.0, 0.0, 1.0]])


def jpeg_bytes(width=16, height=12):
    ok, data = cv2.imencode(".jpg", np.full((height, width, 3), 128, np.uint8))
    assert ok
    return data.tobytes()


JPEG = jpeg_bytes()


@FUZZ
@given(st.one_of(st.binary(max_size=400),
                 st.integers(min_value=0, max_value=len(JPEG)).map(lambda n: JPEG[:n]),
                 st.tuples(st.integers(0, len(JPEG) - 1), st.integers(0, 255)).map(
                     lambda change: JPEG[:change[0]] + bytes([change[1]]) + JPEG[change[0] + 1:])))
@example(b"")
@example(JPEG[:2])  # the start-of-image marker alone
@example(b"\x89PNG\r\n\x1a\n")
def test_any_bytes_decode_to_a_bgr_image_or_an_error_naming_the_source(data):
    try:
        image = decode_compressed(data, source=TOPIC)
    except ImageDecodeError as error:
        assert TOPIC in str(error)
        return
    assert image.dtype == np.uint8 and image.ndim == 3 and image.shape[2] == 3 and image.size > 0


@FUZZ
@given(fmt=st.sampled_from(["jpeg", "", "png", "rgb8; jpeg compressed bgr8", "16UC1; compressedDepth", "bmp"]),
       data=st.one_of(st.just(JPEG), st.binary(max_size=64)))
def test_a_compressed_image_message_gives_a_frame_or_a_message_error(fmt, data):
    msg = CompressedImage(format=fmt, data=data)
    try:
        frame = camera_frame_from_msg(msg, K, TOPIC)
    except MessageError as error:
        assert TOPIC in str(error)
        return
    assert frame.image.shape[2] == 3 and frame.camera_matrix is K


@FUZZ
@given(ranges=st.lists(FLOATS, max_size=40), angle_min=FLOATS, increment=FLOATS, range_min=FLOATS,
       range_max=FLOATS)
@example(ranges=[], angle_min=0.0, increment=0.01, range_min=0.15, range_max=12.0)
@example(ranges=[1.0], angle_min=0.0, increment=float("nan"), range_min=0.15, range_max=12.0)
@example(ranges=[1.0], angle_min=0.0, increment=-0.0, range_min=0.15, range_max=12.0)
def test_a_scan_gives_a_record_or_a_message_error(ranges, angle_min, increment, range_min, range_max):
    msg = LaserScanMsg(ranges=ranges, angle_min=angle_min, angle_increment=increment, range_min=range_min,
                       range_max=range_max)
    try:
        scan = scan_from_msg(msg, TOPIC)
    except MessageError as error:
        assert TOPIC in str(error)
        return
    assert len(scan.ranges) == len(ranges) > 0 and scan.angle_increment > 0
    assert np.array_equal(scan.ranges, np.asarray(ranges, np.float32), equal_nan=True)


NAMES = st.lists(st.sampled_from(["joint1", "joint2", "joint3", "joint4", "gripper_left_joint", "", "x"]),
                 max_size=6)


@FUZZ
@given(names=NAMES, positions=st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=6),
       velocities=st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=6))
@example(names=["joint1"], positions=[], velocities=[])
@example(names=["joint1", "joint1"], positions=[0.1, 0.2], velocities=[0.0])
def test_joint_states_give_a_record_or_a_message_error(names, positions, velocities):
    msg = JointState(name=names, position=positions, velocity=velocities)
    try:
        states = joint_states_from_msg(msg, TOPIC)
    except MessageError as error:
        assert TOPIC in str(error) and str(len(names)) in str(error)
        return
    assert len(names) == len(positions)
    assert set(states.positions) == set(names)
    assert states.velocities == {} or set(states.velocities) == set(names)


@FUZZ
@given(k=st.lists(st.floats(allow_nan=False, allow_infinity=False), min_size=9, max_size=9))
@example(k=[0.0] * 9)
@example(k=[-200.0, 0, 125, 0, 200, 125, 0, 0, 1])
def test_camera_info_gives_intrinsics_or_a_message_error(k):
    try:
        matrix = camera_matrix_from_info(CameraInfo(k=k), TOPIC)
    except MessageError as error:
        assert TOPIC in str(error)
        return
    assert matrix.shape == (3, 3) and matrix[0, 0] > 0 and matrix[1, 1] > 0


# Found by hypothesis (allow_nan/allow_infinity above): camera_matrix_from_info took a NaN
# or infinite focal length, or a NaN principal point, as valid intrinsics.
@pytest.mark.parametrize("k", [
    [float("nan"), 0, 125, 0, 200, 125, 0, 0, 1],
    [float("inf"), 0, 125, 0, 200, 125, 0, 0, 1],
    [200, 0, float("nan"), 0, 200, 125, 0, 0, 1],
])
def test_camera_info_with_non_finite_intrinsics_is_refused(k):
    with pytest.raises(MessageError, match=TOPIC):
        camera_matrix_from_info(CameraInfo(k=k), TOPIC)


# Found while fuzzing scans: a NaN angle_min (or range limits) passed as a valid scan,
# so every bearing computed from it was NaN.
def test_a_scan_with_a_nan_angle_min_is_refused():
    msg = LaserScanMsg(ranges=[1.0, 1.0], angle_min=float("nan"), angle_increment=0.01, range_min=0.15,
                       range_max=12.0)
    with pytest.raises(MessageError, match=TOPIC):
        scan_from_msg(msg, TOPIC)
