"""Spinning-disk finite element model (dissertation section 2.2.1, eqs. 2.1-2.13).

Sources of the expected numbers
-------------------------------
* Exact Kirchhoff frequencies of the annular plate clamped at r = b and free at r = a: the
  Bessel-function characteristic determinant (Vogel and Skinner, J. Appl. Mech. 32 (1965)
  926-931; Leissa, "Vibration of Plates", NASA SP-160 (1969), sec. 2.2), root-found in
  test/_annular_plate_exact.py.
* Published table: Blevins, "Formulas for Natural Frequency and Mode Shape" (1979), annular
  plate, inner edge clamped, outer edge free, nu = 0.3, b/a = 0.5: lambda^2 = omega a^2
  sqrt(rho h / D) = 13.0, 13.3, 14.7, 18.5 for 0, 1, 2, 3 nodal diameters, no nodal circle.
* Rotating disk in-plane solution: Lame-type closed form, checked here against eq. 2.4 itself.
* Stationary-frame split: substituting theta -> theta - Omega t in eq. 2.1 shows that a
  rotating-frame mode of frequency f_r with n nodal diameters is seen at f_r +- n Omega/2pi.
* Southwell: f^2 = f0^2 + lambda (Omega / 2 pi)^2 (Lamb and Southwell 1921; reference [31]).
"""
import time

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp

from _annular_plate_exact import frequency_parameters
from hdd_sim_ros.core.structure.structural_model import rayleigh_coefficients
from hdd_sim_ros.core.structure.disk import (DiskParams, assemble_disk, build_disk, clamped,
                                              membrane_resultants, point_operator)
from hdd_sim_ros.core.structure.disk_modes import disk_modes, quadratic_modes, rotating_frame_modes

NU = 0.3
UNIT_PLATE = dict(outer_radius_m=1.0, thickness_m=0.01, youngs_modulus_pa=70e9, density_kg_m3=2700.0,
                  poisson=NU, rpm=0.0)


def _lambda2(params, n_modes=12):
    """{(n, m): lambda^2} of the stationary clamped-free plate (first of each label)."""
    scale = np.sqrt(params.density_kg_m3 * params.thickness_m / params.flexural_rigidity_nm)
    out = {}
    for mode in rotating_frame_modes(assemble_disk(params), n_modes):
        out.setdefault((mode.nodal_diameters, mode.nodal_circles), 2 * np.pi * mode.freq_hz * scale)
    return out


@pytest.fixture(scope="module")
def fem_lambda2():
    return {ratio: _lambda2(DiskParams(clamp_radius_m=ratio, n_radial=8, n_theta=32, **UNIT_PLATE), 16)
            for ratio in (0.3, 0.5)}


@pytest.mark.slow
@pytest.mark.parametrize("n", [0, 1, 2, 3], ids=lambda n: f"n={n}")
@pytest.mark.parametrize("ratio", [0.3, 0.5], ids=lambda r: f"b/a={r}")
def test_stationary_plate_matches_exact_kirchhoff(fem_lambda2, ratio, n):
    """Source: exact Bessel determinant (see module docstring). Tolerance 1 % (issue); the
    8 x 32 mesh is in fact within 0.05 %."""
    exact = frequency_parameters(ratio, n, NU)[0]
    assert fem_lambda2[ratio][(n, 0)] == pytest.approx(exact, rel=0.01)


@pytest.mark.slow
@pytest.mark.parametrize("n, table", [(0, 13.0), (1, 13.3), (2, 14.7), (3, 18.5)], ids=lambda v: str(v))
def test_stationary_plate_matches_blevins_table(fem_lambda2, n, table):
    """Source: Blevins (1979), b/a = 0.5, nu = 0.3 (3 significant figures). Tolerance 1 %.
    The exact determinant also reproduces the table to its rounding (0.5 %)."""
    assert fem_lambda2[0.5][(n, 0)] == pytest.approx(table, rel=0.01)
    assert frequency_parameters(0.5, n, NU)[0] == pytest.approx(table, rel=0.005)


