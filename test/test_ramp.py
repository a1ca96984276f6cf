"""Disk-ramp contact (hdd_sim_ros.core.contact.ramp) driven as a distributed integrator would.

Every simulation here runs the two-pass scheme of dissertation Figure 4.4 through
``NewmarkSolver.step``, ``NewmarkSolver.compliance``, ``RampContact.trial`` and
``RampContact.commit`` (driver ``run`` below): pass 1 with zero contact force,
pass 2 with ``trial.force_on_disk_n``, repeated until ``trial.converged``.

Sources of expected values (all exact identities of the discrete schemes, derived
in the module docstrings of newmark.py and ramp.py):
* Newmark velocity update v_{n+1} = v_n + dt ((1 - gamma) a_n + gamma a_{n+1}):
  for a free-floating system (1^T K = 1^T C = 0) the total momentum changes by
  exactly sum dt ((1 - gamma) f_n + gamma f_{n+1}) of the external force f
  (``reference`` scheme), or sum dt f_{n+1} for an impulsive force (``impulse``).
* Average acceleration: E_{n+1} - E_n = du^T (F_n + F_{n+1})/2 - du^T C (v_n + v_{n+1})/2
  (+ du^T f_{n+1} for impulsive loads), E = v^T M v / 2 + u^T K u / 2.
* Contact work of disk + ramp per step: -gap_n lam_{n+1} (impulse) and
  (lam_n gap_{n+1} - lam_{n+1} gap_n) / 2 (reference).
* Ramp sides (ramp.py module docstring, dissertation section 4.2): +z points from
  the head toward the disk; the top ramp is on the slider's (-z) side,
  w_top - w_disk <= g0, and pushes the disk toward +z (force +lam_top); the bottom
  ramp is on the +z side, w_disk - w_bottom <= g0 (force -lam_bottom).  A positive
  shock moves the disk toward -z, into the top ramp.
"""
import math
from dataclasses import dataclass
from typing import List, Optional

import numpy as np
import pytest

from hdd_sim_ros.core.structure.lumped_model import build_lumped_model
from hdd_sim_ros.core.integrate.newmark import NewmarkSolver, State
from hdd_sim_ros.core.contact.ramp import (CONTACT_SCHEMES, DEFAULT_GAP_M, RAMP_MODELS, DeformableRamp, NoRamp,
                                   RampContact, RigidRamp, _solve_lcp, make_ramp)
from hdd_sim_ros.units import g_to_m_s2, ns_to_s

GAP = DEFAULT_GAP_M  # 100 um, dissertation section 4.2


# ------------------------------------------------------------------ driver
@dataclass
class StepRecord:
    pre: State
    post: State
    top_pre: Optional[State]
    top_post: Optional[State]
    bottom_pre: Optional[State]
    bottom_post: Optional[State]
    accel_next: float
    force_on_disk: float      # force actually applied to the structure in the final pass
    trial: object
    passes: int


def half_sine(amplitude_g, width_s=2e-3):
    """Half-sine shock pulse (dissertation eq. 3.3 / Figure 3.1), base acceleration in m/s^2."""
    def accel(t_ns):
        t = ns_to_s(t_ns)
        return g_to_m_s2(amplitude_g) * math.sin(math.pi * t / width_s) if 0.0 <= t < width_s else 0.0
    return accel


def run(solver, contact, d, Mr, accel, dt_ns, n_steps, state0=None, max_passes=4) -> List[StepRecord]:
    """Two-pass distributed integration (Figure 4.4)."""
    n = solver.n
    imp = contact.impulsive
    e = np.zeros(n)
    e[d] = 1.0
    state = state0 if state0 is not None else solver.initial_state(np.zeros(n), np.zeros(n), -Mr * accel(0))
    records = []
    for _ in range(n_steps):
        a = accel(state.t_ns + dt_ns)
        Fb = -Mr * a
        f = 0.0
        for npass in range(1, max_passes + 1):  # noqa: B007 (npass is recorded after the loop)
            s = solver.step(state, dt_ns, Fb, F_impulsive=e * f) if imp else solver.step(state, dt_ns, Fb + e * f)
            c = solver.compliance(dt_ns, [d], impulsive=imp)[0, 0]
            trial = contact.trial(dt_ns, a, float(s.u[d]), f, c)
            if trial.converged:
                break
            f = trial.force_on_disk_n
        else:
            raise AssertionError("two-pass contact did not converge")
        records.append(StepRecord(state, s, contact.top_state, trial.top_state, contact.bottom_state,
                                  trial.bottom_state, a, f, trial, npass))
        contact.commit(trial)
        state = s
    return records


