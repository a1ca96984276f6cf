"""Exact face integrals of the gap for polygonal rails (control-volume Reynolds faces).

The face coefficients of :mod:`.reynolds` need, for every face, the across-average of the
series conductance of the node-to-node strips and of their convective gap::

    g3 = (1/|C|) int_C dt / I3(t),   hc = (1/|C|) int_C I2(t)/I3(t) dt,
    I3(t) = int_a^b H^-3 ds,   I2(t) = int_a^b H^-2 ds          (X = x/L, H = h/h_ref)

(s along the node-to-node segment [a, b], t across the face's CV extent C). Sampling H
at a few sub-points turns an angled rail edge into a staircase whose error is erratic in
the grid. Here the integrals are formed from the geometry's breakpoints instead:

1. *along* a line t = const the recess is piecewise smooth with breakpoints where polygon
   edges (and the offset lines of wall profiles at their knot distances, and the taper
   ends) cross the line; they are found analytically (segment-line intersections). Within
   a piece the recess of a flat rail is constant, of a sloped plane, a taper or a wall
   profile linear, and the plane part of the gap is linear, so ``H = A + B s`` and::

       int H^-3 ds = l (H_a + H_b) / (2 H_a^2 H_b^2),   int H^-2 ds = l / (H_a H_b)

   exactly (closed form of int (A + B s)^-n); crown, camber, twist and a TFC bump make the
   piece only approximately linear (second-order error, smooth in the grid).
   The recess at a piece end is the one-sided limit from inside the piece (sampled a
   hair inside and extrapolated linearly, so it is exact for a linear recess).
2. *across*, t-breaks are where the set or order of crossing edges changes: the edges'
   crossings of the segment ends s = a, b, the vertices inside the slab, the pairwise
   edge intersections and the CV bounds. Between t-breaks the crossing points move
   linearly in t, so for a flat rail I3(t) and I2(t) are *linear* in t; each interval is
   split into ``m`` sub-intervals and I3, I2 are interpolated linearly between lines, with
   the closed forms (q = I3b/I3a - 1)::

       int_0^1 ds/(I3a + dI3 s)       = phi1(q) / I3a,    phi1 = ln(1+q)/q
       int_0^1 (I2a + dI2 s)/(...) ds = (I2a phi1(q) + dI2 phi2(q)) / I3a,
                                         phi2 = (q - ln(1+q))/q^2

   (the near-logarithmic singularity of 1/I3 where a strip leaves a pad is integrated
   exactly, which a Gauss rule could not).

Everything that depends on the geometry only (pieces, recess at piece ends, line pairs)
is built once per grid (:func:`build_face_quadrature`); at an attitude only the plane
``fh + pitch (L - x) - roll (y - W/2)`` is added at the piece ends
(:meth:`FaceQuadrature.integrals`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hdd_sim_ros.core.airbearing.design.polygon import signed_area

REL_GAP = 1e-12
"""Pieces and intervals shorter than this fraction of the slider size are dropped."""
NUDGE_M = 1e-10
"""Sampling offset (m) into a piece/interval: larger than polygon.ON_EDGE_TOL_M (1e-12 m)."""


def rail_segments(geometry) -> np.ndarray:
    """(E, 4) segments (x1, y1, x2, y2) (m) across which the recess has a kink or a step.

    All rail polygon edges, and for edges carrying a wall profile the outward offsets of
    the edge at each knot distance of the profile (the wall recess is linear between).
    Empty for a geometry without ``rails``.
    """
    rails = getattr(geometry, "rails", ())
    walls = {w.name: w for w in getattr(geometry, "walls", ())}
    out = []
    for rail in rails:
        v = rail.vertices()
        p, q = v, np.roll(v, -1, axis=0)
        out.append(np.c_[p, q])
        if rail.edge_walls is None:
            continue
        orient = 1.0 if signed_area(v) > 0 else -1.0
        for k, wname in enumerate(rail.edge_walls):
            if wname is None:
                continue
            d = np.asarray(walls[wname].distance_m, float)
            d = d[d > 0]
            e = q[k] - p[k]
            n = orient * np.array([e[1], -e[0]]) / np.hypot(*e)    # outward normal
            off = d[:, None] * n[None, :]
            out.append(np.c_[p[k] + off, q[k] + off])
    return np.concatenate(out) if out else np.zeros((0, 4))


def _intersections(seg: np.ndarray, chunk: int = 512) -> np.ndarray:
    """(K, 2) proper intersection points of all pairs of segments (m)."""
    pts = []
    p, r = seg[:, :2], seg[:, 2:] - seg[:, :2]
    for i0 in range(0, len(seg), chunk):
        P, R = p[i0:i0 + chunk, None, :], r[i0:i0 + chunk, None, :]
        Q, S = p[None], r[None]
        den = R[..., 0] * S[..., 1] - R[..., 1] * S[..., 0]
        qp = Q - P
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (qp[..., 0] * S[..., 1] - qp[..., 1] * S[..., 0]) / den
            u = (qp[..., 0] * R[..., 1] - qp[..., 1] * R[..., 0]) / den
        ok = (np.abs(den) > 0) & (t > 0) & (t < 1) & (u > 0) & (u < 1)
        a, b = np.nonzero(ok)
        pts.append(P[a, 0] + t[a, b][:, None] * R[a, 0])
    return np.concatenate(pts) if pts else np.zeros((0, 2))


_CROSS_CACHE: dict = {}
_CROSS_CACHE_SIZE = 8


def _intersections_cached(seg: np.ndarray) -> np.ndarray:
    """:func:`_intersections` memoised on the segment values (the same rails are met by
    both face families and by every grid of an adaptive sequence); read-only result."""
    key = (seg.shape, seg.tobytes())
    out = _CROSS_CACHE.get(key)
    if out is None:
        out = _intersections(seg)
        out.setflags(write=False)
        if len(_CROSS_CACHE) >= _CROSS_CACHE_SIZE:
            _CROSS_CACHE.pop(next(iter(_CROSS_CACHE)))
        _CROSS_CACHE[key] = out
    return out


@dataclass(frozen=True)
class FaceQuadrature:
    """Pieces and line pairs of one face family (x faces or y faces).

    Pieces (k = 0..np-1): ends (xa, ya), (xb, yb) (m), one-sided recesses ra, rb (m),
    length ln (m), line index line (np,). Line pairs (sub-intervals across a face):
    la, lb (line indices), frac (sub-interval length / CV extent), face (flat face index).
    n_lines, n_faces : counts; shape : face array shape.
    """

    xa: np.ndarray
    ya: np.ndarray
    xb: np.ndarray
    yb: np.ndarray
    ra: np.ndarray
    rb: np.ndarray
    ln: np.ndarray
    line: np.ndarray
    la: np.ndarray
    lb: np.ndarray
    frac: np.ndarray
    face: np.ndarray
    n_lines: int
    shape: tuple
    nbr: np.ndarray = None
    kx: np.ndarray = None

    def line_integrals(self, fh_m, pitch_rad, roll_rad, length_m, width_m, h_ref_m,
                       derivatives=False):
        """(I3, I2) per line, (n_lines,) each: int H^-3 dX and int H^-2 dX; with
        ``derivatives`` also (dI3, dI2), each (3, n_lines): d/d(fh, pitch, roll).

        On a piece with end gaps H_a, H_b (dH = (1, L - x, W/2 - y) d theta / h_ref)::

            i2 = l / (H_a H_b),  i3 = i2 (1/H_a + 1/H_b) / 2,
            di2 = -i2 (dH_a/H_a + dH_b/H_b),
            di3 = -i2/2 [(1/H_a + 1/H_b)(dH_a/H_a + dH_b/H_b) + dH_a/H_a^2 + dH_b/H_b^2]
        """
        c = fh_m + pitch_rad * length_m + 0.5 * roll_rad * width_m
        ha = (c - pitch_rad * self.xa - roll_rad * self.ya + self.ra) / h_ref_m
        hb = (c - pitch_rad * self.xb - roll_rad * self.yb + self.rb) / h_ref_m
        if ha.size and min(ha.min(), hb.min()) <= 0:
            raise ValueError("attitude: the gap is <= 0 somewhere (slider touches the disk); "
                             "raise fh or reduce pitch/roll")
        ia, ib = 1.0 / ha, 1.0 / hb
        i2 = (self.ln / length_m) * ia * ib
        sab = ia + ib
        i3 = 0.5 * i2 * sab
        n = self.n_lines
        r3, r2 = np.bincount(self.line, i3, n), np.bincount(self.line, i2, n)
        I3 = np.maximum(self._extrapolate(r3), 1e-12 * r3)
        I2 = np.maximum(self._extrapolate(r2), 1e-12 * r2)
        if not derivatives:
            return I3, I2
        # coefficients of dH_a and dH_b (per unit h_ref * dH)
        a2, b2 = -i2 * ia / h_ref_m, -i2 * ib / h_ref_m
        a3, b3 = 0.5 * a2 * (sab + ia), 0.5 * b2 * (sab + ib)
        dI3, dI2 = np.empty((3, n)), np.empty((3, n))
        for k, (s3, s2) in enumerate(self._attitude_sums(a3, b3, a2, b2, length_m, width_m, n)):
            dI3[k] = self._extrapolate(s3)
            dI2[k] = self._extrapolate(s2)
        return I3, I2, dI3, dI2

    def _attitude_sums(self, a3, b3, a2, b2, length_m, width_m, n):
        """Per attitude component (fh, pitch, roll): the face sums (s3, s2) of the derivatives of
        the H^-3 and H^-2 integrals, from their coefficients of dH at the piece ends a and b
        (dH = dfh + dpitch (L - x) - droll (y - W/2))."""
        wa = (None, length_m - self.xa, 0.5 * width_m - self.ya)
        wb = (None, length_m - self.xb, 0.5 * width_m - self.yb)
        for k in range(3):
            if k == 0:
                d3, d2 = a3 + b3, a2 + b2
            else:
                d3, d2 = a3 * wa[k] + b3 * wb[k], a2 * wa[k] + b2 * wb[k]
            yield np.bincount(self.line, d3, n), np.bincount(self.line, d2, n)

    def _extrapolate(self, v):
        """End lines sit a hair inside their interval: extrapolate linearly to its end."""
        return v + (v - v[..., self.nbr]) * self.kx

    def integrals(self, fh_m, pitch_rad, roll_rad, length_m, width_m, h_ref_m,
                  derivatives=False):
        """(g3, hc), each of ``shape``: <1/I3> and <I2/I3> across every face; with
        ``derivatives`` also (dg3, dhc), each (3, *shape), d/d(fh, pitch, roll) (per m,
        per rad): forward-mode through the closed forms (q = I3b/I3a - 1)::

            g3 += frac phi1(q) / I3a,  hc += frac (I2a phi1 + (I2b - I2a) phi2) / I3a
        """
        out = self.line_integrals(fh_m, pitch_rad, roll_rad, length_m, width_m, h_ref_m,
                                  derivatives)
        I3, I2 = out[0], out[1]
        a3, b3 = I3[self.la], I3[self.lb]
        a2, b2 = I2[self.la], I2[self.lb]
        inv3 = 1.0 / a3
        q = np.maximum(b3 * inv3 - 1.0, -1.0 + 1e-15)     # I3 > 0 (degenerate gaps)
        p1, p2, dp1, dp2 = _phi12(q, derivatives)
        n = int(np.prod(self.shape))
        fa = self.frac * inv3
        t3 = fa * p1
        db = b2 - a2
        t2 = fa * (a2 * p1 + db * p2)
        g3 = np.bincount(self.face, t3, n).reshape(self.shape)
        hc = np.bincount(self.face, t2, n).reshape(self.shape)
        if not derivatives:
            return g3, hc
        dI3, dI2 = out[2], out[3]
        dg3, dhc = np.empty((3,) + self.shape), np.empty((3,) + self.shape)
        for k in range(3):
            da3, db3 = dI3[k, self.la], dI3[k, self.lb]
            da2, db2 = dI2[k, self.la], dI2[k, self.lb]
            dq = (db3 - (1.0 + q) * da3) * inv3
            rel = da3 * inv3
            dt3 = fa * dp1 * dq - t3 * rel
            dt2 = fa * (da2 * p1 + a2 * dp1 * dq + (db2 - da2) * p2 + db * dp2 * dq) - t2 * rel
            dg3[k] = np.bincount(self.face, dt3, n).reshape(self.shape)
            dhc[k] = np.bincount(self.face, dt2, n).reshape(self.shape)
        return g3, hc, dg3, dhc


_SERIES_Q = 1e-2
_C1 = 1.0 / (np.arange(10) + 1.0)         # phi1 = sum x^k / (k + 1), x = -q
_C2 = 1.0 / (np.arange(10) + 2.0)         # phi2 = sum x^k / (k + 2)
_D1 = _C1[1:] * np.arange(1, 10)          # d/dx of the series
_D2 = _C2[1:] * np.arange(1, 10)


def _horner(x, c):
    """sum_k c[k] x^k."""
    out = np.full_like(x, c[-1])
    for ck in c[-2::-1]:
        out *= x
        out += ck
    return out


def _phi12(q, derivatives=False):
    """phi1 = ln(1+q)/q, phi2 = (q - ln(1+q))/q^2 (= int_0^1 s/(1+qs) ds) and, with
    ``derivatives``, dphi1/dq = (1/(1+q) - phi1)/q, dphi2/dq = 1/(q(1+q)) - 2 phi2/q
    (else None, None); Taylor series for |q| < 1e-2 (10 terms: error < 1e-20)."""
    small = np.abs(q) < _SERIES_Q
    qs = np.where(small, 1.0, q)
    l1 = np.log1p(qs)
    iq = 1.0 / qs
    p1 = l1 * iq
    p2 = (qs - l1) * iq * iq
    d1 = d2 = None
    if derivatives:
        i1q = 1.0 / (1.0 + qs)
        d1 = (i1q - p1) * iq
        d2 = (i1q - 2.0 * p2) * iq
    if small.any():
        k = np.flatnonzero(small)
        x = -q[k]
        p1[k] = _horner(x, _C1)
        p2[k] = _horner(x, _C2)
        if derivatives:     # d/dq = -d/dx
            d1[k] = -_horner(x, _D1)
            d2[k] = -_horner(x, _D2)
    return p1, p2, d1, d2


def _expand(lo, hi):
    """Concatenated ranges [lo_k, hi_k): (owner k, index) of each element."""
    cnt = np.maximum(hi - lo, 0)
    k = np.repeat(np.arange(lo.size), cnt)
    start = np.cumsum(cnt) - cnt
    return k, np.arange(k.size) - start[k] + lo[k]


def _bins(lo, hi, origin, width, n):
    """First and last bin (clipped to [0, n - 1]) of the intervals [lo, hi] on bins of ``width``."""
    b0 = np.maximum(np.floor((lo - origin) / width), 0).astype(np.intp)
    b1 = np.minimum(np.floor((hi - origin) / width), n - 1).astype(np.intp)
    return b0, b1


def _bin_widths(A, B, T0, T1, pad):
    """Bin size (along, across) of :func:`_box_pairs`: the largest slab's extents (at least ``pad``)."""
    return max(float(np.max(B - A)), pad), max(float(np.max(T1 - T0)), pad)


