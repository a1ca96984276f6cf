"""``KEY=VALUE`` assignments (the CLI's ``--set``) applied to a mapping read from a file.

One applier for every file: ``parse_assignment`` splits the text and reads the value as YAML
1.2 (:func:`.yaml12.parse_value`: ``4e2`` is 400.0); ``apply_assignments`` walks dotted keys,
with ``name[i]`` for list items (``rails[1].depth_um``), creating missing mappings on the way
(the section's schema then refuses a misspelt key by name). A scenario's assignments are
the same with the node as the first key (``shock_generator.amplitude_g=400``).
"""
import copy
import re

from hdd_sim_ros.core.config.schema import ConfigError
from hdd_sim_ros.core.config.yaml12 import parse_value

__all__ = ["apply_assignments", "parse_assignment", "split_key"]

_TOKEN = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)(?:\[(\d+)\])?$")


def parse_assignment(text, example="section.key=VALUE", form="KEY=VALUE"):
    """(dotted key, value) of ``KEY=VALUE``; a value already parsed passes through a
    ``(key, value)`` pair. ConfigError naming the text otherwise."""
    if isinstance(text, tuple):
        key, value = text
        return str(key), (parse_value(value) if isinstance(value, str) else value)
    key, sep, value = str(text).partition("=")
    key = key.strip()
    if not sep or not key:
        raise ConfigError(f"--set {text!r}: expected {form}, e.g. {example}")
    return key, parse_value(value.strip())


def split_key(key):
    """[(name, index or None), ...] of a dotted key (``rails[1].depth_um``)."""
    out = []
    for part in key.split("."):
        m = _TOKEN.match(part)
        if not m:
            raise ConfigError(f"--set {key}: cannot read {part!r}; use dotted keys like operating.rpm "
                              "or rails[1].depth_um", key)
        out.append((m.group(1), None if m.group(2) is None else int(m.group(2))))
    return out


def apply_assignments(raw, assignments, example="section.key=VALUE"):
    """Copy of mapping ``raw`` with every assignment applied (see module docstring).

    ``assignments``: ``"KEY=VALUE"`` strings, or a ``{key: value}`` dict (string values are
    read as YAML 1.2 too)."""
    raw = copy.deepcopy(dict(raw or {}))
    items = assignments.items() if isinstance(assignments, dict) else (assignments or ())
    for item in items:
        key, value = parse_assignment(item, example)
        node = raw
        parts = split_key(key)
        for depth, (name, index) in enumerate(parts):
            last = depth == len(parts) - 1
            if not isinstance(node, dict):
                raise ConfigError(f"--set {key}: {parts[depth - 1][0]!r} is not a mapping in the file", key)
            if index is None:
                if last:
                    node[name] = value
                else:
                    if not isinstance(node.get(name), (dict, list)):
                        node[name] = {}
                    node = node[name]
                continue
            seq = node.get(name)
            if not isinstance(seq, list) or index >= len(seq):
                size = len(seq) if isinstance(seq, list) else 0
                raise ConfigError(f"--set {key}: {name}[{index}] does not exist in the file "
                                  f"({name} has {size} entries)", key)
            if last:
                seq[index] = value
            else:
                node = seq[index]
    return raw
