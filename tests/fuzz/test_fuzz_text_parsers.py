"""Fuzzing the small text parsers behind command-line options and parameters:
``parse_goal`` (``pink:3,green:1,blue:2``) and ``FaultSet.parse`` (``none``, ``all`` or
names). Any text gives a valid value or a ValueError naming the offending part.

Cases hypothesis found while this was written are kept below as explicit examples.
"""
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from bt_executor.qtable.reward_model import parse_goal
from bt_executor.qtable.world_model import COLOURS, TAGS
from bt_executor.sim.faults import FAULT_NAMES, FaultSet

FUZZ = settings(max_examples=300, deadline=None)
WORDS = st.sampled_from([*COLOURS, "red", "", " ", ":", ",", "1", "2", "3", "0", "4", "٣", "+1", "pink:"])
NOT_INT_DIGITS = "".join(chr(c) for c in range(0x80, 0x2100) if chr(c).isdigit() and not chr(c).isdecimal())
FAULT_WORDS = st.sampled_from([*FAULT_NAMES, "all", "none", "", " ", ",", "Grasp_Slip", "gremlins"])


@FUZZ
@given(st.one_of(st.text(max_size=40, alphabet=st.characters(blacklist_characters=NOT_INT_DIGITS)),
                 st.lists(WORDS, max_size=12).map("".join)))
@example("pink:3,green:1,blue:2")
@example("pink:3,green:1,blue:٣")  # a non-ASCII digit: str.isdigit is true, int() reads 3
@example("pink:3,green:1,blue:2,pink:2")
@example("pink:3,green:1")
def test_a_goal_parses_to_three_distinct_tags_or_names_what_is_wrong(text):
    try:
        goal = parse_goal(text)
    except ValueError as error:
        message = str(error)
        assert message.startswith("goal"), message
        assert "invalid literal" not in message, message  # int() leaking through
        return
    assert len(goal) == 3 and len(set(goal)) == 3 and set(goal) <= set(TAGS)


# Found by hypothesis: "²" passes str.isdigit but int() cannot read it, so int()'s own
# message ("invalid literal for int() ...") leaked out instead of naming the goal part.
def test_a_goal_with_a_superscript_digit_names_the_part():
    with pytest.raises(ValueError, match="goal part 'blue:²'"):
        parse_goal("pink:3,green:1,blue:²")


@FUZZ
@given(st.one_of(st.text(max_size=30), st.lists(FAULT_WORDS, max_size=6).map(",".join)))
@example("all,none")
@example(" , ")
@example("grasp_slip,grasp_slip")
def test_a_fault_list_parses_to_known_faults_or_lists_the_valid_ones(text):
    try:
        faults = FaultSet.parse(text)
    except ValueError as error:
        assert "valid faults: " + ", ".join(FAULT_NAMES) in str(error)
        return
    assert faults.enabled <= set(FAULT_NAMES)
    assert FaultSet.parse(str(faults)) == faults  # what it prints reads back the same
