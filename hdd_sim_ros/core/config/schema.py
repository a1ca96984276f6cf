"""Typed sections: the one schema of scenarios, drive files and slider files.

A :class:`Section` is a named list of :class:`Field` s. :meth:`Section.parse` checks a mapping
read from a file: every key must be a field (or start with one of the section's
``open_prefixes``, whose owner checks the rest), each value must have the field's kind and
lie in its range or choices, missing fields get their default (or are an error when
:data:`REQUIRED`, or stay absent when :data:`OPTIONAL`). Every problem is a
:class:`ConfigError` whose message is one line naming the field as the file spells it
(``slider.width_mm``), the problem, and what would be valid.

:func:`fields_of_dataclass` derives the fields of a parameter dataclass (the drive parts'),
so those sections are checked by the same code without being written twice.
"""
import copy
import dataclasses
import math
from dataclasses import dataclass, field

__all__ = ["ConfigError", "Field", "OPTIONAL", "REQUIRED", "Section", "KINDS", "fields_of_dataclass"]

REQUIRED = type("Required", (), {"__repr__": lambda self: "REQUIRED"})()
"""Default of a field the file must give."""
OPTIONAL = type("Optional", (), {"__repr__": lambda self: "OPTIONAL"})()
"""Default of a field that may be absent (its consumer decides what absent means)."""

KINDS = {"float": "a number", "int": "an integer", "str": "text", "bool": "true or false",
         "list_str": "a list of names", "list": "a list", "map": "a mapping", "any": "a value"}
"""Field kinds and how a message names them."""


class ConfigError(ValueError):
    """A configuration value is missing, of the wrong kind, out of range or unknown.

    ``field``: the dotted name of the value (``shock_generator.amplitude_g``) when known."""

    def __init__(self, message, field=None):
        super().__init__(" ".join(str(message).split()))
        self.field = field


@dataclass(frozen=True)
class Field:
    """One value of a section.

    kind : one of :data:`KINDS`; default : the value when absent, :data:`REQUIRED` or
    :data:`OPTIONAL`; minimum / maximum (with ``exclusive_minimum``): the range of a number;
    choices : the valid values; doc : what it means (shown in messages and in the ROS
    parameter descriptions); live : its consumer reads it again when it changes mid-run (a
    ROS node accepts a new value), else it is read once at start (read-only parameter).
    """

    name: str
    kind: str
    default: object = REQUIRED
    minimum: float | None = None
    exclusive_minimum: bool = False
    choices: tuple = ()
    doc: str = ""
    maximum: float | None = None
    live: bool = False

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"Field {self.name}: kind {self.kind!r} is not one of {', '.join(KINDS)}")

    @property
    def required(self):
        return self.default is REQUIRED

    def range_text(self):
        """'> 0', '>= 1', '0..5' or '' (what a message and a descriptor say of the range)."""
        low = "" if self.minimum is None else f"{'>' if self.exclusive_minimum else '>='} {self.minimum:g}"
        if self.maximum is None:
            return low
        return f"{self.minimum:g}..{self.maximum:g}" if low and not self.exclusive_minimum else \
            (f"{low} and <= {self.maximum:g}" if low else f"<= {self.maximum:g}")

    def check(self, value, where):
        """``value`` checked and normalised (ints of a float field become floats); ConfigError
        naming ``where`` otherwise."""
        kind = self.kind
        if kind in ("float", "int"):
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ConfigError(f"{where}: expected {KINDS[kind]}, got {value!r}", where)
            if kind == "int":
                if not math.isfinite(value) or float(value) != int(value):
                    raise ConfigError(f"{where}: expected an integer, got {value!r}", where)
                value = int(value)
            else:
                value = float(value)
            if not math.isfinite(value):
                raise ConfigError(f"{where}: must be finite, got {value!r}", where)
            low_bad = self.minimum is not None and (value <= self.minimum if self.exclusive_minimum
                                                    else value < self.minimum)
            if low_bad or (self.maximum is not None and value > self.maximum):
                raise ConfigError(f"{where}: must be {self.range_text()}, got {value:g}", where)
        elif kind == "str" and not isinstance(value, str):
            raise ConfigError(f"{where}: expected text, got {value!r}", where)
        elif kind == "bool" and not isinstance(value, bool):
            raise ConfigError(f"{where}: expected true or false, got {value!r}", where)
        elif kind == "list_str":
            if isinstance(value, str) or not isinstance(value, (list, tuple)) or \
                    not all(isinstance(v, str) for v in value):
                raise ConfigError(f"{where}: expected a list of names, got {value!r}", where)
            value = [v for v in value if v != ""]  # ROS cannot hold an empty list in YAML: [""] means none
        elif kind == "list" and not isinstance(value, (list, tuple)):
            raise ConfigError(f"{where}: expected a list, got {value!r}", where)
        elif kind == "map" and not isinstance(value, dict):
            raise ConfigError(f"{where}: expected a mapping, got {value!r}", where)
        if self.choices and value not in self.choices:
            raise ConfigError(f"{where}: {value!r} unknown; valid: {', '.join(map(str, self.choices))}", where)
        return value

    def describe(self):
        """One line for a ROS parameter description: the doc, the range, the choices."""
        parts = [self.doc] if self.doc else []
        if self.range_text():
            parts.append(f"must be {self.range_text()}")
        if self.choices:
            parts.append(f"one of {', '.join(map(str, self.choices))}")
        return "; ".join(parts) or KINDS[self.kind]


