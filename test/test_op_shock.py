"""Op-shock of the HDI on the nonlinear air bearing (flexible disk, rigid arm, one-way coupled): the
quasi-static limit, the sign conventions, the disk motion and the critical-shock search.

Quasi-static reference: a shock much longer than the air bearing's response time is an
extra load m a on the slider (m its mass; a positive shock pulls it away from the disk), so
at the pulse's peak the clearance is the steady flight's at preload - m a (solve_attitude,
same grid): an exact limit of the equations of core/coupled/op_shock.py, which also
shows the nonlinear film (a closing gap stiffens it: the negative shock moves it less).
"""
import dataclasses
import json
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT, cli_env
from hdd_sim_ros.core.airbearing.steady.attitude import solve_attitude
from hdd_sim_ros.core.airbearing.steady.fly import load_case
from hdd_sim_ros.core.coupled.op_shock import lumped_disk_motion, op_shock
from hdd_sim_ros.core.airbearing.dynamics.slider_dynamics import SliderBody, SliderDynamics
from hdd_sim_ros.core.shock import HalfSine
from hdd_sim_ros.units import g_to_m_s2

FEMTO = ROOT / "config/sliders/femto_multidepth.yaml"
GRID = (17, 17)


@pytest.fixture(scope="module")
def femto():
    case = load_case(FEMTO)
    return case, solve_attitude(case.geometry, case.conditions, grid=GRID, scheme="tvd", tol=1e-8)


@pytest.mark.parametrize("amplitude_g", [100.0, -100.0])
def test_slow_shock_is_the_quasi_static_load_change(femto, amplitude_g):
    """A 4 ms half-sine (4 us steps): the clearance change at the peak within 1 % of the
    steady flight at preload - m a (the positive and negative changes differ: 0.247 and
    -0.234 nm here, the nonlinear film)."""
    case, steady = femto
    T = 4e-3
    m = SliderBody.block(case.geometry).mass_kg
    loaded = dataclasses.replace(case.conditions, preload_n=case.conditions.preload_n - m * g_to_m_s2(amplitude_g))
    qs = solve_attitude(case.geometry, loaded, grid=GRID, scheme="tvd", tol=1e-8)
    dyn = SliderDynamics(case.geometry, case.conditions, grid=GRID, scheme="tvd", steady=steady)
    r = op_shock(dyn, HalfSine(amplitude_m_s2=g_to_m_s2(amplitude_g), pulse_width_s=T), duration_s=T / 2, dt_s=4e-6)
    change, expected = r.min_gap_m[-1] - r.min_gap_m[0], qs.min_gap_m - steady.min_gap_m
    assert change == pytest.approx(expected, rel=1e-2)
    assert np.sign(change) == np.sign(amplitude_g)
    assert abs(expected) > 0.2e-9


def test_lumped_disk_moves_toward_the_slider_under_a_positive_shock():
    """The lumped drive's disk under a positive 400 G / 0.5 ms shock moves toward the
    slider (d < 0) by tens of um, and its rates agree with differences of its motion."""
    dm = lumped_disk_motion(HalfSine(amplitude_m_s2=g_to_m_s2(400.0), pulse_width_s=0.5e-3), 1e-3)
    d, v, a = dm.d[:, 0], dm.d_dot[:, 0], dm.d_ddot[:, 0]
    assert d.min() < -20e-6 and abs(d.min()) > abs(d.max())
    dt = dm.t_s[1] - dm.t_s[0]
    assert np.allclose(np.gradient(d, dt)[5:-5], v[5:-5], atol=2e-3 * np.abs(v).max())
    assert np.allclose(np.gradient(v, dt)[5:-5], a[5:-5], atol=2e-2 * np.abs(a).max())
    assert np.all(dm.at(-1.0)[0] == 0.0)


def _opshock(*args):
    return subprocess.run([sys.executable, "-m", "hdd_sim_ros.cli.main", "opshock", str(FEMTO), "--grid", "17",
                           "--dt-us", "0.5", *args], cwd=ROOT, env=cli_env(), capture_output=True, text=True,
                          timeout=600, stdin=subprocess.DEVNULL)


def test_cli_single_run_and_critical_search(tmp_path):
    """One run (JSON, plot), then a critical search against a 0.3 nm clearance loss: the
    bisection's last failing and passing runs bracket the reported amplitude."""
    run = _opshock("--amplitude-g", "300", "--pulse-ms", "0.1", "--negative", "--json", "--plots", str(tmp_path))
    assert run.returncode == 0, run.stderr[-2000:]
    out = json.loads(run.stdout)
    assert out["sign"] == "negative" and not out["failed"]
    assert out["min_clearance_nm"] < out["steady_min_gap_nm"]
    assert (tmp_path / "clearance.png").stat().st_size > 10_000
    failure = out["steady_min_gap_nm"] - 0.3
    run = _opshock("--pulse-ms", "0.1", "--negative", "--critical", "--failure-nm", f"{failure:.4f}",
                   "--high-g", "1600", "--tolerance-g", "100", "--disk", "rigid", "--json")
    assert run.returncode == 0, run.stderr[-2000:]
    row = json.loads(run.stdout)["critical"][0]
    assert row["critical_g"] is not None, row
    failed = [r["amplitude_g"] for r in row["runs"] if r["failed"]]
    passed = [r["amplitude_g"] for r in row["runs"] if not r["failed"]]
    assert min(failed) == row["critical_g"]
    assert not passed or max(passed) < row["critical_g"] <= max(passed) + 100.0


def test_bad_arguments_are_named():
    for args, text in [(["--dt-us", "0"], "--dt-us"), (["--pulse-ms", "-1"], "--pulse-ms"),
                       (["--grid", "4"], "--grid")]:
        run = _opshock(*args)
        assert run.returncode == 2 and text in run.stderr and "Traceback" not in run.stderr, run.stderr[-800:]


def test_drive_disk_motion_is_the_published_disk_motion():
    """The FE disk model's gap rows give, at the slider centre, exactly the disk w that the
    structural integrator publishes (fh + pitch L/2 = w), and a shock moves it."""
    from hdd_sim_ros.core.coupled.drive_plant import build_plant, default_cache_dir
    from hdd_sim_ros.participants.drive_outputs import load_drive_spec
    from hdd_sim_ros.core.coupled.op_shock import drive_disk_motion
    from hdd_sim_ros.core.structure.parts_actuator import HAAParams
    spec = load_drive_spec({"drive_path": "config/drives/drive_2p5in.yaml", "drive_model": "disk",
                            "ramp_angle_rad": 1.15})
    plant = build_plant(spec, default_cache_dir())
    L = HAAParams().slider_length_m
    centre = plant.gap_rows[0] + 0.5 * L * plant.gap_rows[1]
    assert abs(centre - plant.rows[0]).max() < 1e-12
    dm = drive_disk_motion(spec, HalfSine(amplitude_m_s2=g_to_m_s2(400.0), pulse_width_s=0.5e-3), 0.3e-3)
    w = dm.d[:, 0] + 0.5 * L * dm.d[:, 1]
    assert w.min() < -10e-6                       # toward the slider under a positive shock
    assert np.abs(dm.d[:, 2]).max() > 1e-4        # the disk tilts under the slider (mrad)


def test_cli_with_a_finite_element_disk():
    run = _opshock("--amplitude-g", "200", "--pulse-ms", "0.05", "--negative", "--disk", "drive", "--json")
    assert run.returncode == 0, run.stderr[-2000:]
    out = json.loads(run.stdout)
    assert out["disk"] == "drive" and out["min_clearance_nm"] < out["steady_min_gap_nm"]
