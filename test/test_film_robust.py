"""The transient film from contact to micrometre gaps, and robust steps (issue 9, items 4, 8).

Every expected number comes from a closed form or an independent solution:

* floored face integrals: int max(H, phi)^-n ds of a linear gap by adaptive quadrature
  (scipy.integrate.quad, split at the floor crossing);
* the penalty contact law: its own potential (p = -dU/dh) and the elastic half-space
  estimate of its stiffness, k = 3 pi E* / (16 a) (Johnson 1985, Contact Mechanics, 3.4);
* a plate pressed flat into the disk: uniform penetration delta = W / (k A) + d/2 (the
  linear part of the law); pitched, the contact force is B/pitch * U(delta_max) (the
  integral of p over a linear gap);
* large gaps: the compressible plane slider of the independent solve_bvp reference
  (test/_reynolds_1d_reference.py) at micrometre clearances, and the femto's own steady
  flight when it comes back;
* robust steps: the documented exception (FilmStepFailed) and its attributes.
"""
import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.integrate import quad

from _reynolds_1d_reference import plane_slider_1d
from conftest import ROOT
from test_slider_dynamics import PLATE_CONDITIONS, _still
from test_transient_reynolds import Flat
from hdd_sim_ros.core.airbearing.design.conditions import OperatingConditions
from hdd_sim_ros.core.airbearing.dynamics import slider_dynamics
from hdd_sim_ros.core.airbearing.dynamics.film import FilmLoads, FilmStepFailed, TransientFilm
from hdd_sim_ros.core.airbearing.dynamics.slider_dynamics import SliderDynamics
from hdd_sim_ros.core.airbearing.reynolds import transient
from hdd_sim_ros.core.airbearing.reynolds.equation import solve_reynolds
from hdd_sim_ros.core.airbearing.reynolds.face_coefficients import face_coefficients
from hdd_sim_ros.core.airbearing.reynolds.gap_floor import GAP_FLOOR_M, FlooredFaces, floored_line_integrals
from hdd_sim_ros.core.airbearing.reynolds.interface_forces import (CONTACT_MODULUS_PA, CONTACT_PATCH_RADIUS_M,
                                                                   CONTACT_STIFFNESS_PA_M, PenaltyContact)
from hdd_sim_ros.core.airbearing.steady.fly import fly_case, load_case

L_M = 1e-3


def _plate_film(nx, ny, fh_m, pitch_rad=0.0, velocity=_still, conditions=PLATE_CONDITIONS, scheme="tvd", **kw):
    """A TransientFilm over the flat L x L plate held at (fh, pitch, 0), ambient pressure."""
    geo = Flat(L_M)
    steady = SimpleNamespace(fh_m=fh_m, pitch_rad=pitch_rad, roll_rad=0.0, grid=(nx, ny),
                             pressure_pa=np.full((ny, nx), conditions.air.ambient_pa))
    return TransientFilm(geo, conditions, steady, scheme=scheme, velocity=velocity, **kw)


# --- floored face integrals ----------------------------------------------------------------

@pytest.mark.parametrize("ha, hb", [(2.0, 3.0), (3.0, 0.5), (0.5, 3.0), (1.2, 0.9), (0.8, 0.5), (-2.0, 4.0),
                                    (1.0 + 1e-9, 1.0 - 1e-9)],
                         ids=["above", "down-across", "up-across", "just-across", "below", "through-zero",
                              "flat-at-floor"])
