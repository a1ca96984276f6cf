"""Dimple and limiter contact of the head gimbal assembly (dissertation section 2.2.5).

The load beam presses on the flexure tongue (and so on the slider) through the dimple, a
compression-only contact carrying the gram load ``F0`` at equilibrium; the limiters (tabs
of the flexure hooked behind the load beam, static clearance ``g0``) stop the tongue when
it separates from the dimple by more than ``g0`` (Hughes et al. [44]: unilateral contacts
solved exactly within the implicit step).

Model
-----
The pair is two z DOFs of the assembled model: ``lb`` (load beam at the dimple) and ``sl``
(the slider; the tongue sits at the slider's xy and is rigidly attached, so its ``uz`` is
the slider's). ``delta = u_lb - u_sl`` is the change of dimple compression from
equilibrium (+z points from the head toward the disk, the load beam is on the far side of
the slider, so the load beam moving toward the disk compresses the dimple). The dimple
spring is **not** in K (the HAA is built without it, ``build_haa(..., dimple_contact=True)``);
the contact carries it::

    N = max(0, F0 + k_d delta)                 dimple force (compression, N)
    s = -delta - F0 / k_d                      separation of tongue and dimple (m, > 0 open)
    L >= 0,  g0 - s + L / k_L >= 0,  L (g0 - s + L / k_L) = 0     limiter (k_L = inf: rigid)

Forces on the structure: ``(N - F0 - L) e`` with ``e = e_sl - e_lb`` (the dimple pushes the
slider toward the disk and the load beam away, the limiter the opposite way). The constant
``-F0 e`` (air-bearing preload on the slider, preformed hinge on the load beam) is an
ordinary load; with ``N = F0 + k_d delta`` (closed, limiter idle) the sum is the linear
dimple spring of the always-closed model, so a run whose dimple never opens follows the
linear model (its stiff dimple mode, ~200 kHz, is damped by the step-local treatment).

One step (the ramp's scheme, :mod:`hdd_sim_ros.core.contact.ramp`)
--------------------------------------------------------
1. free trial step with the base load and ``-F0 e``: ``delta_free``;
2. relative one-step compliance ``c = G_ll - G_ls - G_sl + G_ss`` (doubled for impulsive
   loads), so ``delta = delta_free - c (N - L)``;
3. the 2x2 linear complementarity problem in ``z = (N, L) >= 0``::

       w = q + A z >= 0, z.w = 0,
       q = (-(F0 / k_d + delta_free), g0 + F0 / k_d + delta_free),
       A = [[1 / k_d + c, -c], [-c, c + 1 / k_L]]

   (symmetric positive definite: unique solution), solved exactly by enumerating the
   active sets (:func:`solve_lcp`);
4. re-step with ``(N - L) e`` as the impulsive load (``impulsive=True``, default) or as an
   ordinary load at ``t_{n+1}``.

Energy: with the impulsive load the work of the contact over a step is
``(u_{n+1} - u_n).f_{n+1}``, a backward-Euler evaluation of the convex contact potential
``(F0 + k_d delta)_+^2 / (2 k_d) + k_L (s - g0)_+^2 / 2``, so contact never creates
energy (:func:`contact_energy` gives the potential; test/test_hga_contact.py checks it).
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from hdd_sim_ros.core.integrate.newmark import NewmarkSolver, State
from hdd_sim_ros.units import ns_to_s

__all__ = ["DimpleParams", "DimpleStep", "DimpleContact", "solve_lcp", "contact_energy"]


@dataclass(frozen=True)
class DimpleParams:
    """Dimple and limiter contact (SI).

    preload_n : gram load F0 carried by the dimple at equilibrium (N, >= 0)
    stiffness_n_m : dimple contact stiffness k_d (N/m, > 0)
    limiter_gap_m : limiter clearance g0 (m, >= 0; ``inf``: no limiter)
    limiter_stiffness_n_m : limiter contact stiffness k_L (N/m, > 0; ``inf``: rigid)
    impulsive : contact force as a step-local (impulse) load (energy-consistent) or as an
        ordinary load at t_{n+1} (the reference scheme of the ramp)
    """

    preload_n: float
    stiffness_n_m: float
    limiter_gap_m: float = math.inf
    limiter_stiffness_n_m: float = math.inf
    impulsive: bool = True

    def __post_init__(self):
        checks = (("preload_n", self.preload_n >= 0 and math.isfinite(self.preload_n), "a finite force >= 0"),
                  ("stiffness_n_m", self.stiffness_n_m > 0 and math.isfinite(self.stiffness_n_m), "finite and > 0"),
                  ("limiter_gap_m", self.limiter_gap_m >= 0, ">= 0 (inf: no limiter)"),
                  ("limiter_stiffness_n_m", self.limiter_stiffness_n_m > 0, "> 0 (inf: rigid)"))
        for name, ok, what in checks:
            if not ok:
                raise ValueError(f"DimpleParams.{name} must be {what}, got {getattr(self, name)!r}")

    @property
    def preload_compression_m(self) -> float:
        """F0 / k_d: the dimple's compression at equilibrium (m)."""
        return self.preload_n / self.stiffness_n_m


def solve_lcp(A: np.ndarray, q: np.ndarray, tol: float = 1e-12) -> np.ndarray:
    """z >= 0 with w = q + A z >= 0, z.w = 0, by enumerating the active sets.

    A : (m, m) P-matrix (unique solution), m small (2^m linear solves); q : (m,).
    Returns z (m,). ValueError if no active set fits (A not a P-matrix).
    """
    A = np.asarray(A, float)
    q = np.asarray(q, float)
    m = q.size
    scale = tol * max(1.0, float(np.abs(q).max(initial=0.0)))
    for k in range(m + 1):
        for active in itertools.combinations(range(m), k):
            z = np.zeros(m)
            if active:
                idx = list(active)
                z[idx] = np.linalg.solve(A[np.ix_(idx, idx)], -q[idx])
            w = q + A @ z
            if (z >= -scale).all() and (w >= -scale).all():
                return z
    raise ValueError("solve_lcp: no complementary solution (the matrix is not a P-matrix)")


