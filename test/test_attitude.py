"""Steady flying attitude (hdd_sim_ros.core.airbearing.steady.attitude).

Properties proven: symmetry (a symmetric slider under a uniform velocity flies with zero
roll), the force and moment balance of reference Fig. 7.3 to the requested tolerance, the
stiffness against re-solved finite differences, the interface-force contract, and clear
reporting of bad input and of non-convergence.
"""
import numpy as np
import pytest

from hdd_sim_ros.core.airbearing.steady.attitude import solve_attitude
from hdd_sim_ros.core.airbearing.design.conditions import OperatingConditions
from hdd_sim_ros.core.airbearing.reynolds.disk_velocity import disk_velocity, uniform_velocity


class TwoRailTaperFlat:
    """Symmetric femto-size two-rail taper-flat slider (analytic, for the tests)."""

    length_m, width_m, thickness_m = 0.85e-3, 0.7e-3, 0.23e-3
    rail_m, depth_m, taper_m, taper_rad = 0.15e-3, 5e-6, 0.1e-3, 5e-3

    def recess_m(self, x, y):
        x, y = np.asarray(x, float), np.asarray(y, float)
        on = (y <= self.rail_m) | (y >= self.width_m - self.rail_m)
        r = np.where(on, 0.0, self.depth_m)
        return np.maximum(r, self.taper_rad * np.maximum(self.taper_m - x, 0.0))

    def edges_x_m(self):
        return np.array([self.taper_m])

    def edges_y_m(self):
        return np.array([self.rail_m, self.width_m - self.rail_m])


GEO = TwoRailTaperFlat()
COND = OperatingConditions(rpm=10000, radius_m=20e-3, preload_n=0.01, slip="fukui_kaneko")
SPEED = COND.omega_rad_s * COND.radius_m


def uniform(x, y):
    return uniform_velocity(x, y, speed_m_s=SPEED)


@pytest.fixture(scope="module")
def flown_uniform():
    return solve_attitude(GEO, COND, grid=(33, 33), velocity=uniform, tol=1e-5)


def test_symmetric_slider_under_uniform_velocity_flies_without_roll(flown_uniform):
    """Mirror symmetry about y = W/2 (geometry, uniform velocity, load at the centre)
    implies roll = 0: |roll| < 1e-3 of the pitch."""
    r = flown_uniform
    assert r.converged, r.message
    assert abs(r.roll_rad) < 1e-3 * abs(r.pitch_rad)
    # and the pressure field is mirror symmetric (rel. 1e-6 of its peak)
    dp = r.pressure_pa - COND.air.ambient_pa
    assert np.max(np.abs(dp - dp[::-1])) < 1e-6 * np.max(np.abs(dp))


def test_force_and_moments_balance_the_suspension_to_tolerance(flown_uniform):
    """Reference Fig. 7.3: the total force equals the preload and the moments about the load
    point vanish (no static torques), to tol = 1e-5 (relative to preload, preload * L)."""
    r = flown_uniform
    assert abs(r.load_n - COND.preload_n) < 1e-5 * COND.preload_n
    assert abs(r.pitch_moment_nm) < 1e-5 * COND.preload_n * GEO.length_m
    assert abs(r.positive_force_n + r.negative_force_n - r.load_n) < 1e-9
    assert r.negative_force_n <= 0 <= r.positive_force_n
    assert r.pressure_pa.shape == r.gap_m.shape == (33, 33)
    assert r.min_gap_m <= r.fh_m + 1e-15 and r.min_gap_m > 0


def test_rotating_disk_gives_the_symmetric_slider_a_small_roll():
    """With the rigid-disk velocity (speed growing toward the OD, cross-track component)
    the symmetric slider rolls slightly (CML format note): 0 < |roll| < 0.2 * pitch,
    and the balance still holds to tol."""
    r = solve_attitude(GEO, COND, grid=(33, 33), tol=1e-5)
    assert r.converged, r.message
    assert 0 < abs(r.roll_rad) < 0.2 * r.pitch_rad
    assert abs(r.load_n - COND.preload_n) < 1e-5 * COND.preload_n


def test_stiffness_matches_resolved_finite_difference(flown_uniform):
    """d(force)/d(fh) from the sensitivity Jacobian agrees with a central difference of
    two re-solved Reynolds problems at fh +- 0.5 % within 2 %; the air bearing is stiff
    (dF/dfh < 0)."""
    from hdd_sim_ros.core.airbearing.steady.attitude import build_setup
    from hdd_sim_ros.core.airbearing.reynolds.grid import make_grid
    from hdd_sim_ros.core.airbearing.reynolds.equation import face_coefficients, solve_reynolds

    r = flown_uniform
    g = make_grid(GEO, 33, 33)
    st = build_setup(GEO, COND, g, r.fh_m, velocity=uniform)
    area = g.cv_area_m2().ravel()
    F = []
    for s in (+1, -1):
        fh = r.fh_m * (1 + s * 5e-3)
        sol = solve_reynolds(st, face_coefficients(st, fh, r.pitch_rad, r.roll_rad))
        F.append(np.sum((sol.P - 1) * COND.air.ambient_pa * area))
    kfd = (F[0] - F[1]) / (2 * 5e-3 * r.fh_m)
    assert r.stiffness[0, 0] < 0
    assert r.stiffness[0, 0] == pytest.approx(kfd, rel=2e-2)


