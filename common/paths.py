"""Where the package's shipped files (config defaults, course matrices) live.

From a source checkout (``pip install -e``) they are the repository's own
``config/`` and ``matrices/``; from an installed package (``colcon build``) they are
in ``share/bt_executor`` under the prefix the ament index names.
"""
from __future__ import annotations

import sys
from pathlib import Path

_SOURCE_ROOT = Path(__file__).resolve().parents[1]


def share_dir() -> Path:
    """Returns the folder holding ``config/`` and ``matrices/``."""
    if (_SOURCE_ROOT / "config").is_dir() and (_SOURCE_ROOT / "package.xml").is_file():
        return _SOURCE_ROOT
    from ament_index_python.packages import get_package_share_directory

    return Path(get_package_share_directory("bt_executor"))


def config_file(name: str) -> Path:
    """Returns the path of a shipped default configuration file, e.g. ``perception.yaml``."""
    return share_dir() / "config" / name


def matrices_dir() -> Path:
    """Returns the folder of the course's matrix files shipped with the package."""
    return share_dir() / "matrices"


def package_share(package: str) -> Path:
    """Returns the share folder of an installed ROS package.

    The ament index answers on a sourced ROS installation; in the project's venv no
    ``AMENT_PREFIX_PATH`` is set, and the wheels install under the venv's own prefix.
    """
    from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

    try:
        return Path(get_package_share_directory(package))
    except (PackageNotFoundError, OSError, LookupError):
        candidate = Path(sys.prefix) / "share" / package
        if candidate.is_dir():
            return candidate
        raise LookupError(f"ROS package {package!r} is not installed (no share/{package})") from None
