"""One whole mission in the embedded simulator, in-process (no DDS).

The mission tree drives a ``SimRobot`` through the robot interface, ticked at the
tree's rate while the world steps in sim time; only the judging at the end reads
the simulator's ground truth (every tube standing in front of its goal tag).
Whatever way the mission ends (done, failed, interrupted) the robot is stopped:
zero velocity, arm to stow.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np
import py_trees

from bt_executor.common.latest_value import LatestValue
from bt_executor.harness.scripted_operator import ScriptedOperator
from bt_executor.mission.operator_requests import OperatorDesk
from bt_executor.mission.parameters import Parameters, load_parameters
from bt_executor.qtable.policy import Policy
from bt_executor.sim.config import SimConfig, check_world, load_randomized_ranges
from bt_executor.sim.faults import FaultSet
from bt_executor.sim.judge import disagreement, tubes_at_goal
from bt_executor.sim.robot_adapter import SimRobot
from bt_executor.sim.world import COLLISION_EVENTS, SimEvent, SimWorld
from bt_executor.trees.live_snapshot import LiveSnapshot
from bt_executor.trees.mission_host import MissionHost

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
    # The world's kind and, randomized, every value it drew: a failure replays from its seed.
    world: dict = field(default_factory=lambda: {"kind": "nominal"})
    # Ticks a busy host could not deliver on time (over DDS); in-process the
    # simulator waits for every tick, so none are skipped.
    ticks_skipped: int = 0
    # Why each planned action was chosen: its Q-value and the runner-up's.
    plan_why: list[dict] = field(default_factory=list)
    # Every request to a person (operator: ask) and its answer, oldest first.
    operator_requests: list[dict] = field(default_factory=list)
    # Each collision (and each strike of the gripper on a tube, which ``collisions``
    # does not count) with its sim time, what was hit and the leaf that was running: a
    # campaign's collisions are attributed from these.
    collision_events: list[dict] = field(default_factory=list)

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
            "plan_why": self.plan_why,
            "ticks": self.ticks,
            "ticks_skipped": self.ticks_skipped,
            "tree_status": self.tree_status,
            "collisions": self.collisions,
            "collision_events": self.collision_events,
            "real_time_factor": round(self.sim_seconds / self.wall_seconds, 2) if self.wall_seconds > 0 else None,
            "tubes": self.tubes,
            "world": self.world,
            "operator_requests": self.operator_requests,
        }


@dataclass
class MissionRun:
    """A finished mission: its report, and the world for pictures and inspection."""

    report: MissionReport
    world: SimWorld
    robot: SimRobot


TickObserver = Callable[[py_trees.behaviour.Behaviour, SimWorld], None]
OperatorFactory = Callable[[OperatorDesk, SimWorld], ScriptedOperator]


def run_mission(seed: int, q_matrix: np.ndarray, faults: FaultSet | None = None,
                parameters: Parameters | None = None, sim_config: SimConfig | None = None,
                on_tick: Optional[TickObserver] = None,
                robot_factory: Optional[Callable[[SimWorld], SimRobot]] = None,
                live: Optional[LatestValue[LiveSnapshot]] = None,
                real_time_factor: Optional[float] = None, world: str = "nominal",
                operator: Optional[OperatorFactory] = None) -> MissionRun:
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
        live: where the host puts the live view's snapshots (``trees.live_snapshot``).
        real_time_factor: when given, the run waits so that sim time goes at most this
            many times faster than wall time (for a person watching the live view);
            else it runs as fast as it can.
        world: ``nominal``, or ``randomized`` to draw the world from the seed within
            ``config/sim.yaml``'s ``randomized:`` ranges.
        operator: with ``operator: ask``, builds who answers the tree's requests from
            the host's desk and the world (``ScriptedOperator``); asked after every tick.
            Without it, a request waits until the mission's timeout.

    Returns:
        The report and the world as the mission left it.

    Raises:
        PlanError: the Q-matrix gives no plan.
        ValueError: an unknown world kind (or a bad ``randomized:`` range).
        KeyboardInterrupt: passed on after the robot was stopped.
    """
    parameters = parameters or load_parameters()
    faults = faults or FaultSet()
    randomized = load_randomized_ranges() if check_world(world) == "randomized" else None
    world = SimWorld(sim_config, seed=seed, faults=faults, randomized=randomized)
    robot = (robot_factory or SimRobot)(world)
    policy = Policy(q_matrix)
    host = MissionHost(name="mission runner", parameters=parameters, policy=policy, steps=policy.plan(),
                       robot=robot, clock=lambda: world.time, live=live)
    person = None if operator is None or host.operator is None else operator(host.operator, world)
    period = parameters.mission.tick_period
    contacts = _ContactLog(world)
    started = time.perf_counter()
    try:
        while not host.done:
            world.step(period)
            contacts.note()
            host.tick()
            tip = host.root.tip()
            contacts.running = tip.name if tip is not None else ""
            if person is not None:
                person.after_tick()
            if on_tick is not None:
                on_tick(host.root, world)
            if real_time_factor is not None:
                ahead = world.time / real_time_factor - (time.perf_counter() - started)
                if ahead > 0.0:
                    time.sleep(ahead)
    finally:
        host.stop_tree()
        host.stop_robot()
        host.tree.shutdown()
    sim_end = world.time
    wall = time.perf_counter() - started
    contacts.running = "after the mission (the arm settling)"
    world.step(_STOW_SETTLE_S)
    contacts.note()
    report = _report(world, robot, host, seed, faults, sim_end, wall)
    report.collision_events = contacts.records
    return MissionRun(report=report, world=world, robot=robot)


class _ContactLog:
    """The world's collision events, each with the leaf that ran when it happened (the
    tip of the tree after the tick before the step that made it)."""

    def __init__(self, world: SimWorld) -> None:
        self._world = world
        self._seen = len(world.events)
        self.running = "before the first tick"
        self.records: list[dict] = []

    def note(self) -> None:
        """Takes the collision events since the last call."""
        events = self._world.events
        self.records.extend(_contact_record(event, self.running) for event in events[self._seen:]
                            if event.kind in COLLISION_EVENTS)
        self._seen = len(events)


def _contact_record(event: SimEvent, running: str) -> dict:
    return {"sim_s": round(event.time, 2), "kind": event.kind, "detail": event.detail, "running": running}


def _report(world: SimWorld, robot: SimRobot, host: MissionHost, seed: int, faults: FaultSet, sim_seconds: float,
            wall_seconds: float) -> MissionReport:
    tubes = world.tube_records()
    success = tubes_at_goal(tubes, world.config.reward.goal)
    reason = None
    if not success:
        reason = (host.failure() if host.root.status == py_trees.common.Status.FAILURE
                  else disagreement(tubes, world.config.reward.goal))
    return MissionReport(
        seed=seed,
        faults=sorted(faults.enabled),
        plan=host.plan_text,
        plan_why=[step.why_record() for step in host.steps],
        success=success,
        final_state=list(world.placement()),
        sim_seconds=sim_seconds,
        wall_seconds=wall_seconds,
        ticks=host.ticks,
        actions=[[colour, tag] for colour, tag in robot.announced],
        recoveries=host.records.as_report(),
        failure_reason=reason,
        tree_status=host.root.status.name,
        collisions=world.collisions,
        tubes=tubes,
        world=world.world_record(),
        operator_requests=host.operator_requests(),
    )
