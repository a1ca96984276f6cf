"""The lockstep_clock node on its own: start timeout naming who is missing; control services."""
import signal
import subprocess
import sys
import time

import pytest

from conftest import ROOT, cli_env


def _node(module, env, *ros_args):
    return subprocess.Popen([sys.executable, "-m", f"hdd_sim_ros.nodes.{module}", "--ros-args", *ros_args],
                            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            stdin=subprocess.DEVNULL)


@pytest.mark.slow
def test_start_times_out_naming_the_missing_participants():
    clock = _node("lockstep_clock", cli_env(), "-p", "participants:=[shock_generator, ghost]", "-p",
                  "duration_ms:=1.0", "-p", "start_timeout_s:=2.0", "-r", "__ns:=/lonely")
    _, err = clock.communicate(timeout=60)
    assert clock.returncode == 3
    assert "ghost" in err and "shock_generator" in err and "start" in err


SERVICE_CLIENT = r'''
import time
import rclpy
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Trigger
rclpy.init()
node = rclpy.create_node("lab_tool")
now_ns = [0]
qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
node.create_subscription(Clock, "/svc/clock", lambda m: now_ns.__setitem__(0, m.clock.sec * 10**9 + m.clock.nanosec), qos)
def call(name):
    client = node.create_client(Trigger, f"/svc/lockstep/{name}")
    assert client.wait_for_service(timeout_sec=30), name
    future = client.call_async(Trigger.Request())
    while not future.done():
        rclpy.spin_once(node, timeout_sec=0.1)
    print(name, future.result().message, flush=True)
def wait_for(t_ns):
    """Until /clock reaches t_ns (the clock may still be waiting for its participants)."""
    deadline = time.monotonic() + 30
    while now_ns[0] < t_ns and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.1)
    time.sleep(0.5)  # nothing more may happen: the budget is spent
    rclpy.spin_once(node, timeout_sec=0.1)
call("advance")
wait_for(5000)
call("advance")
wait_for(10000)
call("stop")
'''


@pytest.mark.slow
def test_services_advance_step_by_step_then_stop():
    """autostart false: nothing moves until lockstep/advance; each call advances advance_steps."""
    env = cli_env()
    shock = _node("shock_generator", env, "-p", "amplitude_g:=100.0", "-r", "__ns:=/svc")
    clock = _node("lockstep_clock", env, "-p", "participants:=[shock_generator]", "-p", "duration_ms:=10.0",
                  "-p", "autostart:=false", "-p", "advance_steps:=5", "-r", "__ns:=/svc")
    try:
        tool = subprocess.run([sys.executable, "-c", SERVICE_CLIENT], env=env, capture_output=True, text=True,
                              timeout=90, stdin=subprocess.DEVNULL)
        try:
            _, err = clock.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            clock.send_signal(signal.SIGUSR1)  # the node dumps its threads' stacks (faulthandler)
            time.sleep(1.0)
            clock.kill()
            _, err = clock.communicate()
            raise AssertionError(f"clock still running after the tool ended; tool rc {tool.returncode}, "
                                 f"out {tool.stdout!r}, err {tool.stderr[-2000:]!r}; clock: {err[-4000:]}") from None
    finally:
        for proc in (shock, clock):
            if proc.poll() is None:
                proc.kill()
    lines = tool.stdout.splitlines()
    assert tool.returncode == 0, tool.stderr[-2000:]
    assert lines[0].startswith("advance step ") and lines[1].startswith("advance step 5,")
    assert lines[2].startswith("stop step 10,"), lines
    assert clock.returncode == 0, err[-2000:]
