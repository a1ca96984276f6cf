"""Properties of the Newmark-beta solver (hdd_sim_ros.core.integrate.newmark).

Sources of expected values:
* Hughes, The Finite Element Method (Dover, 2000), ch. 9: the average-acceleration
  rule (beta = 1/4, gamma = 1/2) conserves the discrete energy of a linear
  undamped system, is second-order accurate, and its numerical frequency obeys
  Omega dt = 2 arctan(omega dt / 2), so the relative period error is
  T_num / T - 1 = (omega dt)^2 / 12 + O((omega dt)^4).
* Dissertation eqs. 2.51-2.56 (Newmark with constraints), re-implemented densely
  in this file as an independent reference.
"""
import math

import numpy as np
import pytest
import scipy.linalg
import scipy.sparse as sp

from hdd_sim_ros.core.integrate import newmark
from hdd_sim_ros.core.integrate.newmark import (NewmarkParams, NewmarkSolver, State, TimeVaryingBlock,
                                      base_excitation_force)
from hdd_sim_ros.units import NS_PER_S, ns_to_s, s_to_ns


# ----------------------------------------------------------------- helpers
def chain(n, m=1e-3, k=1e5, c=0.0, grounded=True):
    """Spring-mass chain (fixed at the base if grounded); dense M, C, K."""
    M = np.diag(np.full(n, m))
    K = np.zeros((n, n))
    for i in range(n):
        if i == 0:
            if grounded:
                K[0, 0] += k
        else:
            K[i, i] += k
            K[i - 1, i - 1] += k
            K[i, i - 1] -= k
            K[i - 1, i] -= k
    C = c * K / k
    return M, C, K


def random_system(n, seed, damping=True):
    rng = np.random.default_rng(seed)
    L = rng.normal(size=(n, n))
    M = 1e-3 * (L @ L.T / n + np.eye(n))  # consistent (full) SPD mass
    R = rng.normal(size=(n, n))
    K = R @ R.T * 1e4 + np.eye(n) * 1e4
    G = rng.normal(size=(n, n))
    C = (0.01 * K / 1e4 + 0.05 * (G - G.T)) if damping else np.zeros((n, n))  # with a gyroscopic part
    return M, C, K


def dense_newmark_step(M, C, K, state_u, state_v, state_a, dt, F, beta=0.25, gamma=0.5, Q=None, g=None):
    """Independent dense implementation of eqs. 2.51-2.55 (saddle point if Q given)."""
    u_t = state_u + dt * state_v + (1 - 2 * beta) * dt ** 2 / 2 * state_a
    v_t = state_v + (1 - gamma) * dt * state_a
    A = M + gamma * dt * C + beta * dt ** 2 * K
    X = F - C @ v_t - K @ u_t
    if Q is None:
        a = np.linalg.solve(A, X)
        lam = None
    else:
        c = Q.shape[0]
        big = np.block([[A, Q.T], [Q, np.zeros((c, c))]])
        Y = (g - Q @ u_t) / (beta * dt ** 2)
        sol = np.linalg.solve(big, np.concatenate([X, Y]))
        a, lam = sol[: M.shape[0]], sol[M.shape[0]:]
    return u_t + beta * dt ** 2 * a, v_t + gamma * dt * a, a, lam


def rel_err(x, ref):
    x, ref = np.asarray(x, float), np.asarray(ref, float)
    return float(np.max(np.abs(x - ref)) / max(np.max(np.abs(ref)), 1e-300))


# ------------------------------------------------------------ parameters
@pytest.mark.parametrize(
    "beta,gamma,field",
    [(-0.01, 0.5, "beta"), (0.51, 0.5, "beta"), (0.25, 0.0, "gamma"), (0.25, 1.01, "gamma"),
     (float("nan"), 0.5, "beta"), (0.25, float("inf"), "gamma"), ("0.25", 0.5, "beta")],
    ids=["beta_negative", "beta_above_half", "gamma_zero", "gamma_above_one", "beta_nan", "gamma_inf",
         "beta_string"],
)
def test_params_outside_eq_2_53_are_rejected_naming_the_field(beta, gamma, field):
    with pytest.raises(ValueError, match=field):
        NewmarkParams(beta=beta, gamma=gamma)


@pytest.mark.parametrize("beta,gamma", [(0.0, 0.5), (0.5, 1.0), (0.25, 0.5), (0.3025, 0.6)],
                         ids=["explicit", "upper_bounds", "average_acceleration", "damped_newmark"])
