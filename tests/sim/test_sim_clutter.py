"""Clutter of a randomized world: boxes, a chair's legs, a bag and a decoy drawn within their
ranges, where the task stays solvable, which the lidar ranges, the camera renders in their
colour and the body runs into."""
from __future__ import annotations

import math

import numpy as np
import pytest

from bt_executor.common.paths import config_file
from bt_executor.perception.colour_blobs import detect_tubes
from bt_executor.perception.perception_config import load_perception_config
from bt_executor.sim.clutter import paths_left
from bt_executor.sim.config import load_randomized_ranges
from bt_executor.sim.layout import Obstacle
from bt_executor.sim.world import SimWorld

SEEDS = range(30)


@pytest.fixture(scope="module")
def ranges():
    return load_randomized_ranges()


@pytest.fixture(scope="module")
def worlds(sim_config, ranges):
    return [SimWorld(sim_config, seed=seed, randomized=ranges) for seed in SEEDS]


def _within(value: float, span: tuple[float, float]) -> bool:
    return span[0] - 1e-9 <= value <= span[1] + 1e-9


def test_each_piece_is_drawn_within_its_ranges(worlds, ranges):
    kinds = {"box": 0, "chair_leg": 0, "bag": 0, "decoy": 0}
    for world in worlds:
        clutter = world.layout.obstacles
        assert clutter == world.draw.clutter
        counted = {kind: sum(1 for piece in clutter if piece.kind == kind) for kind in kinds}
        assert counted["box"] <= ranges.boxes[1] and counted["bag"] <= ranges.bags[1]
        assert counted["decoy"] <= ranges.decoys[1]
        assert counted["chair_leg"] in (0, 4)  # a chair stands on its four legs or is left out
        for piece in clutter:
            kinds[piece.kind] += 1
            if piece.kind == "box":
                assert _within(piece.length, ranges.box_side) and _within(piece.height, ranges.box_height)
            elif piece.kind == "bag":
                assert _within(piece.length, ranges.bag_length) and _within(piece.width, ranges.bag_width)
                assert _within(piece.height, ranges.bag_height)
            elif piece.kind == "decoy":
                assert _within(piece.length, ranges.decoy_length) and _within(piece.width, ranges.decoy_width)
                assert _within(piece.height, ranges.decoy_height)
                assert min(_colour_distance(piece.bgr, tube) for tube in world.config.tubes.colours_bgr.values()) \
                    <= ranges.decoy_greying[1] * 255 * math.sqrt(3)
                continue
            else:
                assert _within(piece.length, ranges.chair_leg_side) and _within(piece.height, ranges.chair_height)
            blue, green, red = piece.bgr
            assert _within(red, ranges.clutter_grey) and blue <= green <= red
        legs = [piece for piece in clutter if piece.kind == "chair_leg"]
        if legs:
            sides = sorted(math.hypot(a.x - b.x, a.y - b.y) for a, b in zip(legs, legs[1:] + legs[:1]))
            assert all(_within(side, ranges.chair_leg_spacing) for side in sides)
        record = world.world_record()["clutter"]
        assert [piece["kind"] for piece in record] == [piece.kind for piece in clutter]
    assert all(count > 0 for count in kinds.values()), kinds


def _colour_distance(a, b) -> float:
    return float(np.linalg.norm(np.subtract(a, b, dtype=float)))


def test_clutter_keeps_clear_of_the_tubes_the_boards_and_the_start_and_leaves_a_path(worlds, ranges):
    for world in worlds:
        layout, config = world.layout, world.config
        for piece in layout.obstacles:
            corners = piece.corners()
            assert all(abs(x) < layout.half_x and abs(y) < layout.half_y for x, y in corners)
            for tx, ty in layout.tube_starts.values():
                assert math.hypot(tx - piece.x, ty - piece.y) >= ranges.clutter_clearance
            x0, y0, _ = layout.robot_start
            assert math.hypot(x0 - piece.x, y0 - piece.y) >= config.base.body_radius + ranges.clutter_clearance
            for board in layout.boards:
                assert board.distance_to(piece.x, piece.y) >= ranges.clutter_clearance
        assert paths_left(config, layout, layout.obstacles)


def test_a_row_of_boxes_across_the_arena_leaves_no_path(sim_config):
    world = SimWorld(sim_config, seed=0)
    layout = world.layout
    x0 = layout.robot_start[0]
    wall = tuple(Obstacle("box", x0 + 0.5, y, 0.0, 0.3, 0.3, 0.4, (90, 90, 90))
                 for y in np.arange(-layout.half_y + 0.1, layout.half_y, 0.25))
    behind = tuple(Obstacle("box", x0 - 0.5, y, 0.0, 0.3, 0.3, 0.4, (90, 90, 90))
                   for y in np.arange(-layout.half_y + 0.1, layout.half_y, 0.25))
    assert paths_left(sim_config, layout, ())
    assert not paths_left(sim_config, layout, wall + behind)


def _facing(world: SimWorld, piece: Obstacle, distance: float) -> tuple[float, float, float] | None:
    """A pose ``distance`` out from the middle of one of the piece's sides, facing it."""
    for segment, (nx, ny) in piece.faces():
        mx, my = (segment[0] + segment[2]) / 2.0, (segment[1] + segment[3]) / 2.0
        pose = (mx + nx * distance, my + ny * distance, math.atan2(-ny, -nx))
        try:
            world.set_robot_pose(*pose)
        except ValueError:
            continue
        return pose
    return None


