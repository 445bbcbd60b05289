"""Subtree and mission-tree factories of the tube mission, with its recovery idioms,
clock-injected timeouts and rendering."""
