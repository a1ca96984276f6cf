"""Poiseuille flow factors of the generalized Reynolds equation (hdd_sim_ros.core.airbearing.reynolds.flow_factor).

Sources of the expected numbers are named in each test. The Fukui-Kaneko database table
(FK 1990) and the BGK tables that reprint the same flow rate (Sharipov & Seleznev 1998,
Cercignani 1988, Loyalka et al. 1975) could not be retrieved as text from the project's
reference material, so the FK fit is proven against an independent solution of the same
kinetic problem (linearized BGK plane Poiseuille flow, diffuse walls, Cercignani's integral
equation; ``_bgk_poiseuille.py``) that is itself checked against its exact limits: the
collisionless asymptote, the BGK viscous-slip coefficient and mesh convergence.
"""
import functools
import math
import warnings

import numpy as np
import pytest

from hdd_sim_ros.core.airbearing.reynolds.flow_factor import (
    FLOW_FACTOR_MODELS, flow_factor, fukui_kaneko_qp, inverse_knudsen)
from hdd_sim_ros.core.airbearing.design.conditions import SLIP_MODELS
from _bgk_poiseuille import abramowitz_t, poiseuille_flow_rate


def test_registry_covers_every_slip_model_of_the_conditions_contract():
    """Every name in conditions.SLIP_MODELS has a flow factor; unknown names are refused."""
    assert set(SLIP_MODELS) == set(FLOW_FACTOR_MODELS)
    with pytest.raises(ValueError, match="valid"):
        flow_factor("bogus")


@pytest.mark.parametrize("model", SLIP_MODELS)
def test_every_model_tends_to_continuum_for_thick_films(model):
    """q = Q/Q_con -> 1 as D -> inf (Kn -> 0): the continuum Reynolds equation.
    Source: definition of Q_con = D/6 (Fukui & Kaneko 1988). Tolerance 1e-3 at D = 1e4."""
    q, _ = flow_factor(model)(np.array([1e4]))
    assert abs(q[0] - 1.0) < 1e-3


@pytest.mark.parametrize("model", SLIP_MODELS)
def test_derivative_matches_central_difference(model):
    """dq/dD returned by each model equals a central difference (rel. 1e-6) on D in
    [0.005, 1e4], away from the FK piece boundaries (0.01, 0.15, 5)."""
    D = np.array([0.005, 0.05, 0.5, 2.0, 20.0, 300.0, 1e4])
    f = flow_factor(model)
    q, dq = f(D)
    eps = 1e-6 * D
    fd = (f(D + eps)[0] - f(D - eps)[0]) / (2 * eps)
    np.testing.assert_allclose(dq, fd, rtol=1e-6, atol=1e-12)


def test_first_and_second_order_slip_match_their_knudsen_forms():
    """With D = sqrt(pi)/2 * h/lambda (P = 1): first order q = 1 + 6 Kn (Burgdorfer 1959),
    second order q = 1 + 6 Kn + 6 Kn^2 (Hsia & Domoto 1983), Kn = lambda/h. Exact (1e-12)."""
    lam, h = 68.6e-9, np.array([5e-9, 20e-9, 1e-6])
    D = inverse_knudsen(1.0, h, lam)
    Kn = lam / h
    np.testing.assert_allclose(flow_factor("first_order")(D)[0], 1 + 6 * Kn, rtol=1e-12)
    np.testing.assert_allclose(flow_factor("second_order")(D)[0], 1 + 6 * Kn + 6 * Kn**2,
                               rtol=1e-12)


def test_local_knudsen_number_falls_with_pressure():
    """The mean free path is inversely proportional to pressure (kinetic theory), so
    D = sqrt(pi)/2 * P h / lambda_a doubles when P doubles (exact)."""
    assert inverse_knudsen(2.0, 10e-9, 68.6e-9) == pytest.approx(
        2 * inverse_knudsen(1.0, 10e-9, 68.6e-9), rel=1e-15)


