"""The campaign report: a summary table per combination, the sweep's plot of success and
mission time against the swept values, one page that opens without a server."""
import re
import shutil
import subprocess

import pytest

from bt_executor.report.campaign_report import draw_sweep, write_campaign_report

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
SPEED = "mission.approach_tag.cruise_speed"


def combination(speed, successes, median, recoveries=None):
    return {"settings": {SPEED: speed}, "missions": 20, "successes": successes, "success_rate": successes / 20,
            "collisions": 1 if speed > 0.25 else 0, "sim_seconds_median": median, "sim_seconds_p95": median + 30.0,
            "recoveries_by_kind": recoveries or {}, "failure_reasons_by_kind": {} if successes == 20 else
            {"Approach tag <n>: lost sight of tag <n> for <n> s": 20 - successes}}


def sample(tmp_path):
    combinations = [combination(0.2, 20, 140.0, {"re-search": 3}), combination(0.3, 18, 120.0)]
    return write_campaign_report(tmp_path, combinations, [SPEED])


def test_a_table_per_combination_and_the_plot(tmp_path):
    page = sample(tmp_path).read_text()
    sections = page.split('<section class="combination">')[1:]
    assert len(sections) == 2
    assert f"{SPEED} = 0.2" in sections[0] and "20 (100.0 %)" in sections[0] and "re-search" in sections[0]
    assert "18 (90.0 %)" in sections[1] and "lost sight of tag" in sections[1] and "150.0" in sections[1]
    assert (tmp_path / "sweep.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_campaign_without_a_sweep_has_its_table_and_no_plot(tmp_path):
    summary = {**combination(0.25, 20, 130.0), "settings": {}}
    page = write_campaign_report(tmp_path, [summary]).read_text()
    assert page.count('class="combination"') == 1 and "shipped configuration" in page
    assert "<img" not in page and not (tmp_path / "sweep.png").exists()


def test_several_keys_plot_one_labelled_place_per_combination():
    two = [{**combination(0.2, 20, 140.0), "settings": {SPEED: 0.2, "mission.search.turn_speed": 0.5}},
           {**combination(0.3, 19, 120.0), "settings": {SPEED: 0.3, "mission.search.turn_speed": 0.9}}]
    assert draw_sweep(two, [SPEED, "mission.search.turn_speed"])[:4] == b"\x89PNG"


@pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed (apt install chromium; CI installs it)")
def test_headless_chromium_renders_the_tables_and_the_plot(tmp_path):
    (tmp_path / "report").mkdir()
    index = sample(tmp_path / "report")
    result = subprocess.run(
        [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         f"--user-data-dir={tmp_path / 'profile'}", "--virtual-time-budget=3000", "--dump-dom", index.as_uri()],
        capture_output=True, text=True, timeout=90)
    assert result.returncode == 0, result.stderr[-2000:]
    dom = result.stdout
    assert 'data-images-total="1"' in dom and 'data-images-loaded="1"' in dom
    assert len(re.findall(r'<table class="summary">', dom)) == 2
