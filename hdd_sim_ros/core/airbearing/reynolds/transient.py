"""Time-dependent Reynolds equation: the squeeze term sigma d(PH)/dT of reference eq. 2.24.

The steady solver (:mod:`.reynolds`) solves the flux balance of every control volume; a
moving slider adds the storage of that volume, ``sigma A_cv d(P H)/dT`` with
T = omega t and sigma = 12 mu omega L^2 / (p_a h_ref^2) (:func:`.reynolds.squeeze_storage`
writes it for a backward-difference step). Here that step is the second-order backward
difference (BDF2) on variable steps, implicit Euler on the first step::

    d(PH)/dT ~ [c0 (PH)^{n+1} - c1 (PH)^n + c2 (PH)^{n-1}] / dT_n,
    r = dT_n / dT_{n-1},  c0 = (1 + 2r)/(1 + r),  c1 = 1 + r,  c2 = r^2/(1 + r)

(r = 1: 3/2, 2, 1/2). BDF2 is A-stable and damps the stiff pressure modes of a film with
a high squeeze number; its phase error is O((omega dt)^2), so the step that resolves a
vibration at frequency f within 0.1 % needs f dt < ~0.01. ``H`` is the CV average of the
gap (``FaceCoefficients.H_cv``), so a rail edge inside a CV stores the right volume.

:class:`TransientReynolds` keeps the pressure and gap of the last two committed steps; a
caller tries an attitude for the next time (``trial``) as often as its coupling iteration
needs, then ``commit`` s the last trial. ``sensitivities`` gives d(P)/d(attitude) of a trial
at its time step (the squeeze term included), the Jacobian a coupled slider integrator
needs.

Robust steps (issue 9, items 4 and 8): where the slider comes within ``gap_floor_m`` of the
disk (or touches it) the step is solved on the floored gap ``max(h, gap_floor_m)``
(:mod:`.gap_floor`; the contact pressure that carries the load there is the caller's,
:mod:`.interface_forces`); above the floor nothing changes. A step that cannot be taken
(its Newton solve does not converge, a singular Jacobian, a non-finite attitude or
pressure) raises :class:`FilmStepFailed` with the step, the attitude and the residual, so
a coupled integrator can cut the step and retry; no other exception and no silently
accepted non-converged step leaves ``trial``. ``info`` tells how the last trial was solved.

Bit-patterned media (issue 13; reference eq. 5.12): over a patterned disk
(``setup.disk_pattern``) the step solves the homogenized global problem
``div(A* grad P) - div(P Theta* Lambda) = sigma d(P H-bar)/dT`` -- the face coefficients
carry the homogenized a(h), t(h) of the moving disk (:mod:`..bpm.homogenization`) and the
storage the cell-mean gap H-bar (``FaceCoefficients.H_cv``). A zoned disk
(:class:`..bpm.zones.ZonedGap`) moves its zones under the slider with the disk: every
trial asks for the coefficients at its own time ``t_s + dt_s``, so the storage term sees
H-bar change under a fixed slider as a zone boundary passes. The gap floor is not
available there (:class:`.gap_floor.FlooredFaces` has no patterned faces): a patterned
trial at a gap <= 0 fails with :class:`FilmStepFailed`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hdd_sim_ros.core.airbearing.reynolds.equation import (LIMITER_STALL, FaceCoefficients, ReynoldsSetup, ReynoldsSolution, Storage, factor_solve, face_coefficients,
                       residual_and_jacobian, residual_theta_derivative, solve_reynolds, squeeze_storage)
from hdd_sim_ros.core.airbearing.reynolds.gap_floor import GAP_FLOOR_M, FlooredFaces

TAYLOR_LIMIT = 1e-4
"""A trial whose attitude moves the gap at the slider's ends by less than TAYLOR_LIMIT h_ref
from the last exactly evaluated attitude takes the face coefficients from their first-order
Taylor expansion there (relative error ~ TAYLOR_LIMIT^2): the later Newton trials of a
dynamic step, which halves the cost of the exact face integrals per step."""


CHORD_MAX_ITER = 8
CHORD_RATE = 0.3
"""Chord iterations (kept LU) stop and a fresh Newton solve takes over when an update is
not at least this factor smaller than the one before (or after CHORD_MAX_ITER)."""


class FilmStepFailed(ValueError):
    """A time step of the film could not be taken (issue 9, item 8): the Reynolds Newton
    solve did not converge, its Jacobian is singular, or the attitude or pressure is not
    finite. Nothing was committed; a coupled integrator catches this, cuts the step and
    retries from the committed state.

    Attributes: ``dt_s`` the step (s), ``theta`` the trial attitude (fh m, pitch rad,
    roll rad), ``residual`` the last residual norm (dimensionless; nan if none was formed),
    ``reason`` a short description. A ValueError, so existing ``except ValueError`` keep
    working.
    """

    def __init__(self, reason: str, dt_s: float, theta, residual: float = float("nan")):
        self.reason, self.dt_s, self.residual = str(reason), float(dt_s), float(residual)
        self.theta = tuple(float(v) for v in np.ravel(theta))
        super().__init__(f"film step of {self.dt_s:g} s to attitude {self.theta} failed: {self.reason} "
                         f"(residual {self.residual:.3g}); reduce the step")


@dataclass(frozen=True)
class TrialInfo:
    """How the last trial was solved: ``iterations`` of Newton or chord steps, ``fresh``
    (a new LU was factored), ``max_update`` (the last max|dP|), ``stalled`` (accepted at
    the limiter stall, :data:`LIMITER_STALL`), ``floored`` (the gap floor acted)."""

    iterations: int
    fresh: bool
    max_update: float
    stalled: bool
    floored: bool


def bdf2_coefficients(dt_s: float, dt_prev_s: float | None) -> tuple[float, float, float]:
    """(c0, c1, c2) of the variable-step BDF2 formula (module docstring); implicit Euler
    (1, 1, 0) when there is no previous step (``dt_prev_s`` None)."""
    if dt_prev_s is None:
        return 1.0, 1.0, 0.0
    r = dt_s / dt_prev_s
    return (1.0 + 2.0 * r) / (1.0 + r), 1.0 + r, r * r / (1.0 + r)


def _cv_gap_derivative(setup: ReynoldsSetup) -> np.ndarray:
    """(3, ny*nx) d(CV-average H)/d(fh, pitch, roll): the gap is linear in the attitude."""
    s, g = setup.sampling, setup.sampling.grid
    shape = (g.ny, g.nx)
    d_fh = np.ones(shape)
    d_pitch = np.broadcast_to(s.cv_ax.mean(axis=1)[None, :], shape)    # L - x
    d_roll = -np.broadcast_to(s.cv_ay.mean(axis=1)[:, None], shape)    # -(y - W/2)
    return np.stack([d_fh, d_pitch, d_roll]).reshape(3, -1) / setup.h_ref_m


@dataclass(frozen=True)
class _Level:
    """A committed time level: pressure P, CV gap H (both (n,)), and the step that led to it."""

    P: np.ndarray
    H: np.ndarray
    dt_s: float | None


@dataclass
class _Trial:
    """A trial step: to ``theta`` over ``dt_s``; its face coefficients, storage (BDF2
    leading coefficient ``c0``) and solution; ``fresh``: ``solution.lu`` is its own."""

    dt_s: float
    theta: tuple
    coeffs: FaceCoefficients
    storage: Storage
    c0: float
    solution: ReynoldsSolution
    fresh: bool
    dH: np.ndarray | None = None   # d H_cv / d theta of a floored trial (None: the linear gap's)


class TransientReynolds:
    """Pressure of a slider whose attitude moves in time, one step at a time.

    Parameters
    ----------
    setup : :class:`.reynolds.ReynoldsSetup` (grid, disk velocity, air, scheme)
    omega_rad_s : the time scale of T = omega t in sigma (the disk speed; any positive
        value gives the same pressures, it only scales T)
    theta0 : starting attitude (fh_m, pitch_rad, roll_rad)
    P0 : (ny*nx,) starting pressure p/p_a, e.g. the steady solution at ``theta0``; None
        solves the steady equation there
    tol : Newton tolerance on max|dP| of each step
    gap_floor_m : the floor of the gap the steps see (m, module docstring); None: no floor
        (a trial at a gap <= 0 fails); ignored over a patterned disk (module docstring)
    t0_s : the time of ``theta0`` (s; where a zoned disk's zones are at the start)
    """

    def __init__(self, setup: ReynoldsSetup, omega_rad_s: float, theta0, P0=None, tol: float = 1e-10,
                 gap_floor_m: float | None = GAP_FLOOR_M, t0_s: float = 0.0):
        if not omega_rad_s > 0:
            raise ValueError(f"omega_rad_s: must be > 0 (the time scale), got {omega_rad_s!r}")
        if not np.isfinite(t0_s):
            raise ValueError(f"t0_s: must be finite, got {t0_s!r}")
        self.setup = setup
        self.t_s = float(t0_s)   # the time of the committed level
        self._timed = bool(getattr(setup.disk_pattern, "position_dependent", False))
        self.omega = float(omega_rad_s)
        self.tol = float(tol)
        self._dH = _cv_gap_derivative(setup)
        theta0 = tuple(float(v) for v in theta0)
        self._lu = None   # the last LU of the pressure Jacobian (chord iterations, sensitivities)
        coeffs0 = face_coefficients(setup, *theta0, t_s=self.t_s)
        if P0 is None:
            sol = solve_reynolds(setup, coeffs0, tol=self.tol)
            if not sol.converged:
                raise ValueError(f"theta0: the steady Reynolds solve did not converge at {theta0}")
            P0 = sol.P   # its LU, without the storage diagonal, would not serve the steps
        P0 = np.array(P0, float).ravel()
        if P0.size != setup.pattern.n:
            raise ValueError(f"P0: size {P0.size}, need {setup.pattern.n} (= nx*ny)")
        self.theta = theta0
        self._levels = [_Level(P0, coeffs0.H_cv.ravel(), None)]   # newest last, at most two
        self._trial = None
        self._exact = None   # (theta, FaceCoefficients) of the last exact evaluation
        self.taylor_limit = TAYLOR_LIMIT
        patterned = setup.disk_pattern is not None
        self.floor = None if gap_floor_m is None or patterned else FlooredFaces(setup, gap_floor_m)
        self.info = None     # TrialInfo of the last trial

    @property
    def P(self) -> np.ndarray:
        """Committed pressure p/p_a (n,)."""
        return self._levels[-1].P

    def _storage(self, dt_s: float, H_new) -> tuple[Storage, float]:
        """BDF2 storage of a step of ``dt_s`` to the CV gaps ``H_new``, and its c0."""
        if not dt_s > 0:
            raise ValueError(f"dt_s: the time step must be > 0 s, got {dt_s!r}")
        last = self._levels[-1]
        prev = self._levels[-2] if len(self._levels) == 2 else None
        c0, c1, c2 = bdf2_coefficients(dt_s, last.dt_s if prev is not None else None)
        history = c1 * last.P * last.H
        if prev is not None:
            history = history - c2 * prev.P * prev.H
        return squeeze_storage(self.setup, H_new, history, dt_s, self.omega, c0), c0

    def trial(self, dt_s: float, theta) -> ReynoldsSolution:
        """Pressure at t + dt_s for the attitude ``theta`` there (history unchanged).

        Chord iterations with the last LU first (the Jacobian moves little from one small
        step to the next); Newton with a fresh LU when they converge slowly or not at all.
        On the floored gap where the gap is below ``gap_floor_m`` (module docstring).
        Raises :class:`FilmStepFailed` if the step cannot be taken.
        """
        if not dt_s > 0:
            raise ValueError(f"dt_s: the time step must be > 0 s, got {dt_s!r}")
        theta = tuple(float(v) for v in theta)
        previous, self._trial = self._trial, None   # a failed trial leaves nothing to commit
        if not np.all(np.isfinite(theta)):
            raise FilmStepFailed("the attitude is not finite", dt_s, theta)
        floored = self.floor is not None and self.floor.lowest_gap_m(theta) < self.floor.floor_m
        dH = None
        try:
            if floored:
                coeffs, dH = self.floor.coefficients(theta)
            else:
                coeffs = self._coefficients(theta, self.t_s + dt_s)
        except ValueError as exc:   # a gap <= 0 without a floor
            raise FilmStepFailed(str(exc), dt_s, theta) from None
        storage, c0 = self._storage(dt_s, coeffs.H_cv)
        start = previous.solution.P if previous is not None and previous.dt_s == dt_s else self.P
        stalled = False
        try:
            sol = self._chord(coeffs, start, storage)
            fresh = sol is None
            if fresh:
                sol = solve_reynolds(self.setup, coeffs, start, tol=self.tol, storage=storage)
                if not sol.converged and sol.max_update < LIMITER_STALL and np.all(np.isfinite(sol.P)):
                    # the "tvd" limiter switching between iterates stalls Newton a little above
                    # tol: the pressure is then good to that level (force error ~1e-5 relative)
                    sol = ReynoldsSolution(sol.P, sol.iterations, True, sol.max_update, sol.residual_norm, sol.lu)
                    stalled = True
        except (ValueError, RuntimeError, ArithmeticError, np.linalg.LinAlgError) as exc:
            raise FilmStepFailed(f"the Reynolds solve broke down ({exc})", dt_s, theta) from None
        if not sol.converged:
            raise FilmStepFailed(f"the Reynolds Newton solve did not converge in {sol.iterations} iterations "
                                 f"(max |dP| {sol.max_update:.3g})", dt_s, theta, sol.residual_norm)
        if not np.all(np.isfinite(sol.P)) or not np.all(sol.P > 0):
            raise FilmStepFailed("the pressure is not finite and positive", dt_s, theta, sol.residual_norm)
        if fresh:
            self._lu = sol.lu
        self._trial = _Trial(dt_s, theta, coeffs, storage, c0, sol, fresh, dH)
        self.info = TrialInfo(sol.iterations, fresh, sol.max_update, stalled, floored)
        return sol

    def _coefficients(self, theta, t_s: float) -> FaceCoefficients:
        """Face coefficients (with attitude derivatives) at ``theta`` (and, over a zoned
        disk, at time ``t_s``): exact, or the Taylor expansion about the last exact ones when
        ``theta`` is that close (TAYLOR_LIMIT; the CV gaps, linear in the attitude, are exact
        either way) -- at the same time for a zoned disk."""
        t_key = t_s if self._timed else None
        if (self._exact is not None and self._exact[1].dtheta is not None and self._exact[1].strips is None
                and self._exact[2] == t_key):
            theta0, c, _t = self._exact
            d = np.asarray(theta) - theta0
            g = self.setup.sampling.grid
            if (abs(d[0]) + abs(d[1]) * g.length_m + abs(d[2]) * g.width_m) < self.taylor_limit * self.setup.h_ref_m:
                dF, dG, dkd = c.dtheta
                H_cv = c.H_cv + (d @ self._dH).reshape(c.H_cv.shape)
                return FaceCoefficients(c.F + d @ dF, c.G + d @ dG, c.kd + d @ dkd, H_cv, c.strips, c.dtheta)
        c = face_coefficients(self.setup, *theta, derivatives=True, t_s=t_key)
        self._exact = (np.asarray(theta, float), c, t_key)
        return c

    def _chord(self, coeffs, P, storage) -> ReynoldsSolution | None:
        """Chord iterations P <- P - LU^-1 R(P) with the kept LU; None if there is none or
        they do not contract by CHORD_RATE per iteration."""
        if self._lu is None:
            return None
        previous = np.inf
        for it in range(1, CHORD_MAX_ITER + 1):
            R, _ = residual_and_jacobian(self.setup, coeffs, P, storage, jacobian=False)
            dP = -self._lu.solve(R)
            du = float(np.max(np.abs(dP)))
            if not np.isfinite(du) or du > CHORD_RATE * previous:
                return None
            P = P + dP
            if np.any(P <= 0.0):   # a stale LU sent the pressure negative: leave it to Newton
                return None
            if du < self.tol:
                return ReynoldsSolution(P, it, True, du, float(np.linalg.norm(R)), self._lu)
            previous = du
        return None

    def sensitivities(self, exact: bool = True) -> np.ndarray:
        """(n, 3) dP/d(fh, pitch, roll) of the last trial at its step (squeeze term included).

        ``exact=False`` uses the kept LU even if it was factored at an earlier trial (a
        quasi-Newton Jacobian, cheaper); ``exact=True`` refactors then."""
        if self._trial is None:
            raise RuntimeError("sensitivities: no trial step yet")
        tr = self._trial
        dR = residual_theta_derivative(self.setup, tr.coeffs, tr.solution.P)
        if dR is None:
            raise ValueError("sensitivities: not available for the 'exponential' scheme")
        # the storage a P, a = sigma A c0 H / dT, moves with H(theta)
        dH = self._dH if tr.dH is None else tr.dH
        dR = dR + (tr.storage.a / tr.coeffs.H_cv.ravel() * tr.solution.P)[:, None] * dH.T
        dR[self.setup.pattern.boundary] = 0.0
        if exact and not tr.fresh:
            R, Jm = residual_and_jacobian(self.setup, tr.coeffs, tr.solution.P, tr.storage)
            try:
                self._lu = factor_solve(Jm, R, "MMD_AT_PLUS_A", self.setup.pattern.ordering)[0]
            except ValueError as exc:
                raise FilmStepFailed(str(exc), tr.dt_s, tr.theta, float(np.linalg.norm(R))) from None
            tr.fresh = True
        out = -self._lu.solve(dR)
        if not np.all(np.isfinite(out)):
            raise FilmStepFailed("the pressure sensitivities are not finite (singular Jacobian)",
                                 tr.dt_s, tr.theta, tr.solution.residual_norm)
        return out

    def commit(self) -> None:
        """Accept the last trial as the new time level."""
        if self._trial is None:
            raise RuntimeError("commit: no trial step to commit")
        tr = self._trial
        self._levels = [self._levels[-1], _Level(tr.solution.P, tr.coeffs.H_cv.ravel(), tr.dt_s)]
        self.theta = tr.theta
        self.t_s += tr.dt_s
        self._trial = None

    def step(self, dt_s: float, theta) -> np.ndarray:
        """``trial`` then ``commit``: the pressure p/p_a (n,) at the new time."""
        sol = self.trial(dt_s, theta)
        self.commit()
        return sol.P


__all__ = ["TransientReynolds", "FilmStepFailed", "TrialInfo", "bdf2_coefficients", "GAP_FLOOR_M"]
