"""render_tree: the mission tree of a Q-matrix's plan, one subtree per planned action
with names a person reads, drawn as an overview (the default), one picture per kind of
subtree, or whole; dot always, svg and png with Graphviz."""
import json
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import py_trees
import pytest

from bt_executor.mains import render_tree_main
from bt_executor.qtable.q_matrix_io import save_q_matrix
from bt_executor.qtable.training import train_offline
from bt_executor.trees import rendering

from chromium_page import CHROMIUM, INSTALL, HeadlessPage

ACTION_SUBTREES = r'^"(?:pink|green|blue) to tag \d" \['


@pytest.fixture(autouse=True)
def fresh_blackboard():
    py_trees.blackboard.Blackboard.clear()


@pytest.fixture(scope="session")
def course_q(tmp_path_factory):
    return save_q_matrix(tmp_path_factory.mktemp("q") / "q_matrix.txt", train_offline().q)


def _render(q_path, out, *extra):
    return render_tree_main.main(["--q-matrix", str(q_path), "--out", str(out), *extra])


def test_one_subtree_per_planned_action_in_plan_order(course_q, tmp_path, capsys):
    assert _render(course_q, tmp_path, "--format", "dot") == 0

    dot = (tmp_path / "mission_tree.dot").read_text()
    assert re.findall(ACTION_SUBTREES, dot, flags=re.M) == ['"pink to tag 3" [', '"green to tag 1" [',
                                                           '"blue to tag 2" [']
    assert '"When pink to tag 3 is next" -> "pink to tag 3";' in dot
    assert "plan: pink->3, green->1, blue->2" in capsys.readouterr().out


def test_another_plan_gives_other_subtrees(tmp_path):
    q_path = save_q_matrix(tmp_path / "q.txt", train_offline(goal=(1, 2, 3)).q)

    assert _render(q_path, tmp_path / "out", "--format", "dot") == 0

    dot = (tmp_path / "out" / "mission_tree.dot").read_text()
    assert re.findall(ACTION_SUBTREES, dot, flags=re.M) == ['"pink to tag 1" [', '"green to tag 2" [',
                                                           '"blue to tag 3" [']


def test_every_behaviour_is_its_own_node_in_the_graph(course_q):
    from bt_executor.mission.parameters import load_parameters
    from bt_executor.qtable.policy import Policy
    from bt_executor.qtable.q_matrix_io import load_q_matrix
    from bt_executor.trees.mission_tree import create_mission_tree

    root = create_mission_tree(load_parameters(), Policy(load_q_matrix(course_q)))
    graph = rendering.tree_graph(root)

    drawn = [node for node in graph.get_nodes() if node.get_name() not in ("graph", "node", "edge")]
    assert len(drawn) == sum(1 for _ in root.iterate())
    # Graphviz reads "a: b" as node a, port b: names must not carry a colon.
    assert not [node.name for node in root.iterate() if ":" in node.name]


def _labels(dot_file):
    """The labels of a dot file, their wrapped lines joined by spaces."""
    return [label.replace("\\n", " ") for label in re.findall(r'label="([^"]*)"', dot_file.read_text())]


def test_labels_are_plain_words_without_graph_asterisks(course_q, tmp_path):
    _render(course_q, tmp_path, "--format", "dot", "--level", "full")

    labels = _labels(tmp_path / "mission_tree.dot")
    assert "Look around for the pink tube" in labels and "Approach tag 3" in labels
    assert not [label for label in labels if label.endswith("*")]
    assert sum("(try, recover, try again)" in label for label in labels) >= 9


def test_the_overview_draws_data_gathering_the_safety_guard_and_one_box_per_action(course_q, tmp_path):
    assert _render(course_q, tmp_path, "--format", "dot") == 0

    labels = _labels(tmp_path / "mission_tree.dot")
    assert {"Gather data", "Detect tubes and tags", "Safety guard", "Hazard?"} <= set(labels)
    actions = [label for label in labels if re.match(r"(pink|green|blue) to tag \d \[", label)]
    assert len(actions) == 3 and all("see mission_tree_action]" in label for label in actions)
    assert "Look around for the pink tube" not in labels and len(labels) < 40
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mission_tree.dot"]


