"""Steady flying attitude: fh, pitch, roll that balance the suspension (reference 7.2.4, Fig. 7.3).

Unknowns theta = (fh, pitch, roll) (m, rad, rad), gap as in :mod:`.grid`. Balance, about
the load point (x_lp, y_lp) = (L/2 + load_offset_x_m, W/2 + load_offset_y_m)::

    F      = sum (p - p_a) dA + sum p_int(h) dA                      = preload_n
    M_pitch = sum (p - p_a + p_int) (x_lp - x) dA  [- t F_shear_x]   = -pitch_torque_nm
    M_roll  = sum (p - p_a + p_int) (y_lp - y) dA  [- t F_shear_y]   = -roll_torque_nm

Sign conventions (stated because CML's are not in the format note):
* F > 0 pushes the slider away from the disk; the preload pushes it toward the disk.
* M_pitch > 0 tends to *increase* pitch (lift the leading edge); M_roll > 0 tends to
  increase roll (lift the y = 0 side). The suspension torques are CML's (issue 12): a
  positive ``pitch_torque_nm`` tends to increase pitch (lift the leading edge), so the
  bearing must supply M_pitch = -pitch_torque_nm (likewise roll). Evidence for CML's sign:
  tfc3's run.dat comment lowers the torque 0.6 -> 0.32 uN m together with a smaller
  leading pad "to reduce pitch angle", and with this sign tfc3 flies at CML's pitch
  (119 against 109 urad at 129 x 129 with the other sign; CML 117-123 urad). The roll
  torque's sign follows by analogy (tfc3's is 0).
* ``shear_moment`` (``conditions.shear_moment`` unless the argument overrides it) adds the
  ABS shear force (Couette mu U/(h + 2 lambda) for slip
  models, mu U/h for continuum, plus the Poiseuille part -h/2 grad p) acting at the ABS, a
  slider thickness t below the pivot: a shear force toward the trailing edge tilts the nose
  down, hence ``-t F_shear_x`` (and ``-t F_shear_y`` in roll).

Method (reference Fig. 7.3 without the mesh adaptation), grid sequencing 33 -> 65 -> ...
-> the requested grid (interval counts halved while both node counts stay > 40; with
``grid_options={"adapt": ...}`` the adapting 33 x 33 flight is the only coarse level):

1. Coarsest grid, cold start (:func:`fly_attitude_newton`): Newton on theta; each iterate solves the
   Reynolds equation warm-started from the previous pressure; the 3x3 Jacobian is the
   total derivative of (F, M_pitch, M_roll): dP/dtheta = -A^-1 dR/dtheta by one
   back-substitution each with the LU of the Reynolds Jacobian A (dR/dtheta exact,
   :func:`.reynolds.residual_theta_derivative`), so no extra nonlinear solves. Steps are
   limited (fh within [0.5, 2] x fh, a trust radius on the angles, gap > 0) and rejected
   (halved) if the balance gets worse.
2. Every finer grid (:func:`.coupled_newton.fly_coupled`), from the coarser solution interpolated:
   one Newton iteration on all unknowns (P, theta) at once, the bordered system
   [A B; C D] eliminated with the Reynolds LU (:class:`_Bordered`). The LU is kept for
   chord steps while they contract by < 1/4 and would converge in <= 6 more steps; a
   step is accepted by the natural monotonicity test (the next chord correction must
   be smaller). Intermediate grids stop at pressure updates < 1e-4, the requested grid
   at < 1e-8 with |balance| < tol. If this fails, step 1 runs on that grid instead.
3. The stiffness is the Schur complement D - C A^-1 B at the solution (iterative
   refinement with the last LU).

Measured (bench/air_bearing_speed.py, shared 2-core machine): 2-3x less time than the
previous scheme (attitude Newton with a full Reynolds solve per iterate on every grid) on
the femto and tfc3 designs at 129 and 257, with the same attitude to < 2e-6 (the old
scheme stopped at |balance| < tol; both agree to < 1e-7 with the old one at tol = 1e-8).
Non-convergence is reported (``converged=False`` with a message), never raised.

Options for grid convergence (bench/air_bearing.py): ``scheme="tvd"`` (second-order
convection flux of :mod:`.reynolds`) and ``grid_options={"adapt": "pressure"}`` (a 33 x 33
flight picks the rail edges with steep pressure and the grid is graded toward them:
:func:`_adapt`, :func:`.grid.graded_coords`; use n - 1 = 64 k). The coupled Newton lives in
:mod:`.coupled_newton`.
"""
from __future__ import annotations

