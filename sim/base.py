"""The Create 3 differential-drive base: velocity limits, acceleration limits, the
command timeout (without fresh ``cmd_vel`` it brakes to a stop) and the backup limit.

With safety on (``safety_override: none``) the Create 3 has cliff sensors only in
front, so it backs up only as far as it drove forward before, up to a limit: with
no room left it ignores a reverse command and brakes (Create 3 docs, api/safety.md;
iRobot's create3_sim keeps this "backup buffer", capped at 0.15 m).

A cliff under one of its cliff sensors (all in front) makes the base refuse forward
commands, braking instead, while turning and backing away stay allowed.

``safety_override`` takes the motion_control parameter's values (create3_docs
api/safety.md; create3_sim's motion_control_node): ``backup_only`` lifts the backup
limit and its hazard, ``full`` also lifts the cliff stops and raises the speed limit
from 0.306 to 0.46 m/s. A base whose centre goes over a drop has fallen: it moves no more.
"""
from __future__ import annotations

import math

from bt_executor.sim.config import BaseConfig, check_safety_override
from bt_executor.sim.geometry import wrap_angle


class DiffDriveBase:
    """Planar pose and body velocities of the base.

    Args:
        config: base limits.
        x, y, yaw: start pose in the world frame.
        safety_override: ``none`` (the Create 3's default), ``backup_only`` or ``full``.
        slip: the fraction of the wheels' travel the floor loses (a randomized world's):
            the base moves and turns that much less than its wheels (and its odometry) say.

    Raises:
        ValueError: ``safety_override`` is none of those.
    """

    def __init__(self, config: BaseConfig, x: float, y: float, yaw: float, safety_override: str = "none",
                 slip: float = 0.0):
        self._config = config
        self._ground = 1.0 - slip
        self.safety_override = check_safety_override(safety_override)
        self._max_linear = config.max_linear_unsafe if safety_override == "full" else config.max_linear
        self.x, self.y, self.yaw = x, y, yaw
        self.linear = 0.0
        self.angular = 0.0
        self._command = (0.0, 0.0)
        self._command_time = -math.inf
        self.backup_room = config.backup_limit
        # Set by the world: a cliff sensor sees a drop; the base went over one.
        self.cliff_detected = False
        self.fallen = False
        # Wheel angles (rad) as the encoders count them, from the wheels' travel.
        self.wheel_angles = (0.0, 0.0)

    def command(self, linear: float, angular: float, now: float) -> None:
        """Takes a velocity command (clamped to the limits) received at time ``now``."""
        limits, top = self._config, self._max_linear
        self._command = (max(-top, min(top, float(linear))),
                         max(-limits.max_angular, min(limits.max_angular, float(angular))))
        self._command_time = now

    def target(self, now: float) -> tuple[float, float]:
        """The velocities the base steers to: the last command, or zero once it is stale
        or backs up beyond the backup limit (or the base fell); no forward speed at a cliff."""
        if self.fallen or now - self._command_time > self._config.command_timeout or self.reverse_refused:
            return (0.0, 0.0)
        if self.forward_refused:
            return (0.0, self._command[1])
        return self._command

    @property
    def forward_refused(self) -> bool:
        """Whether the command drives forward with a cliff sensor over a drop (safety on)."""
        return self.cliff_detected and self.safety_override != "full" and self._command[0] > 0.0

    @property
    def reverse_refused(self) -> bool:
        """Whether the command backs up with no backup room left (the base brakes instead);
        never with the backup limit overridden."""
        return self.safety_override == "none" and self._command[0] < 0.0 and self.backup_room <= 0.0

    @property
    def backup_warning(self) -> bool:
        """Whether the backup room is down to the warning margin (the Create 3 then
        reports the ``BACKUP_LIMIT`` hazard, only with the backup limit on)."""
        return self.safety_override == "none" and self.backup_room <= self._config.backup_warning

    def step(self, dt: float, now: float) -> None:
        """Ramps the velocities towards the target and integrates the pose over ``dt``."""
        if self.fallen:
            self.linear = self.angular = 0.0
            return
        linear, angular = self.target(now)
        dv = self._config.max_linear_acceleration * dt
        dw = self._config.max_angular_acceleration * dt
        self.linear += max(-dv, min(dv, linear - self.linear))
        self.angular += max(-dw, min(dw, angular - self.angular))
        # The wheels turn at linear and angular; the floor takes the body only _ground of that.
        linear, angular = self.linear * self._ground, self.angular * self._ground
        heading = self.yaw + 0.5 * angular * dt
        self.x += linear * math.cos(heading) * dt
        self.y += linear * math.sin(heading) * dt
        self.yaw = wrap_angle(self.yaw + angular * dt)
        self.backup_room = min(self._config.backup_limit, self.backup_room + self.linear * dt)
        half_track = 0.5 * self._config.wheel_separation * self.angular
        left, right = self.wheel_angles
        radius = self._config.wheel_radius
        self.wheel_angles = (left + (self.linear - half_track) * dt / radius,
                             right + (self.linear + half_track) * dt / radius)

    def stop_at(self, x: float, y: float) -> None:
        """Puts the base back at ``(x, y)`` with no forward speed (it ran into something)."""
        self.x, self.y = x, y
        self.linear = 0.0

    def teleport(self, x: float, y: float, yaw: float) -> None:
        """Sets the pose and stops the base (scenario set-up)."""
        self.x, self.y, self.yaw = x, y, wrap_angle(yaw)
        self.linear = self.angular = 0.0
        self._command = (0.0, 0.0)
        self._command_time = -math.inf
