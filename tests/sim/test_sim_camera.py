"""The camera renders what the OAK-D preview would see: bare OpenCV finds the tags in view
and none that are not, tubes show where the world has them, nearer things hide farther."""
from __future__ import annotations

import dataclasses
import math

import cv2
import numpy as np
import pytest

from bt_executor.sim.camera import CameraRenderer, Lighting
from bt_executor.sim.tubes import Tube
from bt_executor.sim.world import SimWorld


def _camera(world: SimWorld):
    cam = world.config.camera
    x, y, yaw = world.robot_pose()
    fwd, right = (math.cos(yaw), math.sin(yaw)), (math.sin(yaw), -math.cos(yaw))
    return (x + fwd[0] * cam.mount_forward, y + fwd[1] * cam.mount_forward), fwd, right


def _project(world: SimWorld, px: float, py: float, pz: float) -> tuple[float, float, float]:
    """Image ``(u, v)`` and depth of a world point, by the camera model of the contract."""
    cam = world.config.camera
    (cx, cy), fwd, right = _camera(world)
    rx, ry = px - cx, py - cy
    depth = rx * fwd[0] + ry * fwd[1]
    lateral = rx * right[0] + ry * right[1]
    k = world.camera_matrix
    return k[0, 2] + k[0, 0] * lateral / depth, k[1, 2] + k[1, 1] * (cam.mount_height - pz) / depth, depth


def _crosses(a, b, c, d) -> bool:
    def orient(p, q, r):
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
    return orient(a, b, c) * orient(a, b, d) < 0 and orient(c, d, a) * orient(c, d, b) < 0


def _marker_view(world: SimWorld, board, margin: float = 0.0):
    """Whether a board's marker is wholly in view (corners inside the image by ``margin``
    pixels, face turned to the camera, no other board in the way), with its distance and
    the angle between the line of sight and the face normal."""
    tags, cam = world.config.tags, world.config.camera
    camera, _, _ = _camera(world)
    nx, ny = board.normal
    ax, ay = board.along
    to_camera = (camera[0] - board.x, camera[1] - board.y)
    distance = math.hypot(*to_camera)
    obliquity = math.acos(max(-1.0, min(1.0, (to_camera[0] * nx + to_camera[1] * ny) / distance)))
    if obliquity >= math.pi / 2:
        return False, distance, obliquity
    half = tags.marker_side / 2.0
    for side in (-half, half):
        for dz in (-half, half):
            corner = (board.x + ax * side, board.y + ay * side)
            u, v, depth = _project(world, corner[0], corner[1], tags.marker_centre_height + dz)
            if depth <= 0 or not (margin <= u <= cam.width - 1 - margin and margin <= v <= cam.height - 1 - margin):
                return False, distance, obliquity
            for other in world.layout.boards:
                if other is board:
                    continue
                outline = other.corners()
                if any(_crosses(camera, corner, outline[i], outline[(i + 1) % 4]) for i in range(4)):
                    return False, distance, obliquity
    return True, distance, obliquity


def _face(world: SimWorld, board, distance: float, along: float = 0.0, turn: float = 0.0) -> None:
    """Puts the camera ``distance`` in front of a board, looking at it (turned by ``turn``)."""
    cam = world.config.camera
    nx, ny = board.normal
    ax, ay = board.along
    reach = distance + cam.mount_forward
    yaw = board.facing + math.pi + turn
    camera_x = board.x + nx * distance + ax * along
    camera_y = board.y + ny * distance + ay * along
    world.set_robot_pose(camera_x - math.cos(yaw) * cam.mount_forward, camera_y - math.sin(yaw) * cam.mount_forward,
                         yaw)
    assert reach > 0


def _hue(bgr) -> float:
    return float(cv2.cvtColor(np.uint8([[bgr]]), cv2.COLOR_BGR2HSV)[0, 0, 0])


def _hue_distance(a: float, b: float) -> float:
    return min(abs(a - b), 180 - abs(a - b))


