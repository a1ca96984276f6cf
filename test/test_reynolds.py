"""Generalized Reynolds equation: CVM power-law discretisation and Newton solve.

Every expected number comes from a closed form (Hamrock, Fundamentals of Fluid Film
Lubrication, 2nd ed. 2004, ch. 8: fixed-incline and parallel-step sliders), an
independent 1-D solution (scipy solve_bvp, test/_reynolds_1d_reference.py) or the
infinite-bearing-number asymptote (p h = const, Gross, Fluid Film Lubrication 1980).
"""
import math

import numpy as np
import pytest
from scipy.integrate import quad

from _reynolds_1d_reference import plane_slider_1d
from hdd_sim_ros.core.airbearing.reynolds.grid import make_grid, sample_gap
from hdd_sim_ros.core.airbearing.reynolds.equation import (ReynoldsSetup, face_coefficients,
                                                  residual_and_jacobian, solve_reynolds)

L_M, W_M = 1e-3, 1e-3
MU, PA, H0 = 1.8e-5, 1e5, 1e-6


class Recess:
    """Analytic test geometry: recess r(x, y) from a function (no edge information)."""

    length_m, width_m, thickness_m = L_M, W_M, 3e-4

    def __init__(self, fn):
        self.fn = fn

    def recess_m(self, x, y):
        return self.fn(np.asarray(x, float), np.asarray(y, float))


FLAT = Recess(lambda x, y: np.zeros_like(x))


def setup_1d(geo, nx, bearing_number, compressible=True, slip="continuum", h_ref=H0):
    g = make_grid(geo, nx, 1)
    U = bearing_number * PA * h_ref**2 / (6 * MU * L_M)
    st = ReynoldsSetup(sample_gap(geo, g), np.full((1, nx - 1), U), np.zeros((0, nx)),
                       PA, 68e-9, MU, slip, h_ref, compressible)
    return st, g, U


def load_1d(st, g, fh, pitch):
    sol = solve_reynolds(st, face_coefficients(st, fh, pitch, 0.0))
    assert sol.converged
    w = (g.cv_area_m2().ravel() / (L_M * W_M))
    load = np.sum((sol.P - 1) * w)
    return load, np.sum((sol.P - 1) * w * g.x_m / L_M) / load, sol


def hamrock_incline(U, a):
    """Fixed-incline slider, inlet/outlet gap ratio a = h1/h0 (Hamrock ch. 8):
    W' = 6 mu U l^2 / (h0^2 (a-1)^2) [ln a - 2 (a-1)/(a+1)] and the closed-form pressure
    p(h) = 6 mu U l/(h1-h0) [1/h - h*/(2h^2) - 1/h1 + h*/(2 h1^2)], h* = 2 h0 h1/(h0+h1)."""
    h1 = a * H0
    W = 6 * MU * U * L_M**2 / (H0**2 * (a - 1) ** 2) * (math.log(a) - 2 * (a - 1) / (a + 1))
    hs = 2 * H0 * h1 / (H0 + h1)

    def p(x):
        h = h1 - (h1 - H0) * x / L_M
        return 6 * MU * U * L_M / (h1 - H0) * (1 / h - hs / (2 * h * h) - 1 / h1 + hs / (2 * h1 * h1))

    xcp = quad(lambda x: x * p(x), 0, L_M)[0] / quad(p, 0, L_M)[0]
    return W, xcp, quad(p, 0, L_M)[0]


@pytest.mark.parametrize("a", [1.5, 2.0, 3.0], ids=lambda a: f"h1/h0={a}")
def test_incompressible_inclined_slider_load_and_centre_of_pressure(a):
    """Incompressible plane inclined slider vs Hamrock's closed form: load per unit width
    and centre of pressure within 0.5 % (nx = 201, 1-D mode ny = 1)."""
    st, g, U = setup_1d(FLAT, 201, 1.0, compressible=False)
    load, xcp, _ = load_1d(st, g, H0, (a - 1) * H0 / L_M)
    W_exact, xcp_exact, W_quad = hamrock_incline(U, a)
    assert W_quad == pytest.approx(W_exact, rel=1e-9)  # the two closed forms agree
    assert load * PA * L_M == pytest.approx(W_exact, rel=5e-3)
    assert xcp * L_M == pytest.approx(xcp_exact, rel=5e-3)


