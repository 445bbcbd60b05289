"""The folder is the layer: each package imports only the layers the README's
layout table allows, ROS only on the ROS side, and the robot's executor never the
simulator or the mission harness."""
from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# Package folder -> the folders of ours it may import (the README's layout table).
CORE = {
    "common": set(),
    "qtable": {"common"},
    "robot": {"common"},
    "perception": {"common", "robot"},
    "motion": {"common", "robot"},
    "mission": {"common", "robot", "perception", "motion", "qtable"},
    "behaviours": {"common", "robot", "perception", "motion", "qtable", "mission"},
    "trees": {"common", "robot", "perception", "motion", "qtable", "mission", "behaviours"},
    "sim": {"common", "robot", "motion", "qtable"},
    "report": {"common"},
}
ALLOWED = {
    **CORE,
    # The live view's web server reads the tree's snapshots; the node and mission_sim start it.
    "live": {"common", "trees"},
    # world_sim's node wraps the simulator; the executor's node must not reach it (tested below).
    "ros": set(CORE) | {"live"},
    "harness": set(CORE) | {"ros"},
    "mains": set(CORE) | {"ros", "harness", "live"},
}
# What the ROS side is built of: only ros/ may import these.
ROS_PACKAGES = {"rclpy", "rcl_interfaces", "builtin_interfaces", "action_msgs", "rosgraph_msgs", "std_msgs",
                "geometry_msgs", "sensor_msgs", "nav_msgs", "trajectory_msgs", "control_msgs",
                "irobot_create_msgs", "q_learning_interfaces", "bt_executor_interfaces", "diagnostic_msgs",
                "lifecycle_msgs", "rosidl_runtime_py", "rosbag2_py"}


def imports_of(path: Path) -> set[str]:
    """Every absolute module name ``path`` imports, at any depth of its code."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
            names.update(f"{node.module}.{alias.name}" for alias in node.names)
    return names


def module_path(name: str) -> Path | None:
    """The source file of ``bt_executor.<folder>.<module>``, if it is one."""
    candidate = ROOT.joinpath(*name.split(".")[1:])
    for path in (candidate.with_suffix(".py"), candidate / "__init__.py"):
        if path.is_file():
            return path
    return None


def layer_of(name: str) -> str | None:
    """The folder an imported ``bt_executor.`` module lives in."""
    parts = name.split(".")
    if parts[0] != "bt_executor" or len(parts) < 2 or module_path(name) is None:
        return None
    return parts[1]


@pytest.mark.parametrize("folder", sorted(ALLOWED))
def test_a_folder_imports_only_the_layers_its_row_allows_and_ros_only_on_the_ros_side(folder):
    crossings = []
    for path in sorted((ROOT / folder).rglob("*.py")):
        for name in imports_of(path):
            layer = layer_of(name)
            if layer not in (None, folder) and layer not in ALLOWED[folder]:
                crossings.append(f"{path.relative_to(ROOT)} imports {name} ({layer}/)")
            if folder != "ros" and name.split(".")[0] in ROS_PACKAGES:
                crossings.append(f"{path.relative_to(ROOT)} imports {name} (ROS)")
    assert crossings == []


def test_the_robots_executor_needs_neither_the_simulator_nor_the_mission_harness():
    seen, todo = set(), ["bt_executor.mains.executor_main"]
    while todo:
        name = todo.pop()
        path = module_path(name)
        if name in seen or path is None:
            continue
        seen.add(name)
        todo.extend(imported for imported in imports_of(path) if imported.startswith("bt_executor."))
    files = {module_path(name).relative_to(ROOT).as_posix() for name in seen}
    assert "ros/executor_node.py" in files
    assert sorted(f for f in files if f.startswith(("sim/", "harness/"))) == []


def test_the_layer_rules_see_a_crossing_when_there_is_one(tmp_path):
    source = tmp_path / "leaf.py"
    source.write_text("import rclpy\nfrom bt_executor.sim.world import SimWorld\n")
    assert {layer_of(name) for name in imports_of(source)} >= {"sim"}
    assert "rclpy" in imports_of(source)


def test_only_the_ray_backend_imports_ray_and_mission_sim_starts_without_it():
    importers = sorted(path.relative_to(ROOT).as_posix() for folder in ALLOWED for path in (ROOT / folder).rglob("*.py")
                       if any(name.split(".")[0] == "ray" for name in imports_of(path)))
    assert importers == ["harness/ray_backend.py"]
    loaded = subprocess.run([sys.executable, "-c", "import sys, bt_executor.mains.mission_sim_main; "
                             "print(sorted(m for m in sys.modules if m.split('.')[0] == 'ray'))"],
                            capture_output=True, text=True, check=True).stdout
    assert loaded.strip() == "[]"


def test_the_executor_starts_without_the_live_views_and_the_reports_libraries():
    # A robot's laptop may lack them: only `serve` and `report_dir` import them.
    loaded = subprocess.run([sys.executable, "-c", "import sys, bt_executor.mains.executor_main; "
                             "print(sorted({m.split('.')[0] for m in sys.modules} & {'aiohttp', 'jinja2', 'matplotlib'}))"],
                            capture_output=True, text=True, check=True).stdout
    assert loaded.strip() == "[]"
