"""Start the node graph of ``hdd-sim run`` for a scenario on a full ROS 2 install.

    ros2 launch hdd_sim_ros hdd_sim.launch.py [scenario:=FILE] [namespace:=/my_run] [run_dir:=DIR]
        [set:='shock_generator.amplitude_g=300;lockstep_clock.duration_ms=1'] [only:=NODE,NODE]

One Node action per node the launcher starts (the recorder, every participant in
``lockstep_clock.participants``, the clock), made from the launcher's own plan
(``hdd_sim_ros.launcher.write_launch_files``): the scenario with the ``set`` values, resolved,
is every node's parameters file (``run_dir/params.yaml``), the launcher's parameters go on top
(the recorder's topics and bag, the clock's observer) and ``/clock`` is remapped into the
namespace. The bag is ``run_dir/bag``; the launch ends when the clock exits (it does once the
recorder holds every step). ``ROS_DOMAIN_ID`` is the environment's, as for any ROS graph.

Several hosts: ``only:=NODE,NODE`` starts just those here; start the others on other hosts with
the same scenario, ``set``, namespace and ``ROS_DOMAIN_ID`` (this file with their ``only``, or
``hdd-sim run ... --only``). ``hdd-sim run SCENARIO --print-launch`` writes the same graph as an
XML launch file.
"""
import os
import time

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction, Shutdown
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare

PACKAGE = "hdd_sim_ros"
OVERRIDE_SEPARATOR = ";"
"""Separates the NODE.PARAM=VALUE overrides of the ``set`` argument."""


def node_actions(context):
    """The Node actions of the run, from the launch arguments (an OpaqueFunction: the scenario
    is read when the launch runs)."""
    from hdd_sim_ros import launcher
    from hdd_sim_ros import scenario as scn

    def value(name):
        return LaunchConfiguration(name).perform(context)

    overrides = [s.strip() for s in value("set").split(OVERRIDE_SEPARATOR) if s.strip()]
    scenario = scn.apply_overrides(scn.load(value("scenario")), overrides)
    checked = launcher.check(scenario)
    only = launcher.parse_only(value("only"), checked[0]) if value("only") else None
    run_dir = value("run_dir") or os.path.join("bags", f"launch_{time.strftime('%Y%m%d_%H%M%S')}_{os.getpid()}")
    run_dir = launcher.prepare_bag_dir(run_dir)
    return [Node(package=PACKAGE, executable=node.name, name=node.name, namespace=node.namespace,
                 parameters=[node.params_file, dict(node.parameters)], remappings=list(node.remappings),
                 output="screen", on_exit=Shutdown() if node.ends_run else None)
            for node in launcher.write_launch_files(scenario, run_dir, value("namespace"), checked, only)]


def generate_launch_description():
    default_scenario = PathJoinSubstitution([FindPackageShare(PACKAGE), "config", "scenarios", "default_shock.yaml"])
    return LaunchDescription([
        DeclareLaunchArgument("scenario", default_value=default_scenario,
                              description="scenario YAML (a ROS parameters file)"),
        DeclareLaunchArgument("namespace", default_value="/hdd_sim",
                              description="ROS namespace of the run (every host of a run uses the same)"),
        DeclareLaunchArgument("run_dir", default_value="",
                              description="new or empty run folder: params.yaml and the bag (default bags/launch_*)"),
        DeclareLaunchArgument("set", default_value="",
                              description=f"scenario overrides NODE.PARAM=VALUE, separated by '{OVERRIDE_SEPARATOR}'"),
        DeclareLaunchArgument("only", default_value="",
                              description="start only these nodes (comma-separated; the rest on other hosts)"),
        OpaqueFunction(function=node_actions),
    ])