def test_params_inside_eq_2_53_are_accepted(beta, gamma):
    p = NewmarkParams(beta, gamma)
    assert (p.beta, p.gamma) == (beta, gamma)


def test_default_params_are_average_acceleration():
    # source: brief / Hughes ch. 9 (trapezoidal rule)
    assert NewmarkParams() == NewmarkParams(0.25, 0.5)


# ------------------------------------------------------------- accuracy
@pytest.mark.parametrize("n", [1, 3, 6], ids=lambda n: f"{n}dof")
def test_average_acceleration_conserves_energy_of_undamped_free_vibration(n):
    # Hughes ch. 9: E_{n+1} = E_n exactly for beta = 1/4, gamma = 1/2, C = 0, F = 0.
    M, _, K = chain(n)
    solver = NewmarkSolver(M, np.zeros((n, n)), K)
    w = np.sqrt(scipy.linalg.eigh(K, M, eigvals_only=True))
    dt_ns = s_to_ns(0.5 / w[-1])
    steps = 4000
    periods = steps * ns_to_s(dt_ns) * w[0] / (2 * np.pi)
    assert periods > 20, "the run must span many periods of the slowest mode"
    rng = np.random.default_rng(10 + n)
    state = solver.initial_state(rng.normal(size=n) * 1e-6, rng.normal(size=n) * 1e-3, np.zeros(n))
    e0 = sum(solver.energy(state))
    for _ in range(steps):
        state = solver.step(state, dt_ns, np.zeros(n))
    assert abs(sum(solver.energy(state)) - e0) <= 1e-9 * e0


@pytest.mark.parametrize("w_dt", [0.05, 0.1, 0.2, 0.4])
def test_period_elongation_matches_trapezoidal_formula(w_dt):
    # Hughes ch. 9: Omega dt = 2 arctan(w dt / 2) exactly; T_num/T - 1 = (w dt)^2/12 + O((w dt)^4)
    # with the next term -(w dt)^4/180, so the leading formula holds within (w dt)^2/10 relative.
    m, dt_ns = 1e-3, 1000
    dt = ns_to_s(dt_ns)
    w = w_dt / dt
    k = m * w ** 2  # k chosen so that w dt is the parametrized value for the integer dt
    solver = NewmarkSolver(np.array([[m]]), np.zeros((1, 1)), np.array([[k]]))
    state = solver.initial_state([1e-6], [0.0], [0.0])
    u = [state.u[0]]
    for _ in range(600):
        state = solver.step(state, dt_ns, [0.0])
        u.append(state.u[0])
    u = np.array(u)
    # any solution of the two-step recurrence satisfies u_{n+1} + u_{n-1} = 2 cos(Omega dt) u_n
    cos_wdt = np.dot(u[1:-1], u[2:] + u[:-2]) / (2 * np.dot(u[1:-1], u[1:-1]))
    Omega = math.acos(cos_wdt) / dt
    elongation = w / Omega - 1.0
    exact = w_dt / (2 * math.atan(w_dt / 2)) - 1.0
    assert elongation == pytest.approx(exact, rel=1e-8)
    assert abs(elongation - w_dt ** 2 / 12) <= (w_dt ** 2 / 12) * w_dt ** 2 / 10


def forced_sdof_exact(m, c, k, F0, Om, t):
    """Closed-form u(t) of m u'' + c u' + k u = F0 sin(Om t), u(0) = u'(0) = 0."""
    H = F0 / (k - m * Om ** 2 + 1j * c * Om)          # u_p = Im(H e^{i Om t})
    up0, vp0 = H.imag, (1j * Om * H).imag
    wn = math.sqrt(k / m)
    zeta = c / (2 * m * wn)
    wd = wn * math.sqrt(1 - zeta ** 2)
    A = -up0
    B = (-vp0 + zeta * wn * A) / wd
    return (H * np.exp(1j * Om * t)).imag + np.exp(-zeta * wn * t) * (A * np.cos(wd * t) + B * np.sin(wd * t))


