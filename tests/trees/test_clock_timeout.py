"""ClockTimeout: bounds a child on the injected clock, stopping it when time is up."""
import py_trees
import pytest

from bt_executor.behaviours.mission_behaviour import SetupError
from bt_executor.trees.clock_timeout import ClockTimeout
from scripted_robot import FakeClock

Status = py_trees.common.Status


class Counting(py_trees.behaviour.Behaviour):
    """Runs for ``ticks`` ticks, then succeeds; remembers how it was terminated."""

    def __init__(self, ticks):
        super().__init__(name="Work")
        self.ticks = ticks
        self.count = 0
        self.terminated = []

    def initialise(self):
        self.count = 0

    def update(self):
        self.count += 1
        return Status.SUCCESS if self.count >= self.ticks else Status.RUNNING

    def terminate(self, new_status):
        self.terminated.append(new_status)


def _timeout(child, clock, duration=1.0):
    decorator = ClockTimeout(name="Within 1 s", child=child, duration=duration)
    decorator.setup(clock=clock)
    return decorator


def test_a_child_finishing_in_time_passes_its_status_through():
    clock, child = FakeClock(), Counting(ticks=3)
    timeout = _timeout(child, clock)

    statuses = []
    for _ in range(3):
        clock.advance(0.25)
        timeout.tick_once()
        statuses.append((timeout.status, child.status))

    assert statuses == [(Status.RUNNING, Status.RUNNING)] * 2 + [(Status.SUCCESS, Status.SUCCESS)]


def test_a_child_running_past_the_duration_is_stopped_and_fails_with_the_reason():
    clock, child = FakeClock(), Counting(ticks=100)
    timeout = _timeout(child, clock)
    blackboard = py_trees.blackboard.Client(name="reader")
    blackboard.register_key(key="/mission/last_failure", access=py_trees.common.Access.READ)

    statuses = []
    for _ in range(5):
        clock.advance(0.3)
        timeout.tick_once()
        statuses.append((timeout.status, child.status))

    # Started at 0.3 s: still running at 1.2 s, timed out at 1.5 s.
    assert statuses[:4] == [(Status.RUNNING, Status.RUNNING)] * 4
    assert statuses[4] == (Status.FAILURE, Status.INVALID)
    assert child.terminated == [Status.INVALID]
    assert blackboard.get("/mission/last_failure") == "Within 1 s: timed out after 1 s"


def test_the_clock_is_required_and_the_duration_positive():
    with pytest.raises(ValueError, match="duration must be positive"):
        ClockTimeout(name="Never", child=Counting(1), duration=0.0)
    with pytest.raises(SetupError, match=r"needs setup\(clock=...\)"):
        ClockTimeout(name="Soon", child=Counting(1), duration=1.0).setup()
