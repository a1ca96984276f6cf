"""FDB and ball-bearing couplings (hdd_sim_ros.core.structure.bearings; eqs. 2.18, 2.22, 2.38-2.47).

Expected values are closed forms: the single-DOF oscillator w = sqrt(k/m); the lateral
stiffness of N evenly spaced radial springs 2k/N, sum (2k/N) cos^2(theta_i) = k (N >= 3);
the tilt stiffness of N axial springs k_a/N on a ring of radius R, k_a R^2 / 2, reduced to
k_a R^2 cos^2(pi/N) / 2 when every stationary node sits half-way between two rotating
nodes (linear interpolation of eq. 2.39 puts the point on the chord).
"""
import numpy as np
import pytest
import scipy.sparse as sp

from hdd_sim_ros.core.structure.structural_model import modal_frequencies_hz
from hdd_sim_ros.core.structure.assembly import assemble
from hdd_sim_ros.core.structure.bearings import BearingParams, bearing_coupling, rotation_z
from hdd_sim_ros.core.structure.component import Component
from hdd_sim_ros.core.structure.ties import fix, rigid_tie

K6 = ("ux", "uy", "uz", "rx", "ry", "rz")
P = BearingParams(k_radial_n_m=2.0e6, k_axial_n_m=5.0e6, k_tilt_nm_rad=30.0, k_torsion_nm_rad=1.0,
                  c_radial_n_s_m=10.0, c_axial_n_s_m=20.0)
MASS, JXX, JZZ = 0.01, 2e-7, 3e-7   # kg, kg m^2


def node_part(name, mass_diag, kinds=K6, iface="b", xyz=(0.0, 0.0, 0.0)):
    names = tuple(f"c.{k}" for k in kinds)
    M = sp.diags(mass_diag)
    return Component(name, M, 0 * M, 0 * M, names, np.tile(xyz, (len(kinds), 1)), {iface: range(len(kinds))})


def ring_part(name, n, radius, offset_rad=0.0, mass=0.0):
    th = offset_rad + 2 * np.pi * np.arange(n) / n
    names, xyz = [], []
    for i, t in enumerate(th):
        for k in ("ux", "uy", "uz"):
            names.append(f"f{i}.{k}")
            xyz.append((radius * np.cos(t), radius * np.sin(t), 0.0))
    M = mass * sp.identity(3 * n)
    return Component(name, M, 0 * M, 0 * M, tuple(names), np.array(xyz), {"fdb": range(3 * n)})


@pytest.mark.parametrize("angle", [0.0, 0.3])
def test_axis_bearing_gives_single_dof_frequencies_at_any_angle(angle):
    """Rotating node on a grounded bearing: f = sqrt(k/m)/(2 pi) per direction, 1e-9 relative."""
    housing = node_part("housing", np.ones(6))
    hub = node_part("hub", [MASS, MASS, MASS, JXX, JXX, JZZ])
    cp = bearing_coupling("fdb", housing, "b", hub, "b", P, angle_rad=angle)
    system = assemble([housing, hub], fixes=[fix(housing, "b")], couplings=[cp])
    assert cp.constant and system.varying == ()
    f = modal_frequencies_hz(system.model, 6)
    expected = np.sort([np.sqrt(P.k_radial_n_m / MASS)] * 2 + [np.sqrt(P.k_axial_n_m / MASS)]
                       + [np.sqrt(P.k_tilt_nm_rad / JXX)] * 2 + [np.sqrt(P.k_torsion_nm_rad / JZZ)]) / (2 * np.pi)
    np.testing.assert_allclose(f, expected, rtol=1e-9)


def _ring_system(offset_rad, angle):
    n, R = 8, 0.002
    housing = ring_part("housing", n, R)
    ring = ring_part("hubring", n, R, offset_rad=offset_rad)
    hub = node_part("hub", [MASS, MASS, MASS, JXX, JXX, JZZ], iface="clamp")
    cp = bearing_coupling("fdb", housing, "fdb", ring, "fdb", P, angle_rad=angle)
    tie = rigid_tie(hub, "clamp", ring, "fdb")
    return assemble([housing, ring, hub], ties=[tie], fixes=[fix(housing, "fdb")], couplings=[cp]), n, R


@pytest.mark.parametrize("offset_steps, angle", [(0.0, 0.0), (0.5, 0.0), (0.0, 2 * np.pi / 16), (0.25, 1.1)])
def test_ring_bearing_lateral_and_axial_stiffness_equal_the_totals(offset_steps, angle):
    """Lateral sum (2k/N) cos^2 = k and axial k_a, whatever the relative angle (1e-12 relative)."""
    system, n, R = _ring_system(offset_steps * 2 * np.pi / 8, angle)
    K = system.model.K.toarray()
    idx = [system.model.index(f"hub.c.{k}") for k in ("ux", "uy", "uz")]
    np.testing.assert_allclose(np.diag(K)[idx], [P.k_radial_n_m, P.k_radial_n_m, P.k_axial_n_m], rtol=1e-12)


