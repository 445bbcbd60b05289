"""mission_sim --campaign K: K missions from --first-seed on, spread over --jobs worker
processes; a line per mission as it completes, then (with --json) the summary as the last
line, with the wall time and the real-time factor; the same missions whatever the jobs."""
import json
import re

import py_trees
import pytest

from bt_executor.harness.campaign import in_process_mission, mission_line
from bt_executor.mains import mission_sim_main
from bt_executor.qtable.q_matrix_io import load_q_matrix, save_q_matrix
from bt_executor.qtable.training import train_offline

# Its module fixture runs a campaign of whole missions.
pytestmark = pytest.mark.slow

SUMMARY_KEYS = {"missions", "successes", "success_rate", "sim_seconds_median", "sim_seconds_p95",
                "recoveries_by_kind", "failure_reasons_by_kind", "collisions", "failed_seeds", "wall_seconds",
                "real_time_factor"}
LINE = re.compile(r"^seed (\d+): (ok  |FAIL) +([\d.]+) sim s, (\d+) recoveries")


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    folder = tmp_path_factory.mktemp("campaign")
    q_path = save_q_matrix(folder / "q.txt", train_offline().q)
    return folder, q_path


@pytest.fixture(scope="module")
def two_missions(campaign):
    folder, q_path = campaign
    py_trees.blackboard.Blackboard.clear()
    with pytest.MonkeyPatch.context() as patch:
        lines = []
        patch.setattr("builtins.print", lambda *args, **kwargs: lines.append(" ".join(map(str, args))))
        code = mission_sim_main.main(["--campaign", "2", "--first-seed", "1", "--jobs", "2", "--q-matrix",
                                      str(q_path), "--out", str(folder / "out"), "--json"])
    return code, lines


def test_a_line_per_mission_as_it_finishes_then_the_summary(two_missions):
    code, lines = two_missions
    missions = [LINE.match(line) for line in lines if LINE.match(line)]
    assert sorted(int(m.group(1)) for m in missions) == [1, 2]
    summary = json.loads(lines[-1])
    assert SUMMARY_KEYS <= summary.keys()
    ok = sum(m.group(2) == "ok  " for m in missions)
    assert summary["missions"] == 2 and summary["successes"] == ok
    assert code == (0 if ok == 2 else 1)
    assert summary["success_rate"] == ok / 2
    assert summary["failed_seeds"] == [int(m.group(1)) for m in missions if m.group(2) == "FAIL"]
    times = sorted(float(m.group(3)) for m in missions)
    assert summary["sim_seconds_median"] == pytest.approx(sum(times) / 2, abs=0.1)
    assert sum(summary["recoveries_by_kind"].values()) == sum(int(m.group(4)) for m in missions)


def test_the_summary_gives_wall_time_and_real_time_factor(two_missions, campaign):
    folder, _ = campaign
    _, lines = two_missions
    summary = json.loads(lines[-1])
    sim_total = sum(float(LINE.match(line).group(3)) for line in lines if LINE.match(line))
    assert summary["wall_seconds"] > 0
    assert summary["real_time_factor"] == pytest.approx(sim_total / summary["wall_seconds"], rel=0.01)
    assert any(line.endswith(f"{summary['real_time_factor']}x real time") for line in lines)
    written = json.loads((folder / "out" / "campaign.json").read_text())
    assert {key: written[key] for key in summary} == summary
    assert sorted(report["seed"] for report in written["reports"]) == [1, 2]
    assert written["missions_planned"] == 2 and written["faults"] == "none" and written["backend"] == "local"
    assert set(written["config_sha256"]) >= {"mission.yaml", "sim.yaml"} and len(written["q_matrix_sha256"]) == 64


def test_a_seed_gives_the_same_mission_in_a_campaign_and_on_its_own(two_missions, campaign):
    _, q_path = campaign
    _, lines = two_missions
    py_trees.blackboard.Blackboard.clear()
    alone = in_process_mission(load_q_matrix(q_path), "none")(1)
    assert mission_line(alone) == next(line for line in lines if line.startswith("seed 1:"))


def test_ros_runs_each_mission_through_mission_over_dds(campaign, monkeypatch):
    from bt_executor.harness import mission_over_dds
    from bt_executor.harness.mission_runner import MissionReport

    folder, q_path = campaign
    calls = []

    def over_dds(seed, q_matrix_path, faults, serve=None, report_dir=None, world="nominal"):
        assert serve is None  # no --serve given
        calls.append((seed, str(faults), load_q_matrix(q_matrix_path).shape))
        report = MissionReport(seed=seed, faults=sorted(faults.enabled), plan="pink->3, green->1, blue->2",
                               success=seed != 8, final_state=[3, 1, 2], sim_seconds=100.0 + seed, wall_seconds=40.0,
                               ticks=2000, actions=[], recoveries=[],
                               failure_reason=None if seed != 8 else "Approach tag 2: lost sight of tag 2 for 2.0 s",
                               tree_status="SUCCESS", collisions=0)
        return mission_over_dds.DdsMissionRun(report=report, truth={}, executor=None, executor_exit_code=0,
                                              domain_id=1, namespace="tb01", logs={})

    monkeypatch.setattr(mission_sim_main, "run_mission_over_dds", over_dds)
    monkeypatch.setattr(mission_sim_main, "save_dds_run", lambda run, out: [])
    lines = []
    monkeypatch.setattr("builtins.print", lambda *args, **kwargs: lines.append(" ".join(map(str, args))))

    code = mission_sim_main.main(["--ros", "--campaign", "2", "--first-seed", "7", "--faults", "camera_drop",
                                  "--q-matrix", str(q_path), "--json"])

    assert code == 1 and calls == [(7, "camera_drop", (64, 9)), (8, "camera_drop", (64, 9))]
    summary = json.loads(lines[-1])
    assert summary["successes"] == 1 and summary["failed_seeds"] == [8]
    assert summary["failure_reasons_by_kind"] == {"Approach tag <n>: lost sight of tag <n> for <n> s": 1}


def test_a_mission_that_raises_ends_the_campaign_in_one_line_naming_its_seed_with_the_traceback_kept(
        campaign, monkeypatch, capsys):
    folder, q_path = campaign
    out = folder / "crashed"

    def over_dds(seed, q_matrix_path, faults, serve=None, report_dir=None, world="nominal"):
        raise ValueError("BaseVelocityShaper: velocities must be finite, got linear=0.0, angular=nan")

    monkeypatch.setattr(mission_sim_main, "run_mission_over_dds", over_dds)

    code = mission_sim_main.main(["--ros", "--campaign", "2", "--first-seed", "7", "--q-matrix", str(q_path),
                                  "--out", str(out)])

    err = capsys.readouterr().err
    assert code == 1 and "Traceback" not in err
    assert (f"mission_sim: the mission of seed 7 stopped with ValueError: BaseVelocityShaper: velocities must be "
            f"finite, got linear=0.0, angular=nan (a defect; traceback in {out / 'crash_seed_7.txt'}); 0 of 2 "
            "missions are done (--resume runs the rest)") in err
    kept = (out / "crash_seed_7.txt").read_text()
    assert kept.startswith("Traceback") and "in over_dds" in kept
