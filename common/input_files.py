"""Reading a file the user named: only a regular file, and only up to a sane size.

A FIFO would block the reader until something writes to it, and a device such as
``/dev/zero`` never ends; a multi-gigabyte file given by mistake would be read into
memory whole. Every loader of user files (Q-matrix, course matrices, YAML configs,
camera frames) reads through here, so each refuses them alike.
"""
from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

# Configs and matrices are a few kilobytes; a megabyte is far more than any of them needs.
MAX_TEXT_BYTES = 1 << 20
# A camera frame (JPEG or PNG) of a 4K sensor stays well below this.
MAX_IMAGE_BYTES = 64 << 20


class UnsuitableFileError(OSError):
    """The path is not a regular file, or the file is larger than its reader accepts.

    ``strerror`` says which (callers quote it as they quote any ``OSError``).
    """

    def __init__(self, path: Path, reason: str) -> None:
        super().__init__(errno.EINVAL, reason, str(path))

    def __str__(self) -> str:
        return self.strerror


def read_input_bytes(path: str | Path, limit_bytes: int) -> bytes:
    """Returns the bytes of a regular file of at most ``limit_bytes``.

    Raises:
        FileNotFoundError: there is no such file.
        UnsuitableFileError: it is a folder, FIFO, device or socket, or too large.
        OSError: it cannot be opened or read.
    """
    path = Path(path)
    # Non-blocking, so opening a FIFO with no writer returns at once instead of waiting
    # for one; for a regular file the flag changes nothing.
    descriptor = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    try:
        mode = os.fstat(descriptor).st_mode
        if not stat.S_ISREG(mode):
            raise UnsuitableFileError(path, f"not a regular file (a {_kind(mode)})")
        # The size on disk can lie (files under /proc say 0, a file may grow): read one
        # byte past the limit to know.
        chunks: list[bytes] = []
        remaining = limit_bytes + 1
        while remaining > 0:
            chunk = os.read(descriptor, min(remaining, 1 << 16))
            if not chunk:
                break
            chunks.append(chunk)
            remaining -= len(chunk)
    finally:
        os.close(descriptor)
    data = b"".join(chunks)
    if len(data) > limit_bytes:
        raise UnsuitableFileError(path, f"larger than the {_size(limit_bytes)} accepted")
    return data


def read_input_text(path: str | Path, limit_bytes: int = MAX_TEXT_BYTES) -> str:
    """Returns a regular UTF-8 text file's content, without a leading byte order mark
    (editors on Windows write one; it is not part of the first value).

    Raises:
        UnicodeDecodeError: the file is not UTF-8 text.
        OSError: as ``read_input_bytes``.
    """
    return read_input_bytes(path, limit_bytes).decode("utf-8-sig")


def _kind(mode: int) -> str:
    kinds = ((stat.S_ISDIR, "folder"), (stat.S_ISFIFO, "FIFO"), (stat.S_ISCHR, "character device"),
             (stat.S_ISBLK, "block device"), (stat.S_ISSOCK, "socket"))
    return next((name for test, name in kinds if test(mode)), "special file")


def _size(count: int) -> str:
    return f"{count >> 20} MiB" if count >= 1 << 20 else f"{count} bytes"
