"""Exact face integrals of the gap (hdd_sim_ros.core.airbearing.reynolds.face_integrals).

Reference values are independent: the pad length along each strip of a triangle rail is
derived by hand from the triangle's hypotenuse, and the across integral is done by
adaptive quadrature (scipy.integrate.quad with the kinks as break points); for a plane
gap the along integral is the closed form int (a + b s)^-3 ds. Tolerances: the method is
exact for a piecewise-constant or linear gap, so 1e-8 relative (quad accuracy).
"""
import numpy as np
import pytest
from scipy.integrate import quad

from hdd_sim_ros.core.airbearing.design.geometry import Rail, SliderGeometry
from hdd_sim_ros.core.airbearing.reynolds.grid import Grid, sample_gap

L = W = 1e-3
HREF = 10e-9
DEPTH = 1e-6           # cavity around the pad: H = 101 there, 1 on the pad (fh = h_ref)
N = 9
X0, Y0, X1, Y1 = 0.2e-3, 0.25e-3, 0.8e-3, 0.7e-3   # triangle (X0,Y0), (X1,Y0), (X0,Y1)


def triangle_case(shift):
    v = ((X0 + shift, Y0), (X1 + shift, Y0), (X0 + shift, Y1))
    geo = SliderGeometry(L, W, 3e-4, rails=(Rail("tri", v, depth_m=0.0),), base_recess_m=DEPTH)
    x = np.linspace(0, L, N)
    return geo, Grid(x, x.copy(), L, W)


def pad_length(t, lo, hi, s0, s1, t0, t1):
    """Length of [lo, hi] inside the triangle along a line at across-coordinate t
    (pad along s from s0 to s0 + (s1 - s0)(1 - (t - t0)/(t1 - t0)) for t0 <= t <= t1)."""
    if not t0 <= t <= t1:
        return 0.0
    end = s0 + (s1 - s0) * (1 - (t - t0) / (t1 - t0))
    return max(0.0, min(hi, end) - max(lo, s0))


def reference(lo, hi, clo, chi, s0, s1, t0, t1):
    """(g3, hc) of one face by hand: H = 1 on the pad, 1 + DEPTH/HREF off it."""
    hc_ = 1 + DEPTH / HREF
    ds = hi - lo

    def I(t, n):
        lp = pad_length(t, lo, hi, s0, s1, t0, t1)
        return (lp + (ds - lp) * hc_**-n) / L

    # kinks: the triangle's t-range and where the hypotenuse meets s = lo, hi
    pts = [t0, t1] + [t0 + (t1 - t0) * (1 - (s - s0) / (s1 - s0)) for s in (lo, hi)]
    pts = [p for p in pts if clo < p < chi]
    kw = dict(points=pts or None, limit=400, epsabs=0, epsrel=1e-12)
    g3 = quad(lambda t: 1 / I(t, 3), clo, chi, **kw)[0] / (chi - clo)
    hc = quad(lambda t: I(t, 2) / I(t, 3), clo, chi, **kw)[0] / (chi - clo)
    return g3, hc


@pytest.mark.parametrize("frac", [0.0, 0.13, 0.5, 0.77])
def test_triangle_face_integrals_are_exact_wherever_the_edge_falls(frac):
    shift = frac * L / (N - 1)
    geo, g = triangle_case(shift)
    s = sample_gap(geo, g)
    g3x, hcx, g3y, hcy = s.face_integrals(HREF, 0.0, 0.0, HREF)
    ys, yn = g.cv_bounds_y()
    xw, xe = g.cv_bounds_x()
    x0, x1 = X0 + shift, X1 + shift
    for j in range(g.ny):
        for i in range(g.nx - 1):
            ref = reference(g.x_m[i], g.x_m[i + 1], ys[j], yn[j], x0, x1, Y0, Y1)
            np.testing.assert_allclose((g3x[j, i], hcx[j, i]), ref, rtol=1e-8)
    for j in range(g.ny - 1):
        for i in range(g.nx):
            ref = reference(g.y_m[j], g.y_m[j + 1], xw[i], xe[i], Y0, Y1, x0, x1)
            np.testing.assert_allclose((g3y[j, i], hcy[j, i]), ref, rtol=1e-8)


