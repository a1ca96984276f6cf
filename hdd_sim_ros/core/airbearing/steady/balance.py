"""What one grid level of the steady flight solves: the loads of a pressure field at an
attitude (:class:`ForceBalance`), the balance problem of a level (:class:`LevelProblem`) and
its outcome (:class:`LevelResult`). Shared by the attitude Newton (:mod:`.attitude`), the
coupled Newton (:mod:`.coupled_newton`) and the slider dynamics, whose loads are the same."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hdd_sim_ros.core.airbearing.reynolds.disk_velocity import disk_velocity
from hdd_sim_ros.core.airbearing.reynolds.equation import ReynoldsSetup

__all__ = ["ForceBalance", "LevelProblem", "LevelResult"]


class ForceBalance:
    """Loads (F, M_pitch, M_roll) of a pressure field at an attitude, on one setup: the
    film pressure (and the interface forces, and with ``shear_moment`` the ABS shear force
    times the slider thickness) integrated about the load point (slider centre plus the
    load offsets). ``wP`` (3, n) maps P - 1 to the pressure's part.

    ``shear_moment`` None takes ``conditions.shear_moment`` (the loaded case's choice:
    ``operating.shear_moment`` of a design file, on for a CML import); True/False overrides it.
    """

    def __init__(self, setup, conditions, geometry, forces, shear_moment, velocity):
        g = setup.sampling.grid
        if shear_moment is None:
            shear_moment = bool(getattr(conditions, "shear_moment", False))
        self.setup, self.c, self.forces, self.shear = setup, conditions, forces, shear_moment
        self.g = g
        self.area = g.cv_area_m2()
        self.xlp = 0.5 * g.length_m + conditions.load_offset_x_m
        self.ylp = 0.5 * g.width_m + conditions.load_offset_y_m
        pa = setup.ambient_pa
        arm_x = (self.xlp - g.x_m)[None, :] * np.ones((g.ny, 1))
        arm_y = (self.ylp - g.y_m)[:, None] * np.ones((1, g.nx))
        if g.one_d:
            arm_y = np.zeros_like(arm_y)
        self.wP = pa * np.stack([self.area, self.area * arm_x, self.area * arm_y]).reshape(3, -1)
        s = setup.sampling
        self.sub_area = (self.area / g.sub_cell**2)[:, None, :, None]
        self.sub_arm_x = (self.xlp - s.cv_x_m)[None, None]
        self.sub_arm_y = np.zeros_like(s.cv_y_m)[:, :, None, None] if g.one_d else \
            (self.ylp - s.cv_y_m)[:, :, None, None]
        self.thickness = float(getattr(geometry, "thickness_m", 0.0))
        if shear_moment:
            if velocity is None:
                Un, Vn = disk_velocity(g.x_m[None, :], g.y_m[:, None], length_m=g.length_m,
                                       width_m=g.width_m, radius_m=conditions.radius_m,
                                       omega_rad_s=conditions.omega_rad_s,
                                       skew_rad=conditions.skew_rad)
            else:
                Un, Vn = velocity(g.x_m[None, :] + 0 * g.y_m[:, None], g.y_m[:, None] + 0 * g.x_m)
            self.Un, self.Vn = np.asarray(Un, float), np.asarray(Vn, float)

    def loads(self, P, theta):
        """(3,) (F, M_pitch, M_roll) in N, N m, N m."""
        out = self.wP @ (P - 1.0)
        if self.forces is not None:
            hs = self.setup.sampling.cv_gap_m(*theta)
            pint = np.asarray(self.forces.pressure_pa(hs), float) * self.sub_area
            out = out + np.array([pint.sum(), (pint * self.sub_arm_x).sum(),
                                  (pint * self.sub_arm_y).sum()])
        if self.shear and self.thickness > 0:
            fx, fy = self.shear_force(P, theta)
            out = out + np.array([0.0, -self.thickness * fx, -self.thickness * fy])
        return out

    def shear_force(self, P, theta):
        """ABS shear force (Fx, Fy) on the slider (N): Couette + Poiseuille."""
        h, slip, dpdx, dpdy = self._shear_terms(P, theta)
        mu = self.setup.viscosity_pa_s
        tx = mu * self.Un / (h + slip) - 0.5 * h * dpdx
        ty = mu * self.Vn / (h + slip) - 0.5 * h * dpdy
        return float(np.sum(tx * self.area)), float(np.sum(ty * self.area))

    def shear_force_derivative(self, P, theta) -> np.ndarray:
        """(2, 3) d(Fx, Fy)/d(fh, pitch, roll) of :meth:`shear_force` at fixed pressure
        (exact: the node gap is linear in the attitude)."""
        g = self.g
        h, slip, dpdx, dpdy = self._shear_terms(P, theta)
        mu = self.setup.viscosity_pa_s
        dtx = (-mu * self.Un / (h + slip) ** 2 - 0.5 * dpdx) * self.area
        dty = (-mu * self.Vn / (h + slip) ** 2 - 0.5 * dpdy) * self.area
        arm_x = (g.length_m - g.x_m)[None, :]
        arm_y = -(g.y_m - 0.5 * g.width_m)[:, None]
        return np.array([[d.sum(), (d * arm_x).sum(), (d * arm_y).sum()] for d in (dtx, dty)])

    def _shear_terms(self, P, theta):
        """Node gap, slip length, dp/dx and dp/dy (0 on a 1-D grid) of the shear force."""
        g, st = self.g, self.setup
        h = st.sampling.node_gap_m(*theta)
        p = P.reshape(g.ny, g.nx) * st.ambient_pa
        slip = 0.0 if st.slip == "continuum" else 2.0 * st.mean_free_path_m / P.reshape(h.shape)
        dpdx = np.gradient(p, g.x_m, axis=1)
        dpdy = 0.0 if g.one_d else np.gradient(p, g.y_m, axis=0)
        return h, slip, dpdx, dpdy


@dataclass(frozen=True, eq=False)
class LevelProblem:
    """The force and moment balance to solve on one grid level.

    setup, balance : the level's Reynolds setup and its :class:`ForceBalance`
    target : (3,) preload N, pitch torque N m, roll torque N m (0 on a 1-D grid)
    scale : (3,) force and moment scales of the balance residual (N, N m, N m)
    nun : attitude unknowns (3; 2 on a 1-D grid, which has no roll)
    tol, max_iter : tolerance on the scaled residual, iteration limit
    reynolds_tol : tolerance of the final pressure update (``solver.reynolds_tolerance``)
    """

    setup: ReynoldsSetup
    balance: ForceBalance
    target: np.ndarray
    scale: np.ndarray
    nun: int
    tol: float
    max_iter: int
    reynolds_tol: float = 1e-8

    @classmethod
    def build(cls, setup, balance, conditions, tol, max_iter, reynolds_tol=1e-8):
        """The level problem of ``conditions`` on ``setup``."""
        g = setup.sampling.grid
        one_d = g.one_d
        Fs = conditions.preload_n if conditions.preload_n > 0 else \
            1e-3 * setup.ambient_pa * g.length_m * g.width_m
        # CML's torque sign: a positive torque raises pitch (roll), the bearing balances it
        target = np.array([conditions.preload_n, -conditions.pitch_torque_nm,
                           0.0 if one_d else -conditions.roll_torque_nm])
        scale = np.array([Fs, Fs * g.length_m, Fs * g.length_m])
        return cls(setup, balance, target, scale, 2 if one_d else 3, tol, max_iter, reynolds_tol)


@dataclass(frozen=True, eq=False)
class LevelResult:
    """The outcome of one level: attitude ``theta`` (3,) m, rad, rad; nodal pressure ``P``
    (n,) / ambient (None if never solved); ``iterations``; ``converged`` and ``message``;
    ``jacobian`` the (3, 3) total derivative d(F, M_pitch, M_roll)/d(fh, pitch, roll) at
    the last iterate (None where the method formed none); ``evaluated`` False if not even
    the starting attitude could be solved."""

    theta: np.ndarray
    P: np.ndarray | None
    iterations: int
    converged: bool
    message: str
    jacobian: np.ndarray | None = None
    evaluated: bool = True
