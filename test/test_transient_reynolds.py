"""Time-dependent Reynolds equation (squeeze term, reference eq. 2.24): closed forms and limits.

The squeeze-film reference is the linearised isothermal Reynolds equation of a flat
rectangular plate L x B vibrating normal to a parallel wall (no sliding), gap
h = h0 (1 + eps e^{i w t}), pressure p_a (1 + p) with p = 0 on the edges::

    lap p - i s p = i s eps,   s = 12 mu w L^2 / (p_a h0^2)   (X = x/L, Y = y/L in [0, 1] x [0, B/L])

Expanding the constant in the Dirichlet eigenfunctions sin(m pi X) sin(n pi Y L/B)
(m, n odd, coefficient 16/(pi^2 m n)) gives the force per eps in closed form::

    F / (p_a L^2 eps) = sum_{m,n odd} 64 beta / (pi^4 m^2 n^2) * (-i s) / (pi^2 k^2 + i s),
    k^2 = m^2 + (n/beta)^2,  beta = B/L

its real part the film's spring, its imaginary part its damping (Blech 1983, J. Lubr.
Technol. 105:615, "On isothermal squeeze films", gives the same double series; derived
here independently).
"""
import math

import numpy as np
import pytest

from hdd_sim_ros.core.airbearing.reynolds.grid import make_grid, sample_gap
from hdd_sim_ros.core.airbearing.reynolds.equation import ReynoldsSetup, face_coefficients, solve_reynolds
from hdd_sim_ros.core.airbearing.reynolds.transient import TransientReynolds, bdf2_coefficients

MU, PA, H0, L_M = 1.8e-5, 1e5, 1e-6, 1e-3


class Flat:
    """A flat rectangular plate L x B (no recess)."""

    thickness_m = 3e-4

    def __init__(self, width_m, recess=None):
        self.length_m, self.width_m = L_M, width_m
        self.recess = recess

    def recess_m(self, x, y):
        x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        return np.zeros(x.shape) if self.recess is None else self.recess(x, y)


def squeeze_force_closed_form(s, beta, terms=399):
    """Complex F / (p_a L^2 eps) of the vibrating plate (module docstring)."""
    m = np.arange(1, terms + 1, 2)[:, None]
    n = np.arange(1, terms + 1, 2)[None, :]
    k2 = m**2 + (n / beta) ** 2
    return complex(np.sum(64 * beta / (math.pi**4 * m**2 * n**2) * (-1j * s) / (math.pi**2 * k2 + 1j * s)))


def _setup(geo, nx, ny, U=0.0, slip="continuum"):
    g = make_grid(geo, nx, ny)
    st = ReynoldsSetup(sample_gap(geo, g), np.full((ny, nx - 1), U), np.zeros((ny - 1, nx)), PA, 68e-9, MU, slip, H0)
    return st, g


def _vibrating_plate_force(s, beta, nx=41, per_period=80, periods=4, eps=1e-3):
    """Time-step the plate through ``periods`` periods; least-squares (sin, cos) fit of the
    force over the last one, per p_a L^2 eps (complex, as the closed form)."""
    st, g = _setup(Flat(beta * L_M), nx, nx)
    w = s * PA * H0**2 / (12 * MU * L_M**2)
    dt = 2 * math.pi / w / per_period
    tr = TransientReynolds(st, 1000.0, (H0, 0.0, 0.0), np.ones(nx * nx))
    area = g.cv_area_m2().ravel()
    t = dt * np.arange(1, per_period * periods + 1)
    force = np.array([PA * np.sum((tr.step(dt, (H0 * (1 + eps * math.sin(w * tk)), 0.0, 0.0)) - 1) * area)
                      for tk in t])
    tail = slice(-per_period, None)
    a, b = np.linalg.lstsq(np.c_[np.sin(w * t[tail]), np.cos(w * t[tail])], force[tail], rcond=None)[0]
    return complex(a, b) / (PA * L_M**2 * eps)


def _incompressible_plate_load(beta, terms=401):
    """Load of an incompressible squeeze film on an L x B plate per (mu L^3 B hdot / h0^3),
    by the single-series solution of lap p = 12 mu hdot / h0^3 (parabola in x plus the
    cosh-in-y correction): 1 - 192/(pi^5 beta) sum_{n odd} tanh(n pi beta / 2)/n^5, whose
    long-plate limit 1 is the 1-D closed form W = mu L^3 B hdot / h0^3."""
    n = np.arange(1, terms + 1, 2)
    return 1.0 - 192.0 / (math.pi**5 * beta) * float(np.sum(np.tanh(n * math.pi * beta / 2) / n**5))


@pytest.mark.parametrize("beta", [0.5, 1.0, 4.0])
def test_closed_form_limits(beta):
    """The double series' own limits against independent closed forms: at a low squeeze
    number it is the incompressible film (its damping slope d Im F / ds times 12 equals the
    single-series load of :func:`_incompressible_plate_load`, 1e-6); at a high one the
    trapped gas is a spring F = -p_a L B eps (2 %)."""
    s = 1e-4
    slope = squeeze_force_closed_form(s, beta).imag / s
    assert -12.0 * slope / beta == pytest.approx(_incompressible_plate_load(beta), rel=1e-6)
    assert squeeze_force_closed_form(1e5, beta).real == pytest.approx(-beta, rel=2e-2)


