"""Face fluxes across an oblique rail edge from the local solution with its jump conditions.

An oblique rail edge (a step between two flat regions, neither x- nor y-aligned) cuts
cells at points that move with the mesh. The strip integrals of :mod:`.face_integrals`
treat each node-to-node strip as a 1-D film on its own (parallel strips in series): exact
where the edge is parallel to the face, but without the flow that crosses from strip to
strip when it is not. That is a first-order error along the edge which changes erratically
with the mesh (femto at a fixed attitude, 112-144 cells per side: loads 3-5 % high,
scattering over 2.8 %; README, "How much of the local mesh's -0.18 %").

Here the faces between two cells of one level whose stencil box -- the centres of a and b
and of their four tangential neighbours, of any level -- one straight edge crosses (no vertex inside, both sides flat up to the
crown) get their flux from the local solution that honours the edge (an immersed-interface
construction, LeVeque and Li, SIAM J. Numer. Anal. 31, 1994): in dimensionless X = x/L::

    P(X) = P0 + g1 . (X - Xs) + beta max(0, nu . (X - Xs))

(nu the edge's unit normal pointing away from a's side; P and its gradient along the edge
are continuous by construction) with the normal mass flux continuous across the edge,
Lambda_nu P H1 - K1 g1.nu = Lambda_nu P H2 - K2 (g1.nu + beta), K = q P H^3, so::

    beta = gamma nu . g1 + (Lambda_nu / q) (H2 - H1) / H2^3,  gamma = (H1^3 - H2^3) / H2^3

The field's two measured differences, P_b - P_a and Dt = (P_aN + P_bN - P_aS - P_bS)/2,
fix g1 (a 2 x 2 system M g1 = (P_b - P_a, Dt) - conv per face), and the face flux is the
exact flux of that field over the face's two parts (lengths l1, l2)::

    J = q P (c1 (P_a - P_b) - c2 Dt) + F P_f

with c1 the conductance (in place of the strip's G), c2 a cross conductance to the
tangential neighbours (two extended faces, one per sign) and F the convective strength
with the jump's part (in place of the strip's Lambda hc), P_f the scheme's face value. For
an edge parallel to the face this is exactly the strip's series formula. The gaps H1, H2
are taken at the centroids of each side of the stencil box, those of the face parts at
their midpoints (the plane varies by a few % across a cell: second order).

Measured at the femto's fixed attitude with fromm (README): loads 14.78-14.87 mN on 112-144
cells (strip: 15.11-15.54), 14.734 / 14.716 / 14.707 mN on 256 / 384 / 512 (monotone; strip
14.98 / - / 14.85); at 720 rpm within 0.2 % of the oblique-edge band limits on 128 and 256
cells, where the laminate-tensor prototype was 3 % off. The faces at the edges' vertices
(64 on the femto at any mesh) keep the strip fluxes.

Attitude derivatives by complex step (Squire and Trapp, SIAM Rev. 40, 1998): the formulas
are analytic in the gaps, so the derivative is exact to rounding.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hdd_sim_ros.core.airbearing.reynolds.face_integrals import rail_segments
from hdd_sim_ros.core.airbearing.reynolds.local_mesh import Locator

CUT_FACES = ("strip", "jump")
"""Flux on the faces an oblique rail edge cuts (:class:`.local_assembly.LocalSetup`):
``"strip"`` the strip integrals, ``"jump"`` this module's local solution."""
FLAT_TOLERANCE = 0.05
"""A side counts as flat where its recess stays within this fraction of the step of the
side's value (crown and camber vary it smoothly by far less)."""
NEAR_EDGE = 0.02
"""Sample points closer to the edge than this fraction of the box are not checked for
flatness (the recess there is the polygon test's, on either side)."""
MIN_STEP_M = 1e-11
"""Smallest step (m) between the two sides that makes a face a cut face."""
COMPLEX_STEP = 1e-30
"""Relative imaginary step of the attitude derivatives."""