def lumped_setup():
    model = build_lumped_model()
    solver = NewmarkSolver(model.M, model.C, model.K)
    return model, solver, model.index("disk_at_ramp"), model.M @ model.r


def free_two_mass():
    """Two masses joined by a spring and dashpot, no connection to ground (1^T K = 1^T C = 0)."""
    m1, m2, k, c = 1e-3, 2e-3, 1e4, 0.3
    M = np.diag([m1, m2])
    K = k * np.array([[1.0, -1.0], [-1.0, 1.0]])
    C = c * np.array([[1.0, -1.0], [-1.0, 1.0]])
    return M, C, K


# ------------------------------------------------------------ (a) rigid ramp
# side -> sign s of its constraint s w_disk <= g0 against a rigid ramp (ramp.py module docstring):
# the top ramp is on the -z (slider) side, the bottom ramp on the +z side
RIGID_SIDES = {"top": -1.0, "bottom": 1.0}


@pytest.mark.parametrize("side", sorted(RIGID_SIDES))
@pytest.mark.parametrize("scheme", CONTACT_SCHEMES)
def test_rigid_ramp_stops_penetration_and_impulse_equals_momentum_change(scheme, side):
    M, C, K = free_two_mass()
    solver = NewmarkSolver(M, C, K)
    gamma = solver.params.gamma
    s_side = RIGID_SIDES[side]
    other = "bottom" if side == "top" else "top"
    contact = RampContact(GAP, scheme=scheme, **{side: "rigid", other: "none"})
    # both masses move toward the ramp at 0.5 m/s (top ramp: -z, bottom ramp: +z); no base motion
    state0 = solver.initial_state(np.zeros(2), s_side * np.array([0.5, 0.5]), np.zeros(2))
    dt_ns = 1000
    recs = run(solver, contact, 0, np.zeros(2), lambda t: 0.0, dt_ns, 1500, state0)
    w = np.array([r.post.u[0] for r in recs])
    lam = np.array([getattr(r.trial, f"lam_{side}_n") for r in recs])
    lam_other = np.array([getattr(r.trial, f"lam_{other}_n") for r in recs])
    assert np.count_nonzero(lam) > 0, "the disk must reach the ramp"
    assert np.all(lam_other == 0.0)
    assert np.max(s_side * w) <= GAP * (1 + 1e-9)
    assert max(r.passes for r in recs) <= 2
    dt = ns_to_s(dt_ns)
    p = lambda s: float(np.sum(M @ s.v))  # total momentum
    dp = p(recs[-1].post) - p(state0)
    f = np.concatenate([[0.0], [r.force_on_disk for r in recs]])  # f_0 = 0: no contact at t = 0
    if scheme == "reference":
        impulse = float(np.sum(dt * ((1 - gamma) * f[:-1] + gamma * f[1:])))
    else:
        impulse = float(np.sum(dt * f[1:]))
    assert s_side * impulse < 0.0  # the ramp pushes the disk back: top toward +z, bottom toward -z
    assert abs(impulse - dp) <= 1e-9 * abs(dp)


def test_impulse_scheme_holds_the_disk_on_a_rigid_ramp_during_the_shock():
    # dissertation Fig. 4.5(2): with a rigid ramp the disk stays against the ramp for a while;
    # the impulse scheme gives persistent contact (many consecutive contact steps).
    # A positive shock drives the disk into the top ramp (-z side, section 4.2).
    model, solver, d, Mr = lumped_setup()
    recs = run(solver, RampContact(GAP, "rigid", "none"), d, Mr, half_sine(400), 1000, 1500)
    lam = np.array([r.trial.lam_top_n for r in recs])
    runs = np.diff(np.flatnonzero(np.diff(np.concatenate([[0], (lam > 0).astype(int), [0]]))))[::2]
    assert runs.max() >= 50
    w = np.array([r.post.u[d] for r in recs])
    assert np.min(w) >= -GAP * (1 + 1e-9)


