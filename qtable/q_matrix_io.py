"""Reading and writing ``q_matrix.txt``: 64 rows (states) by 9 columns (actions).

Earlier solutions wrote the matrix whitespace separated or comma separated (numpy
``savetxt`` or CSV); both load, with or without a byte order mark. Writing is atomic.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from bt_executor.common.atomic_files import atomic_write_text
from bt_executor.common.input_files import read_input_text
from bt_executor.qtable.world_model import NUM_ACTIONS, NUM_STATES


class QMatrixError(ValueError):
    """``q_matrix.txt`` is missing or malformed; the message names the file and the line."""


def load_q_matrix(path: str | Path) -> np.ndarray:
    """Loads a Q-matrix file.

    Args:
        path: the file, whitespace or comma separated, one state per line.

    Returns:
        A 64x9 float array.

    Raises:
        QMatrixError: for a missing, unreadable or empty file, one that is not a regular
            file or is too large, text, NaN or infinity, or a wrong number of rows or columns.
    """
    path = Path(path)
    try:
        text = read_input_text(path)
    except FileNotFoundError:
        raise QMatrixError(f"{path}: Q-matrix file not found") from None
    except (OSError, UnicodeDecodeError) as error:
        raise QMatrixError(f"{path}: Q-matrix file cannot be read ({error})") from None
    rows: list[list[float]] = []
    for number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        fields = stripped.replace(",", " ").split()
        if len(fields) != NUM_ACTIONS:
            raise QMatrixError(f"{path} line {number}: expected {NUM_ACTIONS} values (one per action), "
                               f"found {len(fields)}")
        values = []
        for column, field in enumerate(fields, start=1):
            try:
                value = float(field)
            except ValueError:
                raise QMatrixError(f"{path} line {number} column {column}: {field!r} is not a number") from None
            if not math.isfinite(value):
                raise QMatrixError(f"{path} line {number} column {column}: {field!r} is not a finite number")
            values.append(value)
        rows.append(values)
    if not rows:
        raise QMatrixError(f"{path}: Q-matrix file is empty")
    if len(rows) != NUM_STATES:
        raise QMatrixError(f"{path}: expected {NUM_STATES} rows (one per state), found {len(rows)}")
    return np.array(rows, dtype=float)


def save_q_matrix(path: str | Path, q_matrix: np.ndarray) -> Path:
    """Writes a 64x9 Q-matrix atomically, space separated, one state per line.

    Returns:
        The path written.
    """
    q_matrix = np.asarray(q_matrix, dtype=float)
    if q_matrix.shape != (NUM_STATES, NUM_ACTIONS):
        raise ValueError(f"a Q-matrix is {NUM_STATES}x{NUM_ACTIONS}, not {q_matrix.shape[0]}x{q_matrix.shape[1]}")
    if not np.all(np.isfinite(q_matrix)):
        raise ValueError("a Q-matrix to save must hold finite numbers only")
    text = "".join(" ".join(format(float(v), ".12g") for v in row) + "\n" for row in q_matrix)
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(Path(path), text)
    return Path(path)
