"""The simulator's parameters, loaded from ``config/sim.yaml`` (the arm's limits and
named poses from ``config/arm.yaml``, where the camera, the lidar and the arm sit from
``config/robot_geometry.yaml``, which the tree reads too).

Every number the world uses lives in those files; this module only reads and checks
them. A missing or malformed value raises :class:`SimConfigError` naming the file and
the key, never a deep traceback.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from bt_executor.common.config_fields import Bounds, ConfigFileError, YamlFields, bounded, check_choice
from bt_executor.common.paths import config_file
from bt_executor.motion.arm_config import ArmConfig, GripperConfig, load_arm_config
from bt_executor.robot.geometry import ArmMount, CameraMount, GeometryError, load_robot_geometry

Colour = tuple[int, int, int]
Range = tuple[float, float]


class SimConfigError(ConfigFileError):
    """A simulator configuration file is missing, unreadable or holds a bad value."""


@dataclass(frozen=True)
class ArenaConfig:
    size_x: float
    size_y: float
    wall_height: float
    wall_bgr: Colour
    floor_bgr: Colour
    room_bgr: Colour


# The Create 3 motion_control node's safety_override values (create3_docs api/safety.md).
SAFETY_OVERRIDES: tuple[str, ...] = ("none", "backup_only", "full")


def check_safety_override(value: str) -> str:
    """Returns ``value`` if it is one of ``SAFETY_OVERRIDES``; else a ValueError naming them."""
    return check_choice(value, SAFETY_OVERRIDES)


# The world kinds of mission_sim --world and world_sim's world parameter: nominal, or
# drawn from the seed within the randomized: ranges (sim/randomized_world.py).
WORLD_KINDS: tuple[str, ...] = ("nominal", "randomized")


def check_world(value: str) -> str:
    """Returns ``value`` if it names a world kind; else a ValueError naming them."""
    return check_choice(value, WORLD_KINDS)


@dataclass(frozen=True)
class BaseConfig:
    body_radius: float
    max_linear: float
    max_linear_unsafe: float
    max_angular: float
    max_linear_acceleration: float
    max_angular_acceleration: float
    command_timeout: float
    start_offset_max: float
    tube_knock_probability: float
    backup_limit: float
    backup_warning: float
    hazard_rate_hz: float
    wheel_radius: float
    wheel_separation: float
    wheel_state_rate_hz: float
    cliff_sensors: dict[str, tuple[float, float]]


@dataclass(frozen=True)
class SimTubeConfig:
    diameter: float
    height: float
    clearance: float
    colours_bgr: dict[str, Colour]

    @property
    def radius(self) -> float:
        return self.diameter / 2.0

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.colours_bgr)


@dataclass(frozen=True)
class SimTagConfig:
    ids: tuple[int, ...]
    board_width: float
    board_height: float
    board_thickness: float
    board_bgr: Colour
    board_back_bgr: Colour
    marker_side: float
    marker_centre_height: float
    min_spacing: float
    free_standing_probability: float
    wall_corner_margin: float
    free_standing_wall_clearance: float
    free_standing_facing_jitter: float
    place_near: float
    place_far: float
    place_half_width: float


@dataclass(frozen=True)
class CameraConfig:
    width: int
    height: int
    fov_x: float
    fov_y: float
    mount_forward: float
    mount_height: float
    rate_hz: float
    jpeg_quality: int
    noise_sigma: float
    blur_sigma: float
    frame_id: str

    @property
    def fx(self) -> float:
        return (self.width / 2.0) / math.tan(self.fov_x / 2.0)

    @property
    def fy(self) -> float:
        return (self.height / 2.0) / math.tan(self.fov_y / 2.0)

    @property
    def cx(self) -> float:
        return self.width / 2.0

    @property
    def cy(self) -> float:
        return self.height / 2.0


@dataclass(frozen=True)
class LightingConfig:
    ambient: float
    diffuse: float
    azimuth: float
    gain_range: Range


@dataclass(frozen=True)
class SimLidarConfig:
    height: float
    angle_min: float
    angle_increment: float
    beams: int
    range_min: float
    range_max: float
    rate_hz: float
    noise_sigma: float
    frame_id: str
    mount_yaw: float

    @property
    def angle_max(self) -> float:
        return self.angle_min + (self.beams - 1) * self.angle_increment


@dataclass(frozen=True)
class OdometryConfig:
    rate_hz: float
    frame_id: str
    child_frame_id: str


@dataclass(frozen=True)
class SimArmConfig:
    """The simulated arm: where it sits (robot_geometry.yaml), its joint limits and named
    poses (arm.yaml, the records the tree reads), the pose it starts in and how often it
    reports its joints."""

    mount: ArmMount
    limits: ArmConfig
    start_positions: tuple[float, ...]
    joint_state_rate_hz: float


@dataclass(frozen=True)
class SimGripperConfig:
    """The simulated gripper: its travel and speed (arm.yaml's gripper, as the tree reads
    it), where it starts, and how it grasps, stalls and knocks tubes over."""

    limits: GripperConfig
    start_position: float
    stall_opening: float
    grasp_radius: float
    contact_radius: float
    knock_probability: float
    standing_release_height: float
    stall_timeout: float
    stall_velocity_threshold: float


@dataclass(frozen=True)
class FaultConfig:
    grasp_slip_probability: float
    grasp_slip_after_s: Range
    tube_nudge_at_s: Range
    tube_nudge_distance: Range
    camera_drop_probability: float
    camera_delay_s: float
    lidar_spike_fraction: float
    lidar_spike_range: Range
    tag_occlusion_at_s: Range
    tag_occlusion_duration_s: Range
    tag_occlusion_cover_fraction: float
    tag_occlusion_cover_bgr: Colour
    lighting_change_at_s: Range
    lighting_dim_gain: Range
    lighting_bright_gain: Range
    lighting_tint: float
    link_latency_s: float
    cliff_side: Range
    cliff_clearance: float


# A seed travels to world_sim as a ROS 2 integer parameter (64-bit signed); a larger one
# would arrive as a string.
SEED = Bounds(low=0, high=2**63 - 1, whole=True, why="a ROS 2 integer parameter")
# Sim seconds per wall second. The world renders the camera at 15 Hz of sim time, so
# at 20 it already renders 300 frames a wall second; beyond that the host falls behind
# and the executor judges its sensors stale.
REAL_TIME_FACTOR = Bounds(low=0.0, high=20.0, low_open=True)


@dataclass(frozen=True)
class NodeConfig:
    """Defaults of the ``world_sim`` node's parameters and its stepping."""

    seed: int = bounded(SEED)
    faults: str
    real_time_factor: float = bounded(REAL_TIME_FACTOR)
    cmd_vel_stamped: bool
    safety_override: str
    world: str
    step_period: float
    max_lag: float