# ------------------------------------------------------- (b) deformable ramp
def energy_residuals(solver, recs, which, d_or_c, impulsive, Mr):
    """Per-step (dE - work) / scale for the structure ('disk') or the top ramp ('top')."""
    C = np.asarray(solver.C)
    out, contact_work = [], []
    prev_f, prev_a = 0.0, 0.0
    for r in recs:
        if which == "disk":
            s0, s1, f1 = r.pre, r.post, r.force_on_disk
        else:
            s0, s1, f1 = r.top_pre, r.top_post, r.trial.force_on_top_ramp_n
        a0 = prev_a
        F0 = -Mr * a0
        F1 = -Mr * r.accel_next
        du = s1.u - s0.u
        if impulsive:
            wc = du[d_or_c] * f1
        else:
            wc = du[d_or_c] * (prev_f + f1) / 2
        work = du @ (F0 + F1) / 2 - du @ C @ (s0.v + s1.v) / 2 + wc
        e0, e1 = sum(solver.energy(s0)), sum(solver.energy(s1))
        scale = max(e0 + e1, abs(du @ (F0 + F1)) + abs(du @ C @ (s0.v + s1.v)) + abs(wc), 1e-300)
        out.append(((e1 - e0) - work) / scale)
        contact_work.append(wc)
        prev_f, prev_a = f1, r.accel_next
    return np.array(out), np.array(contact_work)


@pytest.mark.slow
@pytest.mark.parametrize("scheme", CONTACT_SCHEMES)
def test_deformable_ramp_moves_and_discrete_energy_balance_is_exact(scheme):
    model, solver, d, Mr = lumped_setup()
    # the reference scheme gains energy at every bounce; a heavier ramp keeps numbers moderate
    ramp = DeformableRamp.single_dof() if scheme == "impulse" else DeformableRamp.single_dof(200e-6, 3e3)
    contact = RampContact(GAP, top=ramp, bottom="none", scheme=scheme)
    recs = run(solver, contact, d, Mr, half_sine(400), 1000, 1500)  # positive shock -> top ramp
    imp = scheme == "impulse"
    w_ramp = np.array([ramp.displacement_m(r.top_post) for r in recs])
    assert np.max(np.abs(w_ramp)) > 0.0
    assert any(r.trial.lam_top_n > 0 for r in recs)
    res_d, work_d = energy_residuals(solver, recs, "disk", d, imp, Mr)
    res_r, work_r = energy_residuals(ramp.solver, recs, "top", 0, imp, ramp.base_force(1.0) * -1.0)
    assert np.max(np.abs(res_d)) <= 1e-9
    assert np.max(np.abs(res_r)) <= 1e-9
    pair = work_d + work_r
    lam = np.array([0.0] + [r.trial.lam_top_n for r in recs])
    gap = np.array([GAP] + [r.trial.gap_top_m for r in recs])
    scale = np.max(np.abs(work_d)) + 1e-300
    if imp:
        # contact work per step is exactly -gap_n lam_{n+1} <= 0: contact never creates energy
        assert np.max(np.abs(pair - (-gap[:-1] * lam[1:]))) <= 1e-8 * scale
        assert np.all(pair <= 1e-12 * scale)
        assert pair.sum() <= 0.0
    else:
        # reference scheme (eq. 4.5): the exact identity, and release steps inject energy
        assert np.max(np.abs(pair - 0.5 * (lam[:-1] * gap[1:] - lam[1:] * gap[:-1]))) <= 1e-8 * scale
        assert pair.max() > 0.0


@pytest.mark.slow
def test_reference_scheme_gains_energy_against_a_light_deformable_ramp_impulse_scheme_does_not():
    # documents the finding reported in hdd_sim_ros.core.contact.ramp ("Contact time discretisation")
    # (max total energy over 1.5 ms of a +400 G, 2 ms shock against the default 2 mg / 20 kHz top ramp)
    model, solver, d, Mr = lumped_setup()
    peak = {}
    for scheme in CONTACT_SCHEMES:
        ramp = DeformableRamp.single_dof()
        recs = run(solver, RampContact(GAP, top=ramp, scheme=scheme), d, Mr, half_sine(400), 1000, 1500)
        peak[scheme] = max(sum(solver.energy(r.post)) + sum(ramp.solver.energy(r.top_post)) for r in recs)
    assert peak["reference"] > 1e3 * peak["impulse"]


