"""A fake clock and a scripted robot for tick-by-tick tests of behaviours and subtrees.

``ScriptedRobot`` implements the robot interface over a tiny geometric scene (tubes
and tag boards at floor positions). It records every command; ``advance(dt)`` moves
time on and lets the base follow its last velocity command (stopping after the
Create 3's command timeout, and refusing to reverse once a scripted backup room is
spent), the arm follow its trajectory point by point and the
gripper move to its goal (stalling on a tube when the test scripts a good grasp).
``FakeEyes`` plays perception: it writes the detections a level camera would make
of the scene, with the camera model of the simulator, so closed-loop behaviours can
be ticked without rendering images.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.mission.detections import FrameDetections
from bt_executor.mission.parameters import Parameters
from bt_executor.motion.controller_rules import trajectory_problems
from bt_executor.perception.aruco_tags import TagDetection
from bt_executor.perception.colour_blobs import TubeDetection
from bt_executor.robot.geometry import load_robot_geometry
from bt_executor.robot.pose_history import Pose2D
from bt_executor.robot.types import (
    ARM_JOINTS, GRIPPER_JOINT, CameraFrame, Hazard, Hazards, JointStates, JointTrajectory, LaserScan,
    Odometry,
)

FX = FY = 125.0 / math.tan(0.6)
CAMERA_MATRIX = np.array([[FX, 0.0, 125.0], [0.0, FY, 125.0], [0.0, 0.0, 1.0]])
# The shipped robot geometry's camera mount, which the tree reads too.
_CAMERA = load_robot_geometry().camera
CAMERA_AHEAD = _CAMERA.forward
CAMERA_HEIGHT = _CAMERA.height
TUBE_RADIUS = 0.0225
TUBE_HEIGHT = 0.25
TAG_HEIGHT = 0.35
TAG_SIDE = 0.20
GRIPPER_AHEAD = 0.339
COMMAND_TIMEOUT = 0.5
SCAN_BEAMS = 360
SCAN_ANGLE_MIN = -3.1241390705108643


class FakeClock:
    """A clock the test moves by hand."""

    def __init__(self, start: float = 0.0) -> None:
        self.time = start

    def __call__(self) -> float:
        return self.time

    def advance(self, dt: float) -> None:
        self.time += dt


@dataclass
class SceneTube:
    colour: str
    x: float
    y: float
    standing: bool = True


@dataclass
class SceneTag:
    tag_id: int
    x: float
    y: float


@dataclass
class Scene:
    """Floor positions of the world's things (the robot starts at the origin facing +x)."""

    tubes: list[SceneTube] = field(default_factory=list)
    tags: list[SceneTag] = field(default_factory=list)
    wall_range: float = 2.0

    def tube(self, colour: str) -> SceneTube:
        return next(tube for tube in self.tubes if tube.colour == colour)


