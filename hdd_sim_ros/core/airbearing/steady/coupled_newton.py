"""Coupled (pressure, attitude) Newton of the steady flying attitude (:mod:`.attitude`, step 2).

The unknowns are the nodal pressures P and the attitude theta = (fh, pitch, roll); the
equations the discrete Reynolds residual R(P, theta) = 0 (:mod:`.reynolds`) and the scaled
force/moment balance f(P, theta) = 0. Newton on both at once from a good start (a coarser
grid's solution): the bordered system [A B; C D] is eliminated with the Reynolds LU
(:class:`_Bordered`); the LU is kept for chord steps while they contract fast, and as the
preconditioner of GMRES for inexact Newton-Krylov steps on the current Jacobian
otherwise (a step costs ~10 LU solves instead of a new factorization: 2.5x less on the
femto at 193 x 193); a final level refactors once near the solution, for the last steps
and the stiffness. Steps are accepted by the natural monotonicity test (Deuflhard 2004).
:func:`_stiffness` gives the total derivative d(F, M)/d(theta) (Schur complement) at the
solution; :func:`sensitivities` the exact dR/dtheta
(:func:`.reynolds.residual_theta_derivative`) and the direct load derivatives. Split out of :mod:`.attitude` (size); the orchestration stays there.
"""
from __future__ import annotations

import logging
import math

import numpy as np
import scipy.sparse.linalg as spla

from hdd_sim_ros.core.airbearing.reynolds.equation import (LIMITER_STALL, face_coefficients, factor_solve,
                                                         residual_and_jacobian, residual_theta_derivative)
from hdd_sim_ros.core.airbearing.steady.balance import LevelProblem, LevelResult

log = logging.getLogger(__name__)

KRYLOV_RTOL = 1e-4
"""Smallest relative tolerance (forcing term) of the preconditioned GMRES of a Newton-Krylov
step (:func:`forcing`)."""
KRYLOV_ETA_MAX = 1e-2
"""Largest forcing term: the first Newton-Krylov steps, far from the solution."""
STALL_ALPHA = 0.05
"""Two fresh Newton steps in a row damped below this end the coupled Newton (stalled)."""
NEAR_REFRESH = 1e-3
"""A final level refreshes an LU formed farther away (first step >= this) once the
pressure update drops below this: the last steps and the stiffness then use an accurate LU."""
LIMITER_STEPS = 1
"""Fresh Newton steps in a row damped although the balance holds and their pressure update
is below LIMITER_STALL, after which the coupled Newton ends as converged to the tvd
limiter's stall (femto, graded 193 x 193 at 7200 rpm: each fresh step there was damped to
1/2 with contraction 1/2, the update halving from 2e-4 to 3e-6 in 16 fresh steps, then
stuck; the fallback attitude Newton took minutes, its Reynolds solves running to 60
iterations). FH at the first such step and after 16: 10.6333 nm both."""
STIFFNESS_REUSE = 1e-3
"""A converged level whose last fresh linearisation was this close (its Newton update's
max|dP|) reports that linearisation's total derivative as the stiffness instead of forming
it again at the solution: its entries then differ by <= 2e-4 relative (pico taper-flat and
femto, graded 129 and local 257 / 1), and the femto's local flight saves 0.08-0.11 s of
1.3 s. :data:`NEAR_REFRESH` makes a final level refresh its LU this close."""
STIFFNESS_REFINEMENT = 1e-5
"""The stiffness's iterative refinement (:func:`_stiffness`) stops when its correction to
dP/dtheta is below this relative to the largest entry: the stiffness then differs from
the 1e-7 one by 2e-8 relative (pico taper-flat, accurate preset, whose final mesh saves
two refinements of three 113k-unknown solves, ~0.3 s)."""
KRYLOV_MAXITER = 15
"""GMRES iterations (each one LU solve) before the LU is refreshed instead: an LU with its
sensitivities costs about 30 solves on 129..257 grids."""


