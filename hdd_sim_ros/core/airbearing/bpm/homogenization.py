"""Bit-patterned media: the effective gap of a patterned disk by homogenization (reference
section 5.2.1.2, the steady local problems eqs. 5.16-5.17) and by averaging (5.3-5.5).

Pattern: cylindrical islands of diameter d on a square lattice of pitch p, standing h_p
above the recess. The gap over an island is h (slider to the island tops), over the
recess h + h_p; the recess area ratio is 1 - pi d^2 / (4 p^2) (eq. 5.23).

Homogenization. With Q P_0 constant over one cell (a cell is tens of nm; P and Q change on
the slider's scale) the local problems divide by Q P_0 and read, on the unit cell with
periodic conditions::

    -div(H^3 grad w_i) = div(H^3 e_i),      A_ij = mean(H^3 (delta_ij + d w_j / d y_i))
    -div(H^3 grad c_i) = div(H e_i),        T_ij = mean(H delta_ij + H^3 d c_j / d y_i)

and the global problem (5.15) is the smooth-disk Reynolds equation with Q P A grad P in the
Poiseuille term and P T Lambda in the Couette term. A square lattice of circles makes both
tensors isotropic: A = a I, T = t I, so the patterned disk flies like a smooth one whose
H^3 is a(h) and whose H (Couette) is t(h). For stripes the local problems have closed-form
solutions (harmonic means across the flow, arithmetic along it), which the tests use.

Discretisation: n x n control volumes on the cell, the island's covered fraction of each
volume (sub-sampled) blended into H; between two volumes the exact 1-D series values
1/k_f = (1/k_a + 1/k_b)/2 and H_f/k_f = (H_a/k_a + H_b/k_b)/2 (k = H^3), so that stripes
give the closed forms to rounding; one sparse LU serves both right-hand sides.

Averaging (Mitsuya's averaged Reynolds equation, eqs. 5.4-5.5) gives
H~^3 = alpha <H>^3 + (1 - alpha) / <H^-3> and H~ = alpha <H> + (1 - alpha) Hh + 2 beta (1 -
alpha) (<H> - Hh), Hh = <H^-2>/<H^-3>, with the mixing ratio alpha of Table 5.1.

The moving disk (eqs. 5.9-5.10, 5.13-5.14). The pattern rides on the disk: H = H_0 -
H^D(y - c tau e_U), and the rapid storage term sigma dH/dtau = sigma c e_U . grad H^D adds
to the Couette source of the chi problem. With the pattern moving at the disk's speed U,
c = U / (omega L) and sigma c = 2 Lambda exactly (sigma = 12 mu omega L^2 / (p_a h^2),
Lambda = 6 mu U L / (p_a h^2)), so the factor (1 - sigma/Lambda) of eq. 5.10 (the
reference writes the pattern's rapid speed as 1) is 1 - 2 = -1: the source is
-div(H e_i), chi_moving = -chi_static and::

    T_moving = 2 <H> - T_static

(the Poiseuille tensor A and the storage gap <H> are the same). For transverse stripes
this is Mitsuya's moving-disk Couette gap 2<H> - Hh (beta = 1 of eq. 5.5), for
longitudinal stripes <H> either way (the pattern does not change along e_U). The rapid
time average (the double bar of eq. 5.14) changes nothing: the cell problem is
translation invariant, so every instant of the moving cell has the same coefficients.
``BitPattern.disk_motion`` selects "moving" (default: the disk carries the pattern) or
"static" (the reference's steady local problem 5.17, for comparison).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from hdd_sim_ros.core.validate import require_positive

MIXING_RATIO_TABLE = (
    (0.01, 0.5050), (0.02, 0.5082), (0.05, 0.5173), (0.08, 0.5257), (0.1, 0.5309), (0.2, 0.5533),
    (0.5, 0.5939), (0.8, 0.6135), (1.0, 0.6210), (2.0, 0.6356), (5.0, 0.6411), (8.0, 0.6416), (10.0, 0.6417),
)
"""Reference Table 5.1 (from Mitsuya [57]): mixing ratio alpha against pattern height PH."""

CELL_NODES = 64
CELL_SUBSAMPLES = 4
DISK_MOTIONS = ("moving", "static")
"""``BitPattern.disk_motion``: the local problems of the moving disk (eq. 5.10) or the static one (5.17)."""


@dataclass(frozen=True)
class BitPattern:
    """Cylindrical islands: ``height_m`` above the recess (0: a smooth disk, exactly),
    ``diameter_m``, square-lattice ``pitch_m``; ``method`` of the effective gap (one of
    :data:`METHODS`: "complete" cell solves, "taylor" expansions of order ``taylor_order``
    about a few cell solves (:mod:`.taylor`), "averaging" eqs. 5.4-5.5); ``disk_motion``
    one of :data:`DISK_MOTIONS` (module docstring)."""

    height_m: float
    diameter_m: float
    pitch_m: float
    method: str = "complete"
    taylor_order: int = 4
    disk_motion: str = "moving"

    def __post_init__(self):
        for name in ("diameter_m", "pitch_m"):
            require_positive(f"disk pattern {name}", getattr(self, name))
        if not (math.isfinite(self.height_m) and self.height_m >= 0):
            raise ValueError(f"disk pattern height_m: must be >= 0 (0: smooth disk), got {self.height_m!r}")
        if self.diameter_m > self.pitch_m:
            raise ValueError(f"disk pattern diameter_m {self.diameter_m:g} exceeds pitch_m {self.pitch_m:g}: "
                             f"islands would overlap; use diameter_m <= pitch_m")
        if self.method not in METHODS:
            raise ValueError(f"disk pattern method: {self.method!r} unknown; valid: {', '.join(METHODS)}")
        if self.disk_motion not in DISK_MOTIONS:
            raise ValueError(f"disk pattern disk_motion: {self.disk_motion!r} unknown; valid: {', '.join(DISK_MOTIONS)}")
        if not (isinstance(self.taylor_order, int) and 0 <= self.taylor_order <= MAX_TAYLOR_ORDER):
            raise ValueError(f"disk pattern taylor_order: must be an integer 0..{MAX_TAYLOR_ORDER}, got {self.taylor_order!r}")

    @property
    def moving(self) -> bool:
        return self.disk_motion == "moving"

    @property
    def recess_ratio(self) -> float:
        """Recess area / total area, 1 - pi d^2 / (4 p^2)."""
        return 1.0 - math.pi * self.diameter_m**2 / (4.0 * self.pitch_m**2)

    def island_fraction(self, n: int = CELL_NODES, sub: int = CELL_SUBSAMPLES) -> np.ndarray:
        """(n, n) fraction of each cell volume covered by the island (centred in the cell)."""
        s = (np.arange(n * sub) + 0.5) / (n * sub) - 0.5
        inside = (s[:, None] ** 2 + s[None, :] ** 2) <= (0.5 * self.diameter_m / self.pitch_m) ** 2
        return inside.reshape(n, sub, n, sub).mean(axis=(1, 3))


def periodic_operator(k_x, k_y, n):
    """-div(k grad .) on an n x n periodic grid of unit spacing h = 1/n, with face
    conductivities k_x (between (i, j) and (i, j+1)) and k_y (between (i, j) and (i+1, j))."""
    idx = np.arange(n * n).reshape(n, n)
    east, south = np.roll(idx, -1, axis=1), np.roll(idx, -1, axis=0)
    rows, cols, vals = [], [], []
    for nb, k in ((east, k_x), (south, k_y)):
        a, b, w = idx.ravel(), nb.ravel(), k.ravel() * n * n
        rows += [a, a, b, b]
        cols += [a, b, b, a]
        vals += [w, -w, w, -w]
    return sp.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n * n, n * n))


def cell_coefficients(H: np.ndarray, moving: bool = False) -> tuple[float, float, float, float]:
    """Homogenized (A_11, A_22, T_11, T_22) of a periodic cell with gap field ``H`` (n, n)
    (any unit; A in that unit cubed), the flow direction 1 along the second axis;
    ``moving``: T of the moving disk, 2 <H> - T_static (module docstring)."""
    H = np.asarray(H, float)
    n = H.shape[0]
    if H.shape != (n, n) or n < 4 or np.any(H <= 0):
        raise ValueError("cell gap: need a square (n, n) array, n >= 4, of positive gaps")
    k = H**3
    out = []
    for axis in (1, 0):
        kb, Hb = np.roll(k, -1, axis=axis), np.roll(H, -1, axis=axis)
        inv_f = 0.5 * (1.0 / k + 1.0 / kb)
        k_f = 1.0 / inv_f
        H_f = k_f * 0.5 * (H / k + Hb / kb)
        out.append((k_f, H_f))
    (kx, Hx), (ky, Hy) = out
    A = periodic_operator(kx, ky, n).tolil()
    # the periodic operator is singular by the constants: pin node 0 (its equation follows
    # from the others, whose sum is zero); only gradients of the solutions are used
    A[0, :] = 0.0
    A[0, 0] = 1.0
    lu = spla.splu(A.tocsc())
    results = []
    for kf, Hf, axis in ((kx, Hx, 1), (ky, Hy, 0)):
        # div(q e_axis) over each volume = (q_f(out) - q_f(in)) n, with q = k (w) or H (c)
        rhs_w = (kf - np.roll(kf, 1, axis=axis)) * n
        rhs_c = (Hf - np.roll(Hf, 1, axis=axis)) * n
        rhs = np.c_[rhs_w.ravel(), rhs_c.ravel()]
        rhs[0] = 0.0
        sols = lu.solve(rhs)
        w = sols[:, 0].reshape(n, n)
        c = sols[:, 1].reshape(n, n)
        dw = (np.roll(w, -1, axis=axis) - w) * n
        dc = (np.roll(c, -1, axis=axis) - c) * n
        results.append((float(np.mean(kf * (1.0 + dw))), float(np.mean(Hf + kf * dc))))
    (a11, t11), (a22, t22) = results
    if moving:
        mean = float(np.mean(H))
        t11, t22 = 2.0 * mean - t11, 2.0 * mean - t22
    return a11, a22, t11, t22


def homogenized_gap(pattern: BitPattern, h_m: float, n: int = CELL_NODES, phi=None,
                    moving: bool | None = None) -> tuple[float, float]:
    """(a, t): effective H^3 (m^3) and Couette gap (m) of the pattern at gap ``h_m`` to the
    island tops (isotropic: the mean of the two directions, equal by symmetry); ``phi``: the
    pattern's :meth:`BitPattern.island_fraction` on ``n`` volumes if already at hand;
    ``moving`` (default: the pattern's ``disk_motion``): t of the moving disk, 2 <H> -
    t_static (module docstring)."""
    phi = pattern.island_fraction(n) if phi is None else phi
    H = h_m + (1.0 - phi) * pattern.height_m
    a11, a22, t11, t22 = cell_coefficients(H, pattern.moving if moving is None else moving)
    return 0.5 * (a11 + a22), 0.5 * (t11 + t22)


def mixing_ratio(ph: float) -> float:
    """alpha of Table 5.1 at pattern height PH (log-linear interpolation, clamped at the ends)."""
    x, y = np.array(MIXING_RATIO_TABLE).T
    return float(np.interp(math.log(max(ph, 1e-12)), np.log(x), y))


def averaged_gap(pattern: BitPattern, h_m: float, ph: float, moving_disk: bool | None = None) -> tuple[float, float]:
    """(H~^3, H~) of the averaging method (eqs. 5.4-5.5) at gap ``h_m`` to the island tops;
    ``ph`` the pattern height as Table 5.1 counts it; ``moving_disk`` (beta = 1; default the
    pattern's ``disk_motion``)."""
    moving_disk = pattern.moving if moving_disk is None else moving_disk
    f = 1.0 - pattern.recess_ratio       # island area fraction
    H1, H2 = h_m, h_m + pattern.height_m
    mean = f * H1 + (1 - f) * H2
    m2, m3 = f * H1**-2 + (1 - f) * H2**-2, f * H1**-3 + (1 - f) * H2**-3
    Hh = m2 / m3
    alpha = mixing_ratio(ph)
    beta = 1.0 if moving_disk else 0.0
    return alpha * mean**3 + (1 - alpha) / m3, alpha * mean + (1 - alpha) * Hh + 2 * beta * (1 - alpha) * (mean - Hh)


TABLE_POINTS = 41
DENSE_POINTS = 4001
TABLE_RANGE = (1e-2, 1e2)
"""Effective-gap tables span h / h_p in TABLE_RANGE on TABLE_POINTS log-spaced gaps."""
MAX_TAYLOR_ORDER = 6
METHODS = ("complete", "taylor", "averaging")
"""``BitPattern.method``: how the table's effective gaps are found (:func:`method_table`)."""


def _complete_table(pattern: BitPattern, h_m: np.ndarray, n: int) -> np.ndarray:
    """(len(h), 2) (a, t) from one cell solve per gap (eqs. 5.9-5.10 / 5.16-5.17)."""
    phi = pattern.island_fraction(n)
    return np.array([homogenized_gap(pattern, float(v), n, phi) for v in h_m])


def _averaging_table(pattern: BitPattern, h_m: np.ndarray, n: int) -> np.ndarray:
    """(len(h), 2) (H~^3, H~) of eqs. 5.4-5.5, Table 5.1's PH read as h_p / h (the pattern
    height against the local gap to the island tops)."""
    return np.array([averaged_gap(pattern, float(v), pattern.height_m / float(v)) for v in h_m])


def _taylor_table(pattern: BitPattern, h_m: np.ndarray, n: int) -> np.ndarray:
    """(len(h), 2) from Taylor expansions about a few cell solves (:mod:`.taylor`)."""
    from hdd_sim_ros.core.airbearing.bpm.taylor import TaylorCoefficients
    return TaylorCoefficients(pattern, order=pattern.taylor_order, n=n)(h_m)


TABLE_METHODS = {"complete": _complete_table, "taylor": _taylor_table, "averaging": _averaging_table}
"""Method name -> table builder (pattern, gaps (m), cell nodes) -> (len, 2) (a m^3, t m)."""


def method_table(pattern: BitPattern, h_m, n: int = CELL_NODES) -> np.ndarray:
    """(len(h_m), 2) effective (a, t) at the gaps ``h_m`` by the pattern's ``method``."""
    return TABLE_METHODS[pattern.method](pattern, np.atleast_1d(np.asarray(h_m, float)), n)


def _log_threshold(x_end: float) -> float:
    """The largest float h with np.log(h) <= x_end (so that h > it is log h > x_end)."""
    h = float(np.exp(x_end))
    while np.log(h) > x_end:
        h = float(np.nextafter(h, 0.0))
    while np.log(np.nextafter(h, np.inf)) <= x_end:
        h = float(np.nextafter(h, np.inf))
    return h


class EffectiveGap:
    """The homogenized gap functions of a pattern: a(h) (effective H^3, m^3) and t(h)
    (Couette gap, m) and their derivatives, from the pattern's method (:data:`METHODS`) at
    log-spaced gaps to the island tops (TABLE_RANGE times h_p) and cubic splines in log h of
    the ratios to the mean gap m = h + recess_ratio h_p: a/m^3 and t/m, which tend to 1 as
    O((h_p/h)^2) for h >> h_p (a far pattern only shifts the mean gap): above the table they
    follow that tail from the end values, below it they keep the end values. A pattern of
    height 0 is the smooth disk exactly (h^3, h, 3 h^2, 1).

    ``mean_shift_m``: the mean gap over a cell is h + mean_shift_m (the storage gap H-bar of
    eq. 5.12). The pattern is uniform: ``position_dependent`` is False (a :class:`.zones.ZonedGap`
    answers per point and time).
    """

    position_dependent = False

    def __init__(self, pattern: BitPattern, n: int = CELL_NODES):
        from scipy.interpolate import CubicSpline
        self.pattern = pattern
        self._shift = pattern.recess_ratio * pattern.height_m
        self.mean_shift_m = self._shift
        self.smooth = pattern.height_m == 0.0
        if self.smooth:
            return
        h = pattern.height_m * np.geomspace(*TABLE_RANGE, TABLE_POINTS)
        at = method_table(pattern, h, n)
        m = h + self._shift
        lnh = np.log(h)
        ra, rt = CubicSpline(lnh, at[:, 0] / m**3), CubicSpline(lnh, at[:, 1] / m)
        # dense samples of the splines and their log-derivatives, linearly interpolated on
        # the uniform grid in log h (index by arithmetic, no search: ~10x faster than the
        # splines on the solver's sub-point arrays; linear-interpolation error ~1e-7 of these
        # smooth ratios)
        self._x = np.linspace(lnh[0], lnh[-1], DENSE_POINTS)
        self._tables = (ra(self._x), ra(self._x, 1), rt(self._x), rt(self._x, 1))
        self._values = tuple(np.ascontiguousarray(v[:-1]) for v in self._tables)
        self._slopes = tuple(np.diff(v) for v in self._tables)   # per unit of the index
        self._inv_dx = (DENSE_POINTS - 1) / (self._x[-1] - self._x[0])
        self._h_end = _log_threshold(self._x[-1])   # h > h_end exactly where log h > the table's end

    def _interpolate(self, lnh, out):
        """``out`` (4, n) := (ra, dra/dlnh, rt, drt/dlnh) at ``lnh`` (n,) (overwritten),
        linear in the dense tables: the end values outside them for the ratios, 0 for their
        derivatives (np.interp's, to round-off). In place: big temporaries cost page faults."""
        s = lnh
        s -= self._x[0]
        s *= self._inv_dx
        inside = (s >= 0.0) & (s <= DENSE_POINTS - 1)
        np.clip(s, 0.0, DENSE_POINTS - 1, out=s)
        j = s.astype(np.intp)
        np.minimum(j, DENSE_POINTS - 2, out=j)
        s -= j                                        # the weight within the interval
        tmp = np.empty_like(s)
        for k, (v, d) in enumerate(zip(self._values, self._slopes)):
            v.take(j, out=out[k])
            d.take(j, out=tmp)
            tmp *= s
            out[k] += tmp
        out[1] *= inside
        out[3] *= inside
        return out

    def __call__(self, h_m):
        """(a, t, da/dh, dt/dh) at gaps ``h_m`` (array, m, to the island tops)."""
        h = np.asarray(h_m, float)
        if self.smooth:
            return h * h * h, h.copy(), 3.0 * h * h, np.ones_like(h)
        shape = h.shape
        h = h.ravel()
        r = np.empty((4, h.size))   # ra, dra/dh, rt, drt/dh; then a, da/dh, t, dt/dh in place
        far_mask = h > self._h_end
        if not far_mask.any():
            self._interpolate(np.log(h), r)
            r[1] /= h   # d(ratio)/dh = d(ratio)/dlnh / h
            r[3] /= h
        else:
            # above the table the ratios tend to 1 as (h_end / h)^2 (no log, no table there:
            # the far points are most of a slider's samples, its cavities)
            near = np.flatnonzero(~far_mask)
            if near.size:
                hn = h[near]
                values = self._interpolate(np.log(hn), np.empty((4, near.size)))
                values[1] /= hn
                values[3] /= hn
                r[:, near] = values
            far = np.flatnonzero(far_mask)
            hf = h[far]
            q = self._h_end / hf
            q *= q
            ea, et = self._tables[0][-1] - 1.0, self._tables[2][-1] - 1.0
            r[0, far], r[2, far] = 1.0 + ea * q, 1.0 + et * q
            q *= -2.0 / hf
            r[1, far], r[3, far] = ea * q, et * q
        ra, dra, rt, drt = r
        m = h + self._shift
        m3 = m * m
        m3 *= m
        dra *= m3                 # m^3 dra
        dra += ra * (3.0 * m * m)   # da = 3 m^2 ra + m^3 dra
        ra *= m3                  # a = ra m^3
        drt *= m                  # dt = rt + m drt
        drt += rt
        rt *= m                   # t = rt m
        return ra.reshape(shape), rt.reshape(shape), dra.reshape(shape), drt.reshape(shape)

    def coefficients(self, h_m, x_m=None, y_m=None, t_s=None):
        """:meth:`__call__` (a uniform pattern does not depend on place or time)."""
        return self(h_m)

    def mean_shift(self, x_m=None, y_m=None, t_s=None):
        """The mean-gap shift (m) of the pattern anywhere: ``mean_shift_m``."""
        return self.mean_shift_m


@lru_cache(maxsize=16)
def effective_gap(pattern):
    """The (cached) :class:`EffectiveGap` of a :class:`BitPattern` (about 1-2 s of cell
    solves per pattern by the complete method), or the :class:`.zones.ZonedGap` of a
    :class:`.zones.ZonedDisk`."""
    if hasattr(pattern, "zones"):
        from hdd_sim_ros.core.airbearing.bpm.zones import ZonedGap
        return ZonedGap(pattern)
    return EffectiveGap(pattern)


__all__ = ["BitPattern", "EffectiveGap", "effective_gap", "cell_coefficients", "homogenized_gap", "averaged_gap", "mixing_ratio",
           "method_table", "periodic_operator", "MIXING_RATIO_TABLE", "METHODS", "DISK_MOTIONS", "TABLE_METHODS", "MAX_TAYLOR_ORDER"]
