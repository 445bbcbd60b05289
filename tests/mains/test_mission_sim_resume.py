"""mission_sim --campaign writes campaign.json as each mission finishes, with what the
missions ran on (Q-matrix and config sha256); --resume runs only the seeds it lacks and
refuses a campaign.json of other inputs. The missions here are stand-ins: what is
checked is the bookkeeping, not the simulator."""
import json

import pytest

from bt_executor.mains import mission_sim_main
from bt_executor.qtable.q_matrix_io import save_q_matrix
from bt_executor.qtable.training import train_offline


@pytest.fixture(scope="module")
def q_path(tmp_path_factory):
    return save_q_matrix(tmp_path_factory.mktemp("q") / "q.txt", train_offline().q)


@pytest.fixture
def runs(monkeypatch, tmp_path):
    """Replaces the missions with stand-ins that record their seeds and what campaign.json
    held when they started."""
    ran, seen_on_disk = [], []

    def stand_in(q_matrix, faults, config, world="nominal", operator="none"):
        def mission(seed):
            path = tmp_path / "out" / "campaign.json"
            seen_on_disk.append(len(json.loads(path.read_text())["reports"]) if path.exists() else 0)
            ran.append(seed)
            return {"seed": seed, "success": seed != 3, "sim_seconds": 50.0 + seed, "recoveries": [],
                    "failure_reason": None if seed != 3 else "Approach tag 2: lost sight of tag 2 for 2.0 s",
                    "collisions": 0}
        return mission

    monkeypatch.setattr(mission_sim_main, "in_process_mission", stand_in)
    return ran, seen_on_disk


def campaign(q_path, out, *extra):
    return mission_sim_main.main(["--campaign", "4", "--q-matrix", str(q_path), "--out", str(out), *extra])


def test_campaign_json_grows_as_missions_finish(runs, q_path, tmp_path, capsys):
    ran, seen_on_disk = runs
    assert campaign(q_path, tmp_path / "out") == 1
    assert ran == [0, 1, 2, 3] and seen_on_disk == [0, 1, 2, 3]
    written = json.loads((tmp_path / "out" / "campaign.json").read_text())
    assert written["missions"] == 4 and written["failed_seeds"] == [3]
    err = capsys.readouterr().err
    assert err.splitlines()[-1] == "progress: 4/4 done, 1 failed, ETA 0:00:00"


def test_resume_runs_only_the_missing_seeds(runs, q_path, tmp_path, capsys):
    ran, _ = runs
    assert mission_sim_main.main(["--campaign", "2", "--q-matrix", str(q_path), "--out", str(tmp_path / "out")]) == 0
    assert campaign(q_path, tmp_path / "out", "--resume", "--json") == 1
    assert ran == [0, 1, 2, 3]
    out = capsys.readouterr().out
    assert "resuming: 2 of 4 missions done, 2 to run" in out
    summary = json.loads(out.splitlines()[-1])
    assert summary["missions"] == 4 and summary["failed_seeds"] == [3]
    assert campaign(q_path, tmp_path / "out", "--resume") == 1
    assert ran == [0, 1, 2, 3], "nothing left to run"


def test_resume_without_a_campaign_json_runs_everything(runs, q_path, tmp_path):
    ran, _ = runs
    assert campaign(q_path, tmp_path / "out", "--resume") == 1
    assert ran == [0, 1, 2, 3]


@pytest.mark.parametrize("change, words", [
    (["--faults", "camera_drop"], "ran with another faults than this campaign"),
    (["--world", "randomized"], "ran nominal worlds, not randomized"),
])
def test_resume_refuses_a_campaign_of_other_inputs(runs, q_path, tmp_path, capsys, change, words):
    assert mission_sim_main.main(["--campaign", "1", "--q-matrix", str(q_path), "--out", str(tmp_path / "out")]) == 0
    capsys.readouterr()
    assert campaign(q_path, tmp_path / "out", "--resume", *change) == 2
    err = capsys.readouterr().err
    assert err.startswith("mission_sim: bad input: --resume: ") and words in err and err.count("\n") == 1


def test_resume_refuses_a_file_that_is_no_campaign(runs, q_path, tmp_path, capsys):
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "campaign.json").write_text("{\"missions\": 3}")
    assert campaign(q_path, tmp_path / "out", "--resume") == 2
    assert "is not a campaign.json with its reports" in capsys.readouterr().err
