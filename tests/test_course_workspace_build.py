"""This repository builds in a course workspace that already holds ``q_learning_interfaces``.

The course hands out its own ``q_learning_interfaces`` and builds with
``colcon build --symlink-install``. The workspace here is that: ``src/`` holds a
stand-in of the course's package (a copy of ours) and a clone of this repository,
and both a plain build and a symlink build (of ours, over the plain build's
interfaces) must install every executable where
``ros2 run`` looks, with a Python that imports the sub-packages and finds the
config files through the ament index. The ROS underlay is the venv's wheels,
as a sourced ``/opt/ros/jazzy`` would be on a robot.
"""
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
COLCON = Path(sys.executable).parent / "colcon"
# What a clone does not have: local environments and build output.
NOT_IN_A_CLONE = {".git", ".venv", "build", "install", "log", "demo_output", ".pytest_cache", ".hypothesis",
                  "__pycache__"}


def declared_executables():
    """The executables setup.py installs: those whose module exists."""
    namespace: dict = {}
    source = (REPO / "setup.py").read_text()
    start = source.index("EXECUTABLES = {")
    exec(source[start:source.index("}", start) + 1], namespace)
    return sorted(name for name, target in namespace["EXECUTABLES"].items()
                  if (REPO / "bt_executor" / (target.split(":")[0].split(".")[-1] + ".py")).exists())


def make_workspace(root: Path, with_course_interfaces: bool) -> Path:
    src = root / "src"
    src.mkdir(parents=True)
    if with_course_interfaces:
        shutil.copytree(REPO / "interfaces" / "q_learning_interfaces", src / "q_learning_interfaces")
    # symlinks=True keeps bt_executor/<folder> -> ../<folder> links as a clone has them.
    shutil.copytree(REPO, src / "bt_executor", symlinks=True,
                    ignore=lambda folder, names: [n for n in names if n in NOT_IN_A_CLONE])
    return root