# -------------------------------------------------- (c) distributed == monolithic
def combined(model, ramp):
    """Block-diagonal structure + ramp matrices (the monolithic system of eq. 4.5)."""
    n, p = model.n, ramp.M.shape[0]
    Z = np.zeros((n, p))
    blk = lambda A, B: np.block([[np.asarray(A.toarray()), Z], [Z.T, B]])
    return blk(model.M, ramp.M), blk(model.C, ramp.C), blk(model.K, ramp.K), np.concatenate([model.r, ramp.r])


@pytest.mark.slow
@pytest.mark.parametrize("scheme", CONTACT_SCHEMES)
@pytest.mark.parametrize("which", ["first_contact_step", "last_contact_step"])
def test_two_pass_distributed_step_equals_monolithic_constrained_step(scheme, which):
    model, solver, d, Mr = lumped_setup()
    ramp = DeformableRamp.single_dof(200e-6, 3e3)
    contact = RampContact(GAP, top=ramp, scheme=scheme)
    recs = run(solver, contact, d, Mr, half_sine(400), 1000, 1200)  # positive shock -> top ramp
    in_contact = [i for i, r in enumerate(recs) if r.trial.lam_top_n > 0]
    assert in_contact
    # the last contact step comes after many contact steps (persistent contact in the impulse
    # scheme, a later bounce in the reference scheme), so its start state carries contact history
    i = in_contact[0] if which == "first_contact_step" else in_contact[-1]
    assert which == "first_contact_step" or i > in_contact[0]
    rec = recs[i]
    Mc, Cc, Kc, rc = combined(model, ramp)
    mono = NewmarkSolver(Mc, Cc, Kc)
    n = model.n
    pre = State(rec.pre.t_ns, np.concatenate([rec.pre.u, rec.top_pre.u]),
                np.concatenate([rec.pre.v, rec.top_pre.v]), np.concatenate([rec.pre.a, rec.top_pre.a]))
    F = -(Mc @ rc) * rec.accel_next
    Q = np.zeros((1, n + 1))
    Q[0, d], Q[0, n] = -1.0, 1.0  # top ramp: w_top - w_disk <= g0, Q = [-1, 1] on (w_disk, w_top), eq. 4.2
    post, lam = mono.step_constrained(pre, 1000, F, Q, [GAP], impulsive=(scheme == "impulse"))
    dist_u = np.concatenate([rec.post.u, rec.top_post.u])
    dist_v = np.concatenate([rec.post.v, rec.top_post.v])
    dist_a = np.concatenate([rec.post.a, rec.top_post.a])
    rel = lambda x, y: np.max(np.abs(x - y)) / np.max(np.abs(y))
    assert rel(dist_u, post.u) <= 1e-12
    assert rel(dist_v, post.v) <= 1e-12
    assert rel(dist_a, post.a) <= 1e-12
    # lam comes from w_free - w_ramp - g0, a difference of ~1e-4 m numbers divided by the
    # compliance: beyond 1e-12 relative its round-off floor is ~eps |w| / (c_d + c_r)
    c_sum = (solver.compliance(1000, [d], impulsive=contact.impulsive)[0, 0]
             + ramp.solver.compliance(1000, [0], impulsive=contact.impulsive)[0, 0])
    floor = 16 * np.finfo(float).eps * np.max(np.abs(post.u)) / c_sum
    assert abs(rec.trial.lam_top_n - lam[0]) <= 1e-12 * abs(lam[0]) + floor
    assert abs(rec.trial.gap_top_m) <= 1e-12 * GAP  # active constraint holds exactly


# --------------------------------------------------- (d) top and bottom ramps
@pytest.mark.slow
@pytest.mark.parametrize("amplitude_g,engaged", [(400.0, "top"), (-400.0, "bottom")],
                         ids=["positive_shock_top", "negative_shock_bottom"])
@pytest.mark.parametrize("scheme,model_name", [("impulse", "deformable"), ("impulse", "rigid"),
                                               ("reference", "rigid")])
