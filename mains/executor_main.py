"""``bt_executor``: run the mission tree on a robot over ROS 2.

Usage: bt_executor [--ros-args -p q_matrix_path:=q_matrix.txt -p robot_namespace:=tb09 ...]

Exit codes: 0 the mission succeeded, 1 it failed or was interrupted (the reason is
logged and printed), 2 it could not start (bad ROS arguments, Q-matrix or parameter
file). On every way out the robot is stopped first: zero velocity published, arm
sent to stow. With ``-p autostart:=false`` the node serves ExecuteMission goals until
Ctrl-C or its lifecycle's shutdown: 0 when it was idle then, 1 when that interrupted
a mission (base stopped, arm held).
"""
from __future__ import annotations

import sys
from typing import Optional

from bt_executor.ros import executor_node

PROGRAM = "bt_executor"


def main(argv: Optional[list[str]] = None) -> int:
    """Runs one mission.

    Args:
        argv: the arguments after the program name (default: ``sys.argv[1:]``).

    Returns:
        The exit code.
    """
    return executor_node.run(PROGRAM, list(sys.argv[1:] if argv is None else argv))


if __name__ == "__main__":
    sys.exit(main())
