"""Waiting in tests that watch other processes: poll a condition until it holds."""
from __future__ import annotations

import time
from typing import Callable, TypeVar

T = TypeVar("T")


def wait_for(condition: Callable[[], T], what: str, timeout_s: float) -> T:
    """Returns the first true value of ``condition()``, polled every 0.1 s.

    Raises:
        AssertionError: naming ``what`` when ``timeout_s`` wall seconds pass first.
    """
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting for {what}")
