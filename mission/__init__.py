"""What the tree is told and what it knows of the mission, as plain data (no py_trees).

``mission_config`` and ``parameters`` read the tree's files into checked records;
``mission_state`` is the belief (where each tube and tag is, the plan's progress);
``detections`` and ``world_sightings`` turn a frame's detections into sightings and
the belief's corrections; ``path_check`` reads the lidar for what is in the way;
``base_control`` and the controllers (``approach_control``, ``line_up_control``,
``vantage_control``) decide a base motion's next command, step by step, for the
py_trees leaves that drive it.
"""
