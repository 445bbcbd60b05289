"""Tree tests drive the scripted robot of the behaviour tests (tests/behaviours), with
a fresh blackboard for each test and the shipped parameters."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "behaviours"))

# pytest takes the fixtures of a conftest by name, imported ones too.
from behaviour_fixtures import fresh_blackboard, parameters, parameters_without_arena_search  # noqa: E402, F401