@pytest.mark.parametrize("bearing_number", [1.0, 10.0, 100.0], ids=lambda v: f"lambda={v:g}")
def test_compressible_plane_slider_matches_independent_bvp(bearing_number):
    """Compressible continuum plane slider (h1/h0 = 2) vs the solve_bvp reference: load and
    centre of pressure within 0.5 % (nx = 201)."""
    w_ref, xcp_ref, _ = plane_slider_1d(bearing_number, 2.0)
    st, g, _ = setup_1d(FLAT, 201, bearing_number)
    load, xcp, _ = load_1d(st, g, H0, H0 / L_M)
    assert load == pytest.approx(w_ref, rel=5e-3)
    assert xcp == pytest.approx(xcp_ref, rel=5e-3)


def test_high_bearing_number_approaches_constant_mass_content():
    """As Lambda -> inf, P H -> H_inlet away from the trailing edge (p = p_a h_le/h), so the
    load of the h1/h0 = 2 plane slider tends to int (a/H - 1) dX = 2 ln 2 - 1 and the
    mid-chord pressure to P = 2/1.5. The load error falls monotonically for Lambda = 1e2,
    1e3, 1e4 (the trailing-edge boundary layer ~1/Lambda shrinks) and is below 1 % at 1e4;
    the mid-chord pressure is within 0.1 % for all three (nx = 401)."""
    load_inf = 2 * math.log(2) - 1
    errs = []
    for lam in (1e2, 1e3, 1e4):
        st, g, _ = setup_1d(FLAT, 401, lam)
        load, _, sol = load_1d(st, g, H0, H0 / L_M)
        errs.append(abs(load / load_inf - 1))
        assert sol.P[200] == pytest.approx(2 / 1.5, rel=1e-3)
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] < 1e-2


@pytest.mark.parametrize("frac", [0.0, 0.2, 0.4, 0.5, 0.7, 0.9])
def test_step_inside_a_cell_keeps_the_parallel_step_load(frac):
    """Rayleigh parallel-step slider (Hamrock ch. 8): p_max = 6 mu U (h1-h0) l1 l2 /
    (h1^3 l2 + h0^3 l1), W' = p_max l / 2. With the step at any fraction of a coarse cell
    (nx = 41, grid not aligned with the step) the incompressible load is within 0.2 %."""
    dx = L_M / 40
    xs = 0.6 * L_M + frac * dx
    geo = Recess(lambda x, y: np.where(x < xs, 0.7e-6, 0.0))
    st, g, U = setup_1d(geo, 41, 1.0, compressible=False)
    load, _, _ = load_1d(st, g, H0, 0.0)
    h1, l1, l2 = H0 + 0.7e-6, xs, L_M - xs
    W_exact = 6 * MU * U * (h1 - H0) * l1 * l2 / (h1**3 * l2 + H0**3 * l1) * L_M / 2
    assert load * PA * L_M == pytest.approx(W_exact, rel=2e-3)


def test_compressible_step_load_is_insensitive_to_step_position_in_cell():
    """Compressible step slider (Lambda = 30): moving the step through one coarse cell
    (nx = 41) changes the load like the fine-grid solution does (nx = 801): every coarse
    load within 0.3 % of the fine one."""
    for frac in (0.1, 0.35, 0.6, 0.85):
        xs = 0.6 * L_M + frac * L_M / 40
        geo = Recess(lambda x, y, xs=xs: np.where(x < xs, 0.7e-6, 0.0))
        coarse = load_1d(*setup_1d(geo, 41, 30.0)[:2], H0, 0.0)[0]
        fine = load_1d(*setup_1d(geo, 801, 30.0)[:2], H0, 0.0)[0]
        assert coarse == pytest.approx(fine, rel=3e-3)


