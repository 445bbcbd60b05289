"""Where the package's shipped files (config defaults, course matrices) live.

From a source checkout (``pip install -e``) they are the repository's own
``config/`` and ``matrices/``; from an installed package (``colcon build``) they are
in ``share/bt_executor`` under the prefix the ament index names.
"""
from __future__ import annotations

import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Optional

_SOURCE_ROOT = Path(__file__).resolve().parents[1]
# The folder ``config_file`` answers from instead of the shipped ``config/`` while
# ``config_folder`` is in force: a campaign's worker runs on the files it was sent.
_config_override: Optional[Path] = None


def share_dir() -> Path:
    """Returns the folder holding ``config/`` and ``matrices/``."""
    if (_SOURCE_ROOT / "config").is_dir() and (_SOURCE_ROOT / "package.xml").is_file():
        return _SOURCE_ROOT
    from ament_index_python.packages import get_package_share_directory

    return Path(get_package_share_directory("bt_executor"))


def config_dir() -> Path:
    """Returns the folder of the default configuration files: the shipped ``config/``, or
    the folder ``config_folder`` put in force."""
    return _config_override if _config_override is not None else share_dir() / "config"


def config_file(name: str) -> Path:
    """Returns the path of a default configuration file, e.g. ``perception.yaml``."""
    return config_dir() / name


@contextmanager
def config_folder(folder: str | Path) -> Iterator[Path]:
    """Makes ``config_file`` answer from ``folder`` for the duration of the block.

    Not for threads: one process runs one mission at a time on one set of files.
    """
    global _config_override
    previous, _config_override = _config_override, Path(folder)
    try:
        yield _config_override
    finally:
        _config_override = previous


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
