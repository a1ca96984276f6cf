"""Newmark integration of a half-sine base shock reproduces the closed-form SRS.

An undamped single-DOF oscillator (mass m, stiffness k = m (2 pi f_n)^2) on a base
that undergoes the half-sine acceleration of :class:`hdd_sim_ros.core.shock.HalfSine`
is integrated with :class:`hdd_sim_ros.core.integrate.newmark.NewmarkSolver` (average
acceleration, beta = 1/4, gamma = 1/2) under the base-excitation load
F = -M r a(t) (:func:`hdd_sim_ros.core.integrate.newmark.base_excitation_force`).  Its peak
relative displacement max_t |u(t)| is compared with the closed form
:func:`_srs_exact.half_sine_peak_relative_displacement`.

Source of the expected values: the undamped half-sine pulse response of
C. M. Harris and A. G. Piersol, *Harris' Shock and Vibration Handbook*, 5th ed.,
McGraw-Hill, 2002, ch. 8 (maximax of the primary and residual responses), as
derived in the docstrings of ``test/_srs_exact.py``.

Tolerance 0.5 %: with at least 400 steps per natural period (omega dt <= 2 pi/400)
the average-acceleration period error is (omega dt)^2 / 12 < 3e-5 (Hughes, *The
Finite Element Method*, Dover, 2000, ch. 9) and sampling a sinusoid at 400 points
per period misses its peak by at most 1 - cos(pi/400) < 4e-5, so the budget is
two orders of magnitude above the expected error (observed: below 2e-5 for every case).
"""
import numpy as np
import pytest

from hdd_sim_ros.core.integrate.newmark import NewmarkParams, NewmarkSolver, base_excitation_force
from hdd_sim_ros.core.shock import HalfSine
from _srs_exact import half_sine_peak_relative_displacement
from hdd_sim_ros.units import g_to_m_s2, ns_to_s

PULSE_WIDTH_NS = 1_200_000
"""Half-sine duration T = 1.2 ms: T/400 and (T / (f_n T))/400 are whole ns for every case."""

STEPS_PER_PERIOD = 400
"""Steps per min(T, 1/f_n): resolves both the pulse and the natural period."""

RESIDUAL_PERIODS = 1.5
"""Natural periods integrated after the pulse ends; the residual peak lies within 1/2."""

MASS_KG = 1.0e-3
"""Oscillator mass m (kg); k = m (2 pi f_n)^2, so the relative response does not depend on m."""
AMPLITUDE_M_S2 = g_to_m_s2(400.0)
"""Peak base acceleration A (m/s^2); any value works (the response is linear in A)."""

REL_TOL = 5e-3
"""0.5 %, see the module docstring for the error budget."""


def simulate_peak_relative_displacement(fn_times_t: float):
    """Integrate the oscillator; return (max |u| in m, f_n in Hz, T in s)."""
    width_s = ns_to_s(PULSE_WIDTH_NS)
    fn_hz = fn_times_t / width_s
    # min(T, 1/f_n) = T / max(1, f_n T); each case is chosen so this is a whole number of ns
    resolved_ns = PULSE_WIDTH_NS / max(1.0, fn_times_t)
    dt_ns = round(resolved_ns / STEPS_PER_PERIOD)
    assert dt_ns * STEPS_PER_PERIOD == pytest.approx(resolved_ns, abs=1e-6), \
        f"f_n T = {fn_times_t}: min(T, 1/f_n)/{STEPS_PER_PERIOD} must be a whole ns; adjust PULSE_WIDTH_NS"
    omega = 2.0 * np.pi * fn_hz
    M = np.array([[MASS_KG]])
    K = np.array([[MASS_KG * omega ** 2]])
    C = np.zeros((1, 1))
    r = np.ones(1)
    solver = NewmarkSolver(M, C, K, NewmarkParams(beta=0.25, gamma=0.5))
    pulse = HalfSine(amplitude_m_s2=AMPLITUDE_M_S2, pulse_width_s=width_s, start_s=0.0)

    t_end_ns = PULSE_WIDTH_NS + RESIDUAL_PERIODS * 1e9 / fn_hz
    n_steps = int(np.ceil(t_end_ns / dt_ns))
    state = solver.initial_state(np.zeros(1), np.zeros(1),
                                 base_excitation_force(M, r, pulse.acceleration_m_s2(0.0)))
    peak = 0.0
    for _ in range(n_steps):
        t_next_s = ns_to_s(state.t_ns + dt_ns)
        state = solver.step(state, dt_ns, base_excitation_force(M, r, pulse.acceleration_m_s2(t_next_s)))
        peak = max(peak, abs(float(state.u[0])))
    return peak, fn_hz, width_s


@pytest.mark.slow
@pytest.mark.parametrize("fn_times_t", [0.1, 0.2, 0.5, 0.8, 1.0, 2.0, 3.0, 5.0],
                         ids=lambda x: f"fnT={x}")
def test_newmark_peak_relative_displacement_matches_closed_form_half_sine_srs(fn_times_t):
    peak, fn_hz, width_s = simulate_peak_relative_displacement(fn_times_t)
    expected = half_sine_peak_relative_displacement(fn_hz, width_s, AMPLITUDE_M_S2)
    assert peak == pytest.approx(expected, rel=REL_TOL), (
        f"f_n T = {fn_times_t}: Newmark peak {peak:.6e} m vs closed form {expected:.6e} m "
        f"(relative error {peak / expected - 1:+.2e})"
    )
