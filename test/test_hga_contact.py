"""Dimple and limiter contact of the HGA (core/contact/hga_contact.py, dissertation 2.2.5).

Closed forms: a two-mass system, load beam m1 on a spring k1 to the base, slider m2 on an
air-bearing spring k2 to the disk (= the base), dimple (preload F0, stiffness k_d) between.
With the dimple closed the statics are (K1 + k_d d d^T) u = -M r a, d = e_lb - e_sl, and
N(a) = F0 + k_d d.u is linear in a: the dimple opens at a* = -F0 / (dN/da).
"""
import math

import numpy as np
import pytest

from hdd_sim_ros.core.integrate.newmark import NewmarkSolver
from hdd_sim_ros.core.contact.hga_contact import DimpleContact, DimpleParams, contact_energy, solve_lcp

G = 9.80665
M1, K1 = 2e-5, 200.0          # load beam tip: 20 mg on a 200 N/m hinge
M2, K2 = 6e-7, 1.0e5          # slider: 0.6 mg on a 1e5 N/m air bearing
KD, F0 = 1.0e6, 0.0147        # dimple stiffness (HAAParams default), 1.5 gf preload


def two_mass(k1=K1, k2=K2):
    M = np.diag([M1, M2])
    K = np.diag([k1, k2])
    return M, K, np.ones(2)


def closed_static(a):
    """Closed-dimple static u and N under base acceleration a (m/s^2)."""
    M, K, r = two_mass()
    d = np.array([1.0, -1.0])
    u = np.linalg.solve(K + KD * np.outer(d, d), -M @ r * a)
    return u, F0 + KD * d @ u


def critical_acceleration():
    _, n1 = closed_static(1.0)
    return -F0 / (n1 - F0)


def test_lcp_enumeration_matches_definition():
    """solve_lcp returns the unique complementary point of a random SPD 3x3 LCP."""
    rng = np.random.default_rng(3)
    for _ in range(20):
        B = rng.normal(size=(3, 3))
        A = B @ B.T + 0.1 * np.eye(3)
        q = rng.normal(size=3)
        z = solve_lcp(A, q)
        w = q + A @ z
        assert (z >= -1e-12).all() and (w >= -1e-12).all() and abs(z @ w) < 1e-10


@pytest.mark.parametrize("ratio,opens", [(0.98, False), (1.02, True)])
def test_dimple_opens_exactly_at_the_critical_static_acceleration(ratio, opens):
    """Start at the closed static equilibrium under a = ratio a*: below a* the state stays at
    rest and N equals the closed form (rel. 1e-9); above a* the first step opens the dimple."""
    a_star = critical_acceleration()
    assert a_star > 0      # positive shock: the load beam's inertia pulls it off the slider
    a = ratio * a_star
    M, K, r = two_mass()
    solver = NewmarkSolver(M, np.zeros((2, 2)), K)
    contact = DimpleContact(DimpleParams(F0, KD), 0, 1, 2)
    F = -M @ r * a
    u0, N0 = closed_static(a)
    state = solver.initial_state(u0, np.zeros(2), F + contact.background)
    for _ in range(200):
        out = contact.step(solver, state, 1000, F)
        state = out.state
        if opens:
            break
        assert out.dimple_force_n == pytest.approx(N0, rel=1e-9)
        np.testing.assert_allclose(state.u, u0, rtol=1e-9)
    assert out.open == opens


def modal_dimple_force(a, t_s):
    """Closed-dimple N(t) of the undamped two-mass system under a step acceleration a from rest."""
    M, K, r = two_mass()
    d = np.array([1.0, -1.0])
    Kc = K + KD * np.outer(d, d)
    w2, phi = np.linalg.eigh(np.linalg.solve(np.sqrt(M), np.linalg.solve(np.sqrt(M), Kc).T))
    phi = np.linalg.solve(np.sqrt(M), phi)                 # mass-normalised modes
    f = -M @ r * a
    u = sum(np.outer(1 - np.cos(np.sqrt(w2[i]) * t_s), phi[:, i] * (phi[:, i] @ f) / w2[i]) for i in range(2))
    return F0 + KD * u @ d, np.sqrt(w2)


