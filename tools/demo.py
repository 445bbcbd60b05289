"""`make demo`: the main job on the embedded default, leaving its results in one folder.

Trains the Q-matrix offline and prints the plan, renders the mission tree for that
plan, then runs one whole mission in the embedded simulator and writes its report.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

BIN = Path(sys.executable).parent


def run(step: str, command: list[str]) -> subprocess.CompletedProcess:
    """Runs one demo step, stopping the demo with the step's own message when it fails."""
    print(f"demo: {step}", flush=True)
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        print((result.stderr.strip() or result.stdout.strip()).splitlines()[-1], file=sys.stderr)
        raise SystemExit(result.returncode)
    return result


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="demo_output", help="folder for the demo's results")
    parser.add_argument("--seed", type=int, default=0, help="the simulated world's seed")
    parser.add_argument("--in-process", action="store_true",
                        help="run the mission in-process instead of over DDS (mission_sim --ros)")
    args = parser.parse_args()
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)

    q_path = out / "q_matrix.txt"
    trained = run(f"training the Q-matrix offline -> {q_path}",
                  [str(BIN / "q_learning"), "--offline", "--out", str(q_path)])
    summary = json.loads(trained.stdout.strip().splitlines()[-1])
    print(f"demo: converged after {summary['episodes']} episodes ({summary['actions']} actions, "
          f"{summary['seconds'] * 1000:.1f} ms)")
    print(f"demo: plan: {summary['plan']}")

    run(f"rendering the mission tree -> {out / 'tree'}",
        [str(BIN / "render_tree"), "--q-matrix", str(q_path), "--out", str(out / "tree")])

    mission_cmd = [str(BIN / "mission_sim"), "--seed", str(args.seed), "--q-matrix", str(q_path),
                   "--out", str(out / "mission"), "--json"]
    if not args.in_process:
        mission_cmd.append("--ros")
    mission = run(f"running one mission in the simulator ({'in-process' if args.in_process else 'over DDS'})",
                  mission_cmd)
    report = json.loads(mission.stdout.strip().splitlines()[-1])
    verdict = "succeeded" if report["success"] else f"failed: {report['failure_reason']}"
    print(f"demo: mission {verdict} in {report['sim_seconds']:.1f} sim s "
          f"({report['wall_seconds']:.1f} s wall), final state {report['final_state']}")
    print(f"demo: results are in {out} (q_matrix.txt, tree/, mission/)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