class ScriptedRobot:
    """The robot interface over a ``Scene``, recording every command. Sensors named in
    ``frozen`` (or all, with ``sensors_live`` False) stop producing new records.

    Args:
        clock: the fake clock the behaviours read too.
        parameters: the mission's parameters (poses, gripper openings).
        scene: what stands around the robot.
    """

    def __init__(self, clock: FakeClock, parameters: Parameters, scene: Scene | None = None) -> None:
        self.clock = clock
        self.parameters = parameters
        self.scene = scene or Scene()
        self.pose = Pose2D(0.0, 0.0, 0.0)
        self.velocity = (0.0, 0.0)
        self.velocity_stamp = -math.inf
        self.velocity_commands: list[tuple[float, float, float]] = []
        self.arm_trajectories: list[tuple[float, JointTrajectory]] = []
        self.gripper_goals: list[tuple[float, float]] = []
        self.announced: list[tuple[str, int]] = []
        self.joints = dict(zip(ARM_JOINTS, parameters.arm.pose("stow")))
        self.joints[GRIPPER_JOINT] = parameters.arm.gripper.open
        self.arm_speed_factor = 1.0
        self.grasp_succeeds = True
        self.stall_opening = 0.004
        self.holding: str | None = None
        self.sensors_live = True
        self.frozen: set[str] = set()
        self.stamps = dict.fromkeys(("camera", "scan", "odometry", "joint_states", "hazards"), clock())
        self.hazards: list[Hazard] = []
        self.backup_room = math.inf
        self.range_overrides: dict[float, float] = {}
        self._trajectory: tuple[float, JointTrajectory, dict[str, float]] | None = None
        self._gripper_goal: float | None = None

    # --- the robot interface ---------------------------------------------------------
    def latest_camera(self) -> CameraFrame | None:
        return CameraFrame(self.stamps["camera"], np.zeros((250, 250, 3), np.uint8), CAMERA_MATRIX)

    def latest_scan(self) -> LaserScan | None:
        increment = 2.0 * math.pi / SCAN_BEAMS
        angles = SCAN_ANGLE_MIN + increment * np.arange(SCAN_BEAMS)
        ranges = np.asarray(self.range_at(angles + math.pi / 2), dtype=float)
        return LaserScan(self.stamps["scan"], SCAN_ANGLE_MIN, increment, 0.15, 12.0, ranges)

    def latest_odometry(self) -> Odometry | None:
        linear, angular = self._current_velocity()
        return Odometry(self.stamps["odometry"], self.pose.x, self.pose.y, self.pose.yaw, linear, angular)

    def latest_joint_states(self) -> JointStates | None:
        return JointStates(self.stamps["joint_states"], dict(self.joints))

    def latest_hazards(self) -> Hazards | None:
        """The scripted ``hazards``, and the backup limit once ``backup_room`` is spent."""
        limit = [Hazard("backup_limit", "base_link")] if self.backup_room <= 0.0 else []
        return Hazards(self.stamps["hazards"], tuple(self.hazards + limit))

    def send_velocity(self, linear: float, angular: float) -> None:
        self.velocity = (linear, angular)
        self.velocity_stamp = self.clock()
        self.velocity_commands.append((self.clock(), linear, angular))

    def send_arm_trajectory(self, trajectory: JointTrajectory) -> None:
        # Every trajectory a behaviour sends must pass the JointTrajectoryController's
        # rules and the arm's limits: the real controller drops any other.
        problems = trajectory_problems(trajectory, self.parameters.arm)
        assert not problems, f"the controller would reject or the arm could not follow: {problems}"
        self.arm_trajectories.append((self.clock(), trajectory))
        start = {joint: self.joints[joint] for joint in trajectory.joint_names}
        self._trajectory = (self.clock(), trajectory, start)

    def send_gripper(self, position: float, max_effort: float) -> None:
        self.gripper_goals.append((self.clock(), position))
        self._gripper_goal = position
        if position > self.joints[GRIPPER_JOINT] and self.holding is not None:
            self._set_down_held_tube()

    def announce_action(self, robot_object: str, tag_id: int) -> None:
        self.announced.append((robot_object, tag_id))

    # --- scripting -------------------------------------------------------------------
    def advance(self, dt: float) -> None:
        """Moves time on by ``dt``: base, arm and gripper follow their commands."""
        self.clock.advance(dt)
        linear, angular = self._current_velocity()
        self.backup_room += linear * dt
        yaw = self.pose.yaw + angular * dt
        self.pose = Pose2D(self.pose.x + linear * dt * math.cos(yaw), self.pose.y + linear * dt * math.sin(yaw),
                           math.atan2(math.sin(yaw), math.cos(yaw)))
        self._follow_trajectory()
        self._move_gripper(dt)
        if self.sensors_live:
            for sensor in self.stamps:
                if sensor not in self.frozen:
                    self.stamps[sensor] = self.clock()

    def last_velocity(self) -> tuple[float, float]:
        return self.velocity_commands[-1][1:] if self.velocity_commands else (0.0, 0.0)

    def robot_frame(self, x: float, y: float) -> tuple[float, float]:
        dx, dy = x - self.pose.x, y - self.pose.y
        c, s = math.cos(self.pose.yaw), math.sin(self.pose.yaw)
        return c * dx + s * dy, -s * dx + c * dy

    def range_at(self, bearing):
        """The lidar range at robot-frame bearings (a number or an array): tubes and boards
        in front of the walls; ``range_overrides`` (bearing: range) replace the walls'
        range within 0.45 rad."""
        bearing = np.asarray(bearing, dtype=float)
        best = np.full(bearing.shape, self.scene.wall_range)
        for centre, value in self.range_overrides.items():
            best[np.abs(np.angle(np.exp(1j * (bearing - centre)))) < 0.45] = value
        cos_b, sin_b = np.cos(bearing), np.sin(bearing)
        for tube in self.scene.tubes:
            if tube.colour == self.holding:
                continue
            x, y = self.robot_frame(tube.x, tube.y)
            along = x * cos_b + y * sin_b
            across = -x * sin_b + y * cos_b
            hit = (along > 0) & (np.abs(across) < TUBE_RADIUS)
            surface = along - np.sqrt(np.clip(TUBE_RADIUS ** 2 - across ** 2, 0.0, None))
            best = np.where(hit, np.minimum(best, surface), best)
        for tag in self.scene.tags:
            x, y = self.robot_frame(tag.x, tag.y)
            distance = math.hypot(x, y)
            off = np.abs(np.angle(np.exp(1j * (bearing - math.atan2(y, x)))))
            best = np.where(off < 0.15 / max(distance, 0.1), np.minimum(best, distance), best)
        return best if best.ndim else float(best)

    def _current_velocity(self) -> tuple[float, float]:
        if self.clock() - self.velocity_stamp > COMMAND_TIMEOUT:
            return 0.0, 0.0
        if self.velocity[0] < 0.0 and self.backup_room <= 0.0:
            return 0.0, 0.0
        return self.velocity

    def _follow_trajectory(self) -> None:
        if self._trajectory is None:
            return
        start_time, trajectory, start = self._trajectory
        elapsed = (self.clock() - start_time) * self.arm_speed_factor
        previous_time, previous = 0.0, start
        for point in trajectory.points:
            if elapsed <= point.time_from_start:
                fraction = (elapsed - previous_time) / max(point.time_from_start - previous_time, 1e-9)
                for index, joint in enumerate(trajectory.joint_names):
                    self.joints[joint] = previous[joint] + fraction * (point.positions[index] - previous[joint])
                return
            previous_time = point.time_from_start
            previous = dict(zip(trajectory.joint_names, point.positions))
        self.joints.update(previous)
        self._trajectory = None

    def _move_gripper(self, dt: float) -> None:
        if self._gripper_goal is None:
            return
        goal = self._gripper_goal
        if goal < self.joints[GRIPPER_JOINT] and self.grasp_succeeds and self._tube_between_fingers():
            goal = max(goal, self.stall_opening)
        step = self.parameters.arm.gripper.max_velocity * dt
        opening = self.joints[GRIPPER_JOINT]
        opening = goal if abs(goal - opening) <= step else opening + math.copysign(step, goal - opening)
        self.joints[GRIPPER_JOINT] = opening
        if opening == goal and goal == self.stall_opening and self.holding is None:
            self.holding = self._tube_between_fingers()

    def _tube_between_fingers(self) -> str | None:
        for tube in self.scene.tubes:
            x, y = self.robot_frame(tube.x, tube.y)
            if tube.standing and abs(x - GRIPPER_AHEAD) < 0.03 and abs(y) < 0.03:
                return tube.colour
        return self.holding

    def _set_down_held_tube(self) -> None:
        tube = self.scene.tube(self.holding)
        c, s = math.cos(self.pose.yaw), math.sin(self.pose.yaw)
        tube.x, tube.y = self.pose.x + GRIPPER_AHEAD * c, self.pose.y + GRIPPER_AHEAD * s
        tube.standing = True
        self.holding = None