@dataclass(frozen=True)
class CutFaces:
    """The cut faces of one mesh and what their fluxes need (geometry only; m and
    dimensionless X = x/L as named).

    face, a, b : (m,) extended face and its two cells
    nbr : the four tangential neighbour cells ``aN, aS, bN, bS``, (m,) each
    nu : (m, 2) edge normal away from a's side; edge_m : (m, 2) a point of the edge (m)
    es : (m, 2) the face's normal axis
    d1, d2 : (m, 2) the stencil's two differences' position vectors (X)
    dr1, dr2 : (m,) their distance beyond the edge (X)
    l1, l2 : (m,) the face's length on a's side and beyond (X)
    p1, p2 : (m, 2) representative points of the two sides (m), r1, r2 their recess (m)
    f1, f2 : (m, 2) the face parts' midpoints (m), rf1, rf2 their recess (m)
    u_s, u_nu : (m,) disk velocity along the face normal and along nu (m/s)
    """

    face: np.ndarray
    a: np.ndarray
    b: np.ndarray
    nbr: dict
    nu: np.ndarray
    edge_m: np.ndarray
    es: np.ndarray
    d1: np.ndarray
    d2: np.ndarray
    dr1: np.ndarray
    dr2: np.ndarray
    l1: np.ndarray
    l2: np.ndarray
    p1: np.ndarray
    p2: np.ndarray
    r1: np.ndarray
    r2: np.ndarray
    f1: np.ndarray
    f2: np.ndarray
    rf1: np.ndarray
    rf2: np.ndarray
    u_s: np.ndarray
    u_nu: np.ndarray

    @property
    def size(self) -> int:
        return int(self.face.size)


def _segment_hits(seg, lo, hi):
    """(E, F) True where segment e meets the open box f (Liang-Barsky clipping)."""
    out = np.zeros((seg.shape[0], lo.shape[0]), bool)
    for e, (x1, y1, x2, y2) in enumerate(seg):
        t0, t1 = np.zeros(lo.shape[0]), np.ones(lo.shape[0])
        ok = np.ones(lo.shape[0], bool)
        for k, (p0, d) in enumerate(((x1, x2 - x1), (y1, y2 - y1))):
            if d == 0.0:
                ok &= (p0 > lo[:, k]) & (p0 < hi[:, k])
                continue
            ta, tb = (lo[:, k] - p0) / d, (hi[:, k] - p0) / d
            t0, t1 = np.maximum(t0, np.minimum(ta, tb)), np.minimum(t1, np.maximum(ta, tb))
        out[e] = ok & (t1 > t0)
    return out


def _box_grid(lo, hi, k):
    """(m, k^2) x and y of a k x k grid of points inside each box."""
    u = (np.arange(k) + 0.5) / k
    x = lo[:, 0, None, None] + (hi - lo)[:, 0, None, None] * u[None, None, :] + 0.0 * u[None, :, None]
    y = lo[:, 1, None, None] + (hi - lo)[:, 1, None, None] * u[None, :, None] + 0.0 * u[None, None, :]
    return x.reshape(lo.shape[0], k * k), y.reshape(lo.shape[0], k * k)


def _side_centroid(x, y, mask):
    w = mask.sum(1)
    safe = np.maximum(w, 1)
    return np.stack([np.where(w > 0, (x * mask).sum(1) / safe, x.mean(1)),
                     np.where(w > 0, (y * mask).sum(1) / safe, y.mean(1))], 1)