@pytest.mark.slow
@pytest.mark.parametrize("n", [0, 1], ids=lambda n: f"n={n}")
def test_one_nodal_circle_modes_match_exact_second_root(fem_lambda2, n):
    """Nodal-circle labelling and higher modes: (n, 1) against the second root of the exact
    determinant, b/a = 0.3 (lambda^2 ~ 42.6 and 44.6). Tolerance 1 %."""
    exact = frequency_parameters(0.3, n, NU, count=2, lam_max=60.0)[1]
    assert fem_lambda2[0.3][(n, 1)] == pytest.approx(exact, rel=0.01)


def test_disk_at_rest_has_standing_modes_equal_to_rotating_frame():
    """Omega = 0: G = 0 and K_Omega2 = K_c = 0, so both analyses solve K q = omega^2 M q and
    every mode is standing. Tolerance 1e-8 relative."""
    p = DiskParams(rpm=0.0, n_radial=4, n_theta=16)
    a = disk_modes(clamped(build_disk(p)), 8)
    b = rotating_frame_modes(assemble_disk(p), 8)
    assert all(x.direction == "standing" for x in a)
    assert [x.freq_hz for x in a] == pytest.approx([x.freq_hz for x in b], rel=1e-8)


def _observed_order(h, err):
    return np.polyfit(np.log(h), np.log(err), 1)[0]


def test_radial_refinement_converges_with_fourth_order():
    """Cubic Hermite elements: eigenvalue error O(h^{2(p-1)}) = O(h^4) (Strang and Fix, An
    Analysis of the Finite Element Method, 1973, ch. 6). The (0,0) mode is axisymmetric, so the
    theta mesh is exact for it and only the radial error remains. Observed order from a log-log
    fit over n_radial = 3..8 must exceed 3.3 and the error decrease monotonically."""
    exact = frequency_parameters(0.3, 0, NU)[0]
    nr = np.array([3, 4, 6, 8])
    err = np.array([abs(_lambda2(DiskParams(clamp_radius_m=0.3, n_radial=int(k), n_theta=8, **UNIT_PLATE), 4)
                        [(0, 0)] / exact - 1) for k in nr])  # 4 modes: (1,0) lies below (0,0) at b/a = 0.3
    assert np.all(np.diff(err) < 0)
    assert _observed_order(1.0 / nr, err) > 3.3


@pytest.mark.slow
def test_angular_refinement_converges_with_fourth_order():
    """Same theory in theta, for the (3,0) mode on a fine radial mesh (n_radial = 12, whose own
    error is ~1e-5): n_theta = 12, 16, 24, 32; observed order > 3.3."""
    exact = frequency_parameters(0.3, 3, NU)[0]
    nt = np.array([12, 16, 24, 32])
    err = np.array([abs(_lambda2(DiskParams(clamp_radius_m=0.3, n_radial=12, n_theta=int(k), **UNIT_PLATE), 10)
                        [(3, 0)] / exact - 1) for k in nt])
    assert np.all(np.diff(err) < 0)
    assert _observed_order(2 * np.pi / nt, err) > 3.3


def test_membrane_resultants_solve_eq_2_4_with_clamp_and_free_edge():
    """Source: eq. 2.4 (times r: d(r q_r)/dr - q_t + rho h Omega^2 r^2 = 0), u(r_i) = 0 with
    u = r eps_t = r (q_t - nu q_r) / (E h) (plane stress), q_r(r_o) = 0. Tolerance: central
    differences of the closed form, relative 1e-7 of rho h Omega^2 r_o^2."""
    p = DiskParams(rpm=7200)
    om = p.omega_rad_s
    r = np.linspace(p.clamp_radius_m, p.outer_radius_m, 201)
    q_r, q_t = membrane_resultants(r, p, om)
    dr = 1e-7
    qp, _ = membrane_resultants(r + dr, p, om)
    qm, _ = membrane_resultants(r - dr, p, om)
    residual = ((r + dr) * qp - (r - dr) * qm) / (2 * dr) - q_t + p.density_kg_m3 * p.thickness_m * om**2 * r**2
    scale = p.density_kg_m3 * p.thickness_m * om**2 * p.outer_radius_m**2
    assert np.max(np.abs(residual)) < 1e-6 * scale
    u_i = p.clamp_radius_m * (q_t[0] - p.poisson * q_r[0]) / (p.youngs_modulus_pa * p.thickness_m)
    assert abs(u_i) < 1e-12 * p.clamp_radius_m * scale
    assert abs(q_r[-1]) < 1e-9 * scale
    assert np.all(q_r[:-1] > 0)  # spinning puts the disk in radial tension


