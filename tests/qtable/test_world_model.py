"""The world model follows the course's numbering and validity rules."""
import numpy as np
import pytest

from bt_executor.qtable import world_model as wm


def test_state_numbering_has_pink_varying_fastest():
    assert wm.state_index((1, 0, 0)) == 1
    assert wm.state_index((0, 1, 0)) == 4
    assert wm.state_index((0, 0, 1)) == 16
    assert all(wm.state_index(wm.state_positions(s)) == s for s in range(64))


def test_action_numbering_is_three_colour_plus_tag_minus_one():
    assert wm.action_of(0) == (0, 1)
    assert wm.action_of(5) == (1, 3)
    assert wm.action_index("blue", 2) == 7


def test_action_matrix_has_the_course_counts():
    matrix = wm.build_action_matrix()
    valid_per_row = (matrix >= 0).sum(axis=1)
    assert valid_per_row.sum() == 63
    assert valid_per_row[0] == 9
    assert matrix[0][12] == 5  # green to tag 3
    placed = [sum(p != 0 for p in wm.state_positions(s)) for s in range(64)]
    consistent = [wm.is_consistent(wm.state_positions(s)) for s in range(64)]
    for s in range(64):
        expected = {0: 9, 1: 4, 2: 1, 3: 0}[placed[s]] if consistent[s] else 0
        assert valid_per_row[s] == expected, f"state {wm.state_positions(s)}"
    assert sum(1 for s in range(64) if placed[s] == 3 and consistent[s]) == 6


def test_an_action_moves_exactly_one_object_from_origin_to_a_free_tag():
    matrix = wm.build_action_matrix()
    for s, s_next in zip(*np.nonzero(matrix >= 0)):
        before, after = wm.state_positions(s), wm.state_positions(s_next)
        moved = [i for i in range(3) if before[i] != after[i]]
        colour, tag = wm.action_of(matrix[s, s_next])
        assert moved == [colour]
        assert before[colour] == 0 and after[colour] == tag and tag not in before


@pytest.mark.parametrize("bad", [(4, 0, 0), (0, -1, 0)])
def test_positions_outside_origin_and_tags_are_rejected(bad):
    with pytest.raises(ValueError, match="not 0"):
        wm.state_index(bad)


def test_unknown_colour_names_the_known_ones():
    with pytest.raises(ValueError, match="pink, green, blue"):
        wm.colour_index("red")
