"""How close missions come to what the world allows (issue 18).

For each seed, runs the in-process mission and prints its sim seconds, the oracle
bound of that world (``sim.oracle``: the plan driven and grasped at the limits with
perfect knowledge), their ratio, and where the mission's time went by phase: search
(looking around, vantage points), approach (driving to a tube), grasp (arm and
gripper at the tube, into the carry pose), carry (lining up and approaching the tag
with the tube), place (setting it down, backing away, checking), recovery (any
recovery branch, the safety guard, giving up), other. Then the median and p95 of the
ratio and the median of each phase, and a PNG: ratio per seed, and the phase split
per seed beside the oracle's.

Usage: .venv/bin/python bench/bench_mission_time.py [--seeds N] [--first-seed K] [--faults none|all|...]
       [--world nominal|randomized] [--png PATH]
"""
from __future__ import annotations

import argparse
import statistics
from dataclasses import dataclass

import py_trees
from matplotlib.figure import Figure

from bt_executor.harness.mission_runner import run_mission
from bt_executor.qtable.planner import plan
from bt_executor.qtable.training import train_offline
from bt_executor.sim.config import load_randomized_ranges
from bt_executor.sim.faults import FaultSet
from bt_executor.sim.oracle import OracleBound, oracle_bound
from bt_executor.sim.world import SimWorld
from bt_executor.trees.recovery import EscalatingRecovery

PHASES = ("search", "approach", "grasp", "carry", "place", "recovery", "other")
_COLOURS = {"search": "tab:orange", "approach": "tab:blue", "grasp": "tab:green", "carry": "tab:purple",
            "place": "tab:brown", "recovery": "tab:red", "other": "tab:gray"}


def phase_of(leaf: py_trees.behaviour.Behaviour) -> str:
    """The phase a running leaf works in, from its name and its ancestors'."""
    chain = [leaf]
    while chain[-1].parent is not None:
        chain.append(chain[-1].parent)
    for child, parent in zip(chain, chain[1:]):
        if isinstance(parent, EscalatingRecovery) and child is not parent.task:
            return "recovery"
    names = [node.name for node in chain]

    def under(*prefixes: str) -> bool:
        return any(name.startswith(prefixes) for name in names)

    if under("Give up on", "Safety guard"):
        return "recovery"
    if under("Find "):
        return "search"
    if under("Approach the "):
        return "approach"
    if under("Grasp the ", "Find, reach and grasp", "Arm to carry"):
        return "grasp"
    if under("Set the ", "Check the "):
        return "place"
    if under("Carry the "):
        return "carry"
    return "other"


class PhaseClock:
    """An ``on_tick`` observer: the sim time stepped before a tick goes to the phase
    of the leaf that ran in the tick before it (whose commands moved the robot)."""

    def __init__(self) -> None:
        self.seconds = dict.fromkeys(PHASES, 0.0)
        self._phase: str | None = None
        self._time = 0.0
        self._phases: dict[int, str] = {}

    def __call__(self, root: py_trees.behaviour.Behaviour, world: SimWorld) -> None:
        tip = root.tip()
        phase = "other" if tip is None else self._phases.setdefault(id(tip), phase_of(tip))
        self.seconds[self._phase or phase] += world.time - self._time
        self._time = world.time
        self._phase = phase


@dataclass(frozen=True)
class SeedResult:
    seed: int
    success: bool
    mission_seconds: float
    bound: OracleBound
    phases: dict[str, float]

    @property
    def ratio(self) -> float:
        return self.mission_seconds / self.bound.seconds


def measure(seed: int, q_matrix, faults: FaultSet, world: str = "nominal") -> SeedResult:
    """One mission and its world's oracle bound (from the world as it starts)."""
    randomized = load_randomized_ranges() if world == "randomized" else None
    bound = oracle_bound(SimWorld(seed=seed, faults=faults, randomized=randomized), plan(q_matrix))
    clock = PhaseClock()
    report = run_mission(seed, q_matrix, faults, on_tick=clock, world=world).report
    return SeedResult(seed, report.success, report.sim_seconds, bound, clock.seconds)


