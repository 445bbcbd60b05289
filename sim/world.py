"""The simulated world: one TurtleBot 4 with its arm in an arena with three tubes and
three tag boards, advanced in fixed physics steps, producing camera, lidar, odometry and
joint states at their rates.

The behaviour tree sees this world only through the sensor records (and commands it
through the ``command_*`` calls); ``tube_states``, ``placement``, ``robot_pose``,
``collisions``, ``path`` and ``events`` are ground truth for judging missions.
"""
from __future__ import annotations

import collections
import dataclasses
import heapq
import itertools
import math
from dataclasses import dataclass

import cv2
import numpy as np

from bt_executor.robot.types import (
    ARM_JOINTS, GRIPPER_JOINT, WHEEL_JOINTS, CameraFrame, Hazard, Hazards, JointStates, JointTrajectory,
    LaserScan, Odometry,
)
from bt_executor.sim.arm import ArmModel
from bt_executor.sim.base import DiffDriveBase
from bt_executor.sim.camera import CameraErrors, CameraRenderer, Lighting, Shadows
from bt_executor.sim.cliff import CliffDrop, draw_cliff
from bt_executor.sim.clutter import draw_clutter
from bt_executor.sim.config import RandomizedRanges, SimConfig
from bt_executor.sim.faults import FAULT_NAMES, FaultSchedule, FaultSet
from bt_executor.sim.geometry import point_rectangle_offset, point_segment_distance, wrap_angle
from bt_executor.sim.grasp import Contact, GripperPoint, classify_close, classify_motion, palm_push
from bt_executor.sim.gripper import GripperGoal, GripperModel
from bt_executor.sim.layout import WorldLayout, generate_layout
from bt_executor.sim.lidar import LidarScanner
from bt_executor.sim.randomized_world import WorldDraw, draw_optics, draw_rng, draw_world, drawn_config
from bt_executor.sim.tubes import Tube, TubeState, out_of_board, placement_tag

_EPS = 1e-9
_PATH_SPACING = 0.01
_CONTACT_RELEASE = 0.005


# The events of contact: the body against a wall, a board or clutter, and a tube pushed
# or knocked over (by the body, which ``SimWorld.collisions`` counts, or the gripper).
COLLISION_EVENTS = frozenset({"collision", "tube_pushed", "tube_knocked"})


@dataclass(frozen=True)
class SimEvent:
    """Something notable that happened in the world (for reports and debugging)."""

    time: float
    kind: str
    detail: str


class _Rate:
    """Fires at a fixed rate on the world's clock, without bursts after a stall."""

    def __init__(self, rate_hz: float):
        self.period = 1.0 / rate_hz
        self.due = 0.0

    def fire(self, now: float) -> bool:
        if now + _EPS < self.due:
            return False
        self.due += self.period
        if self.due <= now:
            self.due = now + self.period
        return True


