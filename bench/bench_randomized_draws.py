"""Which draws of a randomized world cost the most (issue 13).

Runs each seed's randomized mission with every draw, then again with one group of draws
held at the nominal world's values (its ranges in ``config/sim.yaml``'s ``randomized:``
collapsed to one value), and prints per seed and group: success, collisions, sim
seconds. A group whose holding turns a failure into a success is what cost that seed.
Holding a group leaves the other groups' values as drawn (each draw takes its numbers
from the stream whatever its range), except that holding the clutter moves the decoy.

Usage: .venv/bin/python bench/bench_randomized_draws.py --seeds 800,805 [--faults all]
       [--groups camera,arm]
"""
from __future__ import annotations

import argparse

from bt_executor.common.config_bundle import ConfigBundle
from bt_executor.harness.campaign import in_process_mission
from bt_executor.qtable.training import train_offline

# Each group of draws, and the randomized: ranges that hold it at the nominal world's values.
GROUPS: dict[str, dict[str, list[float]]] = {
    "geometry": {"arena_x": [3.0, 3.0], "arena_y": [3.0, 3.0], "tube_diameter": [0.045, 0.045],
                 "tube_height": [0.25, 0.25], "tag_side": [0.2, 0.2]},
    "clutter": {"boxes": [0, 0], "chairs": [0, 0], "bags": [0, 0]},
    "decoy": {"decoys": [0, 0]},
    "light": {"light_gradient": [0.0, 0.0], "colour_cast": [1.0, 1.0]},
    "base": {"wheel_slip": [0.0, 0.0], "odometry_scale_error": [0.0, 0.0], "odometry_turn_error": [0.0, 0.0],
             "odometry_heading_drift": [0.0, 0.0], "command_latency": [0.0, 0.0]},
    "camera": {"camera_focal_error": [0.0, 0.0], "camera_centre_error": [0.0, 0.0],
               "camera_forward_error": [0.0, 0.0], "camera_height_error": [0.0, 0.0], "camera_tilt": [0.0, 0.0],
               "camera_roll": [0.0, 0.0]},
    "arm": {"arm_joint_offset": [0.0, 0.0], "gripper_calibration_error": [0.0, 0.0]},
}


def held(bundle: ConfigBundle, group: str) -> ConfigBundle:
    """The configuration with ``group``'s draws held at nominal values."""
    for key, value in GROUPS[group].items():
        bundle = bundle.with_setting(f"sim.randomized.{key}", value)
    return bundle


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", required=True, help="comma-separated seeds")
    parser.add_argument("--faults", default="all")
    parser.add_argument("--groups", default=",".join(GROUPS), help=f"of {', '.join(GROUPS)}")
    args = parser.parse_args()
    q_matrix = train_offline().q
    shipped = ConfigBundle.shipped()
    seeds = [int(seed) for seed in args.seeds.split(",")]
    groups = ["none", *args.groups.split(",")]
    print(f"faults {args.faults}; per seed and group held at nominal: success, collisions, sim s")
    for seed in seeds:
        cells = []
        for group in groups:
            config = shipped if group == "none" else held(shipped, group)
            report = in_process_mission(q_matrix, args.faults, config, world="randomized")(seed)
            cells.append(f"{group}: {'ok' if report['success'] else 'FAIL'} {report['collisions']} "
                         f"{float(report['sim_seconds']):.0f}")
            print(f"  seed {seed} {cells[-1]}"
                  + ("" if report["success"] else f" ({report['failure_reason'][:100]})"), flush=True)
        print(f"seed {seed}: " + "; ".join(cells), flush=True)


if __name__ == "__main__":
    main()
