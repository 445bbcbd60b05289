"""How far a campaign has got: missions done of all, failures so far, and the time left.

On a terminal one bar is redrawn in place as missions finish; in a log (a pipe, a
file, CI) each finished mission adds one line, so the log reads top to bottom.
"""
from __future__ import annotations

import time
from typing import Callable, Optional, TextIO

_BAR_WIDTH = 30


class CampaignProgress:
    """Shows a campaign's progress after each finished mission.

    Args:
        total: the missions of the campaign, resumed ones included.
        stream: where the progress goes.
        done: missions finished before this run (a resumed campaign).
        failed: failures among them.
        clock: wall seconds (``time.monotonic`` by default).
    """

    def __init__(self, total: int, stream: TextIO, done: int = 0, failed: int = 0,
                 clock: Optional[Callable[[], float]] = None) -> None:
        self.total = total
        self.stream = stream
        self.done = done
        self.failed = failed
        self._resumed = done
        self._clock = clock or time.monotonic
        self._started = self._clock()
        self._terminal = bool(getattr(stream, "isatty", lambda: False)())

    def update(self, report: dict) -> None:
        """Counts a finished mission and shows the progress."""
        self.done += 1
        self.failed += 0 if report["success"] else 1
        if self._terminal:
            filled = round(_BAR_WIDTH * self.done / self.total) if self.total else _BAR_WIDTH
            bar = "#" * filled + "-" * (_BAR_WIDTH - filled)
            end = "\n" if self.done >= self.total else ""
            self.stream.write(f"\r[{bar}] {self.text()}{end}")
        else:
            self.stream.write(f"progress: {self.text()}\n")
        self.stream.flush()

    def clear(self) -> None:
        """Clears the bar from the terminal, so that a line printed next starts on a clean line."""
        if self._terminal and self.done < self.total:
            self.stream.write("\r\033[K")
            self.stream.flush()

    def text(self) -> str:
        """Returns ``12/200 done, 1 failed, ETA 0:03:10``."""
        return f"{self.done}/{self.total} done, {self.failed} failed, ETA {self.eta()}"

    def eta(self) -> str:
        """Returns the time left at the pace of this run's missions, ``h:mm:ss``, or ``?``."""
        ran = self.done - self._resumed
        if ran <= 0:
            return "?"
        left = (self._clock() - self._started) / ran * (self.total - self.done)
        seconds = int(round(left))
        return f"{seconds // 3600}:{seconds // 60 % 60:02d}:{seconds % 60:02d}"