@pytest.mark.parametrize("slip", ["continuum", "first_order", "fukui_kaneko"])
def test_newton_jacobian_equals_dense_finite_difference(slip):
    """The assembled sparse Jacobian equals a dense central-difference Jacobian of the
    residual (rel. 1e-6 of its largest entry), on a 2-D grid with both velocity
    components and a random pressure field (seeded)."""
    geo = Recess(lambda x, y: np.where((x > 3e-4) & (y > 4e-4), 2e-7, 0.0))
    g = make_grid(geo, 9, 7)
    rng = np.random.default_rng(7)
    st = ReynoldsSetup(sample_gap(geo, g), 20 + rng.random((7, 8)), rng.random((6, 9)) - 0.5,
                       PA, 68e-9, MU, slip, 10e-9)
    c = face_coefficients(st, 10e-9, 50e-6, 2e-6)
    P = 0.5 + 2 * rng.random(63)
    _, J = residual_and_jacobian(st, c, P)
    Jd = np.empty((63, 63))
    for k in range(63):
        e = np.zeros(63)
        e[k] = 1e-6
        Jd[:, k] = (residual_and_jacobian(st, c, P + e, jacobian=False)[0]
                    - residual_and_jacobian(st, c, P - e, jacobian=False)[0]) / 2e-6
    assert np.max(np.abs(J.toarray() - Jd)) < 1e-6 * np.max(np.abs(Jd))


def test_kept_fill_ordering_factors_the_same_pattern_to_round_off():
    """A second LU of one pattern takes the ordering kept from the first (no new
    minimum-degree pass) and solves like a fresh LU (1e-12 relative); a matrix of another
    pattern is factored afresh and its own ordering kept."""
    from hdd_sim_ros.core.airbearing.reynolds.equation import FillOrdering, factor_solve
    geo = Recess(lambda x, y: np.where((x > 3e-4) & (y > 4e-4), 2e-7, 0.0))
    rng = np.random.default_rng(3)

    def jacobian(nx, ny, scheme="tvd"):
        g = make_grid(geo, nx, ny)
        st = ReynoldsSetup(sample_gap(geo, g), 20 + rng.random((ny, nx - 1)), rng.random((ny - 1, nx)) - 0.5,
                           PA, 68e-9, MU, "fukui_kaneko", 10e-9, scheme=scheme)
        R, J = residual_and_jacobian(st, face_coefficients(st, 10e-9, 50e-6, 2e-6), 0.5 + 2 * rng.random(nx * ny))
        return st, R, J

    st, R, J = jacobian(17, 13)
    ordering = st.pattern.ordering
    assert isinstance(ordering, FillOrdering) and ordering.order(J) is None
    _lu, first = factor_solve(J, R, "MMD_AT_PLUS_A", ordering)
    q = ordering.order(J)
    assert q is not None and sorted(q) == list(range(J.shape[0]))
    R2, J2 = residual_and_jacobian(st, face_coefficients(st, 11e-9, 40e-6, 1e-6), 0.5 + 2 * rng.random(J.shape[0]))
    lu2, kept = factor_solve(J2, R2, "MMD_AT_PLUS_A", ordering)
    lu_fresh, fresh = factor_solve(J2, R2, "MMD_AT_PLUS_A")
    assert type(lu2).__name__ == "_PermutedLU"
    assert np.max(np.abs(kept - fresh)) <= 1e-12 * np.max(np.abs(fresh))
    B = rng.random((J.shape[0], 3))   # several right-hand sides, as the sensitivities
    X, X_fresh = lu2.solve(B), lu_fresh.solve(B)
    assert np.max(np.abs(X - X_fresh)) <= 1e-12 * np.max(np.abs(X_fresh))
    _st, R3, J3 = jacobian(15, 11)
    assert ordering.order(J3) is None
    _lu, other = factor_solve(J3, R3, "MMD_AT_PLUS_A", ordering)
    assert np.allclose(J3 @ other, -R3, atol=1e-10 * np.abs(R3).max())
    assert ordering.order(J3) is not None and ordering.order(J2) is None


