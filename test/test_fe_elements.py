"""Frame and plate elements against closed forms and published plate tables.

Sources
-------
* Euler-Bernoulli cantilever: omega_n = (beta_n L)^2 sqrt(E I / (rho A L^4)) with
  beta_n L = 1.8751, 4.6941, 7.8548 (e.g. Blevins, "Formulas for Natural Frequency and Mode
  Shape", table 8-1); fixed-free rod, axial omega_n = (2n-1) pi/(2L) sqrt(E/rho), torsion
  omega_n = (2n-1) pi/(2L) sqrt(G/rho) for a circular section.
* Simply supported rectangular Kirchhoff plate (Navier): omega_mn = pi^2 (m^2/a^2 + n^2/b^2)
  sqrt(D / (rho h)).
* Cantilever (CFFF) and free (FFFF) square plates, nu = 0.3, frequency parameter
  lambda = omega a^2 sqrt(rho h / D): A. W. Leissa, "The free vibration of rectangular
  plates", J. Sound Vib. 31 (1973) 257-293 (CFFF and FFFF tables, a/b = 1), the same values
  as Leissa, "Vibration of Plates", NASA SP-160 (1969), ch. 4, and as the benchmark SDLS01
  of code_aster (M. V. Barton, J. Appl. Mech. 18 (1951) 129-134):
  CFFF 3.492, 8.525, 21.43, 27.33, 31.11;  FFFF 13.49, 19.79, 24.43, 35.02 (modes 7-10).
  Leissa's Ritz values are upper bounds (36 beam-function terms); converged solutions lie
  a few tenths of a percent lower for the first CFFF mode, hence the 1 % tolerance.
"""
import numpy as np
import pytest
import scipy.linalg as sl
import scipy.sparse.linalg as spla

from hdd_sim_ros.core.structure.frame_element import frame_global_matrices, frame_rotation
from hdd_sim_ros.core.structure.parts_builder import Material, PartBuilder, STEEL, tube_section

STEEL_PLATE = Material(200e9, 0.3, 7800.0)
ALL6 = ("ux", "uy", "uz", "rx", "ry", "rz")


def _freqs_hz(c, count, sigma=None):
    if c.n <= 600:
        w = sl.eigh(c.K.toarray(), c.M.toarray(), eigvals_only=True, subset_by_index=[0, count - 1])
    else:
        w = np.sort(spla.eigsh(c.K.tocsc(), count, c.M.tocsc(), sigma=-1.0, which="LM")[0])
    return np.sqrt(np.abs(w)) / (2 * np.pi)


def _cantilever(ne, L=0.5, direction=(1.0, 2.0, 0.5), r=0.01, r_in=0.0):
    d = np.asarray(direction) / np.linalg.norm(direction)
    b = PartBuilder("beam")
    ids = b.add_nodes([f"n{i}" for i in range(ne + 1)], np.linspace(0, L, ne + 1)[:, None] * d)
    A, Iy, Iz, J = tube_section(r, r_in)
    b.add_frames(ids[:-1], ids[1:], STEEL, A, Iy, Iz, J)
    b.fix(ids[0], ALL6)
    return b.build({}, False, None), (A, Iy, J, L)


def test_frame_element_matrices_symmetric_with_six_rigid_modes():
    """A free element (any orientation) has exactly 6 zero-energy modes; K, M symmetric (1e-12)."""
    K, M = frame_global_matrices([[0.1, -0.2, 0.3]], [[0.4, 0.5, -0.1]], 70e9, 27e9, 1e-4, 2e-9, 3e-9,
                                 4e-9, 2700.0)
    assert np.allclose(K[0], K[0].T, rtol=0, atol=1e-12 * np.abs(K).max())
    assert np.allclose(M[0], M[0].T, rtol=0, atol=1e-12 * np.abs(M).max())
    lam = sl.eigh(K[0], M[0], eigvals_only=True)
    assert np.sum(np.abs(lam) < 1e-8 * lam.max()) == 6


def test_frame_rotation_is_orthonormal():
    """Direction cosines are orthonormal with e1 along the element (1e-12)."""
    R, L = frame_rotation([[0, 0, 0], [1, 1, 1]], [[0, 0, 2], [2, 3, 1]])
    assert np.allclose(np.einsum("eij,ekj->eik", R, R), np.eye(3)[None], atol=1e-12)
    assert np.allclose(R[0, 0], [0, 0, 1]) and np.allclose(L, [2.0, np.sqrt(5.0)])


def test_cantilever_bending_torsion_axial_frequencies():
    """Skewed 3-D cantilever, 16 elements: three bending pairs within 0.05 %, first axial and
    torsion modes within 0.1 % of the closed forms (Euler-Bernoulli, rod, shaft)."""
    c, (A, I, J, L) = _cantilever(16)
    f = _freqs_hz(c, 12)
    E, G, rho = STEEL.E_pa, STEEL.G_pa, STEEL.rho_kg_m3
    fb = np.array([1.8751, 4.6941, 7.8548]) ** 2 * np.sqrt(E * I / (rho * A * L**4)) / (2 * np.pi)
    assert np.allclose(f[[0, 2, 4]], fb, rtol=5e-4) and np.allclose(f[[1, 3, 5]], fb, rtol=5e-4)
    f_ax = np.sqrt(E / rho) / (4 * L)
    f_tor = np.sqrt(G / rho) / (4 * L)
    assert np.min(np.abs(f / f_tor - 1)) < 1e-3
    assert np.min(np.abs(f / f_ax - 1)) < 1e-3


