"""The transient air bearing as a force element of a structural integrator.

A coupled op-shock integrator (reference Fig. 2.16) owns the slider's motion; the film
only answers, for a trial attitude at the end of a step, with its loads and their
derivative. :class:`TransientFilm` does that on the transient Reynolds equation
(:mod:`..reynolds.transient`, BDF2 squeeze term) with the interface forces:

1. ``trial(dt_s, theta)`` -> :class:`FilmLoads`: the generalized forces ``Q`` conjugate
   to the gap coordinates ``theta = (fh, pitch, roll)`` (fh at the trailing-edge centre;
   the gap ``h = fh + pitch (L - x) - roll (y - W/2)``), so that the virtual work of the
   film pressure is ``Q . d theta``::

       Q = (F, M_pitch + (L - x_lp) F, M_roll + (W/2 - y_lp) F)

   with (F, M_pitch, M_roll) the loads of :class:`..steady.balance.ForceBalance` about
   the load point (x_lp, y_lp); ``dQ/dtheta`` (3, 3) at that trial with the squeeze term
   (the film's stiffness and damping for this step size in one matrix); the minimum
   clearance and where it is; the positive and sub-ambient parts of the film force.
2. Any number of trials of one step, each from the committed history; ``commit()`` keeps
   the last one.

``Q_static`` are the loads of the steady flight the film starts from: they balance the
suspension's preload and torques, so a structure loaded with ``Q - Q_static`` is at rest
at the steady attitude.

From contact to large gaps (issue 9, items 4 and 8):

* pulled micrometres away the film stays valid (the pressure returns to ambient and the
  loads to ~0); there is no upper limit on the gap;
* at and past contact the Reynolds step sees the floored gap ``max(h, gap_floor_m)``
  (:mod:`..reynolds.gap_floor`) and a contact pressure acts where the gap is below the
  floor: the design's Greenwood-Williamson asperity contact when ``forces.contact`` is on
  (as everywhere), otherwise the stiff default law
  :class:`..reynolds.interface_forces.PenaltyContact` (or the ``contact`` given). Both
  are in ``Q`` and in ``dQ/dtheta`` (the contact stiffness, analytic), so a Newton
  iteration on theta converges through contact; :class:`FilmLoads` reports the contact
  force, the area below the floor and the contact pressure's centroid;
* a step that cannot be taken raises :class:`FilmStepFailed` (step, attitude, residual;
  nothing committed): cut the step and retry. ``FilmLoads.Q_noise`` is the uncertainty of
  ``Q`` that the pressure tolerance leaves, the floor for a coupled convergence test.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hdd_sim_ros.core.airbearing.reynolds.gap_floor import GAP_FLOOR_M
from hdd_sim_ros.core.airbearing.reynolds.grid import Grid, make_grid
from hdd_sim_ros.core.airbearing.reynolds.interface_forces import CONTACT_FLOOR_M, PenaltyContact
from hdd_sim_ros.core.airbearing.reynolds.transient import FilmStepFailed, TransientReynolds
from hdd_sim_ros.core.airbearing.steady.attitude import AttitudeResult, build_setup
from hdd_sim_ros.core.airbearing.steady.balance import ForceBalance
from hdd_sim_ros.core.airbearing.steady.coupled_newton import min_gap, pressure_weights

__all__ = ["FilmLoads", "FilmStepFailed", "TransientFilm", "generalized_load_map", "GW_REACH_SIGMA"]

GW_REACH_SIGMA = 10.0
"""The Greenwood-Williamson contact force is reported from the sub-points closer than this
many asperity sigmas (F_3/2(10) ~ 1e-24: nothing farther counts)."""


@dataclass(frozen=True)
class FilmLoads:
    """The film's answer to one trial attitude (SI).

    theta : (3,) fh m, pitch rad, roll rad of the trial
    Q : (3,) generalized forces conjugate to theta (N, N m, N m; F > 0 pushes the slider
        away from the disk)
    jacobian : (3, 3) dQ/dtheta at this trial, squeeze term of this step included
    loads : (3,) (F, M_pitch, M_roll) about the load point, air bearing + interface forces
    min_gap_m, min_gap_xy_m : the smallest clearance and its (x, y) on the slider
    positive_force_n, negative_force_n : the film's above- and sub-ambient parts of F
    contact_force_n : the asperity / default contact part of F (N, >= 0; 0 without contact)
    contact_area_m2 : the area where the gap is below the contact floor (m^2)
    contact_xy_m : the centroid (x, y) of the contact pressure (m), None without contact
    Q_noise : (3,) the uncertainty of Q the pressure tolerance leaves (N, N m, N m): a
        coupled convergence test on Q should not ask for less
    floored : the Reynolds step saw the floored gap somewhere
    """

    theta: np.ndarray
    Q: np.ndarray
    jacobian: np.ndarray
    loads: np.ndarray
    min_gap_m: float
    min_gap_xy_m: tuple
    positive_force_n: float
    negative_force_n: float
    contact_force_n: float = 0.0
    contact_area_m2: float = 0.0
    contact_xy_m: tuple | None = None
    Q_noise: np.ndarray | None = None
    floored: bool = False


def generalized_load_map(length_m: float, width_m: float, x_lp_m: float, y_lp_m: float) -> np.ndarray:
    """(3, 3) R with Q = R (F, M_pitch, M_roll): loads about the load point to the forces
    conjugate to (fh, pitch, roll) (module docstring)."""
    return np.array([[1.0, 0.0, 0.0], [length_m - x_lp_m, 1.0, 0.0], [0.5 * width_m - y_lp_m, 0.0, 1.0]])


class TransientFilm:
    """The film under a slider whose attitude a structure prescribes (module docstring).

    Parameters
    ----------
    geometry, conditions : as for :func:`..steady.attitude.solve_attitude`
    steady : :class:`..steady.attitude.AttitudeResult` on ``grid`` (the starting flight)
    grid : (nx, ny) or a :class:`..reynolds.grid.Grid`; the steady result's grid by default
    scheme : Reynolds face flux
    forces : interface forces (the steady flight's), or None
    shear_moment : the ABS shear force times the slider thickness in the moments; None: the
        conditions' ``shear_moment`` (the design's choice, as the steady flight)
    exact_jacobian : refactor the pressure Jacobian for every trial's dQ/dtheta (exact
        Newton) instead of reusing the kept LU (quasi-Newton, cheaper)
    gap_floor_m : the floor of the gap the Reynolds steps see (m; None: no floor, a trial at
        a gap <= 0 fails)
    contact : the contact law where ``forces`` has no asperity contact (an object with
        ``pressure_pa(gap_m)``, ``dpressure_dgap(gap_m)`` and ``floor_m``); default
        :class:`..reynolds.interface_forces.PenaltyContact` at the gap floor
    """

    def __init__(self, geometry, conditions, steady: AttitudeResult, grid=None, scheme: str = "tvd",
                 forces=None, shear_moment: bool | None = None, velocity=None, exact_jacobian: bool = False,
                 gap_floor_m: float | None = GAP_FLOOR_M, contact=None):
        if grid is None:
            grid = steady.grid
        if not isinstance(grid, Grid):
            nx, ny = (int(v) for v in grid)
            grid = make_grid(geometry, nx, ny)
        if steady.grid != (grid.nx, grid.ny):
            raise ValueError(f"steady: computed on grid {steady.grid}, need {(grid.nx, grid.ny)}")
        self.grid = grid
        self.theta_s = np.array([steady.fh_m, steady.pitch_rad, steady.roll_rad])
        P0 = (steady.pressure_pa / conditions.air.ambient_pa).ravel()
        self.setup = build_setup(geometry, conditions, grid, float(self.theta_s[0]), velocity=velocity, scheme=scheme)
        self.reynolds = TransientReynolds(self.setup, conditions.omega_rad_s, self.theta_s, P0,
                                          gap_floor_m=gap_floor_m)
        self.balance = ForceBalance(self.setup, conditions, geometry, forces, shear_moment, velocity,
                                    floor=self.reynolds.floor)
        self.R = generalized_load_map(grid.length_m, grid.width_m, self.balance.xlp, self.balance.ylp)
        self.forces = forces
        self.gw = forces is not None and bool(getattr(forces, "contact", False))
        if self.gw:
            self.contact = None   # the design's asperity contact, inside the interface forces
        elif contact is not None:
            self.contact = contact
        else:
            self.contact = PenaltyContact(floor_m=CONTACT_FLOOR_M if gap_floor_m is None else gap_floor_m)
        self.contact_floor_m = float(getattr(forces, "asperity_sigma_m", 0.0)) * GW_REACH_SIGMA if self.gw \
            else float(self.contact.floor_m)
        self._shear = bool(self.balance.shear and self.balance.thickness > 0)
        self.exact_jacobian = bool(exact_jacobian)
        self.ambient_pa = conditions.air.ambient_pa
        self.area = grid.cv_area_m2().ravel()
        s = self.setup.sampling
        self._dh = (1.0, s.cv_ax[None, None], -s.cv_ay[:, :, None, None])   # d gap/d theta at the CV sub-points
        self._arms = (1.0, self.balance.sub_arm_x, self.balance.sub_arm_y)
        self._noise = np.abs(self.R) @ np.abs(self.balance.wP).sum(axis=1)   # Q per unit error of P
        self.static = self.loads_at(self.theta_s, self.reynolds.P)
        self.Q_static = self.R @ self.static
        self.committed = None   # FilmLoads of the last committed step (None: the steady flight)
        self._trial = None

    @property
    def P(self) -> np.ndarray:
        """Committed pressure p/p_a, (ny*nx,)."""
        return self.reynolds.P

    def pressure_pa(self) -> np.ndarray:
        """Committed pressure map, (ny, nx) Pa."""
        return self.reynolds.P.reshape(self.grid.ny, self.grid.nx) * self.ambient_pa

    def loads_at(self, theta, P) -> np.ndarray:
        """(F, M_pitch, M_roll) of pressure P (p/p_a) at attitude theta, contact included."""
        loads = self.balance.loads(P, theta)
        if self.contact is not None:
            h = self.setup.sampling.cv_gap_m(*theta)
            if h.min() < self.contact.floor_m:
                loads = loads + self._surface_loads(self.contact.pressure_pa(h))
        return loads

    def trial(self, dt_s: float, theta) -> FilmLoads:
        """The film's loads at ``theta`` a step ``dt_s`` after the committed state.

        Raises :class:`FilmStepFailed` (nothing committed) if the step cannot be taken."""
        theta = np.asarray(theta, float)
        self._trial = None   # a failed trial leaves nothing to commit
        if theta.shape != (3,) or not np.all(np.isfinite(theta)):
            raise FilmStepFailed("the attitude is not three finite numbers", dt_s, np.resize(theta, 3))
        hmin, hxy = min_gap(self.setup, theta)
        sol = self.reynolds.trial(dt_s, theta)
        loads = self.balance.loads(sol.P, theta)
        dP = self.reynolds.sensitivities(exact=self.exact_jacobian)
        dloads = pressure_weights(self.balance, sol.P, theta) @ dP
        h = None
        if self.forces is not None:   # interface forces depend on the gap at fixed pressure
            h = self.setup.sampling.cv_gap_m(*theta)
            dloads = dloads + self._surface_derivative(np.asarray(self.forces.dpressure_dgap(h), float))
        if self._shear:
            dloads = dloads + self._shear_derivative(theta, sol.P)
        contact = (0.0, 0.0, None)
        if hmin < self.contact_floor_m:
            h = self.setup.sampling.cv_gap_m(*theta) if h is None else h
            below = h < (self.contact.floor_m if self.contact is not None else self.reynolds_floor_m)
            if self.contact is not None:
                pc = self.contact.pressure_pa(h)
                loads = loads + self._surface_loads(pc)
                dloads = dloads + self._surface_derivative(self.contact.dpressure_dgap(h))
            else:
                near = h < self.contact_floor_m
                pc = np.zeros(h.shape)
                pc[near] = self.forces.contact_pa(h[near])
            contact = self._contact_summary(pc, below)
        dp = (sol.P - 1.0) * self.ambient_pa * self.area
        noise = self._noise * (self.reynolds.tol + 4.0 * np.finfo(float).eps * float(np.max(np.abs(sol.P))))
        out = FilmLoads(theta, self.R @ loads, self.R @ dloads, loads, float(hmin), hxy,
                        float(np.sum(np.maximum(dp, 0.0))), float(np.sum(np.minimum(dp, 0.0))),
                        *contact, noise, bool(self.reynolds.info.floored))
        self._trial = out
        return out

    @property
    def reynolds_floor_m(self) -> float:
        """The gap floor of the Reynolds steps (m; 0 without one)."""
        return 0.0 if self.reynolds.floor is None else self.reynolds.floor.floor_m

    def _surface_loads(self, p) -> np.ndarray:
        """(F, M_pitch, M_roll) of a pressure p (Pa) on the CV sub-points, (ny, m, nx, m)."""
        pa = p * self.balance.sub_area
        return np.array([pa.sum(), (pa * self._arms[1]).sum(), (pa * self._arms[2]).sum()])

    def _surface_derivative(self, dp) -> np.ndarray:
        """(3, 3) d loads/d theta of a gap-dependent pressure with dp/dh ``dp`` (Pa/m) on the
        CV sub-points: sum dp/dh dh/dtheta_k arm_i dA."""
        pa = dp * self.balance.sub_area
        out = np.empty((3, 3))
        for i, arm in enumerate(self._arms):
            pi = pa * arm
            for k, w in enumerate(self._dh):
                out[i, k] = (pi * w).sum()
        return out

    def _contact_summary(self, pc, below) -> tuple:
        """(contact force N, area below the floor m^2, centroid (x, y) m or None)."""
        pa = pc * self.balance.sub_area
        force = float(pa.sum())
        area = float((below * self.balance.sub_area).sum())
        if not force > 0:
            return 0.0, area, None
        s = self.setup.sampling
        x = float((pa * s.cv_x_m[None, None]).sum()) / force
        y = float((pa * s.cv_y_m[:, :, None, None]).sum()) / force
        return force, area, (x, y)

    def _shear_derivative(self, theta, P) -> np.ndarray:
        """(3, 3) d loads/d theta of the shear moment (slider thickness times the ABS shear
        force) at fixed pressure."""
        d = self.balance.shear_force_derivative(P, theta)
        return np.vstack([np.zeros(3), -self.balance.thickness * d])

    def commit(self) -> FilmLoads:
        """Keep the last trial as the new time level; returns its loads."""
        if self._trial is None:
            raise RuntimeError("commit: no trial step to commit")
        self.reynolds.commit()
        self.committed, self._trial = self._trial, None
        return self.committed