@dataclass(frozen=True)
class Section:
    """A named list of fields; ``open_prefixes`` are dotted groups checked by their owner
    (``lumped.``); ``ignore`` names keys that may appear and are dropped (ROS's own)."""

    name: str
    fields: tuple
    open_prefixes: tuple = field(default=())
    ignore: tuple = field(default=())

    def names(self):
        return [f.name for f in self.fields]

    def field(self, name):
        """The Field called ``name`` (KeyError if none)."""
        for f in self.fields:
            if f.name == name:
                return f
        raise KeyError(name)

    def where(self, key, prefix=None):
        base = self.name if prefix is None else prefix
        return f"{base}.{key}" if base else str(key)

    def valid_text(self):
        extra = [p + "*" for p in self.open_prefixes]
        return ", ".join(self.names() + extra)

    def parse(self, params, prefix=None):
        """Checked values of this section (``{name: value}``, defaults filled in, open-prefix
        entries passed through); ``prefix`` replaces the section name in messages
        (``rails[2]``)."""
        label = self.name if prefix is None else prefix
        if params is None:
            params = {}
        if not isinstance(params, dict):
            raise ConfigError(f"{label or 'file'}: expected a mapping with keys {self.valid_text()}, "
                              f"got {params!r}", label)
        params = {k: v for k, v in params.items() if k not in self.ignore}
        out = {}
        for key in params:
            if key not in self.names() and not any(str(key).startswith(p) for p in self.open_prefixes):
                where = self.where(key, prefix)
                raise ConfigError(f"{where}: unknown key; valid: {self.valid_text()}", where)
        for f in self.fields:   # the values given first: a wrong one is named before a missing one
            if f.name in params:
                out[f.name] = f.check(params[f.name], self.where(f.name, prefix))
        for f in self.fields:
            if f.name in params:
                continue
            if f.required:
                where = self.where(f.name, prefix)
                raise ConfigError(f"{where}: missing; add it under {label or 'the file'} "
                                  f"({f.doc or KINDS[f.kind]})", where)
            if f.default is not OPTIONAL:
                out[f.name] = copy.deepcopy(f.default)
        out = {f.name: out[f.name] for f in self.fields if f.name in out}   # schema order
        for key, value in params.items():
            if key not in out and key not in self.names():
                out[key] = value
        return out

    def check(self, name, value):
        """One value of this section checked alone (a ROS parameter set mid-run)."""
        try:
            f = self.field(name)
        except KeyError:
            where = self.where(name)
            raise ConfigError(f"{where}: unknown key; valid: {self.valid_text()}", where) from None
        return f.check(value, self.where(name))


def _kind_of(value):
    if isinstance(value, bool):
        return "bool"
    if isinstance(value, int):
        return "int"
    if isinstance(value, float):
        return "float"
    if isinstance(value, str):
        return "str"
    if isinstance(value, (list, tuple)):
        return "list"
    if dataclasses.is_dataclass(value) or isinstance(value, dict):
        return "map"
    return "any"


def fields_of_dataclass(cls):
    """The Fields of a parameter dataclass: one per dataclass field, its kind from the default
    (a float default takes ints too; a None default takes anything), its doc from the class."""
    out = []
    for f in dataclasses.fields(cls):
        if f.default is not dataclasses.MISSING:
            default = f.default
        elif f.default_factory is not dataclasses.MISSING:
            default = f.default_factory()
        else:
            default = REQUIRED
        kind = "any" if default is REQUIRED or default is None else _kind_of(default)
        if kind == "float" and not math.isfinite(default):   # inf means "none" (no limiter): any number
            kind = "any"
        out.append(Field(f.name, kind, OPTIONAL if default is not REQUIRED else REQUIRED))
    return tuple(out)
