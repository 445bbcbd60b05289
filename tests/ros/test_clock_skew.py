"""ClockSkewMonitor: a run of stamps far from the clock is a skew, one late message is not.
StampCorrector: a skewed sender's stamps land on the judging clock, late messages stay old."""
import pytest

from bt_executor.ros.clock_skew import ClockSkewMonitor, StampCorrector, describe_skew


def ages(corrector: StampCorrector, pairs: list[tuple[float, float]]) -> list[float]:
    """How old each message looks when it arrives: arrival minus its corrected stamp."""
    return [arrival - corrector.correct(stamp, arrival) for stamp, arrival in pairs]


@pytest.mark.parametrize("skew", [5.0, -5.0, 0.0])
def test_fresh_messages_look_fresh_whichever_way_the_senders_clock_is_off(skew):
    # 10 Hz, 20-60 ms latency, the sender's clock `skew` seconds behind the judge's.
    latencies = [0.05, 0.02, 0.06, 0.03, 0.04] * 20
    pairs = [(100.0 + 0.1 * i - skew, 100.0 + 0.1 * i + late) for i, late in enumerate(latencies)]
    seen = ages(StampCorrector(), pairs)
    assert all(abs(age) <= 0.05 for age in seen)


def test_a_topic_that_starts_lagging_looks_as_old_as_it_is_while_the_guard_needs_to_see_it():
    corrector = StampCorrector()
    on_time = [(10.0 + 0.1 * i, 15.0 + 0.1 * i + 0.02) for i in range(50)]   # sender 5 s behind
    lagging = [(15.0 + 0.1 * i, 20.0 + 0.1 * i + 1.5) for i in range(30)]   # then frames 1.5 s late
    seen = ages(corrector, on_time + lagging)[50:]
    assert all(age > 1.2 for age in seen)


def test_a_late_message_now_and_then_is_not_learned_as_offset():
    corrector = StampCorrector()
    lateness = [0.02, 0.02, 2.0, 0.02, 0.02, 0.02, 3.0, 0.02] * 5
    seen = ages(corrector, [(50.0 + i, 50.0 + i + late) for i, late in enumerate(lateness)])
    for age, late in zip(seen, lateness):
        assert age == pytest.approx(0.0) if late < 1.0 else age > late - 0.25


def test_a_clock_that_steps_ahead_is_followed_within_a_few_messages_and_one_that_steps_back_slowly():
    corrector = StampCorrector(growth=0.05, window=50, quantile=0.1)
    ages(corrector, [(float(i), i + 0.01) for i in range(50)])
    assert corrector.offset_s == pytest.approx(0.01)
    # The sender's clock jumps 3 s ahead: once a tenth of the window says so, the
    # stamps no longer look 3 s in the future.
    seen = ages(corrector, [(53.0 + i, 50.01 + i) for i in range(10)])
    assert seen[:5] == [pytest.approx(-3.0)] * 5 and seen[5:] == [pytest.approx(0.0)] * 5
    # It jumps 5 s back: the offset grows by 0.05 s per second of arrivals, up to the new offset.
    seen = ages(corrector, [(59.0 + i, 61.01 + i) for i in range(200)])
    assert max(seen) == pytest.approx(5.0) and seen[60] > 4.0
    assert seen[-1] == pytest.approx(0.0)
    assert corrector.offset_s == pytest.approx(-2.99 + 5.0)


def test_a_judging_clock_that_lags_now_and_then_does_not_make_fresh_messages_look_old():
    # A busy host's /clock: one message in twenty arrives while the clock still reads 0.4 s early.
    corrector = StampCorrector()
    pairs = [(0.1 * i, 0.1 * i + (-0.4 if i % 20 == 7 else 0.02)) for i in range(300)]
    seen = ages(corrector, pairs)
    assert all(age < 0.05 for i, age in enumerate(seen) if i % 20 != 7)


@pytest.mark.parametrize("settings, problem", [({"growth": -0.1}, "must not be negative"),
                                               ({"window": 0}, "must hold a message"),
                                               ({"quantile": 1.0}, r"in \[0, 1\)")])
def test_bad_corrector_settings_are_refused(settings, problem):
    with pytest.raises(ValueError, match=problem):
        StampCorrector(**settings)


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
        "judges sensor age on this computer's clock from the offset it learned, but synchronise the robot's "
        "clock with this computer's (e.g. chrony)")
    assert "2.0 s ahead of this computer's clock" in describe_skew("/tb09/odom", -2.0, 10)


@pytest.mark.parametrize("threshold, messages, problem", [(0.0, 3, "threshold must be positive"),
                                                          (1.0, 0, "at least 1 message")])
def test_bad_settings_are_refused(threshold, messages, problem):
    with pytest.raises(ValueError, match=problem):
        ClockSkewMonitor(threshold_s=threshold, messages=messages)
