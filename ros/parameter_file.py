"""Node parameters with their defaults in a ROS 2 parameter file (one home for each).

A node reads its defaults from its YAML (the ``/**`` section, then its own), declares
one ROS parameter per default, and so takes ``--ros-args -p`` and ``--params-file``
overrides as any ROS 2 node does. Each value in force is checked for the default's type
and, for a number, against its :class:`Bounds`: an override gets the check a file gets.
"""
from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from types import MappingProxyType

import yaml
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.exceptions import InvalidParameterTypeException
from rclpy.node import Node

from bt_executor.common.config_fields import Bounds, load_yaml
from bt_executor.common.input_files import read_input_text
from bt_executor.common.paths import config_file


class ParameterFileError(ValueError):
    """The parameter file is missing or malformed; the message names the file."""


class ParameterError(ValueError):
    """A parameter has the wrong type or value; the message names the parameter."""


def parameter_defaults(node_name: str, path: str | Path) -> dict[str, object]:
    """Returns a node's default parameters from a ROS 2 parameter file.

    Args:
        node_name: the section to read after the ``/**`` section (whose values it overrides).
        path: the file, or a bare file name for the shipped copy under ``config/``.

    Returns:
        Parameter names to default values.

    Raises:
        ParameterFileError: naming the file when it is missing or not a parameter file.
    """
    path = config_file(str(path)) if Path(path).name == str(path) else Path(path)
    try:
        document = load_yaml(read_input_text(path))
    except OSError as error:
        raise ParameterFileError(f"{path}: parameter file cannot be read ({error.strerror})") from None
    except UnicodeDecodeError as error:
        raise ParameterFileError(f"{path}: parameter file is not UTF-8 text ({error.reason} at byte "
                                 f"{error.start})") from None
    except yaml.YAMLError as error:
        raise ParameterFileError(f"{path}: not valid YAML ({error})") from None
    if not isinstance(document, dict):
        raise ParameterFileError(f"{path}: expected sections such as '/**:' and '{node_name}:'")
    defaults: dict[str, object] = {}
    for section in ("/**", node_name):
        block = document.get(section, {})
        values = block.get("ros__parameters") if isinstance(block, dict) else None
        if section in document and not isinstance(values, dict):
            raise ParameterFileError(f"{path}: section '{section}' has no 'ros__parameters:' mapping")
        defaults.update(values or {})
    return defaults


def declare_defaults(node: Node, defaults: Mapping[str, object],
                     bounds: Mapping[str, Bounds] = MappingProxyType({})) -> dict[str, object]:
    """Declares one parameter per default and returns the values in force.

    An integer given for a float parameter (``-p alpha:=1``) is taken as a float.

    Args:
        node: the node to declare the parameters on.
        defaults: parameter names to default values.
        bounds: the allowed range of each numeric parameter that has one.

    Raises:
        ParameterError: naming the parameter whose value has the wrong type or, with
            its range, lies outside it.
    """
    values: dict[str, object] = {}
    for name, default in defaults.items():
        value = node.declare_parameter(name, default, ParameterDescriptor(dynamic_typing=True)).value
        label = f"{node.get_name()}.{name}"
        values[name] = _typed_like(default, value, label)
        problem = bounds[name].problem(values[name]) if name in bounds else None
        if problem is not None:
            raise ParameterError(f"parameter {label} {problem}")
    return values


def rclpy_type_problem(node_name: str, error: InvalidParameterTypeException) -> str:
    """Returns a one-line message for rclpy's own type check of a parameter it declares
    while creating the node (``use_sim_time:=abc``), naming the parameter."""
    # rclpy's text says which value and type it got, then ": <name>".
    detail, _, name = str(error).rpartition(": ")
    return f"parameter {node_name}.{name}: {detail}"


def _typed_like(default: object, value: object, label: str) -> object:
    if isinstance(default, bool) or isinstance(value, bool):
        if type(value) is not type(default):
            raise ParameterError(f"parameter {label} must be {type(default).__name__}, got {value!r}")
        return value
    if isinstance(default, float) and isinstance(value, int):
        return float(value)
    if not isinstance(value, type(default)):
        raise ParameterError(f"parameter {label} must be {type(default).__name__}, got {value!r}")
    return value
