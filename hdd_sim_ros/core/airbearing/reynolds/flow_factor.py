"""Poiseuille flow factor of the generalized Reynolds equation (reference eq. 2.24).

The generalized Reynolds equation carries the rarefaction (slip) effect in one factor
``Q`` that multiplies the Poiseuille (pressure-driven) flow ``P H^3 dP/dX``. Here
``Q`` is always returned *normalised to continuum*::

    q(D) = Q_p(D) / Q_con(D),      Q_con(D) = D / 6,

so ``q = 1`` for the continuum model and ``q -> 1`` as ``D -> inf`` for every model.
The variable is the inverse Knudsen number of Fukui & Kaneko,

    D = sqrt(pi) / (2 Kn) = sqrt(pi)/2 * h / lambda_local = sqrt(pi)/2 * P h / lambda_a,

with ``lambda_a`` the mean free path at ambient pressure (the mean free path is inversely
proportional to the pressure, ``lambda_local = lambda_a / P``), see :func:`inverse_knudsen`.

Models (``conditions.SLIP_MODELS``), with ``Kn = sqrt(pi)/(2D)``:

* ``continuum``:     q = 1
* ``first_order``:   q = 1 + 6 Kn                 (Burgdorfer, ASME J. Basic Eng. 81 (1959)
  94-100, first-order velocity slip, unit slip coefficient)
* ``second_order``:  q = 1 + 6 Kn + 6 Kn^2        (Hsia & Domoto, ASME J. Lubr. Technol. 105
  (1983) 120-130)
* ``fukui_kaneko``:  q = 6 Q_p(D) / D with the Poiseuille flow-rate coefficient ``Q_p`` of
  the linearized Boltzmann (BGK) equation, Fukui & Kaneko, ASME J. Tribology 110 (1988)
  253-262, in the piecewise fitted form of their database paper (ASME J. Tribology 112
  (1990) 78-83)::

      D >= 5          Q_p = D/6 + 1.0162 + 1.0653/D - 2.1354/D^2
      0.15 <= D < 5   Q_p = 0.13852 D + 1.25087 + 0.15653/D - 0.00969/D^2
      0.01 <= D < 0.15 Q_p = -2.22919 D + 2.10673 + 0.01653/D - 0.0000694/D^2

  Below D = 0.01 (outside the published range) the free-molecular asymptote of plane
  Poiseuille flow, ``Q_p ~ -ln(D)/sqrt(pi) + const`` (Cercignani, *The Boltzmann equation
  and its applications*, 1988, ch. on channel flow) is continued from the value at
  D = 0.01, so ``Q_p`` stays positive and increasing as D -> 0.

Every model returns ``(q, dq_dD)`` for an ndarray ``D`` of any shape (Newton needs the
derivative: with ``D ∝ P H``, ``dq/dP = dq/dD * D/P``).
"""
from __future__ import annotations

import math
from typing import Callable

import numpy as np

SQRT_PI = math.sqrt(math.pi)

_FK_PIECES = (
    # (D_low, (a, b, c, d)) meaning Q_p = a*D + b + c/D + d/D^2 on [D_low, next D_low)
    (5.0, (1.0 / 6.0, 1.0162, 1.0653, -2.1354)),
    (0.15, (0.13852, 1.25087, 0.15653, -0.00969)),
    (0.01, (-2.22919, 2.10673, 0.01653, -0.0000694)),
)
_FK_D_MIN = 0.01
_FK_LOWS = np.array([low for low, _c in _FK_PIECES[::-1]])
"""The pieces' lower bounds, ascending (:func:`fukui_kaneko_qp`'s piece count)."""
_FK_TABLE = np.ascontiguousarray(np.array([c for _low, c in _FK_PIECES[::-1]]).T)
"""(4, pieces) the coefficients (a, b, c, d) of each piece, in the order of :data:`_FK_LOWS`."""


def inverse_knudsen(pressure_ratio, gap_m, mean_free_path_m):
    """Inverse Knudsen number ``D = sqrt(pi)/2 * P h / lambda_a`` (dimensionless).

    Parameters
    ----------
    pressure_ratio : ndarray, p / p_ambient (dimensionless)
    gap_m : ndarray, local gap h (m), broadcastable with ``pressure_ratio``
    mean_free_path_m : float, mean free path at ambient pressure (m)
    """
    return 0.5 * SQRT_PI * np.asarray(pressure_ratio) * np.asarray(gap_m) / mean_free_path_m


def continuum(D):
    """Continuum: ``q = 1``, ``dq/dD = 0``."""
    D = np.asarray(D, dtype=float)
    return np.ones_like(D), np.zeros_like(D)


