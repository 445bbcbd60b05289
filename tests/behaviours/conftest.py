"""Behaviour tests: a fresh blackboard for each test, the shipped parameters once."""
# pytest takes the fixtures of a conftest by name, imported ones too.
from behaviour_fixtures import fresh_blackboard, parameters  # noqa: F401