def contact_energy(p: DimpleParams, delta_m: float) -> float:
    """Contact potential (J) relative to the linear model's equilibrium at ``delta_m``.

    ``(F0 + k_d delta)_+^2 / (2 k_d) - F0 delta + k_L (s - g0)_+^2 / 2`` (the ``-F0 delta``
    is the potential of the constant preload pair ``-F0 e``; a rigid limiter has none).
    """
    kd, F0 = p.stiffness_n_m, p.preload_n
    energy = max(0.0, F0 + kd * delta_m) ** 2 / (2 * kd) - F0 * delta_m
    s = -delta_m - p.preload_compression_m
    if math.isfinite(p.limiter_stiffness_n_m) and s > p.limiter_gap_m:
        energy += 0.5 * p.limiter_stiffness_n_m * (s - p.limiter_gap_m) ** 2
    return energy


@dataclass(frozen=True)
class DimpleStep:
    """Outcome of one contact step.

    state : State at t_{n+1}
    dimple_force_n : N (compression, >= 0; 0 = open)
    limiter_force_n : L (>= 0; > 0 = engaged)
    separation_m : tongue-dimple separation s (m, > 0 when open; <= g0 unless k_L finite)
    delta_m : dimple compression change from equilibrium (m)
    """

    state: State
    dimple_force_n: float
    limiter_force_n: float
    separation_m: float
    delta_m: float

    @property
    def open(self) -> bool:
        return self.dimple_force_n <= 0.0

    @property
    def limiter_engaged(self) -> bool:
        return self.limiter_force_n > 0.0


class DimpleContact:
    """Dimple + limiter contact between DOFs ``lb`` and ``sl`` (see module docstring)."""

    def __init__(self, params: DimpleParams, lb_dof: int, slider_dof: int, n: int):
        if not isinstance(params, DimpleParams):
            raise ValueError(f"params must be a DimpleParams, got {type(params).__name__}")
        lb_dof, slider_dof = int(lb_dof), int(slider_dof)
        if lb_dof == slider_dof or not (0 <= lb_dof < n and 0 <= slider_dof < n):
            raise ValueError(f"dimple DOFs ({lb_dof}, {slider_dof}) must be two distinct DOFs of 0..{n - 1}")
        self.params = params
        self.dofs = [lb_dof, slider_dof]
        self.e = np.zeros(n)
        self.e[slider_dof], self.e[lb_dof] = 1.0, -1.0
        self.background = -params.preload_n * self.e   # the preload pair, an ordinary load

    def delta(self, u: np.ndarray) -> float:
        """Dimple compression change ``u_lb - u_sl`` (m)."""
        return float(u[self.dofs[0]] - u[self.dofs[1]])

    def relative_compliance(self, solver: NewmarkSolver, dt_ns: int, t_s: float | None = None) -> float:
        """``c = G_ll - G_ls - G_sl + G_ss`` (m/N; doubled for impulsive loads)."""
        G = solver.compliance(dt_ns, self.dofs, t_s=t_s, impulsive=self.params.impulsive)
        return float(G[0, 0] - G[0, 1] - G[1, 0] + G[1, 1])

    def forces(self, delta_free_m: float, c_m_n: float) -> tuple:
        """(N, L) from the free compression change and the relative compliance (the LCP)."""
        p = self.params
        d0 = p.preload_compression_m
        if not math.isfinite(p.limiter_gap_m):
            return max(0.0, (d0 + delta_free_m) / (1.0 / p.stiffness_n_m + c_m_n)), 0.0
        inv_kl = 0.0 if math.isinf(p.limiter_stiffness_n_m) else 1.0 / p.limiter_stiffness_n_m
        A = np.array([[1.0 / p.stiffness_n_m + c_m_n, -c_m_n], [-c_m_n, c_m_n + inv_kl]])
        q = np.array([-(d0 + delta_free_m), p.limiter_gap_m + d0 + delta_free_m])
        # scale to O(1) (forces ~ mN, compliances ~ um/N)
        z = solve_lcp(A * p.stiffness_n_m, q * p.stiffness_n_m / max(p.preload_n, 1e-3))
        N, L = np.maximum(z, 0.0) * max(p.preload_n, 1e-3)
        return float(N), float(L)

    def step(self, solver: NewmarkSolver, state: State, dt_ns: int, F_next, F_impulsive=None) -> DimpleStep:
        """One step with the contact solved exactly (free trial, LCP, re-step)."""
        F = np.asarray(F_next, float) + self.background
        free = solver.step(state, dt_ns, F, F_impulsive=F_impulsive)
        t_s = ns_to_s(state.t_ns + int(dt_ns))
        c = self.relative_compliance(solver, dt_ns, t_s if solver.varying_dofs.size else None)
        N, L = self.forces(self.delta(free.u), c)
        f = (N - L) * self.e
        if self.params.impulsive:
            imp = f if F_impulsive is None else np.asarray(F_impulsive, float) + f
            new = solver.step(state, dt_ns, F, F_impulsive=imp) if (N or L) else free
        else:
            new = solver.step(state, dt_ns, F + f, F_impulsive=F_impulsive) if (N or L) else free
        d = self.delta(new.u)
        return DimpleStep(new, N, L, -d - self.params.preload_compression_m, d)
