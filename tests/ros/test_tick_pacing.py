"""A host that falls behind skips ticks and counts them; timer jitter is not a skip."""
from bt_executor.ros.tick_pacing import TickPacer


def test_ticks_on_time_or_with_jitter_skip_nothing():
    pacer = TickPacer(period_s=0.05)
    assert [pacer.tick(t) for t in (10.0, 10.05, 10.11, 10.14, 10.2)] == [0, 0, 0, 0, 0]
    assert pacer.skipped == 0


def test_a_late_tick_counts_the_periods_it_missed():
    pacer = TickPacer(period_s=0.05)
    assert [pacer.tick(t) for t in (1.0, 1.05, 1.25, 1.30, 1.41)] == [0, 0, 3, 0, 1]
    assert pacer.skipped == 4


def test_the_first_tick_skips_nothing_however_late_the_clock():
    assert TickPacer(period_s=0.1).tick(1234.5) == 0