@pytest.mark.parametrize("half_pitch", [False, True])
def test_ring_bearing_tilt_stiffness_follows_the_interpolation(half_pitch):
    """k_tilt = k_a R^2 / 2 aligned; k_a R^2 cos^2(pi/N) / 2 half a pitch off (eq. 2.39), 1e-12."""
    n = 8
    system, n, R = _ring_system(np.pi / n if half_pitch else 0.0, 0.0)
    K = system.model.K.toarray()
    i = system.model.index("hub.c.rx")
    expected = P.k_axial_n_m * R**2 / 2 * (np.cos(np.pi / n) ** 2 if half_pitch else 1.0)
    np.testing.assert_allclose(K[i, i], expected, rtol=1e-12)


def test_time_varying_bearing_equals_the_constant_one_at_the_same_angle():
    """A callable angle gives a TimeVaryingBlock whose value at t equals the constant block at theta(t)."""
    housing, ring = ring_part("housing", 8, 0.002), ring_part("ring", 8, 0.002, mass=1e-3)
    omega = 2 * np.pi * 90.0
    moving = bearing_coupling("fdb", housing, "fdb", ring, "fdb", P, angle_rad=lambda t: omega * t)
    assert not moving.constant
    t = 1.234e-3
    fixed = bearing_coupling("fdb", housing, "fdb", ring, "fdb", P, angle_rad=omega * t)
    for a, b in zip(moving.coefficients(t), fixed.coefficients(0.0)):
        np.testing.assert_allclose(a, b, rtol=1e-14, atol=1e-9)


def test_bearing_block_is_symmetric_and_carries_no_rigid_translation():
    """K_b = G^T Kd G: symmetric, and a common translation of both units gives zero force (1e-9 N/m)."""
    housing, ring = ring_part("housing", 8, 0.002), ring_part("ring", 8, 0.002)
    C, K = bearing_coupling("fdb", housing, "fdb", ring, "fdb", P, angle_rad=0.37).coefficients(0.0)
    np.testing.assert_allclose(K, K.T, atol=1e-9)
    assert np.linalg.eigvalsh(K).min() > -1e-6 * P.k_axial_n_m
    rng = np.random.default_rng(3)
    d = rng.normal(size=3)
    u = np.concatenate([np.tile(d, 8), np.tile(rotation_z(0.37).T @ d, 8)])   # ring DOFs in its own frame
    assert np.abs(K @ u).max() < 1e-9 * P.k_axial_n_m


def test_bearing_params_reject_negative_values_naming_the_field():
    with pytest.raises(ValueError, match=r"BearingParams.k_axial_n_m must be a finite number >= 0"):
        BearingParams(k_radial_n_m=1.0, k_axial_n_m=-1.0)


def _axis_part(name, nodes):
    """Massless part of axis nodes {node: (z, kinds)} with interface 'fdb' = all of them."""
    names, xyz = [], []
    for node, (z, kinds) in nodes.items():
        for k in kinds:
            names.append(f"{node}.{k}")
            xyz.append((0.0, 0.0, z))
    Z = sp.csr_matrix((len(names), len(names)))
    return Component(name, Z, Z, Z, tuple(names), np.array(xyz), {"fdb": range(len(names))})


@pytest.mark.parametrize("angle", [0.0, 0.8])
def test_two_journals_and_a_thrust_plate_give_lateral_axial_and_tilt_totals(angle):
    """Journals (ux, uy) at z = +-L/2 and a thrust plate (uz, rx, ry): lateral k_r, axial k_a,
    tilt k_r L^2 / 4 + k_tilt (two springs k_r/2 at arm L/2), 1e-12 relative."""
    L = 0.003
    nodes = {"j1": (-L / 2, ("ux", "uy")), "j2": (L / 2, ("ux", "uy")), "t": (-0.004, ("uz", "rx", "ry"))}
    housing, shaft = _axis_part("housing", nodes), _axis_part("shaft", nodes)
    hub = node_part("hub", [MASS, MASS, MASS, JXX, JXX, JZZ], iface="clamp")
    cp = bearing_coupling("fdb", housing, "fdb", shaft, "fdb", P, angle_rad=angle)
    system = assemble([housing, shaft, hub], ties=[rigid_tie(hub, "clamp", shaft, "fdb")],
                      fixes=[fix(housing, "fdb")], couplings=[cp])
    K = system.model.K.toarray()
    d = [K[i, i] for i in (system.model.index(f"hub.c.{k}") for k in ("ux", "uy", "uz", "rx", "ry"))]
    tilt = P.k_radial_n_m * L**2 / 4 + P.k_tilt_nm_rad
    np.testing.assert_allclose(d, [P.k_radial_n_m, P.k_radial_n_m, P.k_axial_n_m, tilt, tilt], rtol=1e-12)
