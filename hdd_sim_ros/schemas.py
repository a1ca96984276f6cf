"""Every node's parameter schema, in one registry: what a scenario may say, and what each ROS
node declares (:mod:`hdd_sim_ros.nodes.parameters` generates the descriptors from it).

1. :func:`node_schemas` maps a node name to its :class:`~hdd_sim_ros.core.config.schema.Section`
   (the participants' ``SCHEMA``, the clock's, the recorder's; the player has none);
2. :func:`check_sections` refuses a scenario section no node has (``shock_generater:``), with
   the valid names, and checks every section present against its schema (used or not), so a
   typo never passes silently.
"""
from hdd_sim_ros.scenario import Schema, ScenarioError

__all__ = ["check_sections", "node_schemas"]


def node_schemas():
    """{node name: Section} of every node of the package (cheap: nothing is built)."""
    from hdd_sim_ros.lockstep.clock import clock_schema
    from hdd_sim_ros.participants import air_bearing, ramp_monitor, shock_source, structural
    from hdd_sim_ros.recorder import SCHEMA as RECORDER
    schemas = [shock_source.SCHEMA, structural.SCHEMA, ramp_monitor.SCHEMA, air_bearing.SCHEMA, clock_schema(),
               RECORDER, Schema("bag_player", ())]
    return {s.name: s for s in schemas}


def check_sections(scenario):
    """ScenarioError for the first section of ``scenario`` that no node has or whose values its
    node's schema refuses (see module docstring)."""
    schemas = node_schemas()
    for name, params in scenario.items():
        if name not in schemas:
            raise ScenarioError(f"{name}: unknown section (no such node); valid: {', '.join(schemas)}", name)
        schemas[name].parse(params)