def _box_pairs(qs0, qs1, qt0, qt1, A, B, T0, T1, pad, owner=None):
    """Unique (owner k, slab i) pairs whose boxes [qs0, qs1] x [qt0, qt1] (widened by ``pad``)
    and [A_i, B_i] x [T0_i, T1_i] share a bin of a grid as coarse as the largest slab: every
    overlapping pair (a superset), found by sorting rather than an (nq, ns) comparison
    (tfc3's 814 rail and wall edges against the local mesh's 85k faces took seconds).
    ``owner`` (nq,): whose each query box is (several boxes of one edge); default the box itself."""
    ns = A.size
    ws, wt = _bin_widths(A, B, T0, T1, pad)
    s_org, t_org = float(A.min()), float(T0.min())
    nbs = int((float(B.max()) - s_org) // ws) + 1
    nbt = int((float(T1.max()) - t_org) // wt) + 1

    def entries(s0, s1, t0, t1):
        """(bin id, box) of every bin each box meets."""
        i0, i1 = _bins(s0, s1, s_org, ws, nbs)
        j0, j1 = _bins(t0, t1, t_org, wt, nbt)
        ni, nj = np.maximum(i1 - i0 + 1, 0), np.maximum(j1 - j0 + 1, 0)
        box, r = _expand(np.zeros(ni.size, np.intp), ni * nj)
        return (i0[box] + r // nj[box]) * nbt + j0[box] + r % nj[box], box

    slab_bin, slab = entries(A, B, T0, T1)
    o = np.argsort(slab_bin, kind="stable")
    slab_bin, slab = slab_bin[o], slab[o]
    q_bin, q = entries(qs0 - pad, qs1 + pad, qt0 - pad, qt1 + pad)
    k, at = _expand(np.searchsorted(slab_bin, q_bin, "left"), np.searchsorted(slab_bin, q_bin, "right"))
    q, i = q[k], slab[at]
    # sharing a bin, not overlapping: dropped before the unique pass (tfc3 on the local
    # mesh: most of the candidates, and the sort of them was 2/3 of this function's time)
    hit = (qs0[q] - pad <= B[i]) & (qs1[q] + pad >= A[i]) & (qt0[q] - pad <= T1[i]) & (qt1[q] + pad >= T0[i])
    q, i = q[hit], i[hit]
    key = np.unique((q if owner is None else owner[q]) * ns + i)
    return key // ns, key % ns


def _edge_slab_pairs(seg, A, B, T0, T1, pad):
    """Unique (edge e, slab i) pairs whose boxes may overlap: each edge cut into pieces no
    longer than a bin (:func:`_box_pairs`), so a long oblique edge meets the bins along it,
    not those of its bounding box."""
    s1, t1, s2, t2 = seg.T
    ws, wt = _bin_widths(A, B, T0, T1, pad)
    n = np.ceil(np.maximum(np.abs(s2 - s1) / ws, np.abs(t2 - t1) / wt)).astype(np.intp) + 1
    e, j = _expand(np.zeros(n.size, np.intp), n)
    u0, u1 = j / n[e], (j + 1) / n[e]
    sa, sb = s1[e] + (s2 - s1)[e] * u0, s1[e] + (s2 - s1)[e] * u1
    ta, tb = t1[e] + (t2 - t1)[e] * u0, t1[e] + (t2 - t1)[e] * u1
    return _box_pairs(np.minimum(sa, sb), np.maximum(sa, sb), np.minimum(ta, tb), np.maximum(ta, tb),
                      A, B, T0, T1, pad, owner=e)


def _slabs(seg_lo, seg_hi, clo, chi, seg, t_extra, s_extra, uniform_along, crosspts, m,
           scale, per_slab=False):
    """Lines and pieces of the faces of all slabs s in [a_i, b_i] (coordinates (s, t)),
    vectorised over the slabs; lines are ordered by slab, then t, and pieces by line,
    then s. ``per_slab``: slab i has the one CV [clo_i, chi_i] of its own (a face list,
    :func:`build_face_list_quadrature`) instead of all CVs (the tensor grid).

    Returns (t_sample (nl,), line slab (nl,), pair arrays (la, lb, frac, j, slab),
    pieces (line, sa, sb), (nbr, kx)).
    """
    A, B = seg_lo, seg_hi
    ns = A.size
    s1, t1, s2, t2 = seg.T
    T0, T1 = clo[0], chi[-1]
    smin, smax = np.minimum(s1, s2), np.maximum(s1, s2)
    # --- t-breaks per slab, as (slab, t) pairs ---
    bs, bt = [np.zeros(0, np.intp)], [np.zeros(0)]
    if per_slab:            # each slab's own CV bounds and the t_extra inside it
        T0, T1 = clo, chi
        common = np.zeros(0)
        te_sorted = np.sort(t_extra)
        xi, xk = _expand(np.searchsorted(te_sorted, clo, "left"), np.searchsorted(te_sorted, chi, "right"))
        bs += [np.arange(ns), np.arange(ns), xi]
        bt += [clo, chi, te_sorted[xk]]
    else:
        common = np.unique(np.concatenate([clo, chi[-1:], t_extra]))     # in every slab
        common = common[(common >= T0) & (common <= T1)]
    nC = common.size
    # the (edge or point, slab) pairs that can meet inside a slab (a superset, by bins)
    slab_t0, slab_t1 = np.broadcast_to(T0, A.shape), np.broadcast_to(T1, A.shape)
    pad = 1e-7 * scale      # beyond the 1e-8 * scale widening of the line search below
    if len(seg):
        pe_all, pi_all = _edge_slab_pairs(seg, A, B, slab_t0, slab_t1, pad)
    else:
        pe_all = pi_all = np.zeros(0, np.intp)
    ds = s2 - s1
    vert = ds != 0
    for S0 in (A, B):       # edges crossing the slab ends
        at = vert[pe_all] & (smin[pe_all] <= S0[pi_all]) & (smax[pe_all] >= S0[pi_all])
        e, i = pe_all[at], pi_all[at]
        bs.append(i)
        bt.append(t1[e] + (S0[i] - s1[e]) * (t2[e] - t1[e]) / ds[e])
    pts = [(s1, t1), (s2, t2)]
    if crosspts.size:
        pts.append((crosspts[:, 0], crosspts[:, 1]))
    for S, T in pts:        # vertices and edge intersections inside the slab
        e, i = _box_pairs(S, S, T, T, A, B, slab_t0, slab_t1, pad)
        at = (S[e] >= A[i]) & (S[e] <= B[i])
        bs.append(i[at])
        bt.append(T[e[at]])
    bs, bt = np.concatenate(bs), np.concatenate(bt)
    inr = (bt >= T0[bs]) & (bt <= T1[bs]) if per_slab else (bt >= T0) & (bt <= T1)
    bs, bt = bs[inr], bt[inr]
    p = np.searchsorted(common, bt)                 # slab-specific breaks: drop the common
    inc = np.zeros(bt.size, bool)
    if nC:
        inc = common[np.minimum(p, nC - 1)] == bt
    bs, bt, p = bs[~inc], bt[~inc], p[~inc]
    o = np.lexsort((bt, bs))
    bs, bt, p = bs[o], bt[o], p[o]
    new = np.ones(bs.size, bool)
    new[1:] = (bs[1:] != bs[:-1]) | (bt[1:] != bt[:-1])
    bs, bt, p = bs[new], bt[new], p[new]
    # merge the sorted common breaks into every slab's sorted specific ones
    H = np.bincount(bs * (nC + 1) + p, minlength=ns * (nC + 1)).reshape(ns, nC + 1)
    nX = H.sum(axis=1)
    off = np.cumsum(nC + nX) - (nC + nX)            # start of each slab's breaks
    rank = np.arange(bs.size) - (np.cumsum(nX) - nX)[bs]
    posX = off[bs] + p + rank
    posC = off[:, None] + np.arange(nC)[None] + np.cumsum(H, axis=1)[:, :nC]
    nb = int(ns * nC + bs.size)
    allt, alls = np.empty(nb), np.empty(nb, np.intp)
    allt[posX], alls[posX] = bt, bs
    allt[posC.ravel()], alls[posC.ravel()] = np.tile(common, ns), np.repeat(np.arange(ns), nC)
    bs, bt = alls, allt
    keep = (bs[1:] == bs[:-1]) & (bt[1:] - bt[:-1] > REL_GAP * scale)
    ta, te, sl = bt[:-1][keep], bt[1:][keep], bs[:-1][keep]
    # --- lines and line pairs of the intervals ---
    K = ta.size
    f = np.arange(m + 1) / m
    tl = (ta[:, None] + (te - ta)[:, None] * f[None, :])             # (K, m+1) lines
    nud = np.minimum(np.maximum(NUDGE_M, 1e-7 * (te - ta)), 0.25 * (te - ta) / m)[:, None]
    tsm = tl
    tsm[:, 0] += nud[:, 0]
    tsm[:, -1] -= nud[:, 0]
    tmid = 0.5 * (ta + te)
    if per_slab:
        j = sl                                                        # the slab's own CV
    else:
        j = np.searchsorted(chi, tmid)                                # CV of each interval
        j = np.minimum(j, chi.size - 1)
    lid = np.arange(K * (m + 1)).reshape(K, m + 1)
    la, lb = lid[:, :-1].ravel(), lid[:, 1:].ravel()
    frac = np.repeat((te - ta) / m / (chi[j] - clo[j]), m)
    jj = np.repeat(j, m)
    pslab = np.repeat(sl, m)
    nbr = lid.copy()
    nbr[:, 0], nbr[:, -1] = lid[:, 1], lid[:, -2]
    kx = np.zeros(lid.shape)
    sub = (te - ta) / m
    kx[:, 0] = kx[:, -1] = nud[:, 0] / (sub - nud[:, 0])
    tq = tsm.ravel()
    ls = np.repeat(sl, m + 1)                                         # slab of each line
    nl = tq.size
    # --- breakpoints along each line, as (line, s) pairs ---
    # (the slab ends a, b bound every line; only the breakpoints strictly inside are sorted)
    ps, pv = [np.zeros(0, np.intp)], [np.zeros(0)]
    nh = t2 != t1
    if nh.any():
        e1, f1, e2, f2 = seg[nh].T
        slope = (e2 - e1) / (f2 - f1)
        emin, emax = np.minimum(e1, e2), np.maximum(e1, e2)
        at = nh[pe_all]
        pe, pi = (np.cumsum(nh) - 1)[pe_all[at]], pi_all[at]
        at = (emax[pe] >= A[pi]) & (emin[pe] <= B[pi])
        pe, pi = pe[at], pi[at]
        # candidate lines: tm in the edge's t-range (the exact test), narrowed to where the
        # edge is within the slab widened by 1e-8 * scale (a superset of the lines whose
        # crossing passes a < sc < b below); (slab, tmid) is sorted (complex: lexicographic)
        tlo, thi = np.minimum(f1, f2)[pe], np.maximum(f1, f2)[pe]
        sk = e1[pe] != e2[pe]
        q = pe[sk]
        u = (f2[q] - f1[q]) / (e2[q] - e1[q])
        wid = 1e-8 * scale
        tA = f1[q] + (A[pi[sk]] - wid - e1[q]) * u
        tB = f1[q] + (B[pi[sk]] + wid - e1[q]) * u
        tlo[sk] = np.maximum(tlo[sk], np.minimum(tA, tB))
        thi[sk] = np.minimum(thi[sk], np.maximum(tA, tB))
        key = sl + 1j * tmid
        lo = np.searchsorted(key, pi + 1j * tlo, "left")
        hi = np.searchsorted(key, pi + 1j * thi, "right")
        k, li = _expand(lo * (m + 1), hi * (m + 1))
        ed = pe[k]
        sc = e1[ed] + (tq[li] - f1[ed]) * slope[ed]
        ok = (sc > A[ls[li]]) & (sc < B[ls[li]])
        ps.append(li[ok])
        pv.append(sc[ok])
    se = np.sort(s_extra)
    xi, xk = _expand(np.searchsorted(se, A, "right"), np.searchsorted(se, B, "left"))
    xv = se[xk]
    if uniform_along > 0:
        u = A[:, None] + (B - A)[:, None] * np.arange(1, uniform_along)[None] / uniform_along
        ui, uk = np.nonzero((u > A[:, None]) & (u < B[:, None]))
        xi, xv = np.r_[xi, ui], np.r_[xv, u[ui, uk]]
    if xi.size:             # extra breakpoints inside the slab, on all its lines
        k, lx = _expand(np.searchsorted(ls, xi, "left"), np.searchsorted(ls, xi, "right"))
        ps.append(lx)
        pv.append(xv[k])
    ps, pv = np.concatenate(ps), np.concatenate(pv)
    o = np.lexsort((pv, ps))
    ps, pv = ps[o], pv[o]
    cnt = np.bincount(ps, minlength=nl)            # inner breakpoints per line
    nall = cnt + 2
    start = np.cumsum(nall) - nall                 # where each line's a goes
    first = np.cumsum(cnt) - cnt                   # its first inner breakpoint in ps
    V = np.empty(int(nall.sum()))                  # per line: a, inner (sorted), b
    V[start] = A[ls]
    V[start + cnt + 1] = B[ls]
    V[start[ps] + 1 + (np.arange(ps.size) - first[ps])] = pv
    ok = V[1:] - V[:-1] > REL_GAP * scale
    ok[start[1:] - 1] = False                      # b of a line -> a of the next
    k = np.flatnonzero(ok)
    owner = np.repeat(np.arange(nl), nall)         # the line of each pair's start
    return (tq, ls, (la, lb, frac, jj, pslab), (owner[k], V[k], V[k + 1]),
            (nbr.ravel(), kx.ravel()))


def build_face_quadrature(geometry, seg_lo, seg_hi, cv_lo, cv_hi, *, along_x: bool,
                          m: int = 2, uniform_along: int = 0, per_face: bool = False) -> FaceQuadrature:
    """Pieces and line pairs of the faces along x (``along_x``) or along y.

    seg_lo, seg_hi : (ns,) node-to-node segments along s (m); cv_lo, cv_hi : (nc,) CV
    extents across (m). Faces are laid out (nc, ns) for x faces, (ns, nc) for y faces, as
    in :mod:`.reynolds`. ``m`` sub-intervals per across interval; ``uniform_along`` > 0
    adds that many equal pieces per segment (geometries without rail information).
    ``per_face``: a face list instead of a tensor grid: face k is the segment
    [seg_lo[k], seg_hi[k]] across its own extent [cv_lo[k], cv_hi[k]] (all (nf,)), laid
    out (nf,) (the local mesh, :mod:`.local_assembly`).
    """
    L, W = float(geometry.length_m), float(geometry.width_m)
    scale = max(L, W)
    seg = rail_segments(geometry)
    crosspts = _intersections_cached(seg) if len(seg) else np.zeros((0, 2))
    ex = np.asarray(geometry.edges_x_m() if hasattr(geometry, "edges_x_m") else (), float)
    ey = np.asarray(geometry.edges_y_m() if hasattr(geometry, "edges_y_m") else (), float)
    taper_l = float(getattr(geometry, "taper_length_m", 0.0) or 0.0)
    taper_a = float(getattr(geometry, "taper_angle_rad", 0.0) or 0.0)
    if taper_l > 0 and taper_a > 0:   # where the taper meets a flat level
        depths = [float(getattr(geometry, "base_recess_m", 0.0))]
        depths += [r.depth_m for r in getattr(geometry, "rails", ()) if r.depth_m is not None]
        ex = np.r_[ex, taper_l, [taper_l - d / taper_a for d in depths]]
    if along_x:
        seg_st, s_extra, t_extra, cp = seg, ex, ey, crosspts
    else:
        seg_st, s_extra, t_extra, cp = seg[:, [1, 0, 3, 2]], ey, ex, crosspts[:, ::-1]
    seg_lo, seg_hi = np.asarray(seg_lo, float), np.asarray(seg_hi, float)
    cv_lo, cv_hi = np.asarray(cv_lo, float), np.asarray(cv_hi, float)
    ns, nc = seg_lo.size, cv_lo.size
    T, _, (la, lb, frac, j, i), (line, sa, sb), (nbr, kx) = _slabs(
        seg_lo, seg_hi, cv_lo, cv_hi, seg_st, t_extra, s_extra, uniform_along, cp, m, scale,
        per_slab=per_face)
    if per_face:
        face = i
    else:
        face = j * ns + i if along_x else i * nc + j
    ln = sb - sa
    d = np.minimum(np.maximum(1e-6 * ln, NUDGE_M), 0.25 * ln)
    tp = T[line]            # lines sit at their sample positions (a hair inside at the ends)
    # one-sided recess at the piece ends: sampled d inside, extrapolated linearly
    ss = np.r_[sa + d, sb - d]
    tt = np.r_[tp, tp]
    X, Y = (ss, tt) if along_x else (tt, ss)
    r = np.asarray(geometry.recess_m(X, Y), float)
    if not np.all(np.isfinite(r)):
        raise ValueError("geometry.recess_m: returned non-finite values")
    r1, r2 = r[:ln.size], r[ln.size:]
    k = d / (ln - 2 * d)
    # pieces shorter than a few nudges (two breakpoints a hair apart, e.g. a grid line
    # 1e-13 m off a vertex): no extrapolation -- it would amplify a step between the two
    # samples into a negative recess; their length makes their integral negligible anyway
    k = np.where(ln > 8 * NUDGE_M, k, 0.0)
    ra, rb = r1 + (r1 - r2) * k, r2 + (r2 - r1) * k
    if along_x:
        xa, ya, xb, yb = sa, tp, sb, tp
    else:
        xa, ya, xb, yb = tp, sa, tp, sb
    shape = (ns,) if per_face else ((nc, ns) if along_x else (ns, nc))
    return FaceQuadrature(xa, ya, xb, yb, ra, rb, ln, line, la, lb, frac, face,
                          int(T.size), shape, nbr, kx)


__all__ = ["FaceQuadrature", "build_face_quadrature", "rail_segments"]
