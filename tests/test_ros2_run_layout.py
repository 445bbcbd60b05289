"""Every executable sits where ``ros2 run bt_executor <exe>`` finds it.

``ros2 run`` resolves the package prefix through the ament index and runs an
executable file in ``<prefix>/lib/bt_executor``; the test repeats that lookup after
a real ``colcon build`` into a temporary prefix, and for the venv ``make setup`` made.
"""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
VENV_BIN = Path(sys.executable).parent


def declared_executables():
    """The executables setup.py installs: those whose module exists."""
    namespace: dict = {}
    source = (REPO / "setup.py").read_text()
    start = source.index("EXECUTABLES = {")
    end = source.index("}", start) + 1
    exec(source[start:end], namespace)
    return sorted(name for name, target in namespace["EXECUTABLES"].items()
                  if REPO.joinpath(*target.split(":")[0].split(".")[1:]).with_suffix(".py").exists())


def ros2_run_lookup(prefix_path: str, executable: str) -> Path:
    """The lookup ``ros2 run`` performs, with the ament index at ``prefix_path``."""
    script = (
        "import os, sys\n"
        "from ament_index_python.packages import get_package_prefix\n"
        "prefix = get_package_prefix('bt_executor')\n"
        "path = os.path.join(prefix, 'lib', 'bt_executor', sys.argv[1])\n"
        "print(path if os.path.isfile(path) and os.access(path, os.X_OK) else '')\n"
    )
    env = dict(os.environ, AMENT_PREFIX_PATH=prefix_path)
    out = subprocess.run([sys.executable, "-c", script, executable], env=env, capture_output=True,
                         text=True, check=True).stdout.strip()
    return Path(out) if out else None


@pytest.fixture(scope="module")
def colcon_install(tmp_path_factory):
    colcon = VENV_BIN / "colcon"
    if not colcon.exists():
        pytest.fail("colcon is not installed in the venv; run `make setup`")
    work = tmp_path_factory.mktemp("colcon")
    result = subprocess.run(
        [str(colcon), "build", "--base-paths", str(REPO), "--packages-select", "bt_executor",
         "--build-base", str(work / "build"), "--install-base", str(work / "install")],
        cwd=work, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    return work / "install" / "bt_executor"


def test_there_are_executables_to_check():
    assert "q_learning" in declared_executables()


@pytest.mark.parametrize("executable", declared_executables())
def test_colcon_install_puts_each_executable_where_ros2_run_looks(colcon_install, executable):
    found = ros2_run_lookup(str(colcon_install), executable)
    assert found == colcon_install / "lib" / "bt_executor" / executable


@pytest.mark.parametrize("executable", declared_executables())
def test_make_setup_venv_is_a_ros2_run_prefix_too(executable):
    venv = VENV_BIN.parent
    assert ros2_run_lookup(str(venv), executable) == venv / "lib" / "bt_executor" / executable


def test_the_colcon_installed_q_learning_runs_from_its_install(colcon_install, tmp_path):
    site = next(colcon_install.glob("lib/python3*/site-packages"))
    env = dict(os.environ, PYTHONPATH=str(site), AMENT_PREFIX_PATH=str(colcon_install))
    out_file = tmp_path / "q.txt"
    result = subprocess.run([str(colcon_install / "lib/bt_executor/q_learning"), "--offline",
                             "--out", str(out_file)], env=env, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout.strip().splitlines()[-1])
    assert summary["converged"] is True and out_file.exists()


def test_installed_share_holds_config_and_matrices(colcon_install):
    share = colcon_install / "share" / "bt_executor"
    assert (share / "package.xml").exists()
    assert (share / "matrices" / "action_matrix.txt").exists()
    assert any((share / "config").glob("*.yaml"))
