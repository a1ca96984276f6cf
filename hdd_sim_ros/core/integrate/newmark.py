"""Newmark-beta time integration with equality constraints and time-varying blocks.

The structural equations of motion (dissertation eq. 2.49) are

    M u'' + C(t) u' + K(t) u + Q^T lam = F(t),      Q u = g,

integrated with the Newmark-beta family (dissertation section 2.4, eqs. 2.50-2.56):

* predictors (eq. 2.52)::

      u~ = u_n + dt v_n + (1 - 2 beta) dt^2 / 2 a_n
      v~ = v_n + (1 - gamma) dt a_n

* effective matrix and right-hand side (eqs. 2.55a, 2.55b)::

      A = M + gamma dt C_{n+1} + beta dt^2 K_{n+1}
      X = F_{n+1} - C_{n+1} v~ - K_{n+1} u~

* solve ``A a_{n+1} = X`` (unconstrained) or the saddle-point system of eq. 2.54
  (equivalently eq. 4.5), then correct (eq. 2.51)::

      u_{n+1} = u~ + beta dt^2 a_{n+1},   v_{n+1} = v~ + gamma dt a_{n+1}.

Sign and coordinate convention
------------------------------
All structural DOFs handled in this package are transverse displacements along z,
measured relative to the drive's base (base-excitation formulation).  The load is
``F = -M r a(t) + F_ext`` where ``r`` is the shock influence vector (1 on every
z-translation DOF, 0 on rotations) and ``a(t)`` the base acceleration along +z.
+z points from the head toward the disk surface it flies over, so a positive base
acceleration (a "positive shock", dissertation section 3.2) makes the disk move
toward the slider (the disk displacement decreases).  Use
:func:`base_excitation_force` (or precompute ``Mr = M @ r`` once and use
``-Mr * a`` in the time loop) to build the shock load.

Constraint forces follow eq. 2.49: ``Q^T lam`` is on the left-hand side, so the
force the constraint exerts on the structure is ``-Q^T lam``.

Time-varying couplings
----------------------
The fluid-dynamic-bearing and ball-bearing couplings (dissertation eqs. 2.48, 2.57)
add small time-dependent blocks to C and K on a few DOFs, so that
``A(t) = A0 + P B(t) P^T`` with the constant ``A0 = M + gamma dt C + beta dt^2 K``
and ``B = gamma dt C_blk(t) + beta dt^2 K_blk(t)`` on the m coupled DOFs.  ``A0``
is never refactored per step; the blocks enter exactly through one of the methods
of :mod:`hdd_sim_ros.core.integrate.block_factor` (``varying_method``):

* ``"block"`` -- the block factorization of eq. 2.58 (Fig. 2.15): the constant
  block A11 of the DOFs without bearing terms factored once, the dense (m, m)
  Schur complement ``S(t) = A22(t) - A21 A11^-1 A12`` factored per step;
* ``"woodbury"`` -- ``A0`` factored once and the blocks applied by the Woodbury
  identity ``(A0 + P B P^T)^-1 = A0^-1 - Z (I + B S)^-1 B P^T A0^-1``,
  ``Z = A0^-1 P``, ``S = P^T Z``.

Both cost one sparse solve with the constant factor, O(n m) dense work and one
(m, m) dense solve per step, stay valid when ``B`` is singular (rank-deficient
bearing couplings, or a zero block) and allow an unsymmetric ``A0`` (gyroscopic
damping).  They agree to round-off.

Impulsive loads
---------------
``step(..., F_impulsive=f)`` applies a step-local load whose whole impulse
``dt f`` acts in the current step and is not stored in ``a_{n+1}`` (details in
:class:`NewmarkSolver`).  The ramp contact uses it to keep contact from
injecting energy (:mod:`hdd_sim_ros.core.contact.ramp`).

Time is an integer number of nanoseconds (``t_ns``, ``dt_ns``) everywhere it is
state; it is converted to seconds only where a formula needs it.
"""
from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass
from typing import Callable, Sequence, Tuple

import numpy as np
import scipy.sparse as sp

from hdd_sim_ros.core.integrate.block_factor import DENSE_LIMIT, VARYING_METHODS, LUFactor, auto_varying_method
from hdd_sim_ros.units import ns_to_s

__all__ = [
    "NewmarkParams",
    "State",
    "TimeVaryingBlock",
    "NewmarkSolver",
    "base_excitation_force",
]