@pytest.mark.parametrize("ratio,opens", [(0.45, False), (0.6, True)])
def test_dimple_opens_when_the_closed_form_dynamic_force_crosses_zero(ratio, opens):
    """Step acceleration from rest: the dynamic factor 2 opens the dimple for a > a*/2, at the
    first zero of the closed-form (modal) N(t); tolerance 1 % of the low period (Newmark's
    period error (w dt)^2 / 12 ~ 1e-4 plus the step-local dimple mode)."""
    a = ratio * critical_acceleration()
    dt_ns = 200
    t = np.arange(1, 1201) * dt_ns * 1e-9
    N_exact, w = modal_dimple_force(a, t)
    period = 2 * np.pi / w.min()
    assert t[-1] > 2 * period
    M, K, r = two_mass()
    solver = NewmarkSolver(M, np.zeros((2, 2)), K)
    contact = DimpleContact(DimpleParams(F0, KD), 0, 1, 2)
    F = -M @ r * a
    state = solver.initial_state(np.zeros(2), np.zeros(2), F + contact.background)
    N = []
    for _ in t:
        out = contact.step(solver, state, dt_ns, F)
        state = out.state
        N.append(out.dimple_force_n)
    N = np.array(N)
    opened = np.flatnonzero(N <= 0)
    if not opens:
        assert opened.size == 0 and (N_exact > 0).all()
        return
    t_exact = t[np.argmax(N_exact <= 0)]
    assert opened.size and abs(t[opened[0]] - t_exact) < 0.01 * period
    before = t < t_exact - 0.01 * period
    np.testing.assert_allclose(N[before], N_exact[before], atol=0.03 * F0)


def energy(solver, contact, state):
    kin, pot = solver.energy(state)
    return kin + pot + contact_energy(contact.params, contact.delta(state.u))


@pytest.mark.slow
@pytest.mark.parametrize("k_limiter", [math.inf, 2e4])
def test_limiter_stops_a_free_pair_with_momentum_kept_and_no_energy_gained(k_limiter):
    """Free pair (no springs to ground), load beam thrown off the slider at 2 m/s (the preload pair
    alone would stop it after 80 um): the
    dimple opens, the separation reaches g0 = 20 um and the limiter engages (rigid: s <= g0 to
    1e-12 m); contact forces are internal, so the momentum is conserved to round-off, and the
    energy (kinetic + contact potential) never grows (rel. 1e-12)."""
    M = np.diag([M1, M2])
    solver = NewmarkSolver(M, np.zeros((2, 2)), np.zeros((2, 2)))
    p = DimpleParams(F0, KD, limiter_gap_m=20e-6, limiter_stiffness_n_m=k_limiter)
    contact = DimpleContact(p, 0, 1, 2)
    state = solver.initial_state(np.zeros(2), np.array([-2.0, 0.0]), contact.background)
    p0 = M1 * state.v[0] + M2 * state.v[1]
    E = [energy(solver, contact, state)]
    engaged = 0
    s_max = 0.0
    for _ in range(3000):
        out = contact.step(solver, state, 1000, np.zeros(2))
        state = out.state
        engaged += out.limiter_engaged
        s_max = max(s_max, out.separation_m)
        E.append(energy(solver, contact, state))
        assert M1 * state.v[0] + M2 * state.v[1] == pytest.approx(p0, rel=1e-10, abs=1e-18)
    assert engaged > 0
    if math.isinf(k_limiter):
        assert s_max <= 20e-6 + 1e-12
    assert np.all(np.diff(E) <= 1e-12 * E[0])


@pytest.mark.slow
def test_undamped_bouncing_on_dimple_and_limiter_never_gains_energy():
    """Tethered two-mass system, undamped, 2000 G step: the dimple opens and closes and the
    limiter (g0 = 5 um) engages repeatedly; the total energy in the frame of the constant load
    (kinetic + u^T K u / 2 + contact potential - F.u) never grows (by more than 1e-12 of the
    largest |F.u|, round-off) and ends lower (impacts dissipate)."""
    M, K, r = two_mass()
    solver = NewmarkSolver(M, np.zeros((2, 2)), K)
    contact = DimpleContact(DimpleParams(F0, KD, limiter_gap_m=5e-6), 0, 1, 2)
    F = -M @ r * 2000 * G
    state = solver.initial_state(np.zeros(2), np.zeros(2), F + contact.background)

    def total(s):
        return energy(solver, contact, s) - F @ s.u

    E = [total(state)]
    flags = set()
    work = 0.0                       # largest |F.u|: the round-off scale of the sum
    for _ in range(4000):
        out = contact.step(solver, state, 200, F)
        state = out.state
        flags.add((out.open, out.limiter_engaged))
        E.append(total(state))
        work = max(work, abs(F @ state.u))
    assert {(True, True), (False, False)} <= flags
    assert np.diff(E).max() <= 1e-12 * (work + abs(E[0]))
    assert E[-1] < E[0]


