"""Taylor-expansion homogenization (reference section 5.2.1.3, eqs. 5.18-5.19; Buscaglia &
Jai, "Homogenization of the generalized Reynolds equation for ultra-thin gas films and its
resolution by FEM", J. Tribol. 126 (2004) 547).

The homogenized coefficients A*(alpha) and Theta*(alpha), alpha = (H, P), are replaced by
their Taylor polynomials of order n about a few expansion points alpha^0 where the local
problems are solved. Our local problems (:mod:`.homogenization`) divide by Q P_0, constant
over a cell: the coefficients a(h), t(h) then depend on the local gap h only and every
P-derivative of eqs. 5.18-5.19 vanishes identically; P enters the global problem through
the flow factor Q(P, h_e) of the face coefficients as on a smooth disk. The expansion is
therefore in h::

    T_n a(h) = sum_{i <= n} a_i (h - h_0)^i,   a_i = a^{(i)}(h_0) / i!

The Taylor coefficients a_i, t_i are those of the *discrete* cell problem, exact to
rounding: every cell quantity is carried as a truncated power series in dh = h - h_0
(a "jet", leading axis the order): the gap H = h_0 + s(y) + dh, the conductivity H^3,
the series face values, and the solutions w, c of the local problems, found order by
order with the one LU of the operator at h_0 (the differentiated local problems of
Buscaglia & Jai)::

    K_0 u_m = f_m - sum_{j=1..m} K_j u_{m-j}

(K_j the operator assembled from the order-j face conductivities). Per expansion point
one LU and 2 (n + 1) solves per direction, against one LU per gap for the complete method.

Expansion points: geometric with ratio :data:`POINT_RATIO` over the table range
(:data:`.homogenization.TABLE_RANGE` times h_p); each gap takes the point nearest in
log h, so |h - h_0| / h_0 <= sqrt(POINT_RATIO) - 1 ~ 0.41; the series about h_0 converges
for |h - h_0| < h_0 (the cell problem is singular where the island gap h vanishes), so
the truncation error falls as ~0.41^(n+1) times the pattern's share of the coefficient,
itself ~(h_p / h)^2 for h >> h_p (:func:`taylor_error_table` measures it).
"""
from __future__ import annotations

import math

import numpy as np
import scipy.sparse.linalg as spla

from hdd_sim_ros.core.airbearing.bpm.homogenization import (CELL_NODES, TABLE_RANGE, BitPattern, method_table,
                                                            periodic_operator)

POINT_RATIO = 2.0
"""Ratio of neighbouring expansion points h_0 (module docstring)."""


# -- truncated power series ("jets"): arrays (order + 1, ...) of Taylor coefficients -------

