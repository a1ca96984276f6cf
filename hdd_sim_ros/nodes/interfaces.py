"""The topics and services of every node, as one table (``hdd_sim_ros/nodes/README.md``).

Generated from the code, so it cannot drift (``test_node_parameters`` compares the README's
table with :func:`render`): the participants' outputs (:func:`~hdd_sim_ros.participants.output_types`)
of the shipped coupled scenario ``config/scenarios/opshock_lumped_femto.yaml``, the lockstep
protocol's topics, the clock's services and the recorder's subscriptions. Names are relative
to the run's namespace. ``python -m hdd_sim_ros.nodes.interfaces`` prints the table.
"""
from pathlib import Path

__all__ = ["interface_rows", "render"]

SCENARIO = Path(__file__).resolve().parents[2] / "config" / "scenarios" / "opshock_lumped_femto.yaml"
RATES = {"air_bearing/pressure": "every `pressure_every` steps (0: the first only)",
         "air_bearing/failure": "once, at the interface failure", "shock/diagnostics": "on a live-input event",
         "air_bearing/mesh": "once, with the first pressure map of a steady flight on the local mesh"}
"""Output topics not published at every step."""


def _type(cls):
    return f"{cls.__module__.split('.')[0]}/{cls.__name__}"


def interface_rows():
    """[(node, name, type, direction, rate)] of every node (see module docstring)."""
    from hdd_sim_ros import scenario as scn
    from hdd_sim_ros.lockstep import protocol as proto
    from hdd_sim_ros.participants import PARTICIPANTS, output_types
    scenario = scn.load(SCENARIO)
    tick, report, data = proto.TICK_TOPIC, proto.REPORT_TOPIC, proto.DATA_PREFIX
    rows = [("lockstep_clock", "clock", "rosgraph_msgs/Clock", "publishes", "every step"),
            ("lockstep_clock", tick, "std_msgs/Int64MultiArray", "publishes", "every iteration of a step"),
            ("lockstep_clock", report, "diagnostic_msgs/DiagnosticStatus", "subscribes", "every iteration"),
            ("lockstep_clock", f"{data}<participant>", "std_msgs/Float64MultiArray", "subscribes", "every iteration")]
    rows += [("lockstep_clock", f"lockstep/{verb}", "std_srvs/Trigger", "service", "on request")
             for verb in ("start", "pause", "advance", "stop")]
    for name, cls in PARTICIPANTS.items():
        component = cls(scn.section(scenario, name) if name in scenario else {})
        rows += [(name, tick, "std_msgs/Int64MultiArray", "subscribes", "every iteration"),
                 (name, report, "diagnostic_msgs/DiagnosticStatus", "publishes", "every iteration"),
                 (name, data + name, "std_msgs/Float64MultiArray", "publishes", "every iteration")]
        rows += [(name, data + peer, "std_msgs/Float64MultiArray", "subscribes", "every iteration")
                 for peer in getattr(component, "inputs", {})]
        rows += [(name, topic, _type(msg), "publishes", RATES.get(topic, "every step"))
                 for topic, msg in output_types(component)]
    rows += [("shock_generator", "accelerometer/imu", "sensor_msgs/Imu", "subscribes",
              "with `shape: live` (topic `live_topic`): the lab's sample rate"),
             ("structural_integrator", "structure/dimple", "sensor_msgs/JointState", "publishes",
              "every step, with a drive's `dimple: {contact: true}`"),
             ("bag_recorder", "every topic above and /clock", "(as published)", "subscribes", "as published"),
             ("bag_recorder", report, "diagnostic_msgs/DiagnosticStatus", "publishes",
              "every `ack_every_steps` steps (status `recorded`)"),
             ("bag_player", "every topic of the bag", "(as recorded)", "publishes", "paced by --rate")]
    return rows


def render():
    """The markdown table of :func:`interface_rows`."""
    lines = ["| node | name | type | direction | rate |", "|---|---|---|---|---|"]
    for node, name, msg_type, direction, rate in interface_rows():
        name = name if name.startswith("every") else f"`{name}`"
        lines.append(f"| `{node}` | {name} | {msg_type} | {direction} | {rate} |")
    return "\n".join(lines)


if __name__ == "__main__":
    print(render())
