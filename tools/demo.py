"""`make demo`: the main job on the embedded default, leaving its results in one folder.

Trains the Q-matrix offline, saves it and prints the plan it implies.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="demo_output", help="folder for the demo's results")
    args = parser.parse_args()
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    bin_dir = Path(sys.executable).parent

    q_path = out / "q_matrix.txt"
    print(f"demo: training the Q-matrix offline -> {q_path}")
    trained = subprocess.run([str(bin_dir / "q_learning"), "--offline", "--out", str(q_path)],
                             capture_output=True, text=True)
    if trained.returncode != 0:
        print(trained.stderr.strip() or trained.stdout.strip(), file=sys.stderr)
        return trained.returncode
    summary = json.loads(trained.stdout.strip().splitlines()[-1])
    print(f"demo: converged after {summary['episodes']} episodes ({summary['actions']} actions, "
          f"{summary['seconds'] * 1000:.1f} ms)")
    print(f"demo: plan: {summary['plan']}")
    print(f"demo: results are in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