import logging
import math
import time
import dataclasses
from dataclasses import dataclass

import numpy as np

from hdd_sim_ros.core.airbearing.bpm.homogenization import effective_gap
from hdd_sim_ros.core.airbearing.reynolds.disk_velocity import disk_velocity
from hdd_sim_ros.core.airbearing.reynolds.flow_factor import SQRT_PI  # noqa: F401  (documented dependency)
from hdd_sim_ros.core.airbearing.reynolds.grid import (Grid, geometry_features, make_grid, merge_features,
                                                      pressure_features, sample_gap)
from hdd_sim_ros.core.airbearing.steady.balance import ForceBalance, LevelProblem, LevelResult
from hdd_sim_ros.core.airbearing.steady.coupled_newton import (fly_coupled, limiter_stall_message, min_gap,
                                                              pressure_weights, sensitivities, total_derivative)
from hdd_sim_ros.core.airbearing.reynolds.equation import ReynoldsSetup, face_coefficients, settled, solve_reynolds

log = logging.getLogger(__name__)

DEFAULT_SCHEME = "power_law"


@dataclass(frozen=True)
class AttitudeResult:
    """Steady flying attitude and the fields behind it (SI).

    fh_m, pitch_rad, roll_rad : attitude (gap at the trailing-edge centre, angles)
    min_gap_m, min_gap_xy_m : minimum gap over nodes and CV sub-points, and its (x, y)
    load_n : air-bearing + interface net force (N, > 0 away from the disk)
    positive_force_n : integral of max(p - p_a, 0) (N, >= 0)
    negative_force_n : integral of min(p - p_a, 0) (N, <= 0: the sub-ambient suction)
    stiffness : (3, 3) d(F, M_pitch, M_roll)/d(fh, pitch, roll) (N/m, N/rad, N m/m, N m/rad)
    grid : (nx, ny); iterations : attitude and coupled (P, theta) Newton/chord iterations
    (all grids)
    converged, message : outcome; x_m (nx,), y_m (ny,); pressure_pa, gap_m : (ny, nx)
    wall_time_s : time spent in solve_attitude
    local_mesh : None, or the :class:`.local_flight.LocalMeshField` of a local-mesh flight
        (then ``x_m``, ``y_m``, ``pressure_pa``, ``gap_m`` are on its finest level's nodes)
    """

    fh_m: float
    pitch_rad: float
    roll_rad: float
    min_gap_m: float
    min_gap_xy_m: tuple
    load_n: float
    positive_force_n: float
    negative_force_n: float
    stiffness: np.ndarray
    grid: tuple
    iterations: int
    converged: bool
    message: str
    x_m: np.ndarray
    y_m: np.ndarray
    pressure_pa: np.ndarray
    gap_m: np.ndarray
    wall_time_s: float
    pitch_moment_nm: float = 0.0
    roll_moment_nm: float = 0.0
    local_mesh: object = None