@pytest.fixture(scope="module")
def spinning_modes():
    out = {}
    for rpm in (5400.0, 15000.0):
        out[rpm] = (disk_modes(clamped(build_disk(DiskParams(rpm=rpm))), 16),
                    rotating_frame_modes(assemble_disk(DiskParams(rpm=rpm)), 12))
    return out


def _first(modes, n, m, direction):
    return next(x.freq_hz for x in modes if (x.nodal_diameters, x.nodal_circles, x.direction) == (n, m, direction))


@pytest.mark.slow
@pytest.mark.parametrize("n", [1, 2, 3, 4], ids=lambda n: f"n={n}")
@pytest.mark.parametrize("rpm", [5400.0, 15000.0], ids=lambda r: f"rpm={r:.0f}")
def test_forward_backward_split_is_2n_times_spin_frequency(spinning_modes, rpm, n):
    """Source: eq. 2.1 under theta -> theta - Omega t: f = f_r +- n Omega / 2pi, so the pair
    splits by 2 n f_rot and its mean is the rotating-frame frequency f_r. The FE model breaks
    this only through the theta discretization, whose frequency error on this mesh is < 1e-3
    (convergence tests); tolerance 1e-3 relative. Forward (travelling with the spin) is the
    higher of the pair."""
    stationary, rotating = spinning_modes[rpm]
    f_fwd, f_bwd = _first(stationary, n, 0, "forward"), _first(stationary, n, 0, "backward")
    f_rot = rpm / 60.0
    assert f_fwd > f_bwd
    assert f_fwd - f_bwd == pytest.approx(2 * n * f_rot, rel=1e-3)
    assert 0.5 * (f_fwd + f_bwd) == pytest.approx(_first(rotating, n, 0, "standing"), rel=1e-3)


@pytest.mark.slow
def test_axisymmetric_mode_is_standing_and_unshifted(spinning_modes):
    """n = 0: no travelling wave, so the stationary and rotating-frame frequencies agree
    (eq. 2.1: w_theta = 0 removes both Omega terms). Tolerance 1e-6 relative."""
    stationary, rotating = spinning_modes[5400.0]
    assert _first(stationary, 0, 0, "standing") == pytest.approx(_first(rotating, 0, 0, "standing"), rel=1e-6)


@pytest.mark.slow
def test_centrifugal_stiffening_follows_southwell():
    """Source: Southwell form f_r^2 = f0^2 + lambda f_rot^2. Rotating-frame frequencies at
    0..15000 rpm; a straight-line fit of f_r^2 against f_rot^2 must have R^2 > 0.9999,
    lambda > 0, and lambda increase with n (n = 0..3, no nodal circle)."""
    m = assemble_disk(DiskParams(rpm=0.0))
    rpms = np.array([0.0, 3000.0, 6000.0, 9000.0, 12000.0, 15000.0])
    f = {n: [] for n in range(4)}
    for rpm in rpms:
        modes = rotating_frame_modes(m, 10, 2 * np.pi * rpm / 60.0)
        for n in range(4):
            f[n].append(_first(modes, n, 0, "standing"))
    x = (rpms / 60.0) ** 2
    lam = []
    for n in range(4):
        y = np.array(f[n]) ** 2
        slope, icpt = np.polyfit(x, y, 1)
        r2 = 1 - np.sum((slope * x + icpt - y) ** 2) / np.sum((y - y.mean()) ** 2)
        assert r2 > 0.9999, f"n={n}: R^2={r2}"
        assert icpt == pytest.approx(f[n][0] ** 2, rel=1e-3)
        lam.append(slope)
    assert lam[0] > 0
    assert np.all(np.diff(lam) > 0), lam