@dataclass(frozen=True)
class TopdownConfig:
    pixels_per_metre: float
    margin: int


@dataclass(frozen=True)
class RewardConfig:
    goal: dict[str, int]
    value: int


@dataclass(frozen=True)
class SimConfig:
    """All simulator parameters. Sections are frozen; use ``dataclasses.replace`` to vary one."""

    physics_dt: float
    arena: ArenaConfig
    base: BaseConfig
    tubes: SimTubeConfig
    tags: SimTagConfig
    camera: CameraConfig
    lighting: LightingConfig
    lidar: SimLidarConfig
    odometry: OdometryConfig
    arm: SimArmConfig
    gripper: SimGripperConfig
    faults: FaultConfig
    node: NodeConfig
    topdown: TopdownConfig
    reward: RewardConfig

    @classmethod
    def load(cls, path: str | Path | None = None, arm_path: str | Path | None = None,
             geometry_path: str | Path | None = None) -> "SimConfig":
        """Reads the simulator configuration.

        Args:
            path: the sim YAML file; ``None`` for the shipped ``config/sim.yaml``.
            arm_path: the arm YAML file (limits, named poses); ``None`` for ``config/arm.yaml``.
            geometry_path: where the camera, the lidar and the arm sit (the file the tree
                reads too); ``None`` for ``config/robot_geometry.yaml``.

        Returns:
            The checked configuration.

        Raises:
            SimConfigError: a file is missing or unreadable, or a value is missing or bad.
        """
        sim = _Reader.load(path if path is not None else config_file("sim.yaml"))
        try:
            arm = load_arm_config(arm_path)
            geometry = load_robot_geometry(geometry_path)
        except (ValueError, GeometryError) as error:
            raise SimConfigError(str(error)) from None
        return cls(
            physics_dt=sim.number("physics_dt", positive=True),
            arena=_arena(sim.section("arena")),
            base=_base(sim.section("base"), geometry.cliff_sensors),
            tubes=_tubes(sim.section("tubes")),
            tags=_tags(sim.section("tags")),
            camera=_camera(sim.section("camera"), geometry.camera),
            lighting=_lighting(sim.section("lighting")),
            lidar=_lidar(sim.section("lidar"), geometry.lidar_height, geometry.lidar_yaw),
            odometry=_odometry(sim.section("odometry")),
            arm=_arm(sim.section("arm"), arm, geometry.arm),
            gripper=_gripper(sim.section("gripper"), arm.gripper),
            faults=_faults(sim.section("faults")),
            node=_node(sim.section("world_sim")),
            topdown=_topdown(sim.section("topdown")),
            reward=_reward(sim.section("reward"), sim.section("tubes"), sim.section("tags")),
        )


