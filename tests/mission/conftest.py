"""Mission tests use the scripted robot's camera and detections (tests/behaviours) and
the shipped parameters."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "behaviours"))

# pytest takes the fixtures of a conftest by name, imported ones too.
from behaviour_fixtures import fresh_blackboard, parameters  # noqa: E402, F401
