"""Vectorized planar polygon helpers for the air-bearing surface (no physics here).

Point-in-polygon by the crossing number (a vertical ray from each point toward +y, the
half-open rule ``(x1 <= px) != (x2 <= px)`` so that each vertex is counted once), points on
an edge counted inside (CML Air convention, ``shared/reference/cml_rail_format.md``), and
the distance from points to segments for wall profiles.

Speed: points are sorted by x once (:class:`PointIndex`); each edge then touches only the
contiguous slice of points whose x lies in the edge's x-range (plus a margin), so the cost
is about (number of points) x (edges crossed by a vertical line) instead of
(points) x (all edges). Units are whatever the caller uses (the geometry uses m).
"""
from __future__ import annotations

import numpy as np

ON_EDGE_TOL_M = 1.0e-12
"""Points closer than this to a polygon edge (m) count as on the edge, hence inside."""


class PointIndex:
    """Points sorted by x for slice queries.

    Parameters
    ----------
    x, y : (n,) ndarray
        Point coordinates (flattened).
    """

    def __init__(self, x: np.ndarray, y: np.ndarray):
        self.order = np.argsort(x, kind="stable")
        self.xs = np.ascontiguousarray(x[self.order], dtype=float)
        self.ys = np.ascontiguousarray(y[self.order], dtype=float)
        self.n = self.xs.size

    def x_slice(self, lo: float, hi: float, closed: bool = True) -> slice:
        """Slice of the sorted points with lo <= x <= hi (``closed``) or lo <= x < hi."""
        i0 = int(np.searchsorted(self.xs, lo, side="left"))
        i1 = int(np.searchsorted(self.xs, hi, side="right" if closed else "left"))
        return slice(i0, i1)


def edges_of(vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start and end points, each (n, 2), of the closed polygon's edges."""
    v = np.asarray(vertices, dtype=float)
    return v, np.roll(v, -1, axis=0)


def segment_distance(px, py, a, b) -> np.ndarray:
    """Euclidean distance from points (px, py) to the segment a-b (a, b: (2,) sequences)."""
    ax, ay = a
    dx, dy = b[0] - ax, b[1] - ay
    len2 = dx * dx + dy * dy
    if len2 == 0.0:
        return np.hypot(px - ax, py - ay)
    t = np.clip(((px - ax) * dx + (py - ay) * dy) / len2, 0.0, 1.0)
    return np.hypot(px - (ax + t * dx), py - (ay + t * dy))


def contains(index: PointIndex, vertices: np.ndarray, tol: float = ON_EDGE_TOL_M) -> np.ndarray:
    """Inside-or-on-edge mask of the indexed points (in sorted order), (n,) bool.

    Parameters
    ----------
    index : sorted points
    vertices : (nv, 2) ndarray, polygon vertices in order (either orientation), not closed
    tol : distance (same unit) within which a point counts as on an edge
    """
    inside = np.zeros(index.n, dtype=bool)
    starts, ends = edges_of(vertices)
    for (x1, y1), (x2, y2) in zip(starts, ends):
        if x1 != x2:
            s = index.x_slice(min(x1, x2), max(x1, x2), closed=False)
            px, py = index.xs[s], index.ys[s]
            y_edge = y1 + (px - x1) * ((y2 - y1) / (x2 - x1))
            inside[s] ^= py < y_edge
        # on-edge points: inside by convention
        s = index.x_slice(min(x1, x2) - tol, max(x1, x2) + tol)
        px, py = index.xs[s], index.ys[s]
        near = (py >= min(y1, y2) - tol) & (py <= max(y1, y2) + tol)
        if near.any():
            idx = np.flatnonzero(near)
            on = segment_distance(px[idx], py[idx], (x1, y1), (x2, y2)) <= tol
            inside[s.start + idx[on]] = True
    return inside


def signed_area(vertices: np.ndarray) -> float:
    """Shoelace signed area (positive counter-clockwise)."""
    x, y = np.asarray(vertices, dtype=float).T
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def self_intersections(vertices: np.ndarray, rel_tol: float = 1e-12) -> list[tuple[int, int]]:
    """Pairs (i, j) of non-adjacent edges that touch or cross; empty for a simple polygon.

    Edge i runs from vertex i to vertex i+1 (closing edge n-1 -> 0). Adjacent edges share
    a vertex and are not reported unless they overlap colinearly back on themselves.
    """
    v = np.asarray(vertices, dtype=float)
    n = len(v)
    a, b = edges_of(v)
    scale = max(float(np.ptp(v[:, 0])), float(np.ptp(v[:, 1])), 1e-300)
    eps = rel_tol * scale * scale

    def orient(p, q, r):  # (n,n) orientation of r relative to p->q
        return (q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1]) - (q[..., 1] - p[..., 1]) * (r[..., 0] - p[..., 0])

    A, B = a[:, None, :], b[:, None, :]
    C, D = a[None, :, :], b[None, :, :]
    o1, o2 = orient(A, B, C), orient(A, B, D)
    o3, o4 = orient(C, D, A), orient(C, D, B)
    proper = (o1 * o2 < -eps * eps) & (o3 * o4 < -eps * eps)

    def on_seg(p, q, r, o):  # r colinear with p-q and within its box
        return (np.abs(o) <= eps) & (np.minimum(p[..., 0], q[..., 0]) - 1e-12 * scale <= r[..., 0]) & (
            r[..., 0] <= np.maximum(p[..., 0], q[..., 0]) + 1e-12 * scale) & (
            np.minimum(p[..., 1], q[..., 1]) - 1e-12 * scale <= r[..., 1]) & (
            r[..., 1] <= np.maximum(p[..., 1], q[..., 1]) + 1e-12 * scale)

    touch = on_seg(A, B, C, o1) | on_seg(A, B, D, o2) | on_seg(C, D, A, o3) | on_seg(C, D, B, o4)
    hit = proper | touch
    i, j = np.triu_indices(n, k=1)
    adjacent = (j == i + 1) | ((i == 0) & (j == n - 1))
    pairs = [(int(p), int(q)) for p, q, adj in zip(i, j, adjacent) if hit[p, q] and not adj]
    # adjacent edges folding back onto each other (a spike) also make the polygon non-simple
    for k in range(n):
        p0, p1, p2 = v[k - 1], v[k], v[(k + 1) % n]
        d1, d2 = p1 - p0, p2 - p1
        cross = d1[0] * d2[1] - d1[1] * d2[0]
        if abs(cross) <= eps and float(np.dot(d1, d2)) < 0:
            pairs.append(((k - 1) % n, k))
    return pairs
