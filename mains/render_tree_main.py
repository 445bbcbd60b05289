"""``render_tree``: draw the expanded mission tree for a Q-matrix's plan.

    render_tree --q-matrix PATH --out DIR [--level overview|subtrees|full] [--format dot,svg,png]
                [--allow-untrained]

``--level overview`` (the default) draws mission_tree: data gathering, the safety
guard and one box per planned action; ``subtrees`` adds one picture per kind of
subtree (mission_tree_action, _fetch, _deliver, _find, _grasp); ``full`` draws every
behaviour into mission_tree. Dot is always written; svg and png need Graphviz's ``dot`` program. Without it the dot
file is still written, a message names what to install, and the exit code is 2, as
the pictures asked for are missing. An untrained Q-matrix is refused unless
``--allow-untrained`` is given. Exit codes: 0 every format written, 2 bad input or
Graphviz missing for svg/png.
"""
from __future__ import annotations

import argparse
import sys

from bt_executor.mains.exit_status import exit_with
from bt_executor.mission.parameters import load_parameters
from bt_executor.qtable.planner import PlanError, check_trained, describe
from bt_executor.qtable.policy import Policy
from bt_executor.qtable.q_matrix_io import load_q_matrix
from bt_executor.trees.mission_tree import create_mission_tree
from bt_executor.trees.rendering import FORMATS, LEVELS, GraphvizMissing, render_tree


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="render_tree", description=__doc__.split("\n\n")[0],
                                     epilog="Exit codes: 0 every format written; 2 bad input, or svg/png asked "
                                            "for without Graphviz (the dot file is written all the same; "
                                            "install Graphviz, e.g. apt install graphviz).")
    parser.add_argument("--q-matrix", required=True, help="the trained Q-matrix file (64 rows of 9 values)")
    parser.add_argument("--out", required=True, help="folder to write mission_tree.dot (and .svg, .png) to")
    parser.add_argument("--level", choices=LEVELS, default="overview",
                        help="overview (default): one box per planned action; subtrees: also one picture per "
                             "kind of subtree; full: every behaviour in one picture")
    parser.add_argument("--format", default="dot,svg,png", help="comma-separated: dot, svg, png (default all)")
    parser.add_argument("--allow-untrained", action="store_true",
                        help="draw the plan of a Q-matrix that looks untrained (all zero or negative along it)")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Renders the mission tree; returns the exit code."""
    args = _parser().parse_args(argv)
    formats = tuple(part.strip() for part in args.format.split(",") if part.strip())
    unknown = [fmt for fmt in formats if fmt not in FORMATS]
    if unknown or not formats:
        return exit_with(f"render_tree: --format {args.format!r}: choose from {', '.join(FORMATS)}")
    try:
        policy = Policy(load_q_matrix(args.q_matrix))
        steps = policy.plan()
        if not args.allow_untrained:
            check_trained(steps, opt_in="--allow-untrained")
        root = create_mission_tree(load_parameters(), policy, steps)
    except (ValueError, OSError) as error:
        # A loader's message names the file; the planner's does not.
        kind = f"no plan: {args.q_matrix}" if isinstance(error, PlanError) else "bad input"
        return exit_with(f"render_tree: {kind}: {error}")
    print(f"plan: {describe(steps)}")
    try:
        written = render_tree(root, args.out, formats, level=args.level)
    except GraphvizMissing as missing:
        for path in missing.written:
            print(f"wrote {path}")
        return exit_with(f"render_tree: {missing}")
    except OSError as error:
        return exit_with(f"render_tree: cannot write to {args.out}: {error.strerror}")
    for path in written:
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
