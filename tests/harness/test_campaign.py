"""Campaign summaries count what the missions reported."""
import pytest

from bt_executor.harness.campaign import failure_kind, mission_line, run_campaign, summarise


def fake_mission(seed):
    """A deterministic stand-in for a mission: odd seeds fail, every third uses a recovery."""
    return {
        "seed": seed, "success": seed % 2 == 0, "sim_seconds": 100.0 + seed,
        "recoveries": [{"kind": "re-search"}] * (seed % 3 == 0),
        "failure_reason": None if seed % 2 == 0 else "Fetch the pink tube: gave up after 4 attempts",
        "collisions": 1 if seed == 5 else 0,
        "collision_events": [{"sim_s": 12.5, "kind": "tube_pushed", "detail": "blue pushed by the robot body",
                              "running": "Approach the green tube within 45 s"}] * (seed == 5),
    }


def test_summary_counts_successes_times_recoveries_and_failures():
    summary = run_campaign(fake_mission, range(10))
    assert summary["missions"] == 10 and summary["successes"] == 5 and summary["success_rate"] == 0.5
    assert summary["sim_seconds_median"] == pytest.approx(104.5)
    assert summary["sim_seconds_p95"] == pytest.approx(108.55)
    assert summary["recoveries_by_kind"] == {"re-search": 4}
    assert summary["failure_reasons_by_kind"] == {"Fetch the <colour> tube: gave up after <n> attempts": 5}
    assert summary["collisions"] == 1
    assert summary["collisions_by_seed"] == {"5": 1}
    assert summary["collisions_by_step"] == {"tube_pushed during Approach the <colour> tube within <n> s": 1}
    assert summary["failed_seeds"] == [1, 3, 5, 7, 9]


def test_parallel_jobs_give_the_same_summary_whatever_order_the_missions_finish_in():
    seen = []
    parallel = run_campaign(fake_mission, range(8), jobs=2, on_result=lambda r: seen.append(r["seed"]))
    assert parallel == run_campaign(fake_mission, range(8))
    assert sorted(seen) == list(range(8))


def test_a_backend_runs_the_missions_and_earlier_reports_count_in_the_summary():
    def backwards(mission, seeds):
        yield from (mission(seed) for seed in reversed(seeds))

    seen = []
    summary = run_campaign(fake_mission, range(3, 10), backend=backwards, on_result=lambda r: seen.append(r["seed"]),
                           earlier=[fake_mission(seed) for seed in range(3)])
    assert seen == list(range(9, 2, -1))
    assert summary == run_campaign(fake_mission, range(10))


def test_failure_kind_is_the_root_cause_without_colours_and_numbers():
    nested = ("No subtree for the re-planned action: placed what could be placed, but gave up on green to tag 1 "
              "(Put the green tube at tag 1: gave up after 2 attempts (Deliver the green tube to tag 1: gave up "
              "after 3 attempts (Approach tag 1: lost sight of tag 1 for 2.0 s)))")
    assert failure_kind(nested) == "Approach tag <n>: lost sight of tag <n> for <n> s"
    assert failure_kind(nested.replace("tag 1", "tag 3").replace("green", "pink")) == failure_kind(nested)
    assert failure_kind("Sensors alive?: no camera received in 3 s") == "Sensors alive?: no camera received in <n> s"
    assert (failure_kind("the tree finished but the world disagrees: blue lies at no tag (goal tag 2)")
            == "the tree finished but the world disagrees: <colour> lies at no tag (goal tag <n>)")
    assert failure_kind(None) == "unknown"


def test_mission_lines():
    assert mission_line(fake_mission(1)).startswith("seed 1: FAIL")
    assert "0 recoveries" in mission_line(fake_mission(2))


def test_no_missions_and_bad_jobs():
    assert summarise([])["success_rate"] == 0.0
    with pytest.raises(ValueError, match="jobs"):
        run_campaign(fake_mission, range(3), jobs=0)
