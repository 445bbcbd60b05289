"""The planned way round: straight at a target in the open, through the gap in what
fills the way, none when the target is walled in; the target's own points never block."""
import math

import numpy as np
import pytest

from bt_executor.mission.local_planner import PlanGrid, plan_heading

GRID = PlanGrid(cell=0.05, margin=0.8, body_radius=0.19, goal_radius=0.4, keep_radius=0.15)


def _line(start, end, spacing=0.02):
    count = int(math.hypot(end[0] - start[0], end[1] - start[1]) / spacing) + 1
    return np.column_stack((np.linspace(start[0], end[0], count), np.linspace(start[1], end[1], count)))


def test_in_the_open_the_way_leads_straight_at_the_target():
    heading = plan_heading(np.empty((0, 2)), (2.0, 0.5), GRID)

    assert heading == pytest.approx(math.atan2(0.5, 2.0), abs=0.15)


def test_the_targets_own_points_do_not_block_the_way_to_it():
    tube = np.array([[1.5 + 0.02 * math.cos(a), 0.02 * math.sin(a)] for a in np.linspace(0, 2 * math.pi, 12)])

    assert plan_heading(tube, (1.5, 0.0), GRID) == pytest.approx(0.0, abs=0.15)


@pytest.mark.parametrize("gap_side", [1.0, -1.0])
def test_the_way_goes_through_the_gap_in_what_fills_the_corridor(gap_side):
    # Seed 3731: two tubes and a board across the way to tag 1, wider than the detour may turn.
    # A barrier 0.8 m ahead from 1.0 m on the far side to 0.25 m on the gap's side;
    # the gap lies between its end and a wall 0.9 m to that side.
    barrier = _line((0.8, -gap_side * 1.0), (0.8, gap_side * 0.25))
    wall = _line((-0.5, gap_side * 0.9), (2.5, gap_side * 0.9))

    heading = plan_heading(np.vstack((barrier, wall)), (1.8, 0.0), GRID)

    assert heading is not None and gap_side * heading > 0.3


def test_a_target_walled_in_has_no_way():
    box = np.vstack([_line((1.0, -0.6), (1.0, 0.6)), _line((2.2, -0.6), (2.2, 0.6)),
                     _line((1.0, -0.6), (2.2, -0.6)), _line((1.0, 0.6), (2.2, 0.6))])

    assert plan_heading(box, (1.6, 0.0), GRID) is None
