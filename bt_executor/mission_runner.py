"""One whole mission in the embedded simulator, in-process (no DDS).

The mission tree drives a ``SimRobot`` through the robot interface, ticked at the
tree's rate while the world steps in sim time; only the judging at the end reads
the simulator's ground truth (every tube standing in front of its goal tag).
Whatever way the mission ends (done, failed, interrupted) the robot is stopped:
zero velocity, arm to stow.
"""
from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Optional

import cv2
import numpy as np
import py_trees

from bt_executor.behaviours.arm_motion import hold_arm, plan_to_pose
from bt_executor.behaviours.mission_records import MissionRecords
from bt_executor.behaviours.parameters import Parameters, load_parameters
from bt_executor.qtable.planner import describe, plan
from bt_executor.qtable.world_model import COLOURS
from bt_executor.robot.interface import RobotInterface
from bt_executor.sim.config import SimConfig
from bt_executor.sim.faults import FaultSet
from bt_executor.sim.robot_adapter import SimRobot
from bt_executor.sim.topdown import render_topdown
from bt_executor.sim.world import SimWorld
from bt_executor.trees.mission_tree import create_mission_tree
from bt_executor.common.atomic_files import atomic_write_bytes

# Sim seconds allowed after the tree ends for the arm to reach stow.
_STOW_SETTLE_S = 4.0


@dataclass
class MissionReport:
    """How a mission went; ``as_dict`` gives the JSON ``mission_sim`` prints."""

    seed: int
    faults: list[str]
    plan: str
    success: bool
    final_state: list[int]
    sim_seconds: float
    wall_seconds: float
    ticks: int
    actions: list[list]
    recoveries: list[dict]
    failure_reason: str | None
    tree_status: str
    collisions: int
    tubes: dict[str, dict] = field(default_factory=dict)
    # Ticks a busy host could not deliver on time (over DDS); in-process the
    # simulator waits for every tick, so none are skipped.
    ticks_skipped: int = 0

    def as_dict(self) -> dict:
        """Returns the report as plain JSON-ready values."""
        return {
            "success": self.success,
            "final_state": self.final_state,
            "sim_seconds": round(self.sim_seconds, 3),
            "wall_seconds": round(self.wall_seconds, 3),
            "actions": self.actions,
            "recoveries": self.recoveries,
            "failure_reason": self.failure_reason,
            "seed": self.seed,
            "faults": self.faults,
            "plan": self.plan,
            "ticks": self.ticks,
            "ticks_skipped": self.ticks_skipped,
            "tree_status": self.tree_status,
            "collisions": self.collisions,
            "real_time_factor": round(self.sim_seconds / self.wall_seconds, 2) if self.wall_seconds > 0 else None,
            "tubes": self.tubes,
        }


@dataclass
class MissionRun:
    """A finished mission: its report, and the world for pictures and inspection."""

    report: MissionReport
    world: SimWorld
    robot: SimRobot


def stop_robot(robot: RobotInterface, parameters: Parameters) -> None:
    """Zero velocity, and the arm held where it is and sent to stow (planned from there)."""
    robot.send_velocity(0.0, 0.0)
    joint_states = robot.latest_joint_states()
    hold_arm(robot, parameters, joint_states)
    if joint_states is not None:
        robot.send_arm_trajectory(plan_to_pose(parameters, joint_states, "stow").to_joint_trajectory())


TickObserver = Callable[[py_trees.behaviour.Behaviour, SimWorld], None]


