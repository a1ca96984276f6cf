"""Live accelerometer input end to end: sensor_msgs/Imu samples drive the shock; the lab's
faults (bad samples, a future or invalid stamp, a second publisher, a dropped burst, the
publisher gone) are each reported on shock/diagnostics and none is used.

Each test runs the default scenario in the processes layout for 0.2 ms (200 steps of 1 us)
against a publisher process (``PUBLISHER``) that sends a plan of samples: the lab stream is
a(k us) = 100 sin(pi k / 200) m/s^2, k = 0..259, one sample every 2 ms of wall time, stamped
from a lab epoch of 1000 s (only differences matter). With every sample honoured the bag's
``shock/acceleration`` equals that sine at every step, exactly (the steps land on samples).
"""
import json
import math
import os
import subprocess
import sys

import pytest

from conftest import ROOT, SCENARIO, cli_env
from hdd_sim_ros.analysis import histories
from hdd_sim_ros.bag.reader import read_messages

pytestmark = pytest.mark.slow

PUBLISHER = r'''
import json, sys, time
import rclpy
from rclpy.node import Node
from sensor_msgs.msg import Imu
plan = json.loads(open(sys.argv[1]).read())
rclpy.init()
nodes = {name: Node(name) for name in plan["publishers"]}
pubs = {name: node.create_publisher(Imu, plan["topic"], 100) for name, node in nodes.items()}
with open(plan["gid_file"], "w") as fh:   # each publisher's GID, as the graph shows it
    for name, node in nodes.items():
        for info in node.get_publishers_info_by_topic(plan["topic"]):
            if info.node_name == name:
                fh.write(name + " " + ".".join(f"{b:02x}" for b in bytes(info.endpoint_gid)) + "\n")
def shock_generator_listens(node):   # the recorder may match first: wait for the consumer itself
    return any(info.node_name == "shock_generator" for info in node.get_subscriptions_info_by_topic(plan["topic"]))
while not all(shock_generator_listens(node) for node in nodes.values()):
    time.sleep(0.05)
time.sleep(0.5)
for name, sec, nanosec, accel in plan["samples"]:
    msg = Imu()
    msg.header.stamp.sec = sec
    msg.header.stamp.nanosec = nanosec
    msg.linear_acceleration.z = accel
    pubs[name].publish(msg)
    time.sleep(0.002)
time.sleep(plan.get("linger_s", 2.0))
'''

LAB = "lab_accelerometer"
EPOCH_S = 1000


def lab_value(k):
    """The lab stream's sample k (at k us): 100 sin(pi k / 200) m/s^2."""
    return 100.0 * math.sin(math.pi * k / 200.0)


def lab_samples(ks=range(260)):
    return [[LAB, EPOCH_S, k * 1000, lab_value(k)] for k in ks]


def run_live(tmp_path, samples, *sets, publishers=(LAB,), topic=None, namespace=None, linger_s=2.0):
    """Run the live scenario against a publisher of ``samples``; returns (run, bag, GIDs).

    ``topic`` None: the scenario's default (``accelerometer/imu`` under the run's namespace)."""
    namespace = namespace or f"/live_{os.getpid()}_{tmp_path.name[-12:].replace('-', '_')}"
    plan = {"publishers": list(publishers), "samples": samples, "gid_file": str(tmp_path / "gids.txt"),
            "topic": topic or f"{namespace}/accelerometer/imu", "linger_s": linger_s}
    (tmp_path / "plan.json").write_text(json.dumps(plan))
    env = cli_env()
    pub = subprocess.Popen([sys.executable, "-c", PUBLISHER, str(tmp_path / "plan.json")], env=env,
                           stdin=subprocess.DEVNULL)
    extra = [] if topic is None else ["--set", f"shock_generator.live_topic={topic}"]
    try:
        run = subprocess.run([sys.executable, "-m", "hdd_sim_ros.cli.main", "run", SCENARIO, "--layout", "processes",
                              "--bag", tmp_path / "run", "--json", "--namespace", namespace,
                              "--set", "shock_generator.shape=live", "--set", "lockstep_clock.duration_ms=0.2",
                              "--set", "lockstep_clock.step_timeout_s=20",
                              # the first step waits for the publisher's discovery: room for a loaded machine
                              "--set", "shock_generator.live_timeout_s=8", *extra,
                              *(a for s in sets for a in ("--set", s))],
                             cwd=ROOT, env=env, capture_output=True, text=True, timeout=180, stdin=subprocess.DEVNULL)
    finally:
        pub.kill()
        pub.wait()
    gids = dict(line.split() for line in (tmp_path / "gids.txt").read_text().splitlines())
    return run, tmp_path / "run" / "bag", gids


def summary(run):
    return json.loads(run.stdout.splitlines()[-1])


def diagnostics(bag):
    """Every status on shock/diagnostics: (level, kind, message, {key: value})."""
    out = []
    for topic, _, _, msg in read_messages(bag):
        if topic.endswith("shock/diagnostics"):
            for status in msg.status:
                values = {kv.key: kv.value for kv in status.values}
                out.append((status.level, values.get("kind", ""), status.message, values))
    return out


