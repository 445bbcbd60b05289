"""The timeline labels a bar only where its name fits inside it, and numbers each
recovery, so no label overlaps another or is cut."""
import re

from bt_executor.report.timeline import Span
from bt_executor.report.timeline_plot import draw_timeline


def _texts(svg: bytes) -> list[str]:
    # Matplotlib draws text as glyph paths, each text preceded by a comment holding it.
    return [text.strip() for text in re.findall(r"<!-- (.*?) -->", svg.decode())]


def test_a_name_is_drawn_only_on_a_bar_wide_enough_for_it():
    spans = [Span(0.0, 100.0, "Fetch the pink tube", 1), Span(100.0, 100.5, "Approach tag 3", 1),
             Span(0.0, 30.0, "Find the pink tube", 2)]

    texts = _texts(draw_timeline(spans, []))

    assert "Fetch the pink tube" in texts and "Find the pink tube" in texts
    assert "Approach tag 3" not in texts  # half a second of 100: listed in the page's table instead
    assert {"depth 1", "depth 2", "mission time (s)"} <= set(texts)


def test_each_recovery_gets_its_number_even_when_close_together():
    spans = [Span(0.0, 100.0, "pink to tag 3", 1)]
    recoveries = [{"time": 40.0}, {"time": 40.2}, {"time": 40.4}, {"time": 90.0}]

    svg = draw_timeline(spans, recoveries)

    assert [text for text in _texts(svg) if text in {"1", "2", "3", "4"}] == ["1", "2", "3", "4"]
    # Close numbers go up a tier each: the picture is taller than with one recovery.
    single = draw_timeline(spans, recoveries[:1])
    height = lambda picture: float(re.search(rb'height="([\d.]+)pt"', picture).group(1))  # noqa: E731
    assert height(svg) > height(single)
