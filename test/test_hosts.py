"""One run split over several hosts records the same history as the run in one process.

The coupled op-shock on the lumped drive (femto film 17 x 17, 50 steps) is split as a lab
would split it: clock and recorder on one host (``hdd-sim run --only
lockstep_clock,bag_recorder``: it reports the run and checks the bag), the structural
integrator on a second, started by hand as ``ros2 run`` would (its console entry point with
``--ros-args``, the parameters file ``--print-launch`` wrote), and the shock generator, ramp
monitor and air-bearing solver on a third (``hdd-sim run --only ...``). Hosts are either three
network namespaces joined by a bridge (``hdd_sim_ros.netns``: Fast DDS discovers and talks over
the bridge by UDP multicast and unicast; root only, skipped otherwise) or this machine's
loopback. Every recorded history must equal the single layout's bit for bit.

Fast DDS runs with UDPv4 only (as the nodes do by default): the namespaces share /dev/shm, so
shared memory would bypass the bridge; the hosts' link counters show the traffic crossed it.
"""
import json
import os
import signal
import subprocess
import sys
import types

import numpy as np
import pytest

from conftest import ROOT, cli_env
from hdd_sim_ros import launcher, netns
from hdd_sim_ros import scenario as scn
from hdd_sim_ros.analysis import histories

SCENARIO = ROOT / "config" / "scenarios" / "opshock_lumped_femto.yaml"
SETTINGS = ["lockstep_clock.duration_ms=0.05", "air_bearing_solver.grid=17"]
NAMESPACE = "/split_run"
HOSTS = {
    "clock": ("run", "lockstep_clock,bag_recorder"),
    "structure": ("by_hand", "structural_integrator"),
    "others": ("run", "shock_generator,ramp_contact_monitor,air_bearing_solver"),
}
"""host: (how its nodes start, which nodes)."""

MIN_LINK_BYTES = 100_000
"""Each host receives at least this much over its link in the run (it is ~0.4-0.8 MB)."""

HOST_TIMEOUT_S = 240


class Loopback:
    """The hosts as plain processes on this machine (same interface as netns.VirtualLan)."""

    hosts = {}

    def command(self, name, argv):
        return [str(a) for a in argv]

    def close(self):
        pass


def _host_commands(tmp_path):
    """argv per host; the by-hand node reads the params file that --print-launch writes."""
    sets = [x for s in SETTINGS for x in ("--set", s)]
    run = [sys.executable, "-m", "hdd_sim_ros.cli.main", "run", SCENARIO, *sets, "--namespace", NAMESPACE]
    from hdd_sim_ros.cli.main import main
    assert main(["run", str(SCENARIO), *sets, "--print-launch", "--bag", str(tmp_path / "plan"),
                 "--namespace", NAMESPACE]) == 0
    params = tmp_path / "plan" / "params.yaml"
    commands = {}
    for host, (how, nodes) in HOSTS.items():
        if how == "run":
            commands[host] = [*run, "--only", nodes, "--bag", tmp_path / host, "--json"]
        else:   # ros2 run hdd_sim_ros NODE --ros-args ... (the console entry point's main)
            commands[host] = [sys.executable, "-m", f"hdd_sim_ros.nodes.{nodes}", "--ros-args", "--params-file",
                              params, "-r", f"__ns:={NAMESPACE}", "-r", f"/clock:={NAMESPACE}/clock"]
    return commands


def _stop(procs):
    for proc in procs.values():
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()


def run_split(tmp_path, lan):
    env = cli_env()
    assert env["FASTDDS_BUILTIN_TRANSPORTS"] == "UDPv4"
    procs, out = {}, {}
    try:
        for host, argv in _host_commands(tmp_path).items():
            procs[host] = subprocess.Popen(lan.command(host, argv), cwd=ROOT, env=env, stdout=subprocess.PIPE,
                                           stderr=subprocess.PIPE, text=True, start_new_session=True)
        for host, proc in procs.items():
            stdout, stderr = proc.communicate(timeout=HOST_TIMEOUT_S)
            assert proc.returncode == 0, f"host {host}: exit {proc.returncode}\n{stderr[-3000:]}"
            out[host] = json.loads(stdout.strip().splitlines()[-1]) if HOSTS[host][0] == "run" else {}
        out["link_rx_bytes"] = {host: int(subprocess.run(lan.command(host, ["cat", "/sys/class/net/eth0/statistics/"
                                                                            "rx_bytes"]), capture_output=True,
                                                         text=True).stdout or 0) for host in lan.hosts}
    finally:
        _stop(procs)
    return out