def find_cut_faces(geometry, mesh, faces, candidates, velocity) -> CutFaces | None:
    """The faces among ``candidates`` (indices of same-level cell-to-cell faces of
    :class:`.local_assembly.ExtendedFaces` ``faces``) whose stencil box one oblique rail
    edge crosses between two flat sides; None if there are none (or no rails)."""
    seg = rail_segments(geometry)
    if not seg.size or not candidates.size:
        return None
    oblique = (seg[:, 2] != seg[:, 0]) & (seg[:, 3] != seg[:, 1])
    if not oblique.any():
        return None
    L = mesh.length_m
    xc, yc = mesh.centres_m()
    cen = np.stack([xc, yc], 1)
    x0, x1, y0, y1 = mesh.bounds_m()
    # only faces near an oblique edge: within two of the largest cells of its bounding box
    f = candidates
    mid = 0.5 * (cen[faces.a[f]] + cen[faces.b[f]])
    margin = 2.0 * max(float((x1 - x0).max()), float((y1 - y0).max()))
    ob = seg[oblique]
    near = np.zeros(f.size, bool)
    for sx, sy, ex, ey in ob:
        near |= ((mid[:, 0] > min(sx, ex) - margin) & (mid[:, 0] < max(sx, ex) + margin)
                 & (mid[:, 1] > min(sy, ey) - margin) & (mid[:, 1] < max(sy, ey) + margin))
    f = f[near]
    if not f.size:
        return None
    loc = Locator(mesh)
    ax, a, b = faces.axis[f], faces.a[f], faces.b[f]
    nbr = {}
    for name, c in (("a", a), ("b", b)):
        ext = np.where(ax == 0, y1[c] - y0[c], x1[c] - x0[c])
        for sign, label in ((1.0, "N"), (-1.0, "S")):
            px = np.where(ax == 0, xc[c], xc[c] + sign * 0.75 * ext)
            py = np.where(ax == 0, yc[c] + sign * 0.75 * ext, yc[c])
            nbr[name + label] = loc.find(*loc.units_of(px, py))
    ok = np.ones(f.size, bool)
    for n in nbr.values():
        ok &= n >= 0
    pts = np.stack([cen[a], cen[b]] + [cen[np.maximum(nbr[k], 0)] for k in ("aN", "aS", "bN", "bS")], 1)
    # the stencil's two differences (P_b - P_a and the tangential one) must span the plane
    # (neighbours of another level sit off the axes)
    d1, d2 = pts[:, 1] - pts[:, 0], 0.5 * (pts[:, 2] + pts[:, 4] - pts[:, 3] - pts[:, 5])
    cross = np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])
    ok &= cross > 0.5 * np.linalg.norm(d1, axis=1) * np.linalg.norm(d2, axis=1)
    lo, hi = pts.min(1), pts.max(1)
    pad = 1e-9 * (hi - lo)
    hits = _segment_hits(seg, lo + pad, hi - pad)
    e = np.argmax(hits, 0)
    ok &= (hits.sum(0) == 1) & oblique[e]
    q1, q2 = seg[e, :2], seg[e, 2:]
    inside = lambda p: np.all((p > lo + pad) & (p < hi - pad), axis=1)   # noqa: E731
    ok &= ~inside(q1) & ~inside(q2)
    k = np.flatnonzero(ok)
    f, ax, a, b, q1, q2, lo, hi, d1, d2 = f[k], ax[k], a[k], b[k], q1[k], q2[k], lo[k], hi[k], d1[k], d2[k]
    nbr = {name: n[k] for name, n in nbr.items()}
    tang = (q2 - q1) / np.linalg.norm(q2 - q1, axis=1)[:, None]
    nu = np.stack([tang[:, 1], -tang[:, 0]], 1)
    nu[np.einsum("ij,ij->i", cen[a] - q1, nu) > 0] *= -1.0
    # both sides flat: the recess on a 5 x 5 grid of the box is one side's or the other's
    sx, sy = _box_grid(lo, hi, 5)
    dist = (sx - q1[:, :1]) * nu[:, :1] + (sy - q1[:, 1:]) * nu[:, 1:]
    rec = np.asarray(geometry.recess_m(sx.ravel(), sy.ravel()), float).reshape(sx.shape)
    foot = q1 + np.einsum("ij,ij->i", 0.5 * (lo + hi) - q1, tang)[:, None] * tang
    off = 0.25 * np.min(hi - lo, 1)[:, None] * nu
    s1 = np.asarray(geometry.recess_m(*(foot - off).T), float)
    s2 = np.asarray(geometry.recess_m(*(foot + off).T), float)
    step = np.abs(s2 - s1)
    near = np.abs(dist) < NEAR_EDGE * np.min(hi - lo, 1)[:, None]
    dev = np.where(dist > 0, np.abs(rec - s2[:, None]), np.abs(rec - s1[:, None]))
    ok = np.all(near | (dev < FLAT_TOLERANCE * step[:, None]), 1) & (step > MIN_STEP_M)
    k = np.flatnonzero(ok)
    if not k.size:
        return None
    f, ax, a, b, q1, nu, lo, hi, d1, d2 = f[k], ax[k], a[k], b[k], q1[k], nu[k], lo[k], hi[k], d1[k], d2[k]
    nbr = {name: n[k] for name, n in nbr.items()}

    def beyond(p):   # distance beyond the edge (m), 0 on a's side
        return np.maximum(0.0, np.einsum("ij,ij->i", p - q1, nu))

    at = {name: cen[n] for name, n in nbr.items()}
    dr1 = beyond(cen[b]) / L
    dr2 = 0.5 * (beyond(at["aN"]) + beyond(at["bN"]) - beyond(at["aS"]) - beyond(at["bS"])) / L
    es = np.stack([(ax == 0).astype(float), (ax == 1).astype(float)], 1)
    sf, t0, t1 = faces.s_face[f], faces.t0[f], faces.t1[f]
    fa = np.where(ax[:, None] == 0, np.stack([sf, t0], 1), np.stack([t0, sf], 1))
    fb = np.where(ax[:, None] == 0, np.stack([sf, t1], 1), np.stack([t1, sf], 1))
    ga, gb = np.einsum("ij,ij->i", fa - q1, nu), np.einsum("ij,ij->i", fb - q1, nu)
    with np.errstate(divide="ignore", invalid="ignore"):
        cross = np.clip(np.where(ga != gb, ga / (ga - gb), 0.5), 0.0, 1.0)   # where along the face
    frac2 = np.where(ga > 0, np.where(gb > 0, 1.0, cross), np.where(gb > 0, 1.0 - cross, 0.0))
    length = (t1 - t0) / L
    span = fb - fa
    first2 = (ga > 0)[:, None]
    f2 = np.where(first2, fa + 0.5 * frac2[:, None] * span, fb - 0.5 * frac2[:, None] * span)
    f1 = np.where(first2, fb - 0.5 * (1.0 - frac2)[:, None] * span, fa + 0.5 * (1.0 - frac2)[:, None] * span)
    bx, by = _box_grid(lo, hi, 12)
    on2 = ((bx - q1[:, :1]) * nu[:, :1] + (by - q1[:, 1:]) * nu[:, 1:]) > 0
    p1, p2 = _side_centroid(bx, by, ~on2), _side_centroid(bx, by, on2)
    recess = lambda p: np.asarray(geometry.recess_m(p[:, 0], p[:, 1]), float)   # noqa: E731
    mid = 0.5 * (fa + fb)
    U, V = velocity(mid[:, 0], mid[:, 1])
    U, V = np.broadcast_to(U, mid[:, 0].shape), np.broadcast_to(V, mid[:, 0].shape)
    return CutFaces(f, a, b, nbr, nu, q1, es, d1 / L, d2 / L, dr1, dr2, (1.0 - frac2) * length, frac2 * length, p1, p2,
                    recess(p1), recess(p2), f1, f2, recess(f1), recess(f2),
                    np.where(ax == 0, U, V).astype(float), (U * nu[:, 0] + V * nu[:, 1]).astype(float))


