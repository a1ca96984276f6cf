"""Slider dynamics on the air bearing: the 3-DOF rigid slider of reference eqs. 5.20-5.22
advanced in time together with the transient Reynolds equation (:mod:`.transient`).

Coordinates q = (h_lp, pitch, roll): the gap at the load point (x_lp, y_lp) and the two
angles, so the air-bearing loads of :class:`..steady.balance.ForceBalance` (force and moments about
the load point) are their conjugate generalized forces; the slider's centre of mass is
taken at the load point. The gap anywhere is ``h = h_lp + pitch (x_lp - x) - roll (y - y_lp)``
(the attitude's fh, at the trailing-edge centre, follows). Equations of motion::

    M q'' + C q' + K (q - q_s) = Loads(q, t) - (preload, pitch torque, roll torque) + f(t)

with M = diag(m, I_pitch, I_roll), C and K the suspension's (gimbal) damping and
stiffness about the steady attitude q_s, Loads the air-bearing (and interface) force and
moments; at q_s the loads balance the suspension's preload and torques, so this is eq.
5.20-5.22 with the steady pressure subtracted. Time stepping: Newmark average
acceleration (beta 1/4, gamma 1/2) for the slider, BDF2 for the pressure; per step a
Newton iteration on q with the exact pressure sensitivity dP/dq of the step (squeeze
term included) as the air-bearing part of the Jacobian, until the update is below
``tol`` times the step's own motion q_{n+1} - q_n (sub-nanometre vibrations are resolved
as well as large ones) -- or below what round-off allows (issue 9, item 8): the residual
is known only to the pressure's tolerance and the round-off of its terms, so an update
smaller than ``NOISE_FACTOR`` times |J^-1| times that uncertainty is converged (a test
below it would cycle between iterates ~1e-19 m apart). A step that does not converge in
``max_iter``, or whose Jacobian is singular, raises
:class:`..reynolds.transient.FilmStepFailed` (nothing committed; cut dt and retry).

Bit-patterned media (issue 13): ``conditions.disk_pattern`` a :class:`..bpm.BitPattern`
flies the homogenized film of the moving disk (reference eq. 5.12; :mod:`.transient`), a
:class:`..bpm.zones.ZonedDisk` moves its zones under the slider with time (reference 6.2);
the steady start is the flight with the zones where they are at t = 0. A pattern taller
than the steady flying height (its minimum gap) is refused by name: the homogenized film
is the model of islands below the slider's lowest point.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hdd_sim_ros.core.integrate.newmark import NewmarkParams
from hdd_sim_ros.core.validate import require_positive

from hdd_sim_ros.core.airbearing.steady.attitude import AttitudeResult, build_setup, solve_attitude
from hdd_sim_ros.core.airbearing.steady.balance import ForceBalance
from hdd_sim_ros.core.airbearing.reynolds.grid import Grid, make_grid
from hdd_sim_ros.core.airbearing.reynolds.transient import FilmStepFailed, TransientReynolds

ALTIC_DENSITY_KG_M3 = 4250.0
"""Density of the Al2O3-TiC (AlTiC) slider body, kg/m^3 (commonly quoted 4.2-4.3 g/cm^3)."""

NEWMARK = NewmarkParams()
"""Average acceleration (the structural integrator's default: :class:`~hdd_sim_ros.core.integrate.newmark.NewmarkParams`)."""
ROUNDING = 1e-12
"""Updates below ROUNDING times (fh, fh/L, fh/W) count as converged whatever the step's motion."""
NOISE_FACTOR = 8.0
"""Updates below NOISE_FACTOR times the update the residual's own uncertainty makes
(|J^-1| (tolerance of the pressure and round-off of the residual's terms)) count as converged."""
EPS = float(np.finfo(float).eps)


def check_pattern(conditions, min_gap_m: float, geometry=None) -> None:
    """ValueError naming the field if a pattern of ``conditions.disk_pattern`` (or of one of
    its zones) is taller than ``min_gap_m`` (the steady flying height), or a zoned disk was
    built for another slider frame."""
    pattern = getattr(conditions, "disk_pattern", None)
    if pattern is None:
        return
    if hasattr(pattern, "zones"):
        if geometry is not None:
            pattern.check_frame(geometry.length_m, geometry.width_m, conditions.radius_m, conditions.skew_rad,
                                conditions.omega_rad_s)
        items = [(f"operating.disk_zones[{k}].pattern", z.pattern) for k, z in enumerate(pattern.zones)]
    else:
        items = [("operating.disk_pattern", pattern)]
    for where, p in items:
        if p is not None and p.height_m > min_gap_m:
            raise ValueError(f"{where}.height_nm: {p.height_m * 1e9:g} nm is taller than the flying height "
                             f"(steady minimum gap {min_gap_m * 1e9:.3f} nm); the homogenized film needs "
                             f"islands lower than the slider's lowest point")


class SliderContact(ValueError):
    """The slider touched the disk (a gap <= 0): the film alone cannot model contact."""


@dataclass(frozen=True)
class SliderBody:
    """Inertia and suspension of the slider (SI).

    mass_kg; pitch_inertia_kg_m2, roll_inertia_kg_m2 : about the load point
    stiffness : (k_z N/m, k_pitch N m/rad, k_roll N m/rad) of the suspension/gimbal
    damping : (c_z N s/m, c_pitch N m s/rad, c_roll N m s/rad)
    """

    mass_kg: float
    pitch_inertia_kg_m2: float
    roll_inertia_kg_m2: float
    stiffness: tuple = (0.0, 0.0, 0.0)
    damping: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        for name in ("mass_kg", "pitch_inertia_kg_m2", "roll_inertia_kg_m2"):
            require_positive(f"slider body {name}", getattr(self, name))
        for name in ("stiffness", "damping"):
            values = np.asarray(getattr(self, name), float)
            if values.shape != (3,) or not np.all(np.isfinite(values)) or np.any(values < 0):
                raise ValueError(f"slider body {name}: need three numbers >= 0 (z, pitch, roll), "
                                 f"got {getattr(self, name)!r}")

    @classmethod
    def block(cls, geometry, density_kg_m3: float = ALTIC_DENSITY_KG_M3, **suspension):
        """A rectangular block L x W x t of the slider's dimensions (centre of mass at the
        centre); ``suspension``: ``stiffness``, ``damping``."""
        L, W, t = geometry.length_m, geometry.width_m, float(getattr(geometry, "thickness_m", 0.0))
        if not t > 0:
            raise ValueError("slider thickness_m: must be > 0 to compute the slider's mass")
        m = density_kg_m3 * L * W * t
        return cls(m, m * L * L / 12.0, m * W * W / 12.0, **suspension)

    @property
    def mass_matrix(self) -> np.ndarray:
        return np.diag([self.mass_kg, self.pitch_inertia_kg_m2, self.roll_inertia_kg_m2])


@dataclass
class DynamicsState:
    """Slider state at time t_s: q (h_lp m, pitch rad, roll rad), its rates and accelerations."""

    t_s: float
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    loads: np.ndarray = field(default=None)
    iterations: int = 0


class SliderDynamics:
    """A slider flying over the disk, advanced in time (module docstring).

    Parameters
    ----------
    geometry, conditions : as for :func:`.attitude.solve_attitude`
    body : :class:`SliderBody`; default a block of the slider's size, free suspension
    grid : (nx, ny) or a :class:`.grid.Grid` (uniform by default: the dynamic solve uses one
        grid throughout)
    scheme : Reynolds face flux
    forces : interface forces (intermolecular, contact), or None
    steady : an :class:`.attitude.AttitudeResult` on this grid to start from; or an attitude
        (fh_m, pitch_rad, roll_rad) held with its steady pressure (no force balance: the
        loads there stand for the suspension's); None flies the slider first
    velocity : None (rotating disk) or callable (x_m, y_m) -> (U, V) in m/s
    tol : Newton tolerance per step, relative (module docstring)
    """

    def __init__(self, geometry, conditions, body: SliderBody | None = None, grid=(65, 65),
                 scheme: str = "tvd", forces=None, steady=None, tol: float = 1e-6, velocity=None):
        if not isinstance(grid, Grid):
            nx, ny = (int(v) for v in grid)
            grid = make_grid(geometry, nx, ny)
        self.grid = grid
        self.geometry, self.conditions = geometry, conditions
        self.body = body if body is not None else SliderBody.block(geometry)
        if steady is None:
            steady = solve_attitude(geometry, conditions, grid=grid, forces=forces, scheme=scheme,
                                    velocity=velocity)
            if not steady.converged:
                raise ValueError(f"steady flight did not converge: {steady.message}")
        if isinstance(steady, AttitudeResult):
            if steady.grid != (grid.nx, grid.ny):
                raise ValueError(f"steady: computed on grid {steady.grid}, need {(grid.nx, grid.ny)}")
            theta_s = np.array([steady.fh_m, steady.pitch_rad, steady.roll_rad])
            P0 = (steady.pressure_pa / conditions.air.ambient_pa).ravel()
        else:
            theta_s = np.asarray(steady, float)
            if theta_s.shape != (3,) or not np.all(np.isfinite(theta_s)) or not theta_s[0] > 0:
                raise ValueError(f"steady: need an AttitudeResult or (fh_m > 0, pitch_rad, roll_rad), got {steady!r}")
            P0 = None   # the steady pressure at that attitude (no force balance)
        self.setup = build_setup(geometry, conditions, grid, float(theta_s[0]), velocity=velocity, scheme=scheme)
        check_pattern(conditions, float(np.min(self.setup.sampling.cv_gap_m(*theta_s))), geometry)
        self.reynolds = TransientReynolds(self.setup, conditions.omega_rad_s, theta_s, P0)
        self.balance = ForceBalance(self.setup, conditions, geometry, forces, None, velocity,
                                    floor=self.reynolds.floor)
        L, W = grid.length_m, grid.width_m
        xlp, ylp = self.balance.xlp, self.balance.ylp
        # theta = T q: fh = h_lp - pitch (L - x_lp) + roll (y_lp - W/2)
        self.T = np.array([[1.0, -(L - xlp), ylp - 0.5 * W], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
        self.q_s = np.linalg.solve(self.T, theta_s)
        self.scale = np.array([theta_s[0], theta_s[0] / L, theta_s[0] / W])
        self.tol = float(tol)
        self._wP_abs = np.abs(self.balance.wP).sum(axis=1)   # loads per unit error of P
        self.M = self.body.mass_matrix
        self.C = np.diag(np.asarray(self.body.damping, float))
        self.K = np.diag(np.asarray(self.body.stiffness, float))
        # eqs. 5.20-5.22 load the slider with p - p_s: the loads of the steady pressure stand
        # for the suspension's preload and torques (equal to them within the steady tolerance)
        self.static = self.balance.loads(self.reynolds.P, theta_s)
        self.state = DynamicsState(0.0, self.q_s.copy(), np.zeros(3), np.zeros(3), self.static.copy())

    @property
    def t_s(self) -> float:
        return self.state.t_s

    def attitude(self, q=None) -> np.ndarray:
        """(fh_m, pitch_rad, roll_rad) of coordinates q (default: the current state)."""
        return self.T @ (self.state.q if q is None else np.asarray(q, float))

    def min_gap_m(self, theta=None) -> float:
        """Smallest gap over the CV sub-points at attitude ``theta`` (default: the current state), m."""
        theta = self.attitude() if theta is None else theta
        return float(np.min(self.setup.sampling.cv_gap_m(*theta)))

    def step(self, dt_s: float, force=(0.0, 0.0, 0.0), max_iter: int = 20) -> DynamicsState:
        """Advance by ``dt_s`` with the external generalized force ``force`` (N, N m, N m)
        at the new time; returns the new state."""
        if not dt_s > 0:
            raise ValueError(f"dt_s: the time step must be > 0 s, got {dt_s!r}")
        s, b, g = self.state, NEWMARK.beta, NEWMARK.gamma
        f = np.asarray(force, float)
        q_pred = s.q + dt_s * s.v + (0.5 - b) * dt_s**2 * s.a
        v_pred = s.v + (1.0 - g) * dt_s * s.a
        k_a = 1.0 / (b * dt_s**2)
        M_eff = k_a * self.M + g * dt_s * k_a * self.C + self.K
        q = q_pred + b * dt_s**2 * s.a
        wP = self.balance.wP
        du = np.inf
        for it in range(1, max_iter + 1):  # noqa: B007 (it, the iteration count, is used after the loop)
            theta = self.T @ q
            if not np.all(np.isfinite(theta)):
                raise FilmStepFailed("the slider's Newton iterate is not finite", dt_s, theta)
            if self.min_gap_m(theta) <= 0:
                raise SliderContact(f"t = {s.t_s + dt_s:.9g} s: the slider touches the disk "
                                 f"(attitude {theta}); contact needs interface forces or a smaller dt")
            sol = self.reynolds.trial(dt_s, theta)
            loads = self.balance.loads(sol.P, theta)
            a = k_a * (q - q_pred)
            v = v_pred + g * dt_s * a
            terms = (self.M @ a, self.C @ v, self.K @ (q - self.q_s), loads, self.static, f)
            r = terms[0] + terms[1] + terms[2] - (loads - self.static) - f
            J = M_eff - (wP @ self.reynolds.sensitivities(exact=False)) @ self.T
            try:
                dq = -np.linalg.solve(J, r)
                Jinv = np.linalg.inv(J)
            except np.linalg.LinAlgError:
                raise FilmStepFailed("the slider's Newton Jacobian is singular", dt_s, theta,
                                     float(np.linalg.norm(r))) from None
            if not np.all(np.isfinite(dq)):
                raise FilmStepFailed("the slider's Newton update is not finite", dt_s, theta,
                                     float(np.linalg.norm(r)))
            q = q + dq
            # converged: the update is tiny against this step's motion, at rounding level, or
            # within what the residual's own uncertainty allows; the trial pressure, at
            # q - dq, is kept (its error is the sensitivity times dq)
            r_noise = self._wP_abs * self.reynolds.tol + 4.0 * EPS * sum(np.abs(t) for t in terms)
            noise = NOISE_FACTOR * (np.abs(Jinv) @ r_noise) + 4.0 * EPS * np.abs(q)
            du = float(np.max(np.abs(dq) / self.scale))
            if np.all(np.abs(dq) <= self.tol * np.abs(q - s.q) + ROUNDING * self.scale + noise):
                break
        else:
            raise FilmStepFailed(f"slider dynamics did not converge in {max_iter} iterations at t = "
                                 f"{s.t_s + dt_s:.9g} s (last update {du:.3g} of the scale)", dt_s,
                                 self.T @ q, float(np.linalg.norm(r)))
        self.reynolds.commit()
        a = k_a * (q - q_pred)          # the rates of the final q (Newmark consistent)
        self.state = DynamicsState(s.t_s + dt_s, q, v_pred + g * dt_s * a, a, loads, it)
        return self.state


__all__ = ["SliderBody", "SliderContact", "SliderDynamics", "DynamicsState", "ALTIC_DENSITY_KG_M3",
           "FilmStepFailed", "NOISE_FACTOR", "check_pattern"]
