"""SIGINT, SIGTERM, SIGHUP (and a double Ctrl-C) to ``hdd-sim run`` stop every node, close the
bag, print the summary with the real step count and exit 128 + signal; nothing is left behind,
not even when the launcher itself is killed."""
import os
import signal
import time

import pytest

from hdd_sim_ros.analysis import summarize
from hdd_sim_ros.bag import recover_note
from test_run_failures import finish, left_behind, node_pids, start_run, wait_for_steps


@pytest.mark.slow
@pytest.mark.parametrize("sigs", [(signal.SIGINT,), (signal.SIGTERM,), (signal.SIGHUP,),
                                  (signal.SIGINT, signal.SIGINT)],
                         ids=["SIGINT", "SIGTERM", "SIGHUP", "double-SIGINT"])
def test_signal_stops_every_node_and_closes_the_bag(tmp_path, sigs):
    namespace = f"/sig_{'_'.join(s.name for s in sigs)}_{os.getpid()}"
    bag = tmp_path / "run" / "bag"
    run = start_run(tmp_path / "run", namespace)
    pids = node_pids(namespace)
    wait_for_steps(bag, run)
    for sig in sigs:
        run.send_signal(sig)
        time.sleep(0.3)
    t_signal = time.monotonic()
    result, err = finish(run)
    assert run.returncode == 128 + sigs[0], err[-3000:]
    assert time.monotonic() - t_signal < 10.0
    assert f"interrupted by {sigs[0].name}" in result["reason"]
    assert "Traceback" not in err
    assert left_behind(pids, namespace) == []
    assert recover_note(bag) is None   # closed: no open split, no leftovers
    summary = summarize(bag)
    assert result["steps"] > 0
    if len(sigs) == 1:   # a clean stop: every step the clock finished is in the bag
        assert result["bag_steps"] == result["steps"] == summary["steps"], result
    else:                # forced: the bag is closed and readable, up to what reached the recorder
        assert "forced by a second signal" in result["reason"]
        assert 0 <= result["bag_steps"] <= result["steps"]


@pytest.mark.slow
def test_sigint_in_the_single_layout_stops_cleanly_with_a_summary(tmp_path):
    import subprocess
    import sys

    from conftest import ROOT, SCENARIO, cli_env
    run = subprocess.Popen([sys.executable, "-m", "hdd_sim_ros.cli.main", "run", SCENARIO, "--layout", "single",
                            "--bag", tmp_path / "run", "--json", "--set", "lockstep_clock.duration_ms=1000",
                            "--set", "bag_recorder.split_max_wall_s=0.5"], cwd=ROOT, env=cli_env(),
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, stdin=subprocess.DEVNULL)
    wait_for_steps(tmp_path / "run" / "bag", run)
    run.send_signal(signal.SIGINT)
    result, err = finish(run)
    assert run.returncode == 130, err[-3000:]
    assert "interrupted by SIGINT" in result["reason"] and "Traceback" not in err
    assert result["bag_steps"] == result["steps"] > 0
    assert recover_note(tmp_path / "run" / "bag") is None


@pytest.mark.slow
def test_killed_launcher_leaves_no_node_behind(tmp_path):
    """SIGKILL cannot be handled: the nodes get SIGTERM from the kernel (PR_SET_PDEATHSIG)
    and stop, the recorder closing the bag."""
    namespace = f"/orphan_{os.getpid()}"
    bag = tmp_path / "run" / "bag"
    run = start_run(tmp_path / "run", namespace)
    pids = node_pids(namespace)
    wait_for_steps(bag, run)
    run.kill()
    run.communicate()
    deadline = time.monotonic() + 15.0
    while left_behind(pids, namespace) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert left_behind(pids, namespace) == []
    assert recover_note(bag) is None
    assert summarize(bag)["steps"] > 0