def min_gap(setup, theta):
    """Smallest gap (m) on the nodes and the control-volume sub-points at attitude
    ``theta``, and its (x, y) in m (a local mesh: its cell centres and sub-points)."""
    local = getattr(setup, "local", None)
    if local is not None:
        return local.min_gap(theta)
    s, g = setup.sampling, setup.sampling.grid
    hn = s.node_gap_m(*theta)
    hc = s.cv_gap_m(*theta)
    kn, kc = int(np.argmin(hn)), int(np.argmin(hc))
    if hn.flat[kn] <= hc.flat[kc]:
        j, i = np.unravel_index(kn, hn.shape)
        return float(hn.flat[kn]), (float(g.x_m[i]), float(g.y_m[j]))
    j, a, i, b = np.unravel_index(kc, hc.shape)
    return float(hc.flat[kc]), (float(s.cv_x_m[i, b]), float(s.cv_y_m[j, a]))


def _theta_steps(theta, g, rel):
    """FD steps for (fh, pitch, roll): ``rel`` times fh, fh/L, fh/W (or the angle)."""
    return rel * np.array([theta[0], max(abs(theta[1]), theta[0] / g.length_m),
                           max(abs(theta[2]), theta[0] / g.width_m)])


def sensitivities(setup, bal, theta, P, nun, coeffs=None):
    """dR/dtheta (n, nun) and the direct load derivative d loads/dtheta at fixed P (3, nun).

    dR/dtheta exact (:func:`.reynolds.residual_theta_derivative`) when ``coeffs`` carry
    their attitude derivatives, else (exponential scheme) central differences of the
    residual; the loads' direct part (interface forces, shear) from the balance's
    ``direct_derivative(P, theta)`` where it has one and returns an array (3, 3), else by
    central differences.
    """
    steps = _theta_steps(theta, setup.sampling.grid, 1e-4)
    B = None if coeffs is None else residual_theta_derivative(setup, coeffs, P)
    if B is not None:
        B = B[:, :nun]
    else:
        B = np.zeros((setup.pattern.n, nun))
    Dd = np.zeros((3, nun))
    direct = getattr(bal, "direct_derivative", None)
    exact = direct(P, theta) if direct is not None else None
    need_direct = exact is None and (bal.forces is not None or (bal.shear and bal.thickness > 0))
    if exact is not None:
        Dd[:] = exact[:, :nun]
    for k in range(nun):
        tp, tm = theta.copy(), theta.copy()
        tp[k] += steps[k]
        tm[k] -= steps[k]
        if coeffs is None or coeffs.dtheta is None or coeffs.strips is not None:
            Rp, _ = residual_and_jacobian(setup, face_coefficients(setup, *tp), P, jacobian=False)
            Rm, _ = residual_and_jacobian(setup, face_coefficients(setup, *tm), P, jacobian=False)
            B[:, k] = (Rp - Rm) / (2 * steps[k])
        if need_direct:
            Dd[:, k] = (bal.loads(P, tp) - bal.loads(P, tm)) / (2 * steps[k])
    B[setup.pattern.boundary] = 0.0
    return B, Dd