def first_order(D):
    """First-order slip (Burgdorfer 1959): ``q = 1 + 6 Kn = 1 + 3 sqrt(pi)/D``."""
    D = np.asarray(D, dtype=float)
    c1 = 3.0 * SQRT_PI
    return 1.0 + c1 / D, -c1 / D**2


def second_order(D):
    """Second-order slip (Hsia & Domoto 1983): ``q = 1 + 6 Kn + 6 Kn^2``."""
    D = np.asarray(D, dtype=float)
    c1 = 3.0 * SQRT_PI
    c2 = 1.5 * math.pi  # 6 * (sqrt(pi)/2)^2
    return 1.0 + c1 / D + c2 / D**2, -c1 / D**2 - 2.0 * c2 / D**3


def fukui_kaneko_qp(D):
    """Fukui-Kaneko Poiseuille flow-rate coefficient ``Q_p(D)`` and ``dQ_p/dD``.

    ``Q_p`` is the un-normalised coefficient (``Q_con = D/6``); see the module docstring
    for the fitted form and its source. Each D's piece is the count of piece bounds at or
    below it, and its coefficients are taken from a table: a few passes over D. A mask and a
    gather per piece were 2-5x slower on 2k-56k faces, and this runs at every residual.
    """
    D = np.asarray(D, dtype=float)
    x = np.maximum(D, _FK_D_MIN)
    k = np.zeros(x.shape, np.int8)
    for low in _FK_LOWS[1:]:
        k += x >= low
    a, b, c, d = (np.take(row, k) for row in _FK_TABLE)
    ix = 1.0 / x
    qp = a * x + b + (c + d * ix) * ix
    dqp = a - (c + 2.0 * d * ix) * ix * ix
    low = D < _FK_D_MIN
    if np.any(low):
        qp[low], dqp[low] = _free_molecular_join(D[low])
    return qp, dqp


FREE_MOLECULAR_CONSTANT = (1.5 - 1.5 * np.euler_gamma) / SQRT_PI
"""Q_p -> (-ln D + 3/2 - 3 gamma/2) / sqrt(pi) as D -> 0: the free-molecular limit of plane
Poiseuille flow between diffuse walls (linearized BGK; Cercignani, "The Boltzmann Equation
and Its Applications", 1988); 0.357796."""


def _free_molecular_join(D):
    """Q_p below the fit's range: the exact free-molecular limit plus a correction
    ``delta0 (D/D0) (ln D / ln D0)^2`` that vanishes as D -> 0 and makes Q_p continuous at
    D0 = 0.01 (within 0.03 % of a linearized-BGK solution for 1e-4 <= D <= 3e-3,
    test/test_flow_factor.py). A D <= 0 (a pressure driven to zero or below by a wild Newton
    trial, which the solver then rejects) gives NaN, without a RuntimeWarning."""
    a, b, c, d = _FK_PIECES[-1][1]
    x0 = _FK_D_MIN
    q0 = a * x0 + b + c / x0 + d / x0**2
    ln0 = math.log(x0)
    delta0 = q0 - (-ln0 / SQRT_PI + FREE_MOLECULAR_CONSTANT)
    with np.errstate(invalid="ignore", divide="ignore"):
        lnD = np.log(D)
        ratio = lnD / ln0
        qp = -lnD / SQRT_PI + FREE_MOLECULAR_CONSTANT + delta0 * (D / x0) * ratio**2
        dqp = -1.0 / (SQRT_PI * D) + delta0 / x0 * (ratio**2 + 2.0 * lnD / ln0**2)
    return qp, dqp


def fukui_kaneko(D):
    """Fukui-Kaneko (1988, 1990) flow factor normalised to continuum: ``q = 6 Q_p / D``."""
    D = np.asarray(D, dtype=float)
    qp, dqp = fukui_kaneko_qp(D)
    q = 6.0 * qp / D
    return q, 6.0 * dqp / D - q / D


FLOW_FACTOR_MODELS: dict[str, Callable] = {
    "continuum": continuum,
    "first_order": first_order,
    "second_order": second_order,
    "fukui_kaneko": fukui_kaneko,
}
"""Registry: slip model name (``conditions.SLIP_MODELS``) -> ``f(D) -> (q, dq_dD)``."""


def flow_factor(model: str) -> Callable:
    """The flow-factor function registered under ``model``; ValueError lists valid names."""
    try:
        return FLOW_FACTOR_MODELS[model]
    except KeyError:
        raise ValueError(
            f"slip: {model!r} unknown; valid: {', '.join(FLOW_FACTOR_MODELS)}") from None


__all__ = ["FLOW_FACTOR_MODELS", "flow_factor", "inverse_knudsen", "continuum",
           "first_order", "second_order", "fukui_kaneko", "fukui_kaneko_qp"]