def build_setup(geometry, conditions, grid: Grid, h_ref_m: float, velocity=None,
                compressible: bool = True, scheme: str = DEFAULT_SCHEME) -> ReynoldsSetup:
    """Reynolds problem of ``geometry`` under ``conditions`` on ``grid``.

    velocity : None for the rigidly rotating disk (:func:`.disk_velocity.disk_velocity`),
        or a callable ``(x_m, y_m) -> (U, V)`` (m/s), e.g. a uniform velocity.
    scheme : face flux of :class:`.reynolds.ReynoldsSetup` ("power_law", "tvd", ...)
    """
    s = sample_gap(geometry, grid)
    if velocity is None:
        def velocity(x, y):
            return disk_velocity(x, y, length_m=grid.length_m, width_m=grid.width_m,
                                 radius_m=conditions.radius_m,
                                 omega_rad_s=conditions.omega_rad_s,
                                 skew_rad=conditions.skew_rad)
    xm = 0.5 * (grid.x_m[1:] + grid.x_m[:-1])
    ym = 0.5 * (grid.y_m[1:] + grid.y_m[:-1])
    U, _ = velocity(xm[None, :], grid.y_m[:, None])
    _, V = velocity(grid.x_m[None, :], ym[:, None])
    air = conditions.air
    pattern = getattr(conditions, "disk_pattern", None)
    return ReynoldsSetup(s, np.asarray(U, float).reshape(grid.ny, grid.nx - 1),
                         np.asarray(V, float).reshape(grid.ny - 1 if grid.ny > 1 else 0, grid.nx),
                         air.ambient_pa, air.mean_free_path_m, air.viscosity_pa_s,
                         conditions.slip, h_ref_m, compressible, scheme=scheme,
                         disk_pattern=None if pattern is None else effective_gap(pattern))


def _interp_pressure(P_coarse, gc: Grid, gf: Grid):
    Pc = P_coarse.reshape(gc.ny, gc.nx)
    tmp = np.array([np.interp(gf.x_m, gc.x_m, row) for row in Pc])  # (nyc, nxf)
    if gc.one_d:
        return np.repeat(tmp, gf.ny, axis=0).ravel()
    return np.array([np.interp(gf.y_m, gc.y_m, col) for col in tmp.T]).T.ravel()


def fly_attitude_newton(problem: LevelProblem, theta, P) -> LevelResult:
    """Newton on theta on one grid level, each iterate a converged Reynolds solve (from ``P``,
    or from ambient if None): the robust cold start of :func:`solve_attitude` (step 1)."""
    setup, bal, target, scale, nun = problem.setup, problem.balance, problem.target, problem.scale, problem.nun
    tol, max_iter = problem.tol, problem.max_iter

    def evaluate(th, P0):
        coeffs = face_coefficients(setup, *th)
        sol = solve_reynolds(setup, coeffs, P0, tol=problem.reynolds_tol)
        return sol, coeffs, (bal.loads(sol.P, th) - target) / scale

    def jacobian(th, sol):
        B, Dd = sensitivities(setup, bal, th, sol.P, nun,
                              face_coefficients(setup, *th, derivatives=True))
        return total_derivative(Dd, pressure_weights(bal, sol.P, th), sol.lu.solve(B))

    try:
        sol, coeffs, f = evaluate(theta, P)
    except ValueError as exc:
        return LevelResult(theta, P, 0, False, f"initial attitude invalid: {exc}", evaluated=False)
    it = 0
    trust = np.array([np.inf, 50e-6 + abs(theta[1]), 50e-6 + abs(theta[2])])
    while it < max_iter:
        if settled(sol) and np.all(np.abs(f[:nun]) < tol):
            Jac = jacobian(theta, sol)
            message = "converged" if sol.converged else limiter_stall_message(sol.max_update)
            return LevelResult(theta, sol.P, it, True, message, Jac)
        it += 1
        Jac = jacobian(theta, sol)
        try:
            step = np.zeros(3)
            step[:nun] = -np.linalg.solve(Jac[:nun, :nun] / scale[:nun, None], f[:nun])
        except np.linalg.LinAlgError:
            return LevelResult(theta, sol.P, it, False, "singular attitude Jacobian", Jac)
        # step limits: fh in [0.5, 2] x fh, angles within the trust radius
        lim = 1.0
        if step[0] < -0.5 * theta[0]:
            lim = min(lim, -0.5 * theta[0] / step[0])
        if step[0] > theta[0]:
            lim = min(lim, theta[0] / step[0])
        for k in (1, 2):
            if abs(step[k]) > trust[k]:
                lim = min(lim, trust[k] / abs(step[k]))
        step *= lim
        accepted = False
        for _ in range(8):
            tn = theta + step
            try:
                if min_gap(setup, tn)[0] <= 0:
                    raise ValueError("gap <= 0")
                soln, coeffs_n, fn = evaluate(tn, sol.P)
            except ValueError:
                step *= 0.5
                continue
            if settled(soln) and np.linalg.norm(fn[:nun]) < np.linalg.norm(f[:nun]) * (1 + 1e-9) \
                    or np.linalg.norm(fn[:nun]) < tol:
                accepted = True
                break
            step *= 0.5
        if not accepted:
            return LevelResult(theta, sol.P, it, False,
                               "no step reduced the force/moment imbalance (try another initial attitude)", Jac)
        theta, sol, f = tn, soln, fn
        trust[1:] = np.maximum(2.0 * np.abs(step[1:]), 10e-6)
        log.debug("attitude it %d: fh %.4e pitch %.4e roll %.4e |f| %.2e", it, *theta,
                  np.linalg.norm(f[:nun]))
    return LevelResult(theta, sol.P, it, False, f"no convergence in {max_iter} attitude iterations "
                       f"(imbalance {np.abs(f[:nun]).max():.2e} > tol {tol:.1e})", jacobian(theta, sol))


