"""The fault table of issue 10: any node of a processes run (clock and recorder included) that
dies (SIGKILL) or stalls (SIGSTOP) stops the run within 10 s naming it; the summary gives the
real step count; the bag is readable up to it; no process of the run is left behind."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from conftest import ROOT, SCENARIO, cli_env
from hdd_sim_ros.analysis import histories, summarize

NODES = ("bag_recorder", "shock_generator", "structural_integrator", "ramp_contact_monitor", "lockstep_clock")
STOP_WITHIN_S = 10.0


def start_run(bag, namespace, extra=(), scenario=SCENARIO):
    """``hdd-sim run`` of the default scenario that would take hours (the faults end it), JSON out."""
    args = [sys.executable, "-m", "hdd_sim_ros.cli.main", "run", scenario, "--layout", "processes", "--bag", bag,
            "--namespace", namespace, "--json", "--set", "lockstep_clock.duration_ms=1000", "--set",
            "lockstep_clock.step_timeout_s=2.0", "--set", "bag_recorder.split_max_wall_s=0.5", *extra]
    return subprocess.Popen(args, cwd=ROOT, env=cli_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, stdin=subprocess.DEVNULL)


def pid_of(node, namespace, timeout_s=60):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        out = subprocess.run(["pgrep", "-f", f"hdd_sim_ros.nodes.{node} .*__ns:={namespace}( |$)"],
                             capture_output=True, text=True).stdout.split()
        if out:
            return int(out[0])
        time.sleep(0.2)
    raise AssertionError(f"{node} never started")


def node_pids(namespace):
    return {node: pid_of(node, namespace) for node in NODES}


def left_behind(pids, namespace):
    """The nodes among ``pids`` still running (a live process with the run's namespace)."""
    alive = []
    for node, pid in pids.items():
        try:
            cmdline = Path(f"/proc/{pid}/cmdline").read_bytes().decode(errors="replace")
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except (OSError, IndexError):
            continue
        if f"__ns:={namespace}" in cmdline and state != "Z":
            alive.append(node)
    return alive


def _recorded_clock_messages(bag) -> int:
    """/clock messages in the bag's closed splits (0 before the first split closes)."""
    meta = bag / "metadata.yaml"
    if not meta.exists():
        return 0
    info = yaml.safe_load(meta.read_text())["rosbag2_bagfile_information"]
    return sum(int(t["message_count"]) for t in info["topics_with_message_count"]
               if t["topic_metadata"]["name"].endswith("/clock"))


def wait_for_steps(bag, run, steps=2, timeout_s=60):
    """Wait until closed splits hold ``steps`` steps beyond t = 0 (a kill before then leaves
    a bag with no step to check). If ``run`` (its Popen) ends first, or the time runs out,
    fail with what it printed (the run is killed then), not only "no step"."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if _recorded_clock_messages(bag) > steps:
            return
        if run.poll() is not None:
            break
        time.sleep(0.1)
    ended = run.poll()
    if ended is None:
        run.kill()
    out, err = run.communicate()
    what = f"ended with exit code {ended}" if ended is not None else f"recorded no step in {timeout_s} s (killed)"
    raise AssertionError(f"the run {what}; {_recorded_clock_messages(bag)} /clock messages in closed splits; "
                         f"stdout: {out[-1000:]!r}; stderr: {err[-3000:]}")


def finish(run, timeout_s=60):
    try:
        out, err = run.communicate(timeout=timeout_s)
    finally:
        if run.poll() is None:
            run.kill()
            run.communicate()
    return json.loads(out.strip().splitlines()[-1]), err


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGSTOP], ids=["SIGKILL", "SIGSTOP"])
@pytest.mark.parametrize("node", NODES)
def test_dead_or_stalled_node_stops_the_run_naming_it(tmp_path, node, sig):
    namespace = f"/fail_{node}_{sig.name}_{os.getpid()}"
    bag = tmp_path / "run" / "bag"
    run = start_run(tmp_path / "run", namespace)
    pids = {}
    try:
        pids = node_pids(namespace)
        wait_for_steps(bag, run)
        os.kill(pids[node], sig)
        t_fault = time.monotonic()
        result, err = finish(run)
        stopped_after = time.monotonic() - t_fault
        print(f"{node} {sig.name}: run exited {stopped_after:.2f} s after the fault; "
              f"steps {result['steps']}, bag {result['bag_steps']}: {result['reason']}")
    finally:
        for pid in pids.values():   # never leave a stopped or running node to later tests
            if left_behind({"x": pid}, namespace):
                os.kill(pid, signal.SIGKILL)
    assert run.returncode not in (0, 1), err[-3000:]
    assert node in result["reason"], result["reason"]
    assert stopped_after < STOP_WITHIN_S, f"run took {stopped_after:.1f} s to stop"
    assert left_behind(pids, namespace) == []
    # the real step count: the clock's (or, when the clock died, the bag's /clock)
    assert result["steps"] > 0
    summary = summarize(bag)
    assert summary["steps"] >= result["bag_steps"] >= 0
    if node != "bag_recorder" or sig == signal.SIGSTOP:
        # the recorder was alive (or woken up) to write everything the clock finished, but a
        # participant killed after sending its data for step n and before its outputs of step
        # n - 1 (participant.py sends the data first) never publishes those of n - 1 and n
        assert result["bag_steps"] >= result["steps"] - 2, result
        assert summary["steps"] >= result["steps"] - 2
    else:   # a killed recorder loses its open split (bag/writer.py), never the closed ones
        assert summary["steps"] <= result["steps"]
    # nothing of the step that never finished was committed to the outputs: with the recorder
    # alive the bag's last /clock is the last finished step; a killed recorder's closed splits can
    # end between a finished step's outputs and its /clock, so there the clock's count bounds them
    last_output_s = max(t[-1] for t, _ in histories(bag).values() if len(t))
    finished_s = summary["sim_time_s"]
    if node == "bag_recorder" and sig == signal.SIGKILL:
        finished_s = result["steps"] * summary["sim_time_s"] / summary["steps"]
    assert last_output_s <= finished_s + 1e-12


STEADY = ROOT / "config" / "scenarios" / "steady_femto.yaml"
NOT_CONVERGING = ["--set", "air_bearing_solver.set.solver.nx=17", "--set", "air_bearing_solver.set.solver.ny=17",
                  "--set", "air_bearing_solver.set.solver.equilibrium_tolerance=0.0000000000000000000000000000001"]


@pytest.mark.slow
@pytest.mark.parametrize("layout", ["single", "processes"])
def test_participant_exception_text_reaches_the_user(tmp_path, layout):
    """The air bearing's own "not converged" error, not just "exit code 1" (issue 10)."""
    proc = subprocess.run([sys.executable, "-m", "hdd_sim_ros.cli.main", "run", STEADY, "--layout", layout,
                           "--bag", tmp_path / layout, "--json", *NOT_CONVERGING],
                          cwd=ROOT, env=cli_env(), capture_output=True, text=True, timeout=120,
                          stdin=subprocess.DEVNULL)
    assert proc.returncode == 2, proc.stderr[-2000:]
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    assert "air_bearing_solver: RuntimeError: flying attitude not converged" in result["reason"], result["reason"]
    assert "FAILED" in proc.stderr and "flying attitude not converged" in proc.stderr


COUPLED = ROOT / "config" / "scenarios" / "opshock_lumped_femto.yaml"


@pytest.mark.slow
def test_killed_air_bearing_solver_stops_the_coupled_run_naming_it(tmp_path):
    """Issue 9: the film's node of a coupled op-shock killed mid-run: the run stops within 10 s
    naming it, with the real step count, and the bag is readable up to it."""
    namespace = f"/fail_film_{os.getpid()}"
    bag = tmp_path / "run" / "bag"
    run = start_run(tmp_path / "run", namespace, ["--set", "air_bearing_solver.grid=17",
                                                   "--set", "shock_generator.amplitude_g=100"], scenario=COUPLED)
    pids = {}
    try:
        pids = {node: pid_of(node, namespace) for node in NODES + ("air_bearing_solver",)}
        wait_for_steps(bag, run)
        os.kill(pids["air_bearing_solver"], signal.SIGKILL)
        t_fault = time.monotonic()
        result, err = finish(run)
        stopped_after = time.monotonic() - t_fault
    finally:
        for pid in pids.values():
            if left_behind({"x": pid}, namespace):
                os.kill(pid, signal.SIGKILL)
    assert run.returncode not in (0, 1), err[-3000:]
    assert "air_bearing_solver" in result["reason"], result["reason"]
    assert stopped_after < STOP_WITHIN_S, f"run took {stopped_after:.1f} s to stop"
    assert left_behind(pids, namespace) == []
    assert result["steps"] > 0
    summary = summarize(bag)
    assert summary["steps"] >= result["steps"] - 2