def _coefficients(cut: CutFaces, length_m, width_m, h_ref_m, lambda_scale, theta):
    """(c1, c2, F) of every cut face at attitude ``theta`` (module docstring); complex
    ``theta`` gives complex values (the complex-step derivative)."""
    fh, pitch, roll = theta

    def gap(p, r):
        return (fh + pitch * (length_m - p[:, 0]) - roll * (p[:, 1] - 0.5 * width_m) + r) / h_ref_m

    H1, H2 = gap(cut.p1, cut.r1), gap(cut.p2, cut.r2)
    k1, k2 = H1**3, H2**3
    gamma = (k1 - k2) / k2
    nu = cut.nu
    M = np.stack([cut.d1 + (cut.dr1 * gamma)[:, None] * nu, cut.d2 + (cut.dr2 * gamma)[:, None] * nu], 1)
    det = M[:, 0, 0] * M[:, 1, 1] - M[:, 0, 1] * M[:, 1, 0]
    Minv = np.stack([np.stack([M[:, 1, 1], -M[:, 0, 1]], 1), np.stack([-M[:, 1, 0], M[:, 0, 0]], 1)], 1) / det[:, None, None]
    nus = np.einsum("ij,ij->i", nu, cut.es)
    w = (cut.l1 * k1 + cut.l2 * k2)[:, None] * cut.es + (cut.l2 * k2 * nus * gamma)[:, None] * nu
    c = np.einsum("ij,ijk->ik", w, Minv)              # flux per (P_b - P_a, Dt), times -q P
    z = c[:, 0] * cut.dr1 + c[:, 1] * cut.dr2
    hs = cut.l1 * gap(cut.f1, cut.rf1) + cut.l2 * gap(cut.f2, cut.rf2)
    F = lambda_scale * (cut.u_s * hs + cut.u_nu * (H2 - H1) * (z / k2 - cut.l2 * nus))
    return c[:, 0], c[:, 1], F


def cut_face_coefficients(cut: CutFaces, length_m, width_m, h_ref_m, lambda_scale, theta, derivatives=False):
    """(c1, c2, F) of the cut faces at ``theta`` = (fh m, pitch rad, roll rad), each (m,),
    and with ``derivatives`` their d/d theta, each (3, m) (else None)."""
    theta = tuple(float(v) for v in theta)
    values = _coefficients(cut, length_m, width_m, h_ref_m, lambda_scale, theta)
    if not derivatives:
        return values, None
    scale = (theta[0], theta[0] / length_m, theta[0] / width_m)
    out = [np.empty((3, cut.size)) for _ in range(3)]
    for k in range(3):
        step = COMPLEX_STEP * scale[k]
        th = [complex(v) for v in theta]
        th[k] += 1j * step
        for o, v in zip(out, _coefficients(cut, length_m, width_m, h_ref_m, lambda_scale, th)):
            o[k] = v.imag / step
    return values, tuple(out)
