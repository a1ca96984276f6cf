"""Disk-ramp contact (dissertation chapter 4, eqs. 4.1-4.6, Figure 4.4).

Geometry and signs
------------------
All displacements are along z relative to the drive's base; +z points from the
head toward the disk surface it flies over (see :mod:`hdd_sim_ros.core.integrate.newmark`).
The ramp acts on one disk DOF (the disk edge, ``w_disk``).

The sides are named as in the dissertation (section 4.2): the ``top`` ramp is
on the slider's side of the disk, and a positive shock, which moves the disk
toward the slider, drives the disk into it.  The slider's side of the disk is
-z, so

* the ``top`` ramp limits the disk from the -z side:
  ``w_top - w_disk <= g0`` (eq. 4.2 with ``Q = [-1, 1]`` on ``(w_disk, w_top)``);
* the ``bottom`` ramp limits it from the +z side:
  ``w_disk - w_bottom <= g0`` (``Q = [1, -1]`` on ``(w_disk, w_bottom)``).

``g0`` is the static clearance (default 100 um, dissertation section 4.2).
The contact is unilateral: ``lam >= 0``, ``gap >= 0``, ``lam gap = 0``.  With
the sign of eq. 2.49 (``Q^T lam`` on the left-hand side, so the constraint force
on the structure is ``-Q^T lam``) the contact force on the disk is
``+lam_top - lam_bottom`` (the top ramp pushes the disk toward +z, the bottom
ramp toward -z) and the reaction on the ramps is ``-lam_top`` on the top ramp
and ``+lam_bottom`` on the bottom ramp.  A positive shock (base acceleration
along +z) moves the disk toward -z and so engages the ``top`` ramp; a negative
shock engages the ``bottom`` ramp.

Ramp models (registry :data:`RAMP_MODELS`)
------------------------------------------
``none``
    No constraint.
``rigid``
    ``w_ramp = 0`` (the ramp moves with the base), as in Rai and Bogy.
``deformable``
    The ramp's own reduced mass-spring dynamics ``M_r, C_r, K_r`` with a contact
    DOF and influence vector ``r_r``, advanced by the same
    :class:`~hdd_sim_ros.core.integrate.newmark.NewmarkSolver` under
    ``-M_r r_r a(t)`` plus the contact reaction.  The default is the single-DOF
    model of :meth:`DeformableRamp.single_dof`.

Contact time discretisation: ``impulse`` (default) and ``reference``
--------------------------------------------------------------------
``reference`` is eq. 4.5 literally: the contact force ``lam_{n+1}`` enters the
Newmark step as a load at ``t_{n+1}``, is stored in ``a_{n+1}`` and therefore acts
again (with weight ``1 - gamma``) in the next step's predictor.  With average
acceleration the pair's contact work per step is then exactly
``(lam_n gap_{n+1} - lam_{n+1} gap_n) / 2``: impact steps dissipate but release
steps (``lam_n > 0``, gap opening) *inject* energy, and a bouncing contact with a
deformable ramp gains energy at every bounce (in a 400 G, 2 ms shock of the lumped
drive model against the default 2 mg / 20 kHz ramp the energy grows by ~20 orders
of magnitude in 4 ms; with a 200 mg / 3 kHz ramp by ~3 orders).

``impulse`` applies the contact force as an impulsive, step-local load
(``NewmarkSolver.step(..., F_impulsive=...)``): its whole impulse ``dt lam_{n+1}``
acts in the step that computed it and it is not carried into the stored
acceleration.  For average acceleration this is a backward-Euler impulse, the
kinematic relation ``u_{n+1} - u_n = dt (v_n + v_{n+1}) / 2`` still holds, and the
pair's contact work per step is exactly ``-gap_n lam_{n+1} <= 0``: contact never
creates energy, persistent contact does no work, a resting contact carries the
static load (``lam = F``).  On any single contact step both schemes give the same
``u_{n+1}`` and ``v_{n+1}`` (the impulse multiplier is half the reference one on an
impact step); they differ in what is carried into the next step.

Distributed (Schur-complement) solve versus the monolithic eq. 4.5
-----------------------------------------------------------------
For the combined structure + ramp system ``A`` is block diagonal and, for one
active top ramp, ``Q = [-e_d^T, e_c^T]``.  Eliminating ``a_{n+1}`` from eq. 4.5
gives ``beta dt^2 (Q A^-1 Q^T) lam = Q (u~ + beta dt^2 A^-1 X) - g0``.  Here
``u~ + beta dt^2 A^-1 X`` is the *unconstrained* displacement after the step and
``beta dt^2 Q A^-1 Q^T = c_d + c_r`` is the sum of the one-step compliances of the
disk and ramp DOFs (:meth:`NewmarkSolver.compliance`; doubled for impulsive
loads), so

    lam = (w_ramp_free - w_disk_free - g0) / (c_d + c_r),

which is exactly what :meth:`RampContact.trial` computes from the structural
solver's prediction (it removes the force already applied: ``w_disk_free =
disk_disp_m - c_d disk_force_n``).  Applying ``+lam`` to the disk and ``-lam`` to
the ramp and re-stepping reproduces the monolithic step
(``NewmarkSolver.step_constrained(..., impulsive=...)`` on the combined matrices)
because one Newmark step is linear in the load.  With two ramps the same
elimination gives a 2x2 linear complementarity problem, solved exactly by
enumerating the active sets (its matrix is symmetric positive semidefinite; the
solution is unique when it is definite).

Two-pass scheme (Figure 4.4)
----------------------------
A distributed integrator does, every step (``e_d`` = unit vector at the disk
ramp DOF, ``imp = contact.impulsive``)::

    f = 0                                          # pass 1: no contact force
    loop:
        if imp: s = solver.step(state, dt_ns, F_base, F_impulsive=e_d f)
        else:   s = solver.step(state, dt_ns, F_base + e_d f)
        c_d = solver.compliance(dt_ns, [d], t_s, impulsive=imp)[0, 0]
        trial = contact.trial(dt_ns, a_base_next, s.u[d], f, c_d)
        if trial.converged: break
        f = trial.force_on_disk_n                  # pass 2: with the contact force
    state = s; contact.commit(trial)

No contact: one pass.  Contact: the second pass applies the exact force, the
constraint then holds and ``trial.converged`` is true.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Dict, Optional, Tuple, Union

import numpy as np

from hdd_sim_ros.core.integrate.newmark import NewmarkParams, NewmarkSolver, State

__all__ = [
    "DEFAULT_GAP_M",
    "NoRamp",
    "RigidRamp",
    "DeformableRamp",
    "RAMP_MODELS",
    "make_ramp",
    "CONTACT_SCHEMES",
    "ContactTrial",
    "RampContact",
]

DEFAULT_GAP_M = 100e-6
"""Static disk-ramp clearance g0 (m), dissertation section 4.2."""


def _check_ns(value, field_name: str, positive: bool) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{field_name} must be an integer number of nanoseconds, got {value!r}")
    value = int(value)
    if positive and value <= 0:
        raise ValueError(f"{field_name} must be > 0 ns, got {value}")
    return value


def _check_real(value, field_name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{field_name} must be a real number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{field_name} must be finite, got {value!r}")
    return value


# ----------------------------------------------------------------- ramp models
@dataclass(frozen=True)
class RigidRamp:
    """Rigid ramp fixed to the base: ``w_ramp = 0``, zero compliance."""

    name = "rigid"
    present = True

    def initial_state(self, t_ns: int, base_accel_m_s2: float):
        return None

    def predict(self, state, dt_ns: int, base_accel_m_s2: float, impulsive: bool = False) -> Tuple[float, float]:
        """Free ramp displacement (m) and one-step compliance (m/N): both 0."""
        return 0.0, 0.0

    def advance(self, state, dt_ns: int, base_accel_m_s2: float, reaction_n: float, impulsive: bool = False):
        return None

    def displacement_m(self, state) -> float:
        return 0.0


@dataclass(frozen=True)
class NoRamp(RigidRamp):
    """No ramp: the side is unconstrained (a rigid ramp that never engages)."""

    name = "none"
    present = False


@dataclass(frozen=True, eq=False)
class DeformableRamp:
    """Deformable ramp: reduced mass-spring model advanced with Newmark.

    ``M_r w'' + C_r w' + K_r w = -M_r r_r a(t) + e_c R`` where ``R`` is the contact
    reaction on the ramp (N, +z positive) at DOF ``contact_dof``.

    Attributes
    ----------
    M, C, K : ndarray, shape (p, p)
        Ramp mass (kg), damping (N s/m), stiffness (N/m) (e.g. exported from a
        reduced FE model; the reference's ANSYS ramp model is not published).
    r : ndarray, shape (p,)
        Base influence vector of the ramp DOFs.
    contact_dof : int
        Ramp DOF that touches the disk.
    newmark : NewmarkParams
        Integration parameters (use the structure's).
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    r: np.ndarray
    contact_dof: int = 0
    newmark: NewmarkParams = NewmarkParams()
    _solver: NewmarkSolver = field(init=False, repr=False, compare=False)

    name = "deformable"
    present = True

    # defaults of single_dof (see its docstring)
    DEFAULT_MASS_KG = 2.0e-6
    DEFAULT_FREQUENCY_HZ = 20.0e3
    DEFAULT_DAMPING_RATIO = 0.03

    def __post_init__(self):
        mats = {}
        for name in ("M", "C", "K"):
            arr = np.array(getattr(self, name), dtype=float, copy=True)
            if arr.ndim != 2 or arr.shape[0] != arr.shape[1] or arr.shape[0] == 0:
                raise ValueError(f"DeformableRamp.{name} must be a square non-empty matrix, got shape {arr.shape}")
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"DeformableRamp.{name} contains non-finite values")
            mats[name] = arr
        p = mats["M"].shape[0]
        for name in ("C", "K"):
            if mats[name].shape != (p, p):
                raise ValueError(f"DeformableRamp.{name} has shape {mats[name].shape}, expected ({p}, {p})")
        if np.any(np.diag(mats["M"]) <= 0.0):
            raise ValueError("DeformableRamp.M must have a positive diagonal (every ramp DOF needs mass)")
        r = np.array(self.r, dtype=float, copy=True).reshape(-1)
        if r.shape != (p,):
            raise ValueError(f"DeformableRamp.r must have shape ({p},), got {r.shape}")
        if isinstance(self.contact_dof, bool) or not isinstance(self.contact_dof, (int, np.integer)) \
                or not 0 <= self.contact_dof < p:
            raise ValueError(f"DeformableRamp.contact_dof must be an integer in 0..{p - 1}, got {self.contact_dof!r}")
        if not isinstance(self.newmark, NewmarkParams):
            raise ValueError("DeformableRamp.newmark must be a NewmarkParams")
        for name, arr in mats.items():
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        r.setflags(write=False)
        object.__setattr__(self, "r", r)
        object.__setattr__(self, "contact_dof", int(self.contact_dof))
        object.__setattr__(self, "_solver", NewmarkSolver(mats["M"], mats["C"], mats["K"], self.newmark))
        object.__setattr__(self, "_Mr", mats["M"] @ r)

    @classmethod
    def single_dof(cls, mass_kg: float = DEFAULT_MASS_KG, frequency_hz: float = DEFAULT_FREQUENCY_HZ,
                   damping_ratio: float = DEFAULT_DAMPING_RATIO,
                   newmark: NewmarkParams = NewmarkParams()) -> "DeformableRamp":
        """One-DOF ramp from effective mass, first natural frequency and damping ratio.

        ``k = (2 pi f)^2 m``, ``c = 2 zeta (2 pi f) m``, ``r = [1]``.

        Defaults (plausible for a moulded plastic load/unload ramp; not from the
        reference, whose ANSYS model is not given): the disk-limiter finger of a
        POM/acetal ramp (E ~ 2.8 GPa, 1410 kg/m^3), roughly 3 mm long, 1.5 mm wide,
        1 mm thick, is a cantilever with tip stiffness ``3 E I / L^3`` ~ 4e4 N/m and
        ~1/4 of its ~6 mg mass referred to the tip, i.e. ~25 kHz; allowing for the
        compliance of the ramp body and its mounting gives 2 mg at 20 kHz
        (k ~ 3.2e4 N/m).  Damping ratio 3 % (polymer loss factor ~0.06).

        Parameters
        ----------
        mass_kg : float
            Effective mass at the contact point (kg), > 0.
        frequency_hz : float
            First natural frequency with the ramp fixed to the base (Hz), > 0.
        damping_ratio : float
            Modal damping ratio (dimensionless), >= 0.
        """
        m = _check_real(mass_kg, "mass_kg")
        f = _check_real(frequency_hz, "frequency_hz")
        z = _check_real(damping_ratio, "damping_ratio")
        if m <= 0.0:
            raise ValueError(f"mass_kg must be > 0 (effective ramp mass), got {m}")
        if f <= 0.0:
            raise ValueError(f"frequency_hz must be > 0 (ramp natural frequency), got {f}")
        if z < 0.0:
            raise ValueError(f"damping_ratio must be >= 0, got {z}")
        w = 2.0 * math.pi * f
        return cls(np.array([[m]]), np.array([[2.0 * z * w * m]]), np.array([[w * w * m]]),
                   np.array([1.0]), 0, newmark)

    @property
    def solver(self) -> NewmarkSolver:
        """The ramp's Newmark solver."""
        return self._solver

    def base_force(self, base_accel_m_s2: float) -> np.ndarray:
        """``-M_r r_r a`` (N, shape (p,))."""
        return -self._Mr * float(base_accel_m_s2)

    def initial_state(self, t_ns: int, base_accel_m_s2: float) -> State:
        """Ramp at rest relative to the base, acceleration consistent with ``a(t0)``."""
        p = self.M.shape[0]
        return self._solver.initial_state(np.zeros(p), np.zeros(p), self.base_force(base_accel_m_s2), t_ns)

    def predict(self, state: State, dt_ns: int, base_accel_m_s2: float,
                impulsive: bool = False) -> Tuple[float, float]:
        """Free (no contact) contact-DOF displacement after the step (m) and compliance (m/N).

        ``impulsive`` selects the compliance to an impulsive contact load (2 G).
        """
        free = self._solver.step(state, dt_ns, self.base_force(base_accel_m_s2))
        c = float(self._solver.compliance(dt_ns, [self.contact_dof], impulsive=impulsive)[0, 0])
        return float(free.u[self.contact_dof]), c

    def advance(self, state: State, dt_ns: int, base_accel_m_s2: float, reaction_n: float,
                impulsive: bool = False) -> State:
        """Step with base excitation and contact reaction ``reaction_n`` (N, +z) on the contact DOF.

        The reaction is applied at ``t_{n+1}`` (``impulsive=False``, eq. 4.5) or as
        an impulsive load (``impulsive=True``), matching the contact scheme.
        """
        F = self.base_force(base_accel_m_s2)
        if impulsive:
            imp = np.zeros_like(F)
            imp[self.contact_dof] = reaction_n
            return self._solver.step(state, dt_ns, F, F_impulsive=imp)
        F[self.contact_dof] += reaction_n
        return self._solver.step(state, dt_ns, F)

    def displacement_m(self, state: State) -> float:
        return float(state.u[self.contact_dof])


RampModel = Union[NoRamp, RigidRamp, DeformableRamp]

RAMP_MODELS: Dict[str, Callable[..., RampModel]] = {
    "none": NoRamp,
    "rigid": RigidRamp,
    "deformable": DeformableRamp.single_dof,
}
"""Ramp models by name; each factory builds a default instance (kwargs go to it)."""


def make_ramp(name: str, **kwargs) -> RampModel:
    """Build a ramp model by name from :data:`RAMP_MODELS`."""
    try:
        factory = RAMP_MODELS[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown ramp model {name!r}; valid names: {', '.join(sorted(RAMP_MODELS))}") from None
    return factory(**kwargs)


def _resolve_ramp(value, side: str) -> RampModel:
    if value is None:
        return NoRamp()
    if isinstance(value, str):
        try:
            return make_ramp(value)
        except ValueError as exc:
            raise ValueError(f"{side}: {exc}") from None
    if isinstance(value, (NoRamp, RigidRamp, DeformableRamp)):
        return value
    raise ValueError(
        f"{side} must be a ramp model name ({', '.join(sorted(RAMP_MODELS))}) or a ramp model instance, "
        f"got {type(value).__name__}"
    )


# --------------------------------------------------------------------- contact
CONTACT_SCHEMES = ("impulse", "reference")
"""Time discretisations of the contact force (see the module docstring)."""


@dataclass(frozen=True, eq=False)
class ContactTrial:
    """Result of :meth:`RampContact.trial` for one step (not yet committed).

    Attributes
    ----------
    t_start_ns, t_ns : int
        Step start and end times (ns).
    lam_top_n, lam_bottom_n : float
        Contact multipliers (N, >= 0; eq. 2.49 sign).
    force_on_disk_n : float
        ``+lam_top - lam_bottom`` (N, +z positive): apply this at the disk ramp
        DOF (as ``F_impulsive`` in the ``impulse`` scheme, inside ``F_next`` in
        the ``reference`` scheme).
    force_on_top_ramp_n, force_on_bottom_ramp_n : float
        Reactions on the ramps (N, +z positive): ``-lam_top`` and ``+lam_bottom``.
    disk_disp_m : float
        Disk displacement at the ramp DOF once ``force_on_disk_n`` is applied (m).
    top_disp_m, bottom_disp_m : float
        Ramp displacements at the contact point (m); 0 for rigid or absent ramps.
    gap_top_m, gap_bottom_m : float
        ``g0 - (w_top - w_disk)`` and ``g0 - (w_disk - w_bottom)`` (m); ``inf``
        for an absent ramp.
    top_state, bottom_state : State or None
        Trial ramp states (deformable ramps only).
    converged : bool
        True when ``disk_force_n`` (the force already applied by the caller) equals
        ``force_on_disk_n`` within tolerance: no further pass is needed.
    applied_force_n : float
        The ``disk_force_n`` the trial was computed with (N).
    impulsive : bool
        True for the ``impulse`` scheme.
    """

    t_start_ns: int
    t_ns: int
    lam_top_n: float
    lam_bottom_n: float
    force_on_disk_n: float
    force_on_top_ramp_n: float
    force_on_bottom_ramp_n: float
    disk_disp_m: float
    top_disp_m: float
    bottom_disp_m: float
    gap_top_m: float
    gap_bottom_m: float
    top_state: Optional[State]
    bottom_state: Optional[State]
    converged: bool
    applied_force_n: float
    impulsive: bool

    @property
    def in_contact(self) -> bool:
        """True if either multiplier is positive."""
        return self.lam_top_n > 0.0 or self.lam_bottom_n > 0.0


def _solve_lcp(sides, w_d0: float, c_d: float, g0: float):
    """Exact LCP ``gap = q + A lam >= 0, lam >= 0, lam gap = 0`` for one or two ramps.

    For side i with sign s_i (-1 top, +1 bottom; the constraint is
    ``s_i (w_disk - w_ramp_i) <= g0``): ``w_disk = w_d0 - c_d sum_j s_j lam_j``,
    ``w_ramp_i = w_i + c_i s_i lam_i`` and ``gap_i = g0 - s_i (w_disk - w_ramp_i)``,
    so ``q_i = g0 - s_i (w_d0 - w_i)`` and ``A_ij = c_d s_i s_j + c_i delta_ij``
    (symmetric positive semidefinite).  Active sets are enumerated in the order
    {}, {i}, {both}; the first consistent one is returned (for a positive definite
    A exactly one is consistent).  Returns a list of multipliers (N).
    """
    k = len(sides)
    if k == 0:
        return []
    q = [g0 - s * (w_d0 - w) for (_, s, w, _) in sides]
    if all(qi >= 0.0 for qi in q):
        return [0.0] * k
    s = [sd[1] for sd in sides]
    c = [sd[3] for sd in sides]
    A = [[c_d * s[i] * s[j] + (c[i] if i == j else 0.0) for j in range(k)] for i in range(k)]
    candidates = []
    for i in range(k):
        if A[i][i] > 0.0:
            lam = [0.0] * k
            lam[i] = -q[i] / A[i][i]
            candidates.append(lam)
    if k == 2:
        det = A[0][0] * A[1][1] - A[0][1] * A[1][0]
        if det > 0.0:
            candidates.append([(-q[0] * A[1][1] + q[1] * A[0][1]) / det,
                               (-q[1] * A[0][0] + q[0] * A[1][0]) / det])
    best, best_violation = None, math.inf
    scale = g0 + abs(w_d0) + max(abs(sd[2]) for sd in sides) + 1e-300
    for lam in candidates:
        gap = [q[i] + sum(A[i][j] * lam[j] for j in range(k)) for i in range(k)]
        if min(lam) >= 0.0 and min(gap) >= 0.0:
            return lam
        violation = max(0.0, -min(gap), -min(lam) * max(A[i][i] for i in range(k))) / scale
        if violation < best_violation:
            best, best_violation = lam, violation
    if best is None or best_violation > 1e-9:
        raise ValueError(
            "ramp contact cannot be enforced: the disk penetrates a ramp but the disk and ramp "
            "compliances are zero; pass disk_compliance_m_per_n from NewmarkSolver.compliance "
            "with NewmarkParams.beta > 0"
        )
    return [max(x, 0.0) for x in best]


class RampContact:
    """Unilateral disk-ramp contact with committed ramp states.

    Parameters
    ----------
    gap_m : float
        Static clearance g0 (m), >= 0; default 100 um (section 4.2).
    top, bottom : str or ramp model
        Ramp on the slider's (-z) side of the disk, engaged by a positive shock,
        and ramp on the +z side, engaged by a negative shock (module docstring):
        a name in :data:`RAMP_MODELS` (``none``, ``rigid``, ``deformable``) or an
        instance.  The defaults, ``top="rigid"`` and ``bottom="none"``, give a
        rigid ramp on the slider's side and no ramp on the other side.
    scheme : str
        ``"impulse"`` (default): the contact force acts as an impulsive load
        (``NewmarkSolver.step(..., F_impulsive=...)``), contact work per step is
        ``-gap_n lam_{n+1} <= 0``.  ``"reference"``: the force is applied at
        ``t_{n+1}`` with Newmark weights exactly as in eq. 4.5; see the energy note
        in the module docstring.  Both enforce the constraint exactly and give the
        same displacement and velocity on any single contact step.
    t0_ns : int
        Initial time (ns).
    base_accel0_m_s2 : float
        Base acceleration at ``t0_ns`` (m/s^2), for consistent initial ramp states.
    force_rtol : float
        Relative tolerance on the contact force for ``converged``.
    disp_atol_m : float
        ``converged`` also holds when the force mismatch moves the disk by less than
        this (m); default 1e-17 m (1e-13 of the default gap, ~1000 times the
        round-off of a 100 um displacement in double precision).
    """

    def __init__(self, gap_m: float = DEFAULT_GAP_M, top="rigid", bottom="none", scheme: str = "impulse",
                 t0_ns: int = 0, base_accel0_m_s2: float = 0.0, force_rtol: float = 1e-9,
                 disp_atol_m: float = 1e-17):
        gap = _check_real(gap_m, "gap_m")
        if gap < 0.0:
            raise ValueError(f"gap_m must be >= 0 (static disk-ramp clearance g0 in m), got {gap}")
        if scheme not in CONTACT_SCHEMES:
            raise ValueError(f"unknown contact scheme {scheme!r}; valid schemes: {', '.join(CONTACT_SCHEMES)}")
        self._gap = gap
        self._scheme = scheme
        self._impulsive = scheme == "impulse"
        self._top = _resolve_ramp(top, "top")
        self._bottom = _resolve_ramp(bottom, "bottom")
        self._t_ns = _check_ns(t0_ns, "t0_ns", positive=False)
        a0 = _check_real(base_accel0_m_s2, "base_accel0_m_s2")
        self._force_rtol = _check_real(force_rtol, "force_rtol")
        self._disp_atol = _check_real(disp_atol_m, "disp_atol_m")
        if self._force_rtol < 0 or self._disp_atol < 0:
            raise ValueError("force_rtol and disp_atol_m must be >= 0")
        self._top_state = self._top.initial_state(self._t_ns, a0)
        self._bottom_state = self._bottom.initial_state(self._t_ns, a0)
        self._lam_top = 0.0
        self._lam_bottom = 0.0
        self._predict_cache = None

    # ------------------------------------------------------------- properties
    @property
    def gap_m(self) -> float:
        return self._gap

    @property
    def scheme(self) -> str:
        return self._scheme

    @property
    def impulsive(self) -> bool:
        """True for the ``impulse`` scheme: apply the disk force as ``F_impulsive``."""
        return self._impulsive

    @property
    def top(self) -> RampModel:
        return self._top

    @property
    def bottom(self) -> RampModel:
        return self._bottom

    @property
    def t_ns(self) -> int:
        """Time of the committed state (ns)."""
        return self._t_ns

    @property
    def top_state(self) -> Optional[State]:
        return self._top_state

    @property
    def bottom_state(self) -> Optional[State]:
        return self._bottom_state

    @property
    def top_disp_m(self) -> float:
        return self._top.displacement_m(self._top_state)

    @property
    def bottom_disp_m(self) -> float:
        return self._bottom.displacement_m(self._bottom_state)

    @property
    def lam_top_n(self) -> float:
        """Committed top multiplier (N)."""
        return self._lam_top

    @property
    def lam_bottom_n(self) -> float:
        """Committed bottom multiplier (N)."""
        return self._lam_bottom

    # ------------------------------------------------------------------ trial
    def trial(self, dt_ns: int, base_accel_m_s2: float, disk_disp_m: float, disk_force_n: float,
              disk_compliance_m_per_n: float) -> ContactTrial:
        """Solve the contact for the step ``t_ns -> t_ns + dt_ns`` from the structure's prediction.

        Parameters
        ----------
        dt_ns : int
            Step size (ns), the same the structure used.
        base_accel_m_s2 : float
            Base acceleration at the end of the step ``t_{n+1}`` (m/s^2).
        disk_disp_m : float
            Disk displacement at the ramp DOF after the structural step computed
            WITH ``disk_force_n`` applied at that DOF (m).
        disk_force_n : float
            Net ramp force the caller applied at the disk DOF in that step (N);
            0 in pass 1.
        disk_compliance_m_per_n : float
            One-step compliance of the disk DOF to the force as applied (m/N):
            ``NewmarkSolver.compliance(dt_ns, [d], t_s, impulsive=contact.impulsive)[0, 0]``.

        Returns
        -------
        ContactTrial
            Within the step the structure and ramps are linear, so the result is
            exact: ``disk = disk_disp_m + c_d (f_new - disk_force_n)``,
            ``ramp = free ramp + c_r reaction``.
        """
        dt_ns = _check_ns(dt_ns, "dt_ns", positive=True)
        a = _check_real(base_accel_m_s2, "base_accel_m_s2")
        w_applied = _check_real(disk_disp_m, "disk_disp_m")
        f_applied = _check_real(disk_force_n, "disk_force_n")
        c_d = _check_real(disk_compliance_m_per_n, "disk_compliance_m_per_n")
        if c_d < 0.0:
            raise ValueError(f"disk_compliance_m_per_n must be >= 0 (NewmarkSolver.compliance), got {c_d}")
        g0, imp = self._gap, self._impulsive
        w_d0 = w_applied - c_d * f_applied  # disk displacement without any ramp force
        # free ramp predictions do not depend on the disk inputs: reuse them across passes
        pkey = (self._t_ns, dt_ns, a)
        if self._predict_cache is not None and self._predict_cache[0] == pkey:
            sides = self._predict_cache[1]
        else:
            sides = []  # (key, sign s, w_free, c_r): constraint s (w_disk - w_ramp) <= g0
            if self._top.present:
                w, c = self._top.predict(self._top_state, dt_ns, a, imp)
                sides.append(("top", -1.0, w, c))
            if self._bottom.present:
                w, c = self._bottom.predict(self._bottom_state, dt_ns, a, imp)
                sides.append(("bottom", 1.0, w, c))
            self._predict_cache = (pkey, sides)
        lam = dict(zip((sd[0] for sd in sides), _solve_lcp(sides, w_d0, c_d, g0)))
        lam_top = lam.get("top", 0.0)
        lam_bottom = lam.get("bottom", 0.0)
        f_new = lam_top - lam_bottom  # force on the disk, -Q^T lam (eq. 2.49)
        top_state = self._top.advance(self._top_state, dt_ns, a, -lam_top, imp)
        bottom_state = self._bottom.advance(self._bottom_state, dt_ns, a, lam_bottom, imp)
        w_d = w_d0 + c_d * f_new
        w_top = self._top.displacement_m(top_state)
        w_bottom = self._bottom.displacement_m(bottom_state)
        gap_top = g0 - (w_top - w_d) if self._top.present else math.inf
        gap_bottom = g0 - (w_d - w_bottom) if self._bottom.present else math.inf
        df = abs(f_new - f_applied)
        converged = df == 0.0 or (
            c_d > 0.0 and (df <= self._force_rtol * max(abs(f_new), abs(f_applied)) or c_d * df <= self._disp_atol)
        )
        return ContactTrial(self._t_ns, self._t_ns + dt_ns, lam_top, lam_bottom, f_new, -lam_top, lam_bottom,
                            w_d, w_top, w_bottom, gap_top, gap_bottom, top_state, bottom_state, bool(converged),
                            f_applied, imp)

    # ----------------------------------------------------------------- commit
    def commit(self, trial: ContactTrial) -> None:
        """Make the trial ramp states (and multipliers) the committed ones.

        The trial must have been computed from the currently committed state
        (``trial.t_start_ns == self.t_ns``).  Committing a non-converged trial is
        allowed (the caller decides), but the structure must then have been
        stepped with ``trial.force_on_disk_n`` for consistency.
        """
        if not isinstance(trial, ContactTrial):
            raise ValueError(f"commit expects a ContactTrial, got {type(trial).__name__}")
        if trial.t_start_ns != self._t_ns:
            raise ValueError(
                f"trial starts at t_ns = {trial.t_start_ns} but the committed ramp state is at t_ns = {self._t_ns}; "
                "commit the trial of the current step (trials must be committed in order)"
            )
        self._top_state = trial.top_state
        self._bottom_state = trial.bottom_state
        self._lam_top = trial.lam_top_n
        self._lam_bottom = trial.lam_bottom_n
        self._t_ns = trial.t_ns
        self._predict_cache = None
