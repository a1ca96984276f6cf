"""The structure side of the two-way air-bearing coupling: one step's interface Newton.

Reference Fig. 2.16 couples the structure and the film by a fixed point within every
step: predict the structure, solve the film at the predicted slider-disk spacing, solve
the structure again with the film's force, repeat until the slider moves less than a
tolerance. Here the fixed point is accelerated to a Newton iteration on the few gap
coordinates ``theta = (fh, pitch, roll)`` (or fh alone for a structure without slider
rotations):

* the structure's one-step response to a film load ``Q`` is ``theta = S(Q)``: a Newmark
  step (contacts included) with the load ``rows^T (Q - Q_static)`` on its DOFs, observed
  through the gap rows. ``S`` is affine while no contact changes state, so its derivative
  ``G = dS/dQ`` (m, m) is exact from m extra steps (forward differences, any size);
* the film answers a trial ``theta`` with ``Q(theta)`` and ``J = dQ/dtheta``
  (:class:`hdd_sim_ros.core.airbearing.dynamics.film.TransientFilm`);
* the coupled step solves ``theta = S(Q(theta))``: Newton on ``r = S(Q(theta)) - theta``
  gives ``theta <- theta + (I - G J)^-1 r``. The step is converged when the structure's
  answer to the film's last load differs from the attitude that load was computed at by
  less than the tolerance (the reference's displacement test), so the film's and the
  structure's states agree to it.

The first iteration of a step predicts with the film linearized at the last committed
step (its Q and J) plus the load drift of the last step that the attitude change does not
explain (:func:`film_drift`: the pressure's own evolution), so a step usually converges on
the film's first answer.

Nothing here knows the structure or the film: :class:`InterfaceStep` works with any
``respond`` callable and any film sample. Units SI (m, rad, N, N m).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

__all__ = ["FilmSample", "GapCoupling", "InterfaceStep", "film_drift", "PROBE"]

PROBE = np.array([1e-3, 1e-6, 1e-6])
"""Load increments (N, N m, N m) of the forward differences that give dS/dQ: about a tenth
of a slider's gram load and its moment arm (any size serves an affine response; these keep
the difference far above round-off)."""


@dataclass(frozen=True)
class FilmSample:
    """The film at one attitude: ``theta`` (3,), generalized forces ``Q`` (3,) and
    ``jacobian`` dQ/dtheta (3, 3)."""

    theta: np.ndarray
    Q: np.ndarray
    jacobian: np.ndarray


@dataclass(frozen=True, eq=False)
class GapCoupling:
    """How a structure sees the film.

    rows : (m, n) sparse or ndarray, the changes of the active gap coordinates from the
        structure's DOFs (slider minus disk under it)
    active : the m indices of (fh, pitch, roll) the structure has (``(0,)`` for a structure
        whose slider only translates; the others stay at their steady value)
    theta_static : (3,) the steady attitude (the structure at rest)
    Q_static : (3,) the film's loads there (they balance the suspension's preload)
    """

    rows: object
    active: tuple
    theta_static: np.ndarray
    Q_static: np.ndarray

    def __post_init__(self):
        m = len(self.active)
        if self.rows.shape[0] != m:
            raise ValueError(f"gap rows: {self.rows.shape[0]} rows for {m} active gap coordinates")

    def theta(self, u) -> np.ndarray:
        """(3,) attitude of the structure's displacement ``u``."""
        out = np.array(self.theta_static, float)
        out[list(self.active)] += np.asarray(self.rows @ u).ravel()
        return out

    def rate(self, v) -> np.ndarray:
        """(3,) rates of the gap coordinates of the structure's velocity ``v``."""
        out = np.zeros(3)
        out[list(self.active)] = np.asarray(self.rows @ v).ravel()
        return out

    def load(self, Q) -> np.ndarray:
        """(n,) structural load of the film's generalized forces ``Q`` (3,), less the static
        part (virtual work: ``rows^T (Q - Q_static)`` on the active coordinates)."""
        dQ = (np.asarray(Q, float) - self.Q_static)[list(self.active)]
        return np.asarray(self.rows.T @ dQ).ravel()


