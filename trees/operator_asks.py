"""Where the tree asks a person instead of giving up (``operator: ask`` in mission.yaml).

A tube lying fallen is asked about at once, before the fetch tries to reach it (no
recovery of the tree stands a tube up; ``done`` lets the fetch go on). The other
give-ups a person fixes in seconds are asked about only where the tree gives up
today, once the action's own recoveries (the fetch's, then starting the action over)
are spent: a tube not found or lost sight of, slipping from the gripper, or seen
lying. ``AskBeforeGivingUp`` reads the give-up's reason: one a person can fix opens a
request (``done`` tries the action again); any other gives up exactly as without an
operator. (Asking earlier, at the fetch's give-up, cost the shipped faults' seeds 0,
1, 3 and 4 their success: the action's start-over fixes those, a skip did not.) ``skip`` and ``abort``
end the wait from above (``behaviours.ask_operator``). With ``operator: none`` none
of these nodes is built.
"""
from __future__ import annotations

import typing
from dataclasses import dataclass
from typing import Any, Optional

import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.behaviours.ask_operator import AskOperator
from bt_executor.behaviours.mission_behaviour import Clock, required_setup
from bt_executor.mission.mission_state import RecoveryRecord
from bt_executor.mission.parameters import Parameters
from bt_executor.qtable.policy import Action, Policy

Behaviour = py_trees.behaviour.Behaviour
_RUNNING = py_trees.common.Status.RUNNING
_SUCCESS = py_trees.common.Status.SUCCESS
_FAILURE = py_trees.common.Status.FAILURE
_INVALID = py_trees.common.Status.INVALID

# Words of a give-up's reason (the behaviours' failure messages) and what a person is
# asked about then; the first match counts.
GIVE_UP_KINDS = (
    ("cannot be grasped", "fallen"),
    ("slipped from the gripper", "slipping"),
    ("not seen in a full turn", "not_found"),
    ("lost sight of", "not_found"),
)


def give_up_kind(reason: str) -> Optional[str]:
    """What a person is asked about for a give-up with ``reason``, or ``None`` for one no person fixes."""
    return next((kind for words, kind in GIVE_UP_KINDS if words in reason), None)


class AskBeforeGivingUp(py_trees.composites.Composite):
    """Its task; when the task gives up for a reason a person can fix, the ask (set to
    that kind, recorded as a recovery with the reason), then the task again after
    ``done``. Any other give-up, and an ask that fails, fail it with the task's reason.

    Args:
        name: the node's name.
        task: the subtree that may give up.
        ask: the leaf that asks.
    """

    def __init__(self, name: str, task: Behaviour, ask: AskOperator) -> None:
        super().__init__(name=name, children=[task, ask])
        self.clock: Clock | None = None
        self.blackboard = self.attach_blackboard_client(name=name)
        self.blackboard.register_key(key=keys.RECOVERIES, access=py_trees.common.Access.WRITE)
        self.blackboard.register_key(key=keys.LAST_FAILURE, access=py_trees.common.Access.READ)

    def setup(self, **kwargs: Any) -> None:
        """Takes ``clock`` (for the time of each ask).

        Raises:
            SetupError: no clock given.
        """
        self.clock = required_setup(kwargs, "clock", f"'{self.name}'")

    def tick(self) -> typing.Iterator[Behaviour]:
        """Ticks the task or the ask, and moves between them."""
        task, ask = self.children
        if self.status != _RUNNING:
            self.current_child = task
            self.initialise()
        child = self.current_child
        for node in child.tick():
            yield node
        if child.status == _RUNNING:
            self.status = _RUNNING
        elif child is task and child.status == _FAILURE:
            reason = keys.read_or_none(self.blackboard, keys.LAST_FAILURE) or f"{task.name} failed"
            kind = give_up_kind(reason)
            if kind is None:
                self.stop(_FAILURE)
            else:
                ask.kind = kind
                recoveries = keys.read_or_none(self.blackboard, keys.RECOVERIES) or ()
                self.blackboard.set(keys.RECOVERIES, (*recoveries, RecoveryRecord(ask.name, self.name, self.clock(),
                                                                                  reason)), overwrite=True)
                self.current_child = ask
                self.status = _RUNNING
        elif child is ask and child.status == _SUCCESS:
            self.current_child = task
            self.status = _RUNNING
        else:
            self.stop(child.status)
        self.feedback_message = self.current_child.feedback_message if self.current_child else ""
        yield self

    def stop(self, new_status: py_trees.common.Status = _INVALID) -> None:
        """Stops a child still running (on an interrupt or when done)."""
        for child in self.children:
            if child.status == _RUNNING:
                child.stop(_INVALID)
        super().stop(new_status)


@dataclass(frozen=True)
class OperatorAsks:
    """What an action's asks are built with.

    Args:
        parameters: the mission's parameters.
        policy: the trained Q-matrix, for the next action after ``skip``.
        action: ``(colour, tag)``.
    """

    parameters: Parameters
    policy: Policy
    action: Action

    @classmethod
    def for_action(cls, parameters: Parameters, policy: Policy, action: Action) -> Optional[OperatorAsks]:
        """The asks of ``action``, or ``None`` with ``operator: none``."""
        return cls(parameters, policy, action) if parameters.mission.operator == "ask" else None

    def ask(self, kind: str, name: str) -> AskOperator:
        """The leaf that asks about ``kind``."""
        return AskOperator(name=name, parameters=self.parameters, policy=self.policy, action=self.action, kind=kind)

    def or_stood_up(self, check: Behaviour) -> Behaviour:
        """``check`` (the tube not seen fallen), else ask for it to be stood up."""
        colour = self.action[0]
        return py_trees.composites.Selector(name=f"The {colour} tube standing, or stood up by the operator",
                                            memory=True, children=[
                                                check, self.ask("fallen", f"Ask to stand the {colour} tube up")])

    def before_giving_up(self, task: Behaviour, name: str) -> Behaviour:
        """``task``, asking a person before it gives up for a reason they can fix."""
        return AskBeforeGivingUp(name=f"{task.name}, or ask", task=task, ask=self.ask("not_found", name))


def stood_up_or(asks: Optional[OperatorAsks], check: Behaviour) -> Behaviour:
    """``asks.or_stood_up(check)``, or ``check`` itself without an operator."""
    return check if asks is None else asks.or_stood_up(check)


def asked_before_giving_up(asks: Optional[OperatorAsks], task: Behaviour, name: str) -> Behaviour:
    """``asks.before_giving_up(task, name)``, or ``task`` itself without an operator."""
    return task if asks is None else asks.before_giving_up(task, name)