class _Reader(YamlFields):
    """One mapping of the simulator YAML file, read key by key; see ``YamlFields``."""

    error_type = SimConfigError


def _arena(r: _Reader) -> ArenaConfig:
    size_x, size_y = r.numbers("size", 2, positive=True)
    return ArenaConfig(size_x=size_x, size_y=size_y, wall_height=r.number("wall_height", positive=True),
                       wall_bgr=r.colour("wall_bgr"), floor_bgr=r.colour("floor_bgr"),
                       room_bgr=r.colour("room_bgr"))


def _base(r: _Reader, cliff_sensors: dict[str, tuple[float, float]]) -> BaseConfig:
    return BaseConfig(
        body_radius=r.number("body_radius", positive=True),
        max_linear=r.number("max_linear", positive=True),
        max_linear_unsafe=r.number("max_linear_unsafe", positive=True),
        max_angular=r.number("max_angular", positive=True),
        max_linear_acceleration=r.number("max_linear_acceleration", positive=True),
        max_angular_acceleration=r.number("max_angular_acceleration", positive=True),
        command_timeout=r.number("command_timeout", positive=True),
        start_offset_max=r.number("start_offset_max", minimum=0.0),
        tube_knock_probability=r.probability("tube_knock_probability"),
        backup_limit=r.number("backup_limit", minimum=0.0),
        backup_warning=r.number("backup_warning", minimum=0.0),
        hazard_rate_hz=r.number("hazard_rate_hz", positive=True),
        wheel_radius=r.number("wheel_radius", positive=True),
        wheel_separation=r.number("wheel_separation", positive=True),
        wheel_state_rate_hz=r.number("wheel_state_rate_hz", positive=True),
        cliff_sensors=cliff_sensors,
    )


def _tubes(r: _Reader) -> SimTubeConfig:
    colours = r.section("colours_bgr")
    names = colours.keys()
    if not names:
        raise r.error("colours_bgr", "must name at least one tube")
    return SimTubeConfig(diameter=r.number("diameter", positive=True), height=r.number("height", positive=True),
                      clearance=r.number("clearance", positive=True),
                      colours_bgr={name: colours.colour(name) for name in names})


