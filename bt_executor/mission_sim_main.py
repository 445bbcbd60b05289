"""``mission_sim``: one whole mission in the in-process simulator.

    mission_sim --seed N [--q-matrix PATH] [--faults none|all|NAME,...] [--out DIR] [--json]

Without a Q-matrix one is trained offline first. The mission's outcome is judged from
the simulated world (every tube standing in front of its goal tag). With ``--json`` the
last line printed is the report as one JSON object; with ``--out`` the report and a
top-down picture are written there. Exit codes: 0 success, 1 mission failed, 2 bad
input, 130 interrupted (the robot is stopped first).
"""
from __future__ import annotations

import argparse
import json
import sys
import time

from bt_executor.mission_runner import run_mission, save_run
from bt_executor.qtable.planner import PlanError
from bt_executor.qtable.q_matrix_io import load_q_matrix
from bt_executor.qtable.training import train_offline
from bt_executor.sim.faults import FaultSet


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="mission_sim", description=__doc__.split("\n\n")[0])
    parser.add_argument("--seed", type=int, required=True, help="the world's seed")
    parser.add_argument("--q-matrix", help="a trained Q-matrix file; trained offline when left out")
    parser.add_argument("--faults", default="none", help="none, all, or a comma-separated list of fault names")
    parser.add_argument("--out", help="folder for mission.json and topdown.png")
    parser.add_argument("--json", action="store_true", help="print the report as JSON on the last line")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Runs the mission; returns the exit code."""
    args = _parser().parse_args(argv)
    try:
        faults = FaultSet.parse(args.faults)
        if args.q_matrix:
            q_matrix = load_q_matrix(args.q_matrix)
        else:
            started = time.perf_counter()
            q_matrix = train_offline().q
            print(f"trained a Q-matrix offline in {time.perf_counter() - started:.2f} s")
    except (ValueError, OSError) as error:
        print(f"mission_sim: bad input: {error}", file=sys.stderr)
        return 2
    try:
        run = run_mission(args.seed, q_matrix, faults)
    except PlanError as error:
        print(f"mission_sim: no plan: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("mission_sim: interrupted; the robot was stopped and its arm sent to stow", file=sys.stderr)
        return 130
    report = run.report
    print(f"seed {report.seed}, plan {report.plan}, faults {', '.join(report.faults) or 'none'}: "
          f"{'success' if report.success else 'FAILED'} after {report.sim_seconds:.1f} sim s "
          f"({report.wall_seconds:.1f} wall s), {len(report.actions)} action(s), "
          f"{len(report.recoveries)} recovery/recoveries, final state {report.final_state}")
    if report.failure_reason:
        print(f"why: {report.failure_reason}")
    if args.out:
        try:
            for path in save_run(run, args.out):
                print(f"wrote {path}")
        except OSError as error:
            print(f"mission_sim: cannot write to {args.out}: {error}", file=sys.stderr)
            return 2
    if args.json:
        print(json.dumps(report.as_dict()))
    return 0 if report.success else 1


if __name__ == "__main__":
    sys.exit(main())
