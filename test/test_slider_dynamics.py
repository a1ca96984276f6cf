"""Slider dynamics on the air bearing (reference eqs. 5.20-5.22 with the transient Reynolds
equation): a mass on a squeeze film against its closed-form receptance; a flying slider at
rest stays at its steady attitude; bad input is named.

Receptance reference: a flat square plate (L = B = 1 mm, gap h0 = 1 um, no sliding) of
mass m on a spring k, forced by f0 sin(w t) normal to the wall. With the squeeze film's
complex force per displacement K_f(w) = F_hat(s) p_a L^2 / h0 (the closed-form double
series of ``test_transient_reynolds.squeeze_force_closed_form``, s = 12 mu w L^2 /
(p_a h0^2)), the steady response is x_hat = f0 / (k - m w^2 - K_f(w)).
"""
import math

import numpy as np
import pytest

from test_transient_reynolds import Flat, squeeze_force_closed_form
from hdd_sim_ros.core.airbearing.design.conditions import OperatingConditions
from hdd_sim_ros.core.airbearing.steady.fly import load_case
from hdd_sim_ros.core.airbearing.dynamics.slider_dynamics import ALTIC_DENSITY_KG_M3, SliderBody, SliderDynamics
from conftest import ROOT

L_M, H0 = 1e-3, 1e-6
PLATE_CONDITIONS = OperatingConditions(rpm=5400, radius_m=20e-3, slip="continuum")


def _still(x, y):
    """No sliding: a plate squeezing its film."""
    zero = 0.0 * (np.asarray(x) + np.asarray(y))
    return zero, zero


def _plate_receptance(w, m=1e-3, k=2e4, f0=1e-5, nx=33, per_period=60, periods=4):
    body = SliderBody(m, 1e-10, 1e-10, stiffness=(k, 1e-3, 1e-3))
    dyn = SliderDynamics(Flat(L_M), PLATE_CONDITIONS, body, grid=(nx, nx), scheme="power_law",
                         steady=(H0, 0.0, 0.0), velocity=_still)
    dt = 2 * math.pi / w / per_period
    t = dt * np.arange(1, per_period * periods + 1)
    x = np.array([dyn.step(dt, (f0 * math.sin(w * tk), 0.0, 0.0)).q[0] - dyn.q_s[0] for tk in t])
    tail = slice(-per_period, None)
    a, b = np.linalg.lstsq(np.c_[np.sin(w * t[tail]), np.cos(w * t[tail])], x[tail], rcond=None)[0]
    air = PLATE_CONDITIONS.air
    s = 12 * air.viscosity_pa_s * w * L_M**2 / (air.ambient_pa * H0**2)
    film = squeeze_force_closed_form(s, 1.0) * air.ambient_pa * L_M**2 / H0
    return complex(a, b), f0 / (k - m * w**2 - film), dyn


@pytest.mark.slow
@pytest.mark.parametrize("w", [3000.0, 6000.0], ids=["below-resonance", "above-resonance"])
def test_mass_on_squeeze_film_matches_closed_form_receptance(w):
    """Forced plate (33 x 33, 60 steps per period, 4 periods): the complex amplitude of the
    gap within 1 % of the closed-form receptance; pitch and roll stay zero by symmetry."""
    got, ref, dyn = _plate_receptance(w)
    assert abs(got - ref) < 0.01 * abs(ref), (got, ref)
    assert abs(dyn.state.q[1]) < 1e-12 and abs(dyn.state.q[2]) < 1e-12


@pytest.fixture(scope="module")
def femto():
    return load_case(ROOT / "config/sliders/femto_multidepth.yaml")


def test_flying_slider_at_rest_stays_at_its_steady_attitude(femto):
    """Started from its steady flight (33 x 33) and left alone, the slider does not drift:
    every coordinate within 1e-6 of its scale (fh, fh/L, fh/W) after 20 steps of 0.1 us."""
    dyn = SliderDynamics(femto.geometry, femto.conditions, grid=(33, 33), scheme="tvd")
    theta0 = dyn.attitude().copy()
    for _ in range(20):
        dyn.step(0.1e-6)
    assert np.max(np.abs(dyn.attitude() - theta0) / dyn.scale) < 1e-6


def test_block_body_mass_and_inertia(femto):
    """A femto block 0.85 x 0.70 x 0.23 mm of AlTiC: m = rho L W t, I = m L^2 / 12."""
    body = SliderBody.block(femto.geometry)
    L, W, t = femto.geometry.length_m, femto.geometry.width_m, femto.geometry.thickness_m
    assert body.mass_kg == pytest.approx(ALTIC_DENSITY_KG_M3 * L * W * t, rel=1e-12)
    assert body.pitch_inertia_kg_m2 == pytest.approx(body.mass_kg * L * L / 12, rel=1e-12)
    assert body.roll_inertia_kg_m2 == pytest.approx(body.mass_kg * W * W / 12, rel=1e-12)
    assert 0.4e-6 < body.mass_kg < 0.8e-6   # a femto slider weighs about 0.6 mg


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="mass_kg"):
        SliderBody(-1.0, 1e-14, 1e-14)
    with pytest.raises(ValueError, match="stiffness"):
        SliderBody(1e-6, 1e-14, 1e-14, stiffness=(1.0, 2.0))
    with pytest.raises(ValueError, match="damping"):
        SliderBody(1e-6, 1e-14, 1e-14, damping=(1.0, -2.0, 0.0))
    with pytest.raises(ValueError, match="steady"):
        SliderDynamics(Flat(L_M), PLATE_CONDITIONS, SliderBody(1e-3, 1e-10, 1e-10), grid=(9, 9),
                       steady=(-1e-6, 0.0, 0.0), velocity=_still)
    dyn = SliderDynamics(Flat(L_M), PLATE_CONDITIONS, SliderBody(1e-3, 1e-10, 1e-10), grid=(9, 9),
                         scheme="power_law", steady=(H0, 0.0, 0.0), velocity=_still)
    with pytest.raises(ValueError, match="dt_s"):
        dyn.step(0.0)