def _tags(r: _Reader) -> SimTagConfig:
    ids = r.numbers("ids")
    if not ids or any(i != int(i) or not 0 <= i < 50 for i in ids) or len(set(ids)) != len(ids):
        raise r.error("ids", f"must be distinct DICT_4X4_50 ids (0..49), got {list(ids)!r}")
    box = r.section("placement_box")
    tags = SimTagConfig(
        ids=tuple(int(i) for i in ids),
        board_width=r.number("board_width", positive=True),
        board_height=r.number("board_height", positive=True),
        board_thickness=r.number("board_thickness", positive=True),
        board_bgr=r.colour("board_bgr"),
        board_back_bgr=r.colour("board_back_bgr"),
        marker_side=r.number("marker_side", positive=True),
        marker_centre_height=r.number("marker_centre_height", positive=True),
        min_spacing=r.number("min_spacing", positive=True),
        free_standing_probability=r.probability("free_standing_probability"),
        wall_corner_margin=r.number("wall_corner_margin", positive=True),
        free_standing_wall_clearance=r.number("free_standing_wall_clearance", positive=True),
        free_standing_facing_jitter=r.number("free_standing_facing_jitter", minimum=0.0),
        place_near=box.number("near", minimum=0.0),
        place_far=box.number("far", positive=True),
        place_half_width=box.number("half_width", positive=True),
    )
    if tags.marker_side >= tags.board_width:
        raise r.error("marker_side", f"must be smaller than board_width {tags.board_width} (quiet zone)")
    half = tags.marker_side / 2.0
    if not half < tags.marker_centre_height < tags.board_height - half:
        raise r.error("marker_centre_height", "must keep the marker on the board")
    if tags.place_far <= tags.place_near:
        raise box.error("far", "must be larger than near")
    return tags


def _camera(r: _Reader, mount: CameraMount) -> CameraConfig:
    return CameraConfig(
        width=r.integer("width", minimum=16), height=r.integer("height", minimum=16),
        fov_x=r.number("fov_x", positive=True, maximum=3.0), fov_y=r.number("fov_y", positive=True, maximum=3.0),
        mount_forward=mount.forward, mount_height=mount.height,
        rate_hz=r.number("rate_hz", positive=True), jpeg_quality=r.integer("jpeg_quality", minimum=1, maximum=100),
        noise_sigma=r.number("noise_sigma", minimum=0.0), blur_sigma=r.number("blur_sigma", minimum=0.0),
        frame_id=r.string("frame_id"),
    )


def _lighting(r: _Reader) -> LightingConfig:
    return LightingConfig(ambient=r.number("ambient", minimum=0.0), diffuse=r.number("diffuse", minimum=0.0),
                          azimuth=r.number("azimuth"), gain_range=r.range("gain_range", minimum=0.0))


def _lidar(r: _Reader, height: float, mount_yaw: float) -> SimLidarConfig:
    lidar = SimLidarConfig(
        height=height, angle_min=r.number("angle_min"),
        angle_increment=r.number("angle_increment", positive=True), beams=r.integer("beams", minimum=2),
        range_min=r.number("range_min", minimum=0.0), range_max=r.number("range_max", positive=True),
        rate_hz=r.number("rate_hz", positive=True), noise_sigma=r.number("noise_sigma", minimum=0.0),
        frame_id=r.string("frame_id"), mount_yaw=mount_yaw,
    )
    if lidar.range_max <= lidar.range_min:
        raise r.error("range_max", "must be larger than range_min")
    return lidar


def _odometry(r: _Reader) -> OdometryConfig:
    return OdometryConfig(rate_hz=r.number("rate_hz", positive=True), frame_id=r.string("frame_id"),
                          child_frame_id=r.string("child_frame_id"))


