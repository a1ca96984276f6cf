"""The bag player republishes a recorded bag (every message, /clock included) onto ROS."""
import subprocess
import sys

import pytest

from conftest import ROOT, cli_env
from hdd_sim_ros import launcher
from hdd_sim_ros import scenario as scn

LISTENER = r'''
import sys, time
import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy, DurabilityPolicy
from sensor_msgs.msg import JointState
from rosgraph_msgs.msg import Clock
rclpy.init()
node = rclpy.create_node("listener")
qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
got = {"state": 0, "clock": 0}
node.create_subscription(JointState, "/play/structure/displacement", lambda m: got.__setitem__("state", got["state"] + 1), qos)
node.create_subscription(Clock, "/play/clock", lambda m: got.__setitem__("clock", got["clock"] + 1), qos)
print("ready", flush=True)
deadline = time.monotonic() + 40
while time.monotonic() < deadline and min(got.values()) < int(sys.argv[1]):
    rclpy.spin_once(node, timeout_sec=0.1)
print(got["state"], got["clock"], flush=True)
'''


@pytest.mark.slow
def test_player_republishes_every_recorded_message(tmp_path):
    s = scn.apply_overrides(scn.load(ROOT / "config/scenarios/default_shock.yaml"), ["lockstep_clock.duration_ms=0.05"])
    assert launcher.run_single(s, tmp_path / "bag", "/play").ok
    env = cli_env()
    listener = subprocess.Popen([sys.executable, "-c", LISTENER, "51"], env=env, stdout=subprocess.PIPE, text=True,
                                stdin=subprocess.DEVNULL)
    assert listener.stdout.readline().strip() == "ready"
    player = subprocess.run([sys.executable, "-m", "hdd_sim_ros.cli.main", "play", tmp_path / "bag", "--rate", "0", "--delay", "3"],
                            cwd=ROOT, env=env, capture_output=True, text=True, timeout=60, stdin=subprocess.DEVNULL)
    out, _ = listener.communicate(timeout=60)
    assert player.returncode == 0, player.stderr[-2000:]
    state, clock = map(int, out.split())
    assert (state, clock) == (51, 51), player.stderr[-2000:]  # t = 0 plus 50 steps of 1 us