@pytest.mark.parametrize("field, value, words", [
    ("thickness_m", -0.001, "thickness_m"),
    ("clamp_radius_m", 0.0325, "clamp_radius_m"),
    ("clamp_radius_m", 0.05, "smaller than outer_radius_m"),
    ("poisson", 0.5, "poisson"),
    ("n_theta", 6, "n_theta"),
    ("rpm", -1.0, "rpm"),
])
def test_bad_disk_params_name_the_field(field, value, words):
    """Bad input -> ValueError naming the field (project rule)."""
    with pytest.raises(ValueError, match=words):
        DiskParams(**{field: value})


@pytest.fixture(scope="module")
def small():
    p = DiskParams(n_radial=3, n_theta=8, rpm=7200)
    return p, assemble_disk(p)


def test_mass_and_stiffness_symmetric_definite_gyroscopic_skew(small):
    """Weak-form properties (module docstring of disk_element): M SPD, K_bending SPSD with
    only the rigid translation as null space when the clamp ring's w is free (dw/dr = 0 at
    r_i, eq. 2.7, rules out a rigid tilt), SPD once clamped, K_Omega2 symmetric negative
    semidefinite, G skew. Tolerance 1e-12 relative."""
    _, m = small
    dense = lambda A: A.toarray()  # noqa: E731
    M, Kb, Ko, G = (dense(A) for A in (m.M, m.K_bending, m.K_omega2_per_rad2_s2, m.G_per_rad_s))
    Kc = dense(m.K_centrifugal_per_rad2_s2)
    for A in (M, Kb, Ko, Kc):
        assert np.abs(A - A.T).max() <= 1e-12 * np.abs(A).max()
    assert np.abs(G + G.T).max() <= 1e-12 * np.abs(G).max()
    assert sla.eigh(M, eigvals_only=True)[0] > 0
    kb = sla.eigh(Kb, M, eigvals_only=True)
    assert np.all(kb > -1e-9 * kb[-1]) and np.sum(kb < 1e-9 * kb[-1]) == 1  # translation
    assert sla.eigh(Ko, eigvals_only=True)[-1] <= 1e-12 * np.abs(Ko).max()
    keep = np.setdiff1d(np.arange(M.shape[0]), m.clamp)
    assert sla.eigh(Kb[np.ix_(keep, keep)], eigvals_only=True)[0] > 0
    assert sla.eigh(dense(m.stiffness())[np.ix_(keep, keep)], eigvals_only=True)[0] > 0


def test_mass_matrix_integrates_disk_mass(small):
    """Rigid translation w = 1: 1^T M 1 over the w DOFs = rho h pi (r_o^2 - r_i^2) (closed form).
    Tolerance 1e-12 relative (Gauss quadrature of polynomials times r is exact)."""
    p, m = small
    one = np.array([1.0 if d.endswith(".w") else 0.0 for d in m.dof_names])
    mass = p.density_kg_m3 * p.thickness_m * np.pi * (p.outer_radius_m**2 - p.clamp_radius_m**2)
    assert one @ (m.M @ one) == pytest.approx(mass, rel=1e-12)


