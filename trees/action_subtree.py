"""Subtree factories for one planned action, "move the pink tube to tag 3".

An action expands into: announce it; get the tube (find, approach, grasp, verify,
carry); deliver it while still holding it (find the tag, approach, set down); check
the placement and re-plan. Each part skips itself when the mission state says it is
done, so after a safety stop the tree picks up where it left off. Each part has its
own timeout and escalating recoveries; names read as what the robot does.

Each factory's subtree is a py_trees blackbox, so a picture can draw it as one box:
an action at ``BIG_PICTURE``, fetch and deliver at ``COMPONENT``, find and grasp at
``DETAIL``. A blackbox's name starts with what it does (Fetch, Deliver, Find, Grasp),
which ``trees.rendering`` names its picture by. The factories' docstrings draw their
subtrees; ``render_tree --level subtrees`` draws each as dot (and svg, png with
Graphviz), ``py-trees-render bt_executor.trees.mission_tree.create_root`` the whole.
"""
from __future__ import annotations

from typing import Optional

import py_trees

from bt_executor.behaviours.approach_target import ApproachTarget
from bt_executor.behaviours.arm_motion import MoveArmToPose
from bt_executor.behaviours.drive_straight import DriveStraight
from bt_executor.behaviours.face_remembered import FaceWhereSeen
from bt_executor.behaviours.grasp_checks import (
    HoldGrasp, IsGripping, IsNotFallen, NoteGraspView, RecordCarrying, ReleaseTube, StillHolding, VerifyGrasp,
)
from bt_executor.behaviours.gripper_command import CommandGripper, IsGripperOpen
from bt_executor.behaviours.line_up import LineUpWithTag
from bt_executor.behaviours.look_around import LookAround
from bt_executor.behaviours.mission_steps import (
    AbandonAction, AnnounceAction, CheckWorldAndReplan, HasTubeFor, IsActionDone, IsCarrying, IsReleasedAt, IsSeenAtTag,
)
from bt_executor.behaviours.search_spot import MoveToSearchSpot
from bt_executor.behaviours.turn_in_place import TurnInPlace
from bt_executor.behaviours.vantage_point import MoveToVantagePoint
from bt_executor.behaviours.verify_placement import VerifyPlacement
from bt_executor.mission.detections import Target, TagTarget, TubeTarget
from bt_executor.mission.mission_state import describe_action
from bt_executor.mission.parameters import Parameters
from bt_executor.qtable.policy import Action, Policy
from bt_executor.qtable.world_model import TAGS, colour_index
from bt_executor.trees.clock_timeout import ClockTimeout
from bt_executor.trees.operator_asks import OperatorAsks, asked_before_giving_up, stood_up_or
from bt_executor.trees.recovery import EscalatingRecovery

Behaviour = py_trees.behaviour.Behaviour
BlackBoxLevel = py_trees.common.BlackBoxLevel


def _blackbox(subtree: Behaviour, level: BlackBoxLevel) -> Behaviour:
    """Marks ``subtree`` as a py_trees blackbox: a picture drawn at a coarser
    visibility shows it as one box (see ``trees.rendering``)."""
    subtree.blackbox_level = level
    return subtree


def _sequence(name: str, children: list[Behaviour], memory: bool = True) -> py_trees.composites.Sequence:
    return py_trees.composites.Sequence(name=name, memory=memory, children=children)


def _selector(name: str, children: list[Behaviour], memory: bool = True) -> py_trees.composites.Selector:
    # With memory by default: "skip if done, else do it to the end" must not re-ask
    # "done?" mid-way, or a step that changes the answer would interrupt itself.
    return py_trees.composites.Selector(name=name, memory=memory, children=children)


def create_back_up_and_turn(parameters: Parameters, name: str = "Back up and turn",
                            first: tuple[Behaviour, ...] = ()) -> Behaviour:
    """Backs up (if there is room behind) and turns away: a recovery.

    Args:
        parameters: the mission's parameters.
        name: the recovery's name.
        first: steps to take before backing up.
    """
    recovery = parameters.mission.recovery
    return _sequence(name, [
        *first,
        DriveStraight(name="Back up", parameters=parameters, distance=-recovery.back_up_distance,
                      speed=recovery.back_up_speed, clearance=recovery.rear_clearance),
        TurnInPlace(name="Turn away", parameters=parameters, angle=recovery.turn_angle),
    ])


