"""The whole mission as one tree: data gathering, the safety guard, and one subtree
per planned action, chosen each time by the Q-matrix from the observed state.

::

    Mission (at most N s)                       ClockTimeout
    └── Tube mission                            Sequence
        ├── Gather data                         sensors, perception, the camera's memory
        ├── Sensors alive?                      fails the mission on a lost sensor
        ├── Mission state from the plan
        └── Safety first                        Selector
            ├── Safety guard                    Hazard? -> Stop safely
            └── Until every tube is placed      Selector
                ├── All tubes seen at their tags?
                └── Keep going                  SuccessIsRunning
                    └── Run the next planned action   Selector over the action subtrees

``create_root()`` takes no arguments, so ``py-trees-render
bt_executor.trees.mission_tree.create_root`` draws the default mission.
"""
from __future__ import annotations

import py_trees

from bt_executor.behaviours.ask_operator import OperatorNotAborted
from bt_executor.behaviours.data_gathering import (
    DetectObjects, ObserveWorld, RememberFloorObstacles, SensorsToBlackboard,
)
from bt_executor.behaviours.mission_steps import IsMissionComplete, IsNextAction, NoSubtreeFor, StartMission
from bt_executor.behaviours.safety import SafeStop, SafetyHazard, SensorsAlive
from bt_executor.mission.mission_state import describe_action
from bt_executor.mission.parameters import Parameters, load_parameters
from bt_executor.qtable.planner import PlannedAction
from bt_executor.qtable.policy import Action, Policy
from bt_executor.qtable.training import train_offline
from bt_executor.qtable.world_model import Positions
from bt_executor.trees.action_subtree import create_action_subtree
from bt_executor.trees.clock_timeout import ClockTimeout


def create_data_gathering(parameters: Parameters) -> py_trees.behaviour.Behaviour:
    """The first branch of every tick: sensors to the blackboard, perception on each
    new frame, the camera's memory of the world, and what is in the way below the lidar."""
    return py_trees.composites.Sequence(name="Gather data", memory=False, children=[
        SensorsToBlackboard(name="Sensors to blackboard", parameters=parameters),
        DetectObjects(name="Detect tubes and tags", parameters=parameters),
        ObserveWorld(name="Remember what is seen", parameters=parameters),
        RememberFloorObstacles(name="Remember what is in the way below the lidar", parameters=parameters),
    ])


def create_safety_guard(parameters: Parameters) -> py_trees.behaviour.Behaviour:
    """Stops the robot while there is a hazard (higher priority than the mission)."""
    return py_trees.composites.Sequence(name="Safety guard", memory=False, children=[
        SafetyHazard(name="Hazard?", parameters=parameters),
        SafeStop(name="Stop safely", parameters=parameters),
    ])


def create_mission_tree(parameters: Parameters, policy: Policy,
                        steps: list[PlannedAction] | None = None,
                        start: Positions = (0, 0, 0)) -> py_trees.behaviour.Behaviour:
    """Builds the mission tree for the plan of ``policy`` from ``start``.

    Args:
        parameters: the mission's parameters.
        policy: the trained Q-matrix and its task model (also used to re-plan).
        steps: the plan to expand; ``None`` for ``policy.plan(start)``.
        start: the believed starting positions.

    Returns:
        The root. Set it up with ``setup(robot=..., clock=...)`` (e.g. through
        ``py_trees.trees.BehaviourTree.setup``) before ticking.

    Raises:
        PlanError: the policy gives no plan from ``start``.
    """
    steps = policy.plan(start) if steps is None else steps
    actions: tuple[Action, ...] = tuple((step.colour, step.tag) for step in steps)
    choose = py_trees.composites.Selector(name="Run the next planned action", memory=False, children=[
        *(py_trees.composites.Sequence(name=f"When {describe_action(action)} is next", memory=False, children=[
            IsNextAction(name=f"Is {describe_action(action)} next?", action=action),
            create_action_subtree(parameters, policy, action),
        ]) for action in actions),
        NoSubtreeFor(name="No subtree for the re-planned action", actions=actions),
    ])
    mission = py_trees.composites.Selector(name="Until every tube is placed", memory=False, children=[
        IsMissionComplete(name="All tubes seen at their tags?"),
        py_trees.decorators.SuccessIsRunning(name="Keep going", child=choose),
    ])
    timeout = parameters.mission.timeouts.mission_s
    return ClockTimeout(name=f"Mission (at most {timeout:.0f} s)", duration=timeout, child=py_trees.composites.Sequence(
        name="Tube mission", memory=False, children=[
            create_data_gathering(parameters),
            SensorsAlive(name="Sensors alive?", parameters=parameters),
            # Only an operator can abort; without one the tree is as it always was.
            *([OperatorNotAborted(name="Not aborted by the operator?")] if parameters.mission.operator == "ask" else []),
            StartMission(name="Mission state from the plan", policy=policy, start=start),
            py_trees.composites.Selector(name="Safety first", memory=False, children=[
                create_safety_guard(parameters),
                mission,
            ]),
        ]))


def create_root() -> py_trees.behaviour.Behaviour:
    """The default mission tree (for ``py-trees-render``): shipped parameters and a
    Q-matrix trained offline against the course's reward rule."""
    return create_mission_tree(load_parameters(), Policy(train_offline().q))
