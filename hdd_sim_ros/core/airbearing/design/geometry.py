"""Air-bearing surface (ABS) geometry of a slider: rails, walls, taper, crown, TFC bump.

Conventions (``shared/reference/cml_rail_format.md``, CML Air ``rail.dat``): x from the
leading edge (0) to the trailing edge (L), y across the width (0..W), +y toward the disk OD;
the recess r(x, y) is measured into the slider from the ABS reference plane (m).

Recess at a point, in this order:

1. ``base_recess_m`` outside all rails;
2. rails are tested from the last to the first and the first polygon containing the point
   sets the depth (later rails win where they overlap; points on an edge count as inside).
   A rail's depth is flat (``depth_m``) or a plane through the recesses ``plane_depths_m``
   given at its first three vertices (CML ``istep == 0``);
3. wall profiles slope the rail edges: for an edge carrying wall profile w, a point outside
   that rail at distance d from the edge segment, d within the profile's range, gets
   r = min(r, w(d)) (w linear in the tabulated distance/recess pairs, outward distance > 0),
   but only where the step-2 recess there is not deeper than the profile's last recess
   (+ 1 pm): a wall descends to the level around the rail, and a deeper etch around it
   removes it (so a pad's 0 -> 0.1 um wall does not reappear in a 1.6 um cavity where the
   pad's edge meets the cavity edge). This rule is ours; the CML note does not say;
4. leading-edge taper: for x < taper_length, r = max(taper_angle * (taper_length - x), r);
5. r -= crown*4 xi(1-xi) + camber*4 eta(1-eta) + twist*4(xi-1/2)(eta-1/2), xi = x/L, eta = y/W;
6. r -= TFC protrusion (:class:`BumpProtrusion` or :class:`MapProtrusion`).

Steps 5 and 6 can make r negative (crown, camber and the TFC bump stand above the ABS
reference plane); the gap h = FH + pitch (L - x) - roll (y - W/2) + r stays the solver's job.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hdd_sim_ros.core.airbearing.design.polygon import PointIndex, contains, segment_distance, self_intersections

VERTEX_TOL_M = 1.0e-9
"""Rail vertices may lie this far (m) outside the slider outline (round-off of mm inputs)."""
WALL_LEVEL_TOL_M = 1.0e-12
"""A wall applies where the surrounding recess is <= its last recess + this (m)."""

BUMP_SHAPES = ("gaussian", "cosine")


def _check_finite(name, value, positive=False, nonneg=False):
    if not (isinstance(value, (int, float)) and math.isfinite(value)):
        raise ValueError(f"{name}: must be a finite number, got {value!r}")
    if positive and value <= 0:
        raise ValueError(f"{name}: must be > 0, got {value!r}")
    if nonneg and value < 0:
        raise ValueError(f"{name}: must be >= 0, got {value!r}")


@dataclass(frozen=True)
class BumpProtrusion:
    """Parametric TFC bump (all lengths m); see the module docstring for the shapes."""

    peak_m: float
    center_x_m: float
    center_y_m: float
    radius_x_m: float
    radius_y_m: float
    shape: str = "gaussian"

    def __post_init__(self):
        _check_finite("tfc.peak", self.peak_m, nonneg=True)
        _check_finite("tfc.center_x", self.center_x_m)
        _check_finite("tfc.center_y", self.center_y_m)
        _check_finite("tfc.radius_x", self.radius_x_m, positive=True)
        _check_finite("tfc.radius_y", self.radius_y_m, positive=True)
        if self.shape not in BUMP_SHAPES:
            raise ValueError(f"tfc.shape: {self.shape!r} unknown; valid: {', '.join(BUMP_SHAPES)}")

    def height_m(self, x, y) -> np.ndarray:
        """Protrusion (m) at points x, y (m, broadcastable arrays)."""
        u = (np.asarray(x, dtype=float) - self.center_x_m) / self.radius_x_m
        v = (np.asarray(y, dtype=float) - self.center_y_m) / self.radius_y_m
        rho2 = u * u + v * v
        if self.shape == "gaussian":
            return self.peak_m * np.exp(-0.5 * rho2)
        rho = np.sqrt(rho2)
        return np.where(rho < 1.0, 0.5 * self.peak_m * (1.0 + np.cos(np.pi * np.minimum(rho, 1.0))), 0.0)


@dataclass(frozen=True)
class MapProtrusion:
    """Tabulated protrusion.

    Parameters
    ----------
    x_m : (nx,) strictly increasing grid x (m)
    y_m : (ny,) strictly increasing grid y (m)
    height_m_grid : (ny, nx) nested tuples, protrusion (m) at (y_m[j], x_m[i])
    """

    x_m: tuple
    y_m: tuple
    height_m_grid: tuple

    def __post_init__(self):
        x = np.asarray(self.x_m, dtype=float)
        y = np.asarray(self.y_m, dtype=float)
        for name, g in (("tfc.map.x", x), ("tfc.map.y", y)):
            if g.ndim != 1 or g.size < 2 or not np.all(np.isfinite(g)) or np.any(np.diff(g) <= 0):
                raise ValueError(f"{name}: need >= 2 finite, strictly increasing coordinates")
        h = np.asarray(self.height_m_grid, dtype=float)
        if h.shape != (y.size, x.size):
            raise ValueError(
                f"tfc.map.height: shape {h.shape} must be (len(y), len(x)) = ({y.size}, {x.size}); "
                "give one row per y value")
        if not np.all(np.isfinite(h)):
            raise ValueError("tfc.map.height: all heights must be finite")

    def height_m(self, x, y) -> np.ndarray:
        """Bilinear interpolation of the map at x, y (m); 0 outside the map."""
        gx = np.asarray(self.x_m, dtype=float)
        gy = np.asarray(self.y_m, dtype=float)
        h = np.asarray(self.height_m_grid, dtype=float)
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        i = np.clip(np.searchsorted(gx, x, side="right") - 1, 0, gx.size - 2)
        j = np.clip(np.searchsorted(gy, y, side="right") - 1, 0, gy.size - 2)
        tx = (x - gx[i]) / (gx[i + 1] - gx[i])
        ty = (y - gy[j]) / (gy[j + 1] - gy[j])
        val = ((1 - tx) * (1 - ty) * h[j, i] + tx * (1 - ty) * h[j, i + 1]
               + (1 - tx) * ty * h[j + 1, i] + tx * ty * h[j + 1, i + 1])
        outside = (x < gx[0]) | (x > gx[-1]) | (y < gy[0]) | (y > gy[-1])
        return np.where(outside, 0.0, val)


@dataclass(frozen=True)
class WallProfile:
    """Sloped rail edge: recess (m) as a function of the outward distance (m) from the edge.

    ``distance_m`` strictly increasing, >= 0; ``recess_m`` >= 0, same length (>= 2).
    """

    name: str
    distance_m: tuple
    recess_m: tuple

    def __post_init__(self):
        d = np.asarray(self.distance_m, dtype=float)
        r = np.asarray(self.recess_m, dtype=float)
        where = f"walls.{self.name}"
        if d.ndim != 1 or d.size < 2 or r.shape != d.shape:
            raise ValueError(f"{where}: need >= 2 distance and recess values of equal count, "
                             f"got {d.size} distances and {r.size} recesses")
        if not (np.all(np.isfinite(d)) and np.all(np.isfinite(r))):
            raise ValueError(f"{where}: distances and recesses must be finite")
        if d[0] < 0 or np.any(np.diff(d) <= 0):
            raise ValueError(f"{where}.distance: must start >= 0 and increase strictly, got {d.tolist()}")
        if np.any(r < 0):
            raise ValueError(f"{where}.recess: must be >= 0 (recess is measured into the slider), got {r.tolist()}")

    def __call__(self, d):
        return np.interp(d, self.distance_m, self.recess_m)


@dataclass(frozen=True)
class Rail:
    """One etch-level polygon of the ABS.

    Parameters
    ----------
    name : label used in messages and files
    vertices_m : ((x, y), ...) polygon vertices (m), in order, not closed, >= 3
    depth_m : flat recess (m, >= 0; 0 = ABS top); exactly one of depth_m / plane_depths_m
    plane_depths_m : (d1, d2, d3) recesses (m) at the first three vertices: a sloped plane
    edge_walls : per vertex, the name of the wall profile on the edge from this vertex to
        the next, or None for a vertical wall; None altogether = all vertical
    """

    name: str
    vertices_m: tuple
    depth_m: float | None = None
    plane_depths_m: tuple | None = None
    edge_walls: tuple | None = None

    def vertices(self) -> np.ndarray:
        """(nv, 2) ndarray of the vertices (m)."""
        return np.asarray(self.vertices_m, dtype=float).reshape(-1, 2)

    def plane_coefficients(self) -> tuple[float, float, float]:
        """(a, b, c) with recess = a + b x + c y over the rail (m, -, -)."""
        if self.plane_depths_m is None:
            return float(self.depth_m), 0.0, 0.0
        v = self.vertices()[:3]
        M = np.column_stack([np.ones(3), v])
        return tuple(float(c) for c in np.linalg.solve(M, np.asarray(self.plane_depths_m, dtype=float)))


def _validate_rail(rail: Rail, i: int, length_m: float, width_m: float, wall_names) -> None:
    where = f"rails[{i}] ({rail.name!r})"
    v = rail.vertices()
    if v.shape[0] < 3 or v.size != 2 * v.shape[0]:
        raise ValueError(f"{where}.polygon: needs >= 3 vertices (x, y), got {v.shape[0]}")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{where}.polygon: vertex coordinates must be finite")
    bad = np.flatnonzero((v[:, 0] < -VERTEX_TOL_M) | (v[:, 0] > length_m + VERTEX_TOL_M)
                         | (v[:, 1] < -VERTEX_TOL_M) | (v[:, 1] > width_m + VERTEX_TOL_M))
    if bad.size:
        k = int(bad[0])
        raise ValueError(f"{where}.polygon[{k}]: vertex ({v[k, 0]:.6g}, {v[k, 1]:.6g}) m lies outside the "
                         f"slider 0..{length_m:.6g} x 0..{width_m:.6g} m; move it inside")
    dup = np.flatnonzero(np.all(np.abs(v - np.roll(v, -1, axis=0)) <= 1e-15, axis=1))
    if dup.size:
        raise ValueError(f"{where}.polygon[{int(dup[0])}]: repeats the next vertex; remove the duplicate")
    pairs = self_intersections(v)
    if pairs:
        a, b = pairs[0]
        raise ValueError(f"{where}.polygon: self-intersecting (edge {a} meets edge {b}); "
                         "list the vertices of a simple polygon in order around it")
    if (rail.depth_m is None) == (rail.plane_depths_m is None):
        raise ValueError(f"{where}: give exactly one of depth or plane_depths (3 values)")
    if rail.depth_m is not None:
        if not (math.isfinite(rail.depth_m) and rail.depth_m >= 0):
            raise ValueError(f"{where}.depth: must be >= 0 (recess into the slider), got {rail.depth_m!r}")
    else:
        d = np.asarray(rail.plane_depths_m, dtype=float)
        if d.shape != (3,) or not np.all(np.isfinite(d)) or np.any(d < 0):
            raise ValueError(f"{where}.plane_depths: need 3 finite recesses >= 0, got {rail.plane_depths_m!r}")
        area2 = abs((v[1, 0] - v[0, 0]) * (v[2, 1] - v[0, 1]) - (v[1, 1] - v[0, 1]) * (v[2, 0] - v[0, 0]))
        if area2 <= 1e-12 * max(length_m, width_m) ** 2:
            raise ValueError(f"{where}.plane_depths: the first three vertices are colinear, so they do "
                             "not define a plane; start the polygon at three non-colinear vertices")
        a, b, c = rail.plane_coefficients()
        r = a + b * v[:, 0] + c * v[:, 1]
        if np.any(r < -1e-15):
            k = int(np.argmin(r))
            raise ValueError(f"{where}.plane_depths: the plane gives a negative recess {r[k]:.3g} m at "
                             f"vertex {k}; change the three depths")
    if rail.edge_walls is not None:
        if len(rail.edge_walls) != v.shape[0]:
            raise ValueError(f"{where}.edge_walls: need one entry per vertex ({v.shape[0]}), got "
                             f"{len(rail.edge_walls)}")
        for k, w in enumerate(rail.edge_walls):
            if w is not None and w not in wall_names:
                raise ValueError(f"{where}.edge_walls[{k}]: wall {w!r} undefined; defined: "
                                 f"{', '.join(sorted(wall_names)) or '(none)'}")


@dataclass(frozen=True)
class SliderGeometry:
    """The slider body and its air-bearing surface (all SI: m, rad).

    Parameters
    ----------
    length_m, width_m, thickness_m : slider dimensions L (x), W (y), thickness (m), > 0
    rails : tuple of :class:`Rail`, in CML order (later rails win where they overlap)
    walls : tuple of :class:`WallProfile` referenced by name from ``Rail.edge_walls``
    taper_length_m, taper_angle_rad : leading-edge taper (0 <= length <= L)
    base_recess_m : recess outside all rails (m, >= 0)
    crown_m, camber_m, twist_m : curvature heights (m; positive crown bulges toward the disk)
    protrusion : TFC bump (:class:`BumpProtrusion` / :class:`MapProtrusion`) or None
    points_of_interest_m : ((x, y), ...) points where clearance is reported (m)
    name : design name
    """

    length_m: float
    width_m: float
    thickness_m: float
    rails: tuple = ()
    walls: tuple = ()
    taper_length_m: float = 0.0
    taper_angle_rad: float = 0.0
    base_recess_m: float = 0.0
    crown_m: float = 0.0
    camber_m: float = 0.0
    twist_m: float = 0.0
    protrusion: object = None
    points_of_interest_m: tuple = ()
    name: str = ""

    def __post_init__(self):
        for f in ("length_m", "width_m", "thickness_m"):
            value = getattr(self, f)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"slider.{f}: must be a positive number (m), got {value!r}")
        for f in ("taper_length_m", "taper_angle_rad", "base_recess_m"):
            value = getattr(self, f)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ValueError(f"slider.{f}: must be a number >= 0, got {value!r}")
        if self.taper_length_m > self.length_m:
            raise ValueError(f"slider.taper_length_m: {self.taper_length_m:.6g} m exceeds the slider length "
                             f"{self.length_m:.6g} m; shorten the taper")
        for f in ("crown_m", "camber_m", "twist_m"):
            if not math.isfinite(getattr(self, f)):
                raise ValueError(f"slider.{f}: must be finite")
        names = [w.name for w in self.walls]
        if len(set(names)) != len(names):
            raise ValueError(f"walls: names must be unique, got {names}")
        for i, rail in enumerate(self.rails):
            _validate_rail(rail, i, self.length_m, self.width_m, set(names))
        if self.protrusion is not None and not hasattr(self.protrusion, "height_m"):
            raise ValueError("tfc: protrusion must be a BumpProtrusion or MapProtrusion")

    # -- queries -------------------------------------------------------------------------
    def edges_x_m(self) -> np.ndarray:
        """Sorted unique x (m) of all rail vertices, with 0, L and the taper end."""
        xs = [0.0, self.length_m] + ([self.taper_length_m] if self.taper_length_m > 0 else [])
        for rail in self.rails:
            xs.extend(rail.vertices()[:, 0].tolist())
        return np.unique(np.round(np.asarray(xs), 12))

    def edges_y_m(self) -> np.ndarray:
        """Sorted unique y (m) of all rail vertices, with 0 and W."""
        ys = [0.0, self.width_m]
        for rail in self.rails:
            ys.extend(rail.vertices()[:, 1].tolist())
        return np.unique(np.round(np.asarray(ys), 12))

    def protrusion_m(self, x, y) -> np.ndarray:
        """TFC protrusion (m, toward the disk) at x, y (m); zeros without a protrusion."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        if self.protrusion is None:
            return np.zeros(x.shape)
        return np.asarray(self.protrusion.height_m(x, y), dtype=float)

    def recess_m(self, x, y, protrusion_scale: float = 1.0) -> np.ndarray:
        """Recess r(x, y) (m) at points x, y (m, broadcastable arrays of any shape).

        Follows steps 1-6 of the module docstring; ``protrusion_scale`` multiplies the TFC
        protrusion (1 = as designed, 0 = heater off). Result has the broadcast shape; it can
        be negative where crown/camber or the TFC bump stand above the ABS plane.
        """
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        shape = x.shape
        xf, yf = x.ravel(), y.ravel()
        index = PointIndex(xf, yf)
        xs, ys = index.xs, index.ys
        r = np.full(index.n, float(self.base_recess_m))
        insides = []
        for rail in self.rails:                                   # step 2: later rails win
            m = contains(index, rail.vertices())
            a, b, c = rail.plane_coefficients()
            r[m] = a + b * xs[m] + c * ys[m] if (b or c) else a
            insides.append(m)
        walls = {w.name: w for w in self.walls}
        r0 = r.copy()
        for rail, inside in zip(self.rails, insides):             # step 3: sloped edges
            if rail.edge_walls is None:
                continue
            v = rail.vertices()
            for k, wname in enumerate(rail.edge_walls):
                if wname is None:
                    continue
                wall = walls[wname]
                reach = float(wall.distance_m[-1])
                p, q = v[k], v[(k + 1) % len(v)]
                s = index.x_slice(min(p[0], q[0]) - reach, max(p[0], q[0]) + reach)
                cand = np.flatnonzero((ys[s] >= min(p[1], q[1]) - reach) & (ys[s] <= max(p[1], q[1]) + reach)
                                      & ~inside[s] & (r0[s] <= wall.recess_m[-1] + WALL_LEVEL_TOL_M)) + s.start
                if cand.size == 0:
                    continue
                d = segment_distance(xs[cand], ys[cand], p, q)
                ok = (d >= wall.distance_m[0]) & (d <= reach)
                cand, d = cand[ok], d[ok]
                r[cand] = np.minimum(r[cand], wall(d))
        if self.taper_length_m > 0:                               # step 4: taper
            t = xs < self.taper_length_m
            r[t] = np.maximum(self.taper_angle_rad * (self.taper_length_m - xs[t]), r[t])
        if self.crown_m or self.camber_m or self.twist_m:        # step 5: curvature
            xi, eta = xs / self.length_m, ys / self.width_m
            r -= (self.crown_m * 4 * xi * (1 - xi) + self.camber_m * 4 * eta * (1 - eta)
                  + self.twist_m * 4 * (xi - 0.5) * (eta - 0.5))
        out = np.empty(index.n)
        out[index.order] = r
        out = out.reshape(shape)
        if self.protrusion is not None and protrusion_scale:      # step 6: TFC bump
            out = out - protrusion_scale * self.protrusion_m(x, y)
        return out
