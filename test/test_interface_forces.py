"""Interfacial pressures (reference eqs. 2.25-2.27) against closed forms and quadrature."""
import math

import numpy as np
import pytest
from scipy import integrate, special, stats

from hdd_sim_ros.core.airbearing.reynolds.interface_forces import (VACUUM_PERMITTIVITY_F_M, InterfaceForces,
                                                         gw_integral)

A, B = 1e-19, 1e-76   # reference 2.2.6: "typical values ... 1e-19 J and 1e-76 J m^6"


def test_intermolecular_pressure_vanishes_at_closed_form_spacing():
    """Eq. 2.25: A/(6 pi h^3) = B/(45 pi h^9) at h0 = (2B/(15A))^(1/6); repulsive below."""
    f = InterfaceForces(intermolecular=True, hamaker_a_j=A, hamaker_b_jm6=B, min_gap_m=1e-12)
    h0 = (2 * B / (15 * A)) ** (1 / 6)
    scale = A / (6 * math.pi * h0 ** 3)
    assert abs(f.pressure_pa(h0)) < 1e-12 * scale
    assert f.pressure_pa(0.9 * h0) > 0 > f.pressure_pa(1.1 * h0)


def test_intermolecular_far_field_is_attractive_van_der_waals():
    """Eq. 2.25 at 5 nm: -A/(6 pi h^3); the B term is 2B/(15 A h^6) = 8.5e-9 of it."""
    f = InterfaceForces(intermolecular=True, hamaker_a_j=A, hamaker_b_jm6=B)
    h = 5e-9
    assert f.pressure_pa(h) == pytest.approx(-A / (6 * math.pi * h ** 3), rel=2e-8)


def test_electrostatic_pressure_closed_form():
    """Eq. 2.26 per unit area: -eps0 kappa V^2/(2 h^2); 1 V across 10 nm -> -44.27 kPa."""
    f = InterfaceForces(electrostatic=True, voltage_v=1.0)
    assert f.pressure_pa(10e-9) == pytest.approx(-8.8541878128e-12 / (2 * 1e-16), rel=1e-12)
    assert VACUUM_PERMITTIVITY_F_M == 8.8541878128e-12   # CODATA 2018


@pytest.mark.parametrize("n", [0.5, 1.0, 1.5])
@pytest.mark.parametrize("t", [-10.0, -3.0, -0.5, 0.0, 0.7, 2.0, 3.5, 5.0])
def test_gw_integral_matches_adaptive_quadrature(n, t):
    """F_n(t) = int_t^inf (s-t)^n phi(s) ds by scipy.integrate.quad (rel. 1e-12 requested)."""
    q, _ = integrate.quad(lambda s: (s - t) ** n * stats.norm.pdf(s), t, np.inf, epsabs=0, epsrel=1e-12, limit=200)
    assert gw_integral(n, np.array([t]))[0] == pytest.approx(q, rel=1e-9)


@pytest.mark.parametrize("n", [0.5, 1.5, 2.5])
def test_gw_integral_at_zero_is_half_gaussian_moment(n):
    """F_n(0) = 2^((n-1)/2) Gamma((n+1)/2) / sqrt(2 pi); F_{3/2}(0) = 0.4300 (Greenwood-Tripp table)."""
    exact = 2 ** ((n - 1) / 2) * special.gamma((n + 1) / 2) / math.sqrt(2 * math.pi)
    assert gw_integral(n, 0.0) == pytest.approx(exact, rel=1e-13)


def test_gw_integral_order_one_closed_form():
    """F_1(t) = phi(t) - t (1 - Phi(t)) (integration by parts), on both sides of t = 0."""
    t = np.linspace(-12, 8, 81)
    exact = stats.norm.pdf(t) - t * stats.norm.sf(t)
    np.testing.assert_allclose(gw_integral(1.0, t), exact, rtol=1e-10, atol=1e-300)


def test_contact_pressure_is_gw_formula():
    """p_c = 4/3 eta E' sqrt(R) sigma^1.5 F_{3/2}(h/sigma) (GW 1966 with reference eq. 2.27)."""
    f = InterfaceForces(contact=True, asperity_sigma_m=0.3e-9, asperity_density_per_m2=1e12,
                        asperity_radius_m=1e-8, composite_modulus_pa=1e10)
    h = np.array([0.0, 0.3e-9, 0.9e-9])
    pref = 4 / 3 * 1e12 * 1e10 * math.sqrt(1e-8) * (0.3e-9) ** 1.5
    np.testing.assert_allclose(f.pressure_pa(h), pref * gw_integral(1.5, h / 0.3e-9), rtol=1e-14)


def test_pressure_derivative_matches_central_difference():
    """dpressure_dgap vs (p(h+d) - p(h-d))/2d, all three laws on, h from 0.3 to 8 nm."""
    f = InterfaceForces(intermolecular=True, electrostatic=True, voltage_v=0.5, contact=True)
    h = np.linspace(0.3e-9, 8e-9, 40)
    d = 1e-6 * h
    fd = (f.pressure_pa(h + d) - f.pressure_pa(h - d)) / (2 * d)
    np.testing.assert_allclose(f.dpressure_dgap(h), fd, rtol=1e-6)


def test_pressure_keeps_array_shape_and_is_zero_when_off():
    h = np.full((3, 4), 5e-9)
    assert InterfaceForces().pressure_pa(h).shape == (3, 4)
    assert not InterfaceForces().pressure_pa(h).any()


@pytest.mark.parametrize("field,value", [("asperity_sigma_m", -1e-9), ("composite_modulus_pa", 0.0),
                                         ("hamaker_a_j", float("nan")), ("contact", "yes")])
def test_bad_parameter_is_rejected_naming_it(field, value):
    with pytest.raises(ValueError, match=f"interface_forces.{field}"):
        InterfaceForces(**{field: value})


def test_gw_integral_is_zero_not_nan_over_deep_etches():
    """Separations of thousands of sigma (a 2 um etch over 0.3 nm summits) give F_n = 0
    exactly (scipy's parabolic-cylinder function alone returns NaN there), and F_n falls
    continuously to 0 at the cut-off."""
    t = np.array([37.9, 38.1, 6667.0, 1e5])
    out = gw_integral(1.5, t)
    assert np.all(np.isfinite(out)) and np.all(out[1:] == 0.0) and out[0] < 1e-300


@pytest.mark.slow
def test_tfc_design_flies_with_contact_and_intermolecular_forces():
    """The shipped TFC design with every interface force on converges to a finite balance
    (its recess reaches 2 um: the contact law must be 0 there, not NaN)."""
    from conftest import ROOT
    from hdd_sim_ros.core.airbearing.steady.fly import fly_case, load_case
    case = load_case(ROOT / "config/sliders/femto_multidepth_tfc.yaml",
                     overrides={"interface_forces.intermolecular": True, "interface_forces.contact": True})
    r = fly_case(case)
    assert r.converged, r.message
    assert np.isfinite(r.load_n) and r.min_gap_m > 0