class _Bordered:
    """Linearisation of the coupled system [R(P, theta) = 0; f(P, theta) = 0] at one point.

    Block elimination with the Reynolds LU (A = dR/dP, B = dR/dtheta, C = df/dP,
    Dd = df/dtheta)::

        X = A^-1 B,  S = Dd - C X  (the attitude Jacobian of the equilibrium, 3x3)
        y = A^-1 R,  S dtheta = -(f - C y),  dP = -(y + X dtheta)

    S times ``scale`` is the total derivative d(F, M_pitch, M_roll)/d(fh, pitch, roll)
    with the pressure following the attitude (the stiffness).
    """

    def __init__(self, setup, bal, theta, P, R, scale, nun):
        coeffs = face_coefficients(setup, *theta, derivatives=True)
        _R, A = residual_and_jacobian(setup, coeffs, P)
        self.lu, _dP = factor_solve(A, R, "MMD_AT_PLUS_A", setup.pattern.ordering)
        self.minus_y = _dP
        self.B, Dd = sensitivities(setup, bal, theta, P, nun, coeffs)
        self.X = self.lu.solve(self.B)
        w = pressure_weights(bal, P, theta)
        self.C = w[:nun] / scale[:nun, None]
        self.D = Dd[:nun] / scale[:nun, None]
        self.S = self.D - self.C @ self.X
        self.total = total_derivative(Dd, w, self.X)   # d(F, M)/d theta here, unscaled (the stiffness)

    def stiffness(self):
        """(3, 3) d(F, M_pitch, M_roll)/d(fh, pitch, roll) at this linearisation's point."""
        return self.total.copy()

    def step(self, R, f, minus_y=None):
        """Newton (or chord) step (dP, dtheta[:nun]) for residuals R, f (scaled)."""
        y = -minus_y if minus_y is not None else self.lu.solve(R)
        dth = np.linalg.solve(self.S, -(f - self.C @ y))
        return -(y + self.X @ dth), dth

    def krylov_step(self, A, R, f, guess, wth, rtol=KRYLOV_RTOL, maxiter=KRYLOV_MAXITER):
        """Inexact Newton step at a new point: GMRES on [A B; C D] (dP, dtheta) = -(R, f),
        ``A`` the Reynolds Jacobian there, B and D kept from this linearisation (the
        attitude moves little once the pressure is close), left-preconditioned by this
        linearisation's solve and started from ``guess`` (its chord step). Unknowns
        scaled by (1, ``wth``) so that both blocks are O(1). Returns (dP, dtheta,
        GMRES iterations) or None if GMRES did not reach ``rtol`` in ``maxiter``."""
        n = A.shape[0]

        def unpack(z):
            return z[:n], z[n:] / wth

        def precond(dP, dth):   # J_this^-1 applied to J_new (dP, dth), scaled
            a, b = self.step(A @ dP + self.B @ dth, self.C @ dP + self.D @ dth)
            return np.concatenate([-a, -b * wth])

        K = spla.LinearOperator((n + wth.size,) * 2, matvec=lambda z: precond(*unpack(z)),
                                dtype=float)
        rhs = np.concatenate([guess[0], guess[1] * wth])
        count = [0]
        z, info = spla.gmres(K, rhs, x0=rhs.copy(), rtol=rtol, atol=0.0, restart=maxiter,
                             maxiter=1, callback=lambda _r: count.__setitem__(0, count[0] + 1),
                             callback_type="pr_norm")
        if info != 0:
            return None
        dP, dth = unpack(z)
        return dP, dth, count[0]


