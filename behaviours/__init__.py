"""py_trees leaf behaviours of the tube mission: small, non-blocking, one job each.

Behaviours read sensors and detections from the blackboard (written by the data
gathering branch), take the robot and the clock at ``setup(robot=..., clock=...)``,
and never know whether they drive the real robot or the simulator.
"""