@pytest.mark.parametrize("zeta", [0.0, 0.05], ids=["undamped", "damped_5pct"])
def test_forced_sdof_converges_at_second_order(zeta):
    # source: closed-form forced response (above); Hughes ch. 9: order 2 for gamma = 1/2.
    m, k, F0 = 1e-3, 4e4, 1e-2
    wn = math.sqrt(k / m)
    c = 2 * zeta * m * wn
    Om = 0.7 * wn
    solver = NewmarkSolver(np.array([[m]]), np.array([[c]]), np.array([[k]]))
    T_end_ns = 10_000_000  # 10 ms, ~10 periods
    errs, dts = [], []
    for n_steps in (500, 1000, 2000, 4000):
        dt_ns = T_end_ns // n_steps
        state = solver.initial_state([0.0], [0.0], [0.0])
        err = 0.0
        for _ in range(n_steps):
            t_next = ns_to_s(state.t_ns + dt_ns)
            state = solver.step(state, dt_ns, [F0 * math.sin(Om * t_next)])
            err = max(err, abs(state.u[0] - forced_sdof_exact(m, c, k, F0, Om, t_next)))
        errs.append(err)
        dts.append(ns_to_s(dt_ns))
    slope = np.polyfit(np.log(dts), np.log(errs), 1)[0]
    assert abs(slope - 2.0) <= 0.1


# ------------------------------------------------------- constant system
@pytest.mark.parametrize("n", [2, 7], ids=["2dof", "7dof"])
def test_unconstrained_step_matches_independent_dense_newmark(n):
    M, C, K = random_system(n, seed=3 * n)
    solver = NewmarkSolver(sp.csr_matrix(M), sp.csr_matrix(C), sp.csr_matrix(K))
    rng = np.random.default_rng(1)
    u, v = rng.normal(size=n) * 1e-6, rng.normal(size=n) * 1e-3
    F0 = rng.normal(size=n)
    state = solver.initial_state(u, v, F0)
    a = np.linalg.solve(M, F0 - C @ v - K @ u)
    assert rel_err(state.a, a) <= 1e-12
    dt_ns = 2000
    for _ in range(20):
        F = rng.normal(size=n)
        state = solver.step(state, dt_ns, F)
        u, v, a, _ = dense_newmark_step(M, C, K, u, v, a, ns_to_s(dt_ns), F)
    assert state.t_ns == 20 * dt_ns
    for x, ref in ((state.u, u), (state.v, v), (state.a, a)):
        assert rel_err(x, ref) <= 1e-12


def test_sparse_path_matches_dense_path(monkeypatch):
    # the same model solved with splu (forced by lowering the dense limit) and with LAPACK
    M, C, K = random_system(6, seed=11)
    dense = NewmarkSolver(M, C, K)
    monkeypatch.setattr(newmark, "_DENSE_LIMIT", 0)
    sparse = NewmarkSolver(sp.csc_matrix(M), sp.csc_matrix(C), sp.csc_matrix(K))
    assert not sparse._dense and dense._dense
    F = np.linspace(-1, 1, 6)
    s1 = dense.initial_state(np.zeros(6), np.ones(6) * 1e-3, F)
    s2 = sparse.initial_state(np.zeros(6), np.ones(6) * 1e-3, F)
    for _ in range(10):
        s1, s2 = dense.step(s1, 1000, F), sparse.step(s2, 1000, F)
    assert rel_err(s2.u, s1.u) <= 1e-12
    assert rel_err(sparse.compliance(1000, [1, 4]), dense.compliance(1000, [1, 4])) <= 1e-12


def test_step_size_switch_uses_cached_factorizations_and_stays_exact():
    # dt -> dt/10 -> dt (the clock's contact refinement) equals fresh solvers step by step
    M, C, K = random_system(4, seed=5)
    solver = NewmarkSolver(M, C, K, cache_size=2)
    F = np.ones(4)
    state = solver.initial_state(np.zeros(4), np.zeros(4), F)
    u, v, a = state.u.copy(), state.v.copy(), state.a.copy()
    for dt_ns in [1000] * 3 + [100] * 10 + [1000] * 3 + [250, 500, 1000]:
        state = solver.step(state, dt_ns, F)
        u, v, a, _ = dense_newmark_step(M, C, K, u, v, a, ns_to_s(dt_ns), F)
    assert state.t_ns == 3000 + 1000 + 3000 + 1750
    assert rel_err(state.u, u) <= 1e-12
    assert len(solver._factors) == 2  # bounded LRU cache


