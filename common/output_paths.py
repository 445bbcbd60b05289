"""Output paths checked before the work starts, so a long run never ends unable to save its results."""
from __future__ import annotations

import os
import tempfile
from pathlib import Path


class OutputPathError(ValueError):
    """An output path that cannot be written; the text names the option and says why."""


def file_in(given: str | Path, default_name: str) -> Path:
    """Returns the file an option names: ``given`` itself, or ``default_name`` inside it
    when ``given`` is a folder (an existing one, or one written with a trailing slash).

    Args:
        given: the option's value as typed (a ``Path`` has already lost any trailing slash).
        default_name: the file's name inside a folder, e.g. ``q_matrix.txt``.
    """
    text = os.fspath(given)
    if text.endswith(os.sep) or Path(text).is_dir():
        return Path(text) / default_name
    return Path(text)


def check_writable_folder(folder: str | Path, option: str) -> Path:
    """Creates ``folder`` if needed and proves a file can be written in it.

    Args:
        folder: the output folder.
        option: the option or parameter that named it, for the message (e.g. ``--out``).

    Returns:
        The folder.

    Raises:
        OutputPathError: the folder is a file, cannot be created, or cannot be written.
    """
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise OutputPathError(f"{option} {folder} is a file, not a folder")
    problem = _write_problem(folder)
    if problem:
        raise OutputPathError(f"{option} {folder}: cannot write there ({problem})")
    return folder


def check_writable_file(path: str | Path, option: str) -> Path:
    """Checks that the file ``path`` can be written (its folder is created if needed).

    Raises:
        OutputPathError: ``path`` is a folder, its folder is a file, or its folder cannot be written.
    """
    path = Path(path)
    if path.is_dir():
        raise OutputPathError(f"{option} {path} is a folder, not a file")
    if path.parent.exists() and not path.parent.is_dir():
        raise OutputPathError(f"{option} {path}: {path.parent} is a file, not a folder")
    problem = _write_problem(path.parent)
    if problem:
        raise OutputPathError(f"{option} {path}: cannot write in {path.parent} ({problem})")
    return path


def _write_problem(folder: Path) -> str | None:
    """Creates ``folder`` if needed and writes a file in it; returns why that failed, or ``None``."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        # Only a real write answers for root, read-only mounts and /proc alike.
        handle, probe = tempfile.mkstemp(dir=folder, prefix=".write_check.")
        os.close(handle)
        os.unlink(probe)
    except OSError as error:
        return error.strerror or str(error)
    return None
