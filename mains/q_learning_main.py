"""The ``q_learning`` executable: trains the Q-matrix over ROS 2, or in-process with ``--offline``.

Exit codes: 0 converged and saved, 1 did not converge or the simulator timed out,
2 bad arguments or parameters. The last line on stdout is a JSON summary.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Optional

from bt_executor.common.output_paths import check_writable_file, file_in
from bt_executor.qtable.course_files import load_task_model
from bt_executor.qtable.planner import describe, plan
from bt_executor.qtable.q_learning import EXPLORATION_MODES, NotConvergedError
from bt_executor.qtable.q_matrix_io import save_q_matrix
from bt_executor.qtable.reward_model import parse_goal
from bt_executor.qtable.training import train_offline
from bt_executor.qtable.world_model import TaskModel
from bt_executor.ros import q_learning_node
from bt_executor.ros.parameter_file import parameter_defaults
from bt_executor.ros.q_learning_node import NODE_NAME, PARAMETER_FILE
from bt_executor.ros.reward_simulator_node import NODE_NAME as SIMULATOR_NODE_NAME
from bt_executor.ros.ros_startup import non_ros_arguments

PROGRAM = "q_learning"
EXIT_CONVERGED, EXIT_FAILED, EXIT_BAD_ARGUMENTS = 0, 1, 2
OFFLINE_OPTIONS = ("gamma", "alpha", "seed", "mode", "out", "goal", "max_episodes", "matrices")


def build_parser() -> argparse.ArgumentParser:
    """Returns the parser of the non-ROS arguments; every offline option defaults to None."""
    parser = argparse.ArgumentParser(
        prog=PROGRAM,
        description="Learn which tube goes to which tag. Without --offline, runs the q_learning ROS 2 node "
                    "(parameters via --ros-args -p name:=value); with --offline, trains in-process.")
    parser.add_argument("--offline", action="store_true", help="train in-process against the course's reward rule")
    parser.add_argument("--gamma", type=float, help="discount factor in [0, 1)")
    parser.add_argument("--alpha", type=float, help="learning rate in (0, 1]")
    parser.add_argument("--seed", type=_whole_number(least=0), help="seed of the action generator (0 or more)")
    parser.add_argument("--mode", choices=EXPLORATION_MODES, help="exploration mode")
    parser.add_argument("--out", help="Q-matrix file to write; a folder (existing, or given with a trailing /) "
                                      "gets q_matrix.txt inside it")
    parser.add_argument("--goal", type=_goal, help="goal tags, e.g. pink:3,green:1,blue:2")
    parser.add_argument("--max-episodes", type=_whole_number(least=1), help="episode cap (1 or more)")
    parser.add_argument("--matrices", type=Path, help="folder with the course's actions.txt, states.txt, "
                                                        "action_matrix.txt (default: generated from the rules)")
    return parser


def main(argv: Optional[list[str]] = None) -> int:
    """Runs the executable.

    Args:
        argv: the arguments after the program name (default: ``sys.argv[1:]``).

    Returns:
        The exit code.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        own_arguments = non_ros_arguments(PROGRAM, argv)
    except ValueError as error:
        return _error(str(error), EXIT_BAD_ARGUMENTS)
    try:
        options = build_parser().parse_args(own_arguments)
    except SystemExit as exit_request:
        return EXIT_BAD_ARGUMENTS if exit_request.code else EXIT_CONVERGED
    if options.offline:
        return run_offline(options)
    given = [name for name in OFFLINE_OPTIONS if getattr(options, name) is not None]
    if given:
        flags = ", ".join("--" + name.replace("_", "-") for name in given)
        verb = "applies" if len(given) == 1 else "apply"
        return _error(f"{flags} {verb} only with --offline; the node takes ROS parameters, "
                      "e.g. --ros-args -p gamma:=0.8", EXIT_BAD_ARGUMENTS)
    return run_online(argv)


def run_offline(options: argparse.Namespace) -> int:
    """Trains in-process with the node's defaults where an option is not given."""
    try:
        defaults = parameter_defaults(NODE_NAME, PARAMETER_FILE)
        goal = options.goal if options.goal is not None else \
            parse_goal(parameter_defaults(SIMULATOR_NODE_NAME, PARAMETER_FILE)["goal"])
        matrices = options.matrices or (Path(defaults["matrices_dir"]) if defaults["matrices_dir"] else None)
        task = load_task_model(matrices) if matrices else None
        default_out = Path(defaults["q_matrix_path"])
        out = check_writable_file(file_in(options.out, default_out.name) if options.out else default_out, "--out")
        result = train_offline(
            gamma=_given(options.gamma, defaults["gamma"]), alpha=_given(options.alpha, defaults["alpha"]),
            seed=_given(options.seed, defaults["seed"]), mode=options.mode or defaults["exploration"], goal=goal,
            max_episodes=_given(options.max_episodes, defaults["max_episodes"]), task=task)
    except NotConvergedError as error:
        return _error(str(error), EXIT_FAILED)
    except ValueError as error:
        return _error(str(error), EXIT_BAD_ARGUMENTS)
    try:
        save_q_matrix(out, result.q)
    except OSError as error:
        return _error(f"{out}: the Q-matrix cannot be saved ({error.strerror})", EXIT_BAD_ARGUMENTS)
    steps = describe(plan(result.q, task=task or TaskModel()))
    print(f"Converged after {result.episodes} episodes ({result.actions} actions) in "
          f"{result.seconds * 1000:.1f} ms; saved {out}; plan {steps}")
    print(json.dumps({"episodes": result.episodes, "actions": result.actions, "converged": result.converged,
                      "seconds": result.seconds, "path": str(out), "plan": steps}))
    return EXIT_CONVERGED


def run_online(argv: list[str]) -> int:
    """Runs the node until it converges, fails or is interrupted."""
    summary, error, code = q_learning_node.run(PROGRAM, argv)
    if code != EXIT_CONVERGED:
        return _error(error, code) if error else code
    print(json.dumps(summary))
    return code


def _whole_number(least: int):
    """An argparse type: an integer of at least ``least`` (argparse names the option in its error)."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
        if value < least:
            raise argparse.ArgumentTypeError(f"must be {least} or more, got {value}")
        return value
    return parse


def _goal(text: str) -> tuple[int, int, int]:
    """An argparse type: a goal such as ``pink:3,green:1,blue:2``; an empty one is refused, not
    taken for the default."""
    try:
        return parse_goal(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def _given(value: object, default: object) -> object:
    return default if value is None else value


def _error(message: str, code: int) -> int:
    print(f"{PROGRAM}: error: {message}", file=sys.stderr)
    return code


if __name__ == "__main__":
    sys.exit(main())