def test_only_the_ramp_on_the_side_the_disk_moves_to_engages(amplitude_g, engaged, scheme, model_name):
    # positive shock: disk moves toward the slider (-z, module docstring) -> top ramp
    # (dissertation section 4.2); negative shock -> bottom ramp.
    # (reference scheme with deformable ramps is excluded: it gains energy at each bounce and
    # eventually throws the disk onto the other ramp, see the energy tests above)
    model, solver, d, Mr = lumped_setup()
    top, bottom = make_ramp(model_name), make_ramp(model_name)
    contact = RampContact(GAP, top=top, bottom=bottom, scheme=scheme)
    recs = run(solver, contact, d, Mr, half_sine(amplitude_g), 1000, 1000)
    lam_top = np.array([r.trial.lam_top_n for r in recs])
    lam_bottom = np.array([r.trial.lam_bottom_n for r in recs])
    w = np.array([r.post.u[d] for r in recs])
    if engaged == "top":
        assert lam_top.max() > 0 and np.all(lam_bottom == 0)
        assert all(r.trial.force_on_disk_n >= 0 for r in recs)   # top pushes the disk toward +z
        w_t = np.array([top.displacement_m(r.top_post) for r in recs])
        assert np.max(w_t - w) <= GAP * (1 + 1e-9)               # w_top - w_disk <= g0
    else:
        assert lam_bottom.max() > 0 and np.all(lam_top == 0)
        assert all(r.trial.force_on_disk_n <= 0 for r in recs)   # bottom pushes the disk toward -z
        w_b = np.array([bottom.displacement_m(r.bottom_post) for r in recs])
        assert np.max(w - w_b) <= GAP * (1 + 1e-9)               # w_disk - w_bottom <= g0
    assert max(r.passes for r in recs) <= 2


@pytest.mark.parametrize("seed", range(6))
def test_two_ramp_complementarity_problem_is_solved_exactly(seed):
    # random predictions, including both ramps squeezing the disk: lam >= 0, gap >= 0, lam gap = 0
    rng = np.random.default_rng(seed)
    c_d = 10 ** rng.uniform(-10, -8)
    # signs s of the constraints s (w_disk - w_ramp) <= g0: top -1, bottom +1 (ramp.py)
    sides = [("top", -1.0, rng.normal() * 1e-4, 10 ** rng.uniform(-10, -8)),
             ("bottom", 1.0, rng.normal() * 1e-4, 10 ** rng.uniform(-10, -8))]
    w_d0 = rng.normal() * 2e-4
    lam = np.array(_solve_lcp(sides, w_d0, c_d, GAP))
    s = np.array([-1.0, 1.0])
    w_disk = w_d0 - c_d * np.dot(s, lam)
    w_ramp = np.array([sides[i][2] + sides[i][3] * s[i] * lam[i] for i in range(2)])
    gap = GAP - s * (w_disk - w_ramp)
    assert np.all(lam >= 0) and np.all(gap >= -1e-15)
    assert np.all(np.abs(lam * gap) <= 1e-15 * (1 + lam))


# --------------------------------------------------------- (e) bad input
def test_negative_gap_is_rejected():
    with pytest.raises(ValueError, match="gap_m"):
        RampContact(-1e-6)


@pytest.mark.parametrize("side", ["top", "bottom"])
def test_unknown_ramp_model_lists_valid_names(side):
    with pytest.raises(ValueError, match=rf"{side}: unknown ramp model 'elastic'; valid names: deformable, none, rigid"):
        RampContact(GAP, **{side: "elastic"})


def test_registry_builds_every_model_by_name():
    assert isinstance(make_ramp("none"), NoRamp)
    assert isinstance(make_ramp("rigid"), RigidRamp)
    ramp = make_ramp("deformable", mass_kg=1e-5)
    assert isinstance(ramp, DeformableRamp) and ramp.M[0, 0] == 1e-5
    assert sorted(RAMP_MODELS) == ["deformable", "none", "rigid"]
    with pytest.raises(ValueError, match="valid names"):
        make_ramp("soft")


def test_unknown_scheme_lists_valid_schemes():
    with pytest.raises(ValueError, match="impulse, reference"):
        RampContact(GAP, scheme="penalty")