def create_find_subtree(parameters: Parameters, target: Target) -> Behaviour:
    """Looks around for ``target``; escalates to a new vantage point, backing up and
    turning, another vantage point, then a systematic search of the arena, before
    giving up.

    ::

        Find tag 3                              EscalatingRecovery
        ├── Look around at most N s             ClockTimeout
        │   └── Look around for tag 3
        ├── Move to a new vantage point
        ├── Back up and turn                    Sequence: Back up, Turn away
        ├── Move to another vantage point
        └── Search the arena                    (create_arena_search)
    """
    recoveries: list[Behaviour] = [
        MoveToVantagePoint(name="Move to a new vantage point", parameters=parameters),
        create_back_up_and_turn(parameters),
        MoveToVantagePoint(name="Move to another vantage point", parameters=parameters),
    ]
    if parameters.mission.search.arena_spots:
        recoveries.append(create_arena_search(parameters, target))
    return _blackbox(EscalatingRecovery(name=f"Find {target.describe()}", task=_look_around(parameters, target),
                                        recoveries=recoveries), BlackBoxLevel.DETAIL)


def create_arena_search(parameters: Parameters, target: Target) -> Behaviour:
    """A systematic search of the arena: up to ``search.arena_spots`` times, drives to
    the reachable spot farthest from every place looked from and looks around there;
    succeeds with ``target`` in view, fails once the arena is covered or the spots
    are spent.

    ::

        Search the arena                        Selector
        ├── Search from spot 1                  Sequence
        │   ├── Drive to search spot 1
        │   └── Look around at most N s         ClockTimeout
        │       └── Look around for tag 3
        └── ...  Search from spot N
    """
    return _selector("Search the arena", [
        _sequence(f"Search from spot {index}", [
            MoveToSearchSpot(name=f"Drive to search spot {index}", parameters=parameters),
            _look_around(parameters, target),
        ]) for index in range(1, parameters.mission.search.arena_spots + 1)
    ])


def _look_around(parameters: Parameters, target: Target) -> Behaviour:
    timeout = parameters.mission.timeouts.look_around_s
    return ClockTimeout(name=f"Look around at most {timeout:.0f} s", duration=timeout, child=LookAround(
        name=f"Look around for {target.describe()}", parameters=parameters, target=target))


def _approach(parameters: Parameters, target: Target, name: str) -> Behaviour:
    approach = parameters.mission.approach_tube if isinstance(target, TubeTarget) else parameters.mission.approach_tag
    timeout = parameters.mission.timeouts.approach_s
    return ClockTimeout(name=f"{name} within {timeout:.0f} s", duration=timeout, child=ApproachTarget(
        name=name, parameters=parameters, target=target, approach=approach))


def create_grasp_subtree(parameters: Parameters, colour: str, then: Optional[Target] = None) -> Behaviour:
    """Opens, reaches down, closes, lifts the tube just off the floor, checks the grasp
    and holds it there until it is sure, meanwhile turning towards where ``then``
    (the tag it goes to) was seen if the low arm's sweep is clear; re-grasps once
    (open, stow the arm, re-centre) before giving up.

    ::

        Grasp the pink tube                     EscalatingRecovery
        ├── Grasp within N s                    ClockTimeout
        │   └── Open, reach, close and lift     Sequence
        │       ├── Open the gripper, Arm to pre-grasp, Arm down to grasp
        │       ├── Close the gripper, Note where the pink tube shows, Lift just off the floor
        │       ├── Check the pink tube is held
        │       └── Hold low, facing tag 3      Parallel: succeeds with the hold
        │           ├── Hold the pink tube low until the grasp is sure
        │           └── Face tag 3 where it was seen
        └── Re-grasp                            Sequence: open, stow, re-centre
    """
    timeout = parameters.mission.timeouts.grasp_s
    hold: Behaviour = HoldGrasp(name=f"Hold the {colour} tube low until the grasp is sure", parameters=parameters,
                                colour=colour)
    if then is not None:
        # The turn only saves the search after the lift its turn: it never outlasts
        # the hold, and a slip during it ends both.
        hold = py_trees.composites.Parallel(
            name=f"Hold low, facing {then.describe()}",
            policy=py_trees.common.ParallelPolicy.SuccessOnSelected(children=[hold], synchronise=True),
            children=[hold, FaceWhereSeen(name=f"Face {then.describe()} where it was seen", parameters=parameters,
                                          target=then)])
    grasp = _sequence("Open, reach, close and lift", [
        CommandGripper(name="Open the gripper", parameters=parameters, goal="open"),
        MoveArmToPose(name="Arm to pre-grasp", parameters=parameters, pose="pre_grasp"),
        MoveArmToPose(name="Arm down to grasp", parameters=parameters, pose="grasp"),
        CommandGripper(name="Close the gripper", parameters=parameters, goal="close"),
        NoteGraspView(name=f"Note where the {colour} tube shows", parameters=parameters, colour=colour),
        MoveArmToPose(name="Lift just off the floor", parameters=parameters, pose="low_lift"),
        VerifyGrasp(name=f"Check the {colour} tube is held", parameters=parameters, colour=colour),
        hold,
    ])
    # A tube that slipped out stands just beyond the open fingertips, level with them:
    # re-centring with the arm down would sweep the fingers into it as the base turns,
    # so the arm goes up to stow first (the grasp comes down to pre-grasp again).
    regrasp = _sequence("Re-grasp", [
        CommandGripper(name="Open the gripper", parameters=parameters, goal="open"),
        MoveArmToPose(name="Stow the arm", parameters=parameters, pose="stow"),
        ApproachTarget(name=f"Re-centre on the {colour} tube", parameters=parameters,
                       target=TubeTarget(colour), approach=parameters.mission.approach_tube),
    ])
    return _blackbox(EscalatingRecovery(name=f"Grasp the {colour} tube", task=ClockTimeout(
        name=f"Grasp within {timeout:.0f} s", child=grasp, duration=timeout), recoveries=[regrasp]),
        BlackBoxLevel.DETAIL)