def test_subtrees_adds_one_picture_per_kind_of_subtree(course_q, tmp_path, capsys):
    assert _render(course_q, tmp_path, "--format", "dot", "--level", "subtrees") == 0

    kinds = ["action", "deliver", "fetch", "find", "grasp"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mission_tree.dot"] + [
        f"mission_tree_{kind}.dot" for kind in kinds]
    fetch = _labels(tmp_path / "mission_tree_fetch.dot")
    assert "Fetch the pink tube (try, recover, try again)" in fetch and "Re-search" in fetch
    assert any(label.startswith("Find the pink tube") and "see mission_tree_find]" in label for label in fetch)
    assert "Look around for the pink tube" not in fetch  # drawn in mission_tree_find instead
    assert "Look around for the pink tube" in _labels(tmp_path / "mission_tree_find.dot")
    assert "Open the gripper" in _labels(tmp_path / "mission_tree_grasp.dot")
    assert "Line up in front of tag 3" in _labels(tmp_path / "mission_tree_deliver.dot")
    assert "Start the action over" in _labels(tmp_path / "mission_tree_action.dot")
    assert capsys.readouterr().out.count("wrote ") == 6


def test_an_unknown_level_is_refused(course_q, tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_:
        _render(course_q, tmp_path, "--level", "everything")
    assert exit_.value.code == 2 and "overview" in capsys.readouterr().err


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz is not installed (apt install graphviz)")
def test_svg_and_png_with_graphviz(course_q, tmp_path):
    assert _render(course_q, tmp_path) == 0

    assert (tmp_path / "mission_tree.svg").read_text().lstrip().startswith(("<?xml", "<svg"))
    assert (tmp_path / "mission_tree.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz is not installed (apt install graphviz)")
def test_the_overview_and_subtree_pictures_fit_a_few_screens_at_100_percent(course_q, tmp_path):
    assert _render(course_q, tmp_path / "parts", "--level", "subtrees", "--format", "png") == 0
    assert _render(course_q, tmp_path / "full", "--level", "full", "--format", "png") == 0

    sizes = {path.name: _png_size(path) for path in sorted((tmp_path / "parts").glob("*.png"))}
    assert len(sizes) == 6
    # The whole tree in one picture is what nobody can read; each part is a fraction of it.
    full_width, full_height = _png_size(tmp_path / "full" / "mission_tree.png")
    for name, (width, height) in sizes.items():
        assert width <= 2800 and height <= 1200, (name, width, height)
        assert width * height < full_width * full_height / 8, name


def _png_size(path):
    header = path.read_bytes()[16:24]
    return int.from_bytes(header[:4], "big"), int.from_bytes(header[4:], "big")


@pytest.mark.parametrize("formats", ["dot,svg", "svg", "png"])
def test_without_graphviz_the_dot_file_is_written_the_message_says_what_to_install_and_the_exit_is_2(
        course_q, tmp_path, capsys, monkeypatch, formats):
    monkeypatch.setattr(rendering.shutil, "which", lambda program: None)

    assert _render(course_q, tmp_path, "--format", formats) == 2

    assert (tmp_path / "mission_tree.dot").exists() and sorted(p.name for p in tmp_path.iterdir()) == [
        "mission_tree.dot"]
    captured = capsys.readouterr()
    assert f"wrote {tmp_path / 'mission_tree.dot'}" in captured.out
    assert captured.err.count("\n") == 1 and captured.err.startswith("render_tree: Graphviz's 'dot' program is "
                                                                     "not installed")
    assert "install Graphviz (e.g. apt install graphviz)" in captured.err


def test_without_graphviz_every_level_writes_its_dot_files_and_exits_2(course_q, tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(rendering.shutil, "which", lambda program: None)

    assert _render(course_q, tmp_path, "--level", "subtrees", "--format", "png") == 2

    assert len(list(tmp_path.glob("*.dot"))) == 6 and not list(tmp_path.glob("*.png"))
    assert "install Graphviz (e.g. apt install graphviz) for png" in capsys.readouterr().err


def test_a_bad_q_matrix_is_refused_naming_the_file(tmp_path, capsys):
    bad = tmp_path / "broken.txt"
    bad.write_text("1 2 3\n")

    assert _render(bad, tmp_path / "out") == 2

    message = capsys.readouterr().err
    assert message.startswith("render_tree: ") and "broken.txt" in message and "Traceback" not in message
    assert not (tmp_path / "out" / "mission_tree.dot").exists()


def test_an_unknown_format_is_refused(course_q, tmp_path, capsys):
    assert _render(course_q, tmp_path, "--format", "dot,jpeg") == 2
    assert "choose from dot, svg, png" in capsys.readouterr().err


@pytest.mark.skipif(shutil.which("dot") is None,
                    reason="py-trees-render always writes png and svg: install Graphviz (apt install graphviz)")
def test_py_trees_render_draws_the_default_tree(tmp_path):
    render = Path(sys.executable).parent / "py-trees-render"
    result = subprocess.run([str(render), "bt_executor.trees.mission_tree.create_root"], cwd=tmp_path,
                            capture_output=True, text=True, timeout=120)

    assert result.returncode == 0, result.stderr
    assert '"pink to tag 3"' in (tmp_path / "mission_at_most_1500_s.dot").read_text()


# Per node of a Graphviz svg as Chromium lays it out: its label, whether every line
# of the label lies inside the node's shape, and the smallest font size in px.
_NODES_AS_DRAWN = """((url) => {
  const svg = document.documentElement;
  if (location.href !== url || !svg || svg.tagName !== "svg" || document.readyState !== "complete") return null;
  const inside = (inner, outer) => inner.x >= outer.x - 1 && inner.y >= outer.y - 1
    && inner.x + inner.width <= outer.x + outer.width + 1 && inner.y + inner.height <= outer.y + outer.height + 1;
  return {
    width: svg.width.baseVal.value, height: svg.height.baseVal.value,
    nodes: Array.from(document.querySelectorAll("g.node")).map(node => {
      const shape = node.querySelector("polygon, ellipse, path").getBBox();
      const lines = Array.from(node.querySelectorAll("text"));
      return { label: lines.map(line => line.textContent).join(" "),
               fits: lines.every(line => inside(line.getBBox(), shape)),
               font: Math.min(...lines.map(line => parseFloat(getComputedStyle(line).fontSize))) };
    }),
  };
})"""


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz is not installed (apt install graphviz)")
@pytest.mark.skipif(CHROMIUM is None, reason=INSTALL)
def test_in_headless_chromium_every_label_fits_its_box_at_a_readable_size(course_q, tmp_path):
    assert _render(course_q, tmp_path / "parts", "--level", "subtrees", "--format", "svg") == 0
    pictures = sorted((tmp_path / "parts").glob("*.svg"))
    assert len(pictures) == 6

    page = HeadlessPage("about:blank", tmp_path / "profile")
    try:
        drawn_pictures = {}
        for picture in pictures:
            page.navigate(picture.as_uri())
            drawn_pictures[picture] = _wait_until_drawn(page, picture.as_uri())
    finally:
        page.kill()
    for picture, drawn in drawn_pictures.items():
        dot = (tmp_path / "parts" / f"{picture.stem}.dot").read_text()
        dot_labels = sorted(label.replace("\\n", " ") for label in re.findall(r'label="([^"]+)"', dot))
        assert len(drawn["nodes"]) >= 5, picture.name
        # Every node the dot file names is drawn, with its whole label.
        assert sorted(node["label"] for node in drawn["nodes"]) == dot_labels, picture.name
        assert drawn["width"] <= 2800 and drawn["height"] <= 1200, (picture.name, drawn["width"], drawn["height"])
        for node in drawn["nodes"]:
            assert node["fits"], (picture.name, node["label"])
            assert node["font"] >= 11, (picture.name, node["label"], node["font"])


def _wait_until_drawn(page, url, timeout_s=60.0):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        drawn = page.evaluate(f"{_NODES_AS_DRAWN}({json.dumps(url)})")
        if drawn:
            return drawn
        time.sleep(0.2)
    raise AssertionError("the svg did not load in Chromium")