class ConstantPressure:
    """Interface-force contract stand-in: a uniform pressure (Pa) pushing the slider away."""

    def __init__(self, p):
        self.p = p

    def pressure_pa(self, gap_m):
        return np.full(np.shape(gap_m), self.p)


def test_interface_pressure_enters_the_force_balance():
    """A uniform interface pressure p_i adds p_i L W to the load: the air bearing then
    carries preload - p_i L W (rel. 1e-4)."""
    p_i = 0.3 * COND.preload_n / (GEO.length_m * GEO.width_m)
    r = solve_attitude(GEO, COND, grid=(33, 33), velocity=uniform, tol=1e-6,
                       forces=ConstantPressure(p_i))
    assert r.converged, r.message
    air = r.positive_force_n + r.negative_force_n
    assert air == pytest.approx(0.7 * COND.preload_n, rel=1e-4)
    assert r.load_n == pytest.approx(COND.preload_n, rel=1e-5)


def test_shear_moment_option_converges_and_moves_pitch_slightly(flown_uniform):
    """shear_moment=True (CML: ABS shear force times thickness in the moment balance) still
    converges and changes pitch by less than 10 % for this slider."""
    r = solve_attitude(GEO, COND, grid=(33, 33), velocity=uniform, tol=1e-5,
                       shear_moment=True)
    assert r.converged, r.message
    assert r.pitch_rad != flown_uniform.pitch_rad
    assert abs(r.pitch_rad / flown_uniform.pitch_rad - 1) < 0.1


def test_negative_fh_guess_is_refused_with_a_message():
    """Bad input is a ValueError that names the field."""
    with pytest.raises(ValueError, match="fh_m"):
        solve_attitude(GEO, COND, grid=(33, 33), initial=(-5e-9, 100e-6, 0.0))


def test_too_few_grid_nodes_are_refused_with_a_message():
    with pytest.raises(ValueError, match="nx >= 3"):
        solve_attitude(GEO, COND, grid=(2, 33))


def test_non_convergence_is_reported_not_raised():
    """One iteration from a poor guess cannot converge: converged False and a message."""
    r = solve_attitude(GEO, COND, grid=(17, 17), initial=(300e-9, 20e-6, 0.0), max_iter=1,
                       sequencing=False)
    assert not r.converged
    assert "no convergence" in r.message or "no step" in r.message


def test_disk_velocity_is_a_rigid_rotation_about_the_disk_centre():
    """Every point moves perpendicular to its radius from the disk centre with speed
    Omega * distance (rigid rotation, exact to 1e-12); at the slider centre (U, V) =
    Omega R (cos skew, -sin skew), CML's skew sign (issue 12: U = Omega (R cos s + eta),
    V = -Omega (R sin s + xi)). The disk centre in slider coordinates is
    (L/2 - R sin skew, W/2 - R cos skew) (module docstring)."""
    L, W, R, om, sk = 0.85e-3, 0.7e-3, 25e-3, 1047.0, 0.1
    x, y = np.meshgrid(np.linspace(0, L, 5), np.linspace(0, W, 4))
    U, V = disk_velocity(x, y, length_m=L, width_m=W, radius_m=R, omega_rad_s=om, skew_rad=sk)
    cx, cy = L / 2 - R * np.sin(sk), W / 2 - R * np.cos(sk)
    rx, ry = x - cx, y - cy
    np.testing.assert_allclose(np.hypot(U, V), om * np.hypot(rx, ry), rtol=1e-12)
    np.testing.assert_allclose(U * rx + V * ry, 0.0, atol=1e-12 * om * R * R)
    Uc, Vc = disk_velocity(L / 2, W / 2, length_m=L, width_m=W, radius_m=R, omega_rad_s=om,
                           skew_rad=sk)
    assert (float(Uc), float(Vc)) == pytest.approx((om * R * np.cos(sk), -om * R * np.sin(sk)))


def test_newton_krylov_forcing_is_eisenstat_walkers_choice_two_clipped():
    """eta = 0.9 (contraction)^2 (Eisenstat & Walker 1996, choice 2, gamma 0.9, alpha 2),
    within [KRYLOV_RTOL, KRYLOV_ETA_MAX]: loose far from the solution, tight near it."""
    from hdd_sim_ros.core.airbearing.steady.coupled_newton import KRYLOV_ETA_MAX, KRYLOV_RTOL, forcing
    assert forcing(0.05) == pytest.approx(0.9 * 0.05 ** 2)
    assert forcing(0.9) == KRYLOV_ETA_MAX and forcing(1e-3) == KRYLOV_RTOL
    assert KRYLOV_RTOL < KRYLOV_ETA_MAX <= 0.1