def create_fetch_subtree(parameters: Parameters, colour: str, asks: Optional[OperatorAsks] = None,
                         then: Optional[Target] = None) -> Behaviour:
    """Finds, approaches, grasps and lifts the ``colour`` tube into the carry pose;
    escalates (each time with the gripper emptied and the arm stowed first): re-search,
    back up and turn, a new vantage point, then gives up.

    ::

        Fetch the pink tube                     EscalatingRecovery
        ├── Find, reach and pick up the pink tube       Sequence
        │   ├── Grip the pink tube                      Selector
        │   │   ├── Already gripping the pink tube      Sequence: gripping already?, hold the rest
        │   │   └── Find, reach and grasp the pink tube Sequence
        │   │       ├── The pink tube not seen fallen over?, Stow the arm
        │   │       ├── Find the pink tube              (create_find_subtree)
        │   │       ├── Approach the pink tube within N s
        │   │       └── Grasp the pink tube             (create_grasp_subtree)
        │   ├── Arm to carry
        │   └── Carry the pink tube
        ├── Re-search                           open the gripper, stow
        ├── Back up and turn                    open, stow, back up, turn away
        └── Move to a new vantage point         open, stow, drive there

    With ``asks`` (``operator: ask``) a tube seen fallen asks a person to stand it up
    first (``trees.operator_asks``). With ``then`` (the tag it goes to), the grasp's
    low hold turns towards it (``create_grasp_subtree``).
    """
    target = TubeTarget(colour)
    task = _sequence(f"Find, reach and pick up the {colour} tube", [
        _selector(f"Grip the {colour} tube", [
            # A pick-up interrupted during the low hold (the safety guard stopped it,
            # say) holds low for what is left of it before the carry pose lifts the tube.
            _sequence(f"Already gripping the {colour} tube", [
                IsGripping(name=f"Gripping the {colour} tube already?", parameters=parameters, colour=colour),
                HoldGrasp(name=f"Hold the {colour} tube low for the rest of the hold", parameters=parameters,
                          colour=colour),
            ]),
            _sequence(f"Find, reach and grasp the {colour} tube", [
                stood_up_or(asks, IsNotFallen(name=f"The {colour} tube not seen fallen over?",
                                              parameters=parameters, colour=colour, unconfirmed=asks is not None)),
                MoveArmToPose(name="Stow the arm", parameters=parameters, pose="stow"),
                create_find_subtree(parameters, target),
                _approach(parameters, target, f"Approach the {colour} tube"),
                create_grasp_subtree(parameters, colour, then),
            ]),
        ]),
        MoveArmToPose(name="Arm to carry", parameters=parameters, pose=parameters.mission.arm.carry_pose),
        RecordCarrying(name=f"Carry the {colour} tube", parameters=parameters, colour=colour),
    ])
    # A failed grasp leaves the arm reaching out low: each recovery first empties the
    # gripper and stows the arm, or turning would sweep it through nearby tubes.
    return _blackbox(EscalatingRecovery(name=f"Fetch the {colour} tube", task=task, recoveries=[
        _sequence("Re-search", _empty_and_stow(parameters)),
        create_back_up_and_turn(parameters, first=_empty_and_stow(parameters)),
        _sequence("Move to a new vantage point", [
            *_empty_and_stow(parameters),
            MoveToVantagePoint(name="Drive to a new vantage point", parameters=parameters),
        ]),
    ]), BlackBoxLevel.COMPONENT)