class SimWorld:
    """A seeded, reproducible world.

    Args:
        config: simulator configuration; ``None`` loads ``config/sim.yaml``.
        seed: fixes the layout, sensor noise, contacts and fault timing.
        faults: the faults to inject; ``None`` for none.
        safety_override: the Create 3's ``safety_override`` (``none``, ``backup_only``, ``full``).
        randomized: the ranges of a randomized world (``config/sim.yaml``'s ``randomized:``),
            which draws its arena, tubes and tags from the seed; ``None`` for the nominal world.

    Raises:
        ValueError: an unknown ``safety_override``.
    """

    def __init__(self, config: SimConfig | None = None, seed: int = 0, faults: FaultSet | None = None,
                 safety_override: str = "none", randomized: RandomizedRanges | None = None):
        self.config = config if config is not None else SimConfig.load()
        self.seed = int(seed)
        self.draw: WorldDraw | None = None
        if randomized is not None:
            drawing = draw_rng(self.seed)
            self.draw = draw_world(randomized, drawing)
            self.config = drawn_config(self.config, self.draw)
        self.faults = faults if faults is not None else FaultSet()
        streams = np.random.SeedSequence(self.seed).spawn(6 + len(FAULT_NAMES))
        layout_rng, camera_rng, lidar_rng, self._contact_rng, room_rng, schedule_rng = (
            np.random.default_rng(s) for s in streams[:6])
        self._fault_rng = {name: np.random.default_rng(s) for name, s in zip(FAULT_NAMES, streams[6:])}
        self.layout: WorldLayout = generate_layout(self.config, layout_rng)
        if randomized is not None:
            clutter = draw_clutter(randomized, self.config, self.layout, drawing)
            self.draw = dataclasses.replace(self.draw, clutter=clutter, **draw_optics(randomized, drawing))
            self.layout = dataclasses.replace(self.layout, obstacles=clutter)
        x0, y0, yaw0 = self.layout.robot_start
        self._base = DiffDriveBase(self.config.base, x0, y0, yaw0, safety_override,
                                   slip=0.0 if self.draw is None else self.draw.wheel_slip)
        self._arm = ArmModel(self.config.arm, offsets=None if self.draw is None else self.draw.arm_joint_offsets)
        self._gripper = GripperModel(self.config.gripper)
        self._tubes = {name: Tube(name, x, y) for name, (x, y) in self.layout.tube_starts.items()}
        self.cliff: CliffDrop | None = (draw_cliff(self.config, self.layout, self.layout.tube_starts.values(),
                                                   self._fault_rng["cliff"]) if "cliff" in self.faults else None)
        self._cliff_sensors_over: tuple[str, ...] = ()
        gradient, cast = ((0.0, 0.0), (1.0, 1.0, 1.0)) if self.draw is None else \
            (self.draw.light_gradient_xy, self.draw.colour_cast)
        self._renderer = CameraRenderer(self.config, self.layout, camera_rng, light_gradient=gradient,
                                        errors=CameraErrors() if self.draw is None else self.draw.camera_errors(),
                                        lens=() if self.draw is None else self.draw.lens_distortion,
                                        shadows=None if self.draw is None else Shadows(
                                            self.draw.shadow_strength, self.draw.light_elevation))
        self._lidar = LidarScanner(self.config, self.layout, lidar_rng)
        self._schedule = FaultSchedule.draw(self.faults, self.config.faults, self.config.tags.ids, schedule_rng)
        self._room = Lighting(gain=float(room_rng.uniform(*self.config.lighting.gain_range)), tint=cast)
        self._odom_origin = (x0, y0, yaw0)
        # A randomized world's odometry integrates the wheels' speeds with its drawn errors
        # (a nominal world's is the true pose from the start).
        self._odom_estimate: list[float] | None = None if self.draw is None else [0.0, 0.0, 0.0]

        self._steps = 0
        self._time = 0.0
        self._pending = 0.0
        self._camera_rate = _Rate(self.config.camera.rate_hz)
        self._lidar_rate = _Rate(self.config.lidar.rate_hz)
        self._odom_rate = _Rate(self.config.odometry.rate_hz)
        self._hazard_rate = _Rate(self.config.base.hazard_rate_hz)
        self._joint_rate = _Rate(self.config.arm.joint_state_rate_hz)
        self._wheel_rate = _Rate(self.config.base.wheel_state_rate_hz)
        # A slow link (WiFi, a loaded host) delivers every sensor record late and
        # applies every base command late, each by the same delay.
        self._link_delay = self.config.faults.link_latency_s if "link_latency" in self.faults else 0.0
        self._command_delay = self._link_delay + (0.0 if self.draw is None else self.draw.command_latency)
        # Records on their way, by the time they arrive: a delayed camera frame can be
        # overtaken by a lidar scan sent after it.
        self._records_in_flight: list[tuple[float, int, str, object]] = []
        self._records_sent = itertools.count()
        self._commands_in_flight: collections.deque[tuple[float, float, float]] = collections.deque()
        self._camera_jpeg: tuple[float, bytes] | None = None
        self._camera_frame: CameraFrame | None = None
        self._scan: LaserScan | None = None
        self._odometry: Odometry | None = None
        self._joint_states: JointStates | None = None
        self._wheel_states: JointStates | None = None
        self._hazards: Hazards | None = None
        self._reverse_refused = False

        self._held: Tube | None = None
        self._grip_offset = 0.0
        self._slip_at: float | None = None
        self._nudged = False
        self._in_contact = False
        self._body_contacts: set[str] = set()
        self._gripper_point = self._gripper_world()
        self._placement_of: tuple | None = None
        self._penetration: tuple[float, float, float] = (math.nan, math.nan, 0.0)

        self.collisions = 0
        self.frames_rendered = 0
        self.frames_dropped = 0
        self.path: list[tuple[float, float]] = [(x0, y0)]
        self.events: list[SimEvent] = []
        self._update_placement()

    # --- time ----------------------------------------------------------------------
    @property
    def time(self) -> float:
        """Sim time, seconds since the world started."""
        return self._time

    def step(self, dt: float) -> None:
        """Advances the world by ``dt`` seconds in fixed physics steps, producing sensor
        data at their rates. Time not filling a whole physics step carries over.

        Raises:
            ValueError: ``dt`` is negative or not finite.
        """
        if not math.isfinite(dt) or dt < 0.0:
            raise ValueError(f"world step must be a non-negative time, got {dt!r}")
        physics_dt = self.config.physics_dt
        self._pending += dt
        while self._pending >= physics_dt - _EPS:
            self._pending -= physics_dt
            self._physics_step(physics_dt)

    # --- commands ------------------------------------------------------------------
    def command_velocity(self, linear: float, angular: float) -> None:
        """Base velocity command (m/s, rad/s), as on ``cmd_vel``; it lapses after the timeout."""
        if self._command_delay > 0.0:
            self._commands_in_flight.append((self.time + self._command_delay, linear, angular))
        else:
            self._base.command(linear, angular, self.time)

    def command_arm(self, trajectory: JointTrajectory) -> None:
        """Replaces the arm trajectory, as the JointTrajectoryController does.

        Raises:
            ValueError: the controller's reason for rejecting it (an empty or malformed
                trajectory); the arm's motion is unchanged.
        """
        self._arm.command(trajectory, self.time)

    def command_gripper(self, position: float, max_effort: float) -> GripperGoal:
        """Sends a GripperCommand goal; its ``result`` appears when the fingers get there or stall."""
        return self._gripper.command(position, max_effort)

    def stop_gripper(self) -> None:
        """Holds the fingers where they are (a cancelled goal); the running goal ends cancelled."""
        self._gripper.command(self._gripper.position, 0.0)

    # --- sensors -------------------------------------------------------------------
    @property
    def odometry_origin(self) -> tuple[float, float, float]:
        """Where the odometry frame is in the world frame: the robot's start pose ``(x, y, yaw)``."""
        return self._odom_origin

    @property
    def camera_matrix(self) -> np.ndarray:
        """The camera's intrinsic matrix K."""
        return self._renderer.camera_matrix.copy()

    @property
    def camera_distortion(self) -> tuple[float, ...]:
        """The lens's distortion as camera_info reports it (``plumb_bob``; empty for none)."""
        return self._renderer.distortion

    def latest_camera_jpeg(self) -> tuple[float, bytes] | None:
        """Newest delivered camera frame as ``(stamp, JPEG bytes)``."""
        return self._camera_jpeg

    def latest_camera(self) -> CameraFrame | None:
        """Newest delivered camera frame, decoded from its JPEG."""
        if self._camera_jpeg is None:
            return None
        stamp, data = self._camera_jpeg
        if self._camera_frame is None or self._camera_frame.stamp != stamp:
            image = cv2.imdecode(np.frombuffer(data, dtype=np.uint8), cv2.IMREAD_COLOR)
            self._camera_frame = CameraFrame(stamp=stamp, image=image, camera_matrix=self.camera_matrix,
                                             distortion=self.camera_distortion)
        return self._camera_frame

    def latest_scan(self) -> LaserScan | None:
        return self._scan

    def latest_odometry(self) -> Odometry | None:
        return self._odometry

    def latest_joint_states(self) -> JointStates | None:
        return self._joint_states

    def latest_wheel_states(self) -> JointStates | None:
        """The base's wheel joints (``WHEEL_JOINTS``), as the TurtleBot 4 publishes them on
        its own ``joint_states``: never the arm's, and no business of the tree's."""
        return self._wheel_states

    def latest_hazards(self) -> Hazards | None:
        """Newest hazard vector, as the Create 3 publishes it on ``hazard_detection``."""
        return self._hazards

    def render_camera(self) -> np.ndarray:
        """Renders the camera's view now, without JPEG or faults (for inspection)."""
        return self._renderer.render(self.robot_pose(), self._tubes.values(), self._lighting())

    # --- ground truth ----------------------------------------------------------------
    def world_record(self) -> dict:
        """The world's kind and, for a randomized one, every drawn value (for reports)."""
        return self.draw.as_dict() if self.draw is not None else {"kind": "nominal"}

    def tube_states(self) -> dict[str, TubeState]:
        """Tube name -> its true state."""
        return {name: tube.state() for name, tube in self._tubes.items()}

    def tube_records(self) -> dict[str, dict]:
        """Tube name -> its true state as JSON-ready values (position to the millimetre)."""
        return {name: {"x": round(state.x, 3), "y": round(state.y, 3), "standing": state.standing,
                       "held": state.held, "placed_tag": state.placed_tag}
                for name, state in self.tube_states().items()}

    def placement(self) -> tuple[int, ...]:
        """The tag each tube (pink, green, blue) stands at, 0 where none."""
        return tuple(tube.placed_tag for tube in self._tubes.values())

    def robot_pose(self) -> tuple[float, float, float]:
        """True robot pose ``(x, y, yaw)`` in the world frame."""
        return (self._base.x, self._base.y, self._base.yaw)

    def gripper_position(self) -> tuple[float, float, float]:
        """True gripper centre ``(x, y, z)`` in the world frame."""
        point = self._gripper_point
        return (point.x, point.y, point.z)

    def arm_positions(self) -> tuple[float, ...]:
        """joint1..joint4 as their encoders read them (a randomized world's links stand off
        by its drawn offsets)."""
        return tuple(float(q) for q in self._arm.positions)

    @property
    def fault_schedule(self) -> FaultSchedule:
        """When the timed faults of this world happen."""
        return self._schedule

    def held_tube(self) -> str | None:
        """Name of the tube in the gripper, if any."""
        return None if self._held is None else self._held.name

    # --- scenario set-up -------------------------------------------------------------
    def set_robot_pose(self, x: float, y: float, yaw: float) -> None:
        """Moves the robot (stopped) to a pose; odometry keeps its origin.

        Raises:
            ValueError: the body would overlap a wall, a board or clutter there.
        """
        if self._body_penetration(x, y) > _EPS:
            raise ValueError(f"robot pose ({x:.3f}, {y:.3f}) overlaps a wall, a board or clutter")
        self._base.teleport(x, y, yaw)
        self.path.append((x, y))
        self._gripper_point = self._gripper_world()

    def set_tube(self, name: str, x: float, y: float, standing: bool = True) -> None:
        """Puts a tube on the floor at ``(x, y)``, standing or lying.

        Raises:
            KeyError: no tube has that name.
        """
        if name not in self._tubes:
            raise KeyError(f"no tube named {name!r}; tubes: {', '.join(self._tubes)}")
        tube = self._tubes[name]
        if tube is self._held:
            self._held = None
            self._gripper.blocked_at = None
        tube.x, tube.y, tube.z, tube.held, tube.standing = x, y, 0.0, False, standing
        self._update_placement()

    # --- physics ---------------------------------------------------------------------
    def _physics_step(self, dt: float) -> None:
        now = self.time
        base = self._base
        while self._commands_in_flight and self._commands_in_flight[0][0] <= now + _EPS:
            due, linear, angular = self._commands_in_flight.popleft()
            base.command(linear, angular, due)
        previous = (base.x, base.y)
        base.step(dt, now)
        self._note_refused_reverse()
        self._resolve_body_collision(previous)
        if self._odom_estimate is not None:
            self._integrate_odometry(dt)
        self._sense_cliff()
        self._push_tubes_with_body()
        self._arm.step(dt, now)
        opening = self._gripper.position
        self._gripper.step(dt)
        point = self._gripper_world()
        self._gripper_contacts(self._gripper_point, point, opening)
        self._gripper_point = point
        self._carry_held_tube()
        self._steps += 1
        # Counted in whole steps, rounded once, so sums of dt never drift.
        self._time = round(self._steps * self.config.physics_dt, 9)
        self._timed_faults()
        self._update_placement()
        self._produce_sensors()

    def _gripper_world(self) -> GripperPoint:
        local = self._arm.gripper()
        base = self._base
        c, s = math.cos(base.yaw), math.sin(base.yaw)
        return GripperPoint(x=base.x + c * local.x - s * local.y, y=base.y + s * local.x + c * local.y,
                            z=local.z, heading=base.yaw + local.heading)

    def _body_penetration(self, x: float, y: float) -> float:
        # Asked every physics step, mostly where the body already was (standing still).
        seen_x, seen_y, depth = self._penetration
        if seen_x != x or seen_y != y:
            depth = self._body_penetration_at(x, y)
            self._penetration = (x, y, depth)
        return depth

    def _body_penetration_at(self, x: float, y: float) -> float:
        radius = self.config.base.body_radius
        layout = self.layout
        worst = radius - min(layout.half_x - abs(x), layout.half_y - abs(y))
        half_thickness = self.config.tags.board_thickness / 2.0
        for board in layout.boards:
            distance, _ = point_rectangle_offset(x, y, board.footprint_centre, board.along,
                                                 board.width / 2.0, half_thickness)
            worst = max(worst, radius - distance)
        for obstacle in layout.obstacles:
            distance, _ = point_rectangle_offset(x, y, (obstacle.x, obstacle.y), obstacle.axis,
                                                 obstacle.length / 2.0, obstacle.width / 2.0)
            worst = max(worst, radius - distance)
        return worst

    def _resolve_body_collision(self, previous: tuple[float, float]) -> None:
        base = self._base
        now_depth = self._body_penetration(base.x, base.y)
        if now_depth > 0.0 and now_depth > self._body_penetration(*previous) - _EPS:
            base.stop_at(*previous)
            if not self._in_contact:
                self._in_contact = True
                self.collisions += 1
                self._event("collision", f"body against a wall, a board or clutter at ({base.x:.2f}, {base.y:.2f})")
        elif now_depth < -_CONTACT_RELEASE:
            self._in_contact = False

    def _sense_cliff(self) -> None:
        """The cliff sensors over the drop, the base's refusal to drive on, and a fall."""
        drop, base = self.cliff, self._base
        if drop is None or base.fallen:
            return
        c, s = math.cos(base.yaw), math.sin(base.yaw)
        over = tuple(frame for frame, (sx, sy) in self.config.base.cliff_sensors.items()
                     if drop.contains(base.x + c * sx - s * sy, base.y + s * sx + c * sy))
        if over and not self._cliff_sensors_over:
            self._event("cliff", f"{', '.join(over)} over the drop")
        self._cliff_sensors_over = over
        base.cliff_detected = bool(over)
        if drop.contains(base.x, base.y):
            base.fallen = True
            self._event("cliff_fall", f"the robot went over the drop at ({base.x:.2f}, {base.y:.2f})")

    def _note_refused_reverse(self) -> None:
        refused = self._base.reverse_refused
        if refused and not self._reverse_refused:
            self._event("backup_limit", "the base refused to back up further (backup limit)")
        self._reverse_refused = refused

    def _tube_body_distance(self, tube: Tube) -> tuple[float, float, float]:
        """Distance from the robot centre to a tube, and the unit direction towards it."""
        bx, by = self._base.x, self._base.y
        if tube.standing:
            ax, ay, cx, cy = tube.x, tube.y, tube.x, tube.y
        else:
            half = self.config.tubes.height / 2.0
            ux, uy = math.cos(tube.fallen_heading) * half, math.sin(tube.fallen_heading) * half
            ax, ay, cx, cy = tube.x - ux, tube.y - uy, tube.x + ux, tube.y + uy
        distance = point_segment_distance(bx, by, ax, ay, cx, cy)
        dx, dy = tube.x - bx, tube.y - by
        norm = math.hypot(dx, dy) or 1.0
        return distance, dx / norm, dy / norm

    def _push_tubes_with_body(self) -> None:
        reach = self.config.base.body_radius + self.config.tubes.radius
        for tube in self._tubes.values():
            if tube.held:
                continue
            distance, ux, uy = self._tube_body_distance(tube)
            if distance >= reach:
                if distance > reach + _CONTACT_RELEASE:
                    self._body_contacts.discard(tube.name)
                continue
            if tube.name not in self._body_contacts:
                self._body_contacts.add(tube.name)
                self.collisions += 1
                if tube.standing and self._contact_rng.random() < self.config.base.tube_knock_probability:
                    tube.knock_over(math.atan2(uy, ux), self.config.tubes.height)
                    self._event("tube_knocked", f"{tube.name} knocked over by the robot body")
                    distance, ux, uy = self._tube_body_distance(tube)
                else:
                    self._event("tube_pushed", f"{tube.name} pushed by the robot body")
            shift = max(0.0, reach - distance) + 1e-4
            self._move_tube(tube, tube.x + ux * shift, tube.y + uy * shift)

    def _move_tube(self, tube: Tube, x: float, y: float) -> None:
        """Moves a tube on the floor, kept inside the walls, out of the boards and clear
        of the other tubes."""
        margin = self.config.tubes.radius
        tube.x = max(-self.layout.half_x + margin, min(self.layout.half_x - margin, x))
        tube.y = max(-self.layout.half_y + margin, min(self.layout.half_y - margin, y))
        for board in self.layout.boards:
            tube.x, tube.y = out_of_board(board, tube.x, tube.y, margin)
        if not tube.standing:
            return
        for other in self._tubes.values():
            if other is tube or other.held or not other.standing:
                continue
            dx, dy = other.x - tube.x, other.y - tube.y
            distance = math.hypot(dx, dy)
            overlap = 2.0 * margin - distance
            if overlap > 0.0:
                ux, uy = (dx / distance, dy / distance) if distance > 0 else (1.0, 0.0)
                other.x += ux * overlap
                other.y += uy * overlap

    def _hit_tube(self, tube: Tube, point: GripperPoint, cause: str) -> None:
        """The gripper strikes a standing tube: it falls over or is pushed out of reach."""
        dx, dy = tube.x - point.x, tube.y - point.y
        distance = math.hypot(dx, dy)
        heading = math.atan2(dy, dx) if distance > 1e-6 else point.heading
        if self._contact_rng.random() < self.config.gripper.knock_probability:
            tube.knock_over(heading, self.config.tubes.height)
            self._event("tube_knocked", f"{tube.name} knocked over by the gripper ({cause})")
        else:
            self._move_tube(tube, *self._beyond_fingertips(point, heading))
            self._event("tube_pushed", f"{tube.name} pushed by the gripper ({cause})")

    def _beyond_fingertips(self, point: GripperPoint, heading: float) -> tuple[float, float]:
        """The floor point just out of the fingers' reach from ``point`` along ``heading``."""
        reach = self.config.gripper.contact_radius + 1e-3
        return point.x + math.cos(heading) * reach, point.y + math.sin(heading) * reach

    def _gripper_contacts(self, previous: GripperPoint, point: GripperPoint, opening_before: float) -> None:
        gripper_config = self.config.gripper
        stall = gripper_config.stall_opening
        if self._held is None and opening_before > stall >= self._gripper.position:
            self._close_on(point)
        elif self._held is not None and self._gripper.target > stall:
            self._release(point)
        # Fingers commanded open count as open at once: a just-released tube stands between them.
        fingers_open = min(opening_before, self._gripper.position) > stall or self._gripper.target > stall
        for tube in self._tubes.values():
            if not tube.standing or tube.held:
                continue
            contact = classify_motion(previous, point, tube, fingers_open, self.config.tubes.height, gripper_config)
            if contact is Contact.HIT:
                self._hit_tube(tube, point, "moving into it")
            elif contact is Contact.PALM:
                self._move_tube(tube, *palm_push(point, tube, gripper_config))

    def _close_on(self, point: GripperPoint) -> None:
        height = self.config.tubes.height
        for tube in list(self._tubes.values()):
            if not tube.standing or tube.held:
                continue
            contact = classify_close(point, tube, height, self.config.gripper)
            if contact is Contact.BETWEEN:
                self._grasp(tube, point)
                return
            if contact is Contact.HIT:
                self._hit_tube(tube, point, "closing on it off-centre")

    def _grasp(self, tube: Tube, point: GripperPoint) -> None:
        stall = self.config.gripper.stall_opening
        self._held = tube
        tube.held = True
        tube.placed_tag = 0
        self._grip_offset = point.z - tube.z
        self._gripper.blocked_at = stall
        self._gripper.position = stall
        self._event("grasp", f"{tube.name} grasped")
        self._slip_at = None
        if "grasp_slip" in self.faults:
            rng, faults = self._fault_rng["grasp_slip"], self.config.faults
            slips = rng.random() < faults.grasp_slip_probability
            delay = float(rng.uniform(*faults.grasp_slip_after_s))
            self._slip_at = self.time + delay if slips else None

    def _let_go(self, point: GripperPoint, stands: bool, rng: np.random.Generator) -> Tube:
        """The held tube leaves the gripper for the floor below ``point``, standing or fallen."""
        tube = self._held
        self._held = None
        self._slip_at = None
        self._gripper.blocked_at = None
        tube.held = False
        tube.x, tube.y, tube.z = point.x, point.y, 0.0
        if not stands:
            tube.knock_over(float(rng.uniform(-math.pi, math.pi)), self.config.tubes.height)
        return tube

    def _release(self, point: GripperPoint) -> None:
        stands = point.z < self.config.gripper.standing_release_height
        tube = self._let_go(point, stands, self._contact_rng)
        if stands:
            self._event("release", f"{tube.name} set down at ({tube.x:.3f}, {tube.y:.3f})")
        else:
            self._event("release", f"{tube.name} dropped from {point.z:.2f} m and fell over")

    def _slip(self) -> None:
        """The held tube slides out of the fingers. Held as low as a tube is set down
        standing, its foot meets the floor first and it stands just ahead of the
        fingertips, where the closing fingers do not strike it; from higher up it falls."""
        point = self._gripper_point
        stands = point.z < self.config.gripper.standing_release_height
        tube = self._let_go(point, stands, self._fault_rng["grasp_slip"])
        if stands:
            self._move_tube(tube, *self._beyond_fingertips(point, point.heading))
            self._event("grasp_slip", f"{tube.name} slipped out of the gripper and stands at "
                                      f"({tube.x:.3f}, {tube.y:.3f})")
        else:
            self._event("grasp_slip", f"{tube.name} slipped out of the gripper from {point.z:.2f} m and fell over")

    def _carry_held_tube(self) -> None:
        tube = self._held
        if tube is None:
            return
        point = self._gripper_point
        tube.x, tube.y = point.x, point.y
        tube.z = max(0.0, point.z - self._grip_offset)

    # --- faults ----------------------------------------------------------------------
    def _timed_faults(self) -> None:
        now = self.time
        if self._held is not None and self._slip_at is not None and now >= self._slip_at:
            self._slip()
        nudge_at = self._schedule.nudge_at
        if nudge_at is not None and not self._nudged and now >= nudge_at:
            self._nudged = True
            self._nudge_tube()

    def _nudge_tube(self) -> None:
        rng = self._fault_rng["tube_nudge"]
        candidates = [tube for tube in self._tubes.values() if tube.standing and not tube.held and not tube.placed_tag]
        if not candidates:
            self._event("tube_nudge", "no free standing tube to nudge")
            return
        tube = candidates[int(rng.integers(len(candidates)))]
        radius = self.config.tubes.radius
        # Someone nudging a tube does not shove it against the robot or into another object.
        keep_off_robot = self.config.base.body_radius + 3.0 * radius
        for _ in range(50):
            heading = float(rng.uniform(-math.pi, math.pi))
            distance = float(rng.uniform(*self.config.faults.tube_nudge_distance))
            x, y = tube.x + math.cos(heading) * distance, tube.y + math.sin(heading) * distance
            if not self.layout.inside(x, y, 2.0 * radius):
                continue
            if math.hypot(x - self._base.x, y - self._base.y) < keep_off_robot:
                continue
            if any(math.hypot(x - o.x, y - o.y) < 3.0 * radius for o in self._tubes.values() if o is not tube):
                continue
            if any(board.distance_to(x, y) < 2.0 * radius for board in self.layout.boards):
                continue
            if any(math.hypot(x - o.x, y - o.y) < 2.0 * radius + max(o.length, o.width) for o in self.layout.obstacles):
                continue
            tube.x, tube.y = x, y
            self._event("tube_nudge", f"{tube.name} moved {distance:.2f} m by someone")
            return
        self._event("tube_nudge", f"no free spot to nudge {tube.name} to")

    def _lighting(self) -> Lighting:
        change = self._schedule.lighting_change
        if change is not None and self.time >= change.at:
            return Lighting(gain=self._room.gain * change.gain,
                            tint=tuple(room * changed for room, changed in zip(self._room.tint, change.tint)))
        return self._room

    def _update_placement(self) -> None:
        # Placement depends on the tubes' states alone; most physics steps move none.
        states = tuple((tube.x, tube.y, tube.z, tube.standing, tube.held) for tube in self._tubes.values())
        if states == self._placement_of:
            return
        self._placement_of = states
        for tube in self._tubes.values():
            tube.placed_tag = placement_tag(tube, self.layout.boards, self.config.tags)

    # --- sensors ---------------------------------------------------------------------
    def _produce_sensors(self) -> None:
        now = self.time
        if self._camera_rate.fire(now):
            self._capture_frame(now)
        if self._lidar_rate.fire(now):
            self._send_record(now, "_scan", self._lidar.scan(self.robot_pose(), self._tubes.values(), now,
                                                              spikes="lidar_spikes" in self.faults))
        if self._odom_rate.fire(now):
            self._send_record(now, "_odometry", self._odometry_now(now))
            x, y = self._base.x, self._base.y
            last = self.path[-1]
            if math.hypot(x - last[0], y - last[1]) >= _PATH_SPACING:
                self.path.append((x, y))
        if self._joint_rate.fire(now):
            self._send_record(now, "_joint_states", self._joint_states_now(now))
        if self._wheel_rate.fire(now):
            self._send_record(now, "_wheel_states", self._wheel_states_now(now))
        if self._hazard_rate.fire(now):
            self._send_record(now, "_hazards", self._hazards_now(now))
        while self._records_in_flight and self._records_in_flight[0][0] <= now + _EPS:
            _, _, attribute, record = heapq.heappop(self._records_in_flight)
            setattr(self, attribute, record)

    def _send_record(self, now: float, attribute: str, record: object, delay: float | None = None) -> None:
        """Delivers a sensor record into ``attribute``, at once or after ``delay`` (default: the link's)."""
        delay = self._link_delay if delay is None else delay
        if delay > 0.0:
            heapq.heappush(self._records_in_flight, (now + delay, next(self._records_sent), attribute, record))
        else:
            setattr(self, attribute, record)

    def _capture_frame(self, now: float) -> None:
        if "camera_drop" in self.faults and \
                self._fault_rng["camera_drop"].random() < self.config.faults.camera_drop_probability:
            self.frames_dropped += 1
            return
        image = self._renderer.render(self.robot_pose(), self._tubes.values(), self._lighting(),
                                      self._schedule.occluded_tags(now))
        self.frames_rendered += 1
        delay = (self.config.faults.camera_delay_s if "camera_delay" in self.faults else 0.0) + self._link_delay
        self._send_record(now, "_camera_jpeg", (now, self._renderer.encode_jpeg(image)), delay)

    def _integrate_odometry(self, dt: float) -> None:
        """The wheels' travel as the encoders and the gyro report it, errors and all."""
        draw, base, pose = self.draw, self._base, self._odom_estimate
        linear = base.linear * (1.0 + draw.odometry_scale_error)
        angular = base.angular * (1.0 + draw.odometry_turn_error) + draw.odometry_heading_drift
        heading = pose[2] + 0.5 * angular * dt
        pose[0] += linear * math.cos(heading) * dt
        pose[1] += linear * math.sin(heading) * dt
        pose[2] = wrap_angle(pose[2] + angular * dt)

    def _odometry_now(self, now: float) -> Odometry:
        if self._odom_estimate is not None:
            x, y, yaw = self._odom_estimate
            draw = self.draw
            return Odometry(stamp=now, x=x, y=y, yaw=yaw, linear=self._base.linear * (1.0 + draw.odometry_scale_error),
                            angular=self._base.angular * (1.0 + draw.odometry_turn_error) + draw.odometry_heading_drift)
        x0, y0, yaw0 = self._odom_origin
        c, s = math.cos(yaw0), math.sin(yaw0)
        dx, dy = self._base.x - x0, self._base.y - y0
        return Odometry(stamp=now, x=c * dx + s * dy, y=-s * dx + c * dy, yaw=wrap_angle(self._base.yaw - yaw0),
                        linear=self._base.linear, angular=self._base.angular)

    def _hazards_now(self, now: float) -> Hazards:
        # The body model has no sides: any contact with a wall or board is a bump.
        detections = []
        if self._in_contact:
            detections.append(Hazard(kind="bump", frame_id="bump_front_center"))
        if self._base.backup_warning:
            detections.append(Hazard(kind="backup_limit", frame_id="base_link"))
        detections.extend(Hazard(kind="cliff", frame_id=frame) for frame in self._cliff_sensors_over)
        return Hazards(stamp=now, detections=tuple(detections))

    def _joint_states_now(self, now: float) -> JointStates:
        positions = {joint: float(q) for joint, q in zip(ARM_JOINTS, self._arm.positions)}
        velocities = {joint: float(v) for joint, v in zip(ARM_JOINTS, self._arm.velocities)}
        positions[GRIPPER_JOINT] = float(self._gripper.position)
        velocities[GRIPPER_JOINT] = float(self._gripper.velocity)
        return JointStates(stamp=now, positions=positions, velocities=velocities)

    def _wheel_states_now(self, now: float) -> JointStates:
        base, config = self._base, self.config.base
        half_track = 0.5 * config.wheel_separation * base.angular
        left, right = base.wheel_angles
        # The wheel-drop joints sit on their stop while the robot stands on the floor.
        positions = dict(zip(WHEEL_JOINTS, (0.0, left, 0.0, right)))
        speeds = (0.0, (base.linear - half_track) / config.wheel_radius,
                  0.0, (base.linear + half_track) / config.wheel_radius)
        return JointStates(stamp=now, positions=positions, velocities=dict(zip(WHEEL_JOINTS, speeds)))

    def _event(self, kind: str, detail: str) -> None:
        self.events.append(SimEvent(self.time, kind, detail))
