"""The node graph of a run as data: which nodes start, with which parameters and remappings.

One plan (:class:`NodeLaunch` per node, made by :func:`hdd_sim_ros.launcher.node_launches`)
serves the three ways a run is started, so they cannot differ:

1. the launcher (``hdd-sim run``, processes layout) turns each into an argv (:func:`argv`);
2. ``hdd-sim run --print-launch`` writes them as a ROS 2 XML launch file (:func:`to_xml`);
3. ``launch/hdd_sim.launch.py`` (``ros2 launch`` on a full ROS install) turns them into
   ``launch_ros`` Node actions.

Every node reads the scenario as its parameters file (written with namespace-agnostic keys,
``/**/<node>``, so it applies in the run's namespace) plus a few parameters the launcher
decides (the recorder's topics and bag, the clock's observers), and remaps ``/clock`` into the
namespace so that two runs never hear each other.

>>> node = NodeLaunch("shock_generator", "/run/params.yaml", "/hdd_1", (), (("/clock", "/hdd_1/clock"),))
>>> argv(node, python="python3")[3:]
['--ros-args', '--params-file', '/run/params.yaml', '-r', '__ns:=/hdd_1', '-r', '/clock:=/hdd_1/clock']
"""
import dataclasses
import sys
from xml.sax.saxutils import quoteattr

PACKAGE = "hdd_sim_ros"

__all__ = ["NodeLaunch", "argv", "clock_remap", "format_value", "to_xml"]


@dataclasses.dataclass(frozen=True)
class NodeLaunch:
    """One node of a run: its name (also its executable, ``ros2 run hdd_sim_ros <name>``), the
    parameters file, namespace, parameters set on top of the file (``-p``), remappings, and
    whether its exit ends the run (the clock's: it exits once the recorder has everything)."""

    name: str
    params_file: str
    namespace: str
    parameters: tuple = ()
    remappings: tuple = ()
    ends_run: bool = False


def clock_remap(namespace):
    """``/clock`` into the run's namespace (``/clock`` itself in the root namespace)."""
    return ("/clock", f"{namespace.rstrip('/')}/clock" if namespace else "/clock")


def format_value(value):
    """A parameter value as ``-p NAME:=VALUE`` text (YAML, as rcl reads it)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(format_value(v) for v in value) + "]"
    return str(value)


def argv(node, python=None):
    """The argv that starts ``node`` as its own process (this interpreter, ``-m`` its module)."""
    out = [python or sys.executable, "-m", f"{PACKAGE}.nodes.{node.name}", "--ros-args",
           "--params-file", str(node.params_file), "-r", f"__ns:={node.namespace or '/'}"]
    for source, target in node.remappings:
        out += ["-r", f"{source}:={target}"]
    for name, value in node.parameters:
        out += ["-p", f"{name}:={format_value(value)}"]
    return out


LIST_SEPARATOR = ","
"""``value-sep`` of list parameters in the XML launch file (topic names hold no comma)."""


def _xml_param(name, value):
    if isinstance(value, (list, tuple)):
        text = LIST_SEPARATOR.join(format_value(v) for v in value)
        return f"<param name={quoteattr(name)} value={quoteattr(text)} value-sep={quoteattr(LIST_SEPARATOR)}/>"
    return f"<param name={quoteattr(name)} value={quoteattr(format_value(value))}/>"


def to_xml(nodes, namespace, params_file, header=""):
    """The ROS 2 XML launch file (``ros2 launch FILE [namespace:=NS] [params_file:=FILE]``)
    that starts ``nodes``; ``namespace`` and ``params_file`` are its arguments (defaults: the
    plan's), ``header`` a comment at the top."""
    lines = ['<?xml version="1.0"?>']
    if header:
        lines.append("<!-- " + header.replace("--", "- -") + " -->")
    lines += ["<launch>",
              f'  <arg name="namespace" default={quoteattr(namespace)} '
              'description="ROS namespace of the run (every host of a run uses the same)"/>',
              f'  <arg name="params_file" default={quoteattr(str(params_file))} '
              'description="the scenario as a ROS parameters file (/**/NODE keys)"/>']
    for node in nodes:
        attrs = (f'pkg="{PACKAGE}" exec={quoteattr(node.name)} name={quoteattr(node.name)} '
                 'namespace="$(var namespace)" output="screen"' + (' on_exit="shutdown"' if node.ends_run else ""))
        lines.append(f"  <node {attrs}>")
        lines.append('    <param from="$(var params_file)"/>')
        lines += [f"    {_xml_param(name, value)}" for name, value in node.parameters]
        for source, target in node.remappings:
            if source == "/clock":   # follows the namespace argument
                target = "$(var namespace)/clock"
            lines.append(f"    <remap from={quoteattr(source)} to={quoteattr(target)}/>")
        lines.append("  </node>")
    lines.append("</launch>")
    return "\n".join(lines) + "\n"
