"""The ``reward_simulator`` executable: the course-compatible reward simulator node.

Runs until interrupted (exit 0); a bad parameter exits 2 with a one-line error.
"""
from __future__ import annotations

import sys
from typing import Optional

from bt_executor.ros import reward_simulator_node

PROGRAM = "reward_simulator"


def main(argv: Optional[list[str]] = None) -> int:
    """Runs the node.

    Args:
        argv: the arguments after the program name, ``--ros-args ...`` (default: ``sys.argv[1:]``).

    Returns:
        The exit code.
    """
    return reward_simulator_node.run(PROGRAM, list(sys.argv[1:] if argv is None else argv))


if __name__ == "__main__":
    sys.exit(main())
