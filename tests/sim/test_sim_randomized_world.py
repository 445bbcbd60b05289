"""The randomized world: each seed draws its arena, tubes and tags within config/sim.yaml's
randomized: ranges, and the lidar and the camera show the world it drew."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from bt_executor.common.paths import config_file
from bt_executor.perception.aruco_tags import detect_tags
from bt_executor.perception.colour_blobs import detect_tubes
from bt_executor.perception.perception_config import load_perception_config
from bt_executor.sim.config import SimConfigError, load_randomized_ranges
from bt_executor.sim.randomized_world import draw_rng, draw_world
from bt_executor.sim.world import SimWorld

SEEDS = range(40)


@pytest.fixture(scope="module")
def ranges():
    return load_randomized_ranges()


@pytest.fixture(scope="module")
def perception():
    return load_perception_config(config_file("perception.yaml"))




def test_every_quantity_is_drawn_within_its_range(sim_config, ranges):
    draws = [SimWorld(sim_config, seed=seed, randomized=ranges).draw for seed in SEEDS]
    for field in dataclasses.fields(draws[0]):
        if not hasattr(ranges, field.name) or isinstance(getattr(draws[0], field.name), tuple):
            continue  # colours and cast (below), clutter (tests/sim/test_sim_clutter.py)
        low, high = getattr(ranges, field.name)
        values = [getattr(draw, field.name) for draw in draws]
        assert all(low <= value <= high for value in values), field.name
        # Spread over the range, not stuck at one value.
        assert max(values) - min(values) > 0.5 * (high - low), field.name
    assert sum(abs(draw.arena_x - draw.arena_y) > 0.2 for draw in draws) > len(draws) // 2
    for draw in draws:
        assert all(_within_range(gain, ranges.colour_cast) for gain in draw.colour_cast)
    assert max(draw.light_azimuth for draw in draws) - min(draw.light_azimuth for draw in draws) > math.pi


def _within_range(value: float, span: tuple[float, float]) -> bool:
    return span[0] <= value <= span[1]


def test_the_world_is_built_from_its_draws(sim_config, ranges):
    world = SimWorld(sim_config, seed=5, randomized=ranges)
    draw = world.draw
    assert (2 * world.layout.half_x, 2 * world.layout.half_y) == pytest.approx((draw.arena_x, draw.arena_y))
    assert (world.config.tubes.diameter, world.config.tubes.height) == (draw.tube_diameter, draw.tube_height)
    assert world.config.tags.marker_side == draw.tag_side
    record = world.world_record()
    assert record["kind"] == "randomized" and record["arena_x"] == round(draw.arena_x, 4)


def test_a_seed_draws_one_world_and_leaves_the_nominal_world_alone(sim_config, ranges):
    first, again = (SimWorld(sim_config, seed=11, randomized=ranges) for _ in range(2))
    assert first.draw == again.draw and first.layout == again.layout
    assert draw_world(ranges, draw_rng(11)) == dataclasses.replace(first.draw, clutter=(), lens_distortion=(),
                                                                  shadow_strength=0.0, light_elevation=math.pi / 2)
    nominal = SimWorld(sim_config, seed=11)
    assert nominal.draw is None and nominal.world_record() == {"kind": "nominal"}
    assert nominal.config == sim_config and nominal.layout == SimWorld(sim_config, seed=11).layout


def _in_the_way(world: SimWorld, x: float, y: float, yaw: float, reach: float) -> bool:
    """True if a board or a piece of clutter stands near the line from ``(x, y)`` along ``yaw``."""
    for thing in (*world.layout.boards, *world.layout.obstacles):
        for cx, cy in thing.corners():
            dx, dy = cx - x, cy - y
            along = dx * math.cos(yaw) + dy * math.sin(yaw)
            if 0.0 < along < reach + 0.05 and abs(-dx * math.sin(yaw) + dy * math.cos(yaw)) < 0.3:
                return True
    return False


def _tubes_to_the_corners(world: SimWorld) -> None:
    """Stands the tubes in the arena's corners, off the lines through the robot's start."""
    corner_x, corner_y = world.layout.half_x - 0.05, world.layout.half_y - 0.05
    for name, (sx, sy) in zip(world.config.tubes.names, ((1, 1), (-1, 1), (-1, -1))):
        world.set_tube(name, sx * corner_x, sy * corner_y)


def test_the_lidar_meets_the_walls_where_they_were_drawn(exact_config, ranges, tools):
    measured = 0
    for seed in range(10):
        world = SimWorld(exact_config, seed=seed, randomized=ranges)
        half_x, half_y = world.draw.arena_x / 2.0, world.draw.arena_y / 2.0
        x, y = world.layout.robot_start[:2]
        world.set_robot_pose(x, y, 0.0)
        _tubes_to_the_corners(world)
        world.step(0.2)
        scan = world.latest_scan()
        for bearing, wall in ((0.0, half_x - x), (math.pi, half_x + x), (math.pi / 2, half_y - y),
                              (-math.pi / 2, half_y + y)):
            if _in_the_way(world, x, y, bearing, wall):
                continue
            assert tools.range_at(scan, bearing) == pytest.approx(wall, abs=0.01)
            measured += 1
    assert measured >= 10


def test_the_camera_sees_the_wall_meet_the_floor_at_the_drawn_distance(sim_config, ranges, tools):
    checked = 0
    for seed in range(8):
        world = SimWorld(sim_config, seed=seed, randomized=ranges)
        half_x = world.draw.arena_x / 2.0
        x, y = world.layout.robot_start[:2]
        world.set_robot_pose(x, y, 0.0)
        _tubes_to_the_corners(world)
        camera = world.config.camera
        depth = half_x - (x + camera.mount_forward)
        if _in_the_way(world, x, y, 0.0, depth + 0.1):
            continue
        column = world.render_camera()[:, camera.width // 2 - 2:camera.width // 2 + 3].astype(float).mean(axis=1)
        # The wall's foot: below the horizon, the sharpest change of colour down the column.
        change = np.abs(column[4:] - column[:-4]).sum(axis=1)
        first = int(camera.cy) + 4
        edge = first + 2 + int(np.argmax(change[first:]))
        # Where the drawn camera (tilted, its intrinsics off: test_sim_randomized_hardware.py) sees the wall's foot.
        column_x = (camera.width // 2 - camera.cx - world.draw.camera_centre_error[0]) / camera.fx
        assert edge == pytest.approx(tools.project_drawn(world.draw, camera, column_x * depth, depth, 0.0)[1], abs=2.5)
        checked += 1
    assert checked >= 4


@pytest.mark.parametrize("seed", [2, 7])
def test_a_drawn_tube_is_found_at_its_drawn_width_and_ranged_by_the_lidar(exact_config, ranges, tools, perception,
                                                                         seed):
    world = SimWorld(exact_config, seed=seed, randomized=ranges)
    draw = world.draw
    name = world.config.tubes.names[0]
    x, y = world.layout.robot_start[:2]
    world.set_robot_pose(x, y, 0.0)
    tools.park_tubes_behind(world)
    distance = 0.6
    world.set_tube(name, x + distance, y)
    world.step(0.2)
    assert tools.range_at(world.latest_scan(), 0.0) == pytest.approx(distance - draw.tube_diameter / 2.0, abs=0.01)
    # (A decoy of its colour may lie elsewhere in view.)
    found = [tube for tube in detect_tubes(world.render_camera(), world.camera_matrix, perception.hsv)
             if tube.colour == name and abs(tube.cx - world.config.camera.cx) < 15]
    assert len(found) == 1
    camera = world.config.camera
    depth = distance - camera.mount_forward
    fx = camera.fx * (1.0 + draw.camera_focal_error[0])
    assert found[0].bbox[2] == pytest.approx(fx * draw.tube_diameter / depth, abs=2.0)
    # Its foot where a tube stands on the floor, its top at the drawn height (both at its near side),
    # where the drawn camera puts them.
    near = depth - draw.tube_diameter / 2.0
    _, top, _, height = found[0].bbox
    assert top == pytest.approx(tools.project_drawn(draw, camera, 0.0, near, draw.tube_height)[1], abs=2.0)
    assert top + height == pytest.approx(tools.project_drawn(draw, camera, 0.0, near, 0.0)[1], abs=2.0)


def test_a_tag_of_the_drawn_side_is_ranged_right_only_with_that_side(sim_config, ranges, perception):
    checked = 0
    for seed in range(6):
        world = SimWorld(sim_config, seed=seed, randomized=ranges)
        side = world.draw.tag_side
        board = world.layout.boards[0]
        nx, ny = board.normal
        distance = 1.0
        camera_forward = world.config.camera.mount_forward
        try:
            world.set_robot_pose(board.x + nx * (distance + camera_forward), board.y + ny * (distance + camera_forward),
                                 board.facing + math.pi)
        except ValueError:
            continue
        for name in world.config.tubes.names:
            world.set_tube(name, board.x + nx * 3.0, board.y + ny * 3.0)
        found = {tag.tag_id: tag for tag in detect_tags(world.render_camera(), world.camera_matrix, side,
                                                        tuning=perception.tags.detector)}
        assert board.tag_id in found
        assert found[board.tag_id].distance_m == pytest.approx(distance, rel=0.04)
        checked += 1
    assert checked >= 3


def test_a_closing_gripper_stops_on_the_drawn_tube_width(sim_config, ranges):
    narrow, wide = sorted((SimWorld(sim_config, seed=seed, randomized=ranges) for seed in range(10)),
                          key=lambda world: world.draw.tube_diameter)[::9]
    difference = wide.draw.tube_diameter - narrow.draw.tube_diameter
    difference += 2.0 * (wide.draw.gripper_calibration_error - narrow.draw.gripper_calibration_error)
    # Each finger travels by the joint's position: the stop moves by half the width (and
    # the encoder reads it off by its calibration error).
    assert wide.config.gripper.stall_opening - narrow.config.gripper.stall_opening == pytest.approx(difference / 2.0)


@pytest.mark.parametrize("text, key", [
    ("[2.5]", "arena_x"),
    ("[4.0, 2.5]", "arena_x"),
    ("[1.0, 3.0]", "arena_x"),
])
def test_a_bad_range_is_refused_naming_the_file_and_the_key(tmp_path, text, key):
    shipped = config_file("sim.yaml").read_text()
    path = tmp_path / "sim.yaml"
    path.write_text(shipped.replace("  arena_x: [2.5, 4.0]", f"  arena_x: {text}"))
    with pytest.raises(SimConfigError) as error:
        load_randomized_ranges(path)
    assert str(path) in str(error.value) and f"randomized.{key}" in str(error.value)


def test_a_tube_lower_than_the_lidar_is_refused(tmp_path):
    path = tmp_path / "sim.yaml"
    shipped = config_file("sim.yaml").read_text()
    path.write_text(shipped.replace("tube_height: [0.23, 0.27]", "tube_height: [0.15, 0.27]"))
    with pytest.raises(SimConfigError, match="tube_height.*lidar"):
        load_randomized_ranges(path)


def _chromaticity(bgr) -> np.ndarray:
    bgr = np.asarray(bgr, dtype=float)
    return bgr / bgr.sum()


def test_the_floor_and_the_walls_show_their_drawn_colours_under_the_drawn_cast(sim_config, ranges):
    checked = 0
    for seed in range(10):
        world = SimWorld(sim_config, seed=seed, randomized=ranges)
        draw, camera = world.draw, world.config.camera
        for name, bgr in (("floor", draw.floor_bgr), ("wall", draw.wall_bgr)):
            for channel in range(3):
                low, high = getattr(ranges, f"{name}_grey")
                assert 0 <= bgr[channel] <= 255
            assert low - 1 <= bgr[2] <= high + 1
        x, y = world.layout.robot_start[:2]
        world.set_robot_pose(x, y, 0.0)
        depth = world.layout.half_x - (x + camera.mount_forward)
        if _in_the_way(world, x, y, 0.0, depth + 0.1):
            continue
        _tubes_to_the_corners(world)
        image = world.render_camera().astype(float)
        centre = camera.width // 2
        floor = image[-6:-2, centre - 3:centre + 3].reshape(-1, 3).mean(axis=0)
        wall_row = int(camera.cy + 0.5 * camera.mount_height * camera.fy / depth)
        wall = image[wall_row - 2:wall_row + 2, centre - 3:centre + 3].reshape(-1, 3).mean(axis=0)
        cast = np.array(draw.colour_cast)
        # Shading, the room's gain and the light's gradient scale every channel alike: the
        # proportions of the channels are the drawn colour's under the cast.
        assert _chromaticity(floor) == pytest.approx(_chromaticity(np.array(draw.floor_bgr) * cast), abs=0.012)
        assert _chromaticity(wall) == pytest.approx(_chromaticity(np.array(draw.wall_bgr) * cast), abs=0.012)
        checked += 1
    assert checked >= 4


def test_the_light_grows_along_its_drawn_direction(sim_config, ranges):
    """Two patches of one wall, seen side by side, differ in brightness as the drawn
    gradient says between the points of the wall they show."""
    checked = 0
    for seed in range(80):
        world = SimWorld(sim_config, seed=seed, randomized=ranges)
        gx, gy = world.draw.light_gradient_xy
        if abs(gy) < 0.05:
            continue
        camera = world.config.camera
        x, y = world.layout.robot_start[:2]
        world.set_robot_pose(x, y, 0.0)
        depth = world.layout.half_x - (x + camera.mount_forward)
        columns = (40, camera.width - 40)
        lateral = [-(u - camera.cx) / camera.fx * depth for u in columns]
        if any(_in_the_way(world, x, y, math.atan2(side, depth), math.hypot(side, depth) + 0.1) for side in lateral):
            continue
        _tubes_to_the_corners(world)
        image = world.render_camera().astype(float)
        row = int(camera.cy + 0.5 * camera.mount_height * camera.fy / depth)
        brightness = [image[row - 2:row + 3, u - 2:u + 3].sum(axis=2).mean() for u in columns]
        wall_x = world.layout.half_x
        gains = [1.0 + gx * wall_x + gy * (y + side) for side in lateral]
        assert brightness[0] / brightness[1] == pytest.approx(gains[0] / gains[1], rel=0.03)
        assert abs(gains[0] / gains[1] - 1.0) > 0.03
        checked += 1
        if checked >= 3:
            break
    assert checked >= 3