def test_camera_matrix_is_the_oakd_preview_model(sim_config):
    world = SimWorld(sim_config, seed=0)
    k = world.camera_matrix
    assert k[0, 0] == pytest.approx(125 / math.tan(0.6)) and k[1, 1] == pytest.approx(125 / math.tan(0.6))
    assert (k[0, 2], k[1, 2]) == (125.0, 125.0)


def test_frames_are_250_pixel_jpegs_at_least_15_hz(sim_config):
    world = SimWorld(sim_config, seed=1)
    stamps = set()
    for _ in range(200):
        world.step(0.01)
        frame = world.latest_camera_jpeg()
        if frame is not None:
            stamps.add(frame[0])
    assert len(stamps) >= 15 * 2 - 1
    stamp, data = world.latest_camera_jpeg()
    assert data[:2] == b"\xff\xd8"
    frame = world.latest_camera()
    assert frame.image.shape == (250, 250, 3) and frame.stamp == stamp
    np.testing.assert_allclose(frame.camera_matrix, world.camera_matrix)


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_the_tag_faced_at_one_metre_is_found_and_only_tags_in_view(sim_config, tools, seed):
    world = SimWorld(sim_config, seed=seed)
    for board in world.layout.boards:
        _face(world, board, 1.0)
        # A tube's start spot may lie in the line of sight: this is about the tags.
        tools.park_tubes_behind(world)
        found = tools.detect_ids(world.render_camera())
        in_view = {b.tag_id for b in world.layout.boards if _marker_view(world, b)[0]}
        assert board.tag_id in found
        assert found <= in_view


def test_no_tag_is_found_where_no_marker_is_in_view(sim_config, tools):
    empty_views = 0
    for seed in (0, 2):
        world = SimWorld(sim_config, seed=seed)
        for yaw in np.linspace(-math.pi, math.pi, 24, endpoint=False):
            world.set_robot_pose(0.0, 0.0, float(yaw))
            if any(_marker_view(world, b, margin=-400.0)[0] for b in world.layout.boards):
                continue
            empty_views += 1
            assert tools.detect_ids(world.render_camera()) == set()
    assert empty_views >= 5


def test_from_random_poses_tags_well_in_view_are_found_and_no_others(sim_config, tools):
    rng = np.random.default_rng(7)
    checked_found = 0
    for seed in range(4):
        world = SimWorld(sim_config, seed=seed)
        for _ in range(40):
            try:
                world.set_robot_pose(float(rng.uniform(-1.2, 1.2)), float(rng.uniform(-1.2, 1.2)),
                                     float(rng.uniform(-math.pi, math.pi)))
            except ValueError:
                continue
            found = tools.detect_ids(world.render_camera())
            views = {b.tag_id: (_marker_view(world, b), _marker_view(world, b, margin=6.0))
                     for b in world.layout.boards}
            in_view = {tag for tag, ((visible, _, _), _) in views.items() if visible}
            clear = {tag for tag, (_, (visible, distance, obliquity)) in views.items()
                     if visible and distance < 1.6 and obliquity < math.radians(50)}
            assert found <= in_view
            assert clear <= found
            checked_found += len(clear)
    assert checked_found >= 10


@pytest.mark.parametrize("seed", [0, 3])
def test_each_tube_shows_its_colour_where_the_camera_model_puts_it(sim_config, tools, seed):
    world = SimWorld(sim_config, seed=seed)
    checked = 0
    for name in world.config.tubes.names:
        tube = world.tube_states()[name]
        heading = math.atan2(-tube.y, -tube.x) + math.pi
        for distance, turn in ((0.7, 0.0), (1.0, 0.3), (0.5, -0.25)):
            try:
                world.set_robot_pose(tube.x - math.cos(heading) * distance, tube.y - math.sin(heading) * distance,
                                     heading + turn)
            except ValueError:
                continue
            checked += 1
            tools.park_tubes_behind(world, keep=(name,))
            world.set_tube(name, tube.x, tube.y)
            image = world.render_camera()
            u, v, _ = _project(world, tube.x, tube.y, world.config.tubes.height / 2.0)
            assert 0 <= u < 250 and 0 <= v < 250
            patch = cv2.cvtColor(image[int(v) - 1:int(v) + 2, int(u) - 1:int(u) + 2], cv2.COLOR_BGR2HSV)
            wanted = _hue(world.config.tubes.colours_bgr[name])
            assert all(_hue_distance(h, wanted) < 8 for h in patch[:, :, 0].ravel())
            assert patch[:, :, 1].min() > 100
            beside = cv2.cvtColor(image[int(v):int(v) + 1, min(249, int(u) + 25):min(250, int(u) + 26)],
                                  cv2.COLOR_BGR2HSV)
            assert beside.size == 0 or beside[0, 0, 1] < 60
    assert checked >= 6


