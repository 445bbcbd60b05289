"""Lays out an installed bt_executor where ``ros2 run bt_executor <exe>`` looks.

``ros2 run`` resolves the package prefix through the ament index
(``share/ament_index/resource_index/packages/bt_executor``) and runs
``<prefix>/lib/bt_executor/<exe>``. pip puts console scripts in ``bin/``, so this
links each one into ``lib/bt_executor`` and registers the package marker.

Usage: python install_ros2_run_layout.py PREFIX
"""
import importlib.metadata
import os
import shutil
import sys
from pathlib import Path


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__.strip().splitlines()[-1], file=sys.stderr)
        return 2
    prefix = Path(argv[1]).resolve()
    root = Path(__file__).resolve().parents[1]
    marker = prefix / "share/ament_index/resource_index/packages/bt_executor"
    marker.parent.mkdir(parents=True, exist_ok=True)
    marker.write_text("")
    share = prefix / "share/bt_executor"
    share.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(root / "package.xml", share / "package.xml")

    lib = prefix / "lib/bt_executor"
    lib.mkdir(parents=True, exist_ok=True)
    for stale in lib.iterdir():
        if stale.is_symlink():
            stale.unlink()
    entry_points = importlib.metadata.distribution("bt_executor").entry_points
    for ep in entry_points:
        if ep.group != "console_scripts":
            continue
        target = prefix / "bin" / ep.name
        if target.exists():
            os.symlink(target, lib / ep.name)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