def test_an_in_place_change_of_one_jacobian_cannot_reshape_the_next():
    """Every Jacobian of a pattern shares its index arrays (read-only): eliminate_zeros on
    one raises instead of changing the structure of all later ones, and the next Jacobian
    keeps the pattern's nonzero count. Tensor grid and local mesh alike."""
    from hdd_sim_ros.core.airbearing.reynolds.local_assembly import LocalSetup
    from hdd_sim_ros.core.airbearing.reynolds.local_mesh import refine, uniform_mesh
    geo = Recess(lambda x, y: np.where((x > 3e-4) & (y > 4e-4), 2e-7, 0.0))
    g = make_grid(geo, 9, 7)
    rng = np.random.default_rng(5)
    tensor = ReynoldsSetup(sample_gap(geo, g), 20 + rng.random((7, 8)), rng.random((6, 9)) - 0.5,
                           PA, 68e-9, MU, "fukui_kaneko", 10e-9, scheme="tvd")
    mesh = refine(uniform_mesh(L_M, W_M, 8, 8), rng.random(64) < 0.3)
    local = LocalSetup.build(geo, mesh, lambda x, y: (20.0 + 0 * x, 0 * x), ambient_pa=PA, mean_free_path_m=68e-9,
                             viscosity_pa_s=MU, h_ref_m=10e-9, scheme="tvd")
    for st in (tensor, local):
        c = face_coefficients(st, 10e-9, 50e-6, 2e-6)
        P = np.ones(st.pattern.n)
        _R, J = residual_and_jacobian(st, c, P)
        J.data[:5] = 0.0
        with pytest.raises(ValueError, match="read-only"):
            J.eliminate_zeros()
        _R, J2 = residual_and_jacobian(st, c, P)
        assert J2.nnz == J.nnz and np.array_equal(J2.indices, J.indices)


def _taper_flat_load(n):
    taper = Recess(lambda x, y: np.maximum(0.0, 5e-3 * (1.5e-4 - x)))
    g = make_grid(taper, n, n)
    U = 20.0
    st = ReynoldsSetup(sample_gap(taper, g), np.full((n, n - 1), U), np.zeros((n - 1, n)),
                       PA, 68.6e-9, MU, "fukui_kaneko", 50e-9)
    sol = solve_reynolds(st, face_coefficients(st, 50e-9, 100e-6, 0.0))
    assert sol.converged
    P = sol.P.reshape(n, n)
    assert np.all(P[0] == 1) and np.all(P[-1] == 1) and np.all(P[:, 0] == 1) and np.all(P[:, -1] == 1)
    return np.sum((P - 1) * PA * g.cv_area_m2())


@pytest.mark.slow
def test_taper_flat_load_converges_at_second_order():
    """2-D taper-flat slider (taper end at x = 0.15 L inside a cell): the load on grids
    33, 65, 129 converges; the observed order log2(d1/d2) of successive differences is
    between 1.5 and 2.5 (theory: 2 for the CVM once the cell Peclet number is small; the
    bearing number here is ~9e3, so coarser grids are still pre-asymptotic)."""
    loads = np.array([_taper_flat_load(n) for n in (33, 65, 129)])
    d = np.abs(np.diff(loads))
    order = math.log(d[0] / d[1], 2)
    assert 1.5 < order < 2.5, (loads, order)


def test_solver_rejects_touching_attitude_with_clear_message():
    """A gap <= 0 anywhere is a ValueError naming the attitude and the fix."""
    st, g, _ = setup_1d(FLAT, 11, 1.0)
    with pytest.raises(ValueError, match="raise fh"):
        face_coefficients(st, 1e-9, -1e-5, 0.0)
