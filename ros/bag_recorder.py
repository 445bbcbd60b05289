"""Recording topics to an MCAP file in the rosbag2 layout (``ros2 bag``, Foxglove).

Messages are serialised with rclpy (CDR, as on the wire); each type's schema is its
``.msg`` definition with its dependencies appended, the ``ros2msg`` encoding rosbag2
writes. The file is written under a temporary name and renamed when closed, so a
crash never leaves a half-written bag behind under the final name.
"""
from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any

from mcap.writer import CompressionType, Writer
from rclpy.serialization import serialize_message

from bt_executor.common.paths import package_share

_PRIMITIVES = {
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32",
    "uint32", "int64", "uint64", "string", "wstring",
}
_SEPARATOR = "=" * 80 + "\n"


def message_type_name(msg: Any) -> str:
    """Returns ``pkg/msg/Type`` for a message instance."""
    module = type(msg).__module__.split(".")
    return f"{module[0]}/{module[1]}/{type(msg).__name__}"


def _definition_text(package: str, name: str) -> str:
    path = package_share(package) / "msg" / f"{name}.msg"
    return path.read_text()


def _field_types(text: str, package: str) -> list[tuple[str, str]]:
    """Returns the (package, Type) of every non-primitive field of a definition."""
    found = []
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        type_token = line.split()[0]
        if "=" in line.split(None, 1)[-1] and " " in line and "=" in line.split()[1]:
            continue  # a constant
        base = re.sub(r"\[.*\]$", "", type_token)
        base = re.sub(r"<=\d+$", "", base)
        if base in _PRIMITIVES:
            continue
        if "/" in base:
            dep_package, dep_name = base.split("/")[0], base.split("/")[-1]
        else:
            dep_package, dep_name = package, base
        found.append((dep_package, dep_name))
    return found


def schema_text(type_name: str) -> str:
    """Returns the ``ros2msg`` schema of ``pkg/msg/Type``: its definition and its dependencies'."""
    package, _, name = type_name.split("/")
    text = _definition_text(package, name)
    parts = [text if text.endswith("\n") else text + "\n"]
    seen: set[tuple[str, str]] = {(package, name)}
    pending = _field_types(text, package)
    while pending:
        dep = pending.pop(0)
        if dep in seen:
            continue
        seen.add(dep)
        dep_text = _definition_text(*dep)
        parts.append(f"{_SEPARATOR}MSG: {dep[0]}/{dep[1]}\n{dep_text if dep_text.endswith(chr(10)) else dep_text + chr(10)}")
        pending.extend(_field_types(dep_text, dep[0]))
    return "".join(parts)


class BagRecorder:
    """Writes messages to one MCAP file.

    Args:
        path: the ``.mcap`` file to create (its folder is created too).
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._partial = self.path.with_name(f".{self.path.name}.partial")
        self._stream = open(self._partial, "wb")
        self._writer = Writer(self._stream, compression=CompressionType.NONE)
        self._writer.start(profile="ros2", library="bt_executor")
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self.count = 0

    def write(self, topic: str, msg: Any, time_s: float) -> None:
        """Records ``msg`` on ``topic`` at ``time_s`` seconds (the run's clock)."""
        type_name = message_type_name(msg)
        channel = self._channels.get(topic)
        if channel is None:
            schema = self._schemas.get(type_name)
            if schema is None:
                schema = self._writer.register_schema(name=type_name, encoding="ros2msg",
                                                      data=schema_text(type_name).encode())
                self._schemas[type_name] = schema
            channel = self._writer.register_channel(topic=topic, message_encoding="cdr", schema_id=schema)
            self._channels[topic] = channel
        stamp = int(round(time_s * 1e9))
        self._writer.add_message(channel_id=channel, log_time=stamp, data=serialize_message(msg),
                                 publish_time=stamp)
        self.count += 1

    def close(self) -> Path:
        """Finishes the file and moves it to its final name; returns the path."""
        if self._stream.closed:
            return self.path
        self._writer.finish()
        self._stream.flush()
        os.fsync(self._stream.fileno())
        self._stream.close()
        os.replace(self._partial, self.path)
        return self.path

    def __enter__(self) -> "BagRecorder":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
