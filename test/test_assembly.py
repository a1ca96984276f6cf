"""Assembly by tie elimination (hdd_sim_ros.core.structure.assembly; dissertation eqs. 2.28-2.48).

Expected values: tied masses act as one body, w^2 = sum k / sum m (closed form); a disk on a
fixed rigid hub has the clamped disk's spectrum (eq. 2.7 plus w = 0 at the clamp); a rigid
z translation of free parts stores no strain energy (K r = 0); the average-acceleration
Newmark rule conserves the energy of an undamped linear system exactly up to round-off
(Hughes, The Finite Element Method, 2000, sec. 9.3; tolerance 1e-9 relative).
"""
import numpy as np
import pytest
import scipy.linalg
import scipy.sparse as sp

from hdd_sim_ros.core.integrate.newmark import NewmarkParams, NewmarkSolver
from hdd_sim_ros.core.structure.structural_model import modal_frequencies_hz
from hdd_sim_ros.core.structure.assembly import assemble
from hdd_sim_ros.core.structure.bearings import BearingParams, fdb_coupling
from hdd_sim_ros.core.structure.component import Component
from hdd_sim_ros.core.structure.disk import DiskParams, build_disk, clamped, point_operator
from hdd_sim_ros.core.structure.ties import fix, nodal_tie, rigid_tie

K6 = ("ux", "uy", "uz", "rx", "ry", "rz")
DISK = DiskParams(n_radial=3, n_theta=16, rpm=0.0, damping_ratio=0.0)


def spring_mass(name, m, k, xyz=(0.0, 0.0, 0.0), iface="i"):
    M, K = sp.csr_matrix([[m]]), sp.csr_matrix([[k]])
    return Component(name, M, 0 * M, K, ("a.uz",), np.array([xyz]), {iface: [0]})


def hub_node(mass=0.05, inertia=2e-6, kinds=K6):
    M = sp.diags([mass] * 3 + [inertia] * 3)
    names = tuple(f"c.{k}" for k in kinds)
    return Component("hub", M, 0 * M, 0 * M, names, np.zeros((6, 3)), {"clamp": range(6), "fdb": range(6)},
                     rotating=True)


def test_tied_masses_move_as_one_body():
    """Two spring-mass parts tied at one point: w^2 = (k1 + k2) / (m1 + m2), 1e-12 relative."""
    a, b = spring_mass("a", 0.2, 3e4), spring_mass("b", 0.3, 7e4)
    system = assemble([a, b], ties=[nodal_tie(a, "i", b, "i")])
    assert system.n == 1
    f = modal_frequencies_hz(system.model, 1)[0]
    np.testing.assert_allclose(2 * np.pi * f, np.sqrt(1e5 / 0.5), rtol=1e-12)


def test_chained_ties_are_resolved_by_substitution():
    """c -> b -> a (b is slave and master): one body, w^2 = 1.5e5 / 0.9, 1e-12 relative."""
    a, b, c = spring_mass("a", 0.2, 3e4), spring_mass("b", 0.3, 7e4), spring_mass("c", 0.4, 5e4)
    system = assemble([a, b, c], ties=[nodal_tie(b, "i", c, "i"), nodal_tie(a, "i", b, "i")])
    assert system.n == 1
    np.testing.assert_allclose(2 * np.pi * modal_frequencies_hz(system.model, 1)[0], np.sqrt(1.5e5 / 0.9),
                               rtol=1e-12)


def test_a_dof_constrained_twice_is_rejected_with_its_name():
    a, b = spring_mass("a", 0.2, 3e4), spring_mass("b", 0.3, 7e4)
    with pytest.raises(ValueError, match=r"DOF b\.a\.uz is constrained twice"):
        assemble([a, b], ties=[nodal_tie(a, "i", b, "i")], fixes=[fix(b, "i")])


def test_unknown_part_in_a_tie_lists_the_parts():
    a, b = spring_mass("a", 0.2, 3e4), spring_mass("b", 0.3, 7e4)
    with pytest.raises(ValueError, match=r"no part 'b'; parts: a"):
        assemble([a], ties=[nodal_tie(a, "i", b, "i")])


def test_disk_on_a_fixed_rigid_hub_has_the_clamped_disk_spectrum():
    """Rigid tie of the clamp ring (w, wt) to a fixed hub node == removing those DOFs (1e-9)."""
    disk = build_disk(DISK)
    hub = hub_node()
    system = assemble([disk, hub], ties=[rigid_tie(hub, "clamp", disk, "clamp")], fixes=[fix(hub, "clamp")])
    ref = clamped(disk)
    w_ref = scipy.linalg.eigh(ref.K.toarray(), ref.M.toarray(), eigvals_only=True, subset_by_index=(0, 9))
    f_ref = np.sqrt(w_ref) / (2 * np.pi)
    np.testing.assert_allclose(modal_frequencies_hz(system.model, 10), f_ref, rtol=1e-9)


def test_rigid_z_translation_of_disk_and_hub_stores_no_strain_energy():
    """K r = 0 for the free disk + hub (r = rigid z translation), ||K r|| < 1e-10 ||K|| ||r||."""
    disk = build_disk(DiskParams(n_radial=3, n_theta=16, rpm=7200.0))
    hub = hub_node()
    system = assemble([disk, hub], ties=[rigid_tie(hub, "clamp", disk, "clamp")])
    m = system.model
    Kr = m.K @ m.r
    assert np.linalg.norm(Kr) < 1e-10 * sp.linalg.norm(m.K) * np.linalg.norm(m.r)
    # the hub's uz moves the clamp ring through the tie: w = uz, dw/dr = 0 at r = clamp radius
    row = system.part_rows("disk", point_operator(disk, disk_params_clamp_radius(), 1.0))
    u = np.zeros(m.n)
    u[m.index("hub.c.uz")] = 1e-6
    np.testing.assert_allclose(row @ u, [1e-6, 0.0], atol=1e-18)


def disk_params_clamp_radius():
    return DISK.clamp_radius_m


def test_undamped_assembled_disk_hub_fdb_conserves_energy():
    """Average-acceleration Newmark on disk + hub + FDB (no damping, no spin): energy to 1e-9."""
    disk = build_disk(DISK)
    hub = hub_node()
    M1 = sp.identity(6, format="csr")
    housing = Component("housing", M1, 0 * M1, 0 * M1, hub.dof_names, np.zeros((6, 3)), {"fdb": range(6)})
    p = BearingParams(k_radial_n_m=5e6, k_axial_n_m=5e6, k_tilt_nm_rad=200.0, k_torsion_nm_rad=1.0)
    system = assemble([disk, hub, housing], ties=[rigid_tie(hub, "clamp", disk, "clamp")],
                      fixes=[fix(housing, "fdb")], couplings=[fdb_coupling(housing, hub, "fdb", p)])
    m = system.model
    assert system.varying == () and m.C.nnz == 0
    solver = NewmarkSolver(m.M, m.C, m.K, NewmarkParams(0.25, 0.5))
    rng = np.random.default_rng(4)
    state = solver.initial_state(1e-6 * rng.normal(size=m.n), np.zeros(m.n), np.zeros(m.n))
    e0 = sum(solver.energy(state))
    zero = np.zeros(m.n)
    worst = 0.0
    for _ in range(200):
        state = solver.step(state, 10_000, zero)
        worst = max(worst, abs(sum(solver.energy(state)) - e0) / e0)
    assert worst < 1e-9
