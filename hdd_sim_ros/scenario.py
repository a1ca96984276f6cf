"""Scenario files: load, override (``--set``), validate.

A scenario is a ROS 2 parameters file: one top-level key per node, each with a
``ros__parameters`` mapping, so the same file works with ``--ros-args --params-file``.
Nested mappings are flattened to dotted names, as ROS does (``lumped.slider_mass_kg``).

The dialect is the one of every configuration file (:mod:`hdd_sim_ros.core.config`): YAML 1.2
numbers, one ``--set`` applier, typed sections. Each node checks its own section against its
:class:`Schema` (a :class:`~hdd_sim_ros.core.config.schema.Section`; the registry of every
node's is :mod:`hdd_sim_ros.schemas`) and gets a plain dict of checked values; every error
names the ``node.parameter`` and says what is expected. :func:`locate` prefixes an error with
where the value came from (the scenario file, or the ``--set`` that gave it).
"""
import copy
from pathlib import Path

import yaml

from hdd_sim_ros.core.config import REQUIRED, ConfigError, Field, Section, parse_assignment, read_yaml

__all__ = ["REQUIRED", "Field", "Schema", "ScenarioError", "apply_overrides", "flatten", "load", "locate",
           "section", "to_params_file", "to_yaml"]

ScenarioError = ConfigError
"""A scenario value is missing, of the wrong type, out of range or unknown."""

ROS_OWN_PARAMETERS = ("use_sim_time", "start_type_description_service")
"""Parameters every rclpy node has; a section may hold them, no schema lists them."""


def Schema(section, fields, open_prefixes=()):   # noqa: N802 (a Section with ROS's own parameters ignored)
    """The :class:`Section` of one node's ``ros__parameters``."""
    return Section(section, tuple(fields), tuple(open_prefixes), ROS_OWN_PARAMETERS)


def flatten(mapping, prefix=""):
    """Nested dict -> dotted keys, as ROS flattens parameter files."""
    out = {}
    for key, value in (mapping or {}).items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(flatten(value, name + "."))
        else:
            out[name] = value
    return out


def load(path):
    """Read a scenario file -> ``{node: {param: value}}`` (flattened parameters)."""
    path = Path(path)
    raw = read_yaml(path, "scenario")
    scenario = {}
    for node, body in raw.items():
        node = str(node).split("/")[-1]
        if not isinstance(body, dict) or set(body) != {"ros__parameters"}:
            raise ScenarioError(f"scenario {path}: {node}: must contain exactly 'ros__parameters:' "
                                f"(got {', '.join(map(str, body)) if isinstance(body, dict) else repr(body)})", node)
        scenario[node] = flatten(body["ros__parameters"])
    return scenario


def apply_overrides(scenario, assignments):
    """Apply ``--set node.param=value`` (value read as YAML 1.2); returns a new scenario.

    A node the scenario does not have is an error listing those it has; the parameter is
    checked by the node's schema later, like the file's own."""
    scenario = copy.deepcopy(scenario)
    for text in assignments or ():
        key, value = parse_assignment(text, "shock_generator.amplitude_g=300", "NODE.PARAM=VALUE")
        node, dot, param = key.partition(".")
        if not dot or not param:
            raise ScenarioError(f"--set {text!r}: expected NODE.PARAM=VALUE, e.g. shock_generator.amplitude_g=300")
        if node not in scenario:
            raise ScenarioError(f"--set {text!r}: no node {node!r} in the scenario; nodes: {', '.join(scenario)}",
                                key)
        scenario[node][param.removeprefix("ros__parameters.")] = value
    return scenario


def locate(exc, path, assignments=()):
    """The one-line message of ``exc`` prefixed with where its field came from: the ``--set``
    that gave it, else the scenario file ``path``."""
    text = str(exc)
    field = getattr(exc, "field", None)
    for item in reversed(list(assignments or ())):
        key = str(item).partition("=")[0].strip()
        if field and field in (key, key.replace(".ros__parameters.", ".", 1)):
            return f"--set {item}: {text}"
    if text.startswith((f"scenario {path}", "--set ")):
        return text
    return f"scenario {path}: {text}"


def to_params_file(scenario, path):
    """Write the scenario as a ROS parameters file matching the nodes in any namespace."""
    from hdd_sim_ros.schemas import node_schemas
    schemas = node_schemas()

    def typed(node, key, value):   # a float parameter given as 1 is declared DOUBLE: write 1.0
        fields = {f.name: f for f in schemas[node].fields} if node in schemas else {}
        kind = fields[key].kind if key in fields else None
        return float(value) if kind == "float" and isinstance(value, int) and not isinstance(value, bool) else value
    doc = {f"/**/{node}": {"ros__parameters": {k: typed(node, k, v) for k, v in params.items()}}
           for node, params in scenario.items()}
    Path(path).write_text(yaml.safe_dump(doc, sort_keys=False))


def to_yaml(scenario, path):
    """Write the resolved scenario in the user-facing form (plain node names)."""
    doc = {node: {"ros__parameters": params} for node, params in scenario.items()}
    Path(path).write_text(yaml.safe_dump(doc, sort_keys=False))


def section(scenario, node):
    """The parameters of one node (empty if the scenario has none)."""
    return scenario.get(node, {})
