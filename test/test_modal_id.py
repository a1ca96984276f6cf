"""Air-bearing system identification (ERA, reference section 6.3): exact on known damped
sinusoids; on a mass over a squeeze film it finds the closed-form complex root.

Squeeze-film root: for a free response ~ e^{lambda t} the vibrating-plate series of
``test_transient_reynolds`` holds with i s replaced by lambda tau, tau = 12 mu L^2 /
(p_a h0^2), so the plate of mass m on a spring k moves with the roots of
m lambda^2 + k - K_f(lambda) = 0, K_f = p_a L^2 / h0 * sum 64 / (pi^4 m^2 n^2) *
(-lambda tau) / (pi^2 (m^2 + n^2) + lambda tau) (square plate).
"""
import math

import numpy as np
import pytest

from test_slider_dynamics import L_M, H0, PLATE_CONDITIONS, _still
from test_transient_reynolds import Flat
from hdd_sim_ros.core.airbearing.dynamics.modal_id import identify_modes
from hdd_sim_ros.core.airbearing.dynamics.slider_dynamics import SliderBody, SliderDynamics


def _damped(t, f_hz, zeta, phase):
    w = 2 * math.pi * f_hz
    return np.exp(-zeta * w * t) * np.cos(w * math.sqrt(1 - zeta**2) * t + phase)


@pytest.mark.slow
def test_known_damped_sinusoids_are_recovered():
    """Two modes (177 and 362 kHz, the reference's Fig. 6.12 pitch modes; zeta 2 % and 5 %)
    in two outputs: frequencies and damping to 1e-9, shapes to 1e-9."""
    dt = 1e-7
    t = dt * np.arange(600)
    m1, m2 = _damped(t, 177e3, 0.02, 0.3), _damped(t, 362e3, 0.05, 1.0)
    y = np.c_[m1 + 0.5 * m2, -0.7 * m1 + 0.2 * m2]
    modes = identify_modes(y, dt, order=4)
    assert [m.frequency_hz for m in modes] == pytest.approx([177e3, 362e3], rel=1e-9)
    assert [m.damping_ratio for m in modes] == pytest.approx([0.02, 0.05], rel=1e-9)
    assert np.allclose(modes[0].shape, [1.0, -0.7], atol=1e-9)
    assert np.allclose(modes[1].shape, [1.0, 0.4], atol=1e-9)
    assert modes[0].share > modes[1].share > 0
    assert modes[0].damped_frequency_hz == pytest.approx(177e3 * math.sqrt(1 - 0.02**2), rel=1e-12)


def _closed_form_root(m, k, terms=199):
    air = PLATE_CONDITIONS.air
    tau = 12 * air.viscosity_pa_s * L_M**2 / (air.ambient_pa * H0**2)
    mm = np.arange(1, terms + 1, 2)[:, None]
    nn = np.arange(1, terms + 1, 2)[None, :]
    weight = 64 / (math.pi**4 * mm**2 * nn**2)
    k2 = math.pi**2 * (mm**2 + nn**2)

    def char(lam):
        return m * lam**2 + k - np.sum(weight * (-lam * tau) / (k2 + lam * tau)) * air.ambient_pa * L_M**2 / H0

    lam = 1j * math.sqrt(k / m)
    for _ in range(40):
        d = 1e-6 * abs(lam)
        lam = lam - char(lam) / ((char(lam + d) - char(lam - d)) / (2 * d))
    assert abs(char(lam)) < 1e-9 * k * abs(lam)
    return lam


@pytest.mark.slow
def test_mass_on_squeeze_film_free_decay_gives_the_closed_form_root():
    """A tapped plate (m = 1 g, k = 2e5 N/m, 33 x 33, 60 steps per period, 6 periods):
    the identified dominant mode's frequency within 0.5 % and damping ratio within 3 % of
    the closed-form root (f_n ~ 2.54 kHz, zeta ~ 0.072)."""
    m, k = 1e-3, 2e5
    lam = _closed_form_root(m, k)
    f_ref, zeta_ref = abs(lam) / (2 * math.pi), -lam.real / abs(lam)
    dyn = SliderDynamics(Flat(L_M), PLATE_CONDITIONS, SliderBody(m, 1e-10, 1e-10, stiffness=(k, 1e-3, 1e-3)),
                         grid=(33, 33), scheme="power_law", steady=(H0, 0.0, 0.0), velocity=_still)
    period = 1.0 / f_ref
    dt, tap = period / 60, 0.05 * period
    free = []
    for n in range(1, 361):
        t = n * dt
        st = dyn.step(dt, (1e-5 * math.sin(math.pi * t / tap) if t < tap else 0.0, 0.0, 0.0))
        if t > tap:
            free.append(st.q[0] - dyn.q_s[0])
    dominant = max(identify_modes(np.array(free), dt, order=4), key=lambda md: md.share)
    assert dominant.frequency_hz == pytest.approx(f_ref, rel=5e-3)
    assert dominant.damping_ratio == pytest.approx(zeta_ref, rel=3e-2)


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="dt_s"):
        identify_modes(np.zeros(100), 0.0)
    with pytest.raises(ValueError, match="order"):
        identify_modes(np.zeros(100), 1e-7, order=0)
    with pytest.raises(ValueError, match="too few"):
        identify_modes(np.zeros(10), 1e-7, order=8)
