"""One slot holding the newest value, shared between threads.

A producer (the tree, at tick time) puts values; readers (the live view's server)
take the newest whenever they like. Putting never waits for a reader: the lock is
held only to swap a reference.
"""
from __future__ import annotations

import threading
from typing import Generic, Optional, TypeVar

T = TypeVar("T")


class LatestValue(Generic[T]):
    """The newest value put, and how many values were put so far (its version)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._value: Optional[T] = None
        self._version = 0

    def put(self, value: T) -> None:
        """Replaces the value; readers see it from their next ``get``."""
        with self._lock:
            self._value = value
            self._version += 1

    def get(self) -> tuple[int, Optional[T]]:
        """Returns ``(version, value)``: ``(0, None)`` before the first ``put``."""
        with self._lock:
            return self._version, self._value
