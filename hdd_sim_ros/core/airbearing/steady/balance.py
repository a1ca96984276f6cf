"""What one grid level of the steady flight solves: the loads of a pressure field at an
attitude (:class:`ForceBalance`), the balance problem of a level (:class:`LevelProblem`) and
its outcome (:class:`LevelResult`). Shared by the attitude Newton (:mod:`.attitude`), the
coupled Newton (:mod:`.coupled_newton`) and the slider dynamics, whose loads are the same."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from hdd_sim_ros.core.airbearing.reynolds.disk_velocity import disk_velocity
from hdd_sim_ros.core.airbearing.reynolds.equation import ReynoldsSetup
from hdd_sim_ros.core.airbearing.reynolds.face_coefficients import smooth_mean_gaps, uses_exact_faces
from hdd_sim_ros.core.airbearing.reynolds.transient import TAYLOR_LIMIT

__all__ = ["ForceBalance", "LevelProblem", "LevelResult"]


class ForceBalance:
    """Loads (F, M_pitch, M_roll) of a pressure field at an attitude, on one setup: the
    film pressure (and the interface forces, and with ``shear_moment`` the ABS shear force
    times the slider thickness) integrated about the load point (slider centre plus the
    load offsets). ``wP`` (3, n) maps P - 1 to the pressure's part.

    ``shear_moment`` None takes ``conditions.shear_moment`` (the loaded case's choice:
    ``operating.shear_moment`` of a design file, on for a CML import); True/False overrides it.
    ``floor``: the gap floor of a time-dependent film (:class:`.gap_floor.FlooredFaces`),
    whose floored face integrals the Poiseuille shear then takes at and past contact.
    """

    def __init__(self, setup, conditions, geometry, forces, shear_moment, velocity, floor=None):
        g = setup.sampling.grid
        self.floor = floor   # a time-dependent film's gap floor (:class:`.gap_floor.FlooredFaces`) or None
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
            # Poiseuille part: -(1/2) p_a h_ref (P_b - P_a) hc times each face's extent across
            ys, yn = g.cv_bounds_y()
            xw, xe = g.cv_bounds_x()
            c = -0.5 * pa * setup.h_ref_m
            self._pois_x = c * (yn - ys)[:, None] * np.ones((1, g.nx - 1))
            self._pois_y = c * (xe - xw)[None, :] * np.ones((max(g.ny - 1, 0), 1))
            self._diff_x, self._diff_y = _node_differences(g.ny, g.nx)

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
        """ABS shear force (Fx, Fy) on the slider (N): Couette mu U / (h + slip) at the nodes
        plus Poiseuille -(1/2) int h grad p dA from the faces' strip integrals: on a
        node-to-node segment the pressure-driven flux is constant, so int h dp/ds ds =
        (p_b - p_a) h_ref hc (:func:`.face_coefficients.smooth_mean_gaps`). A node gap times
        a nodal pressure gradient is first order and wrong at a step, where the pressure
        drop sits on the thin side: on the pico taper-flat (adaptive 129 x 129) it gave
        Fy = -13.2 uN (-6.2 on 257) where the strip integrals give +0.1 uN."""
        h, slip = self._couette_terms(P, theta)
        mu = self.setup.viscosity_pa_s
        (px, py), _ = self._poiseuille(P, theta, derivatives=False)
        return (float(np.sum(mu * self.Un / (h + slip) * self.area)) + px,
                float(np.sum(mu * self.Vn / (h + slip) * self.area)) + py)

    def poiseuille_force(self, P, theta):
        """The pressure-driven part of :meth:`shear_force`, (Fx, Fy) in N."""
        return self._poiseuille(P, theta, derivatives=False)[0]

    def shear_force_derivative(self, P, theta) -> np.ndarray:
        """(2, 3) d(Fx, Fy)/d(fh, pitch, roll) of :meth:`shear_force` at fixed pressure
        (exact: the node gap is linear in the attitude, the strip integrals have exact
        derivatives)."""
        g = self.g
        h, slip = self._couette_terms(P, theta)
        mu = self.setup.viscosity_pa_s
        arm_x = (g.length_m - g.x_m)[None, :]
        arm_y = -(g.y_m - 0.5 * g.width_m)[:, None]
        out = []
        for U in (self.Un, self.Vn):
            d = -mu * U / (h + slip) ** 2 * self.area
            out.append([d.sum(), (d * arm_x).sum(), (d * arm_y).sum()])
        return np.array(out) + self._poiseuille(P, theta, derivatives=True)[1]

    def pressure_weights(self, P, theta) -> np.ndarray:
        """(3, n) d(F, M_pitch, M_roll)/dP at (P, theta): ``wP``, plus with the shear moment
        the slider thickness times the shear force's pressure derivative (the Poiseuille
        part is linear in P; the slip length 2 lambda / P makes the Couette part depend on
        it too). The coupled Newton's and the stiffness's load Jacobian."""
        if not (self.shear and self.thickness > 0):
            return self.wP
        st = self.setup
        h, slip = self._couette_terms(P, theta)
        hcx, hcy, _dx, _dy = self._mean_gaps(theta)
        dF = [self._diff_x.T @ (self._pois_x * hcx).ravel(), self._diff_y.T @ (self._pois_y * hcy).ravel()]
        if st.slip != "continuum":
            k = (st.viscosity_pa_s * slip / P.reshape(h.shape) / (h + slip) ** 2 * self.area).ravel()
            dF = [dF[0] + k * self.Un.ravel(), dF[1] + k * self.Vn.ravel()]
        w = self.wP.copy()
        w[1] -= self.thickness * dF[0]
        w[2] -= self.thickness * dF[1]
        return w

    def _couette_terms(self, P, theta):
        """Node gap (m) and slip length (m; 0 in the continuum) of the Couette shear."""
        st = self.setup
        h = st.sampling.node_gap_m(*theta)
        slip = 0.0 if st.slip == "continuum" else 2.0 * st.mean_free_path_m / P.reshape(h.shape)
        return h, slip

    def _poiseuille(self, P, theta, derivatives):
        """Poiseuille shear (Fx, Fy) (N) and, with ``derivatives``, its (2, 3) attitude
        derivative at fixed P (else None)."""
        wx = self._pois_x * (self._diff_x @ P).reshape(self._pois_x.shape)
        wy = self._pois_y * (self._diff_y @ P).reshape(self._pois_y.shape)
        hcx, hcy, dhcx, dhcy = self._mean_gaps(theta, derivatives)
        force = (float(np.sum(wx * hcx)), float(np.sum(wy * hcy)))
        if not derivatives:
            return force, None
        return force, np.stack([np.einsum("kij,ij->k", dhcx, wx), np.einsum("kij,ij->k", dhcy, wy)])

    def _mean_gaps(self, theta, derivatives=False):
        """(hcx, hcy, dhcx, dhcy) of :func:`.face_coefficients.smooth_mean_gaps` at
        ``theta`` (at contact on the film's floored gap): the Taylor expansion about the last
        exact face integrals with derivatives (the Reynolds coefficients' own, on the
        sampling) when ``theta`` moves the gap at the slider's ends by less than
        TAYLOR_LIMIT h_ref from them, as the transient film's coefficients do (a time step's
        later Newton trials); else exact (the d's None unless ``derivatives``)."""
        theta = np.asarray(theta, float)
        setup, f, g = self.setup, self.floor, self.g
        if f is not None and f.lowest_gap_m(theta) < f.floor_m:   # at contact: the film's floored gap
            setup = f.floored_setup()
        s = setup.sampling
        last = s.last_face_integrals(setup.h_ref_m) if uses_exact_faces(s) else None
        if last is not None:
            d = theta - last[0]
            if abs(d[0]) + abs(d[1]) * g.length_m + abs(d[2]) * g.width_m < TAYLOR_LIMIT * setup.h_ref_m:
                _g3x, hcx, _g3y, hcy, _dgx, dhcx, _dgy, dhcy = last[1]
                return hcx + np.tensordot(d, dhcx, axes=1), hcy + np.tensordot(d, dhcy, axes=1), dhcx, dhcy
        if not derivatives:
            return (*smooth_mean_gaps(setup, *theta), None, None)
        return smooth_mean_gaps(setup, *theta, derivatives=True)


def _node_differences(ny, nx):
    """Sparse (x faces, nodes) and (y faces, nodes) operators P -> P_b - P_a, the faces
    in the (ny, nx-1) and (ny-1, nx) row-major order of the strip integrals."""
    idx = np.arange(ny * nx).reshape(ny, nx)

    def op(a, b):
        m = a.size
        rows = np.r_[np.arange(m), np.arange(m)]
        return sp.csr_matrix((np.r_[-np.ones(m), np.ones(m)], (rows, np.r_[a.ravel(), b.ravel()])),
                             shape=(m, ny * nx))
    return op(idx[:, :-1], idx[:, 1:]), op(idx[:-1, :], idx[1:, :])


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