def test_plane_gap_matches_the_closed_form_along_each_face():
    """Flat slider, gap h = fh + pitch (L - x): int h^-3 dx = [h^-2 / (2 pitch)] between
    the nodes (closed form), uniform across, so g3 = 1 / that and hc = int h^-2 / int h^-3."""
    geo = SliderGeometry(L, W, 3e-4)
    x = np.linspace(0, L, N)
    g = Grid(x, x.copy(), L, W)
    fh, pitch = 10e-9, 50e-6
    g3x, hcx, _, _ = sample_gap(geo, g).face_integrals(fh, pitch, 0.0, HREF)
    ha = (fh + pitch * (L - x[:-1])) / HREF
    hb = (fh + pitch * (L - x[1:])) / HREF
    k = pitch * L / HREF                     # -dH/dX
    I3 = (hb**-2 - ha**-2) / (2 * k)
    I2 = (1 / hb - 1 / ha) / k
    np.testing.assert_allclose(g3x, np.broadcast_to(1 / I3, g3x.shape), rtol=1e-10)
    np.testing.assert_allclose(hcx, np.broadcast_to(I2 / I3, hcx.shape), rtol=1e-10)


@pytest.mark.parametrize("shift", [0.0, 0.013e-3])
def test_exact_face_derivatives_match_central_differences(shift):
    """d(g3, hc)/d(fh, pitch, roll) of the exact path (forward-mode through the closed
    forms) against central differences of the integrals themselves: the gap is linear
    in the attitude, so the only error is the difference quotient's (step 1e-4 of the
    scale: ~1e-8 relative)."""
    geo, g = triangle_case(shift)
    s = sample_gap(geo, g)
    th = np.array([HREF, 3e-6, -2e-6])
    out = s.face_integrals(*th, HREF, derivatives=True)
    np.testing.assert_array_equal(out[0], s.face_integrals(*th, HREF)[0])
    for k, h in enumerate((1e-4 * HREF, 1e-4 * HREF / L, 1e-4 * HREF / W)):
        tp, tm = th.copy(), th.copy()
        tp[k] += h
        tm[k] -= h
        fp, fm = s.face_integrals(*tp, HREF), s.face_integrals(*tm, HREF)
        for q, dq in zip(range(4), out[4:]):
            fd = (fp[q] - fm[q]) / (2 * h)
            np.testing.assert_allclose(dq[k], fd, rtol=1e-6, atol=1e-6 * np.abs(fd).max())


def test_reynolds_face_coefficients_take_the_exact_path_for_rail_geometries():
    """face_coefficients: exact integrals when the geometry has rails ("auto"), the
    sub-point samples when asked (Grid.faces = "sampled"); both describe the same faces,
    so they agree to the staircase error of the samples (a few %, not exactly)."""
    from hdd_sim_ros.core.airbearing.design.conditions import OperatingConditions
    from hdd_sim_ros.core.airbearing.steady.attitude import build_setup
    from hdd_sim_ros.core.airbearing.reynolds.face_coefficients import face_coefficients, uses_exact_faces
    geo, g = triangle_case(0.0)
    cond = OperatingConditions(rpm=7200, radius_m=20e-3, preload_n=0.01)
    st = build_setup(geo, cond, g, HREF)
    assert uses_exact_faces(st.sampling)
    g3x, hcx, g3y, hcy = st.sampling.face_integrals(HREF, 0.0, 0.0, HREF)
    ys, yn = g.cv_bounds_y()
    c = face_coefficients(st, HREF, 0.0, 0.0)
    nfx = g3x.size
    np.testing.assert_allclose(c.G[:nfx], (g3x * ((yn - ys) / L)[:, None]).ravel(), rtol=1e-12)
    gs = Grid(g.x_m, g.y_m, L, W, faces="sampled")
    ss = build_setup(geo, cond, gs, HREF)
    assert not uses_exact_faces(ss.sampling)
    cs = face_coefficients(ss, HREF, 0.0, 0.0)
    assert not np.allclose(cs.G, c.G, rtol=1e-6)
    np.testing.assert_allclose(cs.G.sum(), c.G.sum(), rtol=0.1)