def fly_coupled(problem: LevelProblem, theta, P, tol_p=1e-8, stiffness=True) -> LevelResult:
    """Newton on all unknowns (P, theta) at once from a good start (a coarser grid's
    solution or a warm start): the bordered system of :class:`_Bordered`, its LU kept
    (chord steps) while the steps contract by a factor < 1/4, Newton-Krylov steps
    preconditioned by it otherwise, refreshed when GMRES stalls or near the solution.
    Globalised by the natural monotonicity test (Deuflhard): a step is accepted if the
    next chord correction is smaller than the step. Returns theta, P, iterations,
    converged, message, stiffness (3, 3) (None unless ``stiffness``) as a :class:`LevelResult`."""
    setup, bal, target, scale, nun = problem.setup, problem.balance, problem.target, problem.scale, problem.nun
    tol, max_iter = problem.tol, problem.max_iter
    g = setup.sampling.grid
    pat = setup.pattern
    wth = 1.0 / np.array([theta[0], theta[0] / g.length_m, theta[0] / g.width_m])[:nun]
    theta = np.array(theta, float)
    P = np.array(P, float)
    P[pat.boundary] = 1.0

    def residuals(th, Pv):
        R, _ = residual_and_jacobian(setup, face_coefficients(setup, *th), Pv, jacobian=False)
        return R, (bal.loads(Pv, th) - target)[:nun] / scale[:nun]

    def size(dP, dth):
        return max(float(np.max(np.abs(dP))), float(np.max(np.abs(dth * wth))))

    try:
        R, f = residuals(theta, P)
    except ValueError as exc:
        return LevelResult(theta, P, 0, False, f"attitude invalid: {exc}")
    def linearise(th, Pv, Rv, fv):
        """A fresh LU at (th, Pv), its Newton step and that step's largest pressure update."""
        new = _Bordered(setup, bal, th, Pv, Rv, scale, nun)
        step_p, step_th = new.step(Rv, fv, new.minus_y)
        return new, step_p, step_th, float(np.max(np.abs(step_p)))

    lin, dP, dth, lin_du = linearise(theta, P, R, f)
    last = "fresh"   # how the current step was made: "fresh" LU, "chord" or "krylov"
    stalls = limiter = 0
    tvd = getattr(setup, "scheme", None) == "tvd"
    for it in range(1, max_iter + 1):
        if np.all(np.abs(f) < tol) and np.max(np.abs(dP)) < tol_p:
            P = P + dP
            Jac = None
            if stiffness:   # the fresh LU's own where it was formed this close
                Jac = lin.stiffness() if lin_du < STIFFNESS_REUSE else _stiffness(setup, bal, theta, P, lin.lu, nun)
            return LevelResult(theta, P, it - 1, True, "converged", Jac)
        # step limits: fh in [0.5, 2] x fh, no pressure drops by more than 80 %
        dnorm = size(dP, dth)
        lim = 1.0
        if dth[0] < -0.5 * theta[0]:
            lim = -0.5 * theta[0] / dth[0]
        if dth[0] > theta[0]:
            lim = min(lim, theta[0] / dth[0])
        neg = dP < -0.8 * P
        if np.any(neg):
            lim = min(lim, float(np.min(-0.8 * P[neg] / dP[neg])))
        alpha = lim
        accepted = False
        for _ in range(10):
            tn = theta.copy()
            tn[:nun] += alpha * dth
            Pn = P + alpha * dP
            try:
                if min_gap(setup, tn)[0] <= 0:
                    raise ValueError("gap <= 0")
                Rn, fn = residuals(tn, Pn)
            except ValueError:
                alpha *= 0.5
                continue
            dPn, dthn = lin.step(Rn, fn)
            contraction = size(dPn, dthn) / dnorm
            if contraction <= 1.0 - 0.25 * alpha or size(dPn, dthn) < tol_p:
                accepted = True
                break
            if last != "fresh":
                break
            alpha *= 0.5
        if not accepted:
            if last == "fresh":
                return LevelResult(theta, P, it, False, "coupled Newton: no step passed the monotonicity test")
            lin, dP, dth, lin_du = linearise(theta, P, R, f)
            last = "fresh"
            continue
        theta, P, R, f = tn, Pn, Rn, fn
        # balanced, and fresh Newton steps below LIMITER_STALL damped again and again: the
        # tvd limiter's kink (its slopes switching between iterates), not a bad start;
        # the pressure is good to that level (as the transient film accepts it)
        limiter = limiter + 1 if (tvd and last == "fresh" and alpha < 1.0 and lin_du < LIMITER_STALL
                                  and np.all(np.abs(f) < tol)) else 0
        if limiter >= LIMITER_STEPS:
            Jac = _stiffness(setup, bal, theta, P, lin.lu, nun) if stiffness else None
            return LevelResult(theta, P, it, True, limiter_stall_message(lin_du), Jac)
        # a fresh Newton step cut to a sliver, twice running: the start is too far for
        # the coupled linearisation (the caller has better remedies than crawling on)
        stalls = stalls + 1 if last == "fresh" and alpha < STALL_ALPHA else 0
        if stalls >= 2:
            return LevelResult(theta, P, it, False,
                               f"coupled Newton: stalled (fresh steps damped below {STALL_ALPHA:g})")
        log.debug("coupled it %d (alpha %.2f, contraction %.2e, fresh %s): fh %.4e pitch %.4e "
                  "roll %.4e |f| %.2e |dP| %.2e", it, alpha, contraction, last == "fresh", *theta,
                  np.linalg.norm(f), np.max(np.abs(dPn)))
        # the chord step while the kept LU is near (its steps contract fast); a fresh LU
        # close to the solution (final convergence, and the stiffness, on an accurate
        # LU); otherwise a Newton-Krylov step on the Jacobian here, preconditioned by
        # the kept LU (a fresh LU if GMRES does not converge)
        du = float(np.max(np.abs(dPn)))
        chord_ok = du < tol_p or (last in ("fresh", "chord") and contraction <= 0.25 and
                                  math.log(tol_p / du) >= 6.0 * math.log(max(contraction, 1e-300)))
        dP, dth, last = dPn, dthn, "chord"
        if not chord_ok:
            nk = None
            if not (stiffness and du < NEAR_REFRESH <= lin_du):
                _R, A = residual_and_jacobian(setup, face_coefficients(setup, *theta), P)
                nk = lin.krylov_step(A, R, f, (dPn, dthn), wth, rtol=forcing(contraction))
            if nk is not None:
                dP, dth, kit = nk
                last = "krylov"
                log.debug("Newton-Krylov step: %d GMRES iterations", kit)
            else:
                lin, dP, dth, lin_du = linearise(theta, P, R, f)
                last = "fresh"
    return LevelResult(theta, P, max_iter, False, f"coupled Newton: no convergence in {max_iter} iterations")


