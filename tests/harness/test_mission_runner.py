"""The mission runner's report names each collision: when, what was hit, and the step
of the tree that was running, so that a campaign's collisions can be attributed."""
from __future__ import annotations

from dataclasses import replace

from bt_executor.harness.mission_runner import run_mission
from bt_executor.mission.parameters import load_parameters
from bt_executor.qtable.training import train_offline
from bt_executor.sim.robot_adapter import SimRobot


class RunawayBase(SimRobot):
    """A base that drives straight ahead whatever it is told, into the nearest wall."""

    def send_velocity(self, linear: float, angular: float) -> None:
        super().send_velocity(0.3, 0.0)


def test_a_collision_is_reported_with_its_time_what_was_hit_and_the_step_that_ran():
    shipped = load_parameters()
    parameters = replace(shipped, mission=replace(
        shipped.mission, timeouts=replace(shipped.mission.timeouts, mission_s=20.0)))

    report = run_mission(0, train_offline().q, parameters=parameters, robot_factory=RunawayBase).report.as_dict()

    assert not report["success"]
    assert report["collisions"] == len(report["collision_events"]) >= 1
    first = report["collision_events"][0]
    assert first["kind"] in {"collision", "tube_pushed", "tube_knocked"}
    assert 0.0 < first["sim_s"] <= 20.0
    assert first["detail"]
    # The tree was looking for the first tube when the runaway base hit something.
    assert first["running"].startswith("Look around for the pink tube"), first