@pytest.mark.parametrize("n", [2, 3])
def test_floored_line_integral_matches_quadrature(ha, hb, n):
    """int_0^l max(H, phi)^-n ds of a linear gap (phi = 1, l = 0.7) against adaptive
    quadrature split at the crossing (rel 1e-10); its derivatives against the quadrature of
    the derivative under the integral, -n l int_{H > phi} H^-n-1 (1 - t, t) dt (the
    integrand is continuous at the crossing, so there is no boundary term), rel 1e-9."""
    phi, length = 1.0, 0.7
    pts = [(phi - ha) / (hb - ha)] if (ha - phi) * (hb - phi) < 0 else None

    def integral(f):
        return length * quad(f, 0.0, 1.0, points=pts, epsabs=0, epsrel=1e-13, limit=200)[0]

    def h(t):
        return ha + (hb - ha) * t

    ref = integral(lambda t: max(h(t), phi) ** (-n))
    ref_a = integral(lambda t: -n * h(t) ** (-n - 1) * (1 - t) if h(t) > phi else 0.0)
    ref_b = integral(lambda t: -n * h(t) ** (-n - 1) * t if h(t) > phi else 0.0)
    v, da, db = (x[0] for x in floored_line_integrals(np.array([ha]), np.array([hb]), np.array([length]), phi, n))
    assert v == pytest.approx(ref, rel=1e-10)
    assert da == pytest.approx(ref_a, rel=1e-9, abs=1e-12)
    assert db == pytest.approx(ref_b, rel=1e-9, abs=1e-12)


@pytest.fixture(scope="module")
def femto17():
    """The femto on 17 x 17 with the pressure-only balance (the ABS shear moment, on by default
    in design files, is a separate load term; these tests are about the film's pressure and
    contact)."""
    case = load_case(ROOT / "config/sliders/femto_multidepth.yaml", overrides={"operating.shear_moment": False})
    steady = fly_case(case, grid=(17, 17), scheme="tvd", grid_options={})
    assert steady.converged
    return case, steady


def test_floored_faces_are_the_exact_faces_above_the_floor(femto17):
    """Where no gap is below the floor the floored face coefficients are the exact ones
    (femto, 17 x 17, at its flight): F, G, kd and their attitude derivatives to 1e-13."""
    case, steady = femto17
    film = TransientFilm(case.geometry, case.conditions, steady)
    theta = film.theta_s
    ref = face_coefficients(film.setup, *theta, derivatives=True)
    got, _ = FlooredFaces(film.setup).coefficients(theta)
    for a, b in [(got.F, ref.F), (got.G, ref.G), (got.kd, ref.kd), *zip(got.dtheta, ref.dtheta)]:
        assert np.allclose(a, b, rtol=1e-13, atol=1e-13 * np.abs(b).max())
    assert np.allclose(got.H_cv, ref.H_cv, rtol=1e-13)


def test_lowest_gap_search_is_exact(femto17):
    """The pruned lowest-gap search (shallow points only) equals the brute-force minimum
    over every face-piece end and CV sub-point, for 200 random attitudes (seeded; pitch
    up to 1 mrad, roll up to 0.3 mrad)."""
    case, steady = femto17
    film = TransientFilm(case.geometry, case.conditions, steady)
    f = film.reynolds.floor
    rng = np.random.default_rng(9)
    for _ in range(200):
        th = np.array([rng.uniform(-5e-9, 50e-9), rng.uniform(-1e-3, 1e-3), rng.uniform(-3e-4, 3e-4)])
        brute = float(np.min(f._r + th[1] * f._ax - th[2] * f._ay)) + th[0]
        assert f.lowest_gap_m(th) == brute


# --- the default contact law ---------------------------------------------------------------

def test_penalty_stiffness_is_the_half_space_estimate():
    """k = 3 pi E* / (16 a) (Johnson 1985, 3.4: a uniform pressure p on a circle of radius a
    indents an elastic half-space by 16 p a / (3 pi E*) on average)."""
    k = 3 * math.pi * CONTACT_MODULUS_PA / (16 * CONTACT_PATCH_RADIUS_M)
    assert CONTACT_STIFFNESS_PA_M == pytest.approx(k, rel=1e-12)
    assert PenaltyContact.from_half_space(70e9, 5e-6).stiffness_pa_m == pytest.approx(k, rel=1e-12)
    assert PenaltyContact().floor_m == GAP_FLOOR_M


