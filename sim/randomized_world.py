"""The randomized world (``--world randomized``, issue 13): from its seed alone, a world
draws the room and the objects a real lab could show, within the ranges of
``config/sim.yaml``'s ``randomized:`` section, and the simulator then builds its layout
and renders its sensors from the drawn values.

The draws come from a random stream of their own, so a nominal world of the same seed
is untouched by them, and a seed gives the same draws in-process and in ``world_sim``.
The tree never sees a draw: only the sensors show it.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from bt_executor.sim.camera import CameraErrors
from bt_executor.sim.config import RandomizedRanges, SimConfig
from bt_executor.sim.layout import Obstacle

# Mixed into the seed's entropy: a stream apart from the world's own (SeedSequence(seed)
# and its spawned children), which nominal worlds use unchanged.
_STREAM = 13


@dataclass(frozen=True)
class WorldDraw:
    """What one randomized world drew (metres)."""

    arena_x: float
    arena_y: float
    tube_diameter: float
    tube_height: float
    tag_side: float
    floor_bgr: tuple[int, int, int]
    wall_bgr: tuple[int, int, int]
    light_gradient: float          # gain change per metre ...
    light_azimuth: float           # ... towards this world-frame direction
    colour_cast: tuple[float, float, float]   # each BGR channel's gain
    wheel_slip: float
    odometry_scale_error: float
    odometry_turn_error: float
    odometry_heading_drift: float
    command_latency: float
    camera_focal_error: tuple[float, float]    # fx, fy
    camera_centre_error: tuple[float, float]   # cx, cy, pixels
    camera_forward_error: float
    camera_height_error: float
    camera_tilt: float
    camera_roll: float
    arm_joint_offsets: tuple[float, ...]       # joint1..joint4
    gripper_calibration_error: float
    # Drawn once the layout is (sim/clutter.py), to keep clear of what it holds; the
    # decoys among them too.
    clutter: tuple[Obstacle, ...] = ()
    # Drawn last of all (``draw_optics``), so that adding them changed no other draw of a seed.
    lens_distortion: tuple[float, ...] = ()    # k1, k2, p1, p2, k3 (plumb_bob)
    shadow_strength: float = 0.0
    light_elevation: float = math.pi / 2.0     # straight overhead: no shadow beside anything

    def as_dict(self) -> dict:
        """Returns the draws as JSON-ready values, for the mission report."""
        def plain(value):
            if isinstance(value, float):
                return round(value, 4)
            if isinstance(value, tuple):
                return [item.as_dict() if isinstance(item, Obstacle) else plain(item) for item in value]
            return value

        return {"kind": "randomized", **{field.name: plain(getattr(self, field.name))
                                         for field in dataclasses.fields(self)}}

    def camera_errors(self) -> CameraErrors:
        """How the drawn camera differs from its calibration and its mount."""
        return CameraErrors(focal=self.camera_focal_error, centre=self.camera_centre_error,
                            forward=self.camera_forward_error, height=self.camera_height_error,
                            tilt=self.camera_tilt, roll=self.camera_roll)

    @property
    def light_gradient_xy(self) -> tuple[float, float]:
        """The light's gain change per metre along the world's x and y."""
        return (self.light_gradient * math.cos(self.light_azimuth), self.light_gradient * math.sin(self.light_azimuth))


def warmed_grey(grey: float, warmth: float) -> tuple[int, int, int]:
    """A grey level warmed towards brown (cooled towards blue below 0), as BGR: blue
    scaled by ``1 - warmth``, green by ``1 - warmth / 2``."""
    return tuple(int(np.clip(round(grey * gain), 0, 255)) for gain in (1.0 - warmth, 1.0 - warmth / 2.0, 1.0))


def draw_rng(seed: int) -> np.random.Generator:
    """Returns the random stream of a world's draws."""
    return np.random.default_rng(np.random.SeedSequence([int(seed), _STREAM]))


