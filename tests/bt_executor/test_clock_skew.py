"""ClockSkewMonitor: a run of stamps far from the clock is a skew, one late message is not."""
import pytest

from bt_executor.clock_skew import ClockSkewMonitor, describe_skew


def test_stamps_close_to_the_clock_are_no_skew():
    monitor = ClockSkewMonitor(threshold_s=1.0, messages=3)
    assert [monitor.observe(stamp, stamp + 0.2) for stamp in range(10)] == [None] * 10
    assert monitor.skew_s is None


def test_a_run_of_stamps_behind_the_clock_is_reported_once_on_the_message_that_completes_it():
    monitor = ClockSkewMonitor(threshold_s=1.0, messages=3)
    seen = [monitor.observe(stamp, stamp + 4.5) for stamp in range(6)]
    assert seen == [None, None, 4.5, None, None, None]
    assert monitor.skew_s == 4.5


def test_stamps_ahead_of_the_clock_give_a_negative_skew():
    monitor = ClockSkewMonitor(threshold_s=1.0, messages=2)
    assert [monitor.observe(100.0 + t, 97.0 + t) for t in range(2)] == [None, -3.0]


def test_late_messages_that_do_not_run_long_enough_are_lag_not_skew():
    monitor = ClockSkewMonitor(threshold_s=1.0, messages=3)
    arrivals = [2.0, 2.0, 0.1, 2.0, 2.0, 0.1, 2.0]  # seconds after each stamp
    assert [monitor.observe(10.0 * i, 10.0 * i + late) for i, late in enumerate(arrivals)] == [None] * 7


def test_the_warning_says_which_way_and_how_to_fix_it():
    assert describe_skew("/tb09/scan", 4.46, 10) == (
        "/tb09/scan: stamps are 4.5 s behind this computer's clock (10 messages in a row); the safety guard "
        "judges sensor age by these stamps, so synchronise the robot's clock with this computer's (e.g. chrony)")
    assert "2.0 s ahead of this computer's clock" in describe_skew("/tb09/odom", -2.0, 10)


@pytest.mark.parametrize("threshold, messages, problem", [(0.0, 3, "threshold must be positive"),
                                                          (1.0, 0, "at least 1 message")])
def test_bad_settings_are_refused(threshold, messages, problem):
    with pytest.raises(ValueError, match=problem):
        ClockSkewMonitor(threshold_s=threshold, messages=messages)