def test_penalty_law_is_conservative_and_c1_across_floor_and_onset():
    """p = -dU/dh and dp/dh = d/dh p (central differences, rel 1e-7) from above the floor
    to deep penetration; p and dp/dh continuous at the floor and at the end of the onset
    (one-sided values 2e-17 m apart agree to 1e-6 of k d and of k)."""
    law = PenaltyContact()
    k, d, f = law.stiffness_pa_m, law.onset_m, law.floor_m
    h = np.r_[np.linspace(f + 0.1e-9, f - 3e-9, 157)]
    e = 1e-14
    p_fd = -(law.energy_j_m2(h + e) - law.energy_j_m2(h - e)) / (2 * e)
    assert np.allclose(law.pressure_pa(h), p_fd, rtol=1e-7, atol=1e-7 * k * d)
    dp_fd = (law.pressure_pa(h + e) - law.pressure_pa(h - e)) / (2 * e)
    assert np.allclose(law.dpressure_dgap(h), dp_fd, rtol=1e-7, atol=1e-7 * k)
    for edge in (f, f - d):
        lo, hi = edge - 1e-17, edge + 1e-17
        assert abs(law.pressure_pa(lo) - law.pressure_pa(hi)) < 1e-6 * k * d
        assert abs(law.dpressure_dgap(lo) - law.dpressure_dgap(hi)) < 1e-6 * k
    assert law.pressure_pa(f + 1e-12) == 0.0 and law.dpressure_dgap(-1e-9) == -k


def _press(film, load_n, fh0, dt=1e9, iterations=12):
    """Newton on fh (pitch, roll held) until the film's total normal force equals
    ``load_n``; quasi-static (steps of ``dt``, each committed: the air trapped under a still
    plate at a nanometre gap needs 12 mu L^2 / (p_a h^2) ~ 1e4 s to leave). Returns (loads,
    iterations)."""
    theta = film.theta_s.copy()
    theta[0] = fh0
    for it in range(1, iterations + 1):
        out = film.trial(dt, theta)
        step = -(out.Q[0] - load_n) / out.jacobian[0, 0]
        theta[0] += step
        film.commit()
        if abs(step) < 1e-16:
            return film.trial(dt, theta), it
    raise AssertionError(f"no convergence: last step {step:.3g} m")


def test_plate_pressed_flat_into_the_disk_penetrates_by_the_closed_form():
    """A still plate (1 x 1 mm, 9 x 9) pressed with 2 N: Newton on fh with the film's own
    derivative (the contact stiffness) converges in <= 3 iterations from the onset of the
    law (0.2 nm, the quadratic part); the contact force is the load (film part < 1e-9 of
    it) and fh = h_floor - W/(k A) - d/2 (linear part of the law, uniform penetration) to
    1e-9 relative."""
    film = _plate_film(9, 9, 1e-9)
    law = film.contact
    W = 2.0
    out, it = _press(film, W, 0.2e-9)
    assert it <= 3
    assert out.contact_force_n == pytest.approx(W, rel=1e-9)
    assert abs(out.positive_force_n) + abs(out.negative_force_n) < 1e-9 * W
    expected = law.floor_m - W / (law.stiffness_pa_m * L_M * L_M) - 0.5 * law.onset_m
    assert out.theta[0] == pytest.approx(expected, rel=1e-9)
    assert out.contact_area_m2 == pytest.approx(L_M * L_M, rel=1e-12)
    assert out.contact_xy_m == pytest.approx((0.5 * L_M, 0.5 * L_M), rel=1e-9)