def forcing(contraction):
    """Relative GMRES tolerance of the next Newton-Krylov step: Eisenstat and Walker's
    choice 2 (SIAM J. Sci. Comput. 17, 1996: eta = 0.9 (|F_k| / |F_k-1|)^2) with the ratio
    of successive steps (``contraction``) for the residual ratio, clipped to
    [:data:`KRYLOV_RTOL`, :data:`KRYLOV_ETA_MAX`] (the upper clip is kept <= 0.1, below
    which their safeguard against a sudden drop never acts): loose far from the solution, where a tight solve
    buys nothing (femto, local 257 / 1: 43 GMRES iterations in 4 steps at 1e-4 throughout,
    25 with this, same FH), tight near it."""
    return float(min(KRYLOV_ETA_MAX, max(KRYLOV_RTOL, 0.9 * contraction ** 2)))


def _stiffness(setup, bal, theta, P, lu, nun):
    """(3, 3) total derivative d(F, M_pitch, M_roll)/d(fh, pitch, roll) at (theta, P):
    dP/dtheta = -A^-1 dR/dtheta (:func:`sensitivities`), solved with ``lu`` (an LU of A
    at this point or a nearby one: iterative refinement)."""
    coeffs = face_coefficients(setup, *theta, derivatives=True)
    _R, A = residual_and_jacobian(setup, coeffs, P)
    B, Dd = sensitivities(setup, bal, theta, P, nun, coeffs)
    X = lu.solve(B)
    for k in range(12):  # noqa: B007 (k counts the steps, logged after the loop)
        dX = lu.solve(B - A @ X)
        X += dX
        if np.max(np.abs(dX)) <= STIFFNESS_REFINEMENT * np.max(np.abs(X)):
            break
    else:  # the LU is from too far away: factor A here
        X = factor_solve(A, np.zeros(A.shape[0]), "MMD_AT_PLUS_A", setup.pattern.ordering)[0].solve(B)
    log.debug("stiffness: %d refinement steps", k + 1)
    return total_derivative(Dd, pressure_weights(bal, P, theta), X)


def total_derivative(Dd, w, X):
    """(3, 3) total derivative d(F, M_pitch, M_roll)/d(fh, pitch, roll) with the pressure
    following the attitude: the direct part ``Dd`` (3, nun) less the pressure weights ``w``
    (3, n) times dP/dtheta = -``X`` (n, nun); zero columns for the attitude components
    held fixed (nun < 3)."""
    Jac = np.zeros((3, 3))
    Jac[:, :X.shape[1]] = Dd - w @ X
    return Jac


def limiter_stall_message(update) -> str:
    """The ``message`` of a level that ended at the tvd limiter's stall."""
    return (f"converged to the tvd limiter's stall (last pressure update {update:.1e} < {LIMITER_STALL:g}: "
            "the limiter's kink stops Newton above the Reynolds tolerance)")


def pressure_weights(bal, P, theta):
    """(3, n) d loads/dP of ``bal``: its ``pressure_weights`` (the pressure and the shear
    moment) where it has them, else the pressure's ``wP``."""
    weights = getattr(bal, "pressure_weights", None)
    return bal.wP if weights is None else weights(P, theta)
