"""Physics through the whole lockstep graph (single layout): exported FE model, SRS, tabulated shock."""
import numpy as np
import pytest

from hdd_sim_ros import launcher
from hdd_sim_ros import scenario as scn
from hdd_sim_ros.analysis import histories
from _srs_exact import half_sine_peak_relative_displacement
from hdd_sim_ros.units import g_to_m_s2

FN_HZ = 1000.0
MASS_KG = 1e-3


def _sdof_scenario(tmp_path, pulse_width_ms, extra=()):
    model = tmp_path / "sdof.npz"
    k = MASS_KG * (2 * np.pi * FN_HZ) ** 2
    np.savez(model, M=[[MASS_KG]], K=[[k]], r=[1.0], dof_names=["mass"])
    base = {
        "lockstep_clock": {"participants": ["shock_generator", "structural_integrator"], "dt_us": 1.0,
                           "duration_ms": pulse_width_ms + 2.5},
        "shock_generator": {"shape": "half_sine", "amplitude_g": 400.0, "pulse_width_ms": pulse_width_ms},
        "structural_integrator": {"model": "npz", "model_path": str(model)},
    }
    return scn.apply_overrides(base, extra)


@pytest.mark.slow
@pytest.mark.parametrize("fn_t", [0.2, 0.5, 1.0, 3.0])
def test_exported_sdof_model_matches_closed_form_srs(tmp_path, fn_t):
    """Peak |u| within 0.5 % of the closed-form half-sine maximax (Harris' Shock and Vibration
    Handbook ch. 8; derived in test/_srs_exact.py), run through shock generator + integrator."""
    pulse_s = fn_t / FN_HZ
    result = launcher.run_single(_sdof_scenario(tmp_path, pulse_s * 1e3), tmp_path / "bag", "/srs")
    assert result.ok, result.reason
    _, u = histories(tmp_path / "bag")["structure/mass"]
    expected = half_sine_peak_relative_displacement(FN_HZ, pulse_s, g_to_m_s2(400.0))
    assert np.max(np.abs(u)) == pytest.approx(expected, rel=5e-3)


@pytest.mark.slow
def test_tabulated_csv_shock_equals_the_same_half_sine(tmp_path):
    """A CSV sampled from the half-sine (every 1 us, in G) drives the same response to 1e-6."""
    t = np.arange(0, 0.5e-3 + 1e-9, 1e-6)
    csv = tmp_path / "pulse.csv"
    np.savetxt(csv, np.c_[t, 400.0 * np.sin(np.pi * t / 0.5e-3)], delimiter=",", header="time_s,accel_g")
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    ref = launcher.run_single(_sdof_scenario(tmp_path / "a", 0.5), tmp_path / "a" / "bag", "/a")
    tab = launcher.run_single(_sdof_scenario(tmp_path / "b", 0.5, [
        "shock_generator.shape=tabulated", f"shock_generator.csv_path={csv}", "shock_generator.accel_unit=g"]),
        tmp_path / "b" / "bag", "/b")
    assert ref.ok and tab.ok
    u_ref = histories(tmp_path / "a" / "bag")["structure/mass"][1]
    u_tab = histories(tmp_path / "b" / "bag")["structure/mass"][1]
    np.testing.assert_allclose(u_tab, u_ref, rtol=0, atol=1e-6 * np.max(np.abs(u_ref)))


@pytest.mark.slow
def test_deformable_ramp_moves_and_caps_the_disk(tmp_path):
    """Deformable top ramp: it is pushed back (w_top < 0) and the disk passes -g0 only by w_top."""
    s = scn.apply_overrides(scn.load(launcher.Path(__file__).parents[1] / "config/scenarios/default_shock.yaml"), [
        "lockstep_clock.duration_ms=0.25", "shock_generator.amplitude_g=1500", "ramp_contact_monitor.top=deformable"])
    result = launcher.run_single(s, tmp_path / "bag", "/deformable")
    assert result.ok, result.reason
    h = histories(tmp_path / "bag")
    w_disk, w_top = h["structure/disk_at_ramp"][1], h["ramp/ramp_top"][1]
    assert w_top.min() < 0.0
    gap = 100e-6  # ramp_contact_monitor.gap_um in the default scenario
    assert np.all(w_top - w_disk <= gap * (1 + 1e-9))