def test_fukui_kaneko_has_the_bgk_slip_asymptote():
    """For D -> inf the linearized-BGK plane Poiseuille flow rate is D/6 + sigma_P with the
    slip coefficient sigma_P = 1.0162 (Cercignani, The Boltzmann Equation and its
    Applications, 1988; Sharipov & Seleznev, J. Phys. Chem. Ref. Data 27 (1998) 657, the
    BGK value 1.016). Tolerance 0.1 % on Q_p - D/6 at D = 1e4."""
    D = 1e4
    qp, _ = fukui_kaneko_qp(np.array([D]))
    assert abs((qp[0] - D / 6) / 1.016 - 1) < 1e-3


def test_fukui_kaneko_shows_the_knudsen_minimum_near_unit_inverse_knudsen():
    """Knudsen's minimum of the plane-channel Poiseuille flow rate lies near D = 1 with
    Q_p ~ 1.54 (Cercignani 1988, channel flow; Karniadakis, Beskok & Aluru, Microflows and
    Nanoflows, 2005, Fig. 15.16). Tolerance: minimum in 0.5 < D < 2 and 1.5 < Q_p < 1.6."""
    D = np.logspace(-2, 3, 5001)
    qp, _ = fukui_kaneko_qp(D)
    k = int(np.argmin(qp))
    assert 0.5 < D[k] < 2.0
    assert 1.5 < qp[k] < 1.6


@pytest.mark.parametrize("D_break", [0.15, 5.0])
def test_fukui_kaneko_pieces_join_within_the_fit_accuracy(D_break):
    """The piecewise fit of Fukui & Kaneko (1990) is continuous to its quoted accuracy:
    the two pieces differ by less than 0.5 % at their common boundary."""
    lo = fukui_kaneko_qp(np.array([D_break * (1 - 1e-12)]))[0][0]
    hi = fukui_kaneko_qp(np.array([D_break]))[0][0]
    assert abs(hi / lo - 1) < 5e-3


# Fukui & Kaneko (1990) fit, Q_p = a D + b + c / D + d / D^2 on [D_low, next D_low)
# (as quoted in the module docstring of flow_factor)
FK_PUBLISHED = ((5.0, np.inf, (1.0 / 6.0, 1.0162, 1.0653, -2.1354)),
                (0.15, 5.0, (0.13852, 1.25087, 0.15653, -0.00969)),
                (0.01, 0.15, (-2.22919, 2.10673, 0.01653, -0.0000694)))


@pytest.mark.parametrize("lo, hi, coef", FK_PUBLISHED)
def test_fukui_kaneko_takes_each_inverse_knudsen_number_s_own_piece(lo, hi, coef):
    """Every D, its piece's lower bound included and the upper one excluded, gets that
    piece's published coefficients (the fit of Fukui & Kaneko 1990): Q_p and dQ_p/dD within
    1e-12 of the piece's polynomial."""
    a, b, c, d = coef
    top = min(hi, 50.0)
    D = np.r_[lo, np.linspace(lo, top, 7)[1:-1], top * (1 - 1e-12) if np.isfinite(hi) else top]
    qp, dqp = fukui_kaneko_qp(D)
    np.testing.assert_allclose(qp, a * D + b + c / D + d / D**2, rtol=1e-12)
    np.testing.assert_allclose(dqp, a - c / D**2 - 2 * d / D**3, rtol=1e-12, atol=1e-12 * np.abs(c / D**2).max())


def test_fukui_kaneko_joins_the_free_molecular_limit_below_its_range():
    """Below D = 0.01 Q_p tends to the exact free-molecular limit (-ln D + 3/2 - 3 gamma/2)/sqrt(pi)
    of linearized-BGK plane Poiseuille flow (Cercignani 1988; rel. 1e-6 at D = 1e-9), joins the
    fit continuously at D = 0.01 (rel. 1e-9), and its derivative matches central differences."""
    qp, _ = fukui_kaneko_qp(np.array([1e-9, 0.01 * (1 - 1e-12), 0.01]))
    assert qp[1] == pytest.approx(qp[2], rel=1e-9)
    exact = (-math.log(1e-9) + 1.5 - 1.5 * np.euler_gamma) / math.sqrt(math.pi)
    assert qp[0] == pytest.approx(exact, rel=1e-6)
    D = np.array([1e-4, 1e-3, 5e-3])
    _, dq = fukui_kaneko_qp(D)
    h = 1e-6 * D
    fd = (fukui_kaneko_qp(D + h)[0] - fukui_kaneko_qp(D - h)[0]) / (2 * h)
    assert dq == pytest.approx(fd, rel=1e-6)