@pytest.mark.parametrize("along_x", [True, False])
def test_pieces_tile_every_line_and_pairs_cover_every_face(along_x):
    """Structure of the (vectorised) build: on every line the pieces are in order, abut
    and span the node-to-node segment [a, b]; the line pairs of a face cover its CV
    extent (fractions sum to 1). Two crossing rails (an angled one) on a graded grid."""
    from hdd_sim_ros.core.airbearing.reynolds.face_integrals import build_face_quadrature
    rails = (Rail("tri", ((X0, Y0), (X1, Y0), (X0, Y1)), depth_m=0.0),
             Rail("quad", ((0.5e-3, 0.1e-3), (0.9e-3, 0.3e-3), (0.7e-3, 0.9e-3), (0.45e-3, 0.5e-3)),
                  depth_m=0.5e-6))
    geo = SliderGeometry(L, W, 3e-4, rails=rails, base_recess_m=DEPTH)
    s = np.r_[0.0, np.cumsum(np.linspace(1.0, 2.0, 14))]
    s = s / s[-1] * L
    mid = 0.5 * (s[1:] + s[:-1])
    lo, hi = np.r_[0.0, mid], np.r_[mid, L]
    q = build_face_quadrature(geo, s[:-1], s[1:], lo, hi, along_x=along_x, m=2)
    sa, sb = (q.xa, q.xb) if along_x else (q.ya, q.yb)
    assert np.all(np.diff(q.line) >= 0) and np.all(q.ln > 0)
    same = q.line[1:] == q.line[:-1]
    np.testing.assert_array_equal(sb[:-1][same], sa[1:][same])     # abutting, in order
    first = np.r_[True, ~same]
    last = np.r_[~same, True]
    seg = np.searchsorted(s, sa[first], side="right") - 1           # segment of each line
    np.testing.assert_array_equal(sa[first], s[seg])
    np.testing.assert_array_equal(sb[last], s[seg + 1])
    assert np.unique(q.line).size == q.n_lines                      # every line has pieces
    np.testing.assert_allclose(np.bincount(q.face, q.frac, int(np.prod(q.shape))), 1.0, rtol=1e-12)


def test_uniform_pieces_without_rail_information():
    """A geometry without rails/edges: ``uniform_along`` equal pieces on every line."""
    from hdd_sim_ros.core.airbearing.reynolds.face_integrals import build_face_quadrature

    class Plain:
        length_m, width_m = L, W

        def recess_m(self, x, y):
            return 1e-7 * np.asarray(x) / L + 0.0 * np.asarray(y)

    s = np.linspace(0, L, 7)
    q = build_face_quadrature(Plain(), s[:-1], s[1:], s[:-1], s[1:], along_x=True, m=2,
                              uniform_along=4)
    assert np.all(np.bincount(q.line) == 4)
    np.testing.assert_allclose(q.ln, (s[1] - s[0]) / 4, rtol=1e-9)
    np.testing.assert_allclose(q.ra, 1e-7 * q.xa / L, rtol=1e-6, atol=1e-20)


def _clip_hits_box(seg, box):
    """Whether segment (s1, t1, s2, t2) meets the closed box (s0, s1, t0, t1): Liang-Barsky."""
    (a, b, c, d), (bs0, bs1, bt0, bt1) = seg, box
    u0, u1 = 0.0, 1.0
    for p, q in ((-(c - a), a - bs0), (c - a, bs1 - a), (-(d - b), b - bt0), (d - b, bt1 - b)):
        if p == 0:
            if q < 0:
                return False
            continue
        r = q / p
        if p < 0:
            u0 = max(u0, r)
        else:
            u1 = min(u1, r)
    return u0 <= u1


def test_the_binned_edge_face_pairs_hold_every_edge_that_meets_a_face():
    """The candidate (edge, face) pairs of the exact quadrature's build (found by bins instead of
    an edges x faces comparison) must include every pair whose segment meets the face's box
    (closed; Liang-Barsky clipping as the independent check), for faces of mixed sizes as on
    the local mesh and edges of every direction, on a box edge or far longer than a face."""
    from hdd_sim_ros.core.airbearing.reynolds.face_integrals import _box_pairs, _edge_slab_pairs
    rng = np.random.default_rng(7)
    size = rng.choice([1.0, 0.5, 0.25], 400)
    A, T0 = rng.uniform(0, 8, 400), rng.uniform(0, 8, 400)
    B, T1 = A + size, T0 + size * rng.uniform(0.5, 1.0, 400)
    seg = np.r_[rng.uniform(0, 9, (60, 4)),
                np.c_[A[:10], T0[:10], A[:10], T0[:10] + 3.0],     # vertical, on face edges
                [[0.0, 4.0, 9.0, 4.0], [0.0, 0.0, 9.0, 9.0]]]      # long horizontal, diagonal
    e, i = _edge_slab_pairs(seg, A, B, T0, T1, 1e-9)
    got = set(zip(e.tolist(), i.tolist()))
    want = {(k, j) for k in range(len(seg)) for j in range(A.size)
            if _clip_hits_box(seg[k], (A[j], B[j], T0[j], T1[j]))}
    assert want <= got
    assert len(got) < 0.25 * len(seg) * A.size          # a narrow superset, not all pairs
    p, j = _box_pairs(seg[:, 0], seg[:, 0], seg[:, 1], seg[:, 1], A, B, T0, T1, 1e-9)   # points
    inside = {(k, m) for k in range(len(seg)) for m in range(A.size)
              if A[m] <= seg[k, 0] <= B[m] and T0[m] <= seg[k, 1] <= T1[m]}
    assert inside <= set(zip(p.tolist(), j.tolist()))