# --- on the drive (coarse model I, dt 5 us) -------------------------------------------------
from hdd_sim_ros.participants.structural import StructuralParticipant  # noqa: E402
from hdd_sim_ros.core.shock import HalfSine  # noqa: E402
from hdd_sim_ros.lockstep.protocol import Tick  # noqa: E402
from hdd_sim_ros.units import g_to_m_s2, ns_to_s  # noqa: E402

COARSE = {"drive.disk.n_radial": 3, "drive.disk.n_theta": 16, "drive.reduction.base": 40,
          "drive.reduction.haa": 30, "drive.base.n_length": 10, "drive.base.n_width": 7,
          "drive.haa.n_across": 3}
HGA_ON = {"drive.air_bearing.enabled": True, "drive.dimple.contact": True}


def drive_run(g, extra, steps=200, dt_ns=5000):
    comp = StructuralParticipant({"model": "drive", "drive_model": "disk", "drive_cache_dir": "none",
                                **COARSE, **extra})
    pulse = HalfSine(g_to_m_s2(g), 0.5e-3)
    pos, dimple = [], []
    for k in range(1, steps + 1):
        comp.compute(Tick(k - 1, 0, k * dt_ns, dt_ns), {"shock_generator": (pulse.acceleration_m_s2(ns_to_s(k * dt_ns)),)})
        comp.commit()
        outs = dict(comp.outputs(k * dt_ns))
        pos.append(outs["structure/displacement"].position)
        if "structure/dimple" in outs:
            m = outs["structure/dimple"]
            dimple.append([*m.effort, *m.position])
    return np.array(pos), np.array(dimple)


@pytest.fixture(scope="module")
def drive_runs():
    return {g: drive_run(g, HGA_ON) for g in (-1000.0, -10.0)}


@pytest.mark.slow
def test_large_negative_shock_opens_the_dimple_and_engages_the_limiter(drive_runs):
    """-1000 G, 0.5 ms: the disk pulls the slider (air bearing) away from the load beam faster
    than the 1.5 gf preload can follow (the default HAA keeps the dimple closed at -400 G: 3 mN
    left): the dimple opens (N = 0) and the separation reaches the 50 um limiter clearance
    (rigid limiter: s <= g0 to 1e-12 m, limiter force > 0)."""
    _, d = drive_runs[-1000.0]
    assert (d[:, 0] <= 0).any() and (d[:, 0] >= 0).all()
    assert (d[:, 1] > 0).any() and d[:, 2].max() <= 50e-6 + 1e-12


@pytest.mark.slow
def test_small_shock_keeps_the_dimple_closed_near_the_preload(drive_runs):
    """-10 G: the dimple stays closed (N > 0 throughout) and N stays within 50 % of the 1.5 gf
    preload (the quasi-static change is of order m_lb a, ~0.1 mN per 10 G)."""
    _, d = drive_runs[-10.0]
    assert (d[:, 0] > 0).all() and (d[:, 1] == 0).all()
    assert np.abs(d[:, 0] / 0.014709975 - 1).max() < 0.5


@pytest.mark.slow
def test_air_bearing_stand_in_holds_the_slider_on_the_disk():
    """With the air-bearing stand-in (1.15e6 N/m) the slider follows the disk under a 10 G
    shock: |w - u_z| stays below 1 % of the disk motion under the slider (a sign error in the
    stand-in would make it unstable or let the slider drift)."""
    pos, _ = drive_run(-10.0, HGA_ON, steps=100)
    w, uz = pos[:, 0], pos[:, 4]
    assert np.abs(w - uz).max() < 0.01 * np.abs(w).max()


@pytest.mark.slow
@pytest.mark.parametrize("extra", [{}, {"drive.dimple.contact": False, "drive.air_bearing.enabled": False}],
                         ids=["default", "sections_off"])
def test_runs_without_the_hga_sections_are_unchanged(extra, tmp_path):
    """With the sections off the plant has no dimple pair and no structure/dimple topic, and
    its history is bit-identical to the same drive with both sections removed from the YAML."""
    import yaml

    from hdd_sim_ros.participants import drive_outputs
    from hdd_sim_ros.core.structure.drive import load_drive_config

    from conftest import ROOT
    raw = yaml.safe_load((ROOT / drive_outputs.DEFAULT_DRIVE).read_text())
    raw.pop("air_bearing"), raw.pop("dimple")
    assert load_drive_config(raw).dimple is None
    path = tmp_path / "drive_without_hga_sections.yaml"
    path.write_text(yaml.safe_dump(raw))
    a, d = drive_run(-400.0, extra, steps=40)
    b, _ = drive_run(-400.0, {"drive_path": str(path)}, steps=40)
    assert d.size == 0
    np.testing.assert_array_equal(a, b)