def test_fukui_kaneko_of_a_non_physical_d_is_nan_without_a_warning():
    """A D <= 0 or NaN (a pressure driven to zero or below by a Newton trial, which the
    solver rejects on the NaN) gives NaN Q_p and dQ_p/dD and no RuntimeWarning on the
    user's console; the valid entries beside it are unchanged."""
    D = np.array([-1.0, 0.0, np.nan, 1e-3, 0.5])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        qp, dqp = fukui_kaneko_qp(D)
    assert np.all(np.isnan(qp[:3])) and np.all(np.isnan(dqp[:3]))
    ref_qp, ref_dqp = fukui_kaneko_qp(D[3:])
    np.testing.assert_array_equal(qp[3:], ref_qp)
    np.testing.assert_array_equal(dqp[3:], ref_dqp)


def test_models_are_vectorized_over_any_shape():
    """q and dq/dD keep the shape of D (a (2, 3) array in, (2, 3) arrays out)."""
    D = np.full((2, 3), 1.3)
    for f in FLOW_FACTOR_MODELS.values():
        q, dq = f(D)
        assert q.shape == D.shape and dq.shape == D.shape


# --- independent linearized-BGK reference (test/_bgk_poiseuille.py) ---------------------

@functools.lru_cache(maxsize=None)
def _bgk_qp(D):
    """Q_p(D) of the linearized BGK plane Poiseuille problem (computed on first use)."""
    return poiseuille_flow_rate(D)


def test_abramowitz_functions_match_direct_quadrature():
    """T_n(x) = int_0^inf t^n exp(-t^2 - x/t) dt (Abramowitz, J. Math. Phys. 32 (1953)
    184) by the helper's trapezoidal rule equals scipy.integrate.quad (rel. 1e-10), and
    T_n(0) = Gamma((n+1)/2)/2 (exact, rel. 1e-15)."""
    from scipy.integrate import quad
    for n in (-1, 0, 1, 2):
        for x in (1e-5, 0.03, 0.7, 4.0, 25.0):
            ref = quad(lambda t, n=n, x=x: t**n * np.exp(-t * t - x / t), 0, np.inf,
                       epsabs=0, epsrel=1e-13, limit=200)[0]
            assert abramowitz_t(n, x)[0] == pytest.approx(ref, rel=1e-10)
    for n in (0, 1, 2):
        assert abramowitz_t(n, 0.0)[0] == pytest.approx(0.5 * math.gamma((n + 1) / 2),
                                                        rel=1e-15)


def test_bgk_reference_has_the_exact_free_molecular_limit():
    """For D -> 0 the collisionless solution of Cercignani's integral equation gives
    Q_p = [-ln D + 3/2 - 3 gamma_E / 2] / sqrt(pi) + O(D ln^2 D) (first iterate, with
    T_-1(x) = -ln x - 3 gamma_E/2 + o(1), Abramowitz 1953). At D = 1e-4 the O(D ln^2 D)
    remainder is below 0.01 (85e-4 times an O(1) factor): tolerance 0.01 absolute."""
    D = 1e-4
    fm = (-math.log(D) + 1.5 - 1.5 * np.euler_gamma) / math.sqrt(math.pi)
    assert abs(poiseuille_flow_rate(D) - fm) < 0.01


@pytest.mark.slow
def test_bgk_reference_has_the_bgk_viscous_slip_coefficient():
    """For D -> inf, Q_p = D/6 + sigma_P + c/D with the BGK viscous-slip coefficient
    sigma_P = 1.01619 (Loyalka, Petrellis & Storvick, Phys. Fluids 18 (1975) 1094;
    Cercignani, The Boltzmann Equation and Its Applications, 1988). Richardson elimination
    of c/D from D = 1e3 and 1e4; tolerance 1e-4 relative (5 digits quoted)."""
    d3, d4 = (poiseuille_flow_rate(D) - D / 6 for D in (1e3, 1e4))
    sigma = (10 * d4 - d3) / 9
    assert sigma == pytest.approx(1.01619, rel=1e-4)


