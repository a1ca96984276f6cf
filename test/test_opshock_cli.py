"""``hdd-sim opshock``: the coupled op-shock graph set up from flags (one implementation: the
scenario it builds runs exactly as ``hdd-sim run``)."""
import argparse
import json
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT, cli_env
from hdd_sim_ros.cli import opshock
from hdd_sim_ros.core.coupled.drive_plant import build_plant, default_cache_dir
from hdd_sim_ros.core.structure.parts_actuator import HAAParams
from hdd_sim_ros.participants.drive_outputs import load_drive_spec

FEMTO = ROOT / "config/sliders/femto_multidepth.yaml"


def _args(*argv):
    parser = argparse.ArgumentParser()
    opshock.add_arguments(parser)
    return parser.parse_args([str(a) for a in argv])


def test_flags_make_the_op_shock_scenario():
    s = opshock.build_scenario(_args(FEMTO, "--amplitude-g", 300, "--pulse-ms", 0.5, "--negative", "--drive-model",
                                     "disk", "--ramps", "rigid", "--grid", 17, "--settle", 1.0))
    assert s["shock_generator"]["amplitude_g"] == -300.0
    assert s["shock_generator"]["pulse_width_ms"] == 0.5
    assert s["lockstep_clock"]["duration_ms"] == pytest.approx(1.0)
    assert s["structural_integrator"]["drive_model"] == "disk"
    assert s["structural_integrator"]["air_bearing"] == "coupled"
    assert s["air_bearing_solver"]["mode"] == "transient" and s["air_bearing_solver"]["grid"] == 17
    assert s["ramp_contact_monitor"]["top"] == s["ramp_contact_monitor"]["bottom"] == "rigid"
    lumped = opshock.build_scenario(_args(FEMTO, "--drive-model", "lumped", "--ramps", "none"))
    assert lumped["structural_integrator"]["model"] == "lumped"
    assert "ramp_contact_monitor" not in lumped["lockstep_clock"]["participants"]
    assert not any(k.startswith("drive") for k in lumped["structural_integrator"])


def _opshock(*args):
    return subprocess.run([sys.executable, "-m", "hdd_sim_ros.cli.main", "opshock", str(FEMTO), "--grid", "17",
                           *map(str, args)], cwd=ROOT, env=cli_env(), capture_output=True, text=True, timeout=600,
                          stdin=subprocess.DEVNULL)


@pytest.mark.slow
def test_cli_runs_the_coupled_graph_and_reports_the_interface(tmp_path):
    """A short negative shock on the lumped drive: the run's JSON carries the interface summary
    (the clearance closes under a negative shock), and the plots include interface.png."""
    run = _opshock("--drive-model", "lumped", "--amplitude-g", 300, "--pulse-ms", 0.1, "--negative", "--settle", 0,
                   "--bag", tmp_path / "run", "--json", "--plots")
    assert run.returncode == 0, run.stderr[-2000:]
    out = json.loads(run.stdout.strip().splitlines()[-1])
    iface = out["interface"]
    assert iface["min_clearance_nm"] < iface["steady_clearance_nm"]
    assert iface["failure"] is None
    assert (tmp_path / "run" / "interface.png").stat().st_size > 10_000


@pytest.mark.parametrize("args, text", [(["--dt-us", "0"], "--dt-us"), (["--pulse-ms", "-1"], "--pulse-ms"),
                                        (["--grid", "4"], "--grid"), (["--drive-model", "V"], "--drive-model")])
def test_bad_arguments_are_named(cli_here, args, text):
    run = cli_here(["opshock", FEMTO, "--grid", "17", *args])
    assert run.returncode == 2 and text in run.stderr, run.stderr[-800:]


def test_drive_gap_rows_give_the_published_disk_motion():
    """The FE drive's disk gap rows give, at the slider centre, exactly the disk w the structural
    integrator publishes (fh + pitch L/2 = w), and the slider gap rows are the slider's motion
    less the disk's (a translation of the whole drive leaves the gap unchanged)."""
    spec = load_drive_spec({"drive_path": "config/drives/drive_2p5in.yaml", "drive_model": "disk",
                            "ramp_angle_rad": 1.15})
    plant = build_plant(spec, default_cache_dir())
    L = HAAParams().slider_length_m
    centre = plant.gap_rows[0] + 0.5 * L * plant.gap_rows[1]
    assert abs(centre - plant.rows[0]).max() < 1e-12
    r = np.asarray(plant.r, float)   # 1 on every z translation: a rigid lift of everything
    assert np.abs(plant.slider_gap_rows @ r).max() < 1e-9
