r"""YAML with YAML 1.2 numbers: the one reader of every configuration file and ``--set`` value.

PyYAML resolves plain scalars by YAML 1.1 rules, under which ``4e2`` and ``1e-3`` (no dot)
are strings; YAML 1.2, ROS's parameter parser and Python's ``float()`` read them as numbers.
:class:`Loader` replaces the float resolver with the YAML 1.2 core schema's
(``[-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?``, plus ``.inf`` and ``.nan``); the
rest of the safe loader (mappings, lists, ``true``/``false``, ints) is unchanged.
"""
import re

import yaml

__all__ = ["Loader", "load_yaml", "parse_value", "read_yaml"]

FLOAT_12 = re.compile(r"""^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?
                          |[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$""", re.X)
"""A YAML 1.2 float (core schema); integers match the int resolver first."""


class Loader(yaml.SafeLoader):
    """SafeLoader with YAML 1.2 floats (see module docstring)."""


Loader.yaml_implicit_resolvers = {
    first: [(tag, regexp) for tag, regexp in resolvers if tag != "tag:yaml.org,2002:float"]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()}
Loader.add_implicit_resolver("tag:yaml.org,2002:float", FLOAT_12, list("-+0123456789."))


def _float_12(loader, node):
    text = loader.construct_scalar(node).lower()
    if text.endswith(".inf"):
        return float("-inf") if text.startswith("-") else float("inf")
    return float(text)


Loader.add_constructor("tag:yaml.org,2002:float", _float_12)


def load_yaml(text):
    """The document in ``text`` (a str), numbers by YAML 1.2; yaml.YAMLError when malformed."""
    return yaml.load(text, Loader=Loader)


def parse_value(text):
    """A ``--set`` value as YAML 1.2 reads it (``4e2`` -> 400.0, ``[a, b]`` -> list, ``x`` -> 'x').

    Text that is not valid YAML (``[a``) stays the text itself, for the schema to refuse by name."""
    try:
        return load_yaml(text)
    except yaml.YAMLError:
        return text


def read_yaml(path, what):
    """The mapping in file ``path``; ConfigError naming ``what`` (``slider file``) and the path
    if it cannot be read, is not YAML or is not a mapping."""
    from hdd_sim_ros.core.config.schema import ConfigError
    try:
        text = open(path, encoding="utf-8").read()
    except OSError as exc:
        raise ConfigError(f"{what} {path}: cannot read ({exc.strerror}); check the path") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{what} {path}: not a text file; give a YAML file") from None
    try:
        raw = load_yaml(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or "malformed"
        raise ConfigError(f"{what} {path}: not valid YAML{where}: {problem}; fix the syntax there") from None
    if not isinstance(raw, dict):
        raise ConfigError(f"{what} {path}: expected a mapping of sections, got {type(raw).__name__}")
    return raw
