"""EscalatingRecovery: task, then each recovery once in turn with the task retried after
each; gives up with the reason after the last; records every recovery used."""
import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.trees.recovery import EscalatingRecovery
from scripted_robot import FakeClock

Status = py_trees.common.Status


class Scripted(py_trees.behaviour.Behaviour):
    """Returns the next status of its script on each tick (the last one repeats)."""

    def __init__(self, name, script, reason=None):
        super().__init__(name=name)
        self.script = list(script)
        self.runs = 0
        self.reason = reason
        self.blackboard = self.attach_blackboard_client(name=name)
        self.blackboard.register_key(key=keys.LAST_FAILURE, access=py_trees.common.Access.WRITE)

    def initialise(self):
        self.runs += 1

    def update(self):
        status = self.script.pop(0) if len(self.script) > 1 else self.script[0]
        if status == Status.FAILURE and self.reason:
            self.blackboard.set(keys.LAST_FAILURE, f"{self.name}: {self.reason}")
        return status


def _node(task, recoveries, clock):
    node = EscalatingRecovery(name="Fetch", task=task, recoveries=recoveries)
    reader = py_trees.blackboard.Client(name="reader")
    for key in (keys.RECOVERIES, keys.LAST_FAILURE):
        reader.register_key(key=key, access=py_trees.common.Access.WRITE)
    reader.set(keys.RECOVERIES, ())
    reader.set(keys.LAST_FAILURE, None)
    py_trees.trees.setup(node, clock=clock)
    return node, reader


def _run(node, clock, ticks):
    trace = []
    for _ in range(ticks):
        clock.advance(1.0)
        node.tick_once()
        trace.append(node.status)
        if node.status != Status.RUNNING:
            break
    return trace


def test_a_task_that_succeeds_needs_no_recovery():
    clock = FakeClock()
    task = Scripted("Task", [Status.RUNNING, Status.SUCCESS])
    node, reader = _node(task, [Scripted("Back up", [Status.SUCCESS])], clock)

    assert _run(node, clock, 5) == [Status.RUNNING, Status.SUCCESS]
    assert reader.get(keys.RECOVERIES) == ()


def test_a_failure_runs_the_first_recovery_then_the_task_again():
    clock = FakeClock()
    task = Scripted("Task", [Status.FAILURE, Status.RUNNING, Status.SUCCESS], reason="lost it")
    back_up = Scripted("Back up", [Status.RUNNING, Status.SUCCESS])
    vantage = Scripted("Vantage", [Status.SUCCESS])
    node, reader = _node(task, [back_up, vantage], clock)

    trace = []
    for _ in range(6):
        clock.advance(1.0)
        node.tick_once()
        trace.append((node.status, task.status, back_up.status, vantage.status))
        if node.status != Status.RUNNING:
            break

    assert trace == [
        (Status.RUNNING, Status.FAILURE, Status.INVALID, Status.INVALID),
        (Status.RUNNING, Status.FAILURE, Status.RUNNING, Status.INVALID),
        (Status.RUNNING, Status.FAILURE, Status.SUCCESS, Status.INVALID),
        (Status.RUNNING, Status.RUNNING, Status.SUCCESS, Status.INVALID),
        (Status.SUCCESS, Status.SUCCESS, Status.SUCCESS, Status.INVALID),
    ]
    (record,) = reader.get(keys.RECOVERIES)
    assert (record.kind, record.step, record.time, record.cause) == ("Back up", "Fetch", 1.0, "Task: lost it")


def test_recoveries_escalate_and_the_node_gives_up_with_the_last_reason():
    clock = FakeClock()
    task = Scripted("Task", [Status.FAILURE], reason="not seen")
    recoveries = [Scripted("Back up", [Status.SUCCESS]), Scripted("Vantage", [Status.FAILURE])]
    node, reader = _node(task, recoveries, clock)

    trace = _run(node, clock, 10)

    assert trace[-1] == Status.FAILURE and len(trace) == 5
    assert task.runs == 3 and [r.runs for r in recoveries] == [1, 1]
    assert [record.kind for record in reader.get(keys.RECOVERIES)] == ["Back up", "Vantage"]
    assert reader.get(keys.LAST_FAILURE) == "Fetch: gave up after 3 attempts (Task: not seen)"


def test_an_interrupt_stops_whatever_runs():
    clock = FakeClock()
    task = Scripted("Task", [Status.FAILURE])
    back_up = Scripted("Back up", [Status.RUNNING])
    node, _reader = _node(task, [back_up], clock)
    _run(node, clock, 2)
    assert back_up.status == Status.RUNNING

    node.stop(Status.INVALID)

    assert (node.status, task.status, back_up.status) == (Status.INVALID,) * 3