def underlay_env() -> dict:
    """The environment of a shell that sourced the ROS underlay (here: the venv's prefix)."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "COLCON_PREFIX_PATH")}
    for name in ("AMENT_PREFIX_PATH", "CMAKE_PREFIX_PATH"):
        env[name] = os.pathsep.join(p for p in (sys.prefix, os.environ.get(name, "")) if p)
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    return env


def sourced_env(install: Path) -> dict:
    """The environment of a shell that also sourced ``install`` (a workspace overlay)."""
    result = subprocess.run(["bash", "-c", f'source "{install}/setup.bash" && env -0'], env=underlay_env(),
                            capture_output=True, timeout=60, check=True)
    return dict(line.split("=", 1) for line in result.stdout.decode().split("\0") if "=" in line)


def colcon(workspace: Path, *args: str, timeout: float = 60, env: dict | None = None) -> subprocess.CompletedProcess:
    if not COLCON.exists():
        pytest.fail("colcon is not installed in the venv; run `make setup`")
    return subprocess.run([str(COLCON), *args], cwd=workspace, env=env or underlay_env(), capture_output=True,
                          text=True, timeout=timeout)


def listed_packages(workspace: Path, *args: str) -> list[tuple[str, str]]:
    result = colcon(workspace, "list", *args)
    assert result.returncode == 0, result.stdout + result.stderr
    return sorted(tuple(line.split("\t")[:2]) for line in result.stdout.splitlines() if line.strip())


def build(workspace: Path, name: str, *options: str, underlay: Path | None = None) -> Path:
    """Builds the workspace (all of it, unless ``options`` select) into build_<name>/ and
    install_<name>/, over ``underlay`` sourced if given; returns the install base."""
    result = colcon(workspace, "build", *options, "--build-base", f"build_{name}", "--install-base",
                    f"install_{name}", "--cmake-args", f"-DPython3_EXECUTABLE={sys.executable}",
                    "-DBUILD_TESTING=OFF", timeout=1200, env=None if underlay is None else sourced_env(underlay))
    assert result.returncode == 0, result.stdout[-4000:] + result.stderr[-4000:]
    return workspace / f"install_{name}"


def run_in_install(install: Path, command: str) -> subprocess.CompletedProcess:
    """Runs ``command`` in a bash that sourced the install, from a folder holding no sources."""
    return subprocess.run(["bash", "-c", f'source "{install}/setup.bash" && {command}'], cwd="/",
                          env=underlay_env(), capture_output=True, text=True, timeout=120)


IMPORT_CHECK = """
import json
import bt_executor.qtable, bt_executor.trees, q_learning_interfaces.msg
from ament_index_python.packages import get_package_share_directory
from bt_executor.common import paths
print(json.dumps({
    "qtable": bt_executor.qtable.__file__,
    "trees": bt_executor.trees.__file__,
    "interfaces": q_learning_interfaces.msg.__file__,
    "share": get_package_share_directory("bt_executor"),
    "config": str(paths.config_file("bt_executor.yaml")),
    "matrices": str(paths.matrices_dir()),
}))
"""


def test_colcon_does_not_look_inside_this_package_so_the_course_interfaces_are_the_only_ones(tmp_path):
    workspace = make_workspace(tmp_path, with_course_interfaces=True)
    assert listed_packages(workspace) == [("bt_executor", "src/bt_executor"),
                                          ("q_learning_interfaces", "src/q_learning_interfaces")]


def test_without_the_course_interfaces_the_documented_base_path_adds_ours(tmp_path):
    workspace = make_workspace(tmp_path, with_course_interfaces=False)
    assert [name for name, _ in listed_packages(workspace)] == ["bt_executor"]
    ours = "src/bt_executor/interfaces/q_learning_interfaces"
    assert listed_packages(workspace, "--base-paths", "src", ours) == [
        ("bt_executor", "src/bt_executor"), ("q_learning_interfaces", ours)]


@pytest.fixture(scope="module")
def course_workspace(tmp_path_factory):
    return make_workspace(tmp_path_factory.mktemp("course_ws"), with_course_interfaces=True)


@pytest.fixture(scope="module")
def plain_install(course_workspace):
    return build(course_workspace, "plain")


def check_install(workspace: Path, install: Path, interfaces_install: Path) -> None:
    """Every executable is where ``ros2 run`` looks, and a Python in the sourced
    install imports the workspace's packages and finds the config through the index."""
    for executable in declared_executables():
        path = install / "bt_executor" / "lib" / "bt_executor" / executable
        assert path.is_file() and os.access(path, os.X_OK), path

    result = run_in_install(install, f'"{sys.executable}" -c \'{IMPORT_CHECK}\'')
    assert result.returncode == 0, result.stderr
    found = {key: Path(value) for key, value in json.loads(result.stdout).items()}
    # The venv also has bt_executor and q_learning_interfaces installed: each must come from the workspace.
    for key in ("qtable", "trees", "interfaces"):
        assert workspace in found[key].parents, (key, found[key])
    assert found["interfaces"].is_relative_to(interfaces_install / "q_learning_interfaces")
    assert found["share"] == install / "bt_executor" / "share" / "bt_executor"
    for config in sorted((REPO / "config").glob("*.yaml")):
        assert (found["share"] / "config" / config.name).is_file(), config.name
    assert found["config"].is_file() and (found["matrices"] / "action_matrix.txt").is_file()

    result = run_in_install(install, f'"{install}/bt_executor/lib/bt_executor/q_learning" --help')
    assert result.returncode == 0 and "--offline" in result.stdout, result.stderr


@pytest.mark.build
def test_a_plain_build_of_the_course_workspace_installs_and_runs(course_workspace, plain_install):
    check_install(course_workspace, plain_install, plain_install)


@pytest.mark.build
def test_a_symlink_build_over_the_course_interfaces_installs_and_runs(course_workspace, plain_install):
    # The course's habit, `colcon build --symlink-install`, is what setup.py's package
    # mapping broke. The interfaces (a CMake package colcon builds the same either
    # way, and the slow part of a build) are taken from the plain build, sourced as
    # the course's own workspace would be.
    install = build(course_workspace, "symlink", "--symlink-install", "--packages-select", "bt_executor",
                    underlay=plain_install)
    check_install(course_workspace, install, plain_install)