def fly_level(problem: LevelProblem, theta, P, final=True) -> LevelResult:
    """Coupled Newton from a good start (theta, P); the attitude Newton of
    :func:`fly_attitude_newton` if it fails. A level that is not ``final`` only starts a
    finer one: pressure updates to 1e-4, no stiffness."""
    tol_p = problem.reynolds_tol if final else max(1e-4, problem.reynolds_tol)
    coupled = fly_coupled(problem, theta, P, tol_p, final)
    if coupled.converged:
        return coupled
    log.debug("coupled Newton failed (%s); attitude Newton from the start", coupled.message)
    fallback = fly_attitude_newton(problem, theta, P)
    return dataclasses.replace(fallback, iterations=coupled.iterations + fallback.iterations)



SEQUENCE_MIN_NODES = 40
"""Grid sequencing halves the interval counts while both node counts exceed this."""

ADAPT_DEFAULTS = {"adapt_grid": (33, 33), "adapt_ratio": 0.1, "adapt_phi_min": 0.05,
                  "adapt_geometry_phi_min": 0.2}
"""Options of ``grid_options={"adapt": "pressure", ...}`` (:func:`solve_attitude`)."""
ADAPT_CRITERIA = ("pressure", "geometry", "pressure+geometry")
"""``grid_options["adapt"]``: which criterion of reference eq. 7.12 picks the grading
targets (:func:`.grid.pressure_features`, :func:`.grid.geometry_features`; both: the finer
spacing of the two at every edge)."""


def _adapt(geometry, conditions, grid_options, initial, forces, shear_moment, tol, velocity,
           max_iter, scheme, reynolds_tol=1e-8):
    """Grading targets from a coarse flight (reference eq. 7.12-7.14).

    Flies on the uniform ``adapt_grid`` (default 33 x 33), picks the rail edges whose
    pressure gradient (``adapt="pressure"``), relative gap gradient (``"geometry"``) or
    either (``"pressure+geometry"``) reaches ``adapt_ratio`` of the largest
    (:func:`.grid.pressure_features`, :func:`.grid.geometry_features`; finest spacing
    ``adapt_phi_min`` times the base spacing at the steepest) and returns
    the grid options with those ``features_x``/``features_y`` -- one fixed mapping whatever
    the final grid size (a graded family, :func:`.grid.graded_coords`) --, the coarse
    attitude as the initial one and (grid, P) of the coarse flight (None if it failed) to
    warm-start the first level.
    """
    opts = dict(grid_options)
    mode = opts.pop("adapt")
    if mode not in ADAPT_CRITERIA:
        raise ValueError(f"grid_options.adapt: {mode!r} unknown; valid: {', '.join(ADAPT_CRITERIA)}")
    cfg = {k: opts.pop(k, v) for k, v in ADAPT_DEFAULTS.items()}
    base = {k: v for k, v in opts.items() if k in ("align_edges", "faces")}
    r0 = solve_attitude(geometry, conditions, grid=tuple(cfg["adapt_grid"]), initial=initial,
                        forces=forces, shear_moment=shear_moment, tol=tol, velocity=velocity,
                        max_iter=max_iter, grid_options=base, scheme="power_law", reynolds_tol=reynolds_tol)
    g0 = make_grid(geometry, *r0.grid, **base)
    crit = dict(ratio=float(cfg["adapt_ratio"]), phi_min=float(cfg["adapt_phi_min"]))
    found = []
    if "pressure" in mode:
        found.append(pressure_features(geometry, g0, r0.pressure_pa.ravel() / conditions.air.ambient_pa, **crit))
    if "geometry" in mode:
        found.append(geometry_features(geometry, g0, r0.gap_m, ratio=crit["ratio"],
                                       phi_min=float(cfg["adapt_geometry_phi_min"])))
    fx = merge_features(*(f[0] for f in found))
    fy = merge_features(*(f[1] for f in found))
    opts.setdefault("features_x", fx)
    opts.setdefault("features_y", fy)
    start = None
    if r0.converged:
        initial = (r0.fh_m, r0.pitch_rad, r0.roll_rad)
        start = (g0, r0.pressure_pa.ravel() / conditions.air.ambient_pa)
    return opts, initial, start