def test_cantilever_bending_converges_at_fourth_order():
    """Hermite beam with consistent mass: eigenvalue error O(h^4) (Strang and Fix, "An Analysis
    of the Finite Element Method", ch. 6: error h^{2(k+1-m)} for cubics, k = 3, m = 2).
    Observed order of the second bending frequency from a log-log fit over 3, 6, 12 elements
    >= 3.7; the exact beta_2 L is the second root of the frequency equation cos x cosh x = -1."""
    from scipy.optimize import brentq
    beta2 = brentq(lambda x: np.cos(x) * np.cosh(x) + 1.0, 4.0, 5.0)
    E, rho = STEEL.E_pa, STEEL.rho_kg_m3
    errs = []
    for ne in (3, 6, 12):
        c, (A, I, J, L) = _cantilever(ne, direction=(0, 0, 1))
        f2 = _freqs_hz(c, 4)[2]
        exact = beta2**2 * np.sqrt(E * I / (rho * A * L**4)) / (2 * np.pi)
        errs.append(abs(f2 / exact - 1))
    order = -np.polyfit(np.log([3, 6, 12]), np.log(errs), 1)[0]
    assert order >= 3.7


def _square_plate(n, bc, a=1.0, h=0.01, membrane=False):
    b = PartBuilder("plate")
    x = np.linspace(0, a, n + 1)
    X, Y = np.meshgrid(x, x, indexing="ij")
    ids = b.add_nodes([f"n{i}" for i in range(X.size)],
                      np.c_[X.ravel(), Y.ravel(), np.zeros(X.size)]).reshape(n + 1, n + 1)
    quads = np.stack([ids[:-1, :-1], ids[1:, :-1], ids[1:, 1:], ids[:-1, 1:]], -1).reshape(-1, 4)
    b.add_plates(quads, h, STEEL_PLATE, membrane)
    if bc == "SSSS":   # hard simple support: w and the tangential rotation fixed
        b.fix(ids[[0, -1], :].ravel(), ("uz", "rx"))
        b.fix(ids[:, [0, -1]].ravel(), ("uz", "ry"))
    elif bc == "CFFF":
        b.fix(ids[0, :], ("uz", "rx", "ry"))
    c = b.build({}, False, None)
    D = STEEL_PLATE.E_pa * h**3 / (12 * (1 - STEEL_PLATE.nu**2))
    to_lambda = 2 * np.pi * a**2 * np.sqrt(STEEL_PLATE.rho_kg_m3 * h / D)
    return c, to_lambda


@pytest.mark.slow
def test_simply_supported_plate_converges_at_second_order():
    """SSSS square plate (h/a = 0.01): omega_11 from Navier's closed form; error of the
    MITC4 element decays at second order (observed order from a log-log fit over 4, 8, 16
    elements per side: 1.8 .. 2.3) and is below 0.5 % at 16 x 16."""
    exact = np.pi**2 * 2
    errs = []
    for n in (4, 8, 16):
        c, lam = _square_plate(n, "SSSS")
        errs.append(abs(_freqs_hz(c, 1)[0] * lam / exact - 1))
    order = -np.polyfit(np.log([4, 8, 16]), np.log(errs), 1)[0]
    assert 1.8 <= order <= 2.3
    assert errs[-1] < 5e-3


def test_simply_supported_plate_higher_modes():
    """SSSS square, 16 x 16: modes (1,2)/(2,1), (2,2) within 2 % of Navier (pi^2 * 5, pi^2 * 8)."""
    c, lam = _square_plate(16, "SSSS")
    f = _freqs_hz(c, 4) * lam
    assert np.allclose(f[1:4], np.pi**2 * np.array([5, 5, 8]), rtol=0.02)


@pytest.mark.slow
def test_cantilever_plate_matches_leissa():
    """CFFF square plate, nu = 0.3, 16 x 16 MITC4: five lowest lambda within 1 % of Leissa
    (1973) / NASA SP-160: 3.492, 8.525, 21.43, 27.33, 31.11; mesh self-convergence
    (differences 4->8->16) of mode 1 shows an observed order >= 1.5 (theory 2)."""
    leissa = np.array([3.492, 8.525, 21.43, 27.33, 31.11])
    lams = []
    for n in (4, 8, 16):
        c, lam = _square_plate(n, "CFFF")
        lams.append(_freqs_hz(c, 5) * lam)
    assert np.allclose(lams[-1], leissa, rtol=0.01)
    d1, d2 = abs(lams[0][0] - lams[1][0]), abs(lams[1][0] - lams[2][0])
    assert np.log2(d1 / d2) >= 1.5


@pytest.mark.slow
@pytest.mark.parametrize("membrane,rigid", [(False, 3), (True, 6)])
def test_free_plate_has_only_rigid_modes_and_matches_leissa(membrane, rigid):
    """FFFF square plate, 12 x 12: exactly 3 (bending) or 6 (with membrane) zero modes -- no
    spurious hourglass modes -- and the first four elastic lambda within 1.5 % of Leissa
    (1973): 13.49, 19.79, 24.43, 35.02."""
    c, lam = _square_plate(12, "FFFF", membrane=membrane)
    f = _freqs_hz(c, rigid + 4) * lam
    assert np.all(f[:rigid] < 1e-3 * f[rigid]) and f[rigid] > 10.0
    assert np.allclose(f[rigid:], [13.49, 19.79, 24.43, 35.02], rtol=0.015)


def test_plate_rejects_bad_geometry():
    """Clockwise node order and non-positive thickness raise ValueError naming the fix."""
    from hdd_sim_ros.core.structure.plate_element import plate_matrices
    cw = np.array([[[0, 0], [0, 1], [1, 1], [1, 0]]], float)
    with pytest.raises(ValueError, match="counter-clockwise"):
        plate_matrices(cw, 0.01, 1e9, 0.3, 1e3)
    with pytest.raises(ValueError, match="thickness"):
        plate_matrices(cw[:, ::-1], -0.01, 1e9, 0.3, 1e3)