def film_drift(last: FilmSample, before: FilmSample, step_ratio: float = 1.0) -> np.ndarray:
    """(3,) the film's load change over a step that its attitude change does not explain,
    ``(Q_n - Q_n-1) - J_n (theta_n - theta_n-1)``, scaled by the ratio of the coming step
    to the last: the pressure's own evolution, extrapolated (first order) into the next step's
    prediction."""
    return step_ratio * ((last.Q - before.Q) - last.jacobian @ (last.theta - before.theta))


class InterfaceStep:
    """One step's interface Newton (module docstring).

    Parameters
    ----------
    coupling : :class:`GapCoupling`
    respond : callable ``Q (3,) -> (theta (3,), result)``: the structure's step with the film
        load ``Q`` (any other loads of the step fixed), its attitude and whatever the
        caller keeps of it (the trial state to commit)
    previous : the film's :class:`FilmSample` of the last committed step (None: the steady
        flight, whose loads are Q_static and whose derivative is not known)
    tolerance : (3,) convergence tolerance on (fh, pitch, roll) (m, rad, rad)
    compliance : G of an earlier step with the same dt and contact state (it depends on
        nothing else), or None to form it from the structure's response
    """

    def __init__(self, coupling: GapCoupling, respond: Callable, previous: FilmSample | None, tolerance,
                 compliance=None):
        self.coupling = coupling
        self.respond = respond
        self.active = list(coupling.active)
        self.tolerance = np.asarray(tolerance, float)
        self.previous = previous
        self.G = None if compliance is None else np.asarray(compliance, float)
        self.theta = None      # the attitude last sent to the film
        self.result = None     # the structure's answer to the film's last load
        self.residual = np.inf

    def _compliance(self, Q0, theta0) -> np.ndarray:
        """G = dS/dQ (m, m) on the active coordinates, by forward differences of the
        structure's response (exact where S is affine)."""
        m = len(self.active)
        G = np.zeros((m, m))
        for j, k in enumerate(self.active):
            dq = PROBE[k]
            Q = np.array(Q0, float)
            Q[k] += dq
            theta, _ = self.respond(Q)
            G[:, j] = (theta[self.active] - theta0[self.active]) / dq
        return G

    def _newton(self, theta, s, J) -> np.ndarray:
        """theta + (I - G J)^-1 (s - theta) on the active coordinates."""
        a = self.active
        A = np.eye(len(a)) - self.G @ J[np.ix_(a, a)]
        out = np.array(theta, float)
        out[a] = theta[a] + np.linalg.solve(A, (s - theta)[a])
        return out

    def predict(self, drift=None) -> np.ndarray:
        """The first attitude of the step, from the film linearized at the last step; ``drift``
        (3,): the film's expected load change over the step at a fixed attitude (e.g.
        :func:`film_drift` of the last two steps), or None."""
        prev = self.previous
        Q0 = self.coupling.Q_static if prev is None else prev.Q
        if prev is not None and drift is not None:
            Q0 = Q0 + np.asarray(drift, float)
        s, self.result = self.respond(Q0)
        if self.G is None:
            self.G = self._compliance(Q0, s)
        # the film linearized about the last attitude: Q(theta) ~ Q0 + J (theta - theta_prev)
        self.theta = s if prev is None else self._newton(prev.theta, s, prev.jacobian)
        return self.theta

    def correct(self, film: FilmSample) -> tuple[np.ndarray, bool]:
        """The structure's step with the film's loads at the last attitude sent; returns the
        next attitude to send and whether the step has converged (then ``result`` is the
        structure's trial to commit)."""
        s, self.result = self.respond(film.Q)
        d = (s - film.theta)[self.active]
        self.residual = float(np.max(np.abs(d) / self.tolerance[self.active]))
        if self.residual <= 1.0:
            self.theta = s
            return s, True
        self.theta = self._newton(film.theta, s, film.jacobian)
        return self.theta, False
