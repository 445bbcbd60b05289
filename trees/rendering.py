"""Pictures of a tree: Graphviz dot always, svg and png when Graphviz is installed.

The graph is py_trees' own (``py_trees.display.dot_tree``) with touches for a reader:
names that repeat in the tree are shown without the asterisks py_trees adds to keep
graph nodes apart, escalating-recovery nodes are drawn as such, and a blackbox drawn
collapsed says how much it holds and which picture shows it.

The whole mission tree (over 300 behaviours) cannot be read in one picture, so it is
drawn at three levels, with py_trees' blackbox levels (set by the subtree factories):

- ``overview``: data gathering, the safety guard and one box per planned action;
- ``subtrees``: the overview and one picture per kind of subtree (action, fetch,
  deliver, find, grasp), each with the subtrees inside it collapsed;
- ``full``: every behaviour, only on request.
"""
from __future__ import annotations

import shutil
import textwrap
from pathlib import Path
from typing import Iterator

import py_trees
import pydot

from bt_executor.common.atomic_files import atomic_write_bytes
from bt_executor.trees.recovery import EscalatingRecovery

FORMATS = ("dot", "svg", "png")
LEVELS = ("overview", "subtrees", "full")

Behaviour = py_trees.behaviour.Behaviour
BlackBoxLevel = py_trees.common.BlackBoxLevel
VisibilityLevel = py_trees.common.VisibilityLevel

# Labels wrapped to this many characters and drawn at this size (points; 96 dpi
# png) read at 100 % without making the pictures wide.
_WRAP = 30
_FONT_SIZE = 11
# A picture rooted at a blackbox of one level draws the blackboxes nested in it
# collapsed: it is drawn at the next visibility down.
_INSIDE = {BlackBoxLevel.BIG_PICTURE: VisibilityLevel.COMPONENT,
           BlackBoxLevel.COMPONENT: VisibilityLevel.DETAIL,
           BlackBoxLevel.DETAIL: VisibilityLevel.ALL}


class GraphvizMissing(RuntimeError):
    """svg or png were asked for but Graphviz's ``dot`` program is not installed.

    Args:
        message: what is missing and what to install.
        written: the files written all the same (the dot files).
    """

    def __init__(self, message: str, written: list[Path]) -> None:
        super().__init__(message)
        self.written = written


def subtree_kind(subtree: Behaviour) -> str:
    """The kind of a blackbox, which its picture is named by: ``action`` for an
    action subtree (big picture), else the first word of its name (``fetch``,
    ``deliver``, ``find``, ``grasp``)."""
    if subtree.blackbox_level == BlackBoxLevel.BIG_PICTURE:
        return "action"
    return subtree.name.split()[0].lower()


def subtree_kinds(root: Behaviour) -> dict[str, Behaviour]:
    """Returns the first blackbox of each kind under ``root``, in the tree's order:
    the others of a kind differ only in colour and tag."""
    kinds: dict[str, Behaviour] = {}
    for node in _preorder(root):
        if node is not root and node.blackbox_level != BlackBoxLevel.NOT_A_BLACKBOX:
            kinds.setdefault(subtree_kind(node), node)
    return kinds


def tree_graph(root: Behaviour, visibility_level: VisibilityLevel = VisibilityLevel.ALL,
               name: str = "mission_tree") -> pydot.Dot:
    """Returns the tree as a pydot graph, labelled for a person to read.

    Args:
        root: the tree (or a subtree).
        visibility_level: blackboxes at or below it are drawn as one box (py_trees'
            rule); ``ALL`` draws every behaviour.
        name: the pictures' file name, which a collapsed box points to
            (``<name>_<kind>``).
    """
    graph = py_trees.display.dot_tree(root, visibility_level=visibility_level)
    # Left to right, a tree grows down the page by its leaves: a screen holds that
    # better than a row of every leaf side by side.
    graph.set_rankdir("LR")
    graph.set_nodesep("0.15")
    graph.set_ranksep("0.3")
    behaviours = _graph_names(root, visibility_level)
    for node in graph.get_nodes():
        behaviour = behaviours.get(node.get_name().strip('"'))
        if behaviour is None:
            continue
        # The plain name, wrapped: py_trees' label prefixes symbols many fonts lack.
        lines = textwrap.wrap(behaviour.name, width=_WRAP)
        node.set_fontsize(_FONT_SIZE)
        if behaviour.blackbox_level != BlackBoxLevel.NOT_A_BLACKBOX:
            # py_trees draws blackboxes dark with a coloured font, unreadable on the pink below.
            node.set_fillcolor("lightgrey")
            node.set_fontcolor("black")
        if isinstance(behaviour, EscalatingRecovery):
            node.set_shape("doubleoctagon")
            node.set_fillcolor("lightpink")
            lines.append("(try, recover, try again)")
        if behaviour is not root and behaviour.children and _collapsed(behaviour, visibility_level):
            inside = sum(1 for _ in behaviour.iterate()) - 1
            lines.append(f"[{inside} behaviours: see {name}_{subtree_kind(behaviour)}]")
            node.set_style("filled,bold,dashed")
        node.set_label('"' + "\\n".join(lines) + '"')
    return graph