def test_a_nearer_tube_hides_the_one_behind_it(sim_config):
    world = SimWorld(sim_config, seed=0)
    world.set_robot_pose(-0.6, 0.0, 0.0)
    world.set_tube("pink", 0.0, 0.0)
    world.set_tube("green", 0.6, 0.0)
    world.set_tube("blue", -1.2, 0.8)
    image = world.render_camera()
    hsv = cv2.cvtColor(image, cv2.COLOR_BGR2HSV)
    u, v, _ = _project(world, 0.0, 0.0, 0.1)
    assert _hue_distance(float(hsv[int(v), int(u), 0]), _hue(world.config.tubes.colours_bgr["pink"])) < 8
    green_hue = _hue(world.config.tubes.colours_bgr["green"])
    green = (np.abs(hsv[:, :, 0].astype(int) - int(green_hue)) < 8) & (hsv[:, :, 1] > 100) & (hsv[:, :, 2] > 60)
    assert green.sum() == 0
    world.set_tube("green", 0.6, 0.25)
    hsv = cv2.cvtColor(world.render_camera(), cv2.COLOR_BGR2HSV)
    green = (np.abs(hsv[:, :, 0].astype(int) - int(green_hue)) < 8) & (hsv[:, :, 1] > 100) & (hsv[:, :, 2] > 60)
    assert green.sum() > 20


def test_a_fallen_tube_lies_low_in_the_picture(sim_config):
    world = SimWorld(sim_config, seed=0)
    world.set_robot_pose(-0.6, 0.0, 0.0)
    world.set_tube("pink", 0.1, 0.0, standing=False)
    world.set_tube("green", -1.2, 0.8)
    world.set_tube("blue", -1.2, -0.8)
    hsv = cv2.cvtColor(world.render_camera(), cv2.COLOR_BGR2HSV)
    pink = (np.abs(hsv[:, :, 0].astype(int) - int(_hue(world.config.tubes.colours_bgr["pink"]))) < 8) & \
        (hsv[:, :, 1] > 100) & (hsv[:, :, 2] > 60)
    rows = np.nonzero(pink.any(axis=1))[0]
    assert rows.size > 0
    half = world.config.tubes.height / 2.0
    floor_row = max(_project(world, 0.1 + end, 0.0, 0.0)[1] for end in (-half, half))
    top_row = min(_project(world, 0.1 + end, 0.0, world.config.tubes.diameter)[1] for end in (-half, half))
    assert rows.min() >= top_row - 8 and rows.max() <= floor_row + 8


def test_an_untinted_light_scales_the_picture_as_the_tinted_path_does(sim_config):
    """The gain of a light without tint is applied inside the blur, a tinted light's by a
    lookup table after it: for the same light both give the same picture, scaled by the gain."""
    config = dataclasses.replace(sim_config, camera=dataclasses.replace(sim_config.camera, noise_sigma=0.0))
    world = SimWorld(config, seed=0)
    renderer = CameraRenderer(config, world.layout, np.random.default_rng(0))
    tubes = [Tube(name, x, y) for name, (x, y) in world.layout.tube_starts.items()]
    pose = world.robot_pose()
    untinted = renderer.render(pose, tubes, Lighting(gain=0.6)).astype(int)
    tinted = renderer.render(pose, tubes, Lighting(gain=0.6, tint=(1.0, 1.0, 1.0 + 1e-9))).astype(int)
    assert np.abs(untinted - tinted).max() <= 1
    unlit = renderer.render(pose, tubes, Lighting()).astype(float)
    assert untinted.mean() / unlit.mean() == pytest.approx(0.6, abs=0.01)
