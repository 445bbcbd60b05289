"""Pictures of a tree: Graphviz dot always, svg and png when Graphviz is installed.

The graph is py_trees' own (``py_trees.display.dot_tree``) with two touches for a
reader: names that repeat in the tree are shown without the asterisks py_trees adds
to keep graph nodes apart, and escalating-recovery nodes are drawn as such.
"""
from __future__ import annotations

import shutil
from pathlib import Path

import py_trees
import pydot

from bt_executor.common.atomic_files import atomic_write_bytes
from bt_executor.trees.recovery import EscalatingRecovery

FORMATS = ("dot", "svg", "png")


class GraphvizMissing(RuntimeError):
    """svg or png were asked for but Graphviz's ``dot`` program is not installed.

    Args:
        message: what is missing and what to install.
        written: the files written all the same (the dot file).
    """

    def __init__(self, message: str, written: list[Path]) -> None:
        super().__init__(message)
        self.written = written


def tree_graph(root: py_trees.behaviour.Behaviour) -> pydot.Dot:
    """Returns the tree as a pydot graph, labelled for a person to read."""
    graph = py_trees.display.dot_tree(root)
    behaviours = _graph_names(root)
    for node in graph.get_nodes():
        name = node.get_name().strip('"')
        behaviour = behaviours.get(name)
        if behaviour is None:
            continue
        label = (node.get_label() or name).strip('"').rstrip("*")
        if isinstance(behaviour, EscalatingRecovery):
            node.set_shape("doubleoctagon")
            node.set_fillcolor("lightpink")
            label += "\\n(try, recover, try again)"
        node.set_label(f'"{label}"')
    return graph


def graphviz_available() -> bool:
    """True when Graphviz's ``dot`` program is on the PATH."""
    return shutil.which("dot") is not None


def render_tree(root: py_trees.behaviour.Behaviour, out_dir: str | Path, formats: tuple[str, ...] = FORMATS,
                name: str = "mission_tree") -> list[Path]:
    """Writes the tree's picture in each of ``formats`` (atomically) under ``out_dir``.

    Args:
        root: the tree.
        out_dir: the folder to write to (created if missing).
        formats: any of ``dot``, ``svg``, ``png``; dot needs nothing installed.
        name: the files' name without extension.

    Returns:
        The files written.

    Raises:
        ValueError: an unknown format.
        GraphvizMissing: svg or png asked for without Graphviz; the dot file is
            written first all the same.
    """
    unknown = [fmt for fmt in formats if fmt not in FORMATS]
    if unknown:
        raise ValueError(f"unknown format {unknown[0]!r}; choose from {', '.join(FORMATS)}")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    graph = tree_graph(root)
    written = [atomic_write_bytes(out_dir / f"{name}.dot", graph.to_string().encode())]
    pictures = [fmt for fmt in formats if fmt != "dot"]
    if pictures and not graphviz_available():
        raise GraphvizMissing(f"Graphviz's 'dot' program is not installed, so only {written[0]} was written; "
                              f"install Graphviz (e.g. apt install graphviz) for {' and '.join(pictures)}", written)
    for fmt in pictures:
        written.append(atomic_write_bytes(out_dir / f"{name}.{fmt}", graph.create(prog="dot", format=fmt)))
    return written


def _graph_names(root: py_trees.behaviour.Behaviour) -> dict[str, py_trees.behaviour.Behaviour]:
    """The graph node name py_trees gives each behaviour (repeats get asterisks),
    assigned in the same order as ``dot_tree`` does."""
    names = {root.name: root}

    def visit(parent: py_trees.behaviour.Behaviour) -> None:
        for child in parent.children:
            name = child.name
            while name in names:
                name += "*"
            names[name] = child
            if child.children:
                visit(child)

    visit(root)
    return names