def test_component_contract_and_rayleigh_damping(small):
    """Component contract (component.py) and eq. 2.11-2.12: C = alpha1 M + alpha2 K_b + G with
    the project's rayleigh_coefficients (2 % at 10 Hz and 50 kHz). Exact (1e-12)."""
    p, m = small
    c = build_disk(p, m)
    assert c.name == "disk" and c.rotating
    clamp = [c.dof_names[k] for k in c.interfaces["clamp"]]
    assert len(clamp) == 2 * p.n_theta and all(d.startswith("r0t") and d[-2:] in (".w", "wt") for d in clamp)
    assert not any(d.startswith("r0t") and d.endswith((".wr", ".wrt")) for d in c.dof_names)  # eq. 2.7
    assert np.allclose(np.hypot(c.coords[:, 0], c.coords[:, 1])[c.interfaces["clamp"]], p.clamp_radius_m)
    a1, a2 = rayleigh_coefficients(0.02, 10.0, 0.02, 50000.0)
    expected = a1 * m.M + a2 * m.K_bending + p.omega_rad_s * m.G_per_rad_s
    assert abs(c.C - expected).max() <= 1e-12 * abs(expected).max()
    cc = clamped(c)
    assert cc.n == c.n - 2 * p.n_theta and "clamp" not in cc.interfaces


def test_point_operator_reproduces_fields_in_the_element_space(small):
    """w = a + b (r - r_i)^3 (cubic in r with dw/dr(r_i) = 0 as eq. 2.7 requires, constant in
    theta) lies in the shape-function space, so the
    interpolated w and dw/dr are exact (1e-12) at any point, also on the clamped component
    (whose missing DOFs are zero: a field with w = dw/dr = 0 at r_i, w = (r - r_i)^2)."""
    p, m = small
    rng = np.random.default_rng(7)
    ri = p.clamp_radius_m

    def dofs(names, f, fr):
        r = {}
        for d in names:
            node, _, kind = d.rpartition(".")
            rad = np.linspace(ri, p.outer_radius_m, p.n_radial + 1)[int(node[1:].split("t")[0])]
            r[d] = f(rad) if kind == "w" else fr(rad) if kind == "wr" else 0.0
        return np.array([r[d] for d in names])

    q = dofs(m.dof_names, lambda r: 2.0 + 5.0 * (r - ri) ** 3, lambda r: 15.0 * (r - ri) ** 2)
    cc = clamped(build_disk(p, m))
    qc = dofs(cc.dof_names, lambda r: (r - ri) ** 2, lambda r: 2 * (r - ri))
    for r, th in zip(rng.uniform(ri, p.outer_radius_m, 5), rng.uniform(-7, 7, 5)):
        w, wr = point_operator(m, r, th) @ q
        assert (w, wr) == pytest.approx((2.0 + 5.0 * (r - ri) ** 3, 15.0 * (r - ri) ** 2), rel=1e-10)
        w, wr = point_operator(cc, r, th) @ qc
        assert (w, wr) == pytest.approx(((r - ri) ** 2, 2 * (r - ri)), rel=1e-10)
    with pytest.raises(ValueError, match="outside the disk"):
        point_operator(m, 2 * p.outer_radius_m, 0.0)


@pytest.mark.slow
def test_sparse_gyroscopic_solver_matches_dense_eigensolver(small):
    """Fast kernel against a dense gold: scipy.linalg.eig of the same first-order pencil.
    Tolerance 1e-8 relative on the 10 lowest frequencies."""
    _, m = small
    keep = np.setdiff1d(np.arange(m.M.shape[0]), m.clamp)
    M, G, K = (A[keep][:, keep] for A in (m.M, m.gyroscopic(), m.stiffness()))
    omega, _ = quadratic_modes(M, G, K, 10)
    n = M.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-K.toarray(), -G.toarray()]])
    B = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), M.toarray()]])
    s = sla.eigvals(A, B)
    gold = np.sort(s.imag[s.imag > 0])[:10]
    assert omega == pytest.approx(gold, rel=1e-8)


@pytest.mark.slow
def test_thirty_production_modes_are_fast():
    """Issue requirement: first 30 modes of the production mesh (8 x 32) well under 10 s
    (about 0.5 s on the 2-core machine)."""
    t0 = time.perf_counter()
    modes = disk_modes(clamped(build_disk(DiskParams())), 30)
    assert time.perf_counter() - t0 < 10.0
    assert len(modes) == 30 and all(np.diff([x.freq_hz for x in modes]) >= 0)
    assert sp.issparse(build_disk(DiskParams()).K)
