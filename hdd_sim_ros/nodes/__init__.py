"""hdd_sim_ros.nodes: one thin rclpy node per participant, plus the clock, recorder and player.

1. each ``<node>.py`` is the ``ros2 run`` entry point (``main(args=None)``) of one node;
   ``_common.py`` holds their start-up, supervision hooks and clean exit;
2. ``parameters.py`` declares every node's parameters from its schema
   (:mod:`hdd_sim_ros.schemas`) and checks each set request with the scenario file's check;
3. ``interfaces.py`` generates the table of topics and services of ``nodes/README.md``.
"""