def _empty_and_stow(parameters: Parameters) -> tuple[Behaviour, ...]:
    return (
        CommandGripper(name="Open the gripper", parameters=parameters, goal="open"),
        MoveArmToPose(name="Stow the arm", parameters=parameters, pose="stow"),
    )


def create_deliver_subtree(parameters: Parameters, colour: str, tag: int) -> Behaviour:
    """Finds and approaches tag ``tag`` and sets the tube down in front of it, for as
    long as the gripper still holds the tube; escalates: back up and turn, a new
    vantage point, then gives up.

    ::

        Deliver while holding the pink tube     Sequence
        ├── Still holding the pink tube?
        └── Deliver the pink tube to tag 3      EscalatingRecovery
            ├── Carry the pink tube to tag 3    Sequence
            │   ├── Find tag 3                  (create_find_subtree)
            │   ├── Line up in front of tag 3
            │   ├── Approach tag 3 within N s
            │   └── Set down within N s         arm to place, release, lift clear
            ├── Back up and turn
            └── Move to a new vantage point
    """
    timeout = parameters.mission.timeouts.place_s
    target = TagTarget(tag)
    task = _sequence(f"Carry the {colour} tube to tag {tag}", [
        create_find_subtree(parameters, target),
        LineUpWithTag(name=f"Line up in front of tag {tag}", parameters=parameters, tag_id=tag),
        _approach(parameters, target, f"Approach tag {tag}"),
        ClockTimeout(name=f"Set down within {timeout:.0f} s", duration=timeout, child=_sequence(
            f"Set the {colour} tube down", [
                MoveArmToPose(name="Arm to place", parameters=parameters, pose="place"),
                ReleaseTube(name=f"Release the {colour} tube", parameters=parameters, colour=colour, tag=tag),
                MoveArmToPose(name="Lift the arm clear", parameters=parameters, pose="lift"),
            ])),
    ])
    deliver = EscalatingRecovery(name=f"Deliver the {colour} tube to tag {tag}", task=task, recoveries=[
        create_back_up_and_turn(parameters),
        MoveToVantagePoint(name="Move to a new vantage point", parameters=parameters),
    ])
    return _blackbox(_sequence(f"Deliver while holding the {colour} tube", memory=False, children=[
        StillHolding(name=f"Still holding the {colour} tube?", parameters=parameters, colour=colour),
        deliver,
    ]), BlackBoxLevel.COMPONENT)


def create_check_subtree(parameters: Parameters, policy: Policy, action: Action) -> Behaviour:
    """Backs away from the tag, stows the arm, looks for the tube at the tag, then
    compares the world with the plan and re-plans.

    ::

        Check the pink tube at tag 3            Sequence
        ├── Back away as far as there is room   FailureIsSuccess
        │   └── Back away from tag 3
        ├── Stow the arm
        ├── Look, whatever is seen              FailureIsSuccess
        │   └── See the pink tube at tag 3
        └── Compare the world with the plan and re-plan
    """
    colour, tag = action
    place = parameters.mission.place
    return _sequence(f"Check the {colour} tube at tag {tag}", [
        py_trees.decorators.FailureIsSuccess(name="Back away as far as there is room", child=DriveStraight(
            name=f"Back away from tag {tag}", parameters=parameters, distance=-place.back_away_distance,
            speed=place.back_away_speed, clearance=parameters.mission.recovery.rear_clearance)),
        MoveArmToPose(name="Stow the arm", parameters=parameters, pose="stow"),
        py_trees.decorators.FailureIsSuccess(name="Look, whatever is seen", child=VerifyPlacement(
            name=f"See the {colour} tube at tag {tag}", parameters=parameters, colour=colour, tag=tag)),
        CheckWorldAndReplan(name="Compare the world with the plan and re-plan", policy=policy,
                            finished_action=action),
    ])


