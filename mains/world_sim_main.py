"""The ``world_sim`` executable: the embedded simulator as a ROS 2 node.

``world_sim --ros-args -p seed:=3 -p faults:=grasp_slip,lidar_spikes -p real_time_factor:=2.0``
runs until SIGINT or SIGTERM (exit 0), writing the ground truth a last time when
``truth_path`` is set; a bad parameter or configuration exits 2 with a one-line error.
"""
from __future__ import annotations

import sys
from typing import Optional

from bt_executor.ros import world_sim_node

PROGRAM = "world_sim"


def main(argv: Optional[list[str]] = None) -> int:
    """Runs the node.

    Args:
        argv: the arguments after the program name, ``--ros-args ...`` (default: ``sys.argv[1:]``).

    Returns:
        The exit code.
    """
    return world_sim_node.run(PROGRAM, list(sys.argv[1:] if argv is None else argv))


if __name__ == "__main__":
    sys.exit(main())