def run_mission(seed: int, q_matrix: np.ndarray, faults: FaultSet | None = None,
                parameters: Parameters | None = None, sim_config: SimConfig | None = None,
                on_tick: Optional[TickObserver] = None,
                robot_factory: Optional[Callable[[SimWorld], SimRobot]] = None) -> MissionRun:
    """Runs one mission to its end in a fresh simulated world.

    Args:
        seed: the world's seed (layout, noise, fault timing).
        q_matrix: the trained 64x9 Q-matrix.
        faults: the faults to inject (none by default).
        parameters: the tree's parameters (the shipped ones by default).
        sim_config: the simulator's configuration (the shipped one by default).
        on_tick: called with the root and the world after every tick (timelines,
            key frames, recording); it must not command the robot.
        robot_factory: builds the robot the tree drives from the world (a ``SimRobot``
            by default; a subclass can record commands or withhold a sensor).

    Returns:
        The report and the world as the mission left it.

    Raises:
        PlanError: the Q-matrix gives no plan.
        KeyboardInterrupt: passed on after the robot was stopped.
    """
    parameters = parameters or load_parameters()
    faults = faults or FaultSet()
    world = SimWorld(sim_config, seed=seed, faults=faults)
    robot = (robot_factory or SimRobot)(world)
    steps = plan(q_matrix)
    py_trees.blackboard.Blackboard.clear()
    root = create_mission_tree(parameters, q_matrix, steps)
    tree = py_trees.trees.BehaviourTree(root)
    tree.setup(robot=robot, clock=lambda: world.time)
    records = MissionRecords(name="mission runner")
    period = parameters.mission.tick_period
    ticks = 0
    started = time.perf_counter()
    try:
        while root.status not in (py_trees.common.Status.SUCCESS, py_trees.common.Status.FAILURE):
            world.step(period)
            # BehaviourTree.tick walks every node after each tick for its visitors;
            # with none attached, ticking the root alone does the same work faster.
            root.tick_once()
            ticks += 1
            if on_tick is not None:
                on_tick(root, world)
    finally:
        if root.status == py_trees.common.Status.RUNNING:
            root.stop(py_trees.common.Status.INVALID)
        stop_robot(robot, parameters)
        tree.shutdown()
    sim_end = world.time
    wall = time.perf_counter() - started
    world.step(_STOW_SETTLE_S)
    return MissionRun(report=_report(world, robot, records, root, seed, faults, describe(steps), sim_end, wall, ticks),
                      world=world, robot=robot)


def save_run(run: MissionRun, out_dir: str | Path) -> list[Path]:
    """Writes ``mission.json`` (the report) and ``topdown.png`` (the world from above,
    with the robot's path) under ``out_dir``, atomically. Returns the files."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    ok, png = cv2.imencode(".png", render_topdown(run.world))
    if not ok:
        raise OSError(f"could not encode the top-down picture for {out_dir}")
    return [
        atomic_write_bytes(out_dir / "mission.json", (json.dumps(run.report.as_dict(), indent=2) + "\n").encode()),
        atomic_write_bytes(out_dir / "topdown.png", png.tobytes()),
    ]


def _report(world: SimWorld, robot: SimRobot, records: MissionRecords, root: py_trees.behaviour.Behaviour,
            seed: int, faults: FaultSet, plan_text: str, sim_seconds: float, wall_seconds: float,
            ticks: int) -> MissionReport:
    tubes = world.tube_states()
    goal = world.config.reward.goal
    placement = list(world.placement())
    success = all(tubes[colour].standing and not tubes[colour].held and tubes[colour].placed_tag == goal[colour]
                  for colour in COLOURS)
    reason = None
    if not success:
        if root.status == py_trees.common.Status.FAILURE:
            reason = records.last_failure() or "the mission tree failed"
        else:
            wrong = [f"{colour} {'lies' if not tubes[colour].standing else 'stands'} at "
                     f"{'tag ' + str(tubes[colour].placed_tag) if tubes[colour].placed_tag else 'no tag'}"
                     f" (goal tag {goal[colour]})" for colour in COLOURS
                     if not (tubes[colour].standing and tubes[colour].placed_tag == goal[colour])]
            reason = "the tree finished but the world disagrees: " + "; ".join(wrong)
    return MissionReport(
        seed=seed,
        faults=sorted(faults.enabled),
        plan=plan_text,
        success=success,
        final_state=placement,
        sim_seconds=sim_seconds,
        wall_seconds=wall_seconds,
        ticks=ticks,
        actions=[[colour, tag] for colour, tag in robot.announced],
        recoveries=records.as_report(),
        failure_reason=reason,
        tree_status=root.status.name,
        collisions=world.collisions,
        tubes={colour: {"x": round(state.x, 3), "y": round(state.y, 3), "standing": state.standing,
                        "held": state.held, "placed_tag": state.placed_tag} for colour, state in tubes.items()},
    )