def rejections(bag):
    return [d for d in diagnostics(bag) if d[2].startswith("live sample rejected")]


def assert_shock_is_the_lab_stream(bag, steps=200):
    t, a = histories(bag)["shock/acceleration"]
    assert len(t) == steps + 1
    expected = [lab_value(round(ti * 1e6)) for ti in t]
    # exact at the sample times, up to the float stamp (1000 s + ns) resolution of ~1e-13 s
    assert max(abs(x - y) for x, y in zip(a, expected)) < 1e-6 * 100.0


def test_live_imu_samples_drive_the_shock_and_bad_ones_are_rejected(tmp_path):
    samples = lab_samples()
    samples.insert(50, list(samples[49][:3]) + [1.0])      # repeated timestamp
    samples.insert(80, [LAB, EPOCH_S, 79_500, float("nan")])  # not finite
    run, bag, _ = run_live(tmp_path, samples, topic="/lab/imu")
    assert run.returncode == 0, run.stderr[-3000:]
    assert summary(run)["steps"] == 200
    assert_shock_is_the_lab_stream(bag)
    kinds = [(d[1], d[2]) for d in rejections(bag)]
    assert len(kinds) == 2 and "not later than the previous" in kinds[0][1] and "not finite" in kinds[1][1], kinds


def test_future_stamp_is_rejected_without_poisoning_later_samples(tmp_path):
    samples = lab_samples()
    samples.insert(60, [LAB, EPOCH_S + 1000, 60_000, 50.0])   # 1000 s ahead of the stream
    run, bag, _ = run_live(tmp_path, samples)
    assert run.returncode == 0, run.stderr[-3000:]
    assert_shock_is_the_lab_stream(bag)
    found = rejections(bag)
    assert len(found) == 1 and "far ahead of the stream" in found[0][2], found
    assert found[0][3]["stamp_sec"] == str(EPOCH_S + 1000)


def test_invalid_nanosec_is_rejected_without_poisoning_later_samples(tmp_path):
    samples = lab_samples()
    samples.insert(60, [LAB, EPOCH_S, 2_000_000_000, 50.0])   # nanosec = 2e9: not a valid Time
    run, bag, _ = run_live(tmp_path, samples)
    assert run.returncode == 0, run.stderr[-3000:]
    assert_shock_is_the_lab_stream(bag)
    found = rejections(bag)
    assert [d[1] for d in found] == ["invalid_stamp"] and "nanosec = 2000000000" in found[0][2], found


def test_second_publisher_is_reported_with_its_gid_and_its_samples_rejected(tmp_path):
    samples = lab_samples()
    # from sample 100 on, a second publisher sends 5000 m/s^2 between the lab's samples
    for k in range(100, 130):
        samples.insert(samples.index(lab_samples([k])[0]) + 1, ["intruder", EPOCH_S, k * 1000 + 500, 5000.0])
    run, bag, gids = run_live(tmp_path, samples, publishers=(LAB, "intruder"))
    assert run.returncode == 0, run.stderr[-3000:]
    assert_shock_is_the_lab_stream(bag)
    found = diagnostics(bag)
    second = [d for d in found if d[1] == "second_publisher" and d[0] == 2]   # ERROR: the report
    assert second and gids["intruder"] in second[0][2] and gids[LAB] in second[0][2], found
    rejected = [d for d in rejections(bag) if d[1] == "second_publisher"]
    assert len(rejected) == 30 and all(d[3]["publisher_gid"] == gids["intruder"] for d in rejected)


def test_dropped_burst_is_reported_and_stops_the_run_at_the_gap(tmp_path):
    samples = lab_samples([k for k in range(260) if not 100 <= k < 120])   # 20 samples lost
    run, bag, _ = run_live(tmp_path, samples)
    assert run.returncode == 2, run.stderr[-3000:]
    out = summary(run)
    assert "accelerometer/imu" in out["reason"] and "live samples missing" in out["reason"], out["reason"]
    assert out["steps"] == 99 and out["bag_steps"] == 99   # every step before the gap, none in it
    assert_shock_is_the_lab_stream(bag, steps=99)
    gaps = [d for d in diagnostics(bag) if d[1] == "gap"]
    assert len(gaps) == 1 and gaps[0][0] == 2 and "a gap of 2.1e-05 s" in gaps[0][2], gaps


def test_publisher_gone_stops_the_run_naming_the_input(tmp_path):
    samples = lab_samples(range(120))   # the lab stops after 119 us of the 200 needed
    run, bag, gids = run_live(tmp_path, samples, "shock_generator.live_timeout_s=3", linger_s=0.0,
                              namespace=f"/live_gone_{os.getpid()}")
    assert run.returncode == 2, run.stderr[-3000:]
    out = summary(run)
    assert f"/live_gone_{os.getpid()}/accelerometer/imu" in out["reason"], out["reason"]
    assert "no usable sample for 3 s" in out["reason"] and "no report within" not in out["reason"], out["reason"]
    assert out["steps"] == 119
    kinds = [d[1] for d in diagnostics(bag)]
    assert "publisher_gone" in kinds and kinds[-1] == "timeout", kinds