def solve_attitude(geometry, conditions, grid=None, initial=None, forces=None,
                   shear_moment: bool | None = None, tol: float = 1e-4, *, velocity=None,
                   max_iter: int = 40, sequencing: bool = True,
                   grid_options: dict | None = None,
                   scheme: str = DEFAULT_SCHEME, reynolds_tol: float = 1e-8) -> AttitudeResult:
    """Steady flying attitude of ``geometry`` under ``conditions`` (see module docstring).

    Parameters
    ----------
    geometry : duck type (length_m, width_m, thickness_m, recess_m(x, y)[, edges_*_m()])
    conditions : :class:`.conditions.OperatingConditions`
    grid : :class:`.grid.Grid`, or (nx, ny) for :func:`.grid.make_grid`; default (129, 129)
    initial : (fh_m, pitch_rad, roll_rad) or an AttitudeResult; default (15 nm, 100 urad, 0)
    forces : None or an object with ``pressure_pa(gap_m) -> ndarray`` (interface forces)
    shear_moment : add the ABS shear force times the slider thickness to the moments;
        None (default) takes ``conditions.shear_moment`` (on for design files and CML
        imports unless they say otherwise), True/False overrides it
    tol : tolerance on |F - preload|/preload and |M - torque|/(preload L)
    velocity : None (rotating disk) or callable (x_m, y_m) -> (U, V) in m/s
    sequencing : fly first on grids with half, a quarter, ... the intervals (while
        nx, ny > 40), see the module docstring; not with ``adapt`` (its coarse flight
        starts the requested grid)
    grid_options : keyword arguments of :func:`.grid.make_grid` (e.g. te_refine=4,
        features_x/features_y/grading/base_intervals for a graded family, faces) when
        ``grid`` is (nx, ny); with ``adapt="pressure"`` the features are picked from a
        coarse flight (:func:`_adapt`; options adapt_grid, adapt_ratio, adapt_phi_min)
    scheme : face flux of the Reynolds equation (:data:`.reynolds.SCHEMES`)
    reynolds_tol : tolerance of the final pressure update of every Reynolds solve
        (the largest nodal change of p / p_ambient; ``solver.reynolds_tolerance``)
    """
    t0 = time.perf_counter()
    if grid is None:
        grid = (129, 129)
    grid_options = dict(grid_options or {})
    adapted, start = "adapt" in grid_options, None
    if adapted:
        grid_options, initial, start = _adapt(geometry, conditions, grid_options, initial, forces,
                                       shear_moment, tol, velocity, max_iter, scheme, reynolds_tol)
    if not isinstance(grid, Grid):
        try:
            nx, ny = (int(v) for v in grid)
        except (TypeError, ValueError):
            raise ValueError(f"grid: need a Grid or (nx, ny), got {grid!r}") from None
        grid = make_grid(geometry, nx, ny, **(grid_options or {}))
    P0 = None
    if initial is None:
        theta = np.array([15e-9, 100e-6, 0.0])
    elif isinstance(initial, AttitudeResult):
        theta = np.array([initial.fh_m, initial.pitch_rad, initial.roll_rad])
        if initial.grid == (grid.nx, grid.ny):
            P0 = (initial.pressure_pa / conditions.air.ambient_pa).ravel()
    else:
        theta = np.array([float(v) for v in initial])
        if theta.size != 3:
            raise ValueError("initial: need (fh_m, pitch_rad, roll_rad)")
    if not (math.isfinite(theta[0]) and theta[0] > 0):
        raise ValueError(f"initial: fh_m must be a positive gap (m), got {theta[0]!r}")
    if not np.all(np.isfinite(theta)):
        raise ValueError(f"initial: pitch_rad/roll_rad must be finite, got {theta!r}")
    if tol <= 0:
        raise ValueError(f"tol: must be > 0, got {tol!r}")
    if not reynolds_tol > 0:
        raise ValueError(f"reynolds_tol: must be > 0, got {reynolds_tol!r}")
    if grid.one_d:
        theta[2] = 0.0
    h_ref = float(theta[0])
    iters = 0
    # grid sequence: halve the interval count while both counts stay > 40. Not after an
    # adapting flight: its attitude and pressure start the requested grid directly, and the
    # coupled Newton-Krylov goes there faster than through intermediate levels (femto
    # 193 x 193: 2.1 -> 1.8 s; the TFC design, whose bump stalls the coupled Newton on a
    # 97 x 97 level: 15.5 -> 2.2 s; identical attitudes)
    levels = [grid]
    while sequencing and not adapted and P0 is None and levels[-1].nx > SEQUENCE_MIN_NODES and \
            (grid.one_d or levels[-1].ny > SEQUENCE_MIN_NODES):
        gl = levels[-1]
        levels.append(make_grid(geometry, (gl.nx - 1) // 2 + 1,
                                1 if gl.one_d else (gl.ny - 1) // 2 + 1, **(grid_options or {})))
    levels.reverse()
    last, P, ok, msg = None, P0, False, ""
    for k, gl in enumerate(levels):
        setup = build_setup(geometry, conditions, gl, h_ref, velocity, scheme=scheme)
        problem = LevelProblem.build(setup, ForceBalance(setup, conditions, geometry, forces, shear_moment, velocity),
                                     conditions, tol, max_iter, reynolds_tol)
        if k > 0:
            if not ok:  # the coarser level failed: start the next one afresh
                P = None
            else:
                P = _interp_pressure(P, levels[k - 1], gl)
        elif P is None and start is not None:   # the adapting flight's pressure
            P = _interp_pressure(start[1], start[0], gl)
        if P is None:
            level = fly_attitude_newton(problem, theta, None)
        else:
            level = fly_level(problem, theta, P, final=k == len(levels) - 1)
        P, ok, msg = level.P, level.converged, level.message
        iters += level.iterations
        if ok or k == len(levels) - 1:
            theta, last = level.theta, (problem, level)
    pa = conditions.air.ambient_pa
    area = grid.cv_area_m2()
    P2 = P.reshape(grid.ny, grid.nx) if P is not None else np.ones((grid.ny, grid.nx))
    dp = (P2 - 1.0) * pa
    loads = np.zeros(3)
    stiff = np.full((3, 3), np.nan)
    if last is not None and last[1].evaluated:
        loads = last[0].balance.loads(last[1].P, theta)
        stiff = last[1].jacobian
    try:
        hmin, hxy = min_gap(setup, theta)
    except ValueError:
        hmin, hxy = float("nan"), (float("nan"), float("nan"))
    return AttitudeResult(
        fh_m=float(theta[0]), pitch_rad=float(theta[1]), roll_rad=float(theta[2]),
        min_gap_m=hmin, min_gap_xy_m=hxy, load_n=float(loads[0]),
        positive_force_n=float(np.sum(np.maximum(dp, 0) * area)),
        negative_force_n=float(np.sum(np.minimum(dp, 0) * area)),
        stiffness=stiff, grid=(grid.nx, grid.ny), iterations=iters, converged=ok,
        message=msg, x_m=grid.x_m.copy(), y_m=grid.y_m.copy(), pressure_pa=P2 * pa,
        gap_m=setup.sampling.node_gap_m(*theta), wall_time_s=time.perf_counter() - t0,
        pitch_moment_nm=float(loads[1]), roll_moment_nm=float(loads[2]))


__all__ = ["AttitudeResult", "solve_attitude", "build_setup"]