# ---------------------------------------------------- time-varying blocks
def _block_cases():
    def full(t):
        w = 2 * np.pi * 300.0
        return (np.array([[0.3, 0.1 * math.sin(w * t)], [-0.1 * math.sin(w * t), 0.2]]),
                np.array([[2e4 + 5e3 * math.cos(w * t), -1e3], [-1e3, 3e4]]))

    def singular(t):  # rank-1 bearing-like coupling k (x_i - x_j)^2, time-varying
        k = 4e4 * (1.0 + 0.5 * math.sin(2 * np.pi * 500.0 * t))
        c = 0.2 * (1.0 + 0.5 * math.cos(2 * np.pi * 500.0 * t))
        e = np.array([[1.0, -1.0], [-1.0, 1.0]])
        return c * e, k * e

    def zero(t):
        return np.zeros((2, 2)), np.zeros((2, 2))

    return {"full_rank": full, "singular_rank1": singular, "zero": zero}


@pytest.mark.parametrize("case", sorted(_block_cases()))
def test_time_varying_block_equals_full_refactorization(case):
    coeff = _block_cases()[case]
    n, dofs = 6, np.array([1, 4])
    M, C, K = random_system(n, seed=21)
    blocks = [TimeVaryingBlock(dofs, coeff), TimeVaryingBlock(np.array([4]),
                                                               lambda t: (np.array([[0.05]]), np.array([[1e3]])))]
    solver = NewmarkSolver(M, C, K, varying=blocks)

    def full_matrices(t):
        Ct, Kt = C.copy(), K.copy()
        cb, kb = coeff(t)
        Ct[np.ix_(dofs, dofs)] += cb
        Kt[np.ix_(dofs, dofs)] += kb
        Ct[4, 4] += 0.05
        Kt[4, 4] += 1e3
        return Ct, Kt

    rng = np.random.default_rng(4)
    u, v = rng.normal(size=n) * 1e-6, rng.normal(size=n) * 1e-3
    F = rng.normal(size=n)
    state = solver.initial_state(u, v, F)
    C0, K0 = full_matrices(0.0)
    a = np.linalg.solve(M, F - C0 @ v - K0 @ u)
    assert rel_err(state.a, a) <= 1e-12
    dt_ns = 5000
    for _ in range(40):
        t_next = ns_to_s(state.t_ns + dt_ns)
        Ct, Kt = full_matrices(t_next)
        F = rng.normal(size=n)
        state = solver.step(state, dt_ns, F)
        u, v, a, _ = dense_newmark_step(M, Ct, Kt, u, v, a, ns_to_s(dt_ns), F)
    for x, ref in ((state.u, u), (state.v, v), (state.a, a)):
        assert rel_err(x, ref) <= 1e-12


def test_time_varying_block_with_bad_shape_is_rejected():
    blk = TimeVaryingBlock([0, 1], lambda t: (np.zeros((3, 3)), np.zeros((2, 2))))
    solver = NewmarkSolver(np.eye(3), np.zeros((3, 3)), np.eye(3), varying=[blk])
    with pytest.raises(ValueError, match="C_blk"):
        solver.initial_state(np.zeros(3), np.zeros(3), np.zeros(3))


@pytest.mark.parametrize("dofs,msg", [([], "non-empty"), ([1, 1], "unique"), ([0.5], "integer")],
                         ids=["empty", "duplicate", "float"])
def test_time_varying_block_bad_dofs_rejected(dofs, msg):
    with pytest.raises(ValueError, match=msg):
        TimeVaryingBlock(np.array(dofs), lambda t: (np.zeros((1, 1)), np.zeros((1, 1))))


# ------------------------------------------------------------ compliance
@pytest.mark.parametrize("with_blocks", [False, True], ids=["constant", "time_varying"])
@pytest.mark.parametrize("impulsive", [False, True], ids=["load_at_t_next", "impulsive"])
def test_compliance_predicts_the_step_response_to_a_force_exactly(with_blocks, impulsive):
    n, dofs = 5, [0, 3]
    M, C, K = random_system(n, seed=8)
    blocks = ([TimeVaryingBlock(np.array([2, 3]), _block_cases()["singular_rank1"])] if with_blocks else [])
    solver = NewmarkSolver(M, C, K, varying=blocks)
    rng = np.random.default_rng(2)
    state = solver.initial_state(rng.normal(size=n) * 1e-6, rng.normal(size=n) * 1e-3, rng.normal(size=n))
    dt_ns = 3000
    F = rng.normal(size=n)
    f = np.array([0.7, -1.3])
    Pf = np.zeros(n)
    Pf[dofs] = f
    G = solver.compliance(dt_ns, dofs, t_s=ns_to_s(state.t_ns + dt_ns), impulsive=impulsive)
    base = solver.step(state, dt_ns, F)
    loaded = solver.step(state, dt_ns, F, F_impulsive=Pf) if impulsive else solver.step(state, dt_ns, F + Pf)
    delta = loaded.u[dofs] - base.u[dofs]
    assert rel_err(delta, G @ f) <= 1e-12
    assert np.all(np.linalg.eigvalsh(0.5 * (G + G.T)) > 0)  # a force moves its DOF along itself