@pytest.fixture(params=["netns", "loopback"])
def split(request, tmp_path):
    if request.param == "netns":
        reason = netns.unavailable()
        if reason:
            pytest.skip(f"three hosts as network namespaces: {reason}")
        lan = netns.VirtualLan(list(HOSTS))
    else:
        lan = Loopback()
    try:
        yield types.SimpleNamespace(kind=request.param, result=run_split(tmp_path, lan), lan=lan)
    finally:
        lan.close()
    if request.param == "netns":   # every namespace of the run is gone
        left = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout
        assert not [line for line in left.splitlines() if line.startswith(lan.prefix + "-")], left


@pytest.mark.slow
def test_split_run_records_the_single_layout_history_bit_for_bit(split, tmp_path):
    clock_host = split.result["clock"]
    assert clock_host["ok"] and clock_host["steps"] == 50 and clock_host["bag_steps"] == 50, clock_host
    assert split.result["others"]["nodes"] == ["shock_generator", "ramp_contact_monitor", "air_bearing_solver"]
    single = launcher.run_single(scn.apply_overrides(scn.load(SCENARIO), SETTINGS), tmp_path / "single" / "bag",
                                 NAMESPACE)
    assert single.ok, single.reason
    one, many = histories(tmp_path / "single" / "bag"), histories(clock_host["bag"])
    assert set(one) == set(many) and len(one) >= 5
    for key in one:
        np.testing.assert_array_equal(one[key][0], many[key][0], err_msg=key)
        np.testing.assert_array_equal(one[key][1], many[key][1], err_msg=key)
    if split.kind == "netns":
        rx = split.result["link_rx_bytes"]
        assert all(rx[host] > MIN_LINK_BYTES for host in HOSTS), rx


def test_part_host_reports_its_nodes_and_names_one_that_fails():
    """A host without the clock: ok once every node exited 0 (the clock's stop); else the
    first node that failed, named with its exit."""
    def proc(code):
        return types.SimpleNamespace(poll=lambda: code, returncode=code, pid=None)

    assert launcher._watch_part({"shock_generator": proc(0), "air_bearing_solver": proc(0)}) == ""
    text = launcher._watch_part({"shock_generator": proc(0), "air_bearing_solver": proc(1)})
    assert text.startswith("node air_bearing_solver exited unexpectedly (exit code 1)"), text


@pytest.mark.parametrize("extra, needles", [
    (["--only", "shock_generator,air_gun", "--namespace", "/r"], ("--only", "'air_gun'", "this run's nodes")),
    (["--only", "air_bearing_solver", "--namespace", "/r"], ("--only", "not in this run")),
    (["--only", "lockstep_clock", "--namespace", "/r"], ("--only", "bag_recorder", "both or neither")),
    (["--only", ",", "--namespace", "/r"], ("--only", "at least one node")),
    (["--only", "shock_generator", "--layout", "single", "--namespace", "/r"], ("--only", "--layout processes")),
    (["--only", "shock_generator"], ("--namespace: required with --only",)),
    (["--only", "shock_generator", "--namespace", "/r", "--domain-id", "233"], ("--domain-id", "0..232")),
], ids=["unknown", "not-in-run", "clock-alone", "empty", "single-layout", "no-namespace", "bad-domain"])
def test_bad_split_names_the_option_and_the_fix(cli_here, tmp_path, extra, needles):
    proc = cli_here(["run", ROOT / "config" / "scenarios" / "default_shock.yaml", "--bag", tmp_path / "run", *extra])
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    for needle in needles:
        assert needle in proc.stderr, proc.stderr
    assert not (tmp_path / "run").exists() or not any((tmp_path / "run").iterdir())


def test_split_needs_a_domain_when_none_is_set(cli_here, tmp_path, monkeypatch):
    monkeypatch.delenv("ROS_DOMAIN_ID", raising=False)
    proc = cli_here(["run", ROOT / "config" / "scenarios" / "default_shock.yaml", "--bag", tmp_path / "run",
                     "--only", "shock_generator", "--namespace", "/r"])
    assert proc.returncode == 2 and "--domain-id: required with --only" in proc.stderr, proc.stderr