def _arm(r: _Reader, limits: ArmConfig, mount: ArmMount) -> SimArmConfig:
    start = r.string("start_pose")
    if start not in limits.poses:
        raise r.error("start_pose", f"names no pose of the arm configuration; known: {', '.join(limits.poses)}")
    return SimArmConfig(mount=mount, limits=limits, start_positions=limits.poses[start],
                     joint_state_rate_hz=r.number("joint_state_rate_hz", positive=True))


def _gripper(r: _Reader, limits: GripperConfig) -> SimGripperConfig:
    gripper = SimGripperConfig(
        limits=limits, start_position=r.number("start_position"), stall_opening=r.number("stall_opening"),
        grasp_radius=r.number("grasp_radius", positive=True), contact_radius=r.number("contact_radius", positive=True),
        knock_probability=r.probability("knock_probability"),
        standing_release_height=r.number("standing_release_height", positive=True),
        stall_timeout=r.number("stall_timeout", minimum=0.0),
        stall_velocity_threshold=r.number("stall_velocity_threshold", positive=True),
    )
    if not limits.position_min < gripper.stall_opening < limits.position_max:
        raise r.error("stall_opening", "must lie inside the gripper's position limits")
    if gripper.contact_radius <= gripper.grasp_radius:
        raise r.error("contact_radius", "must be larger than grasp_radius")
    return gripper


def _faults(r: _Reader) -> FaultConfig:
    slip, nudge = r.section("grasp_slip"), r.section("tube_nudge")
    drop, delay = r.section("camera_drop"), r.section("camera_delay")
    spikes, occlusion, light = r.section("lidar_spikes"), r.section("tag_occlusion"), r.section("lighting_change")
    return FaultConfig(
        grasp_slip_probability=slip.probability("probability"),
        grasp_slip_after_s=slip.range("after_s", minimum=0.0),
        tube_nudge_at_s=nudge.range("at_s", minimum=0.0),
        tube_nudge_distance=nudge.range("distance", minimum=0.0),
        camera_drop_probability=drop.probability("probability"),
        camera_delay_s=delay.number("delay_s", minimum=0.0),
        lidar_spike_fraction=spikes.probability("fraction"),
        lidar_spike_range=spikes.range("range", minimum=0.0),
        tag_occlusion_at_s=occlusion.range("at_s", minimum=0.0),
        tag_occlusion_duration_s=occlusion.range("duration_s", minimum=0.0),
        tag_occlusion_cover_fraction=occlusion.probability("cover_fraction"),
        tag_occlusion_cover_bgr=occlusion.colour("cover_bgr"),
        lighting_change_at_s=light.range("at_s", minimum=0.0),
        lighting_dim_gain=light.range("dim_gain", minimum=0.0),
        lighting_bright_gain=light.range("bright_gain", minimum=0.0),
        lighting_tint=light.probability("tint"),
        link_latency_s=r.section("link_latency").number("latency_s", minimum=0.0),
        cliff_side=r.section("cliff").range("side", minimum=0.0),
        cliff_clearance=r.section("cliff").number("clearance", minimum=0.0),
    )


def _node(r: _Reader) -> NodeConfig:
    faults = r.value("faults")
    return NodeConfig(seed=r.bounded("seed", SEED), faults=str(faults),
                      real_time_factor=r.bounded("real_time_factor", REAL_TIME_FACTOR),
                      cmd_vel_stamped=r.boolean("cmd_vel_stamped"), safety_override=_safety_override(r),
                      world=_world(r),
                      step_period=r.number("step_period", positive=True),
                      max_lag=r.number("max_lag", positive=True))


def _safety_override(r: _Reader) -> str:
    try:
        return check_safety_override(r.string("safety_override"))
    except ValueError as error:
        raise r.error("safety_override", str(error)) from None


def _world(r: _Reader) -> str:
    try:
        return check_world(r.string("world"))
    except ValueError as error:
        raise r.error("world", str(error)) from None


def _topdown(r: _Reader) -> TopdownConfig:
    return TopdownConfig(pixels_per_metre=r.number("pixels_per_metre", positive=True),
                         margin=r.integer("margin", minimum=0))