def test_pitched_plate_contact_force_is_the_integral_of_the_law():
    """A still plate pitched 2 urad (gap rising 2 nm to the leading edge), pressed with
    0.5 N: the contact force balances the load, and equals B/pitch * U(h_floor - fh)
    (the law integrated over the linear gap) to 0.5 % on 33 x 33 (2 x 2 sub-points per CV);
    the contact centroid lies toward the trailing edge."""
    pitch = 2e-6
    film = _plate_film(33, 33, 1e-9, pitch)
    law = film.contact
    W = 0.5
    out, _ = _press(film, W, 0.0)
    assert out.contact_force_n == pytest.approx(W, rel=1e-6)
    fh = out.theta[0]
    assert law.floor_m - fh - pitch * L_M < 0       # the leading edge is clear of the floor
    assert L_M / pitch * law.energy_j_m2(fh) == pytest.approx(W, rel=5e-3)
    assert out.contact_xy_m[0] > 0.5 * L_M


# --- large gaps ----------------------------------------------------------------------------

@pytest.mark.parametrize("h_um", [1.0, 3.0, 5.0], ids=lambda h: f"h={h:g}um")
def test_film_at_micrometre_gaps_matches_the_compressible_plane_slider(h_um):
    """A plane slider (h1/h0 = 2, continuum, 8 m/s uniform sliding, 1-D 201 nodes) held at
    micrometre clearances: its load per p_a L B equals the independent solve_bvp solution
    at Lambda = 6 mu U L / (p_a h0^2) (9.2, 1.0, 0.37) within 0.5 %; quasi-static
    (steps of 10 ms, held until the load changes by < 1e-9)."""
    h0, U = h_um * 1e-6, 8.0
    cond = OperatingConditions(rpm=5400, radius_m=20e-3, slip="continuum")
    film = _plate_film(201, 1, h0, h0 / L_M, velocity=lambda x, y: (U + 0 * x + 0 * y, 0 * x + 0 * y),
                       conditions=cond, scheme="power_law")
    air = cond.air
    lam = 6 * air.viscosity_pa_s * U * L_M / (air.ambient_pa * h0**2)
    w_ref, _, _ = plane_slider_1d(lam, 2.0)
    last = np.inf
    for _ in range(50):
        out = film.trial(1e-2, film.theta_s)
        film.commit()
        if abs(out.loads[0] - last) < 1e-9 * abs(last):
            break
        last = out.loads[0]
    assert out.loads[0] / (air.ambient_pa * L_M * L_M) == pytest.approx(w_ref, rel=5e-3)


@pytest.mark.slow
def test_femto_pulled_to_5_um_and_back_in_one_run(femto17):
    """Femto, 17 x 17: from its flight to 5 um clearance (40 steps of 2 us, geometric),
    held there 20 steps of 20 us, back the same way and held 100 steps of 20 us (35 transit times L/U), all in one run of trials and
    commits: no failure; held at 5 um the pressure is the steady Reynolds solution there
    (solved apart) within 1e-4, within 2 % of ambient, and |F| < 1 % of the preload (the
    incompressible plane-slider estimate mu U L^2 B dh / (2 h^3) is ~3e-3 of it);
    dQ/dtheta finite, dF/dfh < 0, changing by less than 3x between steps; held again at
    the flight, the loads return to the steady flight's within 1e-4 of the preload."""
    case, steady = femto17
    film = TransientFilm(case.geometry, case.conditions, steady)
    preload = case.conditions.preload_n
    th0 = film.theta_s.copy()
    path = [(dt, fh) for fh in np.geomspace(th0[0], 5e-6, 41)[1:] for dt in [2e-6]]
    path += [(20e-6, 5e-6)] * 20
    path += [(2e-6, fh) for fh in np.geomspace(5e-6, th0[0], 41)[1:]]
    path += [(20e-6, th0[0])] * 100
    j_last, dt_last, at_5um = None, None, None
    for k, (dt, fh) in enumerate(path):
        out = film.trial(dt, (fh, th0[1], th0[2]))
        film.commit()
        assert np.all(np.isfinite(out.jacobian)) and out.jacobian[0, 0] < 0
        if dt == dt_last:   # (the squeeze stiffness scales with 1/dt)
            assert 1 / 3 < out.jacobian[0, 0] / j_last < 3, (k, fh)
        j_last, dt_last = out.jacobian[0, 0], dt
        if k == 59:
            at_5um = out
            ref = solve_reynolds(film.setup, face_coefficients(film.setup, 5e-6, th0[1], th0[2])).P
            assert np.max(np.abs(film.P - ref)) < 1e-4
            assert np.max(np.abs(film.P - 1.0)) < 2e-2
    assert abs(at_5um.loads[0]) < 1e-2 * preload
    assert np.allclose(out.Q, film.Q_static, rtol=0, atol=1e-4 * preload * np.array([1, 1e-3, 1e-3]))


