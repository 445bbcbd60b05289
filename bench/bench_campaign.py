"""Benchmark of whole campaigns (issue 6).

Runs ``--missions`` seeds in the in-process simulator without faults and with all
faults, and prints for each: the success rate (targets: 100% without faults, at least
97% with all), failure reasons by kind with their seeds, recoveries by kind, sim
seconds per mission (median, 95th percentile) and the real-time factor (sim seconds
per wall second of one mission; target at least 20), from the missions' own timings
and from the campaign's wall time over its jobs.

With ``--backend ray`` each campaign runs twice, on the local pool of ``--jobs``
processes and as Ray tasks on a local Ray instance of as many CPUs, and the two are
printed side by side: missions per wall minute, and Ray's overhead per mission (the
difference in wall seconds per mission, Ray's start-up included).

Usage: .venv/bin/python bench/bench_campaign.py [--missions N] [--first-seed S]
       [--jobs J] [--faults none,all] [--backend local|ray] [--verbose]
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time

from bt_executor.harness.campaign import Backend, in_process_mission, local_backend, mission_line, run_campaign
from bt_executor.qtable.training import train_offline


def run_one(q_matrix, faults: str, seeds: list[int], jobs: int, verbose: bool,
            backend: Backend | None = None, name: str = "local pool") -> dict:
    """Runs one campaign and prints its figures; returns its summary with its wall seconds."""
    reports: list[dict] = []

    def on_result(report: dict) -> None:
        reports.append(report)
        if verbose or not report["success"]:
            print(f"  [{faults}] {mission_line(report)}", flush=True)

    started = time.perf_counter()
    summary = run_campaign(in_process_mission(q_matrix, faults), seeds, on_result=on_result,
                           backend=backend or local_backend(jobs))
    wall = time.perf_counter() - started
    summary["wall_seconds"] = wall
    summary["reports"] = reports
    sim_total = sum(float(r["sim_seconds"]) for r in reports)
    factors = [float(r["real_time_factor"]) for r in reports if r.get("real_time_factor")]
    print(f"faults {faults} on the {name}: {summary['successes']}/{summary['missions']} succeeded "
          f"({100.0 * summary['success_rate']:.1f}%)")
    print(f"  sim seconds per mission: median {summary['sim_seconds_median']:.1f}, "
          f"p95 {summary['sim_seconds_p95']:.1f}")
    if factors:
        print(f"  real-time factor per mission (sim s / wall s): median {statistics.median(factors):.1f}, "
              f"min {min(factors):.1f}")
    print(f"  campaign: {sim_total:.0f} sim s in {wall:.0f} wall s on {jobs} job(s) "
          f"= {sim_total / wall:.1f}x real time overall, {60.0 * len(seeds) / wall:.2f} missions per wall minute")
    print(f"  recoveries by kind: {summary['recoveries_by_kind']}")
    print(f"  failure reasons by kind: {summary['failure_reasons_by_kind']}")
    print(f"  failed seeds: {summary['failed_seeds']}")
    print(f"  collisions: {summary['collisions']}", flush=True)
    return summary


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--missions", type=int, default=200, help="seeds per campaign (default 200)")
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    parser.add_argument("--faults", default="none,all",
                        help="comma-separated fault sets to run, each 'none', 'all' or one fault name")
    parser.add_argument("--backend", choices=("local", "ray"), default="local",
                        help="ray: run each campaign on the local pool and on a local Ray instance, side by side")
    parser.add_argument("--verbose", action="store_true", help="print every mission, not only failures")
    args = parser.parse_args(argv)
    if args.missions < 1 or args.jobs < 1:
        parser.error("--missions and --jobs must be at least 1")
    q_matrix = train_offline().q
    seeds = list(range(args.first_seed, args.first_seed + args.missions))
    for faults in (part.strip() for part in args.faults.split(",") if part.strip()):
        local = run_one(q_matrix, faults, seeds, args.jobs, args.verbose)
        if args.backend == "ray":
            from bt_executor.harness.ray_backend import ray_backend

            on_ray = run_one(q_matrix, faults, seeds, args.jobs, args.verbose,
                             backend=ray_backend(num_cpus=args.jobs), name=f"local Ray instance ({args.jobs} CPUs)")
            print_side_by_side(local, on_ray, len(seeds))
    return 0


def print_side_by_side(local: dict, on_ray: dict, missions: int) -> None:
    """Prints the two backends' throughput and Ray's overhead per mission."""
    print(f"  {'':26}{'local pool':>12}{'Ray':>12}")
    print(f"  {'missions per wall minute':26}{60.0 * missions / local['wall_seconds']:12.2f}"
          f"{60.0 * missions / on_ray['wall_seconds']:12.2f}")
    print(f"  {'wall s per mission':26}{local['wall_seconds'] / missions:12.2f}"
          f"{on_ray['wall_seconds'] / missions:12.2f}")
    print(f"  Ray's overhead per mission: {(on_ray['wall_seconds'] - local['wall_seconds']) / missions:+.2f} wall s "
          f"(start-up of the instance included); every seed's report the same: {same_missions(local, on_ray)}",
          flush=True)


def same_missions(first: dict, second: dict) -> bool:
    """Tells whether two campaigns gave each seed the same outcome, sim seconds and recoveries."""
    def missions(summary: dict) -> dict:
        return {r["seed"]: (r["success"], r["sim_seconds"], r["recoveries"], r["failure_reason"])
                for r in summary["reports"]}
    return missions(first) == missions(second)


if __name__ == "__main__":
    sys.exit(main())