def test_compliance_requires_time_with_time_varying_blocks():
    blk = TimeVaryingBlock([0], lambda t: (np.zeros((1, 1)), np.ones((1, 1))))
    solver = NewmarkSolver(np.eye(2), np.zeros((2, 2)), np.eye(2), varying=[blk])
    with pytest.raises(ValueError, match="t_s"):
        solver.compliance(1000, [0])


# ------------------------------------------------------------ impulsive
def test_impulsive_load_is_not_carried_into_the_stored_acceleration():
    # class notes: step(F, F_impulsive=f) == step(F + 2 f) in u, v; M a = F - C v - K u without f
    n = 4
    M, C, K = random_system(n, seed=13)
    solver = NewmarkSolver(M, C, K)
    rng = np.random.default_rng(3)
    state = solver.initial_state(rng.normal(size=n) * 1e-6, rng.normal(size=n) * 1e-3, np.zeros(n))
    F, f = rng.normal(size=n), rng.normal(size=n)
    imp = solver.step(state, 1000, F, F_impulsive=f)
    dbl = solver.step(state, 1000, F + 2 * f)
    assert rel_err(imp.u, dbl.u) <= 1e-13 and rel_err(imp.v, dbl.v) <= 1e-13
    assert rel_err(M @ imp.a, F - C @ imp.v - K @ imp.u) <= 1e-10
    # kinematics and exact work: du = dt (v_n + v_{n+1}) / 2 and dE = du.(F_n+F_{n+1})/2 - du.C vbar + du.f
    dt = ns_to_s(1000)
    du = imp.u - state.u
    assert rel_err(du, dt * (state.v + imp.v) / 2) <= 1e-12
    F0 = M @ state.a + C @ state.v + K @ state.u
    dE = sum(solver.energy(imp)) - sum(solver.energy(state))
    work = du @ (F0 + F) / 2 - du @ C @ (state.v + imp.v) / 2 + du @ f
    assert abs(dE - work) <= 1e-10 * (abs(du @ (F0 + F)) + abs(du @ f))


# ------------------------------------------------------------ constraints
@pytest.mark.parametrize("n_constraints", [1, 2], ids=["one_row", "two_rows"])
@pytest.mark.parametrize("with_blocks", [False, True], ids=["constant", "time_varying"])
def test_step_constrained_satisfies_constraint_and_matches_dense_saddle_point(n_constraints, with_blocks):
    n = 6
    M, C, K = random_system(n, seed=17)
    coeff = _block_cases()["full_rank"]
    blocks = [TimeVaryingBlock(np.array([1, 2]), coeff)] if with_blocks else []
    solver = NewmarkSolver(M, C, K, varying=blocks)
    Q = np.zeros((n_constraints, n))
    Q[0, 0], Q[0, 5] = 1.0, -1.0
    if n_constraints == 2:
        Q[1, 2] = 1.0
    g = np.array([1e-4, -2e-5][:n_constraints])
    rng = np.random.default_rng(6)
    u, v = rng.normal(size=n) * 1e-6, rng.normal(size=n) * 1e-3
    F = rng.normal(size=n)
    state = solver.initial_state(u, v, F)
    a = state.a.copy()
    dt_ns = 2000
    t_next = ns_to_s(dt_ns)
    Ct, Kt = C.copy(), K.copy()
    if with_blocks:
        cb, kb = coeff(t_next)
        Ct[np.ix_([1, 2], [1, 2])] += cb
        Kt[np.ix_([1, 2], [1, 2])] += kb
    F1 = rng.normal(size=n)
    new, lam = solver.step_constrained(state, dt_ns, F1, Q, g)
    assert np.max(np.abs(Q @ new.u - g)) <= 1e-12 * np.max(np.abs(g))
    u_ref, v_ref, a_ref, lam_ref = dense_newmark_step(M, Ct, Kt, u, v, a, ns_to_s(dt_ns), F1, Q=Q, g=g)
    assert rel_err(new.u, u_ref) <= 1e-12
    assert rel_err(new.v, v_ref) <= 1e-12
    assert rel_err(new.a, a_ref) <= 1e-12
    assert rel_err(lam, lam_ref) <= 1e-12
    # sign of eq. 2.49: M a + C v + K u + Q^T lam = F
    assert rel_err(M @ new.a + Ct @ new.v + Kt @ new.u + Q.T @ lam, F1) <= 1e-10


