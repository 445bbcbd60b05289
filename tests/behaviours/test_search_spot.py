"""MoveToSearchSpot and the look-arounds it follows: each look-around notes where it
turned, and the arena search drives to the spot farthest from all of them."""
import math

import pytest

from bt_executor.behaviours.search_spot import MoveToSearchSpot
from bt_executor.behaviours.look_around import LookAround
from bt_executor.mission.detections import TubeTarget
from tick_harness import Harness, Status


def test_a_look_around_notes_where_it_turned(parameters):
    harness = Harness(LookAround(name="Look", parameters=parameters, target=TubeTarget("pink")), parameters)

    harness.tick()

    assert harness.looked_from == ((0.0, 0.0),)


def test_drives_away_from_where_it_looked_as_far_as_a_search_move_goes(parameters):
    search = parameters.mission.search
    harness = Harness(MoveToSearchSpot(name="Search spot", parameters=parameters), parameters)
    harness.robot.scene.wall_range = 3.0
    harness.looked_from = ((0.0, 0.0), (0.5, 0.0))

    harness.tick_until(lambda: False)

    pose = harness.robot.pose
    assert harness.subject.status == Status.SUCCESS
    assert math.hypot(pose.x, pose.y) == pytest.approx(search.arena_move, abs=0.05)
    assert pose.x < 0.0, "away from both places looked from"
