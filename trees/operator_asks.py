"""Where the tree asks a person instead of giving up (``operator: ask`` in mission.yaml).

Four give-ups are a person's seconds of work: a tube lying fallen (asked at once,
before the fetch tries to reach it; ``done`` lets the fetch go on), a tube the whole
search did not find and a grasp that failed again after the re-grasp (each asked once
its own escalation is spent, as one more recovery: ``done`` tries the search or the
grasp again), and a tube that slipped out again after its action started over (the
action's last recovery; ``done`` starts the action once more, within
``recovery.max_action_starts``; after any other failure it does not ask, and the action
is tried once more anyway, as ``EscalatingRecovery`` does after a failed recovery).
``skip`` and ``abort`` end the wait from above (``behaviours.ask_operator``).
With ``operator: none`` none of these nodes is built.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import py_trees

from bt_executor.behaviours.ask_operator import AskOperator
from bt_executor.mission.parameters import Parameters
from bt_executor.qtable.policy import Action, Policy
from bt_executor.trees.recovery import EscalatingRecovery

Behaviour = py_trees.behaviour.Behaviour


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

    def ask(self, kind: str, name: str, only_after: Optional[str] = None) -> AskOperator:
        """The leaf that asks about ``kind`` (only after a failure saying ``only_after``, if given)."""
        return AskOperator(name=name, parameters=self.parameters, policy=self.policy, action=self.action, kind=kind,
                           only_after=only_after)

    def after_slipping_again(self) -> tuple[Behaviour, ...]:
        """The action's last recovery: ask, when the tube slipped out again after the
        action started over (in transport, from the carry height, it lands lying)."""
        colour = self.action[0]
        return (self.ask("slipping", f"Ask for the {colour} tube that keeps slipping",
                         only_after="slipped from the gripper"),)

    def or_stood_up(self, check: Behaviour) -> Behaviour:
        """``check`` (the tube not seen fallen), else ask for it to be stood up."""
        colour = self.action[0]
        return py_trees.composites.Selector(name=f"The {colour} tube standing, or stood up by the operator",
                                            memory=True, children=[
                                                check, self.ask("fallen", f"Ask to stand the {colour} tube up")])

    def then_ask(self, task: Behaviour, kind: str, name: str) -> Behaviour:
        """``task``, and once it gave up, the ask of ``kind`` and ``task`` once more."""
        return EscalatingRecovery(name=f"{task.name}, else ask", task=task, recoveries=[self.ask(kind, name)])


def stood_up_or(asks: Optional[OperatorAsks], check: Behaviour) -> Behaviour:
    """``asks.or_stood_up(check)``, or ``check`` itself without an operator."""
    return check if asks is None else asks.or_stood_up(check)


def asked_after(asks: Optional[OperatorAsks], task: Behaviour, kind: str, name: str) -> Behaviour:
    """``asks.then_ask(task, kind, name)``, or ``task`` itself without an operator."""
    return task if asks is None else asks.then_ask(task, kind, name)
