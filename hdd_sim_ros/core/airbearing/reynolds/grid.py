"""Tensor grid for the control-volume Reynolds solver, and the sampling of the gap.

Nodes sit at ``x_m[i]``, ``y_m[j]`` (both ends included: the boundary nodes carry the
ambient pressure). Each node owns the control volume (CV) bounded by the mid-points to
its neighbours (half CVs at the edges), reference section 7.2.1 / Patankar (1980) ch. 4.

Rail edges and etch steps fall anywhere inside the CVs. So that a step moving inside a
cell does not move the load, the gap is never taken at a node alone: the recess is
sampled once per grid (it does not depend on the attitude) at sub-points of

* every x-face segment: ``sub_along`` points along the node-to-node segment
  (x_i .. x_{i+1}) times ``sub_across`` strips across the face (its CV height),
* every y-face segment likewise (y_j .. y_{j+1}, strips across the CV width),
* every CV: ``sub_cell`` x ``sub_cell`` points (for the interface forces and the
  minimum gap).

The Reynolds discretisation (:mod:`.reynolds`) integrates ``H^-3`` and ``H^-2`` along each
strip, which is exact for a step anywhere in the segment in the incompressible limit.
If the geometry offers ``edges_x_m()`` / ``edges_y_m()``, :func:`make_grid` moves the nearest
grid lines onto the edges (``align_edges=True``), which makes the strip integrals exact.

Exact face integrals (:mod:`.face_integrals`, ``GapSampling.face_integrals``): the same
strip integrals formed from the polygon-edge/wall-offset crossings, exact for flat, plane
and wall-profile rails (test/test_face_integrals.py); :mod:`.face_coefficients` uses them
for geometries with rails (``Grid.faces``, default "auto"), the sub-point samples
otherwise.

Graded families (:func:`graded_coords`, ``make_grid(features_x=..., features_y=...)``):
one fixed mapping per design, nodes uniform in the mapped coordinate, so a sequence of
n is a Richardson sequence (n - 1 = k * ``base_intervals``: nested, rail edges on nodes).
With the features from a coarse pressure field (:func:`pressure_features`; the attitude
solver's ``grid_options={"adapt": "pressure"}``) and the "tvd" flux, the femto FH
converges monotonically (bench/air_bearing.py); uniform and snapped n x n grids oscillate
by ~1.5 % (the rails' position inside the cells changes with n).

The gap at a sample is ``h = fh + pitch*(L - x) - roll*(y - W/2) + r(x, y)`` (format note);
the plane part factorises into an x and a y factor, stored separately (``*_ax``, ``*_ay``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hdd_sim_ros.core.airbearing.reynolds.face_integrals import FaceQuadrature, build_face_quadrature

FACE_METHODS = ("auto", "exact", "sampled")
"""``Grid.faces``: strip integrals exact (:mod:`.face_integrals`), sampled, or exact when
the geometry has rails (:mod:`.face_coefficients`)."""


@dataclass(frozen=True)
class Grid:
    """Node coordinates of a tensor grid over the slider (m).

    x_m : (nx,) increasing, x_m[0] = 0, x_m[-1] = L
    y_m : (ny,) increasing, y_m[0] = 0, y_m[-1] = W; ny = 1 means an infinitely wide
          slider (1-D problem: no side edges, all quantities per the full width W)
    """

    x_m: np.ndarray
    y_m: np.ndarray
    length_m: float
    width_m: float
    sub_along: int = 8
    sub_across: int = 2
    sub_cell: int = 2
    faces: str = "auto"

    def __post_init__(self):
        x = np.asarray(self.x_m, float)
        y = np.asarray(self.y_m, float)
        if x.ndim != 1 or x.size < 3:
            raise ValueError(f"grid.nx: need at least 3 nodes in x, got {x.size}; use nx >= 3")
        if y.ndim != 1 or (y.size != 1 and y.size < 3):
            raise ValueError(f"grid.ny: need ny = 1 (1-D) or ny >= 3, got {y.size}")
        if np.any(np.diff(x) <= 0) or (y.size > 1 and np.any(np.diff(y) <= 0)):
            raise ValueError("grid.x_m/y_m: node coordinates must be strictly increasing")
        for name in ("sub_along", "sub_across", "sub_cell"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"grid.{name}: must be >= 1, got {getattr(self, name)!r}")
        if self.faces not in FACE_METHODS:
            raise ValueError(f"grid.faces: {self.faces!r} unknown; valid: {', '.join(FACE_METHODS)}")
        object.__setattr__(self, "x_m", x)
        object.__setattr__(self, "y_m", y)

    @property
    def nx(self) -> int:
        return self.x_m.size

    @property
    def ny(self) -> int:
        return self.y_m.size

    @property
    def one_d(self) -> bool:
        return self.ny == 1

    def cv_bounds_x(self):
        """(west, east) CV bounds in x, each (nx,) (m)."""
        mid = 0.5 * (self.x_m[1:] + self.x_m[:-1])
        return np.r_[self.x_m[0], mid], np.r_[mid, self.x_m[-1]]

    def cv_bounds_y(self):
        """(south, north) CV bounds in y, each (ny,) (m); [0, W] when ny = 1."""
        if self.one_d:
            return np.array([0.0]), np.array([self.width_m])
        mid = 0.5 * (self.y_m[1:] + self.y_m[:-1])
        return np.r_[self.y_m[0], mid], np.r_[mid, self.y_m[-1]]

    def cv_area_m2(self):
        """(ny, nx) CV areas (m^2); they sum to L*W."""
        w, e = self.cv_bounds_x()
        s, n = self.cv_bounds_y()
        return np.outer(n - s, e - w)


def _snap_lines(coords, edges, lo, hi):
    """Move the nearest interior grid line onto each edge strictly inside (lo, hi)."""
    c = coords.copy()
    if edges is None:
        return c
    taken = np.zeros(c.size, bool)
    taken[[0, -1]] = True
    for e in np.unique(np.asarray(edges, float)):
        if not (lo < e < hi):
            continue
        i = int(np.argmin(np.abs(c - e)))
        if i in (0, c.size - 1):
            continue
        h = 0.5 * (c[i + 1] - c[i - 1])
        if taken[i] or abs(c[i] - e) > 0.5 * h:
            continue
        lo_ok = c[i - 1] < e - 0.3 * h
        hi_ok = c[i + 1] > e + 0.3 * h
        if lo_ok and hi_ok:
            c[i] = e
            taken[i] = True
    return c


def _clustered(n, length, te_refine, te_width):
    """n nodes on [0, length], density 1 + (te_refine - 1) exp(-(length - x)/te_width)."""
    xf = np.linspace(0.0, length, 20 * n)
    rho = 1.0 + (te_refine - 1.0) * np.exp(-(length - xf) / (te_width * length))
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (rho[1:] + rho[:-1]) * np.diff(xf))])
    x = np.interp(np.linspace(0.0, cum[-1], n), cum, xf)
    x[0], x[-1] = 0.0, length
    return x


BASE_INTERVALS = 64
"""Interval count of the coarsest member of a graded grid family (:func:`graded_coords`)."""


def graded_coords(n, length, features=(), grading=12.0, align=(), base_intervals=BASE_INTERVALS):
    """n nodes on [0, length]: member of a fixed family graded toward ``features``.

    One mapping x(s), s in [0, 1], fixed by the features, ``align`` and ``base_intervals``
    (B) alone -- not by n -- and the nodes at uniform s: x_i = x(i/(n-1)). So the grids
    of a sequence differ only by the mapped spacing 1/(n-1) (Richardson extrapolation
    applies), and for n - 1 = k B the grid of k is nested in that of 2k.

    1. Target spacing, growing linearly with the distance to the nearest feature::

           h(x) ~ phi(x) = min(1, min_e (phi_e + grading |x - x_e| / length))

       (a geometric progression of ratio ~ 1 + grading/(n - 1) away from each feature,
       phi_e times the base spacing at feature x_e); s0(x) = int 1/phi / int_0^L 1/phi.
    2. Every feature and ``align`` position (rail edges) a is moved in s onto the nearest
       multiple r/B by a piecewise-linear stretch of s0: for n - 1 = k B they are grid
       nodes. A position is skipped (left where it falls) if its nearest integer is taken
       or the stretch would change a piece's spacing by more than 2x (crowded edges, e.g.
       tfc3's 90 y edges on 64 base intervals), so neighbour spacing ratios stay bounded.

    features : ((x_e_m, phi_e), ...) with 0 < phi_e < 1 (phi_e >= 1: no grading)
    """
    n = int(n)
    B = int(base_intervals)
    if B < 2:
        raise ValueError(f"base_intervals: must be >= 2, got {base_intervals!r}")
    feats = [(float(x), float(f)) for x, f in features if 0.0 <= x <= length and 0 < f < 1]
    # the stretch's kinks (features, align positions) are knots of the fine mapping, so
    # they land on their nodes exactly whatever n (without: ~nm off, and for n > ~20k
    # a node assigned to an edge below can overtake its neighbour)
    knots = [float(a) for a in (*(x for x, _ in feats), *align) if 0.0 < float(a) < length]
    if not feats:
        xf = np.union1d(np.linspace(0.0, length, 4001), knots)
        s0 = xf / length
    else:
        fmin = min(f for _, f in feats)
        pts = [np.linspace(0.0, length, 4001)]
        for xe, _ in feats:
            d = length * np.geomspace(1e-3 * fmin / B, 2.0, 800)
            pts += [xe - d, xe + d]
        xf = np.unique(np.clip(np.concatenate(pts + [np.asarray(knots, float)]), 0.0, length))
        phi = np.ones_like(xf)
        for xe, f in feats:
            phi = np.minimum(phi, f + grading * np.abs(xf - xe) / length)
        rho = 1.0 / phi
        s0 = np.concatenate([[0.0], np.cumsum(0.5 * (rho[1:] + rho[:-1]) * np.diff(xf))])
        s0 /= s0[-1]
    k = s0 * B
    want = sorted({x for x, _ in feats} | {float(a) for a in align})
    bx, bk, bka = [0.0], [0.0], [0.0]
    for a in want:
        if not 0.0 < a < length or a - bx[-1] < 1e-9 * length:
            continue
        ka = float(np.interp(a, xf, k))
        r = float(round(ka))
        # the stretch may change a piece's spacing by at most 2x (and the remaining
        # piece must keep >= 1 interval): crowded edges are skipped, not pushed
        if r < bk[-1] + 1.0 or r > B - 1 or not 0.5 <= (r - bk[-1]) / (ka - bka[-1]) <= 2.0:
            continue
        bx.append(a)
        bk.append(r)
        bka.append(ka)
    bx.append(length)
    bk.append(float(B))
    kb = np.interp(np.array(bx), xf, k)
    kk = np.interp(k, kb, np.array(bk))               # stretched s * B on the fine points
    x = np.interp(np.linspace(0.0, B, n), kk, xf)
    x[0], x[-1] = 0.0, length
    m = n - 1
    if m % B == 0:
        for a, r in zip(bx[1:-1], bk[1:-1]):
            x[int(r) * (m // B)] = a
    return x


def make_grid(geometry, nx: int, ny: int, *, align_edges: bool = True,
              sub_along: int = 8, sub_across: int = 2, sub_cell: int = 2, faces: str = "auto",
              te_refine: float = 1.0, te_width: float = 0.05,
              features_x=(), features_y=(), grading: float = 12.0,
              base_intervals: int = BASE_INTERVALS) -> Grid:
    """nx x ny tensor grid over the slider: uniform, or graded toward features.

    Parameters
    ----------
    geometry : duck type with ``length_m``, ``width_m`` and optionally ``edges_x_m()``,
        ``edges_y_m()`` (sorted edge positions, m)
    nx, ny : node counts (nx >= 3; ny >= 3, or ny = 1 for an infinitely wide slider)
    align_edges : rail edges on grid lines (without features: the nearest line moved onto
        each edge; with features: a smooth piecewise stretch, see :func:`graded_coords`)
    te_refine, te_width : legacy trailing-edge clustering (density 1 + (te_refine - 1)
        exp(-(L - x)/(te_width L))), used only without features
    features_x, features_y : ((position_m, phi), ...) grading targets (see
        :func:`graded_coords`; :func:`pressure_features` picks them from a solution)
    grading : growth of the spacing with the distance to a feature (per length)
    base_intervals : interval count B of the coarsest graded grid; graded grids with
        n - 1 = k B put every feature and rail edge on a node (:func:`graded_coords`)
    faces : strip integrals of the Reynolds faces: "auto" (exact when the geometry has
        rails), "exact" or "sampled" (:mod:`.face_coefficients`)
    """
    if not te_refine >= 1.0:
        raise ValueError(f"te_refine: must be >= 1 (1 = uniform), got {te_refine!r}")
    if int(nx) < 3:
        raise ValueError(f"grid.nx: need at least 3 nodes in x, got {nx}; use nx >= 3")
    if int(ny) != 1 and int(ny) < 3:
        raise ValueError(f"grid.ny: need ny = 1 (1-D) or ny >= 3, got {ny}")
    if not grading > 0:
        raise ValueError(f"grading: must be > 0, got {grading!r}")
    L, W = float(geometry.length_m), float(geometry.width_m)
    ex = geometry.edges_x_m() if align_edges and hasattr(geometry, "edges_x_m") else None
    ey = geometry.edges_y_m() if align_edges and hasattr(geometry, "edges_y_m") else None
    family = bool(len(features_x) or len(features_y))
    if family:
        x = graded_coords(int(nx), L, features_x, grading, () if ex is None else ex, base_intervals)
    else:
        x = np.linspace(0.0, L, int(nx)) if te_refine == 1.0 else _clustered(int(nx), L, te_refine, te_width)
        x = _snap_lines(x, ex, 0.0, L)
    if int(ny) == 1:
        y = np.array([0.5 * W])
    elif family:
        y = graded_coords(int(ny), W, features_y, grading, () if ey is None else ey, base_intervals)
    else:
        y = _snap_lines(np.linspace(0.0, W, int(ny)), ey, 0.0, W)
    return Grid(x, y, L, W, int(sub_along), int(sub_across), int(sub_cell), faces)


def _edge_features(coords, grad, edges, ratio, phi_min):
    """((e, phi_e), ...): the edges e (and the ends of ``coords``) whose largest interval
    value of ``grad`` within one interval reaches ``ratio`` times the maximum, with
    phi_e = phi_min * max / eps_e (reference eq. 7.13-7.14 on the edges)."""
    if grad.size == 0:
        return ()
    mid = 0.5 * (coords[1:] + coords[:-1])
    gmax = float(grad.max())
    if not gmax > 0:
        return ()
    h = np.diff(coords)
    out = []
    for e in np.unique(np.r_[coords[0], coords[-1], np.asarray(edges, float)]):
        near = np.abs(mid - e) <= h + 1e-15
        if not near.any():
            continue
        eps = float(grad[near].max()) / gmax
        if eps >= ratio:
            out.append((float(e), float(min(1.0, phi_min / eps))))
    return tuple(out)


def _interval_gradients(grid: Grid, F):
    """Largest |dF/dx| over y on each x interval, and |dF/dy| over x on each y interval."""
    gx = np.max(np.abs(np.diff(F, axis=1)) / np.diff(grid.x_m)[None, :], axis=0)
    if grid.one_d:
        return gx, np.zeros(0)
    return gx, np.max(np.abs(np.diff(F, axis=0)) / np.diff(grid.y_m)[:, None], axis=1)


def _features(geometry, grid: Grid, F, ratio, phi_min):
    gx, gy = _interval_gradients(grid, F)
    ex = geometry.edges_x_m() if hasattr(geometry, "edges_x_m") else ()
    fx = _edge_features(grid.x_m, gx, ex, ratio, phi_min)
    if grid.one_d:
        return fx, ()
    ey = geometry.edges_y_m() if hasattr(geometry, "edges_y_m") else ()
    return fx, _edge_features(grid.y_m, gy, ey, ratio, phi_min)


def pressure_features(geometry, grid: Grid, P, *, ratio: float = 0.1, phi_min: float = 0.05):
    """Grading targets from a (coarse) pressure field: the rail edges carrying steep pressure.

    Pressure criterion of reference eq. 7.12-7.14: on each grid interval the largest
    |dP/dx| over y (and |dP/dy| over x); a rail edge (``edges_x_m``/``edges_y_m``, and the
    slider ends) is a feature if the largest gradient on the coarse intervals within one
    interval of it reaches ``ratio`` times the maximum, with phi_e = phi_min * max / eps_e
    (the steepest edge gets the finest spacing).

    P : (ny*nx,) p/p_a on ``grid``. Returns (features_x, features_y) for :func:`make_grid`.
    """
    return _features(geometry, grid, np.asarray(P, float).reshape(grid.ny, grid.nx), ratio, phi_min)


def geometry_features(geometry, grid: Grid, gap_m, *, ratio: float = 0.1, phi_min: float = 0.05):
    """Grading targets from the gap: the rail edges where the gap changes steeply.

    Geometry criterion of reference eq. 7.12-7.14 (the one the reference found necessary
    where the pressure criterion misses large recess transitions, its C_slider, 7.3), on
    the relative gap: eps = |d ln h/dx| (and /dy) on each interval, so a wall ramp from a
    1.6 um cavity onto a 0.1 um rail counts as much as a step at the trailing pad, whatever
    its pressure (tfc3's sub-ambient rail noses, whose pressure the trailing pad inherits,
    issue 12). Same selection and phi_e as :func:`pressure_features`.

    gap_m : (ny, nx) gap at the nodes of ``grid`` (m, > 0).
    """
    h = np.asarray(gap_m, float).reshape(grid.ny, grid.nx)
    if not np.all(h > 0):
        raise ValueError("geometry_features: the gap must be > 0 at every node")
    return _features(geometry, grid, np.log(h), ratio, phi_min)


def merge_features(*families):
    """Union of feature tuples, the finest phi where a position repeats."""
    out: dict = {}
    for fam in families:
        for e, phi in fam:
            out[e] = min(phi, out.get(e, 1.0))
    return tuple(sorted(out.items()))


def _sub_points(lo, hi, m):
    """(n, m) mid-points of m equal sub-intervals of each [lo_k, hi_k]."""
    t = (np.arange(m) + 0.5) / m
    return lo[:, None] + (hi - lo)[:, None] * t[None, :]


@dataclass(frozen=True)
class GapSampling:
    """Recess sampled on the sub-points of a grid (m); see the module docstring.

    xf_r : (ny, sub_across, nx-1, sub_along) recess on x-face strips
    xf_ax : (nx-1, sub_along) L - x at those points;  xf_ay : (ny, sub_across) y - W/2
    yf_r : (ny-1, sub_along, nx, sub_across) recess on y-face strips
    yf_ax : (nx, sub_across);  yf_ay : (ny-1, sub_along)
    cv_r : (ny, sub_cell, nx, sub_cell) recess inside the CVs
    cv_ax : (nx, sub_cell), cv_ay : (ny, sub_cell); cv_x_m, cv_y_m: the coordinates
    node_r : (ny, nx) recess at the nodes
    """

    grid: Grid
    xf_r: np.ndarray
    xf_ax: np.ndarray
    xf_ay: np.ndarray
    yf_r: np.ndarray
    yf_ax: np.ndarray
    yf_ay: np.ndarray
    cv_r: np.ndarray
    cv_ax: np.ndarray
    cv_ay: np.ndarray
    cv_x_m: np.ndarray
    cv_y_m: np.ndarray
    node_r: np.ndarray
    geometry: object = None
    xq: FaceQuadrature | None = None
    yq: FaceQuadrature | None = None

    def face_integrals(self, fh_m, pitch_rad, roll_rad, h_ref_m, derivatives=False):
        """Exact strip integrals of every face (:mod:`.face_integrals`), dimensionless.

        Returns (g3x, hcx, g3y, hcy): g3 = <1 / int H^-3 dX> and hc = <int H^-2 dX /
        int H^-3 dX> averaged across each face, x faces (ny, nx-1), y faces (ny-1, nx),
        H = h/h_ref_m, X = x/L -- the quantities :func:`.reynolds._strip_integrals` forms
        from the sub-point samples, here without the staircase error. With
        ``derivatives`` also (dg3x, dhcx, dg3y, dhcy), each (3, ...) d/d(fh, pitch, roll).
        """
        key = (float(fh_m), float(pitch_rad), float(roll_rad), float(h_ref_m))
        memo = getattr(self, "_integrals_last", None)   # the loads ask for the Reynolds solve's attitude
        if memo is not None and memo[0] == key and (memo[1] or not derivatives):
            return memo[2] if derivatives else memo[2][:4]
        g = self.grid
        if self.xq is None:  # built on first use: ~0.2-2.5 s per grid, not needed by the default path
            xq, yq = _build_quadratures(self.geometry, g)
            object.__setattr__(self, "xq", xq)
            object.__setattr__(self, "yq", yq)
        args = (fh_m, pitch_rad, roll_rad, g.length_m, g.width_m, h_ref_m, derivatives)
        ox = self.xq.integrals(*args)
        if self.yq is None:
            z, dz = np.zeros((0, g.nx)), np.zeros((3, 0, g.nx))
            oy = (z, z, dz, dz) if derivatives else (z, z)
        else:
            oy = self.yq.integrals(*args)
        out = (ox[0], ox[1], oy[0], oy[1]) if not derivatives else \
            (ox[0], ox[1], oy[0], oy[1], ox[2], ox[3], oy[2], oy[3])
        object.__setattr__(self, "_integrals_last", (key, derivatives, out))
        return out

    def last_face_integrals(self, h_ref_m):
        """(theta (3,), the 8 arrays of ``face_integrals(..., derivatives=True)``) of the last
        call, if it had derivatives at this ``h_ref_m``; else None (a Taylor base for the
        loads, as the transient film's coefficients use one)."""
        memo = getattr(self, "_integrals_last", None)
        if memo is None or not memo[1] or memo[0][3] != float(h_ref_m):
            return None
        return np.array(memo[0][:3]), memo[2]

    def plane(self, ax, ay, fh_m, pitch_rad, roll_rad):
        """Plane part of the gap fh + pitch*ax - roll*ay for 4-D sample layouts (m)."""
        return fh_m + pitch_rad * ax[None, None] - roll_rad * ay[:, :, None, None]

    def xface_gap_m(self, fh_m, pitch_rad, roll_rad):
        """(ny, sub_across, nx-1, sub_along) gap on the x-face strips (m)."""
        return self.plane(self.xf_ax, self.xf_ay, fh_m, pitch_rad, roll_rad) + self.xf_r

    def yface_gap_m(self, fh_m, pitch_rad, roll_rad):
        """(ny-1, sub_along, nx, sub_across) gap on the y-face strips (m)."""
        return self.plane(self.yf_ax, self.yf_ay, fh_m, pitch_rad, roll_rad) + self.yf_r

    def cv_gap_m(self, fh_m, pitch_rad, roll_rad):
        """(ny, sub_cell, nx, sub_cell) gap at the CV sub-points (m)."""
        return self.plane(self.cv_ax, self.cv_ay, fh_m, pitch_rad, roll_rad) + self.cv_r

    def node_gap_m(self, fh_m, pitch_rad, roll_rad):
        """(ny, nx) gap at the nodes (m)."""
        g = self.grid
        return (fh_m + pitch_rad * (g.length_m - g.x_m)[None, :]
                - roll_rad * (g.y_m - 0.5 * g.width_m)[:, None] + self.node_r)


def sample_gap(geometry, grid: Grid) -> GapSampling:
    """Sample ``geometry.recess_m`` on all sub-points of ``grid`` (one vectorized call each)."""
    L, W = grid.length_m, grid.width_m
    ma, mc, mk = grid.sub_along, grid.sub_across, grid.sub_cell
    x, y = grid.x_m, grid.y_m
    xw, xe = grid.cv_bounds_x()
    ys, yn = grid.cv_bounds_y()

    def rec(xs, ys_):  # xs (..., ) ys_ broadcast -> recess of same shape
        X, Y = np.broadcast_arrays(xs, ys_)
        r = np.asarray(geometry.recess_m(X.ravel(), Y.ravel()), float).reshape(X.shape)
        if not np.all(np.isfinite(r)):
            raise ValueError("geometry.recess_m: returned non-finite values")
        return r

    # x-face strips: x along the segment (nx-1, ma), y across the CV height (ny, mc)
    xs_x = _sub_points(x[:-1], x[1:], ma)
    xs_y = _sub_points(ys, yn, mc)
    xf_r = rec(xs_x[None, None], xs_y[:, :, None, None])
    # y-face strips: y along the segment (ny-1, ma), x across the CV width (nx, mc)
    if grid.one_d:
        ys_y = np.zeros((0, ma))
    else:
        ys_y = _sub_points(y[:-1], y[1:], ma)
    ys_x = _sub_points(xw, xe, mc)
    yf_r = rec(ys_x[None, None], ys_y[:, :, None, None])
    # CV sub-points
    cv_x = _sub_points(xw, xe, mk)
    cv_y = _sub_points(ys, yn, mk)
    cv_r = rec(cv_x[None, None], cv_y[:, :, None, None])
    node_r = rec(x[None, :], y[:, None])
    return GapSampling(
        grid=grid, xf_r=xf_r, xf_ax=L - xs_x, xf_ay=xs_y - 0.5 * W,
        yf_r=yf_r, yf_ax=L - ys_x, yf_ay=ys_y - 0.5 * W,
        cv_r=cv_r, cv_ax=L - cv_x, cv_ay=cv_y - 0.5 * W, cv_x_m=cv_x, cv_y_m=cv_y,
        node_r=node_r, geometry=geometry)


def _build_quadratures(geometry, grid: Grid):
    """Exact face quadratures (x faces, y faces or None) of :mod:`.face_integrals`."""
    x, y = grid.x_m, grid.y_m
    ys, yn = grid.cv_bounds_y()
    xw, xe = grid.cv_bounds_x()
    mc = int(grid.sub_across)
    exact = hasattr(geometry, "rails") or hasattr(geometry, "edges_x_m")
    ua = 0 if exact else int(grid.sub_along)
    xq = build_face_quadrature(geometry, x[:-1], x[1:], ys, yn, along_x=True, m=mc, uniform_along=ua)
    yq = None if grid.one_d else build_face_quadrature(geometry, y[:-1], y[1:], xw, xe,
                                                       along_x=False, m=mc, uniform_along=ua)
    return xq, yq


__all__ = ["Grid", "GapSampling", "make_grid", "sample_gap", "graded_coords",
           "pressure_features", "geometry_features", "merge_features", "BASE_INTERVALS", "FACE_METHODS"]
