"""A campaign's progress: done/total, failures so far and the time left at this run's pace;
one line per mission in a log, a bar redrawn in place on a terminal."""
import io

from bt_executor.harness.campaign_progress import CampaignProgress


class Clock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


class Terminal(io.StringIO):
    def isatty(self):
        return True


def test_a_line_per_mission_with_failures_and_eta():
    clock, log = Clock(), io.StringIO()
    progress = CampaignProgress(4, log, clock=clock)
    clock.now += 10.0
    progress.update({"success": True})
    clock.now += 10.0
    progress.update({"success": False})
    assert log.getvalue().splitlines() == ["progress: 1/4 done, 0 failed, ETA 0:00:30",
                                           "progress: 2/4 done, 1 failed, ETA 0:00:20"]


def test_a_resumed_campaign_counts_its_earlier_missions_but_not_their_time():
    clock, log = Clock(), io.StringIO()
    progress = CampaignProgress(10, log, done=6, failed=1, clock=clock)
    assert progress.eta() == "?"
    clock.now += 60.0
    progress.update({"success": True})
    assert log.getvalue() == "progress: 7/10 done, 1 failed, ETA 0:03:00\n"


def test_on_a_terminal_one_bar_is_redrawn_and_ends_the_line_at_the_end():
    terminal = Terminal()
    progress = CampaignProgress(2, terminal, clock=Clock())
    progress.update({"success": True})
    progress.update({"success": True})
    text = terminal.getvalue()
    assert text.count("\r") == 2 and text.endswith("2/2 done, 0 failed, ETA 0:00:00\n") and text.count("\n") == 1
    assert "[" + "#" * 15 + "-" * 15 + "]" in text


def test_clearing_the_bar_before_a_line_is_printed_only_on_a_terminal():
    terminal, log = Terminal(), io.StringIO()
    for stream in (terminal, log):
        progress = CampaignProgress(2, stream, clock=Clock())
        progress.update({"success": True})
        progress.clear()
    assert terminal.getvalue().endswith("\r\033[K") and "\033" not in log.getvalue()