def _as_int_ns(value, field: str) -> int:
    """Return ``value`` as a Python int (integer nanoseconds) or raise ValueError."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ValueError(
            f"{field} must be an integer number of nanoseconds, got {value!r}; "
            "convert seconds with hdd_sim_ros.units.s_to_ns"
        )
    return int(value)


def _readonly_vector(value, field: str, n: int | None = None) -> np.ndarray:
    arr = np.array(value, dtype=float, copy=True)
    if arr.ndim != 1:
        raise ValueError(f"{field} must be a 1-D array, got shape {arr.shape}")
    if n is not None and arr.shape[0] != n:
        raise ValueError(f"{field} must have length {n} (one entry per DOF), got {arr.shape[0]}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{field} contains non-finite values; check the inputs for NaN/inf")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class NewmarkParams:
    """Newmark-beta parameters (dissertation eq. 2.53: 0 <= beta <= 1/2, 0 < gamma <= 1).

    The default ``beta = 1/4, gamma = 1/2`` is the average-acceleration
    (trapezoidal) rule: unconditionally stable, second-order accurate and energy
    conserving for linear undamped systems (Hughes, The Finite Element Method, 2000,
    ch. 9).  ``beta = 0`` (explicit) is accepted for unconstrained steps only.
    """

    beta: float = 0.25
    gamma: float = 0.5

    def __post_init__(self):
        for name in ("beta", "gamma"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
                raise ValueError(f"NewmarkParams.{name} must be a real number, got {value!r}")
            if not np.isfinite(value):
                raise ValueError(f"NewmarkParams.{name} must be finite, got {value!r}")
        if not 0.0 <= self.beta <= 0.5:
            raise ValueError(
                f"NewmarkParams.beta = {self.beta} is outside 0 <= beta <= 1/2 (dissertation eq. 2.53); "
                "use beta = 0.25 for the average-acceleration rule"
            )
        if not 0.0 < self.gamma <= 1.0:
            raise ValueError(
                f"NewmarkParams.gamma = {self.gamma} is outside 0 < gamma <= 1 (dissertation eq. 2.53); "
                "use gamma = 0.5 for second-order accuracy"
            )
        object.__setattr__(self, "beta", float(self.beta))
        object.__setattr__(self, "gamma", float(self.gamma))


@dataclass(frozen=True)
class State:
    """Structural state at one instant.

    Attributes
    ----------
    t_ns : int
        Time in integer nanoseconds.
    u, v, a : ndarray, shape (n,)
        Displacement (m), velocity (m/s) and acceleration (m/s^2) relative to the
        base.  Stored as read-only copies.
    """

    t_ns: int
    u: np.ndarray
    v: np.ndarray
    a: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "t_ns", _as_int_ns(self.t_ns, "State.t_ns"))
        u = _readonly_vector(self.u, "State.u")
        n = u.shape[0]
        object.__setattr__(self, "u", u)
        object.__setattr__(self, "v", _readonly_vector(self.v, "State.v", n))
        object.__setattr__(self, "a", _readonly_vector(self.a, "State.a", n))

    @property
    def t_s(self) -> float:
        """Time in seconds (derived; the integer ``t_ns`` is authoritative)."""
        return ns_to_s(self.t_ns)

    @classmethod
    def _trusted(cls, t_ns: int, u: np.ndarray, v: np.ndarray, a: np.ndarray) -> "State":
        """Build from freshly computed float arrays without re-validation (solver internal)."""
        obj = object.__new__(cls)
        for name, arr in (("u", u), ("v", v), ("a", a)):
            arr.setflags(write=False)
            object.__setattr__(obj, name, arr)
        object.__setattr__(obj, "t_ns", t_ns)
        return obj


@dataclass(frozen=True)
class TimeVaryingBlock:
    """A time-dependent damping/stiffness block on a few DOFs (dissertation eqs. 2.48, 2.57).

    Attributes
    ----------
    dofs : ndarray of int, shape (m,)
        Global DOF indices the block couples (unique).
    coefficients : callable
        ``coefficients(t_s) -> (C_blk, K_blk)``, each an array of shape (m, m) in
        N s/m and N/m, added to C and K at ``dofs`` at time ``t_s`` (seconds).
        Either may be singular or zero.
    """

    dofs: np.ndarray
    coefficients: Callable[[float], Tuple[np.ndarray, np.ndarray]]

    def __post_init__(self):
        dofs = np.array(self.dofs, copy=True)
        if dofs.ndim != 1 or dofs.size == 0 or not np.issubdtype(dofs.dtype, np.integer):
            raise ValueError(
                f"TimeVaryingBlock.dofs must be a non-empty 1-D integer index array, got {self.dofs!r}"
            )
        if np.unique(dofs).size != dofs.size:
            raise ValueError(f"TimeVaryingBlock.dofs must be unique, got {dofs.tolist()}")
        dofs = dofs.astype(np.intp)
        dofs.setflags(write=False)
        object.__setattr__(self, "dofs", dofs)
        if not callable(self.coefficients):
            raise ValueError("TimeVaryingBlock.coefficients must be a callable t_s -> (C_blk, K_blk)")

    def evaluate(self, t_s: float) -> Tuple[np.ndarray, np.ndarray]:
        """Return validated ``(C_blk, K_blk)`` at ``t_s`` (each (m, m) float arrays)."""
        m = self.dofs.size
        out = self.coefficients(t_s)
        try:
            c_blk, k_blk = out
        except (TypeError, ValueError):
            raise ValueError(
                "TimeVaryingBlock.coefficients must return a pair (C_blk, K_blk); "
                f"got {type(out).__name__}"
            ) from None
        result = []
        for name, blk in (("C_blk", c_blk), ("K_blk", k_blk)):
            arr = np.asarray(blk, dtype=float)
            if arr.shape != (m, m):
                raise ValueError(
                    f"TimeVaryingBlock {name} at t = {t_s} s has shape {arr.shape}, expected ({m}, {m}) "
                    "to match dofs"
                )
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"TimeVaryingBlock {name} at t = {t_s} s contains non-finite values")
            result.append(arr)
        return result[0], result[1]


def base_excitation_force(M, r, accel_m_s2: float) -> np.ndarray:
    """Shock load of the base-excitation formulation, ``F = -M r a`` (N, shape (n,)).

    Parameters
    ----------
    M : sparse or dense (n, n)
        Mass matrix (kg).
    r : array_like, shape (n,)
        Shock influence vector (1 on z-translation DOFs, 0 elsewhere).
    accel_m_s2 : float
        Base acceleration along +z (m/s^2).  Positive moves the disk toward the
        slider (see the module docstring).

    Notes
    -----
    In a time loop precompute ``Mr = M @ r`` once and use ``-Mr * a``.
    """
    r = np.asarray(r, dtype=float)
    if r.ndim != 1 or r.shape[0] != M.shape[0]:
        raise ValueError(f"r must have shape ({M.shape[0]},) to match M, got {r.shape}")
    return -np.asarray(M @ r, dtype=float).ravel() * float(accel_m_s2)


def _as_square_sparse(mat, name: str, n: int | None = None) -> sp.csc_matrix:
    if sp.issparse(mat):
        out = sp.csc_matrix(mat, dtype=float)
    else:
        arr = np.asarray(mat, dtype=float)
        if arr.ndim != 2:
            raise ValueError(f"{name} must be a 2-D (n, n) matrix, got shape {arr.shape}")
        out = sp.csc_matrix(arr)
    if out.shape[0] != out.shape[1]:
        raise ValueError(f"{name} must be square, got shape {out.shape}")
    if n is not None and out.shape != (n, n):
        raise ValueError(f"{name} has shape {out.shape}, expected ({n}, {n}) to match M")
    if not np.all(np.isfinite(out.data)):
        raise ValueError(f"{name} contains non-finite entries; fix the model export")
    return out


_DENSE_LIMIT = DENSE_LIMIT
"""Models with at most this many DOFs use dense matrices and LAPACK LU (lower call overhead)."""


class _Factor:
    """Everything that depends only on dt: the factorization and its per-step caches."""

    __slots__ = ("dt_ns", "dt", "c_u", "c_v", "solver", "compliance_bases", "core_t", "core")

    def __init__(self, dt_ns: int, dt: float, params: NewmarkParams, solver):
        self.dt_ns = dt_ns
        self.dt = dt
        self.c_u = params.beta * dt * dt     # u_{n+1} = u~ + c_u a_{n+1}  (eq. 2.51a)
        self.c_v = params.gamma * dt         # v_{n+1} = v~ + c_v a_{n+1}  (eq. 2.51b)
        self.solver = solver                 # LUFactor, or a VARYING_METHODS instance
        self.compliance_bases: "OrderedDict[tuple, tuple]" = OrderedDict()
        self.core_t = None                   # t_s of the cached per-step core
        self.core = None                     # (B, core) at core_t


class NewmarkSolver:
    """Newmark-beta integrator for ``M u'' + C u' + K u (+ Q^T lam) = F``.

    Parameters
    ----------
    M, C, K : scipy.sparse or dense, shape (n, n)
        Mass (kg), damping (N s/m) and stiffness (N/m) matrices, constant part.
    params : NewmarkParams
        Newmark coefficients (default average acceleration).
    varying : sequence of TimeVaryingBlock
        Time-dependent C/K blocks added at their DOFs (dissertation eq. 2.57).
        Their coefficients must be functions of time only: the last evaluation
        is reused when the same time is asked for again (a step followed by
        ``compliance`` at the same instant).
    cache_size : int
        Number of step sizes whose factorizations are kept (LRU).  The clock may
        switch between dt and dt/10 near contact, so the default 4 suffices.
    varying_method : {"auto", "woodbury", "block"}
        How the time-varying blocks enter the solve (:mod:`hdd_sim_ros.core.integrate.block_factor`):
        ``"woodbury"`` factors ``A0`` once and applies the blocks by the Woodbury
        identity; ``"block"`` is the block factorization of eq. 2.58 (constant
        block factored once, the (m, m) Schur complement per step).  Both are
        exact (they agree to round-off).  ``"auto"`` picks the one measured
        faster for the model size
        (:func:`~hdd_sim_ros.core.integrate.block_factor.auto_varying_method`: Woodbury
        for the drive's 12 bearing DOFs, the block form from about 2 sqrt(n)).

    Notes
    -----
    ``A0 = M + gamma dt C + beta dt^2 K`` is LU-factored once per ``dt_ns`` (dense
    LAPACK for n <= 200 or dense fill, else SuperLU with a symmetric fill-reducing
    order, :class:`~hdd_sim_ros.core.integrate.block_factor.LUFactor`); the time-varying
    blocks are applied exactly through ``varying_method``.

    Impulsive (step-local) loads
    ----------------------------
    ``step(..., F_impulsive=f)`` applies a load whose whole impulse ``dt f`` acts
    within the current step and which is *not* carried into the stored
    acceleration (so it does not leak into the next step's predictor).  It is
    realised exactly as a standard step with the load ``F_next + 2 f`` followed by
    ``a_{n+1} -= 2 M^-1 f``; the stored acceleration then satisfies
    ``M a_{n+1} = F_{n+1} - C v_{n+1} - K u_{n+1}`` without ``f``.  For average
    acceleration this is a backward-Euler impulse (weights beta_c = 1/2,
    gamma_c = 1), ``u_{n+1} - u_n = dt (v_n + v_{n+1}) / 2`` still holds, and the
    work of ``f`` over the step is exactly ``(u_{n+1} - u_n)^T f``.  Its one-step
    compliance is ``2 G`` (``compliance(..., impulsive=True)``).  This is what the
    ``impulse`` contact scheme of :mod:`hdd_sim_ros.core.contact.ramp` uses.
    """

    def __init__(self, M, C, K, params: NewmarkParams = NewmarkParams(),
                 varying: Sequence[TimeVaryingBlock] = (), cache_size: int = 4,
                 varying_method: str = "auto"):
        if not isinstance(params, NewmarkParams):
            raise ValueError(f"params must be a NewmarkParams, got {type(params).__name__}")
        Ms = _as_square_sparse(M, "M")
        n = Ms.shape[0]
        if n == 0:
            raise ValueError("M must have at least one DOF")
        Cs = _as_square_sparse(C, "C", n)
        Ks = _as_square_sparse(K, "K", n)
        self._n = n
        self._dense = n <= _DENSE_LIMIT
        # factor kind: dense; sparse (also for a small model once the limit is lowered); or by fill
        self._lu_dense = True if self._dense else (False if n <= DENSE_LIMIT else None)
        if self._dense:
            self._M, self._C, self._K = Ms.toarray(), Cs.toarray(), Ks.toarray()
            self._CK = None
        else:
            self._M, self._C, self._K = Ms, Cs, Ks
            self._CK = sp.hstack([Cs, Ks], format="csr")   # C v~ + K u~ as one product
        self._params = params
        if isinstance(cache_size, bool) or not isinstance(cache_size, (int, np.integer)) or cache_size < 1:
            raise ValueError(f"cache_size must be a positive integer, got {cache_size!r}")
        self._cache_size = int(cache_size)
        if varying_method != "auto" and varying_method not in VARYING_METHODS:
            raise ValueError(
                f"varying_method must be one of 'auto', {', '.join(repr(k) for k in VARYING_METHODS)}; "
                f"got {varying_method!r}"
            )
        blocks = tuple(varying)
        for i, blk in enumerate(blocks):
            if not isinstance(blk, TimeVaryingBlock):
                raise ValueError(f"varying[{i}] must be a TimeVaryingBlock, got {type(blk).__name__}")
            if blk.dofs.min() < 0 or blk.dofs.max() >= n:
                raise ValueError(
                    f"varying[{i}].dofs {blk.dofs.tolist()} out of range for a model with {n} DOFs"
                )
        self._blocks = blocks
        if blocks:
            self._vdofs = np.unique(np.concatenate([b.dofs for b in blocks]))
            m = self._vdofs.size
            # flat positions of each block in the (m, 2m) array [C_v | K_v]
            flat = []
            for b in blocks:
                pos = np.searchsorted(self._vdofs, b.dofs)
                rows = (pos * (2 * m))[:, None]
                flat.append(((rows + pos[None, :]).ravel(), (rows + m + pos[None, :]).ravel()))
            self._block_flat = tuple(flat)
        else:
            self._vdofs = np.zeros(0, dtype=np.intp)
            self._block_flat = ()
        self._vdofs.setflags(write=False)
        if varying_method == "auto":
            varying_method = auto_varying_method(n, self._vdofs.size)
        self._method = varying_method
        self._blocks_t = None      # t_s of the cached block evaluation
        self._blocks_ck = None     # [C_v | K_v] (m, 2m) at _blocks_t
        self._factors: "OrderedDict[int, _Factor]" = OrderedDict()
        self._mass_lu = None

    # ------------------------------------------------------------------ basics
    @property
    def n(self) -> int:
        """Number of DOFs."""
        return self._n

    @property
    def params(self) -> NewmarkParams:
        return self._params

    @property
    def varying_method(self) -> str:
        """Name of the method applying the time-varying blocks (resolved from "auto")."""
        return self._method

    @property
    def M(self):
        """Mass matrix (dense ndarray for n <= 200, else csc)."""
        return self._M

    @property
    def C(self):
        """Constant part of the damping matrix (without time-varying blocks)."""
        return self._C

    @property
    def K(self):
        """Constant part of the stiffness matrix (without time-varying blocks)."""
        return self._K

    @property
    def varying_dofs(self) -> np.ndarray:
        """Sorted union of the DOFs touched by time-varying blocks."""
        return self._vdofs

    def _vector(self, value, field: str) -> np.ndarray:
        arr = np.asarray(value, dtype=float)
        if arr.shape != (self._n,):
            raise ValueError(f"{field} must have shape ({self._n},), got {arr.shape}")
        if not np.isfinite(arr).all():
            raise ValueError(f"{field} contains non-finite values")
        return arr

    def _check_dt(self, dt_ns) -> int:
        if type(dt_ns) is not int:
            dt_ns = _as_int_ns(dt_ns, "dt_ns")
        if dt_ns <= 0:
            raise ValueError(f"dt_ns must be a positive number of nanoseconds, got {dt_ns}")
        return dt_ns

    def _check_state(self, state) -> None:
        if not isinstance(state, State):
            raise ValueError(f"state must be a newmark.State, got {type(state).__name__}")
        if state.u.shape != (self._n,):
            raise ValueError(f"state has {state.u.shape[0]} DOFs, the solver has {self._n}")

    def _mass_solve(self, rhs: np.ndarray) -> np.ndarray:
        if self._mass_lu is None:
            self._mass_lu = LUFactor(self._M, "M (every DOF needs mass)", dense=self._lu_dense)
        return self._mass_lu.solve(rhs)

    # ---------------------------------------------------- time-varying blocks
    def _blocks_at(self, t_s: float):
        """Return ``[C_v | K_v]`` (m, 2m) on ``varying_dofs`` at ``t_s``, or None without blocks."""
        if not self._blocks:
            return None
        if t_s == self._blocks_t:
            return self._blocks_ck
        m = self._vdofs.size
        ck = np.zeros((m, 2 * m))
        flat_ck = ck.reshape(-1)
        for blk, (fc, fk) in zip(self._blocks, self._block_flat):
            out = blk.coefficients(t_s)
            try:
                c_blk, k_blk = out
            except (TypeError, ValueError):
                blk.evaluate(t_s)    # raises the descriptive error
                raise
            c_blk = np.asarray(c_blk, dtype=float)
            k_blk = np.asarray(k_blk, dtype=float)
            size = blk.dofs.size
            if c_blk.shape != (size, size) or k_blk.shape != (size, size):
                blk.evaluate(t_s)    # raises the descriptive error
            flat_ck[fc] += c_blk.reshape(-1)
            flat_ck[fk] += k_blk.reshape(-1)
        if not np.isfinite(ck).all():
            for blk in self._blocks:
                blk.evaluate(t_s)    # names the block and the matrix
            raise ValueError(f"time-varying blocks at t = {t_s} s sum to non-finite values")
        ck.setflags(write=False)
        self._blocks_t, self._blocks_ck = t_s, ck
        return ck

    def _apply_ck(self, x_v: np.ndarray, y_v: np.ndarray, ck) -> np.ndarray:
        """C(t) x + K(t) y for vectors x (velocity-like) and y (displacement-like).

        Sparse models use one product with ``[C | K]`` (one pass over both matrices);
        dense models keep ``C x + K y`` (BLAS gemv, the summation order of the
        reference steps in the tests).
        """
        if self._dense:
            out = self._C @ x_v + self._K @ y_v
        else:
            out = self._CK @ np.concatenate([x_v, y_v])
        if ck is not None:
            m = self._vdofs.size
            idx = self._vdofs
            out[idx] += ck[:, :m] @ x_v[idx] + ck[:, m:] @ y_v[idx]
        return out

    # ----------------------------------------------------------- factorization
    def _factor(self, dt_ns: int) -> _Factor:
        fac = self._factors.get(dt_ns)
        if fac is not None:
            self._factors.move_to_end(dt_ns)
            return fac
        dt = ns_to_s(dt_ns)
        beta, gamma = self._params.beta, self._params.gamma
        A0 = self._M + (gamma * dt) * self._C + (beta * dt * dt) * self._K
        what = (f"effective matrix A0 = M + gamma dt C + beta dt^2 K for dt_ns = {dt_ns} "
                "(check M for zero-mass DOFs)")
        if self._vdofs.size:
            solver = VARYING_METHODS[self._method](A0, self._vdofs, what, dense=self._lu_dense)
        else:
            solver = LUFactor(A0, what, dense=self._lu_dense)
        fac = _Factor(dt_ns, dt, self._params, solver)
        self._factors[dt_ns] = fac
        while len(self._factors) > self._cache_size:
            self._factors.popitem(last=False)
        return fac

    def _core(self, fac: _Factor, t_s: float, ck):
        """Return ``(B, core)`` of the varying method at ``t_s`` (cached per factor), or None."""
        if ck is None:
            return None
        if fac.core_t == t_s and fac.core is not None:
            return fac.core
        m = self._vdofs.size
        B = fac.c_v * ck[:, :m] + fac.c_u * ck[:, m:]
        core = fac.solver.core(B)
        B.setflags(write=False)
        core.setflags(write=False)
        bc = (B, core)
        fac.core_t, fac.core = t_s, bc
        return bc

    def _solve(self, fac: _Factor, rhs: np.ndarray, bc) -> np.ndarray:
        """Solve ``A x = rhs`` with ``A = A0 + P B P^T`` (rhs (n,) or (n, k))."""
        if bc is None:
            return fac.solver.solve(rhs)
        method = fac.solver
        return method.post(method.pre(rhs), bc[0], bc[1])

    # ------------------------------------------------------------------- API
    def initial_state(self, u0, v0, F0, t_ns: int = 0) -> State:
        """Consistent initial state: ``a0`` from ``M a0 = F0 - C v0 - K u0``.

        Parameters
        ----------
        u0, v0, F0 : array_like, shape (n,)
            Initial displacement (m), velocity (m/s) and load (N) at ``t_ns``.
            Time-varying blocks are evaluated at ``t_ns``.
        t_ns : int
            Initial time in nanoseconds.
        """
        t_ns = _as_int_ns(t_ns, "t_ns")
        u0 = self._vector(u0, "u0")
        v0 = self._vector(v0, "v0")
        F0 = self._vector(F0, "F0")
        ck = self._blocks_at(ns_to_s(t_ns))
        rhs = F0 - self._apply_ck(v0, u0, ck)
        a0 = self._mass_solve(rhs)
        return State(t_ns, u0, v0, a0)

    def _prepare(self, state: State, dt_ns, F_next):
        """Predictors (eq. 2.52) and right-hand side X (eq. 2.55b) of one step."""
        self._check_state(state)
        dt_ns = self._check_dt(dt_ns)
        F_next = self._vector(F_next, "F_next")
        fac = self._factor(dt_ns)
        t_next = state.t_ns + dt_ns
        t_s = ns_to_s(t_next)
        ck = self._blocks_at(t_s)
        dt = fac.dt
        beta, gamma = self._params.beta, self._params.gamma
        u_t = state.u + dt * state.v + ((0.5 - beta) * dt * dt) * state.a
        v_t = state.v + ((1.0 - gamma) * dt) * state.a
        X = F_next - self._apply_ck(v_t, u_t, ck)
        return fac, t_next, u_t, v_t, X, self._core(fac, t_s, ck)

    @staticmethod
    def _correct(fac: _Factor, t_next: int, u_t, v_t, a_new) -> State:
        u = u_t + fac.c_u * a_new
        v = v_t + fac.c_v * a_new
        return State._trusted(t_next, u, v, a_new)

    def step(self, state: State, dt_ns: int, F_next, F_impulsive=None) -> State:
        """Advance one unconstrained Newmark step (dissertation eqs. 2.51-2.56).

        Parameters
        ----------
        state : State
            State at ``t_n``.
        dt_ns : int
            Step size in nanoseconds.
        F_next : array_like, shape (n,)
            Load at ``t_{n+1} = t_n + dt`` (N), including the base-excitation term.
        F_impulsive : array_like, shape (n,), optional
            Step-local load (N) whose impulse ``dt F_impulsive`` acts entirely in
            this step and is not stored in ``a_{n+1}`` (see the class notes).

        Returns
        -------
        State
            State at ``t_{n+1}``.
        """
        fac, t_next, u_t, v_t, X, bc = self._prepare(state, dt_ns, F_next)
        f_imp = None
        if F_impulsive is not None:
            f_imp = self._vector(F_impulsive, "F_impulsive")
            if not f_imp.any():
                f_imp = None
        if f_imp is not None:
            X += 2.0 * f_imp
        a_new = self._solve(fac, X, bc)
        new = self._correct(fac, t_next, u_t, v_t, a_new)
        if f_imp is None:
            return new
        a_store = a_new - 2.0 * self._mass_solve(f_imp)
        return State._trusted(t_next, new.u, new.v, a_store)

    def step_constrained(self, state: State, dt_ns: int, F_next, Q, g, impulsive: bool = False):
        """Advance one step with equality constraints ``Q u_{n+1} = g`` (eqs. 2.54, 4.5).

        The saddle-point system ``[[A, Q^T], [Q, 0]] [a; lam] = [X; Y]`` with
        ``Y = (g - Q u~) / (beta dt^2)`` (eq. 2.55c) is solved through the Schur
        complement ``S = Q A^-1 Q^T``: ``S lam = Q A^-1 X - Y``, then
        ``a = A^-1 (X - Q^T lam)``, reusing the cached factorization of A.

        Parameters
        ----------
        state : State
            State at ``t_n``.
        dt_ns : int
            Step size (ns).
        F_next : array_like, shape (n,)
            Load at ``t_{n+1}`` (N).
        Q : array_like or sparse, shape (c, n)
            Constraint matrix (full row rank).
        g : array_like, shape (c,)
            Constraint values (m).
        impulsive : bool
            If True the constraint force ``-Q^T lam`` is applied as an impulsive
            (step-local) load (see the class notes): ``u_{n+1}`` and ``v_{n+1}``
            are the same as with ``impulsive=False``, ``lam`` is half as large and
            the stored acceleration excludes the constraint force.

        Returns
        -------
        (State, ndarray)
            The state at ``t_{n+1}`` and ``lam`` (c,), in N, with the sign of
            eq. 2.49 (the constraint force on the structure is ``-Q^T lam``).
        """
        if self._params.beta == 0.0:
            raise ValueError(
                "step_constrained needs NewmarkParams.beta > 0: with beta = 0 the displacement "
                "u_{n+1} does not depend on the constraint force (eq. 2.55c divides by beta dt^2)"
            )
        fac, t_next, u_t, v_t, X, bc = self._prepare(state, dt_ns, F_next)
        if sp.issparse(Q):
            Qd = Q.toarray().astype(float)
        else:
            Qd = np.atleast_2d(np.asarray(Q, dtype=float))
        if Qd.ndim != 2 or Qd.shape[1] != self._n:
            raise ValueError(f"Q must have shape (c, {self._n}), got {Qd.shape}")
        c = Qd.shape[0]
        g = np.asarray(g, dtype=float).reshape(-1)
        if g.shape != (c,):
            raise ValueError(f"g must have shape ({c},) to match Q, got {g.shape}")
        if not (np.isfinite(Qd).all() and np.isfinite(g).all()):
            raise ValueError("Q and g must be finite")
        sol = self._solve(fac, np.column_stack([X, Qd.T]), bc)
        a_free, W = sol[:, 0], sol[:, 1:]
        weight = 2.0 if impulsive else 1.0
        schur = weight * (Qd @ W)
        Y = (g - Qd @ u_t) / fac.c_u
        try:
            lam = np.linalg.solve(schur, Qd @ a_free - Y)
        except np.linalg.LinAlgError:
            raise ValueError("Q A^-1 Q^T is singular: the constraint rows of Q are linearly dependent") from None
        a_new = a_free - weight * (W @ lam)
        new = self._correct(fac, t_next, u_t, v_t, a_new)
        if impulsive:
            a_store = a_new + 2.0 * self._mass_solve(Qd.T @ lam)
            new = State._trusted(t_next, new.u, new.v, a_store)
        return new, lam

    def compliance(self, dt_ns: int, dofs, t_s: float | None = None, impulsive: bool = False) -> np.ndarray:
        """One-step displacement compliance ``G = beta dt^2 P^T A^-1 P`` (m/N, (c, c)).

        ``step(state, dt, F + P f).u[dofs] == step(state, dt, F).u[dofs] + G f``
        (linearity of one step).  This lets a contact (e.g. the ramp) be solved in
        another process from the unconstrained displacement and ``G``.

        Parameters
        ----------
        dt_ns : int
            Step size (ns).
        dofs : sequence of int, shape (c,)
            DOF indices (P = identity columns at ``dofs``).
        t_s : float, optional
            End-of-step time ``t_{n+1}`` (s) at which time-varying blocks are
            evaluated.  Required when the solver has time-varying blocks; ignored
            otherwise.
        impulsive : bool
            Return the compliance to an impulsive load (``F_impulsive``), ``2 G``.
        """
        dt_ns = self._check_dt(dt_ns)
        if self._blocks and t_s is None:
            raise ValueError("compliance needs t_s (end-of-step time, s) because the solver has time-varying blocks")
        fac = self._factor(dt_ns)
        if isinstance(dofs, (list, tuple)) and all(type(i) is int for i in dofs):
            key = tuple(dofs)
        elif isinstance(dofs, np.ndarray) and dofs.ndim == 1 and np.issubdtype(dofs.dtype, np.integer):
            key = tuple(dofs.tolist())
        else:
            key = None  # validated (and converted) below
        entry = fac.compliance_bases.get(key) if key is not None else None
        if entry is None:
            idx = np.asarray(dofs)
            if idx.ndim == 0:
                idx = idx.reshape(1)
            if idx.ndim != 1 or idx.size == 0 or not np.issubdtype(idx.dtype, np.integer):
                raise ValueError(f"dofs must be a non-empty 1-D sequence of integer DOF indices, got {dofs!r}")
            if idx.min() < 0 or idx.max() >= self._n:
                raise ValueError(f"dofs {idx.tolist()} out of range for a model with {self._n} DOFs")
            key = tuple(int(i) for i in idx)
            P = np.zeros((self._n, idx.size))
            P[idx, np.arange(idx.size)] = 1.0
            if self._blocks:
                Y = fac.solver.pre(P)          # constant-factor part, reused every step
                G0 = None
            else:
                Y = None
                G0 = fac.c_u * fac.solver.solve(P)[idx, :]
                G0.setflags(write=False)
            entry = (idx, Y, G0)
            fac.compliance_bases[key] = entry
            while len(fac.compliance_bases) > 16:
                fac.compliance_bases.popitem(last=False)
        idx, Y, G0 = entry
        if not self._blocks:
            return 2.0 * G0 if impulsive else G0.copy()
        t_s = float(t_s)
        B, core = self._core(fac, t_s, self._blocks_at(t_s))
        scale = fac.c_u * (2.0 if impulsive else 1.0)
        return scale * fac.solver.rows(Y, B, core, idx)

    def energy(self, state: State) -> Tuple[float, float]:
        """Return ``(kinetic_J, potential_J) = (0.5 v^T M v, 0.5 u^T K u)``.

        Uses the constant K only (time-varying stiffness blocks are excluded).
        """
        self._check_state(state)
        kinetic = 0.5 * float(state.v @ (self._M @ state.v))
        potential = 0.5 * float(state.u @ (self._K @ state.u))
        return kinetic, potential
