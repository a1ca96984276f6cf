"""A node's ROS parameters, declared from its schema: the one in :mod:`hdd_sim_ros.schemas`.

1. :func:`descriptor` turns a :class:`~hdd_sim_ros.core.config.schema.Field` into a
   ``rcl_interfaces/ParameterDescriptor``: type, description (doc, range, choices),
   ``FloatingPointRange`` / ``IntegerRange`` where the field has a range, ``read_only`` unless
   the field is ``live`` (read again when it changes mid-run);
2. :func:`declare` declares every field (the scenario file's value, or the default) and the
   open-prefix keys the parameter files give (``drive.disk.rpm``: dynamically typed, checked by
   their owner);
3. a set request is checked by the schema, the same check as the scenario file's, and refused
   with the same reason text: :func:`check_parameters` is the node's on-set callback, and
   :class:`SchemaNode` runs it before rclpy's own descriptor checks, so the reason a client reads
   is the file check's (``lockstep_clock.real_time_factor: must be >= 0, got -1``) and not
   rclpy's generic range text.
"""
import math

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor, ParameterType,
                                SetParametersResult)
from rclpy.node import Node
from rclpy.parameter import Parameter

__all__ = ["SchemaNode", "check_parameters", "declare", "descriptor", "open_keys"]

TYPES = {"float": ParameterType.PARAMETER_DOUBLE, "int": ParameterType.PARAMETER_INTEGER,
         "str": ParameterType.PARAMETER_STRING, "bool": ParameterType.PARAMETER_BOOL,
         "list_str": ParameterType.PARAMETER_STRING_ARRAY}
"""Schema kind -> ROS parameter type (the kinds a node section uses)."""


def descriptor(field):
    """The ParameterDescriptor of ``field`` (module docstring, point 1)."""
    d = ParameterDescriptor(name=field.name, type=TYPES[field.kind], description=field.describe(),
                            read_only=not field.live)
    if field.choices:
        d.additional_constraints = f"one of {', '.join(map(str, field.choices))}"
    if field.minimum is not None or field.maximum is not None:
        if field.kind == "float":
            d.floating_point_range = [FloatingPointRange(
                from_value=float(field.minimum if field.minimum is not None else -math.inf),
                to_value=float(field.maximum if field.maximum is not None else math.inf), step=0.0)]
        elif field.kind == "int":
            big = 2 ** 63 - 1
            d.integer_range = [IntegerRange(from_value=int(field.minimum if field.minimum is not None else -big),
                                            to_value=int(field.maximum if field.maximum is not None else big), step=0)]
    return d


def _default(field):
    """The value to declare ``field`` with: its default, or its type when it has none."""
    from hdd_sim_ros.core.config import OPTIONAL, REQUIRED
    value = field.default
    if value is REQUIRED or value is OPTIONAL or value == []:
        return Parameter.Type(TYPES[field.kind])
    return float(value) if field.kind == "float" else value


def open_keys(schema, argv, node_name):
    """Keys of ``schema``'s open prefixes that the ``--params-file`` files in ``argv`` give the node."""
    from hdd_sim_ros import scenario as scn
    argv = list(argv or ())
    keys = []
    for i, arg in enumerate(argv[:-1]):
        if arg == "--params-file":
            try:
                section = scn.load(argv[i + 1]).get(node_name, {})
            except ValueError:
                continue   # rcl reports a bad file itself
            keys += [k for k in section if any(k.startswith(p) for p in schema.open_prefixes)]
    return sorted(set(keys))


def declare(node, schema, argv=()):
    """Declare every field of ``schema`` on ``node`` and the open-prefix keys of its parameter
    files; raises ValueError naming the field when an override has the wrong type."""
    from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
    for field in schema.fields:
        try:
            node.declare_parameter(field.name, _default(field), descriptor(field))
        except (InvalidParameterTypeException, InvalidParameterValueException) as exc:
            reason = getattr(exc, "reason", None) or str(exc).splitlines()[0]
            raise ValueError(f"{schema.name}.{field.name}: {reason} (a {TYPES_TEXT[field.kind]} parameter)") from None
    for key in open_keys(schema, argv, schema.name):
        node.declare_parameter(key, None, ParameterDescriptor(
            name=key, dynamic_typing=True, read_only=True,
            description=f"override of {key.partition('.')[2]} in the file this section's "
                        f"{key.partition('.')[0]} option names"))


TYPES_TEXT = {"float": "double", "int": "integer", "str": "string", "bool": "bool", "list_str": "string array"}


def check_parameters(schema, parameters):
    """SetParametersResult of a set request: each value checked as the scenario file's would be."""
    for p in parameters:
        if p.type_ == Parameter.Type.NOT_SET:   # declared without a value (a field with no default)
            continue
        if any(p.name.startswith(prefix) for prefix in schema.open_prefixes) or p.name in schema.ignore:
            continue
        try:
            schema.check(p.name, p.value)
        except ValueError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
    return SetParametersResult(successful=True)


class SchemaNode(Node):
    """An rclpy Node whose parameters are its schema's (see module docstring, point 3)."""

    def __init__(self, name, schema, argv=(), context=None):
        super().__init__(name, context=context)
        self.schema = schema
        self.add_on_set_parameters_callback(lambda params: check_parameters(schema, params))
        declare(self, schema, argv)

    def set_parameters_atomically(self, parameter_list):
        """The schema's check first (its reason wins), then rclpy's (types, read-only, ranges)."""
        result = check_parameters(self.schema, [p for p in parameter_list if self.has_parameter(p.name)
                                                and not self.describe_parameter(p.name).read_only])
        if not result.successful:
            return result
        return super().set_parameters_atomically(parameter_list)
