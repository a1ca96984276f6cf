"""The op-shock of the node graph with the film two-way coupled to the structure (issue 9).

* Plumbing: with the film replaced by its own linearization at the steady flight
  (``air_bearing_solver.mode: linear``), the coupled graph must reproduce the run whose
  structure carries that same linearization as the drive's linear stand-in in K
  (:func:`hdd_sim_ros.core.coupled.slider_stand_in.air_bearing_matrices`): the same linear
  equations solved two ways, so to round-off and the coupling tolerance (1e-6 relative).
* Quasi-static: a pulse much slower than every structural mode leaves the lumped drive in
  static equilibrium at each instant, so the film carries the preload plus what the statics
  of the head stack give (arm spring and inertia of arm tip and slider); the film's
  clearance then equals the steady film's at that load (the slider's angles held, the lumped
  slider only translates): solved independently with the steady Reynolds equation. Within
  1 % of the clearance change, both signs.
* Convergence of the coupling: halving the coupling tolerance moves the minimum clearance
  by less than 0.01 nm.
* Layout: processes and single layouts record identical histories (slow).
"""

import numpy as np
import pytest
from scipy.optimize import brentq

from conftest import ROOT
from hdd_sim_ros import launcher
from hdd_sim_ros import scenario as scn
from hdd_sim_ros.analysis import histories
from hdd_sim_ros.core.airbearing.reynolds.equation import solve_reynolds, face_coefficients
from hdd_sim_ros.core.airbearing.steady.attitude import build_setup
from hdd_sim_ros.core.airbearing.steady.balance import ForceBalance
from hdd_sim_ros.core.airbearing.steady.fly import fly_case, load_case
from hdd_sim_ros.core.airbearing.reynolds.grid import make_grid
from hdd_sim_ros.core.structure.lumped_model import build_lumped_model, LumpedDriveParams
from hdd_sim_ros.interface_analysis import read_interface
from hdd_sim_ros.units import M_PER_NM, g_to_m_s2

FEMTO = ROOT / "config/sliders/femto_multidepth.yaml"
LUMPED = ROOT / "config/scenarios/opshock_lumped_femto.yaml"
COARSE_DRIVE = {"drive.disk.n_radial": 3, "drive.disk.n_theta": 16, "drive.reduction.base": 40,
                "drive.reduction.haa": 30, "drive.base.n_length": 10, "drive.base.n_width": 7,
                "drive.haa.n_across": 3}
GRID = 17


def _run(scenario, tmp_path, name):
    bag = tmp_path / name
    result = launcher.run_single(scenario, bag, "/t")
    assert result.ok, result.reason
    return histories(bag), read_interface(bag)


def _lumped(**sets):
    scenario = scn.load(LUMPED)
    settings = {"air_bearing_solver.grid": GRID, "lockstep_clock.participants":
                ["shock_generator", "structural_integrator", "air_bearing_solver"],
                "structural_integrator.contact_dof": "''", **sets}
    return scn.apply_overrides(scenario, [f"{k}={v}" for k, v in settings.items()])


def _drive_scenario(coupled, stiffness):
    base = {"model": "drive", "drive_model": "disk", "drive_cache_dir": "none", "output_dofs": [""],
            "contact_dof": "", **COARSE_DRIVE}
    clock = {"participants": ["shock_generator", "structural_integrator"], "dt_us": 10.0, "duration_ms": 1.0,
             "max_iterations": 10, "start_timeout_s": 60.0, "step_timeout_s": 120.0}
    shock = {"shape": "half_sine", "amplitude_g": 400.0, "pulse_width_ms": 0.5}
    if coupled:
        structure = {**base, "air_bearing": "coupled", "coupling_tolerance_nm": 1e-6,
                     "coupling_tolerance_urad": 1e-6}
        clock["participants"] = clock["participants"] + ["air_bearing_solver"]
        film = {"slider": str(FEMTO), "mode": "linear", "grid": GRID, "scheme": "tvd", "stop_on_failure": False}
    else:
        structure = {**base, "drive.air_bearing.enabled": True, "drive.air_bearing.stiffness": stiffness,
                     "drive.air_bearing.damping": None, "drive.air_bearing.preload_n": 0.014709975}
        film = None
    out = {"lockstep_clock": clock, "shock_generator": shock, "structural_integrator": structure,
           "bag_recorder": {"storage": "mcap"}}
    if film:
        out["air_bearing_solver"] = film
    return out


@pytest.mark.slow
def test_linearized_film_over_the_coupling_reproduces_the_linear_stand_in(tmp_path):
    """Model I (disk), 400 G / 0.5 ms, 100 steps of 10 us: every published DOF within 1e-6
    of its peak (the stand-in is K_ab = -T^T R S T in the structure; the coupled run sends
    the same S T u over the lockstep topics and solves the interface by Newton)."""
    flight = fly_case(load_case(FEMTO), grid=(GRID, GRID), scheme="tvd", grid_options={})
    stiffness = np.asarray(flight.stiffness).tolist()
    stand_in, _ = _run(_drive_scenario(False, stiffness), tmp_path, "stand_in")
    coupled, iface = _run(_drive_scenario(True, stiffness), tmp_path, "coupled")
    keys = [k for k in stand_in if k.startswith("structure/")]
    assert keys
    for key in keys:
        (ta, a), (tb, b) = stand_in[key], coupled[key]
        np.testing.assert_array_equal(ta, tb)
        peak = np.max(np.abs(a))
        assert peak > 0
        assert np.max(np.abs(a - b)) <= 1e-6 * peak, key
    # the film saw the structure's gap: fh moves with the disk and slider (nm-scale)
    t, fh = iface.attitude["fh"]
    assert np.ptp(fh) > 0.05 * M_PER_NM


