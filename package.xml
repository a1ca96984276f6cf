<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>hdd_sim_ros</name>
  <version>0.1.0</version>
  <description>Head-disk interface simulator of hard disk drives: multi-body op-shock structure,
    disk-ramp contact and air bearing as rclpy nodes advancing in lockstep, recorded to rosbag2 bags.</description>
  <maintainer email="hdd-sim-ros@users.noreply.github.com">hdd_sim_ros developers</maintainer>
  <license>Apache-2.0</license>

  <!-- Every dependency is a rosdep key, one per distribution the code imports
       (test/test_package_xml.py checks this list against the imports of setup.py, the package,
       launch/ and test/, both ways). Four PyPI distributions have no rosdep key in
       rosdistro's rosdep/python.yaml (no python3-*, no python3-*-pip entry) and are installed
       with pip from requirements.txt (pinned there): rosbags (bag writing and reading),
       mcap and mcap-ros2-support (tests: stock MCAP readers decode every message),
       distributed (dask.distributed: hdd-sim critical sweeps). The linters run through ruff
       (test/test_lint.py, test_pep257.py, test_copyright.py, pytest -m linter), pinned in
       requirements.txt for the same reason. -->

  <buildtool_depend>python3-setuptools</buildtool_depend>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-colcon-common-extensions</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
