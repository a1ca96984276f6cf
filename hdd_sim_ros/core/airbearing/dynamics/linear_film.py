"""The film linearized at its steady flight, with the interface of :class:`.film.TransientFilm`.

``Q = Q_static + R S (theta - theta_s)``: S the steady flight's total stiffness
d(F, M_pitch, M_roll)/d(fh, pitch, roll) (:attr:`..steady.attitude.AttitudeResult.stiffness`),
R the map to the forces conjugate to the gap coordinates
(:func:`.film.generalized_load_map`). No squeeze term: the linear stand-in a drive YAML can
carry in its stiffness matrix (``air_bearing``), served over the two-way coupling instead, so
the coupled graph can be checked against it exactly.
"""
from __future__ import annotations

import numpy as np

from hdd_sim_ros.core.airbearing.dynamics.film import FilmLoads, generalized_load_map
from hdd_sim_ros.core.airbearing.reynolds.grid import make_grid
from hdd_sim_ros.core.airbearing.steady.attitude import AttitudeResult, build_setup
from hdd_sim_ros.core.airbearing.steady.coupled_newton import min_gap

__all__ = ["LinearFilm"]


class LinearFilm:
    """Linearized film (module docstring); ``steady`` on a uniform (nx, ny) grid."""

    def __init__(self, geometry, conditions, steady: AttitudeResult, scheme: str = "tvd"):
        if not np.all(np.isfinite(steady.stiffness)):
            raise ValueError("steady: the flight has no stiffness to linearize with")
        grid = make_grid(geometry, *steady.grid)
        self.theta_s = np.array([steady.fh_m, steady.pitch_rad, steady.roll_rad])
        self.setup = build_setup(geometry, conditions, grid, float(self.theta_s[0]), scheme=scheme)
        x_lp = 0.5 * grid.length_m + conditions.load_offset_x_m
        y_lp = 0.5 * grid.width_m + conditions.load_offset_y_m
        self.R = generalized_load_map(grid.length_m, grid.width_m, x_lp, y_lp)
        self.S = np.asarray(steady.stiffness, float)
        self.static = np.array([steady.load_n, steady.pitch_moment_nm, steady.roll_moment_nm])
        self.Q_static = self.R @ self.static
        self._parts = (steady.positive_force_n, steady.negative_force_n)
        self._pressure = steady.pressure_pa
        self._trial = None

    def pressure_pa(self) -> np.ndarray:
        """The steady pressure map (ny, nx), Pa: the linear film does not change it."""
        return self._pressure

    def trial(self, dt_s: float, theta) -> FilmLoads:
        theta = np.asarray(theta, float)
        loads = self.static + self.S @ (theta - self.theta_s)
        hmin, hxy = min_gap(self.setup, theta)
        self._trial = FilmLoads(theta, self.R @ loads, self.R @ self.S, loads, float(hmin), hxy, *self._parts)
        return self._trial

    def commit(self) -> FilmLoads:
        out, self._trial = self._trial, None
        return out