@pytest.mark.slow
def test_newton_krylov_steps_reach_the_same_attitude_as_fresh_lu_steps(monkeypatch):
    """The coupled Newton's GMRES steps (preconditioned by a kept LU) are an accelerator
    only: with them disabled (every step on a fresh LU) the femto flies to the same
    attitude and stiffness. Tolerance: the solver's own (1e-4 force balance, 1e-8 pressure
    update) -> FH within 1e-6 relative, stiffness within 1e-4 relative."""
    from pathlib import Path

    from hdd_sim_ros.core.airbearing.steady import coupled_newton
    from hdd_sim_ros.core.airbearing.steady.fly import fly_case, load_case

    case = load_case(slider=Path(__file__).resolve().parents[1] / "config" / "sliders"
                     / "femto_multidepth.yaml")
    opts = dict(grid=(129, 129), scheme="tvd", grid_options={"adapt": "pressure"})
    calls = []
    real = coupled_newton._Bordered.krylov_step

    def counted(self, *a, **k):
        calls.append(1)
        return real(self, *a, **k)

    monkeypatch.setattr(coupled_newton._Bordered, "krylov_step", counted)
    nk = fly_case(case, **opts)
    assert calls, "the Newton-Krylov path was not exercised"
    monkeypatch.setattr(coupled_newton._Bordered, "krylov_step", lambda self, *a, **k: None)
    lu = fly_case(case, **opts)
    assert nk.converged and lu.converged
    assert nk.fh_m == pytest.approx(lu.fh_m, rel=1e-6)
    assert nk.pitch_rad == pytest.approx(lu.pitch_rad, rel=1e-6)
    assert nk.roll_rad == pytest.approx(lu.roll_rad, rel=1e-4, abs=1e-12)
    np.testing.assert_allclose(nk.stiffness, lu.stiffness, rtol=1e-4,
                               atol=1e-4 * np.abs(lu.stiffness).max())


@pytest.mark.slow
def test_shear_moment_of_the_design_file_raises_fh_by_about_one_and_a_half_percent():
    """operating.shear_moment (default on, as CML) on the pico taper-flat: the ABS drag,
    applied a slider thickness below the pivot, tilts the nose down, so pitch falls and FH
    rises; the format note (shared/reference/cml_rail_format.md) gives "about 1.5 %" in
    FH, and CML's own tfc3 runs in issue 12 show the same direction (769: FH 6.933 ->
    7.045 nm, +1.6 %; pitch 126.14 -> 123.11 urad). Bounds 1.0-2.0 % around the note's
    value; measured 1.36 % here, 1.35 % on the 129 and 257 grids of the same family.
    The flag travels on the loaded case: fly_case needs no argument for it."""
    from pathlib import Path

    from hdd_sim_ros.core.airbearing.steady.fly import fly_case, load_case

    pico = Path(__file__).resolve().parents[1] / "config" / "sliders" / "pico_taper_flat.yaml"
    on = load_case(slider=pico)
    off = load_case(slider=pico, overrides={"operating.shear_moment": False})
    assert on.conditions.shear_moment and not off.conditions.shear_moment
    r_on, r_off = fly_case(on, grid=(65, 65)), fly_case(off, grid=(65, 65))
    assert r_on.converged and r_off.converged
    assert 0.010 < r_on.fh_m / r_off.fh_m - 1.0 < 0.020
    assert r_on.pitch_rad < r_off.pitch_rad


@pytest.mark.slow
def test_the_default_femto_flight_ends_promptly_at_the_limiter_stall():
    """The femto's own settings (preset graded's: 193 x 193 graded, tvd; 7200 rpm) sit
    where the tvd limiter's kink stops Newton: fresh steps damped to 1/2, pressure updates
    halving from 2e-4 to 3e-6 over 16 fresh LUs and then stuck. Before the end-game
    (coupled_newton.LIMITER_STEPS) the coupled Newton gave up and the attitude Newton's
    Reynolds solves each ran 60 LU iterations (minutes). Now: converged, saying so, in a
    few iterations, FH within 1e-5 relative of the value the 16 more steps reached
    (10.6333 nm)."""
    from hdd_sim_ros.core.airbearing.reynolds.equation import LIMITER_STALL
    from hdd_sim_ros.core.airbearing.steady.fly import fly_case, load_case
    from conftest import ROOT
    r = fly_case(load_case(slider=ROOT / "config/sliders/femto_multidepth.yaml"))
    assert r.converged, r.message
    assert r.iterations <= 15, r.iterations
    assert r.fh_m * 1e9 == pytest.approx(10.6333, rel=1e-5)
    if "stall" in r.message:
        assert f"< {LIMITER_STALL:g}" in r.message