def tube_detection(colour: str, x: float, y: float, standing: bool = True, lifted: float = 0.0) -> TubeDetection | None:
    """What a level camera sees of a tube whose foot is at robot-frame (x, y), or ``None``."""
    depth, lateral = x - CAMERA_AHEAD, y
    if depth < 0.05 or abs(math.atan2(lateral, depth)) > 0.6:
        return None
    u = 125.0 - FX * lateral / depth
    if standing:
        width = FX * 2 * TUBE_RADIUS / depth
        top = 125.0 - FY * (TUBE_HEIGHT + lifted - CAMERA_HEIGHT) / depth
        foot = min(249.0, 125.0 + FY * (CAMERA_HEIGHT - lifted) / depth)
    else:
        width = FX * TUBE_HEIGHT / depth
        top = 125.0 + FY * (CAMERA_HEIGHT - 2 * TUBE_RADIUS) / depth
        foot = min(249.0, 125.0 + FY * CAMERA_HEIGHT / depth)
    height = foot - top
    # The box spans whole pixel rows from the top's to the foot's.
    return TubeDetection(colour, u, top + height / 2, width * height,
                         (int(u - width / 2), int(top), max(1, int(width)), max(1, int(foot) - int(top))),
                         math.atan2(lateral, depth))


def smeared(tube: TubeDetection, streak: int) -> TubeDetection:
    """``tube`` as a frame taken while turning shows it: ``streak`` px wider, as tall."""
    left, top, width, height = tube.bbox
    return replace(tube, area=tube.area + streak * height, bbox=(left - streak // 2, top, width + streak, height))


def tag_detection(tag_id: int, x: float, y: float) -> TagDetection | None:
    """What a level camera sees of a tag whose board face is at robot-frame (x, y), or ``None``."""
    depth, lateral = x - CAMERA_AHEAD, y
    if depth < 0.2 or abs(math.atan2(lateral, depth)) > 0.55:
        return None
    u = 125.0 - FX * lateral / depth
    v = 125.0 - FY * (TAG_HEIGHT - CAMERA_HEIGHT) / depth
    half = FX * TAG_SIDE / 2 / depth
    corners = np.array([[u - half, v - half], [u + half, v - half], [u + half, v + half], [u - half, v + half]])
    distance = math.sqrt(depth ** 2 + lateral ** 2 + (TAG_HEIGHT - CAMERA_HEIGHT) ** 2)
    return TagDetection(tag_id, u, v, corners, math.atan2(lateral, depth), distance)


class FakeEyes(py_trees.behaviour.Behaviour):
    """Plays perception over the robot's scene: writes a fresh ``FrameDetections`` every
    ``period`` seconds (or never while ``blind``); always succeeds.

    Args:
        name: the behaviour's name.
        robot: the scripted robot whose scene and pose are seen.
        period: seconds between frames.
    """

    def __init__(self, name: str, robot: ScriptedRobot, period: float = 1.0 / 15.0) -> None:
        super().__init__(name=name)
        self.robot = robot
        self.period = period
        self.blind = False
        self._last = -math.inf
        self.blackboard = self.attach_blackboard_client(name=name)
        self.blackboard.register_key(key=keys.DETECTIONS, access=py_trees.common.Access.WRITE)

    def update(self) -> py_trees.common.Status:
        now = self.robot.clock()
        if not self.blind and now - self._last >= self.period - 1e-9:
            self._last = now
            self.blackboard.set(keys.DETECTIONS, self.see(), overwrite=True)
        return py_trees.common.Status.SUCCESS

    def see(self) -> FrameDetections:
        robot = self.robot
        tubes = []
        # A held tube stays on the floor until the arm rises from the grasp pose.
        lifted = 0.07 if robot.joints["joint2"] < robot.parameters.arm.pose("grasp")[1] - 0.05 else 0.0
        for tube in robot.scene.tubes:
            if tube.colour == robot.holding:
                if abs(robot.joints["joint1"]) < 0.3:
                    seen = tube_detection(tube.colour, GRIPPER_AHEAD, 0.0, lifted=lifted)
                    tubes.append(seen)
                continue
            tubes.append(tube_detection(tube.colour, *robot.robot_frame(tube.x, tube.y), standing=tube.standing))
        tags = [tag_detection(tag.tag_id, *robot.robot_frame(tag.x, tag.y)) for tag in robot.scene.tags]
        return FrameDetections(
            stamp=robot.clock(),
            tubes=tuple(sorted((t for t in tubes if t is not None), key=lambda t: -t.area)),
            tags=tuple(t for t in tags if t is not None),
            camera_matrix=CAMERA_MATRIX,
            image_height=250,
            pose=robot.pose,
        )
