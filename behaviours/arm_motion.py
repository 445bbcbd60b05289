"""Move the arm to a named pose along a ruckig trajectory and watch it get there."""
from __future__ import annotations

import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.behaviours.mission_behaviour import MissionBehaviour
from bt_executor.mission.parameters import Parameters
from bt_executor.motion.arm_trajectory import ArmMotion, JointKinematicState, plan_arm_motion
from bt_executor.robot.interface import RobotInterface
from bt_executor.robot.types import JointStates, JointTrajectory, TrajectoryPoint


def measured_arm_state(parameters: Parameters, joint_states: JointStates) -> JointKinematicState:
    """Returns the arm's measured state, positions clamped into the joint limits
    (a reading a hair outside a limit must not stop the planner)."""
    arm = parameters.arm
    state = JointKinematicState.from_joint_states(joint_states, arm.joints)
    clamped = tuple(min(max(p, low), high)
                    for p, low, high in zip(state.positions, arm.position_min, arm.position_max))
    return JointKinematicState(clamped, state.velocities)


def plan_to_pose(parameters: Parameters, joint_states: JointStates, pose: str) -> ArmMotion:
    """Plans the motion from the measured joint states to the named pose.

    Raises:
        ValueError: an unknown pose, a missing joint, or a target outside the limits.
    """
    return plan_arm_motion(parameters.arm, measured_arm_state(parameters, joint_states), parameters.arm.pose(pose))


def hold_arm_trajectory(parameters: Parameters, joint_states: JointStates | None) -> JointTrajectory | None:
    """The trajectory that stops the arm where it is: one point, at rest, at the
    measured positions, one sample period from now (the JointTrajectoryController
    rejects an empty trajectory and keeps driving to its old target).

    Returns:
        ``None`` without a reading of every arm joint (there is nothing to hold at).
    """
    if joint_states is None or any(joint not in joint_states.positions for joint in parameters.arm.joints):
        return None
    arm = parameters.arm
    still = (0.0,) * len(arm.joints)
    point = TrajectoryPoint(time_from_start=arm.sample_period,
                            positions=measured_arm_state(parameters, joint_states).positions,
                            velocities=still, accelerations=still)
    return JointTrajectory(joint_names=arm.joints, points=(point,))


def hold_arm(robot: RobotInterface, parameters: Parameters, joint_states: JointStates | None) -> None:
    """Stops the arm where the joint states say it is (nothing is sent without them)."""
    trajectory = hold_arm_trajectory(parameters, joint_states)
    if trajectory is not None:
        robot.send_arm_trajectory(trajectory)


class MoveArmToPose(MissionBehaviour):
    """Plans from the latest joint states to a named pose, sends the sampled trajectory
    once, then watches the joint states until every joint is within tolerance.

    Fails when the pose is not reached within ruckig's duration plus a margin. When
    interrupted it holds the arm where it is; started again, it plans afresh from
    wherever the arm is.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
        pose: a named pose of ``arm.yaml`` (``stow``, ``pre_grasp``, ``grasp``, ...).
    """

    def __init__(self, name: str, parameters: Parameters, pose: str) -> None:
        super().__init__(name=name, reads=(keys.JOINT_STATES,), needs_robot=True)
        self.parameters = parameters
        self.pose = pose
        self.target = parameters.arm.pose(pose)
        self.motion: ArmMotion | None = None
        self._deadline = 0.0
        self._problem: str | None = None
        self._started = False

    def initialise(self) -> None:
        self.motion = None
        self._problem = None
        self._started = False
        self._start()

    def _start(self) -> None:
        # Without joint states yet (over a slow link the first ones come late) the
        # motion waits for them; SensorsAlive fails the mission if they never come.
        joint_states: JointStates | None = self.read(keys.JOINT_STATES)
        if joint_states is None:
            return
        self._started = True
        if self._within_tolerance(joint_states):
            return
        try:
            self.motion = plan_to_pose(self.parameters, joint_states, self.pose)
        except ValueError as error:
            self._problem = f"cannot plan to {self.pose}: {error}"
            return
        self.robot.send_arm_trajectory(self.motion.to_joint_trajectory())
        self._deadline = self.now() + self.motion.duration + self.parameters.mission.arm.timeout_margin_s

    def update(self) -> py_trees.common.Status:
        if not self._started:
            self._start()
        if self._problem is not None:
            return self.fail(self._problem)
        if not self._started:
            self.feedback_message = "waiting for the first joint states"
            return py_trees.common.Status.RUNNING
        joint_states: JointStates | None = self.read(keys.JOINT_STATES)
        if joint_states is not None and self._within_tolerance(joint_states):
            self.motion = None
            self.feedback_message = f"at {self.pose}"
            return py_trees.common.Status.SUCCESS
        if self.motion is None or self.now() > self._deadline:
            return self.fail(f"the arm did not reach {self.pose} in time")
        self.feedback_message = f"moving to {self.pose}"
        return py_trees.common.Status.RUNNING

    def terminate(self, new_status: py_trees.common.Status) -> None:
        """Stops the arm in place when the motion did not complete."""
        if self.motion is not None and new_status != py_trees.common.Status.SUCCESS and self.robot is not None:
            hold_arm(self.robot, self.parameters, self.read(keys.JOINT_STATES))
        self.motion = None

    def _within_tolerance(self, joint_states: JointStates) -> bool:
        tolerance = self.parameters.mission.arm.joint_tolerance
        positions = joint_states.positions
        return all(joint in positions and abs(positions[joint] - goal) <= tolerance
                   for joint, goal in zip(self.parameters.arm.joints, self.target))
