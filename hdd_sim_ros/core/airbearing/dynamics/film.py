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
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hdd_sim_ros.core.airbearing.reynolds.grid import Grid, make_grid
from hdd_sim_ros.core.airbearing.reynolds.transient import TransientReynolds
from hdd_sim_ros.core.airbearing.steady.attitude import AttitudeResult, build_setup
from hdd_sim_ros.core.airbearing.steady.balance import ForceBalance
from hdd_sim_ros.core.airbearing.steady.coupled_newton import min_gap

__all__ = ["FilmLoads", "TransientFilm", "generalized_load_map"]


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
    """

    theta: np.ndarray
    Q: np.ndarray
    jacobian: np.ndarray
    loads: np.ndarray
    min_gap_m: float
    min_gap_xy_m: tuple
    positive_force_n: float
    negative_force_n: float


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
    shear_moment : the ABS shear force times the slider thickness in the moments
    exact_jacobian : refactor the pressure Jacobian for every trial's dQ/dtheta (exact
        Newton) instead of reusing the kept LU (quasi-Newton, cheaper)
    """

    def __init__(self, geometry, conditions, steady: AttitudeResult, grid=None, scheme: str = "tvd",
                 forces=None, shear_moment: bool = False, velocity=None, exact_jacobian: bool = False):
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
        self.balance = ForceBalance(self.setup, conditions, geometry, forces, shear_moment, velocity)
        self.reynolds = TransientReynolds(self.setup, conditions.omega_rad_s, self.theta_s, P0)
        self.R = generalized_load_map(grid.length_m, grid.width_m, self.balance.xlp, self.balance.ylp)
        self._direct = forces is not None or (shear_moment and self.balance.thickness > 0)
        self.exact_jacobian = bool(exact_jacobian)
        self.ambient_pa = conditions.air.ambient_pa
        self.area = grid.cv_area_m2().ravel()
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
        """(F, M_pitch, M_roll) of pressure P (p/p_a) at attitude theta."""
        return self.balance.loads(P, theta)

    def trial(self, dt_s: float, theta) -> FilmLoads:
        """The film's loads at ``theta`` a step ``dt_s`` after the committed state."""
        theta = np.asarray(theta, float)
        hmin, hxy = min_gap(self.setup, theta)
        if not hmin > 0:
            raise ValueError(f"the slider touches the disk (minimum clearance {hmin:.4g} m at "
                             f"({hxy[0]:.4g}, {hxy[1]:.4g}) m); the film alone has no contact model")
        sol = self.reynolds.trial(dt_s, theta)
        loads = self.loads_at(theta, sol.P)
        dP = self.reynolds.sensitivities(exact=self.exact_jacobian)
        dloads = self.balance.wP @ dP
        if self._direct:   # interface forces and shear depend on the gap at fixed pressure
            dloads = dloads + self._direct_derivative(theta, sol.P, loads)
        dp = (sol.P - 1.0) * self.ambient_pa * self.area
        out = FilmLoads(theta, self.R @ loads, self.R @ dloads, loads, float(hmin), hxy,
                        float(np.sum(np.maximum(dp, 0.0))), float(np.sum(np.minimum(dp, 0.0))))
        self._trial = out
        return out

    def _direct_derivative(self, theta, P, loads) -> np.ndarray:
        """(3, 3) d loads/d theta at fixed pressure, by forward differences."""
        g = self.grid
        steps = 1e-6 * np.array([theta[0], theta[0] / g.length_m, theta[0] / g.width_m])
        out = np.zeros((3, 3))
        for k in range(3):
            th = theta.copy()
            th[k] += steps[k]
            out[:, k] = (self.loads_at(th, P) - loads) / steps[k]
        return out

    def commit(self) -> FilmLoads:
        """Keep the last trial as the new time level; returns its loads."""
        if self._trial is None:
            raise RuntimeError("commit: no trial step to commit")
        self.reynolds.commit()
        self.committed, self._trial = self._trial, None
        return self.committed
