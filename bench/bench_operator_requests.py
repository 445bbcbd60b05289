"""Benchmark of operator requests (issue 20): the "cannot be grasped" give-ups of a
fault campaign, without an operator and with the scripted one.

Runs the seeds in the in-process simulator twice on the same configuration: with
``operator: none`` (the tree gives up) and with ``mission_sim --operator scripted``'s
person (the tree asks; the person stands a lying tube up and answers done). Prints per
seed the outcome, sim seconds and "cannot be grasped" give-ups of each, and the
requests with their answers. With the shipped faults a slip almost always comes during
the low hold and the tube lands standing, so fallen tubes are rare; ``--late-slips``
moves ``sim.yaml``'s ``faults.grasp_slip.after_s`` past ``gripper.hold_s`` (a
simulator change only: slips come in transport, from the carry height, and the tube
lands lying), which makes the give-up common.

Usage: .venv/bin/python bench/bench_operator_requests.py [--seeds 0-9] [--faults all]
       [--late-slips LOW,HIGH] [--world nominal|randomized]
"""
from __future__ import annotations

import argparse
import time

from bt_executor.common.config_bundle import ConfigBundle
from bt_executor.harness.campaign import in_process_mission
from bt_executor.qtable.training import train_offline

_GIVE_UP = "cannot be grasped"


def _seeds(text: str) -> list[int]:
    low, _, high = text.partition("-")
    return list(range(int(low), int(high or low) + 1))


def _give_ups(report: dict) -> int:
    # One "give up" record per action given up (the failure reason repeats them).
    return sum(_GIVE_UP in record["cause"] for record in report["recoveries"] if record["kind"] == "give up")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="0-9", help="a seed or a range LOW-HIGH (default 0-9)")
    parser.add_argument("--faults", default="all")
    parser.add_argument("--world", default="nominal", choices=("nominal", "randomized"))
    parser.add_argument("--late-slips", metavar="LOW,HIGH",
                        help="sim.yaml faults.grasp_slip.after_s, e.g. 5.5,12.0 (default: the shipped range)")
    args = parser.parse_args()
    config = ConfigBundle.shipped()
    if args.late_slips:
        config = config.with_setting("sim.faults.grasp_slip.after_s",
                                     [float(value) for value in args.late_slips.split(",")])
    q_matrix = train_offline().q
    totals = {"none": [0, 0, 0], "scripted": [0, 0, 0]}  # successes, give-ups, requests
    print(f"faults {args.faults}, world {args.world}, grasp_slip.after_s "
          f"{args.late_slips or 'shipped'}; seeds {args.seeds}")
    for seed in _seeds(args.seeds):
        line = [f"seed {seed:4d}"]
        for operator in ("none", "scripted"):
            started = time.perf_counter()
            report = in_process_mission(q_matrix, args.faults, config, args.world, operator)(seed)
            give_ups, requests = _give_ups(report), report["operator_requests"]
            totals[operator][0] += report["success"]
            totals[operator][1] += give_ups
            totals[operator][2] += len(requests)
            answers = ",".join(f"{r['kind']}:{r['answer']['answer'] if r['answer'] else 'open'}" for r in requests)
            line.append(f"{operator:8s} {'ok  ' if report['success'] else 'FAIL'} {report['sim_seconds']:7.1f} sim s "
                        f"{give_ups} give-up(s) [{answers}] ({time.perf_counter() - started:.0f} wall s)")
        print(" | ".join(line), flush=True)
    for operator, (successes, give_ups, requests) in totals.items():
        print(f"{operator:8s}: {successes}/{len(_seeds(args.seeds))} succeeded, {give_ups} 'cannot be grasped' "
              f"give-up(s), {requests} request(s)")


if __name__ == "__main__":
    main()
