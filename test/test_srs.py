"""Closed-form half-sine response of an undamped SDOF oscillator (test/_srs_exact.py).

Independent reference: scipy.integrate.solve_ivp (DOP853, rtol=1e-11) on
z'' + w^2 z = -A sin(pi t / T) for 0 <= t <= T and z'' + w^2 z = 0 afterwards,
integrated in two segments so the step controller never straddles the kink of
a(t) at t = T.
"""

import functools
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from _srs_exact import (
    half_sine_peak_relative_displacement,
    half_sine_relative_displacement,
    half_sine_srs,
)
from hdd_sim_ros.units import S_PER_MS, g_to_m_s2

# A dissertation-like shock: 400 G, 2 ms (section 3.2, Figure 3.1).
AMPLITUDE_M_S2 = g_to_m_s2(400.0)
WIDTH_S = 2.0 * S_PER_MS

# f_n T values of the brief. Resonance (Omega = w) is at 2 f_n T = 1, i.e.
# f_n T = 0.5.
FN_T_CASES = [0.1, 0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 5.0]


def _case_id(fn_t):
    return f"fnT={fn_t}" + ("(resonant)" if fn_t == 0.5 else "")


def _omega(fn_t):
    return 2.0 * math.pi * fn_t / WIDTH_S


def _static_scale(fn_t, amplitude=AMPLITUDE_M_S2):
    """|A|/w^2 in m: the quasi-static displacement, the natural unit of z."""
    return abs(amplitude) / _omega(fn_t) ** 2


@functools.lru_cache(maxsize=None)
def _ode_solution(fn_t, amplitude=AMPLITUDE_M_S2):
    """Dense ODE solution z(t) on [0, T + 2/f_n] (free tail of 2 periods)."""
    fn = fn_t / WIDTH_S
    w = _omega(fn_t)
    big_omega = math.pi / WIDTH_S
    scale = _static_scale(fn_t, amplitude)
    atol = [1e-14 * scale, 1e-14 * scale * w]

    def rhs(t, y, forced):
        a = amplitude * math.sin(big_omega * t) if forced else 0.0
        return [y[1], -w * w * y[0] - a]

    pulse = solve_ivp(rhs, (0.0, WIDTH_S), [0.0, 0.0], args=(True,),
                      method="DOP853", rtol=1e-11, atol=atol,
                      dense_output=True)
    end = WIDTH_S + 2.0 / fn
    free = solve_ivp(rhs, (WIDTH_S, end), pulse.y[:, -1], args=(False,),
                     method="DOP853", rtol=1e-11, atol=atol,
                     dense_output=True)
    assert pulse.success and free.success

    def z(t):
        t = np.asarray(t, dtype=float)
        return np.where(t <= WIDTH_S,
                        pulse.sol(np.minimum(t, WIDTH_S))[0],
                        free.sol(np.clip(t, WIDTH_S, end))[0])

    return z, end


def _dense_grid(fn_t, end_s, points_per_period=20000):
    """Grid resolving the peak to ~(2 pi/n)^2/8 ~ 1e-8 relative."""
    period = WIDTH_S / fn_t
    periods = end_s / min(period, 2.0 * WIDTH_S)
    return np.linspace(0.0, end_s, int(points_per_period * periods) + 1)


# ---------------------------------------------------------------- history

@pytest.mark.parametrize("fn_t", FN_T_CASES, ids=_case_id)
def test_history_matches_ode_solution(fn_t):
    z_ode, end = _ode_solution(fn_t)
    t = np.linspace(0.0, end, 4001)
    z = half_sine_relative_displacement(t, fn_t / WIDTH_S, WIDTH_S,
                                        AMPLITUDE_M_S2)
    err = np.max(np.abs(z - z_ode(t))) / _static_scale(fn_t)
    assert err < 1e-9  # observed ~3e-11: the ODE's own error, rtol=1e-11


@pytest.mark.parametrize("rel_detuning", [-1e-4, -1e-8, -1e-12, 0.0, 1e-12,
                                          1e-8, 1e-4])