def test_impulsive_constrained_step_has_same_kinematics_and_half_the_multiplier():
    # class notes of NewmarkSolver.step_constrained(impulsive=True)
    n = 3
    M, C, K = random_system(n, seed=23)
    solver = NewmarkSolver(M, C, K)
    state = solver.initial_state(np.zeros(n), np.array([1e-3, 0, 0]), np.zeros(n))
    Q, g = np.array([[1.0, 0.0, -1.0]]), np.array([5e-9])
    ref, lam_ref = solver.step_constrained(state, 1000, np.ones(n), Q, g)
    imp, lam_imp = solver.step_constrained(state, 1000, np.ones(n), Q, g, impulsive=True)
    assert rel_err(imp.u, ref.u) <= 1e-12 and rel_err(imp.v, ref.v) <= 1e-12
    assert rel_err(lam_imp, lam_ref / 2) <= 1e-12
    assert rel_err(M @ imp.a, np.ones(n) - C @ imp.v - K @ imp.u) <= 1e-10


def test_step_constrained_rejects_explicit_newmark():
    solver = NewmarkSolver(np.eye(2), np.zeros((2, 2)), np.eye(2), NewmarkParams(0.0, 0.5))
    state = solver.initial_state(np.zeros(2), np.zeros(2), np.zeros(2))
    with pytest.raises(ValueError, match="beta"):
        solver.step_constrained(state, 1000, np.zeros(2), np.array([[1.0, 0.0]]), [0.0])


# --------------------------------------------------------------- inputs
def test_base_excitation_force_sign_pushes_opposite_to_base_acceleration():
    # F = -M r a (module docstring): a +z base acceleration loads the structure toward -z
    M = np.diag([2.0, 3.0])
    F = base_excitation_force(M, np.array([1.0, 0.0]), 10.0)
    assert np.array_equal(F, [-20.0, 0.0])


@pytest.mark.parametrize(
    "kwargs,msg",
    [(dict(M=np.eye(2), C=np.zeros((3, 3)), K=np.eye(2)), "C has shape"),
     (dict(M=np.ones((2, 3)), C=np.zeros((2, 2)), K=np.eye(2)), "square"),
     (dict(M=np.eye(2), C=np.zeros((2, 2)), K=np.array([[1.0, np.nan], [0.0, 1.0]])), "non-finite"),
     (dict(M=np.eye(2), C=np.zeros((2, 2)), K=np.eye(2), params=(0.25, 0.5)), "NewmarkParams")],
    ids=["C_shape", "M_not_square", "K_nan", "params_tuple"],
)
def test_solver_rejects_bad_matrices(kwargs, msg):
    with pytest.raises(ValueError, match=msg):
        NewmarkSolver(**kwargs)


@pytest.mark.parametrize("dt_ns,msg", [(0, "positive"), (-5, "positive"), (1e-6, "integer"), (True, "integer")],
                         ids=["zero", "negative", "float_seconds", "bool"])
def test_step_rejects_bad_dt(dt_ns, msg):
    solver = NewmarkSolver(np.eye(2), np.zeros((2, 2)), np.eye(2))
    state = solver.initial_state(np.zeros(2), np.zeros(2), np.zeros(2))
    with pytest.raises(ValueError, match=msg):
        solver.step(state, dt_ns, np.zeros(2))


def test_step_rejects_wrong_force_length_and_foreign_state():
    solver = NewmarkSolver(np.eye(2), np.zeros((2, 2)), np.eye(2))
    state = solver.initial_state(np.zeros(2), np.zeros(2), np.zeros(2))
    with pytest.raises(ValueError, match="F_next"):
        solver.step(state, 1000, np.zeros(3))
    with pytest.raises(ValueError, match="DOFs"):
        solver.step(State(0, np.zeros(3), np.zeros(3), np.zeros(3)), 1000, np.zeros(2))


def test_state_is_immutable_and_keeps_integer_time():
    s = State(np.int64(5), [1.0], [2.0], [3.0])
    assert type(s.t_ns) is int and s.t_s == 5 / NS_PER_S
    with pytest.raises(ValueError):
        s.u[0] = 2.0
    with pytest.raises(ValueError, match="t_ns"):
        State(0.5, [1.0], [1.0], [1.0])