def jet_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cauchy product of two jets, truncated at their order."""
    out = np.zeros(np.broadcast_shapes(a.shape, b.shape))
    for m in range(a.shape[0]):
        for j in range(m + 1):
            out[m] += a[j] * b[m - j]
    return out


def jet_reciprocal(a: np.ndarray) -> np.ndarray:
    """1 / a as a jet (a[0] != 0): b_0 = 1/a_0, b_m = -(sum_{j>=1} a_j b_{m-j}) / a_0."""
    b = np.zeros_like(a)
    b[0] = 1.0 / a[0]
    for m in range(1, a.shape[0]):
        acc = np.zeros_like(a[0])
        for j in range(1, m + 1):
            acc += a[j] * b[m - j]
        b[m] = -acc * b[0]
    return b


def _apply(kx: np.ndarray, ky: np.ndarray, u: np.ndarray, n: int) -> np.ndarray:
    """-div(k grad u) on the periodic n x n cell, face conductivities kx (east), ky (south):
    the matrix-free form of :func:`.homogenization.periodic_operator`."""
    out = np.zeros_like(u)
    for k, axis in ((kx, 1), (ky, 0)):
        F = k * (n * n) * (u - np.roll(u, -1, axis=axis))
        out += F - np.roll(F, 1, axis=axis)
    return out


def cell_jets(H0: np.ndarray, order: int, moving: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Taylor coefficients (a_i, t_i), i = 0..order, of the isotropic homogenized
    coefficients of the cell with gap ``H0`` (n, n) when every gap moves by dh (the slider
    approaching the pattern): the discrete cell problem of
    :func:`.homogenization.cell_coefficients`, differentiated order by order (module
    docstring). ``moving``: t of the moving disk (2 <H> - t_static)."""
    H0 = np.asarray(H0, float)
    n = H0.shape[0]
    if H0.shape != (n, n) or n < 4 or np.any(H0 <= 0):
        raise ValueError("cell gap: need a square (n, n) array, n >= 4, of positive gaps")
    N = int(order) + 1
    H = np.zeros((N, n, n))
    H[0] = H0
    if N > 1:
        H[1] = 1.0
    k = jet_mul(jet_mul(H, H), H)
    inv_k = jet_reciprocal(k)
    faces = []
    for axis in (1, 0):
        inv_b = np.roll(inv_k, -1, axis=axis + 1)
        kf = jet_reciprocal(0.5 * (inv_k + inv_b))
        Hf = jet_mul(kf, 0.5 * (jet_mul(H, inv_k) + jet_mul(np.roll(H, -1, axis=axis + 1), inv_b)))
        faces.append((kf, Hf))
    (kx, Hx), (ky, Hy) = faces
    A0 = periodic_operator(kx[0], ky[0], n).tolil()
    A0[0, :] = 0.0
    A0[0, 0] = 1.0
    lu = spla.splu(A0.tocsc())
    a_dirs, t_dirs = [], []
    for kf, Hf, axis in ((kx, Hx, 1), (ky, Hy, 0)):
        rhs_w = (kf - np.roll(kf, 1, axis=axis + 1)) * n
        rhs_c = (Hf - np.roll(Hf, 1, axis=axis + 1)) * n
        w = np.zeros((N, n, n))
        c = np.zeros((N, n, n))
        for m in range(N):
            fw, fc = rhs_w[m].copy(), rhs_c[m].copy()
            for j in range(1, m + 1):
                fw -= _apply(kx[j], ky[j], w[m - j], n)
                fc -= _apply(kx[j], ky[j], c[m - j], n)
            rhs = np.c_[fw.ravel(), fc.ravel()]
            rhs[0] = 0.0     # the pinned node stays 0 at every order
            sol = lu.solve(rhs)
            w[m], c[m] = sol[:, 0].reshape(n, n), sol[:, 1].reshape(n, n)
        dw = (np.roll(w, -1, axis=axis + 1) - w) * n
        dc = (np.roll(c, -1, axis=axis + 1) - c) * n
        ones = np.zeros((N, 1, 1))
        ones[0] = 1.0
        a_dirs.append(np.mean(jet_mul(kf, ones + dw), axis=(1, 2)))
        t_dirs.append(np.mean(Hf + jet_mul(kf, dc), axis=(1, 2)))
    a = 0.5 * (a_dirs[0] + a_dirs[1])
    t = 0.5 * (t_dirs[0] + t_dirs[1])
    if moving:
        mean_h = np.mean(H, axis=(1, 2))
        t = 2.0 * mean_h - t
    return a, t


def expansion_points(pattern: BitPattern) -> np.ndarray:
    """The expansion gaps h_0 (m): geometric, ratio POINT_RATIO, covering the table range."""
    lo, hi = (v * pattern.height_m for v in TABLE_RANGE)
    k = int(math.ceil(math.log(hi / lo) / math.log(POINT_RATIO)))
    return lo * POINT_RATIO ** np.arange(k + 1)


class TaylorCoefficients:
    """a(h), t(h) of ``pattern`` from order-``order`` Taylor polynomials about the
    :func:`expansion_points` (module docstring); call with gaps (m) -> (len, 2)."""

    def __init__(self, pattern: BitPattern, order: int = 4, n: int = CELL_NODES, points=None):
        self.pattern, self.order = pattern, int(order)
        self.points = expansion_points(pattern) if points is None else np.asarray(points, float)
        phi = pattern.island_fraction(n)
        s = (1.0 - phi) * pattern.height_m
        self.jets = [cell_jets(h0 + s, self.order, pattern.moving) for h0 in self.points]

    def __call__(self, h_m) -> np.ndarray:
        h = np.atleast_1d(np.asarray(h_m, float))
        k = np.abs(np.log(h)[:, None] - np.log(self.points)[None, :]).argmin(axis=1)
        out = np.empty((h.size, 2))
        for i in np.unique(k):
            sel = k == i
            d = h[sel] - self.points[i]
            a, t = self.jets[i]
            powers = d[None, :] ** np.arange(self.order + 1)[:, None]
            out[sel, 0] = a @ powers
            out[sel, 1] = t @ powers
        return out


def taylor_error_table(pattern: BitPattern, h_m, orders=(0, 1, 2, 3, 4), n: int = CELL_NODES) -> dict:
    """Relative error of the Taylor a(h) and t(h) against the complete cell solves at the
    gaps ``h_m``, per order: {order: (max |da|/a, max |dt|/t)}; the complete values too."""
    h = np.atleast_1d(np.asarray(h_m, float))
    ref = method_table(BitPattern(pattern.height_m, pattern.diameter_m, pattern.pitch_m,
                                  disk_motion=pattern.disk_motion), h, n)
    out = {}
    for order in orders:
        got = TaylorCoefficients(pattern, order, n)(h)
        err = np.abs(got - ref) / np.abs(ref)
        out[int(order)] = (float(err[:, 0].max()), float(err[:, 1].max()))
    return out


__all__ = ["TaylorCoefficients", "cell_jets", "expansion_points", "jet_mul", "jet_reciprocal", "taylor_error_table",
           "POINT_RATIO"]
