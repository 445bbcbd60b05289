"""How an executable ends on an error: one line on stderr, then its exit code.

A user's mistake (a bad file, argument or parameter) exits 2, a mission or a search
that ran and did not succeed exits 1, so scripts can tell the two apart.
"""
from __future__ import annotations

import sys

EXIT_FAILED = 1
EXIT_BAD_INPUT = 2


def exit_with(message: str, code: int = EXIT_BAD_INPUT) -> int:
    """Prints ``message`` on stderr and returns ``code``, for ``return exit_with(...)``."""
    print(message, file=sys.stderr)
    return code
