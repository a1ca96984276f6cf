"""Local adaptive control-volume mesh: a uniform base mesh whose cells are halved where a
criterion flags them (reference 7.2.3, eqs. 7.12-7.14), several levels, 2:1 balanced.

Cells are rectangles; the base mesh has ``nx0 x ny0`` cells over the slider, a cell of
level l and index (i, j) covers ``[i, i+1) dx0/2^l x [j, j+1) dy0/2^l``. Unknowns sit at
the cell centres (cell-centred control volumes, Patankar 1980 ch. 5), so every cell is
its own control volume and a coarse cell face next to two finer cells is split into two
*sub-faces*, each shared by exactly one pair of cells: the flux through a sub-face is
computed once and added to one side and subtracted from the other, so mass is conserved
across level boundaries by construction (the interface treatment of :mod:`.local_assembly`).

Workflow
--------
1. ``uniform_mesh(L, W, nx0, ny0)``: the base mesh.
2. ``cell_gradients(mesh, faces, values, boundary_value)``: the criterion eps(N) of eq.
   7.12, max(|dF/dx|, |dF/dy|) per cell from the centre differences across its faces.
3. ``flag_cells(eps, ratio)``: eps >= Tol1 = ratio max eps (eqs. 7.13-7.14).
4. ``refine(mesh, flags)``: halve the flagged cells, then refine neighbours until every
   face neighbour differs by at most one level (2:1 balance).
5. ``mesh_faces(mesh)``: the face list (same-level faces, coarse-fine sub-faces, boundary
   faces) that :mod:`.local_assembly` turns into the Reynolds system.

Positions are handled in integer units of the finest cell (``unit = 2^(max level - l)``
finest cells per level-l cell), so locating a neighbour is exact.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

KIND_SAME, KIND_SUB, KIND_BOUNDARY = 0, 1, 2
"""``MeshFaces.kind``: a face between two cells of one level, a sub-face between a fine
cell and a coarser one (half the coarse cell's face), a face on the slider edge."""


@dataclass(frozen=True)
class LocalMesh:
    """Leaf cells of the local mesh.

    length_m, width_m : slider size (m); nx0, ny0 : base cells
    level, i, j : (nc,) int, cell level and its index on that level's grid
    x_lines_m, y_lines_m : (nx0 + 1,), (ny0 + 1,) the base mesh's lines (m; None: uniform);
        a level-l line lies midway between level-(l-1) lines, so a rail edge on a base
        line is a cell face on every level
    """

    length_m: float
    width_m: float
    nx0: int
    ny0: int
    level: np.ndarray
    i: np.ndarray
    j: np.ndarray
    x_lines_m: np.ndarray = None
    y_lines_m: np.ndarray = None

    def __post_init__(self):
        if int(self.nx0) < 2 or int(self.ny0) < 2:
            raise ValueError(f"local mesh: need >= 2 base cells per direction, got {self.nx0} x {self.ny0}")
        for name, n, size in (("x_lines_m", self.nx0, self.length_m), ("y_lines_m", self.ny0, self.width_m)):
            v = getattr(self, name)
            v = np.linspace(0.0, size, n + 1) if v is None else np.asarray(v, float)
            if v.shape != (n + 1,) or np.any(np.diff(v) <= 0):
                raise ValueError(f"local mesh: {name} must be {n + 1} increasing positions")
            object.__setattr__(self, name, v)

    def x_at(self, s):
        """x (m) at base-index coordinate s (the base lines are s = 0, 1, ..., nx0)."""
        return np.interp(s, np.arange(self.nx0 + 1), self.x_lines_m)

    def y_at(self, s):
        return np.interp(s, np.arange(self.ny0 + 1), self.y_lines_m)

    def index_of(self, x_m, y_m):
        """Base-index coordinates (s_x, s_y) of points (m): the inverse of x_at, y_at."""
        return (np.interp(x_m, self.x_lines_m, np.arange(self.nx0 + 1)),
                np.interp(y_m, self.y_lines_m, np.arange(self.ny0 + 1)))
    @property
    def n(self) -> int:
        return int(self.level.size)

    @property
    def max_level(self) -> int:
        return int(self.level.max())

    def size_m(self):
        """(dx, dy) of every cell, each (nc,) (m)."""
        x0, x1, y0, y1 = self.bounds_m()
        return x1 - x0, y1 - y0

    def bounds_m(self):
        """(x0, x1, y0, y1) of every cell, each (nc,) (m)."""
        f = 2.0 ** -self.level
        return (self.x_at(self.i * f), self.x_at((self.i + 1) * f),
                self.y_at(self.j * f), self.y_at((self.j + 1) * f))

    def centres_m(self):
        """(xc, yc) cell centres (mid-points of the bounds), each (nc,) (m)."""
        x0, x1, y0, y1 = self.bounds_m()
        return 0.5 * (x0 + x1), 0.5 * (y0 + y1)

    def area_m2(self):
        dx, dy = self.size_m()
        return dx * dy

    def counts(self):
        """Cells per level, (max level + 1,)."""
        return np.bincount(self.level, minlength=self.max_level + 1)


def uniform_mesh(length_m: float, width_m: float, nx0: int, ny0: int, x_lines_m=None, y_lines_m=None) -> LocalMesh:
    """The base mesh: nx0 x ny0 cells of level 0 (on the given lines; uniform by default)."""
    j, i = np.mgrid[0:int(ny0), 0:int(nx0)]
    z = np.zeros(i.size, np.int64)
    return LocalMesh(float(length_m), float(width_m), int(nx0), int(ny0), z, i.ravel(), j.ravel(),
                     x_lines_m, y_lines_m)


class Locator:
    """Which leaf cell contains a finest-level unit cell (ux, uy): per level the grid of
    leaf ids (-1 where the level has no leaf)."""

    def __init__(self, mesh: LocalMesh):
        self.mesh, self.top = mesh, mesh.max_level
        self.ids = []
        for lev in range(self.top + 1):
            a = np.full((mesh.ny0 << lev, mesh.nx0 << lev), -1, np.int64)
            k = np.flatnonzero(mesh.level == lev)
            a[mesh.j[k], mesh.i[k]] = k
            self.ids.append(a)
        self.nux, self.nuy = mesh.nx0 << self.top, mesh.ny0 << self.top

    def unit(self):
        """Size of every cell in finest units, (nc,)."""
        return np.left_shift(1, self.top - self.mesh.level)

    def units_of(self, x_m, y_m):
        """The finest units (ux, uy) containing points (m)."""
        sx, sy = self.mesh.index_of(x_m, y_m)
        f = float(1 << self.top)
        return (np.minimum(np.floor(sx * f), self.nux - 1).astype(np.int64),
                np.minimum(np.floor(sy * f), self.nuy - 1).astype(np.int64))

    def find(self, ux, uy):
        """Leaf cell containing unit (ux, uy) (arrays), -1 outside the slider."""
        ux, uy = np.asarray(ux, np.int64), np.asarray(uy, np.int64)
        out = np.full(ux.shape, -1, np.int64)
        inside = (ux >= 0) & (ux < self.nux) & (uy >= 0) & (uy < self.nuy)
        for lev in range(self.top, -1, -1):
            todo = inside & (out < 0)
            if not todo.any():
                break
            sh = self.top - lev
            out[todo] = self.ids[lev][uy[todo] >> sh, ux[todo] >> sh]
        return out


def _neighbours(mesh: LocalMesh, loc: Locator, side: int):
    """Leaf cell across each cell's face ``side`` (0 west, 1 east, 2 south, 3 north), at
    the face's low end (-1 outside)."""
    u = loc.unit()
    ux, uy = mesh.i * u, mesh.j * u
    if side == 0:
        ux = ux - 1
    elif side == 1:
        ux = ux + u
    elif side == 2:
        uy = uy - 1
    else:
        uy = uy + u
    return loc.find(ux, uy)


def refine(mesh: LocalMesh, flags) -> LocalMesh:
    """Halve the flagged cells (four children each), then 2:1-balance the mesh."""
    flags = np.asarray(flags, bool)
    if flags.shape != (mesh.n,):
        raise ValueError(f"refine: flags need shape ({mesh.n},), got {flags.shape}")
    while True:
        mesh = _split(mesh, flags)
        loc = Locator(mesh)
        flags = np.zeros(mesh.n, bool)
        for side in range(4):
            nb = _neighbours(mesh, loc, side)
            ok = nb >= 0
            coarse = ok & (mesh.level[np.where(ok, nb, 0)] < mesh.level - 1)
            flags[nb[coarse]] = True
        if not flags.any():
            return mesh


def _split(mesh: LocalMesh, flags) -> LocalMesh:
    keep = ~flags
    k = np.flatnonzero(flags)
    di = np.array([0, 1, 0, 1])
    dj = np.array([0, 0, 1, 1])
    lev = np.r_[mesh.level[keep], np.repeat(mesh.level[k] + 1, 4)]
    ii = np.r_[mesh.i[keep], (2 * mesh.i[k][:, None] + di[None]).ravel()]
    jj = np.r_[mesh.j[keep], (2 * mesh.j[k][:, None] + dj[None]).ravel()]
    return LocalMesh(mesh.length_m, mesh.width_m, mesh.nx0, mesh.ny0, lev, ii, jj, mesh.x_lines_m, mesh.y_lines_m)


@dataclass(frozen=True)
class MeshFaces:
    """The faces of a local mesh (m), each once.

    axis : (nf,) 0 for a face normal to x, 1 normal to y
    lo, hi : (nf,) cell on the low (west/south) and high (east/north) side; -1 for the
        slider edge (a boundary face has exactly one of them -1)
    kind : (nf,) KIND_SAME, KIND_SUB or KIND_BOUNDARY
    s_m : (nf,) position of the face along its normal; t0_m, t1_m : its extent across
    sibling : (nf,) for a sub-face the other fine cell on the same coarse face (else -1)
    """

    axis: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    kind: np.ndarray
    s_m: np.ndarray
    t0_m: np.ndarray
    t1_m: np.ndarray
    sibling: np.ndarray

    @property
    def n(self) -> int:
        return int(self.axis.size)


def mesh_faces(mesh: LocalMesh) -> MeshFaces:
    """All faces: same-level faces from the low cell, sub-faces from the fine cell (a coarser
    cell across), boundary faces from the cell on the edge."""
    loc = Locator(mesh)
    x0, x1, y0, y1 = mesh.bounds_m()
    lev = mesh.level
    cells = np.arange(mesh.n)
    parts = []
    for side in range(4):
        axis = side // 2
        high = side % 2 == 1          # the face is on the cell's high side
        nb = _neighbours(mesh, loc, side)
        nlev = lev[np.where(nb >= 0, nb, 0)]
        bnd = nb < 0
        same = ~bnd & (nlev == lev) & high          # once, from the low cell
        sub = ~bnd & (nlev == lev - 1)              # from the fine cell
        for kind, m in ((KIND_BOUNDARY, bnd), (KIND_SAME, same), (KIND_SUB, sub)):
            c = cells[m]
            if not c.size:
                continue
            other = np.where(kind == KIND_BOUNDARY, -1, nb[m])
            lo, hi = (c, other) if high else (other, c)
            s = (x1 if high else x0)[c] if axis == 0 else (y1 if high else y0)[c]
            t0, t1 = (y0[c], y1[c]) if axis == 0 else (x0[c], x1[c])
            sib = np.full(c.size, -1, np.int64)
            if kind == KIND_SUB:
                sib = _sibling(mesh, loc, c, axis, high)
            parts.append((np.full(c.size, axis), lo, hi, np.full(c.size, kind), s, t0, t1, sib))
    cat = [np.concatenate([p[k] for p in parts]) for k in range(8)]
    return MeshFaces(cat[0].astype(np.int64), cat[1].astype(np.int64), cat[2].astype(np.int64),
                     cat[3].astype(np.int64), *cat[4:7], cat[7])


def _sibling(mesh, loc, c, axis, high):
    """The other fine cell on the coarse face that fine cells ``c`` share with a coarser
    neighbour: its neighbour across, along the face (the other half of the coarse face)."""
    par_i, par_j = mesh.i[c] // 2, mesh.j[c] // 2
    # in the parent, c is the low or high child along the face
    if axis == 0:
        other_j = 2 * par_j + (1 - (mesh.j[c] - 2 * par_j))
        ii, jj = mesh.i[c], other_j
    else:
        other_i = 2 * par_i + (1 - (mesh.i[c] - 2 * par_i))
        ii, jj = other_i, mesh.j[c]
    u = loc.unit()[c]
    return loc.find(ii * u, jj * u)


def cell_gradients(mesh: LocalMesh, faces: MeshFaces, values, boundary_value=None):
    """Criterion eps(N) of reference eq. 7.12: max(|dF/dx|, |dF/dy|) per cell, the largest
    centre-to-centre difference quotient over its faces (m^-1 times the unit of ``values``).

    values : (nc,) the field at the cell centres (pressure ratio, or log gap)
    boundary_value : the field on the slider edge (ambient pressure: 1) or None to skip the
        boundary faces (the gap has no value outside the slider)
    """
    v = np.asarray(values, float)
    xc, yc = mesh.centres_m()
    cen = (xc, yc)
    eps = np.zeros(mesh.n)
    inner = faces.kind != KIND_BOUNDARY
    lo, hi, ax = faces.lo[inner], faces.hi[inner], faces.axis[inner]
    d = np.where(ax == 0, xc[hi] - xc[lo], yc[hi] - yc[lo])
    g = np.abs(v[hi] - v[lo]) / d
    np.maximum.at(eps, lo, g)
    np.maximum.at(eps, hi, g)
    if boundary_value is not None:
        b = np.flatnonzero(~inner)
        c = np.where(faces.lo[b] >= 0, faces.lo[b], faces.hi[b])
        pos = np.where(faces.axis[b] == 0, cen[0][c], cen[1][c])
        g = np.abs(v[c] - boundary_value) / np.abs(faces.s_m[b] - pos)
        np.maximum.at(eps, c, g)
    return eps


def flag_cells(eps, ratio: float):
    """Cells to halve: eps >= Tol1 = ratio * max(eps) (reference eqs. 7.13-7.14)."""
    eps = np.asarray(eps, float)
    return eps >= ratio * float(eps.max(initial=0.0)) if eps.max(initial=0.0) > 0 else np.zeros(eps.size, bool)


__all__ = ["LocalMesh", "Locator", "MeshFaces", "uniform_mesh", "refine", "mesh_faces", "cell_gradients",
           "flag_cells", "KIND_SAME", "KIND_SUB", "KIND_BOUNDARY"]