def test_history_is_accurate_at_and_near_resonance(rel_detuning):
    # The textbook form divides by (w^2 - Omega^2): at 1e-12 detuning it
    # would lose ~4 digits; the resonance-safe form must not.
    fn_t = 0.5 * (1.0 + rel_detuning)
    z_ode, end = _ode_solution(fn_t)
    t = np.linspace(0.0, end, 4001)
    z = half_sine_relative_displacement(t, fn_t / WIDTH_S, WIDTH_S,
                                        AMPLITUDE_M_S2)
    assert np.max(np.abs(z - z_ode(t))) / _static_scale(fn_t) < 1e-9


def test_history_at_resonance_equals_limit_form():
    # Source: l'Hopital limit of the forced solution at Omega = w,
    # z = A/(2 w^2) (w t cos w t - sin w t), which satisfies the ODE exactly.
    w = _omega(0.5)
    t = np.linspace(0.0, WIDTH_S, 501)
    expected = AMPLITUDE_M_S2 / (2 * w**2) * (w * t * np.cos(w * t)
                                              - np.sin(w * t))
    z = half_sine_relative_displacement(t, 0.5 / WIDTH_S, WIDTH_S,
                                        AMPLITUDE_M_S2)
    np.testing.assert_allclose(z, expected, rtol=0,
                               atol=1e-14 * _static_scale(0.5))


@pytest.mark.parametrize("fn_t", [0.25, 0.5, 2.0], ids=_case_id)
def test_history_is_odd_in_amplitude(fn_t):
    # Source: linearity of the ODE in the forcing.
    t = np.linspace(0.0, 3 * WIDTH_S, 301)
    fn = fn_t / WIDTH_S
    pos = half_sine_relative_displacement(t, fn, WIDTH_S, AMPLITUDE_M_S2)
    neg = half_sine_relative_displacement(t, fn, WIDTH_S, -AMPLITUDE_M_S2)
    np.testing.assert_array_equal(neg, -pos)


def test_history_is_zero_before_the_pulse_and_keeps_shape():
    t = np.array([[-1e-3, -1e-9], [0.0, 1e-3]])
    z = half_sine_relative_displacement(t, 300.0, WIDTH_S, AMPLITUDE_M_S2)
    assert z.shape == (2, 2)
    np.testing.assert_array_equal(z[0], 0.0)
    assert z[1, 0] == 0.0
    assert z[1, 1] < 0.0  # A > 0 pushes the base up; the mass lags behind


# ------------------------------------------------------------------- peak

@pytest.mark.parametrize("fn_t", FN_T_CASES, ids=_case_id)
def test_peak_equals_max_of_dense_closed_form_history(fn_t):
    fn = fn_t / WIDTH_S
    _, end = _ode_solution(fn_t)
    t = _dense_grid(fn_t, end)
    dense = np.max(np.abs(half_sine_relative_displacement(
        t, fn, WIDTH_S, AMPLITUDE_M_S2)))
    peak = half_sine_peak_relative_displacement(fn, WIDTH_S, AMPLITUDE_M_S2)
    assert abs(peak - dense) <= 1e-6 * peak
    assert dense <= peak * (1 + 1e-12)  # a sampled max cannot exceed it


@pytest.mark.parametrize("fn_t", FN_T_CASES, ids=_case_id)
def test_peak_equals_max_of_dense_ode_solution(fn_t):
    z_ode, end = _ode_solution(fn_t)
    dense = np.max(np.abs(z_ode(_dense_grid(fn_t, end))))
    peak = half_sine_peak_relative_displacement(fn_t / WIDTH_S, WIDTH_S,
                                                AMPLITUDE_M_S2)
    assert abs(peak - dense) <= 1e-6 * peak


def test_spectrum_matches_dense_history_over_a_sweep():
    # Guards the choice of the extremum index k in the closed form over many
    # f_n T (history validated against the ODE above).
    for fn_t in np.geomspace(0.05, 8.0, 41):
        fn = fn_t / WIDTH_S
        end = WIDTH_S + 1.0 / fn  # one full free period after the pulse
        t = _dense_grid(fn_t, end, points_per_period=6000)
        dense = np.max(np.abs(half_sine_relative_displacement(t, fn, WIDTH_S,
                                                              1.0)))
        amp = half_sine_srs(fn_t) * _static_scale(fn_t, 1.0)
        assert abs(amp - dense) <= 1e-6 * amp, f"f_n T = {fn_t}"


