"""mission_sim --campaign K --set KEY=V1,V2: a campaign per combination of values, each
shipped its own configuration; campaign.json and index.html get a summary table per
combination, sweep.png plots them, --json prints them, a bad value is refused before
any mission. The missions are stand-ins that read the configuration they were shipped."""
import json

import pytest

from bt_executor.mains import mission_sim_main
from bt_executor.mission.mission_config import load_mission_config
from bt_executor.qtable.q_matrix_io import save_q_matrix
from bt_executor.qtable.training import train_offline

SPEED = "mission.approach_tag.cruise_speed"


@pytest.fixture(scope="module")
def q_path(tmp_path_factory):
    return save_q_matrix(tmp_path_factory.mktemp("q") / "q.txt", train_offline().q)


@pytest.fixture
def ran(monkeypatch):
    """Stand-in missions: their sim seconds come from the cruise speed they were shipped."""
    seen = []

    def stand_in(q_matrix, faults, config, world="nominal", operator="none"):
        def mission(seed):
            with config.in_use():
                speed = load_mission_config().approach_tag.cruise_speed
            seen.append((speed, seed))
            return {"seed": seed, "success": not (speed > 0.28 and seed == 1), "sim_seconds": 30.0 / speed + seed,
                    "recoveries": [{"kind": "re-search"}] if seed == 0 else [], "collisions": 0,
                    "failure_reason": "Approach tag 1: lost sight of tag 1 for 2.0 s"}
        return mission

    monkeypatch.setattr(mission_sim_main, "in_process_mission", stand_in)
    return seen


def test_a_sweep_runs_each_value_and_writes_a_table_per_combination(ran, q_path, tmp_path, capsys):
    out = tmp_path / "sweep"
    code = mission_sim_main.main(["--campaign", "3", "--q-matrix", str(q_path), "--set", f"{SPEED}=0.20,0.30",
                                  "--out", str(out), "--json"])
    assert code == 1
    assert ran == [(0.2, 0), (0.2, 1), (0.2, 2), (0.3, 0), (0.3, 1), (0.3, 2)]
    printed = json.loads(capsys.readouterr().out.splitlines()[-1])
    assert printed["sweep"] == [SPEED]
    slow, fast = printed["combinations"]
    assert slow["settings"] == {SPEED: 0.2} and slow["successes"] == 3 and slow["sim_seconds_median"] == 151.0
    assert fast["settings"] == {SPEED: 0.3} and fast["successes"] == 2 and fast["failed_seeds"] == [1]
    assert fast["recoveries_by_kind"] == {"re-search": 1} and "reports" not in fast
    written = json.loads((out / "campaign.json").read_text())
    assert [c["settings"] for c in written["combinations"]] == [{SPEED: 0.2}, {SPEED: 0.3}]
    assert written["combinations"][0]["config_sha256"]["mission.yaml"] != \
        written["combinations"][1]["config_sha256"]["mission.yaml"]
    assert len(written["combinations"][1]["reports"]) == 3
    page = (out / "index.html").read_text()
    assert page.count('class="combination"') == 2 and f"{SPEED} = 0.3" in page and 'src="sweep.png"' in page
    assert (out / "sweep.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_resumed_sweep_runs_only_what_each_combination_lacks(ran, q_path, tmp_path):
    out = tmp_path / "sweep"
    args = ["--q-matrix", str(q_path), "--set", f"{SPEED}=0.20,0.30", "--out", str(out)]
    mission_sim_main.main(["--campaign", "2", *args])
    ran.clear()
    mission_sim_main.main(["--campaign", "3", *args, "--resume"])
    assert ran == [(0.2, 2), (0.3, 2)]


def test_several_sets_run_their_product(ran, q_path, tmp_path):
    assert mission_sim_main.main(["--campaign", "1", "--q-matrix", str(q_path), "--set", f"{SPEED}=0.2,0.25",
                                  "--set", "mission.search.turn_speed=0.5,0.9,1.2"]) in (0, 1)
    assert len(ran) == 6


def test_a_bad_value_is_refused_before_any_mission(ran, q_path, capsys):
    code = mission_sim_main.main(["--campaign", "2", "--q-matrix", str(q_path), "--set", f"{SPEED}=0.2,0.5"])
    assert code == 2 and ran == []
    err = capsys.readouterr().err
    assert err.startswith(f"mission_sim: bad input: --set {SPEED}=0.5: config/mission.yaml: "
                          f"approach_tag.cruise_speed: must be in (0, 0.306] m/s") and err.count("\n") == 1
