"""Steady flight on the local adaptive mesh (reference 7.2.4, Fig. 7.3).

1. Fly on the uniform base mesh from ambient pressure (:func:`_cold_start`: a Reynolds solve,
   then the coupled Newton); a base of >= 128 cells per direction on its every other line
   instead, whose solution flags the base for step 2 (:data:`SEQUENCE_MIN_CELLS`).
2. ``levels`` times: the criterion of reference eq. 7.12 (``pressure``: the cell pressure
   gradient, ambient at the edge; ``geometry``: the gradient of ln h, as
   :func:`.grid.geometry_features`, so a step onto a shallow pad counts as much as a deep
   cavity wall) flags the cells with eps >= Tol1 (eq. 7.14); they are halved (2:1
   balanced, :mod:`.local_mesh`), the pressure is carried over by the cells' linear
   reconstruction, and the coupled (P, theta) Newton of :func:`.attitude.fly_level` flies
   the new mesh (intermediate meshes to pressure updates < 1e-4). Tol1 = ratio * max eps
   is set once, on the base mesh (the reference's "pre-defined tolerance", eq. 7.13), and
   a cell of level l is halved when eps >= 2^l Tol1: the gradient in units of the base
   cell's size is compared with that of its own (eps h / h0), so the steepest regions get
   the most levels, as the graded family's spacing ~ 1/eps. Measured on the femto
   (ratio 0.02): with Tol1 recomputed every round the trailing edge's ever steeper
   resolved gradient raises it and starves the pads (FH 9.84 nm, 10.9k nodes, 5 levels,
   ratio 0.1); with a fixed Tol1 and no 2^l, FH 10.342 / 10.335 nm at 21k / 48k nodes
   (finest 1/256, 1/384); with 2^l, 10.383 / 10.400 nm at 35k / 54k nodes (finest 1/1024,
   1/2048; 32-cell base, before the shear fix), below the converged 10.4985 nm (README).

The Reynolds system of a mesh is :class:`.local_assembly.LocalSetup` (the tensor grid's
face fluxes, conservative flux matching between levels); its LU is the same sparse direct
solve as on the tensor grid (``factor_solve``), picked over multigrid by measurement
(``bench/linear_solver.py``, the femto's final system of 27k unknowns: an LU 0.14 s and
4.4 ms per solve; pyamg's smoothed aggregation or AIR hierarchy 0.15-0.36 s to set up and
then 18-32 GMRES iterations, 0.09-0.13 s, per solve; the coupled Newton's steps reuse
one LU for several solves). Loads integrate the cell pressures (midpoint rule); the shear moment's
Couette part uses the cell-centre gap, its Poiseuille part the faces' strip integrals
(:meth:`.local_assembly.LocalSetup.poiseuille_force`). A base of >= 2 x
:data:`SEQUENCE_MIN_CELLS` cells is cold-started on its every other line, which also flags
the first refinement. The base must be fine enough: cells below Tol1 keep its error (femto,
ratio 0.02: 64 base cells and 2 / 3 / 4 levels 10.395 / 10.435 / 10.460 nm; 128 base cells
and 1 / 2 levels 10.529 / 10.522 nm, tvd; the converged value 10.4985 nm, README). On faces
an oblique rail edge cuts, ``cut_faces="jump"`` (:mod:`..reynolds.cut_faces`) replaces the
strips' first-order flux on the refined meshes: with ``scheme="fromm"`` the femto's 257 / 1
is then -0.09 % and within -0.1 .. -0.4 % for n = 225 .. 289. Not supported here:
bit-patterned disks, 1-D sliders and the time-dependent film (those keep the tensor grid).
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from hdd_sim_ros.core.airbearing.reynolds.cut_faces import CUT_FACES
from hdd_sim_ros.core.airbearing.reynolds.disk_velocity import disk_velocity
from hdd_sim_ros.core.airbearing.reynolds.equation import settled, solve_reynolds
from hdd_sim_ros.core.airbearing.reynolds.face_coefficients import face_coefficients
from hdd_sim_ros.core.airbearing.reynolds.grid import graded_coords
from hdd_sim_ros.core.airbearing.reynolds.local_assembly import INTERFACES, LocalSetup
from hdd_sim_ros.core.airbearing.reynolds.local_mesh import (LocalMesh, Locator, cell_gradients, mesh_faces,
                                                            refine, uniform_mesh)
from hdd_sim_ros.core.airbearing.steady.attitude import AttitudeResult, fly_attitude_newton, fly_level
from hdd_sim_ros.core.airbearing.steady.balance import LevelProblem

CRITERIA = ("pressure", "geometry", "pressure+geometry")
"""Refinement criteria of reference eq. 7.12 (both: a cell either flags is halved, as the
graded family's ``adapt: pressure+geometry``)."""


@dataclass(frozen=True)
class LocalMeshOptions:
    """Options of ``solver.grid: local``.

    criterion : "pressure" or "geometry" (eq. 7.12); ratio : r of Tol1 = r max eps, in (0, 1)
    (eq. 7.13); levels : refinement rounds (>= 1); interface : "flux" (conservative) or
    "interpolation" (the reference's, for comparison), :mod:`.local_assembly`;
    cut_faces : the flux where an oblique rail edge cuts the refined meshes' faces, "strip"
    or "jump" (:mod:`..reynolds.cut_faces`)
    """

    criterion: str = "pressure"
    ratio: float = 0.2
    levels: int = 3
    interface: str = "flux"
    cut_faces: str = "strip"

    def __post_init__(self):
        if self.criterion not in CRITERIA:
            raise ValueError(f"solver.criterion: {self.criterion!r} unknown; valid: {', '.join(CRITERIA)}")
        if not (isinstance(self.ratio, (int, float)) and 0.0 < float(self.ratio) < 1.0):
            raise ValueError(f"solver.ratio: must be in (0, 1), got {self.ratio!r}")
        if isinstance(self.levels, bool) or not isinstance(self.levels, (int, np.integer)) or self.levels < 1:
            raise ValueError(f"solver.levels: must be an integer >= 1, got {self.levels!r}")
        if self.interface not in INTERFACES:
            raise ValueError(f"solver.interface: {self.interface!r} unknown; valid: {', '.join(INTERFACES)}")
        if self.cut_faces not in CUT_FACES:
            raise ValueError(f"solver.cut_faces: {self.cut_faces!r} unknown; valid: {', '.join(CUT_FACES)}")

    def base_cells(self, nx: int, ny: int):
        """Base mesh cells for the equivalent finest grid of nx x ny nodes: (n - 1) / 2^levels."""
        f = 2 ** int(self.levels)
        return max(2, int(round((int(nx) - 1) / f))), max(2, int(round((int(ny) - 1) / f)))


@dataclass(frozen=True)
class LocalMeshField:
    """The mesh a local flight ended on and its cell pressures (Pa), for plots and reports."""

    mesh: LocalMesh
    pressure_pa: np.ndarray

    @property
    def nodes(self) -> int:
        """Unknowns of the final system: cells and boundary ghosts."""
        f = mesh_faces(self.mesh)
        return int(self.mesh.n + np.count_nonzero(f.kind == 2))

    def node_levels(self) -> np.ndarray:
        """(ny, nx) uint8: the refinement level of the cell under each node of the finest
        level's uniform grid (the grid of the result's ``pressure_pa``)."""
        _x, _y, cells = _node_cells(self.mesh)
        return self.mesh.level[cells].astype(np.uint8)


class LocalForceBalance:
    """(F, M_pitch, M_roll) of a cell pressure field, as :class:`.balance.ForceBalance` on
    the tensor grid: film pressure, interface forces on the cells' sub-points, and with
    ``shear_moment`` the ABS shear force times the slider thickness."""

    def __init__(self, setup: LocalSetup, conditions, geometry, forces, shear_moment, velocity):
        mesh = setup.mesh
        if shear_moment is None:
            shear_moment = bool(getattr(conditions, "shear_moment", False))
        self.setup, self.forces, self.shear = setup, forces, shear_moment
        self.thickness = float(getattr(geometry, "thickness_m", 0.0))
        xc, yc = mesh.centres_m()
        self.area = mesh.area_m2()
        xlp = 0.5 * mesh.length_m + conditions.load_offset_x_m
        ylp = 0.5 * mesh.width_m + conditions.load_offset_y_m
        n_u = setup.pattern.n
        wP = np.zeros((3, n_u))
        wP[:, :mesh.n] = setup.ambient_pa * np.stack([self.area, self.area * (xlp - xc), self.area * (ylp - yc)])
        self.wP = wP
        _xc, _yc, _r, xs, ys, _rs = setup.cell_samples
        self.sub_area = (self.area / xs.shape[1])[:, None]
        self.sub_arm = (xlp - xs, ylp - ys)
        U, V = velocity(xc, yc)
        self.Un, self.Vn = np.broadcast_to(U, xc.shape), np.broadcast_to(V, xc.shape)

    def loads(self, P, theta):
        """(3,) (F, M_pitch, M_roll) in N, N m, N m."""
        out = self.wP @ (P - 1.0)
        if self.forces is not None:
            pint = np.asarray(self.forces.pressure_pa(self.setup.sub_gap_m(*theta)), float) * self.sub_area
            out = out + np.array([pint.sum(), (pint * self.sub_arm[0]).sum(), (pint * self.sub_arm[1]).sum()])
        if self.shear and self.thickness > 0:
            fx, fy = self.shear_force(P, theta)
            out = out + np.array([0.0, -self.thickness * fx, -self.thickness * fy])
        return out

    def direct_derivative(self, P, theta):
        """(3, 3) d(F, M_pitch, M_roll)/d(fh, pitch, roll) at fixed P (the direct part the
        coupled Newton needs): exact for the shear moment (the Couette term's centre gap is
        linear in the attitude, the Poiseuille term's strip integrals have exact
        derivatives); None with interface forces (their derivative is taken by differences)."""
        if self.forces is not None:
            return None
        out = np.zeros((3, 3))
        if not (self.shear and self.thickness > 0):
            return out
        st, mesh = self.setup, self.setup.mesh
        xc, yc, *_ = st.cell_samples
        h = st.cell_gap_m(*theta)
        slip = 0.0 if st.slip == "continuum" else 2.0 * st.mean_free_path_m / P[:mesh.n]
        dh = np.stack([np.ones_like(xc), mesh.length_m - xc, -(yc - 0.5 * mesh.width_m)])
        k = -st.viscosity_pa_s / (h + slip) ** 2 * self.area
        d = np.stack([dh @ (k * self.Un), dh @ (k * self.Vn)]) + st.poiseuille_force_derivative(P, theta)
        out[1], out[2] = -self.thickness * d[0], -self.thickness * d[1]
        return out

    def pressure_weights(self, P, theta) -> np.ndarray:
        """(3, n_u) d(F, M_pitch, M_roll)/dP: ``wP`` plus, with the shear moment, the slider
        thickness times the shear force's pressure derivative (Poiseuille, and the slip
        length's 1/P in the Couette part), as :meth:`.balance.ForceBalance.pressure_weights`."""
        if not (self.shear and self.thickness > 0):
            return self.wP
        st, n = self.setup, self.setup.mesh.n
        dF = st.poiseuille_pressure_derivative(theta)
        if st.slip != "continuum":
            h = st.cell_gap_m(*theta)
            slip = 2.0 * st.mean_free_path_m / P[:n]
            k = st.viscosity_pa_s * slip / P[:n] / (h + slip) ** 2 * self.area
            dF[0, :n] += k * self.Un
            dF[1, :n] += k * self.Vn
        w = self.wP.copy()
        w[1] -= self.thickness * dF[0]
        w[2] -= self.thickness * dF[1]
        return w

    def shear_force(self, P, theta):
        """ABS shear force (Fx, Fy) on the slider (N): Couette per cell (centre gap) plus
        Poiseuille from the face strip integrals (:meth:`.LocalSetup.poiseuille_force`)."""
        st = self.setup
        h = st.cell_gap_m(*theta)
        mu = st.viscosity_pa_s
        slip = 0.0 if st.slip == "continuum" else 2.0 * st.mean_free_path_m / P[:st.mesh.n]
        px, py = st.poiseuille_force(P, theta)
        cx = float(np.sum(mu * self.Un / (h + slip) * self.area))
        cy = float(np.sum(mu * self.Vn / (h + slip) * self.area))
        return cx + px, cy + py


SEQUENCE_MIN_CELLS = 64
"""A base mesh of at least twice this many cells per direction (and even counts) is
cold-started on the mesh of every other base line (the tensor grid's grid sequencing), and
that solution flags the base's cells for the first refinement (Tol1 set on it; as the
graded family's coarse flight picks its grading) and starts the refined mesh: the base
itself is not flown. Femto 257 x 257, 1 level, ratio 0.02 (128-cell base): flying the base
cold 2.0 s, FH 10.5067 nm (23k nodes); from the 64-cell start 1.5 s, same FH; flags from the
start 1.3 s, 10.5286 nm (27k nodes: its lower max eps flags more). Not below 64 cells,
where the femto's cold flight may fail (README)."""


START_TOLERANCES = (1e-2, 1e-4)
"""(balance, pressure update) tolerances of the cold start on the coarser mesh (at least
the run's): its solution only flags cells and starts the refined mesh, whose FH differs
from it by ~10 % (femto, 64 cells: 11.9 against 10.5 nm), so it stops at 1 % balance."""


def _cold_start(problem: LevelProblem, theta):
    """Fly a mesh from ambient pressure: one Reynolds solve at ``theta``, then the coupled
    Newton from it (:func:`.attitude.fly_level`, which falls back to the attitude Newton);
    the attitude Newton from the start if that solve does not settle. Femto, 64-cell start:
    5 LUs instead of the attitude Newton's 10 (a Reynolds solve per attitude iterate),
    ~60 ms of a 1.1 s flight; same attitude to the start's 1 % balance."""
    try:
        sol = solve_reynolds(problem.setup, face_coefficients(problem.setup, *theta), None, tol=problem.reynolds_tol)
    except ValueError:
        sol = None
    if sol is None or not settled(sol):
        return fly_attitude_newton(problem, theta, None)
    return fly_level(problem, theta, sol.P, final=False)


def coarse_start_mesh(base: LocalMesh):
    """The cold-start mesh of ``base`` (a uniform base mesh): its every other line, or None
    (:data:`SEQUENCE_MIN_CELLS`)."""
    if min(base.nx0, base.ny0) < 2 * SEQUENCE_MIN_CELLS or base.nx0 % 2 or base.ny0 % 2 or np.any(base.level):
        return None
    return uniform_mesh(base.length_m, base.width_m, base.nx0 // 2, base.ny0 // 2,
                        base.x_lines_m[::2], base.y_lines_m[::2])


def base_mesh(geometry, nx0: int, ny0: int) -> LocalMesh:
    """The base mesh: nx0 x ny0 cells whose lines are stretched onto the rail edges
    (``edges_x_m``/``edges_y_m``) by the piecewise-linear stretch of :func:`.grid.graded_coords`
    (crowded edges skipped), so those edges are cell faces on every level: a rail edge
    inside a cell puts the limiter's first-order error at a kink of the pressure where the
    edge happens to fall, and FH then wanders with the mesh (as the tensor grid's
    snapped family)."""
    L, W = float(geometry.length_m), float(geometry.width_m)
    ex = geometry.edges_x_m() if hasattr(geometry, "edges_x_m") else ()
    ey = geometry.edges_y_m() if hasattr(geometry, "edges_y_m") else ()
    x = graded_coords(nx0 + 1, L, (), align=ex, base_intervals=nx0)
    y = graded_coords(ny0 + 1, W, (), align=ey, base_intervals=ny0)
    return uniform_mesh(L, W, nx0, ny0, x, y)


def local_setup(geometry, conditions, mesh, velocity, h_ref_m, scheme="tvd", interface="flux",
                cut_faces="strip") -> LocalSetup:
    """The Reynolds system of ``mesh`` at ``conditions`` (its air and slip model), the disk
    moving at ``velocity`` (:func:`velocity_field`): what a local flight solves on each mesh."""
    air = conditions.air
    return LocalSetup.build(geometry, mesh, velocity, ambient_pa=air.ambient_pa,
                            mean_free_path_m=air.mean_free_path_m, viscosity_pa_s=air.viscosity_pa_s,
                            slip=conditions.slip, h_ref_m=h_ref_m, scheme=scheme, interface=interface,
                            cut_faces=cut_faces)


def velocity_field(conditions, mesh, velocity=None):
    """``velocity`` if given, else the disk's surface velocity ``(x_m, y_m) -> (U, V)`` (m/s)
    over ``mesh``'s slider at ``conditions`` (what a local flight's setup and balance use)."""
    if velocity is not None:
        return velocity

    def disk(x, y):
        return disk_velocity(x, y, length_m=mesh.length_m, width_m=mesh.width_m, radius_m=conditions.radius_m,
                             omega_rad_s=conditions.omega_rad_s, skew_rad=conditions.skew_rad)
    return disk


def _carry_over(old: LocalSetup, P, new: LocalMesh, n_u_new: int):
    """The old cells' linear reconstruction at the new cells' centres; ghosts ambient."""
    mesh = old.mesh
    gx, gy = old.cell_gradient(P)
    xc, yc = new.centres_m()
    loc = Locator(mesh)
    c = loc.find(*loc.units_of(xc, yc))
    ox, oy = mesh.centres_m()
    out = np.ones(n_u_new)
    out[:new.n] = P[c] + gx[c] * (xc - ox[c]) + gy[c] * (yc - oy[c])
    return np.maximum(out, 0.05)


def _on_cells(source: LocalMesh, target: LocalMesh):
    """(target.n,) the cell of ``source`` holding each target cell's centre (identity when
    they are one mesh)."""
    if source is target:
        return np.arange(target.n)
    loc = Locator(source)
    return loc.find(*loc.units_of(*target.centres_m()))


def _criteria(setup: LocalSetup, P, theta, criterion):
    """eps(N) of reference eq. 7.12 per criterion named in ``criterion``: {name: (nc,)}."""
    mesh = setup.mesh
    faces = mesh_faces(mesh)
    out = {}
    if "pressure" in criterion:
        out["pressure"] = cell_gradients(mesh, faces, P[:mesh.n], boundary_value=1.0)
    if "geometry" in criterion:
        out["geometry"] = cell_gradients(mesh, faces, np.log(setup.cell_gap_m(*theta)), boundary_value=None)
    return out


def _node_cells(mesh: LocalMesh):
    """The finest level's uniform node grid (x_m (nx,), y_m (ny,)) and the cell holding each
    node, (ny, nx) (the last row and column: the cells before them)."""
    loc = Locator(mesh)
    x = mesh.x_at(np.arange(loc.nux + 1) / float(1 << loc.top))
    y = mesh.y_at(np.arange(loc.nuy + 1) / float(1 << loc.top))
    ux = np.minimum(np.arange(x.size), loc.nux - 1)
    uy = np.minimum(np.arange(y.size), loc.nuy - 1)
    return x, y, loc.find(ux[None, :] + 0 * uy[:, None], uy[:, None] + 0 * ux[None, :])


def _on_nodes(setup: LocalSetup, P, theta):
    """Cell pressures and the gap on the finest level's uniform node grid (for plots):
    (x_m, y_m, P (ny, nx), gap (ny, nx)); P piecewise constant per cell, 1 on the edge."""
    mesh = setup.mesh
    x, y, c = _node_cells(mesh)
    Pn = P[c]
    Pn[[0, -1], :] = 1.0
    Pn[:, [0, -1]] = 1.0
    X, Y = np.meshgrid(x, y)
    r = np.asarray(setup.geometry.recess_m(X.ravel(), Y.ravel()), float).reshape(X.shape)
    fh, pitch, roll = theta
    gap = fh + pitch * (mesh.length_m - X) - roll * (Y - 0.5 * mesh.width_m) + r
    return x, y, Pn, gap


def solve_attitude_local(geometry, conditions, options: LocalMeshOptions = LocalMeshOptions(), grid=(193, 193),
                         initial=None, forces=None, shear_moment=None, tol: float = 1e-4, *, velocity=None,
                         max_iter: int = 40, scheme: str = "tvd", reynolds_tol: float = 1e-8) -> AttitudeResult:
    """Steady flying attitude on the local adaptive mesh (module docstring).

    grid : (nx, ny) nodes of the uniform grid the finest level corresponds to: the base
        mesh has (n - 1) / 2^levels cells (:meth:`LocalMeshOptions.base_cells`)
    Other arguments as :func:`.attitude.solve_attitude` (``reynolds_tol``: the final
    mesh's pressure updates; the cold start's, :data:`START_TOLERANCES`). The result's ``pressure_pa`` and
    ``gap_m`` are on the finest level's uniform node grid (cell values), ``local_mesh``
    holds the mesh and its cell pressures.
    """
    t0 = time.perf_counter()
    if getattr(conditions, "disk_pattern", None) is not None:
        raise ValueError("solver.grid: local does not model bit-patterned media; use grid: adaptive")
    theta = np.array([15e-9, 100e-6, 0.0] if initial is None else [float(v) for v in initial])
    nx0, ny0 = options.base_cells(*grid)
    mesh = base_mesh(geometry, nx0, ny0)
    vel = velocity_field(conditions, mesh, velocity)
    air = conditions.air
    h_ref = float(theta[0])
    iters, level, setup, problem = 0, None, None, None
    tol1 = None

    if not reynolds_tol > 0:
        raise ValueError(f"reynolds_tol: must be > 0, got {reynolds_tol!r}")

    def fly(mesh, scheme_k, start, final, tolerances=(tol, reynolds_tol)):
        """Fly ``mesh``: cold (``start`` None) or from ``start(setup) -> P``."""
        setup = local_setup(geometry, conditions, mesh, vel, h_ref, scheme_k, options.interface,
                            options.cut_faces if scheme_k == scheme else "strip")
        problem = LevelProblem.build(setup, LocalForceBalance(setup, conditions, geometry, forces, shear_moment, vel),
                                     conditions, tolerances[0], max_iter, tolerances[1])
        P0 = None if start is None else start(setup)
        level = _cold_start(problem, theta) if P0 is None else fly_level(problem, theta, P0, final=final)
        return setup, problem, level

    def carried(old, level):
        """The converged pressure of ``old`` as a start of the next mesh (None: cold)."""
        if level is None or not level.converged:
            return None
        return lambda new: _carry_over(old, level.P, new.mesh, new.pattern.n)

    coarse = coarse_start_mesh(mesh)
    if coarse is not None:   # the cold start on a coarser mesh (grid sequencing)
        setup, problem, level = fly(coarse, "power_law", None, False,
                                    tuple(max(a, b) for a, b in zip((tol, reynolds_tol), START_TOLERANCES)))
        iters += level.iterations
        if level.converged:
            theta = level.theta
    for k in range(options.levels + 1):
        if k == 0 and coarse is not None and level.converged:
            continue   # the base's flags come from the cold-start mesh's solution
        if k > 0:
            eps = _criteria(setup, level.P, level.theta, options.criterion)
            if tol1 is None:   # Tol1 = r max eps on the first flown mesh (eq. 7.13), then fixed
                tol1 = {name: options.ratio * float(e.max()) for name, e in eps.items()}
            flags = np.zeros(mesh.n, bool)
            on = _on_cells(setup.mesh, mesh)
            for name, e in eps.items():   # Tol1 in base-cell units: 2^l on level l
                flags |= e[on] >= tol1[name] * 2.0 ** mesh.level
            mesh = refine(mesh, flags)
        # the base mesh with the robust power-law flux (as the graded family's adapting
        # flight), the refined meshes with ``scheme``
        setup, problem, level = fly(mesh, scheme if k else "power_law", carried(setup, level),
                                    k == options.levels)
        iters += level.iterations
        if level.converged:
            theta = level.theta
    P = level.P if level.P is not None else np.ones(setup.pattern.n)
    loads = problem.balance.loads(P, theta) if level.evaluated else np.zeros(3)
    try:
        hmin, hxy = setup.min_gap(theta)
    except ValueError:
        hmin, hxy = float("nan"), (float("nan"), float("nan"))
    pa = air.ambient_pa
    dp = (P[:mesh.n] - 1.0) * pa * mesh.area_m2()
    x, y, Pn, gap = _on_nodes(setup, P, theta)
    return AttitudeResult(
        fh_m=float(theta[0]), pitch_rad=float(theta[1]), roll_rad=float(theta[2]), min_gap_m=hmin,
        min_gap_xy_m=hxy, load_n=float(loads[0]), positive_force_n=float(np.sum(np.maximum(dp, 0))),
        negative_force_n=float(np.sum(np.minimum(dp, 0))),
        stiffness=level.jacobian if level.jacobian is not None else np.full((3, 3), np.nan),
        grid=(x.size, y.size), iterations=iters, converged=level.converged, message=level.message,
        x_m=x, y_m=y, pressure_pa=Pn * pa, gap_m=gap, wall_time_s=time.perf_counter() - t0,
        pitch_moment_nm=float(loads[1]), roll_moment_nm=float(loads[2]),
        local_mesh=LocalMeshField(mesh, P[:mesh.n] * pa))


__all__ = ["base_mesh", "local_setup", "velocity_field", "LocalMeshOptions", "LocalMeshField", "LocalForceBalance", "solve_attitude_local", "CRITERIA"]
