"""The course's three matrix files: ``actions.txt``, ``states.txt``, ``action_matrix.txt``.

Each holds integers separated by one space, one row per line, as the course's
starter code wrote them.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from bt_executor.common.atomic_files import atomic_write_text
from bt_executor.common.input_files import read_input_text
from bt_executor.qtable import world_model

ACTIONS_FILE = "actions.txt"
STATES_FILE = "states.txt"
ACTION_MATRIX_FILE = "action_matrix.txt"


class CourseFileError(ValueError):
    """A course matrix file is missing or malformed; the message names file and line."""


def generated_tables() -> dict[str, np.ndarray]:
    """Returns the three tables as the rules generate them, keyed by file name."""
    return {
        ACTIONS_FILE: np.array(world_model.all_actions(), dtype=np.int64),
        STATES_FILE: np.array(world_model.all_states(), dtype=np.int64),
        ACTION_MATRIX_FILE: world_model.build_action_matrix(),
    }


def write_integer_table(path: Path, table: np.ndarray) -> None:
    """Writes ``table`` atomically as space-separated integers, one row per line."""
    text = "".join(" ".join(str(int(v)) for v in row) + "\n" for row in table)
    atomic_write_text(Path(path), text)


def write_course_files(folder: Path) -> None:
    """Writes the three course files into ``folder``."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    for name, table in generated_tables().items():
        write_integer_table(folder / name, table)


def read_integer_table(path: Path, columns: int, rows: int) -> np.ndarray:
    """Reads a table of integers, checking its shape.

    Raises:
        CourseFileError: naming the file and line for a missing file, text, or a wrong shape.
    """
    path = Path(path)
    try:
        lines = read_input_text(path).splitlines()
    except FileNotFoundError:
        raise CourseFileError(f"{path}: file not found") from None
    except OSError as error:
        raise CourseFileError(f"{path}: cannot be read ({error.strerror})") from None
    except UnicodeDecodeError:
        raise CourseFileError(f"{path}: not a text file") from None
    lines = [line for line in lines if line.strip()]
    if len(lines) != rows:
        raise CourseFileError(f"{path}: expected {rows} rows, found {len(lines)}")
    table = np.zeros((rows, columns), dtype=np.int64)
    for number, line in enumerate(lines, start=1):
        fields = line.split()
        if len(fields) != columns:
            raise CourseFileError(f"{path} line {number}: expected {columns} values, found {len(fields)}")
        for column, field in enumerate(fields):
            try:
                table[number - 1, column] = int(field)
            except ValueError:
                raise CourseFileError(f"{path} line {number}: {field!r} is not an integer") from None
    return table


def load_task_model(folder: Path) -> world_model.TaskModel:
    """Loads a user's ``matrices/`` folder (the course's files) into a task model.

    Raises:
        CourseFileError: when a file is missing or malformed, or the three files disagree.
    """
    folder = Path(folder)
    actions = read_integer_table(folder / ACTIONS_FILE, columns=2, rows=world_model.NUM_ACTIONS)
    states = read_integer_table(folder / STATES_FILE, columns=3, rows=world_model.NUM_STATES)
    matrix = read_integer_table(folder / ACTION_MATRIX_FILE, columns=world_model.NUM_STATES,
                                rows=world_model.NUM_STATES)
    for number, (colour, tag) in enumerate(actions, start=1):
        if world_model.action_of(number - 1) != (colour, tag):
            raise CourseFileError(
                f"{folder / ACTIONS_FILE} line {number}: '{colour} {tag}' does not follow the "
                "course numbering action = 3*colour + (tag-1)")
    for number, row in enumerate(states, start=1):
        if world_model.state_positions(number - 1) != tuple(int(v) for v in row):
            raise CourseFileError(
                f"{folder / STATES_FILE} line {number}: '{' '.join(map(str, row))}' does not follow "
                "the course numbering state = pink + 4*green + 16*blue")
    bad = np.argwhere((matrix < -1) | (matrix >= world_model.NUM_ACTIONS))
    if len(bad):
        row, column = bad[0]
        raise CourseFileError(
            f"{folder / ACTION_MATRIX_FILE} line {row + 1}: value {matrix[row, column]} in column "
            f"{column + 1} is not an action 0..8 or -1")
    task = world_model.TaskModel(matrix)
    if not _reaches_all_placed(task):
        # Learning and planning would have nothing to choose from (numpy's "high <= 0").
        raise CourseFileError(
            f"{folder / ACTION_MATRIX_FILE}: no sequence of actions leads from state (0, 0, 0) to every "
            "object at a tag (a line of only -1 allows no action from that state); "
            "the course's file is in the package's matrices/ folder")
    return task


def _reaches_all_placed(task: world_model.TaskModel) -> bool:
    """True when some state with all three objects placed can be reached from the origin."""
    seen, frontier = {world_model.ORIGIN_STATE}, [world_model.ORIGIN_STATE]
    while frontier:
        state = frontier.pop()
        if all(world_model.state_positions(state)):
            return True
        for following in task.next_state[state][task.valid[state]]:
            if int(following) not in seen:
                seen.add(int(following))
                frontier.append(int(following))
    return False