def test_single_dof_ramp_matches_its_definition():
    # k = (2 pi f)^2 m, c = 2 zeta (2 pi f) m (DeformableRamp.single_dof docstring)
    r = DeformableRamp.single_dof(2e-6, 20e3, 0.03)
    w = 2 * math.pi * 20e3
    assert r.K[0, 0] == pytest.approx(w * w * 2e-6) and r.C[0, 0] == pytest.approx(2 * 0.03 * w * 2e-6)


@pytest.mark.parametrize("kwargs,msg", [(dict(mass_kg=0.0), "mass_kg"), (dict(frequency_hz=-1.0), "frequency_hz"),
                                        (dict(damping_ratio=-0.1), "damping_ratio"),
                                        (dict(mass_kg="heavy"), "mass_kg")],
                         ids=["zero_mass", "negative_frequency", "negative_damping", "string_mass"])
def test_single_dof_ramp_rejects_bad_parameters(kwargs, msg):
    with pytest.raises(ValueError, match=msg):
        DeformableRamp.single_dof(**kwargs)


def test_trial_rejects_bad_inputs_and_commit_checks_order():
    contact = RampContact(GAP, top="deformable")
    with pytest.raises(ValueError, match="disk_compliance_m_per_n"):
        contact.trial(1000, 0.0, 0.0, 0.0, -1.0)
    with pytest.raises(ValueError, match="dt_ns"):
        contact.trial(1e-6, 0.0, 0.0, 0.0, 1e-9)
    with pytest.raises(ValueError, match="disk_disp_m"):
        contact.trial(1000, 0.0, float("nan"), 0.0, 1e-9)
    t1 = contact.trial(1000, 0.0, 0.0, 0.0, 1e-9)
    contact.commit(t1)
    with pytest.raises(ValueError, match="commit the trial of the current step"):
        contact.commit(t1)


def test_rigid_contact_without_compliance_cannot_be_enforced():
    contact = RampContact(GAP, top="rigid")
    with pytest.raises(ValueError, match="compliances are zero"):
        contact.trial(1000, 0.0, -2 * GAP, 0.0, 0.0)  # 2 g0 toward the slider: into the top ramp


@pytest.mark.parametrize("w_disk_m,engaged", [(-2 * GAP, True), (2 * GAP, False)],
                         ids=["toward_slider_engages", "away_from_slider_free"])
def test_default_contact_is_a_rigid_top_ramp_on_the_slider_side(w_disk_m, engaged):
    # defaults top="rigid", bottom="none": only a disk moving toward the slider (-z) is stopped.
    # Expected lam = (w_top_free - w_disk_free - g0) / (c_d + c_r) with w_top = c_r = 0
    # (ramp.py, "Distributed (Schur-complement) solve"), force on the disk +lam_top.
    c_d = 1e-9
    contact = RampContact(GAP)
    assert isinstance(contact.top, RigidRamp) and isinstance(contact.bottom, NoRamp)
    t = contact.trial(1000, 0.0, w_disk_m, 0.0, c_d)
    assert t.lam_bottom_n == 0.0 and math.isinf(t.gap_bottom_m)
    if engaged:
        lam = (0.0 - w_disk_m - GAP) / c_d
        assert t.lam_top_n == pytest.approx(lam, rel=1e-12)
        assert t.force_on_disk_n == pytest.approx(lam, rel=1e-12) and t.force_on_top_ramp_n == -t.lam_top_n
        assert t.disk_disp_m == pytest.approx(-GAP, rel=1e-12)  # w_top - w_disk = g0: on the ramp
        assert abs(t.gap_top_m) <= 1e-12 * GAP
    else:
        assert t.lam_top_n == 0.0 and t.force_on_disk_n == 0.0 and t.converged
        assert t.gap_top_m == pytest.approx(3 * GAP, rel=1e-12)  # g0 - (w_top - w_disk) = g0 + 2 g0


def test_no_ramps_never_constrain():
    contact = RampContact(GAP, top="none", bottom="none")
    t = contact.trial(1000, 0.0, 5 * GAP, 0.0, 1e-9)
    assert t.converged and t.lam_top_n == t.lam_bottom_n == 0.0 and math.isinf(t.gap_top_m)