@pytest.mark.slow
def test_bgk_reference_is_mesh_converged():
    """Refining the reference mesh (wall element 10x smaller, growth 1.12 instead of 1.25,
    interior elements <= 0.7 mean free paths) changes Q_p by < 2e-5 relative at D = 0.1, 10:
    the reference is 500x more accurate than the 1 % the FK fit is held to."""
    for D in (0.1, 10.0):
        fine = poiseuille_flow_rate(D, ratio=1.12, h_wall=2e-4, h_max=0.7)
        assert fine == pytest.approx(_bgk_qp(D), rel=2e-5)


# D of the comparison; 0.15 and 5 are approached from below (the worst points of the fit,
# each piece's upper end).
_FK_COMPARISON_D = (0.01, 0.02, 0.05, 0.1, 0.15 * (1 - 1e-9), 0.15, 0.2, 0.5, 1.0, 2.0,
                    5.0 * (1 - 1e-9), 5.0, 10.0, 20.0, 50.0, 100.0, 1e3, 1e4)


@pytest.mark.parametrize("D", _FK_COMPARISON_D)
def test_fukui_kaneko_fit_within_one_percent_of_linearized_bgk(D):
    """The FK 1990 fit (S. Fukui & R. Kaneko, ASME J. Tribology 112 (1990) 78-83, fit of
    their linearized-BGK database) against the independent BGK solution: |rel. error| of
    Q_p and of q = Q_p/Q_con = 6 Q_p / D below 1 % (tolerance of the issue) on 0.01..1e4.

    Reference (``python test/_bgk_poiseuille.py``) vs fit, relative error of the fit:
        D      BGK Q_p     FK Q_p     err        D      BGK Q_p     FK Q_p     err
        0.01   3.04965     3.04344   -0.20 %     2      1.59486     1.60375   +0.56 %
        0.02   2.71114     2.71515   +0.15 %     5-     1.99076     1.97439*  -0.82 %
        0.05   2.30225     2.29811   -0.18 %     5      1.99076     1.97718   -0.68 %
        0.1    2.03271     2.04217   +0.47 %     10     2.76863     2.76804   -0.02 %
        0.15-  1.89521     1.87947*  -0.83 %     20     4.39744     4.39746   +5e-6
        0.15   1.89521     1.88451   -0.56 %     50     9.36996     9.36999   +3e-6
        0.2    1.80821     1.81897   +0.60 %     100    17.69328    17.69331  +1.5e-6
        0.5    1.60187     1.59443   -0.47 %     1e3    167.68391   167.68393 +1.4e-7
        1      1.53868     1.53623   -0.16 %     1e4    1667.68295  1667.68297 +1.4e-8
    (* fit evaluated just below D = 0.15 and 5, on the lower piece.) A scan of 121
    log-spaced D in [0.01, 100] found no larger error than at these two piece ends
    (max 0.83 %).
    """
    ref = _bgk_qp(float(D))
    qp, _ = fukui_kaneko_qp(np.array([D]))
    assert abs(qp[0] / ref - 1) < 1e-2
    q, _ = flow_factor("fukui_kaneko")(np.array([D]))
    assert abs(q[0] / (6 * ref / D) - 1) < 1e-2


@pytest.mark.parametrize("D", [1e-4, 1e-3, 3e-3])
def test_free_molecular_join_agrees_with_linearized_bgk_below_the_fit(D):
    """Below the fit's range (D < 0.01: gaps under ~1 nm at ambient) the free-molecular
    join stays within 0.1 % of the linearized-BGK reference (test/_bgk_poiseuille.py)."""
    qp, _ = fukui_kaneko_qp(np.array([D]))
    assert qp[0] == pytest.approx(_bgk_qp(D), rel=1e-3)
