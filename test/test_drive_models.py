"""The four structure models of section 3.3.1 (hdd_sim_ros.core.structure.drive).

Sources: Fig. 3.3 of the reference (400 G, 2 ms positive half-sine: disk displacement at
the slider equal for models I and III, equal for II and IV, different between I and II);
the average-acceleration Newmark rule conserves the energy of an undamped linear system
(Hughes, The Finite Element Method, 2000, sec. 9.3), here to 1e-9 relative.
"""
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse.linalg as spla
import yaml

from hdd_sim_ros.core.integrate.newmark import NewmarkParams, NewmarkSolver
from hdd_sim_ros.core.shock import HalfSine
from hdd_sim_ros.core.structure.drive import MODELS, apply_overrides, build_drive, load_drive_config

DRIVE = Path(__file__).resolve().parents[1] / "config" / "drives" / "drive_2p5in.yaml"
COARSE = ["disk.n_radial=3", "disk.n_theta=16", "reduction.base=60", "reduction.haa=40"]
G = 9.80665


@pytest.fixture(scope="module")
def coarse():
    raw = apply_overrides(yaml.safe_load(DRIVE.read_text()), COARSE)
    return load_drive_config(raw), {}


def disk_at_slider_history(drive, t_end_s=3e-3, dt_ns=10_000):
    m = drive.model
    solver = NewmarkSolver(m.M, m.C, m.K, NewmarkParams(), varying=drive.system.varying)
    pulse = HalfSine(400 * G, 2e-3)
    Mr = m.M @ m.r
    row = drive.disk_at_slider_rows()[0]
    state = solver.initial_state(np.zeros(m.n), np.zeros(m.n), np.zeros(m.n))
    out = []
    for k in range(1, int(round(t_end_s * 1e9 / dt_ns)) + 1):
        state = solver.step(state, dt_ns, -Mr * pulse.acceleration_m_s2(k * dt_ns * 1e-9))
        out.append(float((row @ state.u)[0]))
    return np.array(out)


@pytest.mark.slow
def test_fig_3_3_disk_response_at_slider_pairs_models_I_III_and_II_IV(coarse):
    """I == III (same disk BC, 1e-9 of the peak); II ~ IV (within 10 % of the peak); I vs II differ > 20 %."""
    config, cache = coarse
    w = {name: disk_at_slider_history(build_drive(config, name, parts_cache=cache)) for name in MODELS}
    peak = np.abs(w["disk"]).max()
    assert peak > 0
    assert np.abs(w["disk"] - w["actuator"]).max() < 1e-9 * peak
    assert np.abs(w["disk_support"] - w["full"]).max() < 0.10 * np.abs(w["full"]).max()
    assert np.abs(w["disk"] - w["disk_support"]).max() > 0.20 * peak
    # positive shock: the disk moves toward the slider (-z, section 3.2)
    assert w["disk"][np.argmax(np.abs(w["disk"]))] < 0


@pytest.mark.slow
def test_undamped_full_model_conserves_energy_with_average_acceleration(coarse):
    """Full model, no damping, no gyroscopic terms: total energy constant to 1e-9 over 300 steps.

    (A random velocity on every DOF instead drifts ~4e-7: round-off of a K whose eigenvalues
    span 1e-5..1e12 in mixed translation/rotation units, not a property of the scheme.)"""
    config, cache = coarse
    drive = build_drive(config, "full", damping=False, parts_cache=cache)
    m = drive.model
    assert m.C.nnz == 0 and drive.system.varying == ()
    solver = NewmarkSolver(m.M, m.C, m.K, NewmarkParams(0.25, 0.5))
    # released from the static deflection under a 400 G load (every structural mode takes part)
    u0 = spla.spsolve(m.K.tocsc(), -(m.M @ m.r) * 400 * G)
    state = solver.initial_state(u0, np.zeros(m.n), np.zeros(m.n))
    e0 = sum(solver.energy(state))
    zero = np.zeros(m.n)
    drift = 0.0
    for _ in range(300):
        state = solver.step(state, 10_000, zero)
        drift = max(drift, abs(sum(solver.energy(state)) - e0) / e0)
    assert drift < 1e-9


def test_unknown_model_name_lists_the_valid_models(coarse):
    config, _ = coarse
    with pytest.raises(ValueError, match=r"unknown drive model 'fulll'; valid models: disk, disk_support, actuator, full"):
        build_drive(config, "fulll")


def test_unknown_config_key_lists_the_valid_keys():
    raw = yaml.safe_load(DRIVE.read_text())
    raw["disk"]["thicknes_m"] = 1e-3
    with pytest.raises(ValueError, match=r"disk.thicknes_m: unknown key; valid: .*thickness_m"):
        load_drive_config(raw)


def test_master_count_below_the_interface_dofs_is_rejected(coarse):
    """A reduction that cannot hold every interface DOF names the part and the required count."""
    raw = apply_overrides(yaml.safe_load(DRIVE.read_text()), COARSE + ["reduction.haa=5"])
    with pytest.raises(ValueError, match=r"component haa: n_masters must be an int between the \d+ required"):
        build_drive(load_drive_config(raw), "disk")


def test_override_with_a_misspelt_key_names_the_valid_keys():
    raw = yaml.safe_load(DRIVE.read_text())
    with pytest.raises(ValueError, match=r"disk.rmp: unknown key; valid: .*rpm"):
        load_drive_config(apply_overrides(raw, ["disk.rmp=7200"]))
