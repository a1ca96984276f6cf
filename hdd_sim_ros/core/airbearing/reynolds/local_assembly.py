"""The Reynolds system on a local adaptive mesh (:mod:`.local_mesh`), with the face-flux
physics of :mod:`.equation` unchanged.

Every face of the mesh becomes a face of an *extended* node set -- the cells, one ghost
node per boundary face (P = 1, the ambient edge), and one *interface node* per coarse-fine
sub-face -- on which :func:`.equation.residual_and_jacobian` runs as it does on the tensor
grid (power-law or tvd flux, slip flow factor, exact strip integrals of the gap along
each node-to-node segment, :func:`.face_integrals.build_face_quadrature` with
``per_face``). Two sparse maps bring the extended system back to the unknowns (cells and
ghosts): values ``P_ext = T P`` and rows ``R = S R_ext`` (so ``A = S A_ext T``, formed as
one precomputed sparse product on the Jacobian's entries).

Interface nodes (``interface=``):

* ``"flux"`` (default, conservative flux matching): the sub-face between coarse cell C
  and fine cell f runs from C's centre to f's; its C end takes the value of C's linear
  reconstruction at f's tangential position, the tangential slope taken from f and its
  sibling on the same coarse face::

      P_v = P_C + (t_f - t_C) (P_f' - P_f)/(t_f' - t_f) = P_C -+ (P_f' - P_f)/2

  and the sub-face flux goes to C's row (S) as well as, with the opposite sign, to f's:
  mass is conserved across the level boundary exactly, and a linear pressure field is
  reproduced exactly (the difference P_f - P_v is along the normal). The correction is for
  the pressure-driven (diffusive) part only: the sub-face is two extended faces, (v, f)
  carrying D (P_v - P_f) and (v_c, f) carrying the convection F P_face (upwind / tvd),
  v_c being C's value at t_f interpolated from C's own tangential neighbours. With P_v in
  the convection the correction couples f to its sibling anti-diffusively (dJ/dP_f = -F/2
  at cell Peclet numbers of ~100) and Newton diverged on the femto's trailing pad; with
  C's plain value the convection is first order along every level boundary. The uniform
  field stays exact.
* ``"interpolation"`` (the reference's treatment, 7.2.3, for comparison): each side sees
  the other through interpolated values and keeps its own flux: the fine cell's sub-face
  flux uses C's value interpolated along the face from C's own tangential neighbours
  (coarse data only), and C's flux through the whole coarse face uses the mean of the two
  fine cells. The two fluxes differ: not conservative.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from hdd_sim_ros.core.airbearing.reynolds.cut_faces import CUT_FACES, CutFaces, cut_face_coefficients, find_cut_faces
from hdd_sim_ros.core.airbearing.reynolds.equation import (UPWIND_BIASED, FillOrdering, read_only, residual_and_jacobian,
                                                         residual_theta_derivative)
from hdd_sim_ros.core.airbearing.reynolds.face_coefficients import TOUCHING, FaceCoefficients
from hdd_sim_ros.core.airbearing.reynolds.face_integrals import build_face_quadrature
from hdd_sim_ros.core.airbearing.reynolds.flow_factor import flow_factor
from hdd_sim_ros.core.airbearing.reynolds.local_mesh import (KIND_BOUNDARY, KIND_SAME, KIND_SUB, LocalMesh,
                                                            Locator, mesh_faces)

SQRT_PI = math.sqrt(math.pi)
INTERFACES = ("flux", "interpolation")
"""Interface-node treatments between levels (module docstring)."""
WIDE_Y_RATIO = 0.1
"""As :data:`.equation.WIDE_Y_RATIO`: y faces get the second-order convection only if max|V| >
this times max|U|."""


@dataclass(frozen=True)
class ExtendedFaces:
    """Faces on the extended node set (m; a on the low side, b on the high side).

    n_ext : extended nodes; a, b : (nf,) face ends; axis : (nf,) 0 x, 1 y
    s_a, s_b : (nf,) positions of a and b along the normal; t0, t1 : extent across
    aa, bb : (nf,) far nodes beyond a and b (a, b themselves where there is none)
    s_aa, s_bb : their positions along the normal; s_face : (nf,) the face's (the tvd
        reconstruction point: not midway on sub-faces and edge faces)
    part : (nf,) PART_BOTH (the whole face flux), PART_DIFFUSION (D (P_a - P_b) only) or
        PART_CONVECTION (F P_face only): the two halves of a flux-matched sub-face
    tiles : (nf,) the faces whose node-to-node segments (times their extent across) tile the
        slider once per direction: all but the convection half of a flux-matched sub-face
        and the coarse side of an interpolated one (the shear integral's, :meth:`LocalSetup.poiseuille_force`)
    T : (n_ext, n_u) values from the unknowns; owner : (n_ext,) unknown whose row takes
        each extended row (-1: dropped); boundary : (n_ext,) ghost nodes (P = 1)
    """

    n_ext: int
    a: np.ndarray
    b: np.ndarray
    axis: np.ndarray
    s_a: np.ndarray
    s_b: np.ndarray
    t0: np.ndarray
    t1: np.ndarray
    aa: np.ndarray
    bb: np.ndarray
    s_aa: np.ndarray
    s_bb: np.ndarray
    T: sp.csr_matrix
    owner: np.ndarray
    boundary: np.ndarray
    part: np.ndarray
    s_face: np.ndarray
    tiles: np.ndarray


P_FLOOR = 1e-6
"""Smallest extended-node pressure ratio used in the residual (interface values only can
fall below the cells')."""
PART_BOTH, PART_DIFFUSION, PART_CONVECTION = 0, 1, 2
"""``ExtendedFaces.part``."""
NO_CONDUCTANCE = 1e-250
"""Conductance G of a convection-only face (the power-law weight then vanishes: upwind)."""


def extended_faces(mesh: LocalMesh, interface: str = "flux") -> ExtendedFaces:
    """The extended node set and its faces (module docstring)."""
    if interface not in INTERFACES:
        raise ValueError(f"interface: {interface!r} unknown; valid: {', '.join(INTERFACES)}")
    mf = mesh_faces(mesh)
    loc = Locator(mesh)
    nc = mesh.n
    xc, yc = mesh.centres_m()
    cen = np.stack([xc, yc])
    x0, x1, y0, y1 = mesh.bounds_m()
    low = np.stack([x0, y0])
    lev = mesh.level
    # --- boundary ghosts ---
    bnd = np.flatnonzero(mf.kind == KIND_BOUNDARY)
    ng = bnd.size
    ghost = nc + np.arange(ng)
    gcell = np.where(mf.lo[bnd] >= 0, mf.lo[bnd], mf.hi[bnd])
    ghost_pos = mf.s_m[bnd]
    rows_T = [np.arange(nc + ng)]
    cols_T = [np.arange(nc + ng)]
    vals_T = [np.ones(nc + ng)]
    owner = [np.arange(nc + ng)]
    A, B, AX, SA, SB, T0, T1, PT, SF, TL = [], [], [], [], [], [], [], [], [], []

    def add(a, b, axis, sa, sb, t0, t1, part=PART_BOTH, sf=None, tiles=True):
        for lst, v in zip((A, B, AX, SA, SB, T0, T1, SF), (a, b, axis, sa, sb, t0, t1,
                                                           0.5 * (sa + sb) if sf is None else sf)):
            lst.append(np.asarray(v))
        PT.append(np.full(np.asarray(a).size, part))
        TL.append(np.full(np.asarray(a).size, bool(tiles and part != PART_CONVECTION)))

    # same-level faces
    k = np.flatnonzero(mf.kind == KIND_SAME)
    ax = mf.axis[k]
    add(mf.lo[k], mf.hi[k], ax, cen[ax, mf.lo[k]], cen[ax, mf.hi[k]], mf.t0_m[k], mf.t1_m[k])
    # boundary faces
    ax = mf.axis[bnd]
    lo_is_ghost = mf.lo[bnd] < 0
    cpos = cen[ax, gcell]
    add(np.where(lo_is_ghost, ghost, gcell), np.where(lo_is_ghost, gcell, ghost), ax,
        np.where(lo_is_ghost, ghost_pos, cpos), np.where(lo_is_ghost, cpos, ghost_pos),
        mf.t0_m[bnd], mf.t1_m[bnd], sf=ghost_pos)
    # coarse-fine sub-faces
    k = np.flatnonzero(mf.kind == KIND_SUB)
    ax = mf.axis[k]
    lo, hi = mf.lo[k], mf.hi[k]
    fine_lo = lev[lo] > lev[hi]
    f = np.where(fine_lo, lo, hi)
    C = np.where(fine_lo, hi, lo)
    sib = mf.sibling[k]
    tf, ts, tC = cen[1 - ax, f], cen[1 - ax, sib], cen[1 - ax, C]
    n_next = nc + ng
    v = n_next + np.arange(k.size)
    n_next += k.size
    if interface == "flux":
        # P_v = P_C + (t_f - t_C) (P_sib - P_f)/(t_sib - t_f); its row goes to C
        w = (tf - tC) / (ts - tf)
        rows_T += [v, v, v]
        cols_T += [C, sib, f]
        vals_T += [np.ones(k.size), w, -w]
        owner.append(C)
    else:
        # fine side: C's value interpolated along the face from C's tangential neighbours
        r, c, wv = _coarse_tangential(mesh, loc, C, ax, tf, cen)
        rows_T.append(v[r])
        cols_T.append(c)
        vals_T.append(wv)
        owner.append(np.full(k.size, -1))
    seg = (ax, cen[ax, np.where(fine_lo, f, C)], cen[ax, np.where(fine_lo, C, f)], mf.t0_m[k], mf.t1_m[k])
    if interface == "flux":
        # diffusion to the fine-corrected value v; convection to C's value at t_f from C's
        # own tangential neighbours (vc: no coupling of f to its sibling), both rows C's
        vc = n_next + np.arange(k.size)
        n_next += k.size
        r, c, wv = _coarse_tangential(mesh, loc, C, ax, tf, cen)
        rows_T.append(vc[r])
        cols_T.append(c)
        vals_T.append(wv)
        owner.append(C)
        add(np.where(fine_lo, f, v), np.where(fine_lo, v, f), *seg, part=PART_DIFFUSION, sf=mf.s_m[k])
        add(np.where(fine_lo, f, vc), np.where(fine_lo, vc, f), *seg, part=PART_CONVECTION, sf=mf.s_m[k])
    else:
        add(np.where(fine_lo, f, v), np.where(fine_lo, v, f), *seg, sf=mf.s_m[k])
    if interface == "interpolation":
        # coarse side: one face over the whole coarse face to the mean of the two fine cells
        first = tf < ts
        kk = np.flatnonzero(first)
        wn = n_next + np.arange(kk.size)
        n_next += kk.size
        rows_T += [wn, wn]
        cols_T += [f[kk], sib[kk]]
        vals_T += [np.full(kk.size, 0.5), np.full(kk.size, 0.5)]
        owner.append(np.full(kk.size, -1))
        fl, Ck, axk = fine_lo[kk], C[kk], ax[kk]
        t_lo = np.minimum(mf.t0_m[k][kk], low[1 - axk, sib[kk]])
        t_hi = np.maximum(mf.t1_m[k][kk], mf.t1_m[k][kk] + (mf.t1_m[k][kk] - mf.t0_m[k][kk]))
        add(np.where(fl, wn, Ck), np.where(fl, Ck, wn), axk,
            cen[axk, np.where(fl, f[kk], Ck)], cen[axk, np.where(fl, Ck, f[kk])], t_lo, t_hi, sf=mf.s_m[k][kk],
            tiles=False)
    a, b, axis, s_a, s_b, t0, t1, part, s_face, tiles = (np.concatenate(x)
                                                         for x in (A, B, AX, SA, SB, T0, T1, PT, SF, TL))
    n_ext = n_next
    T = sp.csr_matrix((np.concatenate(vals_T), (np.concatenate(rows_T), np.concatenate(cols_T))),
                      shape=(n_ext, nc + ng))
    own = np.concatenate(owner)
    boundary = np.zeros(n_ext, bool)
    boundary[nc:nc + ng] = True
    # the cell of each extended node (its own for cells, the owner cell for interface nodes)
    cell_of = np.full(n_ext, -1)
    cell_of[:nc] = np.arange(nc)
    cell_of[nc + ng:nc + ng + k.size] = C
    if interface == "flux":
        cell_of[nc + ng + k.size:nc + ng + 2 * k.size] = C
    aa, s_aa = _far(mesh, loc, a, axis, t0, t1, s_a, cell_of, cen, low, -1, mf, ghost, gcell)
    bb, s_bb = _far(mesh, loc, b, axis, t0, t1, s_b, cell_of, cen, low, +1, mf, ghost, gcell)
    return ExtendedFaces(n_ext, a, b, axis, s_a, s_b, t0, t1, aa, bb, s_aa, s_bb, T, own, boundary, part, s_face,
                         tiles)


def cut_candidates(mesh: LocalMesh, ef: ExtendedFaces) -> np.ndarray:
    """Faces that may take the cut-face flux: whole faces between two cells of one level."""
    nc = mesh.n
    k = np.flatnonzero((ef.part == PART_BOTH) & (ef.a < nc) & (ef.b < nc))
    return k[mesh.level[ef.a[k]] == mesh.level[ef.b[k]]]


def with_cross_faces(ef: ExtendedFaces, cut: CutFaces):
    """``ef`` with the cut faces' cross conductances: per cut face the extended nodes
    N = (P_aN + P_bN)/2 and S = (P_aS + P_bS)/2 twice, and two diffusion faces, (S, N)
    carrying max(c2, 0) (P_S - P_N) and (N', S') carrying max(-c2, 0) (P_N' - P_S'),
    each out of a's row into b's (:mod:`.cut_faces`). Returns (faces, positive faces,
    negative faces)."""
    m, n0 = cut.size, ef.n_ext
    north, south = n0 + np.arange(m), n0 + m + np.arange(m)
    north2, south2 = n0 + 2 * m + np.arange(m), n0 + 3 * m + np.arange(m)
    rows = np.concatenate([np.arange(4 * m)] * 2)
    cols = np.concatenate([cut.nbr["aN"], cut.nbr["aS"], cut.nbr["aN"], cut.nbr["aS"],
                           cut.nbr["bN"], cut.nbr["bS"], cut.nbr["bN"], cut.nbr["bS"]])
    T = sp.vstack([ef.T.tocsr(), sp.csr_matrix((np.full(8 * m, 0.5), (rows, cols)), shape=(4 * m, ef.T.shape[1]))])
    f = np.concatenate([cut.face, cut.face])
    lo, hi = np.concatenate([south, north2]), np.concatenate([north, south2])
    cat = np.concatenate
    faces = ExtendedFaces(
        n0 + 4 * m, cat([ef.a, lo]), cat([ef.b, hi]), cat([ef.axis, ef.axis[f]]), cat([ef.s_a, ef.s_a[f]]),
        cat([ef.s_b, ef.s_b[f]]), cat([ef.t0, ef.t0[f]]), cat([ef.t1, ef.t1[f]]), cat([ef.aa, lo]), cat([ef.bb, hi]),
        cat([ef.s_aa, ef.s_a[f]]), cat([ef.s_bb, ef.s_b[f]]), T.tocsr(), cat([ef.owner, cut.b, cut.a, cut.a, cut.b]),
        cat([ef.boundary, np.zeros(4 * m, bool)]), cat([ef.part, np.full(2 * m, PART_DIFFUSION)]),
        cat([ef.s_face, ef.s_face[f]]), cat([ef.tiles, np.zeros(2 * m, bool)]))
    nf = ef.a.size
    return faces, nf + np.arange(m), nf + m + np.arange(m)


def _coarse_tangential(mesh, loc, C, ax, tf, cen):
    """Weights of C's value at tangential position tf from C and its two tangential
    neighbours (central difference; one-sided at the edge): (row, col, weight) triples."""
    u = loc.unit()[C]
    ux, uy = mesh.i[C] * u, mesh.j[C] * u
    rows, cols, vals = [np.arange(C.size)], [C], [np.ones(C.size)]
    nbs = []
    for d in (-1, +1):
        px = np.where(ax == 0, ux, np.where(d < 0, ux - 1, ux + u))
        py = np.where(ax == 0, np.where(d < 0, uy - 1, uy + u), uy)
        nbs.append(loc.find(px, py))
    m, p = nbs
    has_m, has_p = m >= 0, p >= 0
    tC = cen[1 - ax, C]
    tm = np.where(has_m, cen[1 - ax, np.where(has_m, m, 0)], tC)
    tp = np.where(has_p, cen[1 - ax, np.where(has_p, p, 0)], tC)
    lo = np.where(has_m, m, C)
    hi = np.where(has_p, p, C)
    span = tp - tm
    ok = span > 0
    g = np.where(ok, (tf - tC) / np.where(ok, span, 1.0), 0.0)
    rows += [np.arange(C.size), np.arange(C.size)]
    cols += [hi, lo]
    vals += [g, -g]
    return np.concatenate(rows), np.concatenate(cols), np.concatenate(vals)


def _far(mesh, loc, node, axis, t0, t1, s_node, cell_of, cen, low, direction, mf, ghost, gcell):
    """Far node beyond ``node`` (away from the face, ``direction`` -1 low side, +1 high
    side) on the face's line, and its position along the normal; the node itself (and its
    position) where there is none (ghosts)."""
    c = cell_of[node]
    far = node.copy()
    pos = s_node.copy()
    ok = c >= 0
    cc = np.where(ok, c, 0)
    u = loc.unit()[cc]
    # the unit just beyond the cell's face on that side, at the low end of the face's extent
    un = np.where(axis == 0, mesh.i[cc], mesh.j[cc]) * u
    un = un - 1 if direction < 0 else un + u
    tq = t0 + 0.25 * (t1 - t0)
    qx, qy = loc.units_of(tq, tq)
    ut = np.where(axis == 0, qy, qx)
    ux, uy = np.where(axis == 0, un, ut), np.where(axis == 0, ut, un)
    nb = loc.find(ux, uy)
    inside = ok & (nb >= 0)
    far[inside] = nb[inside]
    pos[inside] = cen[axis[inside], nb[inside]]
    # beyond the slider edge: the cell's ghost on that side
    edge = ok & (nb < 0)
    if edge.any():
        bnd = np.flatnonzero(mf.kind == KIND_BOUNDARY)
        gside = 2 * mf.axis[bnd] + (mf.lo[bnd] >= 0).astype(np.int64)
        lookup = np.full((4, mesh.n), -1, np.int64)      # ghost of (side, cell)
        lookup[gside, gcell] = np.arange(bnd.size)
        e = np.flatnonzero(edge)
        side = 2 * axis[e] + (0 if direction < 0 else 1)
        g = lookup[side, c[e]]
        hit = g >= 0
        far[e[hit]] = ghost[g[hit]]
        pos[e[hit]] = mf.s_m[bnd][g[hit]]
    return far, pos


def _unique_inverse(key):
    """``np.unique(key, return_inverse=True)`` by one stable sort: the keys come in long
    sorted runs (face by face), which the stable sort merges (femto's 257 / 1 mesh: 490k
    keys in 17 instead of 36 ms)."""
    order = np.argsort(key, kind="stable")
    ks = key[order]
    new = np.ones(ks.size, bool)
    new[1:] = ks[1:] != ks[:-1]
    inverse = np.empty(key.size, np.intp)
    inverse[order] = np.cumsum(new) - 1
    return ks[new], inverse


class _ExtPattern:
    """Index pattern of the extended system, duck-typed for :func:`.equation.residual_and_jacobian`
    (``a, b, aa, bb, n, boundary, wide, csc``), and the map of its Jacobian entries onto the
    unknowns' (``A = S A_ext T``, one precomputed sparse product)."""

    def __init__(self, ef: ExtendedFaces, n_u: int, wide: bool, wide_y: bool):
        self.n, self.a, self.b = ef.n_ext, ef.a, ef.b
        self.wide, self.wide_y = bool(wide), bool(wide and wide_y)
        ydir = ef.axis == 1
        if self.wide and not self.wide_y:
            self.aa, self.bb = np.where(ydir, ef.a, ef.aa), np.where(ydir, ef.b, ef.bb)
        else:
            self.aa, self.bb = ef.aa, ef.bb
        self.boundary = ef.boundary
        a, b = ef.a, ef.b
        rows, cols = [a, a, b, b], [a, b, a, b]
        if self.wide:
            rows += [a, a, b, b]
            cols += [self.aa, self.bb, self.aa, self.bb]
        k = np.arange(self.n)
        nfe = len(rows) * a.size
        rows = np.concatenate(rows + [k])
        cols = np.concatenate(cols + [k])
        keep = ~self.boundary[rows] | (np.arange(rows.size) >= nfe)
        rows, cols = rows[keep], cols[keep]
        # entries of S A_ext T: row owner[r], columns of T's row c
        own = ef.owner[rows]
        e = np.flatnonzero(own >= 0)
        Tc = ef.T.tocsr()
        cnt = np.diff(Tc.indptr)[cols[e]]
        src = np.repeat(e, cnt)
        start = Tc.indptr[cols[e]]
        idx = np.repeat(start - np.cumsum(cnt) + cnt, cnt) + np.arange(cnt.sum())
        out_r, out_c, wgt = own[src], Tc.indices[idx], Tc.data[idx]
        key = out_c.astype(np.int64) * n_u + out_r
        ukey, inv = _unique_inverse(key)
        self.n_u = n_u
        self.src, self.wgt, self.inverse = np.flatnonzero(keep)[src], wgt, inv   # into the full entries
        self.nnz = ukey.size
        self.indices = (ukey % n_u).astype(np.int32)
        self.indptr = np.searchsorted(ukey // n_u, np.arange(n_u + 1)).astype(np.int32)
        read_only(self.indices, self.indptr)
        self.owner = ef.owner

    def csc(self, data_full):
        """The extended Jacobian's raw entries (in the order of the index pattern): what
        :func:`.equation.residual_and_jacobian` returns here; :meth:`reduced` makes the
        unknowns' matrix of them."""
        return data_full

    def reduced(self, data_full):
        d = data_full[self.src] * self.wgt
        data = np.bincount(self.inverse, weights=d, minlength=self.nnz)
        return sp.csc_matrix((data, self.indices, self.indptr), shape=(self.n_u, self.n_u))

    def rows(self, R_ext):
        """S R_ext: the extended rows summed into their owners' (dropped where -1)."""
        ok = self.owner >= 0
        return np.bincount(self.owner[ok], R_ext[ok], self.n_u)


@dataclass(frozen=True)
class _ExtSetup:
    """The extended problem as :func:`.equation.residual_and_jacobian` sees it."""

    pattern: _ExtPattern
    compressible: bool
    scheme: str
    slip: str
    _lengths: tuple


@dataclass(frozen=True)
class _Extent:
    """``setup.sampling.grid`` as the steady solver reads it (slider size, not 1-D)."""

    length_m: float
    width_m: float
    one_d: bool = False


@dataclass(frozen=True)
class _Sampling:
    grid: _Extent


@dataclass(frozen=True)
class _UnknownPattern:
    """What the Newton solvers read of ``setup.pattern``: the unknown count and the ghost rows."""

    n: int
    boundary: np.ndarray
    ordering: FillOrdering = field(default_factory=FillOrdering)


@dataclass(frozen=True, eq=False)
class LocalSetup:
    """Everything of a Reynolds problem on a local mesh that does not change with the attitude.

    Duck-types :class:`.equation.ReynoldsSetup` for the steady solvers: ``pattern`` (the
    unknowns: cells, then ghosts), ``sampling.grid`` (the slider size) and ``local`` (this
    object), which :func:`.equation.residual_and_jacobian`,
    :func:`.equation.residual_theta_derivative`, :func:`.face_coefficients.face_coefficients`
    and :func:`..steady.coupled_newton.min_gap` hand the work to.

    mesh : the :class:`.local_mesh.LocalMesh`; faces : its :class:`ExtendedFaces`
    u_face_m_s : (nf,) disk velocity normal to each face at its centre (m/s)
    geometry, air and slip as :class:`.equation.ReynoldsSetup`
    cut_faces : the flux on faces an oblique rail edge cuts (:data:`.cut_faces.CUT_FACES`):
        "strip" (the strip integrals) or "jump" (:mod:`.cut_faces`; ``cut`` holds them and
        ``cross_faces`` the indices of their positive and negative cross faces)
    """

    mesh: LocalMesh
    faces: ExtendedFaces
    geometry: object
    u_face_m_s: np.ndarray
    ambient_pa: float
    mean_free_path_m: float
    viscosity_pa_s: float
    slip: str = "fukui_kaneko"
    h_ref_m: float = 10e-9
    compressible: bool = True
    scheme: str = "power_law"
    interface: str = "flux"
    sub_across: int = 2
    sub_cell: int = 2
    cut_faces: str = "strip"
    cut: CutFaces = field(default=None, repr=False)
    cross_faces: tuple = field(default=None, repr=False)
    pattern: _UnknownPattern = field(default=None, repr=False)
    sampling: _Sampling = field(default=None, repr=False)
    ext: _ExtSetup = field(default=None, repr=False)
    quadratures: tuple = field(default=None, repr=False)
    cell_samples: tuple = field(default=None, repr=False)
    memo: dict = field(default_factory=dict, repr=False)

    @classmethod
    def build(cls, geometry, mesh: LocalMesh, velocity, *, ambient_pa, mean_free_path_m,
              viscosity_pa_s, slip="fukui_kaneko", h_ref_m=10e-9, compressible=True,
              scheme="power_law", interface="flux", sub_across=2, sub_cell=2, cut_faces="strip") -> "LocalSetup":
        """The setup of ``geometry`` on ``mesh``; ``velocity(x_m, y_m) -> (U, V)`` (m/s)."""
        flow_factor(slip)
        if cut_faces not in CUT_FACES:
            raise ValueError(f"cut_faces: {cut_faces!r} unknown; valid: {', '.join(CUT_FACES)}")
        ef = extended_faces(mesh, interface)
        xm = np.where(ef.axis == 0, 0.5 * (ef.s_a + ef.s_b), 0.5 * (ef.t0 + ef.t1))
        ym = np.where(ef.axis == 0, 0.5 * (ef.t0 + ef.t1), 0.5 * (ef.s_a + ef.s_b))
        U, V = velocity(xm, ym)
        uf = np.where(ef.axis == 0, np.broadcast_to(U, xm.shape), np.broadcast_to(V, xm.shape)).astype(float)
        cut = cross = None
        if cut_faces == "jump":
            cut = find_cut_faces(geometry, mesh, ef, cut_candidates(mesh, ef), velocity)
        if cut is not None:
            ef, pos, neg = with_cross_faces(ef, cut)
            cross = (pos, neg)
            uf = np.concatenate([uf, np.zeros(2 * cut.size)])
        return cls(mesh, ef, geometry, uf, float(ambient_pa), float(mean_free_path_m), float(viscosity_pa_s),
                   slip, float(h_ref_m), bool(compressible), scheme, interface, int(sub_across), int(sub_cell),
                   cut_faces, cut, cross)

    def __post_init__(self):
        if not self.h_ref_m > 0:
            raise ValueError(f"h_ref_m: must be > 0, got {self.h_ref_m!r}")
        ef, mesh = self.faces, self.mesh
        n_u = ef.T.shape[1]
        wide = self.scheme in UPWIND_BIASED
        xdir = ef.axis == 0
        umax = np.abs(self.u_face_m_s[xdir]).max(initial=0.0)
        vmax = np.abs(self.u_face_m_s[~xdir]).max(initial=0.0)
        pat = _ExtPattern(ef, n_u, wide, bool(vmax > WIDE_Y_RATIO * umax))
        L = mesh.length_m
        la = np.where(pat.aa == ef.a, 0.0, (ef.s_a - ef.s_aa) / L)
        lb = np.where(pat.bb == ef.b, 0.0, (ef.s_bb - ef.s_b) / L)
        lengths = ((ef.s_b - ef.s_a) / L, la, lb, (ef.s_face - ef.s_a) / L, (ef.s_b - ef.s_face) / L)
        set_ = object.__setattr__
        set_(self, "ext", _ExtSetup(pat, self.compressible, self.scheme, self.slip, lengths))
        set_(self, "pattern", _UnknownPattern(n_u, ef.boundary[:n_u].copy()))
        set_(self, "sampling", _Sampling(_Extent(mesh.length_m, mesh.width_m)))
        exact = hasattr(self.geometry, "rails") or hasattr(self.geometry, "edges_x_m")
        q = []
        for axis in (0, 1):
            k = np.flatnonzero(ef.axis == axis)
            q.append((k, build_face_quadrature(self.geometry, ef.s_a[k], ef.s_b[k], ef.t0[k], ef.t1[k],
                                               along_x=axis == 0, m=self.sub_across,
                                               uniform_along=0 if exact else 8, per_face=True)))
        set_(self, "quadratures", tuple(q))
        set_(self, "cell_samples", _cell_samples(self.geometry, mesh, self.sub_cell))

    @property
    def local(self):
        return self

    @property
    def disk_pattern(self):
        """A smooth disk (bit-patterned media are not on the local mesh)."""
        return None

    @property
    def lambda_scale(self) -> float:
        """6 mu L / (p_a h_ref^2) (s/m)."""
        return 6.0 * self.viscosity_pa_s * self.mesh.length_m / (self.ambient_pa * self.h_ref_m**2)

    # --- the pieces the equation-level functions hand over ---
    def coefficients(self, fh_m, pitch_rad, roll_rad, derivatives=False) -> FaceCoefficients:
        """Face coefficients F, G, kd (and d/d theta) of every extended face, as
        :func:`.face_coefficients.face_coefficients` forms them on the tensor grid."""
        ef, L = self.faces, self.mesh.length_m
        g3, hc, dg3, dhc = self.face_integrals(fh_m, pitch_rad, roll_rad, derivatives)
        across = (ef.t1 - ef.t0) / L
        dS = (ef.s_b - ef.s_a) / L
        lam = self.lambda_scale * self.u_face_m_s * across
        kq = 0.5 * SQRT_PI * self.h_ref_m / self.mean_free_path_m
        conv = ef.part != PART_DIFFUSION
        diff = ef.part != PART_CONVECTION
        F, G = np.where(conv, lam * hc, 0.0), np.where(diff, g3 * across, NO_CONDUCTANCE)
        kd = kq * np.cbrt(g3 * dS)
        dtheta = None
        if derivatives:
            dtheta = (np.where(conv, lam[None] * dhc, 0.0), np.where(diff, dg3 * across[None], 0.0),
                      (kd / 3.0)[None] * dg3 / g3[None])
        if self.cut is not None:
            F, G, kd, dtheta = self._with_cut_faces((fh_m, pitch_rad, roll_rad), F, G, kd, dtheta)
        return FaceCoefficients(F, G, kd, np.zeros(0), None, dtheta)

    def _with_cut_faces(self, theta, F, G, kd, dtheta):
        """F, G, kd (and their d/d theta) with the cut faces' fluxes (:mod:`.cut_faces`):
        c1 and F in place of the strip's G and F, the cross faces' G = max(+-c2, 0) and
        the cut face's kd."""
        cut, (pos, neg) = self.cut, self.cross_faces
        mesh = self.mesh
        (c1, c2, Fc), d = cut_face_coefficients(cut, mesh.length_m, mesh.width_m, self.h_ref_m, self.lambda_scale,
                                                theta, derivatives=dtheta is not None)
        # a face whose local solution has no positive conductance at this attitude (never
        # seen on the femto; a guard against an ill-posed stencil) keeps its strip flux
        ok = np.isfinite(c1) & (c1 > 0) & np.isfinite(c2) & np.isfinite(Fc)
        c2 = np.where(ok, c2, 0.0)
        f = cut.face[ok]
        F, G, kd = F.copy(), G.copy(), kd.copy()
        F[f], G[f] = Fc[ok], c1[ok]
        G[pos] = np.maximum(c2, NO_CONDUCTANCE)
        G[neg] = np.maximum(-c2, NO_CONDUCTANCE)
        kd[pos] = kd[neg] = kd[cut.face]
        if dtheta is None:
            return F, G, kd, None
        dF, dG, dkd = (x.copy() for x in dtheta)
        dc1, dc2, dFc = d
        dF[:, f], dG[:, f] = dFc[:, ok], dc1[:, ok]
        dG[:, pos] = np.where(c2 > 0, dc2, 0.0)
        dG[:, neg] = np.where(c2 < 0, -dc2, 0.0)
        dkd[:, pos] = dkd[:, neg] = dkd[:, cut.face]
        return F, G, kd, (dF, dG, dkd)

    def face_integrals(self, fh_m, pitch_rad, roll_rad, derivatives=False):
        """(g3, hc, dg3, dhc) of every extended face: the strip integrals <1/I3> and <I2/I3> of
        :class:`.face_integrals.FaceQuadrature` (dimensionless, each (nf,); with
        ``derivatives`` their d/d(fh, pitch, roll), each (3, nf), else None). The last
        attitude's are kept: the loads at an attitude follow its Reynolds solve."""
        key = (float(fh_m), float(pitch_rad), float(roll_rad), bool(derivatives))
        memo = self.memo.get("face_integrals")
        if memo is not None and (memo[0] == key or (not derivatives and memo[0][:3] == key[:3])):
            return memo[1]
        ef, L = self.faces, self.mesh.length_m
        nf = ef.a.size
        g3, hc = np.empty(nf), np.empty(nf)
        dg3, dhc = (np.empty((3, nf)), np.empty((3, nf))) if derivatives else (None, None)
        for k, q in self.quadratures:
            if not k.size:
                continue
            out = q.integrals(fh_m, pitch_rad, roll_rad, L, self.mesh.width_m, self.h_ref_m, derivatives)
            g3[k], hc[k] = out[0], out[1]
            if derivatives:
                dg3[:, k], dhc[:, k] = out[2], out[3]
        self.memo["face_integrals"] = (key, (g3, hc, dg3, dhc))
        return g3, hc, dg3, dhc

    def poiseuille_force(self, P, theta):
        """The pressure-driven (Poiseuille) part of the ABS shear force, (Fx, Fy) in N:
        -(1/2) int h grad p dA, summed over the node-to-node segments of the faces that tile
        the slider (``faces.tiles``). On a segment the pressure-driven flux is constant, so
        dp/ds ~ h^-3 and int h dp/ds ds = (p_b - p_a) int h^-2 ds / int h^-3 ds = (p_b - p_a)
        h_ref hc, the face's own strip integrals: at a step onto a deep recess the pressure
        drop sits on the thin-film side, which a cell-centre gap times a Green-Gauss
        gradient (the pressure at the face taken as the mean of the two cells) does not see
        (femto, 256 x 256 cells at a fixed attitude: +0.018 mN from cell gradients, -0.038 mN
        here and on the tensor grid's converged family, README)."""
        _g3, hc, _d, _dh = self.face_integrals(*theta)
        w = self._poiseuille_weights(P)
        return float(w[0] @ hc), float(w[1] @ hc)

    def poiseuille_force_derivative(self, P, theta) -> np.ndarray:
        """(2, 3) d(Fx, Fy)/d(fh, pitch, roll) of :meth:`poiseuille_force` at fixed P, from
        the strip integrals' exact attitude derivatives."""
        _g3, _hc, _dg3, dhc = self.face_integrals(*theta, derivatives=True)
        w = self._poiseuille_weights(P)
        return np.stack([dhc @ w[0], dhc @ w[1]])

    def poiseuille_pressure_derivative(self, theta) -> np.ndarray:
        """(2, n_u) d(Fx, Fy)/dP of :meth:`poiseuille_force` (linear in P: the weights'
        pressure differences carried back through the extended values, ``faces.T``)."""
        ef = self.faces
        _g3, hc, _d, _dh = self.face_integrals(*theta)
        c = np.where(ef.tiles, (ef.t1 - ef.t0) * hc, 0.0) * (-0.5 * self.ambient_pa * self.h_ref_m)
        out = []
        for axis in (0, 1):
            v = np.where(ef.axis == axis, c, 0.0)
            on_ext = np.bincount(ef.b, v, ef.n_ext) - np.bincount(ef.a, v, ef.n_ext)
            out.append(ef.T.T @ on_ext)
        return np.stack(out)

    def _poiseuille_weights(self, P):
        """(2, nf): -(1/2) p_a h_ref (P_b - P_a) times the extent across, per tiling x face
        (row 0) and y face (row 1): the Poiseuille force is these dotted with hc."""
        ef = self.faces
        Pe = ef.T @ P
        w = np.where(ef.tiles, (Pe[ef.b] - Pe[ef.a]) * (ef.t1 - ef.t0), 0.0) * (-0.5 * self.ambient_pa * self.h_ref_m)
        return np.stack([np.where(ef.axis == 0, w, 0.0), np.where(ef.axis == 1, w, 0.0)])

    def residual_and_jacobian(self, coeffs, P, storage=None, jacobian=True):
        """R(P) (n_u,) and its Jacobian (CSC) on the unknowns (steady only)."""
        if storage is not None:
            raise ValueError("local mesh: steady problems only (no storage term)")
        pat = self.ext.pattern
        # interface values are combinations of cell values: keep them > 0 on wild iterates
        # (a line search's trial; at a solution the floor is never active)
        P_ext = np.maximum(self.faces.T @ P, P_FLOOR)
        R_ext, data = residual_and_jacobian(self.ext, coeffs, P_ext, jacobian=jacobian)
        R = pat.rows(R_ext)
        return R, (pat.reduced(data) if jacobian else None)

    def theta_derivative(self, coeffs, P):
        """dR/d(fh, pitch, roll) (n_u, 3) at fixed P."""
        d = residual_theta_derivative(self.ext, coeffs, self.faces.T @ P)
        if d is None:
            return None
        pat = self.ext.pattern
        return np.stack([pat.rows(d[:, k]) for k in range(3)], axis=1)

    def cell_gap_m(self, fh_m, pitch_rad, roll_rad):
        """(nc,) gap at the cell centres (m)."""
        xc, yc, rc, *_ = self.cell_samples
        return _plane(self.mesh, xc, yc, fh_m, pitch_rad, roll_rad) + rc

    def sub_gap_m(self, fh_m, pitch_rad, roll_rad):
        """(nc, k^2) gap at the cells' sub-points (m)."""
        _xc, _yc, _rc, xs, ys, rs = self.cell_samples
        return _plane(self.mesh, xs, ys, fh_m, pitch_rad, roll_rad) + rs

    def min_gap(self, theta):
        """Smallest gap over the cell centres and sub-points, and its (x, y) (m)."""
        xc, yc, _rc, xs, ys, _rs = self.cell_samples
        hc, hs = self.cell_gap_m(*theta), self.sub_gap_m(*theta)
        kc, ks = int(np.argmin(hc)), int(np.argmin(hs))
        if hc[kc] <= hs.flat[ks]:
            return float(hc[kc]), (float(xc[kc]), float(yc[kc]))
        return float(hs.flat[ks]), (float(xs.flat[ks]), float(ys.flat[ks]))

    def cell_gradient(self, P):
        """Green-Gauss gradient (dP/dx, dP/dy) per cell, each (nc,) (per m), from the face
        values (mean of the two ends; exact for a linear field)."""
        ef, mesh = self.faces, self.mesh
        Pe = ef.T @ P
        pf = 0.5 * (Pe[ef.a] + Pe[ef.b])
        length = ef.t1 - ef.t0
        cell_of = np.full(ef.n_ext, -1)
        cell_of[:mesh.n] = np.arange(mesh.n)
        vo = ef.owner.copy()
        vo[vo >= mesh.n] = -1
        cell_of[mesh.n:] = vo[mesh.n:]
        out = np.zeros((2, mesh.n))
        for node, sign in ((ef.a, 1.0), (ef.b, -1.0)):   # the face is on a's high side
            c = cell_of[node]
            ok = (c >= 0) & (ef.part != PART_CONVECTION)    # each sub-face once
            if self.cross_faces is not None:   # no face of the mesh
                ok[np.concatenate(self.cross_faces)] = False
            for axis in (0, 1):
                m = ok & (ef.axis == axis)
                np.add.at(out[axis], c[m], sign * pf[m] * length[m])
        area = mesh.area_m2()
        return out[0] / area, out[1] / area


def _plane(mesh, x, y, fh_m, pitch_rad, roll_rad):
    return fh_m + pitch_rad * (mesh.length_m - x) - roll_rad * (y - 0.5 * mesh.width_m)


def _cell_samples(geometry, mesh: LocalMesh, k: int):
    """Recess at the cell centres and at k x k sub-points per cell (sampled once)."""
    xc, yc = mesh.centres_m()
    x0, x1, y0, y1 = mesh.bounds_m()
    t = (np.arange(k) + 0.5) / k
    xs = (x0[:, None, None] + (x1 - x0)[:, None, None] * t[None, None, :]) + 0 * t[None, :, None]
    ys = (y0[:, None, None] + (y1 - y0)[:, None, None] * t[None, :, None]) + 0 * t[None, None, :]
    xs, ys = xs.reshape(mesh.n, k * k), ys.reshape(mesh.n, k * k)

    def rec(x, y):
        r = np.asarray(geometry.recess_m(x.ravel(), y.ravel()), float).reshape(x.shape)
        if not np.all(np.isfinite(r)):
            raise ValueError("geometry.recess_m: returned non-finite values")
        return r

    return xc, yc, rec(xc, yc), xs, ys, rec(xs, ys)


__all__ = ["LocalSetup", "ExtendedFaces", "extended_faces", "INTERFACES", "TOUCHING"]
