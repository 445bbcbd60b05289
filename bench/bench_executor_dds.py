"""Benchmarks of the ``bt_executor`` node over DDS (issue 5).

Tick rate held. ``world_sim`` and ``bt_executor`` run as separate processes, as
``mission_sim --ros`` runs them, at each real-time factor given, on a reserved ROS
domain over loopback. For a window of wall time from the executor's first tick, the
bench reads the executor's ``~/tick_log`` (each line: tick number and the node's
clock, here sim time) and prints ticks per sim second and per wall second against
the configured rate (``tick_rate_hz`` of mission.yaml, scaled by the real-time
factor for wall time), the real-time factor achieved, the median, 95th percentile
and largest interval between ticks in sim time, how many ticks went missing
(intervals over 1.5 periods) and how many of those the executor said it skipped
(its tick log's ``[fell behind: skipped N ticks]``). These are the figures the DDS
tests no longer assert, as a busy host cannot hold them.

Camera frame to cmd_vel latency. Here the bench itself plays the robot, on the
system clock (no simulator process, no sim time). It renders two OAK-D frames with
the simulator's camera, from one spot about 1 m in front of the pink tube: one with
the robot turned 0.3 rad to the left of the tube, one 0.3 rad to the right, so the
tube is seen at a known bearing of about -0.3 or +0.3 rad. It publishes camera
frames (15 Hz), camera_info, a lidar scan, odometry (a fixed pose) and the joint
states of the simulator's arm and gripper, which follow the executor's trajectories
and gripper goals, all stamped now, and runs ``bt_executor`` with a copy of mission.yaml whose
approach never gives up. Once the tree approaches the pink tube it steers by the
tube's bearing; since the robot stands still in this harness and both bearings are
beyond the forward limit, the only thing that changes the command is the frame.
Every ``--flip-s`` seconds (plus a random part of a tick period, so flips fall at
every phase of the executor's ticks) the bench switches to the other view and notes
the wall time it published the first frame of it; the latency is the time until the first
cmd_vel whose angular speed moves towards the new side. It covers DDS both ways,
JPEG decoding, waiting for the next tick (up to one tick period), perception, the
tree and the base shaping; the bench prints the median and 95th percentile.

A bare DDS round trip, measured in the same run to put that latency in proportion:
the bench publishes the same camera frame (same JPEG, same QoS) to a second process
that does nothing but answer each frame with a TwistStamped on a reliable topic, as
the executor's cmd_vel is, and times publish to answer. The ratio of the two medians
says how much of the latency is the executor's own work and its tick, not the wire.

Usage: .venv/bin/python bench/bench_executor_dds.py [--window-s 20] [--rates 1,3] [--samples 40] [--flip-s 0.6]
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import re
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import rclpy
import yaml
from control_msgs.action import GripperCommand
from geometry_msgs.msg import TwistStamped
from nav_msgs.msg import Odometry as OdometryMsg
from rclpy.action import ActionServer
from rclpy.context import Context
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.qos import QoSProfile, qos_profile_sensor_data
from sensor_msgs.msg import CameraInfo, CompressedImage, JointState
from sensor_msgs.msg import LaserScan as LaserScanMsg
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory as JointTrajectoryMsg

from bt_executor.common.config_fields import bounds_of
from bt_executor.common.paths import config_file
from bt_executor.harness.mission_over_dds import (
    BIN, ProcessGroup, executor_command, reserved_domain, ros_environment, world_sim_command,
)
from bt_executor.mission.mission_config import AvoidanceConfig, TimeoutConfig
from bt_executor.mission.parameters import load_parameters
from bt_executor.qtable.q_matrix_io import save_q_matrix
from bt_executor.qtable.training import train_offline
from bt_executor.robot.types import JointStates, Odometry
from bt_executor.ros.namespace import shipped_topics
from bt_executor.ros.namespace import topic as resolve
from bt_executor.ros.ros_conversions import (
    camera_info_msg, compressed_image_msg, joint_state_msg, laser_scan_msg, odometry_msg, trajectory_from_msg,
)
from bt_executor.sim.camera import CameraRenderer
from bt_executor.sim.faults import FaultSet
from bt_executor.sim.lidar import LidarScanner
from bt_executor.sim.tubes import Tube
from bt_executor.sim.world import SimWorld

RELIABLE = QoSProfile(depth=50)
VIEW_OFFSET = 0.3  # rad either side of the tube
TUBE_DISTANCE = 1.0  # m
STARTUP_S = 60.0


class Listener:
    """An rclpy node in the bench process on the run's domain."""

    def __init__(self, domain: int) -> None:
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = rclpy.create_node("bench_executor_dds", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin_for(self, seconds: float) -> None:
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=min(0.01, max(0.0, deadline - time.monotonic())))

    def spin_until(self, condition, timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while not condition():
            if time.monotonic() > deadline:
                return False
            self.executor.spin_once(timeout_sec=0.01)
        return True

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self.context.try_shutdown()


_FELL_BEHIND = re.compile(r"\[fell behind: skipped (\d+) ticks?\]$")


def _tick(msg: String) -> tuple[int, float, str]:
    number, clock, *chain = msg.data.split(" ", 3)
    return int(number), float(clock[2:]), chain[-1] if len(chain) > 1 else ""


def _skipped(msg: String) -> int:
    behind = _FELL_BEHIND.search(msg.data)
    return int(behind.group(1)) if behind else 0


def bench_tick_rate(rate: float, window_s: float, q_file: Path, folder: Path) -> dict:
    """Runs a mission over DDS at ``rate`` and measures the ticks of a wall window."""
    configured = load_parameters().mission.tick_rate_hz
    with reserved_domain() as domain:
        namespace = f"tb{domain:02d}"
        processes, listener = ProcessGroup(folder), Listener(domain)
        ticks: list[tuple[float, int, float, int]] = []
        listener.node.create_subscription(String, f"/{namespace}/bt_executor/tick_log",
                                          lambda m: ticks.append((time.monotonic(), *_tick(m)[:2], _skipped(m))),
                                          RELIABLE)
        env = ros_environment(domain)
        try:
            processes.start("world_sim", world_sim_command(namespace, 1, FaultSet(), rate,
                                                          folder / f"truth_{rate:g}.json"), env)
            processes.start("bt_executor", executor_command(namespace, q_file, folder / f"report_{rate:g}.json"), env)
            if not listener.spin_until(lambda: bool(ticks), STARTUP_S):
                raise RuntimeError(f"no tick within {STARTUP_S:g} s: {processes.log('bt_executor')}")
            listener.spin_for(window_s)
        finally:
            processes.stop_all()
            listener.close()
    first_wall = ticks[0][0]
    window = [tick for tick in ticks if tick[0] <= first_wall + window_s]
    (wall0, n0, sim0, _), (wall1, n1, sim1, _) = window[0], window[-1]
    intervals = np.diff([sim for _, _, sim, _ in window])
    period = 1.0 / configured
    return {
        "rate": rate, "configured": configured,
        "per_sim_s": (n1 - n0) / (sim1 - sim0), "per_wall_s": (n1 - n0) / (wall1 - wall0),
        "median_ms": 1000 * float(np.median(intervals)), "p95_ms": 1000 * float(np.percentile(intervals, 95)),
        "max_ms": 1000 * float(intervals.max()), "missed": int(np.sum(intervals > 1.5 * period)),
        "skipped": sum(skipped for *_, skipped in window[1:]), "achieved_rate": (sim1 - sim0) / (wall1 - wall0),
        "heard": len(window), "numbered": n1 - n0 + 1, "sim_s": sim1 - sim0, "wall_s": wall1 - wall0,
    }


class StandInRobot:
    """The robot played by the bench: a base that stays put, fixed lidar and odometry,
    two camera views of the pink tube, and the simulator's arm and gripper (stepped in
    wall time) answering the arm trajectories and gripper goals."""

    def __init__(self, node, namespace: str) -> None:
        world = SimWorld(seed=0)
        self.world = world
        self.config = world.config
        tx, ty = world.layout.tube_starts["pink"]
        away = math.atan2(-ty, -tx)  # towards the arena centre
        x, y = tx + TUBE_DISTANCE * math.cos(away), ty + TUBE_DISTANCE * math.sin(away)
        facing = math.atan2(ty - y, tx - x)
        tubes = [Tube(name, px, py) for name, (px, py) in world.layout.tube_starts.items()]
        rng = np.random.default_rng(0)
        renderer = CameraRenderer(self.config, world.layout, rng)
        # Turned left of the tube, the robot sees it to its right (negative bearing):
        # the approach then turns clockwise (negative angular speed), and the other way.
        self.views = {-1.0: renderer.encode_jpeg(renderer.render((x, y, facing + VIEW_OFFSET), tubes)),
                      1.0: renderer.encode_jpeg(renderer.render((x, y, facing - VIEW_OFFSET), tubes))}
        self.scan = LidarScanner(self.config, world.layout, rng).scan((x, y, facing), tubes, 0.0)
        self.camera_matrix = world.camera_matrix
        self.pose = (x, y, facing)
        self.side = -1.0
        self.node = node
        names = shipped_topics()
        node.create_subscription(JointTrajectoryMsg, resolve(namespace, names.arm_trajectory), self._on_trajectory,
                                 RELIABLE)
        self._gripper = ActionServer(node, GripperCommand, resolve(namespace, names.gripper_action), self._on_gripper)
        self._stepped_at = time.monotonic()
        self.camera_pub = node.create_publisher(CompressedImage, resolve(namespace, names.camera),
                                                qos_profile_sensor_data)
        self.info_pub = node.create_publisher(CameraInfo, resolve(namespace, names.camera_info), RELIABLE)
        self.scan_pub = node.create_publisher(LaserScanMsg, resolve(namespace, names.scan), qos_profile_sensor_data)
        self.odom_pub = node.create_publisher(OdometryMsg, resolve(namespace, names.odom), RELIABLE)
        self.joint_pub = node.create_publisher(JointState, resolve(namespace, names.joint_states), RELIABLE)
        self.frame_published_at = 0.0
        self._next = {"camera": 0.0, "scan": 0.0, "odom": 0.0, "joints": 0.0}
        self._periods = {"camera": 1.0 / self.config.camera.rate_hz, "scan": 1.0 / self.config.lidar.rate_hz,
                         "odom": 1.0 / self.config.odometry.rate_hz,
                         "joints": 1.0 / self.config.arm.joint_state_rate_hz}

    def _on_trajectory(self, msg: JointTrajectoryMsg) -> None:
        self.world.command_arm(trajectory_from_msg(msg))

    def _on_gripper(self, handle) -> GripperCommand.Result:
        command = handle.request.command
        self.world.command_gripper(command.position, command.max_effort)
        handle.succeed()
        return GripperCommand.Result(position=command.position, reached_goal=True)

    def flip(self) -> None:
        """Switches to the other view and publishes its first frame at once."""
        self.side = -self.side
        self._next["camera"] = 0.0
        self.publish_due()

    def publish_due(self) -> None:
        """Steps the arm and gripper to now and publishes each sensor that is due."""
        now_wall = time.monotonic()
        self.world.step(min(now_wall - self._stepped_at, 0.1))
        self._stepped_at = now_wall
        stamp = self.node.get_clock().now().nanoseconds * 1e-9
        for sensor, due in self._next.items():
            if now_wall < due:
                continue
            self._next[sensor] = now_wall + self._periods[sensor]
            if sensor == "camera":
                config = self.config.camera
                self.info_pub.publish(camera_info_msg(stamp, self.camera_matrix, config.width, config.height,
                                                      config.frame_id))
                self.camera_pub.publish(compressed_image_msg(stamp, self.views[self.side], config.frame_id))
                self.frame_published_at = now_wall
            elif sensor == "scan":
                self.scan_pub.publish(laser_scan_msg(dataclasses.replace(self.scan, stamp=stamp),
                                                     self.config.lidar.frame_id,
                                                     1.0 / self.config.lidar.rate_hz))
            elif sensor == "odom":
                x, y, yaw = self.pose
                self.odom_pub.publish(odometry_msg(Odometry(stamp, x, y, yaw, 0.0, 0.0),
                                                   self.config.odometry.frame_id, self.config.odometry.child_frame_id))
            else:
                joints = self.world.latest_joint_states()
                self.joint_pub.publish(joint_state_msg(JointStates(stamp, dict(joints.positions),
                                                                   dict(joints.velocities))))


def bench_latency(samples: int, flip_s: float, q_file: Path, folder: Path) -> dict:
    """Measures camera frame to cmd_vel latency with the bench playing the robot."""
    mission = yaml.safe_load(config_file("mission.yaml").read_text())
    # As long as mission.yaml allows: the robot stands still, which would otherwise
    # count as no progress, and the approach never arrives.
    mission["avoidance"]["progress_window_s"] = bounds_of(AvoidanceConfig, "progress_window_s").high
    mission["timeouts"]["approach_s"] = bounds_of(TimeoutConfig, "approach_s").high
    mission_copy = folder / "mission_never_give_up.yaml"
    mission_copy.write_text(yaml.safe_dump(mission))
    with reserved_domain() as domain:
        namespace = f"tb{domain:02d}"
        processes, listener = ProcessGroup(folder), Listener(domain)
        robot = StandInRobot(listener.node, namespace)
        commands: list[tuple[float, float]] = []
        chain: list[str] = [""]
        ticks: list[tuple[float, int]] = []
        listener.node.create_subscription(TwistStamped, f"/{namespace}/cmd_vel",
                                          lambda m: commands.append((time.monotonic(), m.twist.angular.z)), RELIABLE)

        def on_tick(msg: String) -> None:
            number, _clock, running = _tick(msg)
            ticks.append((time.monotonic(), number))
            chain[0] = running

        listener.node.create_subscription(String, f"/{namespace}/bt_executor/tick_log", on_tick, RELIABLE)
        command = executor_command(namespace, q_file, folder / "report_latency.json",
                                   ("-p", "use_sim_time:=false", "-p", f"mission_config:={mission_copy}"))
        latencies = []
        jitter = np.random.default_rng(1)
        tick_period = 1.0 / load_parameters().mission.tick_rate_hz
        try:
            processes.start("bt_executor", command, ros_environment(domain))
            deadline = time.monotonic() + STARTUP_S
            while not chain[0].endswith("Approach the pink tube"):
                if time.monotonic() > deadline:
                    raise RuntimeError(f"the tree never approached the pink tube: {processes.log('bt_executor')}")
                robot.publish_due()
                listener.spin_for(0.005)
            started = time.monotonic()
            while len(latencies) < samples and time.monotonic() < started + samples * flip_s * 3:
                before = commands[-1][1] if commands else 0.0
                robot.flip()
                flipped_at, heard = robot.frame_published_at, len(commands)
                reacted = None
                # A random extra wait of up to one tick period, so the flips do not
                # keep one phase to the executor's ticks.
                until = flipped_at + flip_s + float(jitter.uniform(0.0, tick_period))
                while time.monotonic() < until:
                    robot.publish_due()
                    listener.spin_for(0.002)
                    for arrival, angular in commands[heard:]:
                        if reacted is None and (angular - before) * robot.side > 0.01:
                            reacted = arrival
                    heard = len(commands)
                if reacted is not None:
                    latencies.append(reacted - flipped_at)
            finished = time.monotonic()
        finally:
            processes.stop_all()
            listener.close()
    window = [number for arrival, number in ticks if started <= arrival <= finished]
    values = np.array(latencies) * 1000
    return {"samples": len(values), "median_ms": float(np.median(values)), "p95_ms": float(np.percentile(values, 95)),
            "min_ms": float(values.min()), "max_ms": float(values.max()),
            "flips": int(round((finished - started) / flip_s)),
            # The frame the executor saw, for the bare round trip to send.
            "frame_jpeg": robot.views[robot.side], "frame_id": robot.config.camera.frame_id,
            "ticks_per_wall_s": (window[-1] - window[0]) / (finished - started) if len(window) > 1 else 0.0}


def run_echo(namespace: str) -> int:
    """The far end of the bare round trip: answers each frame with a cmd_vel at once."""
    rclpy.init()
    node = rclpy.create_node("bench_dds_echo")
    answers = node.create_publisher(TwistStamped, f"/{namespace}/echo/cmd_vel", RELIABLE)

    def answer(frame: CompressedImage) -> None:
        reply = TwistStamped()
        reply.header.stamp = frame.header.stamp
        answers.publish(reply)

    node.create_subscription(CompressedImage, f"/{namespace}/echo/image", answer, qos_profile_sensor_data)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    return 0


def bench_round_trip(samples: int, jpeg: bytes, frame_id: str, folder: Path) -> dict:
    """Times a camera frame out to a process that only answers it, and the answer back."""
    with reserved_domain() as domain:
        namespace = f"tb{domain:02d}"
        processes, listener = ProcessGroup(folder), Listener(domain)
        frames = listener.node.create_publisher(CompressedImage, f"/{namespace}/echo/image", qos_profile_sensor_data)
        answered: dict[tuple[int, int], float] = {}
        listener.node.create_subscription(
            TwistStamped, f"/{namespace}/echo/cmd_vel",
            lambda m: answered.setdefault((m.header.stamp.sec, m.header.stamp.nanosec), time.monotonic()), RELIABLE)
        trips = []
        try:
            processes.start("echo", [sys.executable, str(Path(__file__).resolve()), "--echo", namespace],
                            ros_environment(domain))
            if not listener.spin_until(lambda: frames.get_subscription_count() > 0, STARTUP_S):
                raise RuntimeError(f"the echo process never subscribed: {processes.log('echo')}")
            for index in range(samples + 5):  # the first few only warm the route up
                message = compressed_image_msg(1000.0 + index, jpeg, frame_id)
                key = (message.header.stamp.sec, message.header.stamp.nanosec)
                sent = time.monotonic()
                frames.publish(message)
                if listener.spin_until(lambda: key in answered, 2.0) and index >= 5:
                    trips.append(answered[key] - sent)
                listener.spin_for(0.05)
        finally:
            processes.stop_all()
            listener.close()
    values = np.array(trips) * 1000
    return {"samples": len(values), "median_ms": float(np.median(values)), "p95_ms": float(np.percentile(values, 95))}


def main(argv: list[str] | None = None) -> int:
    if argv is None and sys.argv[1:2] == ["--echo"]:
        return run_echo(sys.argv[2])
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--window-s", type=float, default=20.0, help="wall seconds of ticks measured per rate")
    parser.add_argument("--rates", default="1,3", help="real-time factors for the tick-rate runs")
    parser.add_argument("--samples", type=int, default=40, help="frame-to-cmd_vel latency samples")
    parser.add_argument("--flip-s", type=float, default=0.6, help="wall seconds between view flips")
    args = parser.parse_args(argv)
    if not (BIN / "bt_executor").exists():
        print("bench_executor_dds: .venv/bin/bt_executor is missing; run `make setup`", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory(prefix="bench_executor_dds_") as temporary:
        folder = Path(temporary)
        q_file = save_q_matrix(folder / "q_matrix.txt", train_offline().q)
        print("tick rate held over DDS (world_sim + bt_executor processes, use_sim_time):")
        for rate in (float(r) for r in args.rates.split(",")):
            r = bench_tick_rate(rate, args.window_s, q_file, folder)
            print(f"  real-time factor {rate:g}: {r['per_sim_s']:.2f} ticks per sim s "
                  f"(configured {r['configured']:g}), {r['per_wall_s']:.2f} per wall s "
                  f"(expected {r['configured'] * rate:g}); real-time factor achieved {r['achieved_rate']:.2f}; "
                  f"interval median {r['median_ms']:.1f} ms, "
                  f"p95 {r['p95_ms']:.1f} ms, max {r['max_ms']:.1f} ms sim; {r['missed']} intervals over 1.5 "
                  f"periods, {r['skipped']} ticks said skipped, of {r['numbered']} over {r['wall_s']:.1f} wall s "
                  f"({r['heard']} tick_log messages heard)")
        r = bench_latency(args.samples, args.flip_s, q_file, folder)
        print("camera frame to cmd_vel latency over DDS (bench as the robot, system clock):")
        print(f"  median {r['median_ms']:.1f} ms, p95 {r['p95_ms']:.1f} ms (min {r['min_ms']:.1f}, "
              f"max {r['max_ms']:.1f}) over {r['samples']} of {r['flips']} view flips; executor ticking at "
              f"{r['ticks_per_wall_s']:.2f} per wall s meanwhile")
        bare = bench_round_trip(args.samples, r["frame_jpeg"], r["frame_id"], folder)
        print("bare DDS round trip, same frame out and a TwistStamped back, between two processes:")
        print(f"  median {bare['median_ms']:.2f} ms, p95 {bare['p95_ms']:.2f} ms over {bare['samples']} frames")
        print(f"  frame-to-cmd_vel latency / bare round trip: {r['median_ms'] / bare['median_ms']:.1f} "
              f"(medians), {r['p95_ms'] / bare['p95_ms']:.1f} (p95)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