# --- across the floor and into contact -----------------------------------------------------

def test_femto_loads_and_derivative_are_continuous_across_the_floor(femto17):
    """Femto, 17 x 17, exact Jacobian: trials e on either side of the attitude where the
    lowest gap reaches the floor, and of the one where the contact penalty starts. Across
    each, the change of Q is dQ/dtheta times the step within 1 % (a jump would show on top
    of it), and the change of dQ/dtheta shrinks in proportion to e (e = 1e-13 -> 1e-14:
    by 10x within 30 %), as it does for a continuous derivative; then into contact at
    -5 nm the analytic dQ/dfh agrees with central differences to 1e-5."""
    case, steady = femto17
    film = TransientFilm(case.geometry, case.conditions, steady, exact_jacobian=True)
    th0 = film.theta_s.copy()
    lift = film.reynolds.floor.lowest_gap_m(th0) - th0[0]
    hs = film.setup.sampling.cv_gap_m(*th0)
    dt = 1e-6
    for fh_edge in (GAP_FLOOR_M - lift, th0[0] - (hs.min() - GAP_FLOOR_M)):
        jumps = []
        for e in (1e-13, 1e-14):
            a = film.trial(dt, (fh_edge + e, th0[1], th0[2]))
            b = film.trial(dt, (fh_edge - e, th0[1], th0[2]))
            assert a.floored != b.floored or (a.contact_force_n > 0) != (b.contact_force_n > 0)
            linear = a.jacobian[:, 0] * 2 * e
            assert np.all(np.abs(a.Q - b.Q - linear) <= 1e-2 * np.abs(linear) + a.Q_noise)
            jumps.append(np.abs(a.jacobian - b.jacobian).max(axis=0) / np.abs(a.jacobian).max(axis=0))
        assert np.all(np.abs(jumps[0] / jumps[1] - 10.0) < 3.0), jumps
    theta = np.array([th0[0] - film.trial(dt, th0).min_gap_m - 5e-9, th0[1], th0[2]])
    out = film.trial(dt, theta)
    assert out.contact_force_n > 0 and out.floored and out.min_gap_m < -4e-9
    e = 1e-12
    qp = film.trial(dt, theta + [e, 0, 0]).Q
    qm = film.trial(dt, theta - [e, 0, 0]).Q
    assert np.allclose(out.jacobian[:, 0], (qp - qm) / (2 * e), rtol=1e-5)


# --- robust steps --------------------------------------------------------------------------

def test_failed_film_steps_raise_film_step_failed_and_commit_nothing(monkeypatch):
    """A non-finite attitude, a touching attitude without a floor, and a Reynolds solve
    that does not converge each raise FilmStepFailed (a ValueError) naming the step and
    carrying dt_s, theta and residual; the committed state is untouched and the failed
    trial cannot be committed, so a retry works."""
    film = _plate_film(9, 9, 1e-6)
    P0 = film.P.copy()
    with pytest.raises(FilmStepFailed) as info:
        film.trial(1e-6, (np.nan, 0.0, 0.0))
    assert info.value.dt_s == 1e-6 and isinstance(info.value, ValueError)
    bare = _plate_film(9, 9, 1e-6, gap_floor_m=None)
    with pytest.raises(FilmStepFailed, match="touches"):
        bare.trial(1e-6, (-1e-9, 0.0, 0.0))
    solve = transient.solve_reynolds

    def stalled(*a, **k):
        k["max_iter"] = 1
        return solve(*a, **k)

    monkeypatch.setattr(transient, "solve_reynolds", stalled)
    film.reynolds._lu = None          # no chord iterations: straight to the Newton solve
    with pytest.raises(FilmStepFailed, match="did not converge") as info:
        film.trial(1e-6, (0.3e-6, 0.0, 0.0))
    assert info.value.theta == (0.3e-6, 0.0, 0.0) and np.isfinite(info.value.residual)
    monkeypatch.setattr(transient, "solve_reynolds", solve)
    assert np.array_equal(film.P, P0)
    with pytest.raises(RuntimeError, match="commit"):
        film.commit()                 # the failed trial is not there to commit
    out = film.trial(1e-7, (0.9e-6, 0.0, 0.0))
    film.commit()
    assert isinstance(out, FilmLoads) and out.Q[0] > 0      # squeezed: the film resists


