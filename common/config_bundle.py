"""The configuration a campaign ships to its workers, by value.

A bundle is every ``config/*.yaml`` file's bytes, keyed by file name. A worker runs a
mission on the bundle it was sent (extracted into a folder of its own, which
``config_file`` then answers from), so neither the worker's disk nor a later edit of
``config/`` changes a run; the campaign records each file's sha256. A sweep's value is
set in the bundle (``mission.approach_tag.cruise_speed``: the file ``mission.yaml``,
the key ``approach_tag.cruise_speed``) before it is shipped.
"""
from __future__ import annotations

import hashlib
import tempfile
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional

import yaml

from bt_executor.common.config_fields import load_yaml
from bt_executor.common.input_files import read_input_bytes
from bt_executor.common.paths import config_dir, config_folder

# A configuration file is a few kilobytes; this refuses a stray large file early.
_MAX_FILE_BYTES = 1 << 20


class ConfigSettingError(ValueError):
    """A setting names no key of the configuration, or a key that holds no single value."""


@dataclass(frozen=True)
class ConfigBundle:
    """The contents of the configuration files, by file name (``mission.yaml`` -> bytes).

    Args:
        files: file name -> contents.
    """

    files: Mapping[str, bytes]

    @classmethod
    def shipped(cls, folder: Optional[Path] = None) -> "ConfigBundle":
        """Reads every ``*.yaml`` of ``folder`` (default: the configuration folder in force)."""
        folder = Path(folder) if folder is not None else config_dir()
        files = {path.name: read_input_bytes(path, _MAX_FILE_BYTES) for path in sorted(folder.glob("*.yaml"))}
        if not files:
            raise FileNotFoundError(f"{folder}: no configuration files (*.yaml)")
        return cls(files=files)

    def sha256(self) -> dict[str, str]:
        """Returns each file's sha256 (hex), by file name."""
        return {name: hashlib.sha256(data).hexdigest() for name, data in sorted(self.files.items())}

    def with_setting(self, key: str, value: Any) -> "ConfigBundle":
        """Returns a bundle whose ``key`` (``<file stem>.<dotted key>``) holds ``value``.

        Raises:
            ConfigSettingError: no such file or key, or the key holds a section.
        """
        stem, _, dotted = key.partition(".")
        name = f"{stem}.yaml"
        if name not in self.files or not dotted:
            known = ", ".join(sorted(Path(file).stem for file in self.files))
            raise ConfigSettingError(f"{key}: expected <file>.<key> with <file> one of {known}")
        data = load_yaml(self.files[name].decode("utf-8"))
        parts = dotted.split(".")
        section = data
        for depth, part in enumerate(parts[:-1]):
            section = section.get(part) if isinstance(section, dict) else None
            if not isinstance(section, dict):
                raise ConfigSettingError(f"{key}: config/{name} has no section {'.'.join(parts[:depth + 1])}")
        if not isinstance(section, dict) or parts[-1] not in section:
            raise ConfigSettingError(f"{key}: config/{name} has no key {dotted}")
        if isinstance(section[parts[-1]], dict):
            raise ConfigSettingError(f"{key}: config/{name}'s {dotted} is a section, not a value")
        section[parts[-1]] = value
        # The comments go: the bundle is what runs, the shipped file stays what documents it.
        text = yaml.safe_dump(data, sort_keys=False, default_flow_style=None)
        return ConfigBundle(files={**self.files, name: text.encode("utf-8")})

    @contextmanager
    def in_use(self) -> Iterator[Path]:
        """Writes the files into a temporary folder and makes ``config_file`` answer from it
        for the duration of the block."""
        with tempfile.TemporaryDirectory(prefix="bt_executor_config_") as folder:
            for name, data in self.files.items():
                (Path(folder) / name).write_bytes(data)
            with config_folder(folder) as active:
                yield active


def parse_value(text: str) -> Any:
    """Returns a command line's value as YAML reads it (``0.25`` a number, ``true`` a boolean)."""
    try:
        return load_yaml(text)
    except yaml.YAMLError:
        return text
