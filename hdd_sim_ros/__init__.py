"""hdd_sim_ros: head-disk interface simulator built as a ROS 2 node graph.

Layers (../shared/DESIGN.md)
----------------------------
``core/``
    numpy/scipy only, SI units: ``shock`` (pulses, profiles, live samples), ``integrate``
    (Newmark-beta, block factorizations), ``structure`` (disk FEM, parts, Guyan, bearings,
    assembly, models I-IV, modes), ``contact`` (ramp, dimple/limiter), ``airbearing``
    (design, Reynolds, steady, dynamics, bpm) and ``coupled`` (the only place that joins
    structure and air bearing).
``participants/``
    one lockstep participant per node: a core model behind the lockstep protocol (inputs,
    fields, compute/commit/outputs), no messaging of its own.
``lockstep/``
    the protocol (standard messages), the clock, the participant runtime, the buses (in
    process or ROS).
``nodes/``
    one thin rclpy node per participant, plus the bag recorder and player.
``bag/``, ``recorder.py``
    rosbag2 writing and reading with ``rosbags``.
``cli/``, ``launcher.py``, ``scenario.py``, ``schemas.py``
    ``hdd-sim`` (one module per verb), the launcher of a node graph, scenario files (in the
    dialect of ``core/config``), every node's parameter schema (what the nodes declare).
``analysis.py``, ``plots.py``, ``airbearing_plots.py``, ``units.py``
    bag analysis, PNG plots, the unit constants used at the edges.
"""