def _steady_fh_at_load(case, theta_s, load_n, grid):
    """fh at which the steady film at the steady pitch and roll carries ``load_n`` (the
    lumped slider only translates)."""
    g = make_grid(case.geometry, grid, grid)
    setup = build_setup(case.geometry, case.conditions, g, theta_s[0], scheme="tvd")
    balance = ForceBalance(setup, case.conditions, case.geometry, None, False, None)

    def load(fh):
        theta = (fh, theta_s[1], theta_s[2])
        sol = solve_reynolds(setup, face_coefficients(setup, *theta), tol=1e-10)
        assert sol.converged
        return balance.loads(sol.P, theta)[0]
    return brentq(lambda fh: load(fh) - load_n, 0.5 * theta_s[0], 2.0 * theta_s[0], xtol=1e-15)


@pytest.mark.slow
@pytest.mark.parametrize("amplitude_g", [200.0, -200.0])
def test_slow_pulse_gives_the_steady_film_at_the_quasi_static_load(tmp_path, amplitude_g):
    """A 20 ms half-sine (the lumped drive's lowest mode is 1 kHz: quasi-static to ~1e-3),
    10 us steps to its peak: the film's fh change equals the steady film's at the load
    preload - (m_arm + m_slider) a - k_arm u_arm (the head stack's statics with the recorded
    arm-tip displacement) within 1 % of the change."""
    scenario = _lumped(**{"shock_generator.amplitude_g": amplitude_g, "shock_generator.pulse_width_ms": 20.0,
                          "lockstep_clock.dt_us": 10.0, "lockstep_clock.duration_ms": 10.0})
    hist, iface = _run(scenario, tmp_path, "slow")
    case = load_case(FEMTO)
    flight = fly_case(case, grid=(GRID, GRID), scheme="tvd", grid_options={})
    theta_s = np.array([flight.fh_m, flight.pitch_rad, flight.roll_rad])
    d = build_lumped_model(LumpedDriveParams(air_bearing_stiffness_n_m=0.0))
    m = np.diag(d.M.toarray() if hasattr(d.M, "toarray") else d.M)
    m_arm, m_slider = m[d.dof_names.index("arm_tip")], m[d.dof_names.index("slider")]
    params = LumpedDriveParams()
    from hdd_sim_ros.core.structure.lumped_model import derive_lumped_values
    k_arm = derive_lumped_values(params).k_arm
    t, fh = iface.attitude["fh"]
    u_arm = hist["structure/arm_tip"][1][-1]
    a = g_to_m_s2(amplitude_g)   # the peak, at the last step
    load = flight.load_n - (m_arm + m_slider) * a - k_arm * u_arm
    expected = _steady_fh_at_load(case, theta_s, load, GRID) - theta_s[0]
    change = fh[-1] - fh[0]
    assert np.sign(change) == np.sign(amplitude_g)
    assert change == pytest.approx(expected, rel=1e-2)


@pytest.mark.slow
def test_halving_the_coupling_tolerance_moves_the_minimum_clearance_by_under_0_01_nm(tmp_path):
    """1 ms of the lumped coupled op-shock (400 G / 0.5 ms) at the scenario's tolerance and
    at half of it."""
    runs = {}
    for tol in (0.002, 0.001):
        _, iface = _run(_lumped(**{"structural_integrator.coupling_tolerance_nm": tol,
                                   "structural_integrator.coupling_tolerance_urad": tol}), tmp_path, f"tol{tol}")
        runs[tol] = iface.clearance["min"][1].min()
    assert abs(runs[0.002] - runs[0.001]) < 0.01 * M_PER_NM


@pytest.mark.slow
def test_processes_and_single_layouts_record_identical_coupled_histories(tmp_path):
    """The lumped coupled op-shock (33 x 33 film, ramps on) for 0.1 ms in both layouts: every
    recorded history bit for bit, and the coupling took the same iterations."""
    import json
    import subprocess
    import sys

    from conftest import cli_env
    out = {}
    for layout in ("single", "processes"):
        bag = tmp_path / layout
        proc = subprocess.run([sys.executable, "-m", "hdd_sim_ros.cli.main", "run", LUMPED, "--layout", layout,
                               "--bag", bag, "--json", "--set", "lockstep_clock.duration_ms=0.1"], cwd=ROOT,
                              env=cli_env(), capture_output=True, text=True, timeout=300, stdin=subprocess.DEVNULL)
        assert proc.returncode == 0, proc.stderr[-3000:]
        out[layout] = json.loads(proc.stdout.strip().splitlines()[-1])
    single, processes = histories(out["single"]["bag"]), histories(out["processes"]["bag"])
    assert set(single) == set(processes)
    for key in single:
        np.testing.assert_array_equal(single[key][1], processes[key][1], err_msg=key)
    a, b = read_interface(out["single"]["bag"]), read_interface(out["processes"]["bag"])
    for name in ("min", "x", "y"):
        np.testing.assert_array_equal(a.clearance[name][1], b.clearance[name][1])
    assert out["single"]["interface"] == out["processes"]["interface"]