def draw_world(ranges: RandomizedRanges, rng: np.random.Generator) -> WorldDraw:
    """Draws each quantity uniformly within its range."""
    def uniform(span: tuple[float, float]) -> float:
        return float(rng.uniform(*span))

    return WorldDraw(arena_x=uniform(ranges.arena_x), arena_y=uniform(ranges.arena_y),
                     tube_diameter=uniform(ranges.tube_diameter), tube_height=uniform(ranges.tube_height),
                     tag_side=uniform(ranges.tag_side),
                     floor_bgr=warmed_grey(uniform(ranges.floor_grey), uniform(ranges.floor_warmth)),
                     wall_bgr=warmed_grey(uniform(ranges.wall_grey), uniform(ranges.wall_warmth)),
                     light_gradient=uniform(ranges.light_gradient), light_azimuth=float(rng.uniform(-math.pi, math.pi)),
                     colour_cast=tuple(uniform(ranges.colour_cast) for _ in range(3)),
                     wheel_slip=uniform(ranges.wheel_slip), odometry_scale_error=uniform(ranges.odometry_scale_error),
                     odometry_turn_error=uniform(ranges.odometry_turn_error),
                     odometry_heading_drift=uniform(ranges.odometry_heading_drift),
                     command_latency=uniform(ranges.command_latency),
                     camera_focal_error=(uniform(ranges.camera_focal_error), uniform(ranges.camera_focal_error)),
                     camera_centre_error=(uniform(ranges.camera_centre_error), uniform(ranges.camera_centre_error)),
                     camera_forward_error=uniform(ranges.camera_forward_error),
                     camera_height_error=uniform(ranges.camera_height_error),
                     camera_tilt=uniform(ranges.camera_tilt), camera_roll=uniform(ranges.camera_roll),
                     arm_joint_offsets=tuple(uniform(ranges.arm_joint_offset) for _ in range(4)),
                     gripper_calibration_error=uniform(ranges.gripper_calibration_error))


def draw_optics(ranges: RandomizedRanges, rng: np.random.Generator) -> dict:
    """Draws the lens's radial distortion (``plumb_bob`` coefficients) and the floor's
    shadows, as ``WorldDraw`` fields."""
    lens = (float(rng.uniform(*ranges.lens_k1)), float(rng.uniform(*ranges.lens_k2)), 0.0, 0.0, 0.0)
    return {"lens_distortion": lens, "shadow_strength": float(rng.uniform(*ranges.shadow_strength)),
            "light_elevation": float(rng.uniform(*ranges.light_elevation))}


def drawn_config(config: SimConfig, draw: WorldDraw) -> SimConfig:
    """Returns ``config`` with the drawn arena (size, floor and wall colours), tubes and tags.

    The gripper's fingers stop on a tube where its width is: each finger of the
    OpenMANIPULATOR-X's gripper travels by the joint's position (ROBOTIS open_manipulator,
    open_manipulator_description/urdf/open_manipulator_x/open_manipulator_x.urdf: the
    prismatic gripper_right_joint mimics gripper_left_joint, multiplier 1, on the opposite
    axis), so a tube ``d`` wider
    stops the joint ``d / 2`` further open; an encoder reading ``e`` high shows that stop
    ``e`` higher.
    """
    tubes, gripper = config.tubes, config.gripper
    stall = gripper.stall_opening + (draw.tube_diameter - tubes.diameter) / 2.0 + draw.gripper_calibration_error
    return dataclasses.replace(
        config,
        arena=dataclasses.replace(config.arena, size_x=draw.arena_x, size_y=draw.arena_y, floor_bgr=draw.floor_bgr,
                                  wall_bgr=draw.wall_bgr),
        tubes=dataclasses.replace(tubes, diameter=draw.tube_diameter, height=draw.tube_height),
        tags=dataclasses.replace(config.tags, marker_side=draw.tag_side),
        gripper=dataclasses.replace(gripper, stall_opening=stall),
    )