def test_incompressible_square_plate_value():
    """The square plate's incompressible squeeze load coefficient 0.4217 (mu a^4 hdot / h0^3),
    and the long-plate limit 1 - 0.630 L/B of the same series."""
    assert _incompressible_plate_load(1.0) == pytest.approx(0.4217, abs=1e-4)
    assert _incompressible_plate_load(50.0) == pytest.approx(1 - 0.630 / 50.0, abs=1e-4)


@pytest.mark.slow
@pytest.mark.parametrize("s", [1.0, 10.0, 50.0], ids=lambda s: f"sigma={s:g}")
def test_vibrating_plate_matches_closed_form_squeeze_film(s):
    """Spring and damping of a vibrating square plate (41 x 41, BDF2 with 80 steps per
    period, eps = 1e-3) against the closed-form series within 1 % of |F| each."""
    ref = squeeze_force_closed_form(s, 1.0)
    got = _vibrating_plate_force(s, 1.0)
    assert abs(got.real - ref.real) < 0.01 * abs(ref), (got, ref)
    assert abs(got.imag - ref.imag) < 0.01 * abs(ref), (got, ref)


def test_bdf2_coefficients_are_exact_for_quadratics_on_variable_steps():
    """Variable-step BDF2 differentiates t^2 exactly (the clock may cut dt to a tenth)."""
    for dt_prev, dt in [(1.0, 1.0), (1.0, 0.1), (0.1, 1.0), (0.3, 0.7)]:
        t1 = 2.0
        t0, t2 = t1 - dt_prev, t1 + dt
        c0, c1, c2 = bdf2_coefficients(dt, dt_prev)
        assert (c0 * t2**2 - c1 * t1**2 + c2 * t0**2) / dt == pytest.approx(2 * t2, rel=1e-12)
        assert c0 - c1 + c2 == pytest.approx(0.0, abs=1e-14)   # constants have no derivative
    assert bdf2_coefficients(1.0, None) == (1.0, 1.0, 0.0)


def _tapered_slider():
    """A taper-flat slider (taper 20 % of L, 2 um deep at the leading edge)."""
    return Flat(L_M, recess=lambda x, y: np.where(x < 0.2 * L_M, 2e-6 * (1 - x / (0.2 * L_M)), 0.0))


def test_held_attitude_relaxes_to_the_steady_solution():
    """A sliding bearing held at a fixed attitude: from ambient pressure the transient
    solution tends to the steady one (same grid and scheme) to 1e-8."""
    st, g = _setup(_tapered_slider(), 33, 17, U=20.0)
    theta = (0.5e-6, 50e-6, 0.0)
    steady = solve_reynolds(st, face_coefficients(st, *theta), tol=1e-12)
    tr = TransientReynolds(st, 1000.0, theta, np.ones(g.nx * g.ny))
    dt = 1e-6
    for _ in range(60):
        P = tr.step(dt, theta)
        dt *= 1.5
    assert np.max(np.abs(P - steady.P)) < 1e-8


def test_sensitivities_match_finite_differences_of_a_trial_step():
    """dP/d(fh, pitch, roll) of a trial step (squeeze term included) against central
    differences of the trial solve, within 1e-4 of the largest entry."""
    st, g = _setup(_tapered_slider(), 25, 13, U=20.0, slip="fukui_kaneko")
    theta0 = np.array([0.5e-6, 50e-6, 2e-6])
    tr = TransientReynolds(st, 1000.0, theta0)
    tr.taylor_limit = 0.0   # exact face coefficients at every trial: the differences see them
    tr.step(2e-7, theta0 + [5e-9, 0, 0])
    dt, theta = 1e-7, theta0 + [1e-8, 1e-6, 0.0]
    tr.trial(dt, theta)
    dP = tr.sensitivities()
    for k, h in enumerate((1e-11, 1e-8, 1e-8)):
        e = np.zeros(3)
        e[k] = h
        fd = (tr.trial(dt, theta + e).P - tr.trial(dt, theta - e).P) / (2 * h)
        assert np.max(np.abs(dP[:, k] - fd)) < 1e-4 * np.max(np.abs(fd)), k


def test_bad_steps_are_named():
    st, g = _setup(Flat(L_M), 9, 9)
    tr = TransientReynolds(st, 1000.0, (H0, 0.0, 0.0), np.ones(81))
    with pytest.raises(ValueError, match="dt_s"):
        tr.trial(0.0, (H0, 0.0, 0.0))
    with pytest.raises(ValueError, match="omega_rad_s"):
        TransientReynolds(st, 0.0, (H0, 0.0, 0.0))
    with pytest.raises(ValueError, match="P0"):
        TransientReynolds(st, 1.0, (H0, 0.0, 0.0), np.ones(5))
    with pytest.raises(RuntimeError, match="commit"):
        tr.commit()