def test_peak_at_resonance_is_pi_over_two_static():
    # Source: limit form z(T) = -pi A/(2 w^2) with zero velocity at T.
    assert half_sine_srs(0.5) == pytest.approx(math.pi / 2, rel=1e-15)


@pytest.mark.parametrize("side", [-1.0, 1.0], ids=["below", "above"])
@pytest.mark.parametrize("rel_detuning", [1e-12, 1e-8, 1e-5])
def test_peak_is_continuous_through_resonance(rel_detuning, side):
    # The amplification is smooth in f_n T; near the resonance its slope is
    # O(1), so a detuning d changes it by O(d).
    near = half_sine_srs(0.5 * (1.0 + side * rel_detuning))
    assert abs(near - math.pi / 2) <= 10 * rel_detuning


def test_short_pulse_peak_tends_to_impulse_response():
    # Source: impulse-momentum. A pulse much shorter than the period gives a
    # velocity step dv = integral of a = 2 A T / pi, hence z_max = dv / w.
    fn_t = 0.01
    fn = fn_t / WIDTH_S
    expected = (2 * AMPLITUDE_M_S2 * WIDTH_S / math.pi) / (2 * math.pi * fn)
    peak = half_sine_peak_relative_displacement(fn, WIDTH_S, AMPLITUDE_M_S2)
    assert peak == pytest.approx(expected, rel=0.01)


def test_long_pulse_amplification_tends_to_quasi_static():
    # Source: quasi-static limit. For T >> 1/f_n the mass follows the base
    # with z ~ -a/w^2, so z_max w^2/|A| -> 1 from above (~ 1 + 1/(2 f_n T)).
    amplification = (half_sine_peak_relative_displacement(
        20.0 / WIDTH_S, WIDTH_S, AMPLITUDE_M_S2) / _static_scale(20.0))
    assert 1.0 < amplification < 1.1


@pytest.mark.parametrize("sign", [1.0, -1.0], ids=["positive", "negative"])
def test_peak_depends_on_amplitude_magnitude_only(sign):
    # Source: linearity; |z| is even in A.
    peak = half_sine_peak_relative_displacement(400.0, WIDTH_S,
                                                sign * AMPLITUDE_M_S2)
    assert peak == pytest.approx(half_sine_srs(400.0 * WIDTH_S)
                                 * _static_scale(400.0 * WIDTH_S), rel=1e-15)


def test_srs_keeps_input_shape():
    x = np.array([[0.1, 0.5], [1.0, 2.0]])
    out = half_sine_srs(x)
    assert out.shape == (2, 2)
    assert out[0, 1] == pytest.approx(math.pi / 2)


# ------------------------------------------------------------- validation

@pytest.mark.parametrize("kwargs, field", [
    (dict(fn_hz=0.0), "fn_hz"),
    (dict(fn_hz=-5.0), "fn_hz"),
    (dict(fn_hz=math.nan), "fn_hz"),
    (dict(pulse_width_s=0.0), "pulse_width_s"),
    (dict(pulse_width_s=math.inf), "pulse_width_s"),
    (dict(amplitude_m_s2=math.nan), "amplitude_m_s2"),
    (dict(amplitude_m_s2="big"), "amplitude_m_s2"),
], ids=lambda v: repr(v) if isinstance(v, dict) else v)
def test_invalid_parameters_raise_value_error_naming_field(kwargs, field):
    args = dict(fn_hz=100.0, pulse_width_s=WIDTH_S,
                amplitude_m_s2=AMPLITUDE_M_S2) | kwargs
    with pytest.raises(ValueError, match=field):
        half_sine_peak_relative_displacement(**args)
    with pytest.raises(ValueError, match=field):
        half_sine_relative_displacement(0.0, **args)


@pytest.mark.parametrize("t_s", [math.nan, [0.0, math.inf], "soon"])
def test_invalid_times_raise_value_error(t_s):
    with pytest.raises(ValueError, match="t_s"):
        half_sine_relative_displacement(t_s, 100.0, WIDTH_S, AMPLITUDE_M_S2)


@pytest.mark.parametrize("fn_t", [0.0, -1.0, math.nan, [1.0, math.inf]])
def test_srs_rejects_non_positive_fn_t(fn_t):
    with pytest.raises(ValueError, match="fn_times_t"):
        half_sine_srs(fn_t)
