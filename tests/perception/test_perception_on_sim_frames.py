"""Perception on the frames the embedded simulator renders and JPEG-encodes, as the
executor sees them: each tag board in view is found with its id, a distance within
10 % and its bearing; each tube with its colour and bearing."""
from __future__ import annotations

import math

import numpy as np
import pytest

from bt_executor.perception.aruco_tags import TagDetector
from bt_executor.perception.colour_blobs import detect_tubes
from bt_executor.perception.image_decode import decode_compressed
from bt_executor.sim.world import SimWorld

SEEDS = (1, 2, 3)
DISTANCES_M = (0.6, 1.0, 1.5, 2.0)
VIEW_ANGLES_RAD = (0.0, 0.5, -0.5)  # where the camera stands, off the board's normal
YAW_OFFSETS_RAD = (0.0, 0.3)  # the robot turned right of the board puts it left in view


def _frame(world: SimWorld) -> np.ndarray:
    world.step(2.0 / world.config.camera.rate_hz)
    _stamp, jpeg = world.latest_camera_jpeg()
    return decode_compressed(jpeg, source=f"sim seed {world.seed}")


def _crosses(a, b, c, d) -> bool:
    def side(p, q, r):
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
    return side(a, b, c) * side(a, b, d) < 0 and side(c, d, a) * side(c, d, b) < 0


def _tag_views():
    """Camera poses in front of each board with a clear line of sight, and the truth."""
    for seed in SEEDS:
        world = SimWorld(seed=seed)
        cam = world.config.camera
        for board in world.layout.boards:
            for distance in DISTANCES_M:
                for angle in VIEW_ANGLES_RAD:
                    direction = board.facing + angle
                    camera = (board.x + distance * math.cos(direction), board.y + distance * math.sin(direction))
                    if not world.layout.inside(*camera, margin=0.25):
                        continue
                    others = [b for b in world.layout.boards if b is not board]
                    blocked = any(_crosses(camera, (board.x, board.y), b.face_segment()[:2], b.face_segment()[2:])
                                  for b in others)
                    if blocked:
                        continue
                    for offset in YAW_OFFSETS_RAD:
                        yaw = math.atan2(board.y - camera[1], board.x - camera[0]) - offset
                        x = camera[0] - cam.mount_forward * math.cos(yaw)
                        y = camera[1] - cam.mount_forward * math.sin(yaw)
                        height = world.config.tags.marker_centre_height - cam.mount_height
                        yield seed, board.tag_id, (x, y, yaw), math.hypot(distance, height), offset


@pytest.fixture(scope="module")
def worlds():
    return {seed: SimWorld(seed=seed) for seed in SEEDS}


def _park_tubes_behind(world: SimWorld) -> None:
    x, y, yaw = world.robot_pose()
    for index, name in enumerate(world.tube_states()):
        world.set_tube(name, x - 0.4 * math.cos(yaw) + 0.1 * (index - 1) * math.sin(yaw),
                       y - 0.4 * math.sin(yaw) - 0.1 * (index - 1) * math.cos(yaw))


def test_tags_in_sim_frames_are_found_with_their_distance_and_bearing(worlds, perception_config):
    detector = TagDetector(perception_config.tags.accepted_ids, tuning=perception_config.tags.detector)
    checked = 0
    for seed, tag_id, pose, distance, bearing in _tag_views():
        world = worlds[seed]
        try:
            world.set_robot_pose(*pose)
        except ValueError:
            continue  # the robot's body would stand in a wall or a board
        _park_tubes_behind(world)
        image = _frame(world)
        tags = detector.detect(image, world.camera_matrix, perception_config.tags.side_m)
        found = [t for t in tags if t.tag_id == tag_id]
        assert len(found) == 1, f"seed {seed} tag {tag_id} at {distance:.2f} m: {tags}"
        assert found[0].distance_m == pytest.approx(distance, rel=0.10)
        assert found[0].bearing_rad == pytest.approx(bearing, abs=0.03)
        assert {t.tag_id for t in tags} <= {1, 2, 3}
        checked += 1
    assert checked >= 30


@pytest.mark.parametrize("colour", ["pink", "green", "blue"])
def test_tubes_in_sim_frames_are_found_with_their_colour_and_bearing(worlds, perception_config, colour):
    checked = 0
    for world in worlds.values():
        start = world.layout.robot_start
        world.set_robot_pose(*start)
        _park_tubes_behind(world)
        x, y, yaw = start
        cam = world.config.camera
        camera = (x + cam.mount_forward * math.cos(yaw), y + cam.mount_forward * math.sin(yaw))
        for ahead, lateral in ((0.4, 0.0), (0.7, 0.15), (1.0, -0.25), (1.3, 0.3)):
            tube = (camera[0] + ahead * math.cos(yaw) - lateral * math.sin(yaw),
                    camera[1] + ahead * math.sin(yaw) + lateral * math.cos(yaw))
            if not world.layout.inside(*tube, margin=0.1):
                continue
            world.set_tube(colour, *tube)
            image = _frame(world)
            tubes = detect_tubes(image, world.camera_matrix, perception_config.hsv)
            assert [t.colour for t in tubes] == [colour], f"seed {world.seed} at {ahead} m: {tubes}"
            assert tubes[0].bearing_rad == pytest.approx(math.atan2(lateral, ahead), abs=0.03)
            _park_tubes_behind(world)
            checked += 1
    assert checked >= 6
