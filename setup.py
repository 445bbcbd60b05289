"""ament_python package bt_executor.

The product's folders sit at the repository root (``qtable/``, ``perception/``,
``behaviours/``, ...) and install as sub-packages of ``bt_executor`` so that no
generic top-level name such as ``trees`` is claimed in a user's environment.

Each of them is reached through a committed symlink ``bt_executor/<folder>`` ->
``../<folder>``, so the import tree ``bt_executor.qtable`` exists on disk as it
is. A ``package_dir`` mapping would say the same to setuptools, but
``colcon build --symlink-install`` refuses a mapping of ``bt_executor`` onto
itself and, in develop mode, puts only the ``bt_executor`` folder on PYTHONPATH,
where mapped sub-packages are not found.
"""
import glob
import os

from setuptools import find_packages, setup

PACKAGE = "bt_executor"
SUBPACKAGES = ("common", "qtable", "perception", "motion", "robot", "mission", "behaviours", "trees", "sim", "report",
               "live", "ros", "harness", "mains")

EXECUTABLES = {
    "bt_executor": "bt_executor.mains.executor_main:main",
    "q_learning": "bt_executor.mains.q_learning_main:main",
    "reward_simulator": "bt_executor.mains.reward_simulator_main:main",
    "world_sim": "bt_executor.mains.world_sim_main:main",
    "mission_sim": "bt_executor.mains.mission_sim_main:main",
    "render_tree": "bt_executor.mains.render_tree_main:main",
    "detect_image": "bt_executor.mains.detect_image_main:main",
    "calibrate_colour": "bt_executor.mains.calibrate_colour_main:main",
    "bt_operator": "bt_executor.mains.operator_main:main",
}


def _existing_executables():
    """Only modules that exist are installed, so a partial checkout still builds."""
    found = []
    for name, target in EXECUTABLES.items():
        module = target.split(":")[0].split(".")[-1]
        if os.path.exists(os.path.join(os.path.dirname(os.path.abspath(__file__)), PACKAGE, "mains", module + ".py")):
            found.append(f"{name} = {target}")
    return found


def _check_subpackage_links():
    """A folder added to SUBPACKAGES without its link would silently not install."""
    here = os.path.dirname(os.path.abspath(__file__))
    for sub in SUBPACKAGES:
        link = os.path.join(here, PACKAGE, sub)
        # colcon's develop step runs from its build folder, which holds only the
        # ``bt_executor`` link: the top-level folders are not there to check.
        if os.path.isdir(os.path.join(here, sub)) and not os.path.islink(link):
            raise SystemExit(f"setup.py: {PACKAGE}/{sub} must be a symlink to ../{sub} "
                             f"(ln -s ../{sub} {PACKAGE}/{sub})")


_check_subpackage_links()

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(include=[PACKAGE, PACKAGE + ".*"]),
    package_data={PACKAGE + ".report": ["templates/*.html.j2"], PACKAGE + ".live": ["static/*"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
        ("share/" + PACKAGE + "/config", sorted(glob.glob("config/*.yaml"))),
        ("share/" + PACKAGE + "/matrices", sorted(glob.glob("matrices/*.txt"))),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="bt_executor developers",
    maintainer_email="dev@bt-executor.invalid",
    description="Q-learning of tube-to-tag assignments and a py_trees mission executor for TurtleBot 4 + OpenMANIPULATOR-X.",
    license="Apache-2.0",
    entry_points={"console_scripts": _existing_executables()},
)