def _out_of_the_way(world: SimWorld) -> None:
    corner_x, corner_y = world.layout.half_x - 0.05, world.layout.half_y - 0.05
    for name, (sx, sy) in zip(world.config.tubes.names, ((1, 1), (-1, 1), (-1, -1))):
        world.set_tube(name, sx * corner_x, sy * corner_y)


def _pieces(worlds, kind: str):
    return [(world, piece) for world in worlds for piece in world.layout.obstacles if piece.kind == kind]


@pytest.mark.parametrize("kind", ["box", "chair_leg", "bag"])
def test_the_lidar_ranges_a_piece_at_its_drawn_distance(exact_config, ranges, tools, kind):
    checked = 0
    for seed in SEEDS:
        world = SimWorld(exact_config, seed=seed, randomized=ranges)
        for piece in (p for p in world.layout.obstacles if p.kind == kind):
            if _facing(world, piece, 0.5) is None:
                continue
            _out_of_the_way(world)
            world.step(0.2)
            assert tools.range_at(world.latest_scan(), 0.0) == pytest.approx(0.5, abs=0.01)
            checked += 1
        if checked >= 3:
            break
    assert checked >= 3


@pytest.mark.parametrize("kind", ["box", "chair_leg", "bag"])
def test_the_camera_renders_a_piece_in_its_colour_and_height_and_no_tube_is_seen_in_it(sim_config, ranges, tools,
                                                                                         kind):
    perception = load_perception_config(config_file("perception.yaml"))
    checked = 0
    for seed in SEEDS:
        world = SimWorld(sim_config, seed=seed, randomized=ranges)
        for piece in (p for p in world.layout.obstacles if p.kind == kind):
            distance = 0.8
            if _facing(world, piece, distance) is None:
                continue
            tools.park_tubes_behind(world)
            image = world.render_camera()
            camera = world.config.camera
            depth = distance - camera.mount_forward
            column = image[:, camera.width // 2].astype(float)
            top = camera.cy - (piece.height - camera.mount_height) * camera.fy / depth
            bottom = camera.cy + camera.mount_height * camera.fy / depth
            inside = column[int(top) + 3:int(bottom) - 2]
            # Its colour, shaded, under the room's cast: the channels in the drawn proportion.
            drawn = np.array(piece.bgr, dtype=float) * np.array(world.draw.colour_cast)
            cosine = inside @ drawn / (np.linalg.norm(inside, axis=1) * np.linalg.norm(drawn))
            mean = inside.mean(axis=0)
            assert cosine.min() > 0.98 and mean @ drawn / (np.linalg.norm(mean) * np.linalg.norm(drawn)) > 0.998
            # No tube is seen in it (a decoy lying before it is, wholly below the horizon).
            half = camera.fx * max(piece.length, piece.width) / 2.0 / (depth - max(piece.length, piece.width))
            span = (camera.cx - half, camera.cx + half)
            assert not [tube for tube in detect_tubes(image, world.camera_matrix, perception.hsv)
                        if tube.bbox[0] < span[1] and tube.bbox[0] + tube.bbox[2] > span[0]
                        and tube.bbox[1] < camera.cy]
            checked += 1
        if checked >= 3:
            break
    assert checked >= 3


def test_the_body_runs_into_clutter_as_into_a_wall(sim_config, ranges):
    world = next(w for w in (SimWorld(sim_config, seed=seed, randomized=ranges) for seed in SEEDS)
                 if any(p.kind == "box" for p in w.layout.obstacles))
    box = next(p for p in world.layout.obstacles if p.kind == "box")
    assert _facing(world, box, 0.4) is not None
    _out_of_the_way(world)
    with pytest.raises(ValueError, match="clutter"):
        world.set_robot_pose(box.x, box.y, 0.0)
    for _ in range(60):
        world.command_velocity(0.2, 0.0)
        world.step(0.1)
    assert world.collisions == 1
    x, y, _ = world.robot_pose()
    assert math.hypot(x - box.x, y - box.y) > world.config.base.body_radius
    assert [event.kind for event in world.events].count("collision") == 1


def test_a_decoy_shows_a_flat_blob_of_a_tubes_colour_that_the_lidar_passes_over(exact_config, ranges, tools):
    perception = load_perception_config(config_file("perception.yaml"))
    checked = 0
    for seed in SEEDS:
        world = SimWorld(exact_config, seed=seed, randomized=ranges)
        for decoy in (p for p in world.layout.obstacles if p.kind == "decoy"):
            distance = 0.7
            if _facing(world, decoy, distance) is None:
                continue
            tools.park_tubes_behind(world)
            world.step(0.2)
            # Lower than the lidar: the beam straight ahead passes over it.
            assert tools.range_at(world.latest_scan(), 0.0) > distance + max(decoy.length, decoy.width)
            mimicked = min(world.config.tubes.colours_bgr,
                           key=lambda name: _colour_distance(world.config.tubes.colours_bgr[name], decoy.bgr))
            blobs = [tube for tube in detect_tubes(world.render_camera(), world.camera_matrix, perception.hsv)
                     if abs(tube.cx - world.config.camera.cx) < 40]
            assert [blob.colour for blob in blobs] == [mimicked]
            # Not a tube's shape: wider than tall, wholly below the horizon (a tube reaches it).
            _, top, width, height = blobs[0].bbox
            assert width > height and top > world.config.camera.cy + 5
            assert world.tube_states().keys() == world.config.tubes.colours_bgr.keys()
            checked += 1
    assert checked >= 3