def create_set_down_subtree(parameters: Parameters, colour: str) -> Behaviour:
    """Sets down what the gripper holds where the robot stands, before an action is
    given up on: the ``colour`` tube it carries, or a tube the gripper closed on that
    the camera never saw in it; nothing when it carries nothing and the gripper is open.

    ::

        Set the pink tube down if carrying it   Selector
        ├── Not carrying the pink tube, the gripper open?
        └── Set the pink tube down here         arm to place, open, stow
    """
    # Opened in the carry pose the gripper would drop the tube from half a metre and it
    # would fall over. A tube the camera never saw in the fingers is set down too
    # (randomized seed 3726: green, grasped but twice "not seen in the gripper", was
    # given up on and carried off unknowingly, then dropped at the next tube's grasp).
    return _selector(f"Set the {colour} tube down if carrying it", [
        _sequence(f"Not carrying the {colour} tube, the gripper open?", [
            py_trees.decorators.Inverter(name=f"Not carrying the {colour} tube?",
                                         child=IsCarrying(name=f"Carrying the {colour} tube?", colour=colour)),
            IsGripperOpen(name="The gripper open?", parameters=parameters),
        ]),
        _sequence(f"Set the {colour} tube down here", [
            MoveArmToPose(name="Arm to place", parameters=parameters, pose="place"),
            CommandGripper(name="Open the gripper", parameters=parameters, goal="open"),
            MoveArmToPose(name="Stow the arm", parameters=parameters, pose="stow"),
        ]),
    ])


def create_action_subtree(parameters: Parameters, policy: Policy, action: Action) -> Behaviour:
    """The whole of one action, ``(colour, tag)``: skipped when already done, bounded
    by the per-action timeout, started over (gripper opened, arm stowed) once when a
    part gives up, e.g. after the tube slipped out in transport, and given up on
    (what the gripper holds set down first, ``create_set_down_subtree``) when it fails
    again.

    ::

        pink to tag 3                           Selector
        ├── The pink tube seen at tag 3?
        ├── pink to tag 3 within N s            ClockTimeout
        │   └── Put the pink tube at tag 3      EscalatingRecovery
        │       ├── Move the pink tube to tag 3 Sequence
        │       │   ├── Announce pink to tag 3
        │       │   ├── Have the pink tube      carrying or placed? at the tag? Fetch
        │       │   ├── The pink tube released at tag 3     released? Deliver
        │       │   └── Check the pink tube at tag 3
        │       └── Start the action over       empty the gripper, stow the arm
        └── Give up on pink to tag 3            set down what the gripper holds, go on

    Args:
        parameters: the mission's parameters.
        policy: the trained Q-matrix and its task model, for re-planning after the action.
        action: ``(colour, tag)``.

    Returns:
        The subtree's root, named e.g. ``"pink to tag 3"``.

    Raises:
        ValueError: for a colour other than pink, green, blue or a tag other than 1, 2, 3.
    """
    colour, tag = action
    colour_index(colour)
    if tag not in TAGS:
        raise ValueError(f"action {colour}->{tag}: tag {tag} is not one of {', '.join(map(str, TAGS))}")
    label = describe_action(action)
    timeout = parameters.mission.timeouts.action_s
    asks = OperatorAsks.for_action(parameters, policy, action)
    body = _sequence(f"Move the {colour} tube to tag {tag}", [
        AnnounceAction(name=f"Announce {label}", action=action,
                       max_starts=parameters.mission.recovery.max_action_starts),
        # Without memory: the camera may see the tube already at its tag while fetching it.
        _selector(f"Have the {colour} tube", memory=False, children=[
            HasTubeFor(name=f"Carrying or placed the {colour} tube?", action=action),
            IsSeenAtTag(name=f"The {colour} tube already at tag {tag}?", parameters=parameters, action=action),
            create_fetch_subtree(parameters, colour, asks, then=TagTarget(tag)),
        ]),
        _selector(f"The {colour} tube released at tag {tag}", [
            IsReleasedAt(name=f"Released at tag {tag}?", action=action),
            create_deliver_subtree(parameters, colour, tag),
        ]),
        create_check_subtree(parameters, policy, action),
    ])
    start_over = _sequence("Start the action over", [
        _selector("Empty the gripper unless carrying", [
            IsCarrying(name=f"Carrying the {colour} tube?", colour=colour),
            CommandGripper(name="Open the gripper", parameters=parameters, goal="open"),
        ]),
        MoveArmToPose(name="Stow the arm", parameters=parameters, pose="stow"),
    ])
    return _blackbox(_selector(label, [
        IsActionDone(name=f"The {colour} tube seen at tag {tag}?", action=action),
        ClockTimeout(name=f"{label} within {timeout:.0f} s", duration=timeout, child=asked_before_giving_up(
            asks, EscalatingRecovery(name=f"Put the {colour} tube at tag {tag}", task=body, recoveries=[start_over]),
            f"Ask for help with the {colour} tube")),
        _sequence(f"Give up on {label}", [
            py_trees.decorators.FailureIsSuccess(name="Whether or not it can be set down",
                                                 child=create_set_down_subtree(parameters, colour)),
            AbandonAction(name=f"Give up on {label}, go on with the rest", policy=policy, action=action),
        ]),
    ]), BlackBoxLevel.BIG_PICTURE)
