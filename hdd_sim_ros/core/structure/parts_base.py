"""Base plate (section 2.2.3): a rectangular MITC4 plate with spindle and pivot mounts.

The casting is modelled as a flat rectangular plate of ``length_m`` (along x) by
``width_m`` (along y) and uniform ``thickness_m`` at the mid-plane ``z_m``; its side walls
and ribs are not modelled, so ``thickness_m`` is an *equivalent* thickness chosen to put the
first modes where the real part has them (the reference's base plate: umbrella 1313 Hz,
bending 2243 Hz, twisting 2595 Hz, Table 3.1). Frequencies scale about linearly with the
thickness and with sqrt(E / rho); the aspect ratio and the screw positions set the order of
the umbrella, bending and twisting modes.

Mounts: the spindle (at the drive origin) and the pivot (``pivot_xy_m``) are rigid bosses:
a 6-DOF node at the mount, rigidly linked to every plate node within ``boss_radius_m`` (at
least the 4 nearest). Interfaces ``spindle`` and ``pivot`` are those nodes' 6 DOFs.

Screw points (``screw_layout``, used when ``screw_points_xy_m`` is None):
  ``"six"`` (default) -- a pair near each short edge (``screw_pair_inset_m`` in from it) at
  ``+-screw_pair_half_spacing_m`` about the long centre line, and one at the middle of each
  long edge (six screws, symmetric about both centre lines of the plate);
  ``"corners"`` -- the four corners (the earlier default).
The mesh gets grid lines through the screw coordinates (added to the uniform
``n_length`` x ``n_width`` lines, uniform lines closer than 0.35 of a cell to an added line
are dropped), so a screw sits on a node wherever it is and the frequencies vary smoothly
with the screw positions.

Default dimensions (Table 3.1 of the reference: umbrella 1313, bending 2243, twisting
2595 Hz as the first three elastic modes, pinned at the screws) come from
``tools/calibration/tune_parts.py`` (scipy least squares on thickness, length, width and the screw-pair
spacing); with screws at the four corners a flat plate of any realistic aspect ratio has
its twisting mode far above the second bending mode, while pairs of screws near the long
centre line leave the twist soft (its nodal lines pass near them).

Casting features (all off by default, so ``BasePlateParams()`` is the flat plate above; the
default drive ``config/drives/drive_2p5in.yaml`` switches them on, see ``tools/calibration/tune_parts.py``):
  ``boss_thickness_m`` / ``boss_plate_radius_m`` -- the floor elements whose centre lies
  within ``boss_plate_radius_m`` of the spindle or the pivot get the thickness
  ``boss_thickness_m`` (the cast bosses the motor flange and the pivot shaft sit in);
  ``spindle_mount_radius_m`` -- radius of the rigid spindle mount (the motor flange pressed
  into the boss; default ``boss_radius_m``);
  ``wall_height_m`` / ``wall_thickness_m`` -- side walls along the four plate edges as
  frame elements on the edge nodes (rectangular ``wall_thickness_m`` x ``wall_height_m``
  section, ``parts_builder.rect_section``; its own centroidal second moments, i.e. the wall
  is not offset from the floor mid-plane -- a lower bound on the wall-floor composite).
``mass_kg`` is the part's total mass (floor, bosses, walls).

Support (``support``):
  ``"pinned"``  ux, uy, uz fixed at the screw points (rotations free; positive definite);
  ``"elastic"`` springs ``screw_stiffness_n_m`` on ux, uy, uz at the screw points;
  ``"free"``    no support (6 rigid-body modes).
Explicit ``screw_points_xy_m`` get grid lines too; the plate node nearest to each point is used.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from hdd_sim_ros.core.structure.component import Component
from hdd_sim_ros.core.structure.parts_builder import ALUMINIUM, KINDS6, Material, PartBuilder, RayleighDamping, check_positive, rect_section

__all__ = ["BasePlateParams", "build_base_plate", "BASE_SUPPORTS", "SCREW_LAYOUTS"]

BASE_SUPPORTS = ("pinned", "elastic", "free")
SCREW_LAYOUTS = ("six", "corners")


@dataclass(frozen=True)
class BasePlateParams:
    """Rectangular base plate; m, Pa, N/m. x_min_m .. x_min_m + length_m spans the plate in x,
    y_min_m .. y_min_m + width_m in y (the spindle axis is x = y = 0)."""

    length_m: float = 0.100
    width_m: float = 0.070
    x_min_m: float = -0.040
    y_min_m: float = -0.035
    thickness_m: float = 2.0e-3          # Table 3.1 fit, tools/calibration/tune_parts.py (was 6 mm on 4 corners)
    z_m: float = -6.0e-3
    material: Material = ALUMINIUM
    pivot_xy_m: tuple = (0.032, 0.0)
    boss_radius_m: float = 3.0e-3
    support: str = "pinned"
    screw_points_xy_m: tuple | None = None
    screw_stiffness_n_m: float = 1.0e8
    screw_layout: str = "six"
    screw_pair_half_spacing_m: float = 0.0204   # Table 3.1 fit, tools/calibration/tune_parts.py
    screw_pair_inset_m: float = 0.0031          # Table 3.1 fit, tools/calibration/tune_parts.py
    n_length: int = 20
    n_width: int = 14
    damping: RayleighDamping | None = RayleighDamping()
    boss_thickness_m: float | None = None       # None: the floor thickness (no boss)
    boss_plate_radius_m: float = 0.0
    spindle_mount_radius_m: float | None = None  # None: boss_radius_m
    wall_height_m: float = 0.0                   # 0: no side walls
    wall_thickness_m: float = 0.0

    def __post_init__(self):
        check_positive(self, "length_m", "width_m", "thickness_m", "boss_radius_m", "screw_stiffness_n_m",
                       "screw_pair_half_spacing_m")
        for f in ("boss_thickness_m", "spindle_mount_radius_m"):
            v = getattr(self, f)
            if v is not None and not (np.isfinite(v) and v > 0):
                raise ValueError(f"BasePlateParams.{f} must be None or a length > 0 m, got {v!r}")
        for f in ("boss_plate_radius_m", "wall_height_m", "wall_thickness_m"):
            v = getattr(self, f)
            if not (np.isfinite(v) and v >= 0):
                raise ValueError(f"BasePlateParams.{f} must be a length >= 0 m, got {v!r}")
        if (self.wall_height_m > 0) != (self.wall_thickness_m > 0):
            raise ValueError("BasePlateParams: wall_height_m and wall_thickness_m must both be > 0 "
                             "(side walls) or both 0 (none)")
        if self.screw_layout not in SCREW_LAYOUTS:
            raise ValueError(f"BasePlateParams.screw_layout must be one of {', '.join(SCREW_LAYOUTS)}, "
                             f"got {self.screw_layout!r}")
        if not (np.isfinite(self.screw_pair_inset_m) and 0.0 <= self.screw_pair_inset_m < 0.5 * self.length_m):
            raise ValueError("BasePlateParams.screw_pair_inset_m must be in [0, length_m / 2)")
        if not self.screw_pair_half_spacing_m < 0.5 * self.width_m:
            raise ValueError("BasePlateParams.screw_pair_half_spacing_m must be below width_m / 2")
        if self.support not in BASE_SUPPORTS:
            raise ValueError(f"BasePlateParams.support must be one of {', '.join(BASE_SUPPORTS)}, "
                             f"got {self.support!r}")
        for f in ("n_length", "n_width"):
            if not (isinstance(getattr(self, f), int) and getattr(self, f) >= 2):
                raise ValueError(f"BasePlateParams.{f} must be an int >= 2 elements, got {getattr(self, f)!r}")
        for label, (x, y) in (("spindle (0, 0)", (0.0, 0.0)), ("pivot_xy_m", self.pivot_xy_m)):
            if not (self.x_min_m < x < self.x_min_m + self.length_m and self.y_min_m < y < self.y_min_m + self.width_m):
                raise ValueError(f"BasePlateParams: {label} lies outside the plate; move it or enlarge the plate")

    @property
    def mass_kg(self) -> float:
        """Total mass (kg): floor, bosses and side walls (r^T M r of the free part along z)."""
        c = build_base_plate(dataclasses.replace(self, support="free"))
        r = c.influence(2)
        return float(r @ (c.M @ r))

    @property
    def screw_points(self) -> np.ndarray:
        """(k, 2) screw positions, m (``screw_points_xy_m``, else from ``screw_layout``)."""
        if self.screw_points_xy_m is not None:
            return np.asarray(self.screw_points_xy_m, float).reshape(-1, 2)
        x0, y0, x1, y1 = self.x_min_m, self.y_min_m, self.x_min_m + self.length_m, self.y_min_m + self.width_m
        if self.screw_layout == "corners":
            return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
        xc, yc, e = 0.5 * (x0 + x1), 0.5 * (y0 + y1), self.screw_pair_half_spacing_m
        a, b = x0 + self.screw_pair_inset_m, x1 - self.screw_pair_inset_m
        return np.array([[a, yc - e], [a, yc + e], [b, yc - e], [b, yc + e], [xc, y0], [xc, y1]])


def _floor_thickness(p: BasePlateParams, centres_xy: np.ndarray) -> np.ndarray:
    """(ne,) floor thickness (m) of elements with centres ``centres_xy`` (ne, 2), m."""
    h = np.full(len(centres_xy), p.thickness_m)
    if p.boss_thickness_m is not None and p.boss_plate_radius_m > 0:
        for mx, my in ((0.0, 0.0), tuple(p.pivot_xy_m)):
            near = np.hypot(centres_xy[:, 0] - mx, centres_xy[:, 1] - my) <= p.boss_plate_radius_m
            h[near] = p.boss_thickness_m
    return h


def _edge_chains(ids: np.ndarray):
    """The four edge node chains of the (nx, ny) node grid ``ids``."""
    return (ids[:, 0], ids[:, -1], ids[0, :], ids[-1, :])


def _grid_lines(a: float, b: float, n: int, extra) -> np.ndarray:
    """n + 1 uniform lines on [a, b] (m) plus the ``extra`` coordinates inside it; uniform
    lines closer than 0.35 of a cell to an added line are dropped (end lines are kept)."""
    lines = np.linspace(a, b, n + 1)
    extra = np.unique(np.round([e for e in np.asarray(extra, float) if a < e < b], 12))
    if extra.size:
        near = np.min(np.abs(lines[:, None] - extra[None, :]), axis=1) < 0.35 * (b - a) / n
        near[[0, -1]] = False
        lines = np.union1d(lines[~near], extra)
    return lines


def build_base_plate(p: BasePlateParams = BasePlateParams()) -> Component:
    """Full FE model of the base plate (see module docstring); stationary."""
    b = PartBuilder("base")
    screw_xy = p.screw_points
    x = _grid_lines(p.x_min_m, p.x_min_m + p.length_m, p.n_length, screw_xy[:, 0])
    y = _grid_lines(p.y_min_m, p.y_min_m + p.width_m, p.n_width, screw_xy[:, 1])
    X, Y = np.meshgrid(x, y, indexing="ij")
    ids = b.add_nodes([f"p{i}_{j}" for i in range(x.size) for j in range(y.size)],
                      np.c_[X.ravel(), Y.ravel(), np.full(X.size, p.z_m)]).reshape(x.size, y.size)
    quads = np.stack([ids[:-1, :-1], ids[1:, :-1], ids[1:, 1:], ids[:-1, 1:]], -1).reshape(-1, 4)
    grid_xy = np.c_[X.ravel(), Y.ravel()]
    h = _floor_thickness(p, grid_xy[quads - ids.min()].mean(axis=1))
    for t in np.unique(h):
        b.add_plates(quads[h == t], float(t), p.material, membrane=True)
    if p.wall_height_m > 0:
        A, Iy, Iz, J = rect_section(p.wall_height_m, p.wall_thickness_m)   # Iz: vertical bending
        for chain in _edge_chains(ids):
            b.add_frames(chain[:-1], chain[1:], p.material, A, Iy, Iz, J)
    spindle_r = p.boss_radius_m if p.spindle_mount_radius_m is None else p.spindle_mount_radius_m
    for name, (mx, my), rad in (("spindle", (0.0, 0.0), spindle_r), ("pivot", tuple(p.pivot_xy_m), p.boss_radius_m)):
        node = b.add_nodes([name], [[mx, my, p.z_m]])[0]
        dist = np.hypot(grid_xy[:, 0] - mx, grid_xy[:, 1] - my)
        near = np.flatnonzero(dist <= rad)
        if near.size < 4:
            near = np.argsort(dist)[:4]
        b.rigid_link(node, ids.ravel()[near])
    screws = []
    for sx, sy in screw_xy:
        k = int(np.argmin(np.hypot(grid_xy[:, 0] - sx, grid_xy[:, 1] - sy)))
        screws.append(ids.ravel()[k])
    if p.support == "pinned":
        b.fix(screws, ("ux", "uy", "uz"))
    elif p.support == "elastic":
        for s in screws:
            b.add_spring(int(s), None, {k: p.screw_stiffness_n_m for k in ("ux", "uy", "uz")})
    return b.build({"spindle": [("spindle", KINDS6)], "pivot": [("pivot", KINDS6)]}, rotating=False,
                   damping=p.damping)