def _percentile(values: list[float], fraction: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(fraction * len(ordered)))]


def write_png(results: list[SeedResult], path: str, title: str) -> None:
    """Ratio per seed, and per seed the mission's phase split beside the oracle's."""
    seeds = [r.seed for r in results]
    positions = range(len(results))
    figure = Figure(figsize=(max(6.0, 0.5 * len(results) + 2.0), 7.0))
    top, bottom = figure.subplots(2, 1, sharex=True)
    top.bar(positions, [r.ratio for r in results], color=["tab:blue" if r.success else "tab:red" for r in results])
    top.axhline(statistics.median(r.ratio for r in results), color="black", linestyle="--", label="median")
    top.axhline(1.0, color="gray", linewidth=0.8)
    top.set_ylim(0.0, 1.25 * max(r.ratio for r in results))
    top.set_ylabel("mission / oracle")
    top.set_title(title)
    top.legend(loc="upper right")
    base = [0.0] * len(results)
    for phase in PHASES:
        values = [r.phases[phase] for r in results]
        bottom.bar([p - 0.2 for p in positions], values, width=0.4, bottom=base, color=_COLOURS[phase], label=phase)
        base = [b + v for b, v in zip(base, values)]
    base = [0.0] * len(results)
    for phase in ("approach", "grasp", "carry", "place"):
        values = [r.bound.phases[phase] for r in results]
        bottom.bar([p + 0.2 for p in positions], values, width=0.4, bottom=base, color=_COLOURS[phase],
                   hatch="//", edgecolor="white")
        base = [b + v for b, v in zip(base, values)]
    # Headroom above the tallest bar keeps the legend off the bars.
    bottom.set_ylim(0.0, 1.4 * max(r.mission_seconds for r in results))
    bottom.set_ylabel("sim s (left: mission, right hatched: oracle)")
    bottom.set_xlabel("seed")
    bottom.set_xticks(list(positions), [str(s) for s in seeds])
    bottom.legend(loc="upper right", fontsize="small", ncol=4)
    figure.tight_layout()
    figure.savefig(path, dpi=100)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=10, help="missions (default 10)")
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--faults", default="none", help="none (default), all, or a comma-separated list")
    parser.add_argument("--world", choices=("nominal", "randomized"), default="nominal")
    parser.add_argument("--png", default="bench_mission_time.png", help="where the plot goes")
    args = parser.parse_args()
    faults = FaultSet.parse(args.faults)
    q_matrix = train_offline().q
    print(f"plan {', '.join(f'{s.colour}->{s.tag}' for s in plan(q_matrix))}, faults {faults}, world {args.world}")
    print("seed  ok   mission  oracle  ratio  " + "  ".join(f"{p:>8}" for p in PHASES))
    results = []
    for seed in range(args.first_seed, args.first_seed + args.seeds):
        result = measure(seed, q_matrix, faults, args.world)
        results.append(result)
        print(f"{seed:4d}  {'yes' if result.success else 'NO '}  {result.mission_seconds:7.1f}  "
              f"{result.bound.seconds:6.1f}  {result.ratio:5.2f}  "
              + "  ".join(f"{result.phases[p]:8.1f}" for p in PHASES), flush=True)
    ratios = [r.ratio for r in results]
    print(f"ratio over {len(results)} seeds: median {statistics.median(ratios):.2f}, p95 {_percentile(ratios, 0.95):.2f}"
          f" ({sum(r.success for r in results)}/{len(results)} succeeded)")
    print("phase medians, mission sim s: "
          + ", ".join(f"{p} {statistics.median(r.phases[p] for r in results):.1f}" for p in PHASES))
    print("phase medians, oracle s:      "
          + ", ".join(f"{p} {statistics.median(r.bound.phases[p] for r in results):.1f}"
                      for p in ("approach", "grasp", "carry", "place")))
    write_png(results, args.png, f"mission time vs oracle bound, {args.world} world, faults {faults}")
    print(f"wrote {args.png}")


if __name__ == "__main__":
    main()