@pytest.mark.parametrize("settings, named", [
    (["lockstep_clock.participants=[shock_generator, structural_integrator]"], "structural_integrator.air_bearing"),
    (["structural_integrator.air_bearing=none"], "air_bearing_solver.mode"),
    (["structural_integrator.coupling_tolerance_nm=0"], "structural_integrator.coupling_tolerance_nm"),
    (["structural_integrator.air_bearing=two_way"], "structural_integrator.air_bearing"),
    (["air_bearing_solver.mode=quasi"], "air_bearing_solver.mode"),
    (["air_bearing_solver.grid=1"], "air_bearing_solver.grid"),
])
def test_bad_coupling_settings_are_named_before_anything_runs(settings, named):
    scenario = scn.apply_overrides(scn.load(LUMPED), settings)
    with pytest.raises(scn.ScenarioError, match=named.replace(".", r"\.")):
        launcher.check(scenario)


@pytest.mark.slow
def test_negative_long_pulse_failure_is_a_crush_and_ends_the_run(tmp_path):
    """Reference 3.3.2.2 (Fig. 3.15): under a strong negative 2 ms shock the film is compressed
    and stiff, its net force stays positive, and the slider is pushed onto the disk by the
    inertia load: a crush. The run ends there (stop_on_failure), ok, with the failure on
    air_bearing/failure and the last recorded clearance at or below 0."""
    scenario = _lumped(**{"shock_generator.amplitude_g": -4000.0, "shock_generator.pulse_width_ms": 2.0,
                          "lockstep_clock.duration_ms": 2.0})
    bag = tmp_path / "crush"
    result = launcher.run_single(scenario, bag, "/t")
    assert result.ok and "stopped by air_bearing_solver" in result.reason, result.reason
    assert result.sim_time_s < 2.0e-3
    from hdd_sim_ros.interface_analysis import interface_summary
    summary = interface_summary(bag)
    assert summary["failure"]["mechanism"] == "crush"
    assert summary["net_force_n"]["min"] > 0
    from hdd_sim_ros.bag.reader import read_messages
    failures = [m for topic, _, _, m in read_messages(bag) if topic.endswith("air_bearing/failure")]
    assert len(failures) == 1 and "crush" in failures[0].message


@pytest.mark.slow
def test_positive_short_pulse_failure_is_a_head_slap(tmp_path):
    """Reference 3.3.2.1 (Fig. 3.12): under a strong positive 0.5 ms shock the head stack pulls
    the slider away, the film expands and its net force goes negative (the film holds the
    slider by suction), the slider lifts off and is thrown back onto the disk: a head-slap,
    net force below zero before contact."""
    scenario = _lumped(**{"shock_generator.amplitude_g": 1500.0, "shock_generator.pulse_width_ms": 0.5,
                          "lockstep_clock.duration_ms": 2.5})
    bag = tmp_path / "slap"
    result = launcher.run_single(scenario, bag, "/t")
    assert result.ok and "stopped by air_bearing_solver" in result.reason, result.reason
    from hdd_sim_ros.interface_analysis import interface_summary
    summary = interface_summary(bag)
    failure = summary["failure"]
    assert failure["mechanism"] == "head-slap"
    assert failure["negative_force_time_ms"] < failure["time_ms"]
    assert summary["net_force_n"]["min"] < 0


@pytest.mark.slow
def test_the_films_per_step_outputs_are_checked_for_completeness(tmp_path):
    """The film's attitude, force, clearance and force split are per-step topics from the
    steady flight (step 0) on: a coupled run has every one of them for every step, and one
    message the recorder acknowledges but does not write fails the run naming the step."""
    from hdd_sim_ros.lockstep.clock import EXIT_BAG_INCOMPLETE
    s = _lumped(**{"lockstep_clock.duration_ms": 0.02, "lockstep_clock.dt_us": 1.0})
    topics = launcher.step_topics(launcher.check(s)[1])
    for name in ("attitude", "force", "clearance", "force_parts"):
        assert f"air_bearing/{name}" in topics
    assert "air_bearing/pressure" not in topics and "air_bearing/failure" not in topics
    result = launcher.run_single(s, tmp_path / "whole", "/whole")
    assert result.ok and result.bag_steps == result.steps == 20, result.reason
    dropped = scn.apply_overrides(s, ["bag_recorder.drop_for_test=air_bearing/clearance@7"])
    result = launcher.run_single(dropped, tmp_path / "drop", "/drop")
    assert not result.ok and result.exit_code == EXIT_BAG_INCOMPLETE
    assert "step 7 " in result.reason and "/drop/air_bearing/clearance" in result.reason