def test_film_loads_keep_their_positional_fields():
    """FilmLoads built with the eight original fields (LinearFilm does) gets the new ones
    at their defaults: no contact."""
    z = np.zeros(3)
    f = FilmLoads(z, z, np.zeros((3, 3)), z, 1e-8, (0.0, 0.0), 0.0, 0.0)
    assert f.contact_force_n == 0.0 and f.contact_area_m2 == 0.0 and f.contact_xy_m is None


def test_slider_step_converges_at_the_noise_floor(femto17, monkeypatch):
    """Femto (17 x 17) nudged by a tiny force (1e-6 of the preload, sinusoidal) with the
    pressure solved only to 1e-7: the loads then carry ~1e-8 N of noise, and a Newton
    update cannot fall below ~1e-16 m, the size of the step's own motion. The convergence
    test relative to that floor takes <= 3 iterations on each of 30 steps; asking for less
    (NOISE_FACTOR 0, the old test) wanders on (8 iterations at one step here) and, limited
    to 4, fails as FilmStepFailed naming the step -- never silently."""
    case, steady = femto17
    preload = case.conditions.preload_n

    def run(max_iter):
        dyn = SliderDynamics(case.geometry, case.conditions, grid=(17, 17), scheme="tvd", steady=steady)
        dyn.reynolds.tol = 1e-7
        return [dyn.step(0.1e-6, 1e-6 * preload * np.array([1.0, 1e-4, 1e-4]) * math.sin(k / 3),
                         max_iter=max_iter).iterations for k in range(30)]

    assert max(run(20)) <= 3
    monkeypatch.setattr(slider_dynamics, "NOISE_FACTOR", 0.0)
    with pytest.raises(FilmStepFailed, match="did not converge") as info:
        run(4)
    assert info.value.dt_s == 0.1e-6 and len(info.value.theta) == 3


def test_shear_force_derivative_is_the_derivative_of_the_shear_force():
    """``ForceBalance.shear_force_derivative`` (the film's Jacobian of the shear moment, exact
    because the gap is linear in the attitude) against central differences of
    ``shear_force`` on the femto (17 x 17, steady flight): 1e-6 of the largest entry."""
    from hdd_sim_ros.core.airbearing.dynamics.film import TransientFilm
    case = load_case(ROOT / "config/sliders/femto_multidepth.yaml")
    r = fly_case(case, grid=(17, 17), scheme="tvd", grid_options={})
    film = TransientFilm(case.geometry, case.conditions, r, scheme="tvd")
    theta, b = np.array([r.fh_m, r.pitch_rad, r.roll_rad]), film.balance
    exact = b.shear_force_derivative(film.P, theta)
    steps = (1e-12, 1e-9, 1e-9)
    fd = np.column_stack([(np.subtract(b.shear_force(film.P, theta + e), b.shear_force(film.P, theta - e)))
                          / (2 * h) for h, e in zip(steps, np.diag(steps))])
    assert np.abs(exact - fd).max() < 1e-6 * np.abs(exact).max()
