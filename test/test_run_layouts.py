"""End-to-end runs through the launcher: both layouts, identical histories, constraint kept."""
import json

import numpy as np
import pytest

from conftest import SCENARIO
from hdd_sim_ros.analysis import histories, summarize

GAP_M = 100e-6  # ramp_contact_monitor.gap_um in config/scenarios/default_shock.yaml
SHORT = ["--set", "lockstep_clock.duration_ms=0.25", "--set", "shock_generator.amplitude_g=1500"]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The same short contact scenario in both layouts (1500 G drives the disk into the top ramp)."""
    import subprocess
    import sys

    from conftest import ROOT, cli_env
    out = {}
    for layout in ("single", "processes"):
        bag = tmp_path_factory.mktemp(layout) / "run"
        proc = subprocess.run([sys.executable, "-m", "hdd_sim_ros.cli.main", "run", SCENARIO, "--layout", layout,
                               "--bag", bag, "--json", *SHORT], cwd=ROOT, env=cli_env(), capture_output=True,
                              text=True, timeout=180, stdin=subprocess.DEVNULL)
        assert proc.returncode == 0, proc.stderr[-3000:]
        out[layout] = json.loads(proc.stdout.strip().splitlines()[-1])
    return out


@pytest.mark.slow
def test_run_json_has_the_promised_keys(runs):
    for result in runs.values():
        assert {"steps", "sim_time_s", "wall_time_s", "bag", "peaks"} <= set(result)
        assert result["steps"] == 250
        assert result["sim_time_s"] == pytest.approx(0.25e-3)
        assert set(result["peaks"]) >= {"disk_at_slider", "disk_at_ramp", "arm_tip", "slider"}


@pytest.mark.slow
def test_processes_and_single_layouts_record_identical_histories(runs):
    single, processes = histories(runs["single"]["bag"]), histories(runs["processes"]["bag"])
    assert set(single) == set(processes)
    for key in single:
        np.testing.assert_array_equal(single[key][0], processes[key][0], err_msg=key)
        np.testing.assert_array_equal(single[key][1], processes[key][1], err_msg=key)
    assert runs["single"]["peaks"] == runs["processes"]["peaks"]


@pytest.mark.slow
def test_rigid_ramp_holds_the_disk_within_the_gap(runs):
    """Rigid top ramp (slider side, -z): w_disk >= -g0 at every step, and contact did happen."""
    h = histories(runs["single"]["bag"])
    _, w = h["structure/disk_at_ramp"]
    assert w.min() >= -GAP_M * (1 + 1e-9)
    summary = summarize(runs["single"]["bag"])
    assert summary["ramp"]["top"]["contact_steps"] > 0
    assert summary["iterations"]["max"] == 2  # two-pass scheme of Fig. 4.4 on contact steps


@pytest.mark.slow
def test_participant_can_ask_the_clock_for_a_smaller_dt(tmp_path):
    """Near contact the ramp monitor asks for dt/10 (dissertation section 2.5); the clock obeys."""
    from hdd_sim_ros import launcher
    from hdd_sim_ros import scenario as scn
    from hdd_sim_ros.bag.reader import read_messages
    s = scn.apply_overrides(scn.load(SCENARIO), ["lockstep_clock.duration_ms=0.25", "shock_generator.amplitude_g=1500",
                                                 "ramp_contact_monitor.refine_within_um=20"])
    result = launcher.run_single(s, tmp_path / "bag", "/refine")
    assert result.ok, result.reason
    dts = {int(m.data[3]) for topic, _, _, m in read_messages(tmp_path / "bag") if topic.endswith("lockstep/tick")
           and int(m.data[4]) == 0}
    assert {1000, 100} <= dts  # dt_us = 1.0 in the scenario, and a tenth of it near the ramp
    assert result.sim_time_s == pytest.approx(0.25e-3)


def test_real_time_factor_paces_the_clock(tmp_path):
    """real_time_factor 0.1: 20 ms of simulated time take at least 0.2 s of wall time."""
    from hdd_sim_ros import launcher
    from hdd_sim_ros import scenario as scn
    s = scn.apply_overrides(scn.load(SCENARIO), ["lockstep_clock.duration_ms=20", "lockstep_clock.dt_us=500",
                                                 "lockstep_clock.real_time_factor=0.1"])
    result = launcher.run_single(s, tmp_path / "bag", "/paced")
    assert result.ok and result.steps == 40
    assert 0.2 <= result.wall_time_s < 5.0
