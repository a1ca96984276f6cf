"""hdd_sim_ros.core.config: the one configuration dialect of every file the simulator reads.

Scenarios (ROS parameter files), drive descriptions and slider designs are read, overridden
and checked by the same three pieces, so a number, a typo or a ``--set`` means the same in
all of them:

1. :mod:`.yaml12` reads YAML with the YAML 1.2 number rules (``4e2`` is 400.0, as ROS and
   YAML 1.2 read it; PyYAML's YAML 1.1 resolver would give the string ``'4e2'``), for files
   and ``--set`` values alike;
2. :mod:`.overrides` applies ``KEY=VALUE`` assignments (dotted keys, ``rails[1].depth_um``)
   to the mapping read from the file, before anything is checked;
3. :mod:`.schema` checks each section against its typed :class:`~.schema.Field` list
   (unknown keys are errors listing the valid ones; types, ranges, choices), and every
   message is one line ``FILE: section.key: problem; fix`` (:class:`~.schema.ConfigError`).

The schemas themselves live beside their consumers (the participants' sections, the slider
file's, the drive parts' dataclasses); the ROS nodes declare their parameters from the same
:class:`~.schema.Section` objects (:mod:`hdd_sim_ros.nodes.parameters`).
"""
from hdd_sim_ros.core.config.overrides import apply_assignments, parse_assignment
from hdd_sim_ros.core.config.schema import OPTIONAL, REQUIRED, ConfigError, Field, Section, fields_of_dataclass
from hdd_sim_ros.core.config.yaml12 import load_yaml, parse_value, read_yaml

__all__ = ["ConfigError", "Field", "OPTIONAL", "REQUIRED", "Section", "apply_assignments", "fields_of_dataclass",
           "load_yaml", "parse_assignment", "parse_value", "read_yaml"]