def _reward(r: _Reader, tubes: _Reader, tags: _Reader) -> RewardConfig:
    goal_section = r.section("goal")
    tube_names = set(tubes.section("colours_bgr").keys())
    tag_ids = {int(i) for i in tags.numbers("ids")}
    goal = {name: goal_section.integer(name) for name in goal_section.keys()}
    if set(goal) != tube_names:
        raise r.error("goal", f"must give a tag for each tube ({', '.join(sorted(tube_names))})")
    for name, tag in goal.items():
        if tag not in tag_ids:
            raise goal_section.error(name, f"{tag} is not one of the tag ids {sorted(tag_ids)}")
    return RewardConfig(goal=goal, value=r.integer("value"))


@dataclass(frozen=True)
class RandomizedRanges:
    """The ``randomized:`` section of ``config/sim.yaml``: each quantity a randomized
    world draws, as ``(min, max)``."""

    arena_x: Range
    arena_y: Range
    tube_diameter: Range
    tube_height: Range
    tag_side: Range
    boxes: Range
    box_side: Range
    box_height: Range
    chairs: Range
    chair_leg_spacing: Range
    chair_leg_side: Range
    chair_height: Range
    bags: Range
    bag_length: Range
    bag_width: Range
    bag_height: Range
    clutter_grey: Range
    clutter_warmth: Range
    clutter_clearance: float
    floor_grey: Range
    floor_warmth: Range
    wall_grey: Range
    wall_warmth: Range
    light_gradient: Range
    colour_cast: Range
    decoys: Range
    decoy_length: Range
    decoy_width: Range
    decoy_height: Range
    decoy_greying: Range
    wheel_slip: Range
    odometry_scale_error: Range
    odometry_turn_error: Range
    odometry_heading_drift: Range
    command_latency: Range
    camera_focal_error: Range
    camera_centre_error: Range
    camera_forward_error: Range
    camera_height_error: Range
    camera_tilt: Range
    camera_roll: Range
    arm_joint_offset: Range
    gripper_calibration_error: Range
    lens_k1: Range
    lens_k2: Range
    shadow_strength: Range
    light_elevation: Range


