"""ament_python package definition for hdd_sim_ros (colcon build + ros2 run)."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = "hdd_sim_ros"

NODES = {
    "lockstep_clock": "hdd_sim_ros.nodes.lockstep_clock:main",
    "shock_generator": "hdd_sim_ros.nodes.shock_generator:main",
    "structural_integrator": "hdd_sim_ros.nodes.structural_integrator:main",
    "ramp_contact_monitor": "hdd_sim_ros.nodes.ramp_contact_monitor:main",
    "air_bearing_solver": "hdd_sim_ros.nodes.air_bearing_solver:main",
    "bag_recorder": "hdd_sim_ros.nodes.bag_recorder:main",
    "bag_player": "hdd_sim_ros.nodes.bag_player:main",
}

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test", "test.*"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml", "LICENSE"]),
        (f"share/{PACKAGE}/launch", glob("launch/*.launch.py")),
        (f"share/{PACKAGE}/config/scenarios", glob("config/scenarios/*.yaml")),
        (f"share/{PACKAGE}/config/models", glob("config/models/*")),
        (f"share/{PACKAGE}/config/sliders", glob("config/sliders/*")),
        (f"share/{PACKAGE}/config/drives", glob("config/drives/*")),
        (f"share/{PACKAGE}/config/cml_cases/tfc3", glob("config/cml_cases/tfc3/*")),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="hdd_sim_ros developers",
    maintainer_email="hdd-sim-ros@users.noreply.github.com",
    description="Head-disk interface simulator (op-shock, ramp contact, air bearing) as a ROS 2 node graph.",
    license="Apache-2.0",
    tests_require=["pytest"],
    entry_points={
        "console_scripts": [f"{name} = {target}" for name, target in NODES.items()]
        + ["hdd-sim = hdd_sim_ros.cli.main:main"],
    },
)