def tree_pictures(root: Behaviour, level: str = "full", name: str = "mission_tree") -> dict[str, pydot.Dot]:
    """Returns the graphs a level draws, by file name (without extension).

    ``name`` is the overview (or, at ``full``, the whole tree); ``subtrees`` adds
    ``<name>_<kind>`` for each kind of subtree.

    Raises:
        ValueError: an unknown level.
    """
    if level not in LEVELS:
        raise ValueError(f"unknown level {level!r}; choose from {', '.join(LEVELS)}")
    if level == "full":
        return {name: tree_graph(root, VisibilityLevel.ALL, name)}
    pictures = {name: tree_graph(root, VisibilityLevel.BIG_PICTURE, name)}
    if level == "subtrees":
        for kind, subtree in subtree_kinds(root).items():
            pictures[f"{name}_{kind}"] = tree_graph(subtree, _INSIDE[subtree.blackbox_level], name)
    return pictures


def graphviz_available() -> bool:
    """True when Graphviz's ``dot`` program is on the PATH."""
    return shutil.which("dot") is not None


def render_tree(root: Behaviour, out_dir: str | Path, formats: tuple[str, ...] = FORMATS,
                name: str = "mission_tree", level: str = "full") -> list[Path]:
    """Writes the tree's pictures at ``level`` in each of ``formats`` (atomically)
    under ``out_dir``.

    Args:
        root: the tree.
        out_dir: the folder to write to (created if missing).
        formats: any of ``dot``, ``svg``, ``png``; dot needs nothing installed.
        name: the main picture's file name without extension (see ``tree_pictures``).
        level: ``overview``, ``subtrees`` or ``full``.

    Returns:
        The files written.

    Raises:
        ValueError: an unknown format or level.
        GraphvizMissing: svg or png asked for without Graphviz; the dot files are
            written first all the same.
    """
    unknown = [fmt for fmt in formats if fmt not in FORMATS]
    if unknown:
        raise ValueError(f"unknown format {unknown[0]!r}; choose from {', '.join(FORMATS)}")
    pictures = tree_pictures(root, level, name)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = [atomic_write_bytes(out_dir / f"{stem}.dot", graph.to_string().encode())
               for stem, graph in pictures.items()]
    images = [fmt for fmt in formats if fmt != "dot"]
    if images and not graphviz_available():
        raise GraphvizMissing(f"Graphviz's 'dot' program is not installed, so only {', '.join(map(str, written))} "
                              f"{'was' if len(written) == 1 else 'were'} written; install Graphviz "
                              f"(e.g. apt install graphviz) for {' and '.join(images)}", written)
    for stem, graph in pictures.items():
        for fmt in images:
            written.append(atomic_write_bytes(out_dir / f"{stem}.{fmt}", graph.create(prog="dot", format=fmt)))
    return written


def _collapsed(behaviour: Behaviour, visibility_level: VisibilityLevel) -> bool:
    """py_trees' rule in ``dot_tree``: children are drawn only below a level above the picture's."""
    return not visibility_level < behaviour.blackbox_level


def _preorder(root: Behaviour) -> Iterator[Behaviour]:
    yield root
    for child in root.children:
        yield from _preorder(child)


def _graph_names(root: Behaviour, visibility_level: VisibilityLevel) -> dict[str, Behaviour]:
    """The graph node name py_trees gives each drawn behaviour (repeats get
    asterisks), assigned in the same order as ``dot_tree`` does."""
    names = {root.name: root}

    def visit(parent: Behaviour) -> None:
        if _collapsed(parent, visibility_level):
            return
        for child in parent.children:
            name = child.name
            while name in names:
                name += "*"
            names[name] = child
            if child.children:
                visit(child)

    visit(root)
    return names
