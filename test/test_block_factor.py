"""The exact solvers of A0 + P B(t) P^T (hdd_sim_ros.core.integrate.block_factor) and their use in NewmarkSolver.

Every expected value is a dense "gold" computation: the full matrix A(t) assembled and
solved with numpy (dissertation eqs. 2.54-2.55), or the other varying method.
"""
import math

import numpy as np
import pytest
import scipy.sparse as sp

from hdd_sim_ros.core.integrate import newmark
from hdd_sim_ros.core.integrate.block_factor import VARYING_METHODS, LUFactor, auto_varying_method
from hdd_sim_ros.core.integrate.newmark import NewmarkParams, NewmarkSolver, TimeVaryingBlock
from hdd_sim_ros.units import ns_to_s


def rel_err(x, ref):
    return float(np.linalg.norm(np.asarray(x) - ref) / np.linalg.norm(ref))


def sparse_system(n, seed):
    """Chain of masses and springs with random long-range springs and a gyroscopic pair coupling.

    M SPD (lumped plus consistent-like neighbour terms), K SPD, C = Rayleigh + skew (gyroscopic),
    so A0 = M + gamma dt C + beta dt^2 K is unsymmetric with a positive definite symmetric part.
    """
    rng = np.random.default_rng(seed)
    mass = rng.uniform(0.5, 2.0, n)
    off = 0.1 * np.minimum(mass[:-1], mass[1:])
    M = sp.diags([off, mass, off], [-1, 0, 1])
    k = rng.uniform(1e6, 5e6, n + 1)
    K = sp.diags([-k[1:-1], k[:-1] + k[1:], -k[1:-1]], [-1, 0, 1]).tolil()
    for _ in range(n // 10):
        i, j = rng.choice(n, 2, replace=False)
        ks = rng.uniform(1e5, 1e6)
        K[i, i] += ks
        K[j, j] += ks
        K[i, j] -= ks
        K[j, i] -= ks
    K = sp.csr_matrix(K)
    G = sp.lil_matrix((n, n))
    for i in range(0, n - 1, 7):
        g = rng.uniform(0.1, 1.0)
        G[i, i + 1], G[i + 1, i] = g, -g
    C = sp.csr_matrix(1e-3 * M + 1e-6 * K + G)
    return M.tocsr(), C, K


def bearing_blocks(n):
    """Two overlapping time-varying blocks: a rotating 4x4 coupling and a singular rank-1 spring."""
    d1 = np.array([1, 3, n // 2 + 2, n // 2 + 3])
    d2 = np.array([3, n - 2])

    def rotating(t):
        th = 2 * np.pi * 50.0 * t
        R = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
        G = np.hstack([np.eye(2), -R])          # stationary minus rotated rotating side
        return 0.3 * G.T @ G, 2e6 * (1.0 + 0.2 * math.sin(th)) * G.T @ G

    def rank_one(t):
        e = np.array([[1.0, -1.0], [-1.0, 1.0]])
        return 0.05 * (1.0 + 0.5 * math.cos(2 * np.pi * 80.0 * t)) * e, 5e5 * (1.5 + math.sin(2 * np.pi * 80.0 * t)) * e

    blocks = [TimeVaryingBlock(d1, rotating), TimeVaryingBlock(d2, rank_one)]

    def full(C, K, t):
        Ct, Kt = C.toarray(), K.toarray()
        for blk in blocks:
            c, k = blk.coefficients(t)
            Ct[np.ix_(blk.dofs, blk.dofs)] += c
            Kt[np.ix_(blk.dofs, blk.dofs)] += k
        return Ct, Kt

    return blocks, full


def gold_step(M, Ct, Kt, u, v, a, dt, F, Q=None, g=None, f_imp=None, beta=0.25, gamma=0.5):
    """Dense Newmark step with the full A(t) (eqs. 2.51-2.55); impulsive load as in NewmarkSolver."""
    u_t = u + dt * v + (0.5 - beta) * dt * dt * a
    v_t = v + (1 - gamma) * dt * a
    A = M + gamma * dt * Ct + beta * dt * dt * Kt
    X = F - Ct @ v_t - Kt @ u_t
    if f_imp is not None:
        X = X + 2 * f_imp
    if Q is None:
        a_new = np.linalg.solve(A, X)
    else:
        c = Q.shape[0]
        big = np.block([[A, Q.T], [Q, np.zeros((c, c))]])
        sol = np.linalg.solve(big, np.concatenate([X, (g - Q @ u_t) / (beta * dt * dt)]))
        a_new = sol[:-c]
    u_new, v_new = u_t + beta * dt * dt * a_new, v_t + gamma * dt * a_new
    if f_imp is not None:
        a_new = a_new - 2 * np.linalg.solve(M, f_imp)
    return u_new, v_new, a_new


def _schedule(k):
    """Step kind and size of step k: plain, impulsive (every 5th), constrained (every 7th), dt switches."""
    dt_ns = 1000 if (k // 50) % 3 != 1 else 100    # the clock's dt -> dt/10 -> dt refinement
    kind = "constrained" if k % 7 == 3 else ("impulsive" if k % 5 == 1 else "plain")
    return kind, dt_ns


def _run(solver, M, C, K, full, n_steps, rng_seed, gold=False):
    n = M.shape[0]
    rng = np.random.default_rng(rng_seed)
    Q = np.zeros((1, n))
    Q[0, 0], Q[0, n - 1] = 1.0, -1.0
    u0, v0 = rng.normal(size=n) * 1e-6, rng.normal(size=n) * 1e-3
    F0 = rng.normal(size=n)
    state = solver.initial_state(u0, v0, F0)
    lams = []
    Md = M.toarray()
    if gold:
        C0, K0 = full(C, K, 0.0)
        u, v, a = u0.copy(), v0.copy(), np.linalg.solve(Md, F0 - C0 @ v0 - K0 @ u0)
    for k in range(n_steps):
        kind, dt_ns = _schedule(k)
        F = rng.normal(size=n)
        f = rng.normal(size=n) if kind == "impulsive" else None
        g = np.array([1e-7 * math.sin(k)])
        if kind == "constrained":
            state, lam = solver.step_constrained(state, dt_ns, F, Q, g)
            lams.append(lam[0])
        else:
            state = solver.step(state, dt_ns, F, F_impulsive=f)
        if gold:
            Ct, Kt = full(C, K, ns_to_s(state.t_ns))
            u, v, a = gold_step(Md, Ct, Kt, u, v, a, ns_to_s(dt_ns), F,
                                *((Q, g) if kind == "constrained" else (None, None)), f_imp=f)
    return state, np.array(lams), ((u, v, a) if gold else None)


@pytest.mark.slow
@pytest.mark.parametrize("n,sparse_path", [(12, False), (60, True)], ids=["dense_n12", "sparse_n60"])
def test_varying_methods_agree_with_each_other_and_the_dense_gold_over_500_steps(n, sparse_path, monkeypatch):
    if sparse_path:   # SuperLU factors, as for the full drive model (kept small: the gold solves are dense)
        monkeypatch.setattr(newmark, "_DENSE_LIMIT", 0)
    M, C, K = sparse_system(n, seed=n)
    blocks, full = bearing_blocks(n)
    results = {}
    for method in VARYING_METHODS:
        solver = NewmarkSolver(M, C, K, NewmarkParams(), varying=blocks, varying_method=method, cache_size=2)
        assert solver.varying_method == method and solver._dense is not sparse_path
        results[method] = _run(solver, M, C, K, full, 500, rng_seed=7, gold=(method == "woodbury"))
    (s_w, lam_w, gold), (s_b, lam_b, _) = results["woodbury"], results["block"]
    for x, y in ((s_b.u, s_w.u), (s_b.v, s_w.v), (s_b.a, s_w.a), (lam_b, lam_w)):
        assert rel_err(x, y) <= 1e-10
    for x, ref in zip((s_w.u, s_w.v, s_w.a), gold):
        assert rel_err(x, ref) <= 1e-10


@pytest.mark.parametrize("method", sorted(VARYING_METHODS))
@pytest.mark.parametrize("impulsive", [False, True], ids=["load_at_t_next", "impulsive"])
def test_compliance_predicts_the_step_response_with_time_varying_blocks(method, impulsive):
    # linearity of one step: u(F + P f)[dofs] - u(F)[dofs] = G f; dofs include a bearing DOF
    n = 240
    M, C, K = sparse_system(n, seed=3)
    blocks, _ = bearing_blocks(n)
    solver = NewmarkSolver(M, C, K, varying=blocks, varying_method=method)
    rng = np.random.default_rng(5)
    state = solver.initial_state(rng.normal(size=n) * 1e-6, rng.normal(size=n) * 1e-3, rng.normal(size=n))
    dofs, dt_ns = [3, 40, n // 2 + 2], 1000
    F, f = rng.normal(size=n), np.array([0.4, -1.1, 0.8])
    Pf = np.zeros(n)
    Pf[dofs] = f
    base = solver.step(state, dt_ns, F)
    G = solver.compliance(dt_ns, dofs, t_s=ns_to_s(state.t_ns + dt_ns), impulsive=impulsive)
    loaded = solver.step(state, dt_ns, F, F_impulsive=Pf) if impulsive else solver.step(state, dt_ns, F + Pf)
    assert rel_err(G @ f, loaded.u[dofs] - base.u[dofs]) <= 1e-9


@pytest.mark.parametrize("kind", ["dense", "sparse", "by_fill"])
def test_lu_factor_solves_like_dense_gold(kind):
    n = 240
    M, C, K = sparse_system(n, seed=11)
    A = sp.csc_matrix(M + 5e-7 * C + 2.5e-11 * K)
    lu = LUFactor(A, "A", dense={"dense": True, "sparse": False, "by_fill": None}[kind])
    assert lu.dense == (kind == "dense")          # a banded matrix has little fill
    B = np.random.default_rng(1).normal(size=(n, 3))
    ref = np.linalg.solve(A.toarray(), B)
    assert rel_err(lu.solve(B), ref) <= 1e-12
    assert rel_err(lu.solve(B[:, 0]), ref[:, 0]) <= 1e-12


def test_lu_factor_switches_to_dense_when_the_sparse_factors_fill_in():
    # a dense random matrix stored as sparse: the fill rule must pick LAPACK
    n = 260
    rng = np.random.default_rng(2)
    A = sp.csc_matrix(rng.normal(size=(n, n)) + n * np.eye(n))
    lu = LUFactor(A, "A")
    assert lu.dense
    x = rng.normal(size=n)
    assert rel_err(lu.solve(x), np.linalg.solve(A.toarray(), x)) <= 1e-12


def test_singular_constant_matrix_is_reported_by_name():
    A = sp.csc_matrix(np.diag([1.0, 0.0, 2.0] + [1.0] * 200))
    with pytest.raises(ValueError, match="my matrix"):
        LUFactor(A, "my matrix", dense=False)


@pytest.mark.parametrize("method", sorted(VARYING_METHODS))
def test_rows_equal_the_rows_of_the_full_solve(method):
    # rows() (used by compliance) against post() for rows inside and outside the bearing DOFs
    n = 60
    M, C, K = sparse_system(n, seed=4)
    A0 = sp.csc_matrix(M + 5e-7 * C + 2.5e-11 * K)
    vdofs = np.array([3, 7, 30, 31, 58])
    solver = VARYING_METHODS[method](A0, vdofs, "A0", dense=False)
    rng = np.random.default_rng(8)
    B = rng.normal(size=(5, 5)) * 0.1
    core = solver.core(B)
    rhs = rng.normal(size=(n, 2))
    full = solver.post(solver.pre(rhs), B, core)
    A = A0.toarray()
    A[np.ix_(vdofs, vdofs)] += B
    assert rel_err(full, np.linalg.solve(A, rhs)) <= 1e-12
    idx = np.array([0, 7, 31, 40])
    assert rel_err(solver.rows(solver.pre(rhs), B, core, idx), full[idx]) <= 1e-14


def test_unknown_varying_method_is_rejected_with_the_valid_names():
    blk = TimeVaryingBlock([0], lambda t: (np.zeros((1, 1)), np.ones((1, 1))))
    with pytest.raises(ValueError, match="woodbury"):
        NewmarkSolver(np.eye(2), np.zeros((2, 2)), np.eye(2), varying=[blk], varying_method="lu")


@pytest.mark.parametrize("m,expected", [(2, "woodbury"), (20, "block")], ids=["few_dofs", "many_dofs"])
def test_auto_resolves_by_the_number_of_bearing_dofs(m, expected):
    # block_factor.auto_varying_method: Woodbury while m^2 < 4 n (here n = 60)
    n = 60
    M, C, K = sparse_system(n, seed=1)
    blk = TimeVaryingBlock(np.arange(m), lambda t: (np.zeros((m, m)), np.eye(m)))
    solver = NewmarkSolver(M, C, K, varying=[blk])
    assert solver.varying_method == auto_varying_method(n, m) == expected


def test_non_finite_block_coefficients_name_the_matrix():
    blk = TimeVaryingBlock([0, 1], lambda t: (np.zeros((2, 2)), np.full((2, 2), np.nan)))
    solver = NewmarkSolver(np.eye(3), np.zeros((3, 3)), np.eye(3), varying=[blk])
    with pytest.raises(ValueError, match="K_blk"):
        solver.step(newmark.State(0, np.zeros(3), np.zeros(3), np.zeros(3)), 1000, np.zeros(3))