def load_randomized_ranges(path: str | Path | None = None,
                           geometry_path: str | Path | None = None) -> RandomizedRanges:
    """Reads and checks the ranges a randomized world draws from.

    Args:
        path: the sim YAML file; ``None`` for the shipped ``config/sim.yaml``.
        geometry_path: the robot geometry (the lidar's height bounds the tubes' height);
            ``None`` for ``config/robot_geometry.yaml``.

    Raises:
        SimConfigError: the section or a range is missing, or a range is not
            ``[min, max]`` or leaves what the world can hold (naming the file and key).
    """
    sim = _Reader.load(path if path is not None else config_file("sim.yaml"))
    try:
        lidar_height = load_robot_geometry(geometry_path).lidar_height
    except GeometryError as error:
        raise SimConfigError(str(error)) from None
    board_width = sim.section("tags").number("board_width", positive=True)
    r = sim.section("randomized")

    def within(key: str, low: float, high: float, why: str) -> Range:
        drawn = r.range(key)
        if drawn[0] <= low or drawn[1] >= high:
            raise r.error(key, f"must lie strictly between {low:g} and {high:g} ({why}), got {list(drawn)!r}")
        return drawn

    def count(key: str) -> Range:
        drawn = within(key, -1.0, 5.0, "pieces")
        if any(value != int(value) for value in drawn):
            raise r.error(key, f"must be whole numbers of pieces, got {list(drawn)!r}")
        return drawn

    def seen(key: str) -> Range:
        return within(key, lidar_height, 1.0, "metres; above the lidar, which must see the clutter")

    return RandomizedRanges(
        # Below 2 m the layout's clearances leave no room for the boards and tubes.
        arena_x=within("arena_x", 2.0, 10.0, "metres of arena side"),
        arena_y=within("arena_y", 2.0, 10.0, "metres of arena side"),
        tube_diameter=within("tube_diameter", 0.0, 0.06, "metres; the open gripper spans about 6 cm"),
        tube_height=within("tube_height", lidar_height, 1.0, "metres; above the lidar, which must see the tubes"),
        tag_side=within("tag_side", 0.0, board_width, "metres; inside the board's width, tags.board_width"),
        boxes=count("boxes"), box_side=within("box_side", 0.0, 1.0, "metres"), box_height=seen("box_height"),
        chairs=count("chairs"), chair_leg_spacing=within("chair_leg_spacing", 0.0, 1.0, "metres"),
        chair_leg_side=within("chair_leg_side", 0.0, 0.1, "metres"), chair_height=seen("chair_height"),
        bags=count("bags"), bag_length=within("bag_length", 0.0, 1.0, "metres"),
        bag_width=within("bag_width", 0.0, 1.0, "metres"), bag_height=seen("bag_height"),
        clutter_grey=within("clutter_grey", 0.0, 256.0, "grey levels"),
        clutter_warmth=within("clutter_warmth", -0.01, 0.5, "a fraction; more would look like a tube's colour"),
        clutter_clearance=r.number("clutter_clearance", minimum=0.0),
        floor_grey=within("floor_grey", 0.0, 256.0, "grey levels"),
        floor_warmth=within("floor_warmth", -0.5, 0.5, "a fraction"),
        wall_grey=within("wall_grey", 0.0, 256.0, "grey levels"),
        wall_warmth=within("wall_warmth", -0.5, 0.5, "a fraction"),
        light_gradient=within("light_gradient", -0.01, 0.3, "gain per metre; more turns a far wall black"),
        colour_cast=within("colour_cast", 0.5, 1.5, "a channel's gain"),
        decoys=count("decoys"), decoy_length=within("decoy_length", 0.0, 1.0, "metres"),
        decoy_width=within("decoy_width", 0.0, 1.0, "metres"),
        decoy_height=within("decoy_height", 0.0, lidar_height, "metres; a flat box, below the lidar"),
        decoy_greying=within("decoy_greying", -0.01, 1.0, "a fraction"),
        wheel_slip=within("wheel_slip", -0.01, 0.5, "a fraction of the wheels' travel"),
        odometry_scale_error=within("odometry_scale_error", -0.5, 0.5, "a fraction"),
        odometry_turn_error=within("odometry_turn_error", -0.5, 0.5, "a fraction"),
        odometry_heading_drift=within("odometry_heading_drift", -0.1, 0.1, "rad/s"),
        command_latency=within("command_latency", -0.01, 1.0, "seconds"),
        camera_focal_error=within("camera_focal_error", -0.2, 0.2, "a fraction"),
        camera_centre_error=within("camera_centre_error", -20.0, 20.0, "pixels"),
        camera_forward_error=within("camera_forward_error", -0.05, 0.05, "metres"),
        camera_height_error=within("camera_height_error", -0.05, 0.05, "metres"),
        # A level-rendered frame is turned by a homography, whose replicated border grows with the angle.
        camera_tilt=within("camera_tilt", -0.1, 0.1, "rad"),
        camera_roll=within("camera_roll", -0.1, 0.1, "rad"),
        arm_joint_offset=within("arm_joint_offset", -0.1, 0.1, "rad"),
        gripper_calibration_error=within("gripper_calibration_error", -0.004, 0.004,
                                         "metres; the stall on a tube stays inside the gripper's limits"),
        lens_k1=within("lens_k1", -0.5, 0.5, "OpenCV's k1"),
        lens_k2=within("lens_k2", -0.2, 0.2, "OpenCV's k2"),
        shadow_strength=within("shadow_strength", -0.01, 0.9, "a fraction of the floor's light; none at 0 or below"),
        light_elevation=within("light_elevation", 0.2, 1.5707963267948966, "rad above the floor"),
    )
