"""Modal stiffness and damping from identified modes (reference 6.3, Figs. 6.14-6.17).

Source of every expected number: a 3-DOF linear system M q'' + C q' + K q = 0 chosen here
(seeded), sampled exactly through the matrix exponential of its state-space form; the ERA
model of its free response and the mass matrix must give back K and C (round-off of the
SVD: 1e-7 relative), and for proportional damping the classical modal stiffness
k_r = omega_r^2 m_r of each real mode (to 1e-7).
"""
import numpy as np
import pytest
from scipy.linalg import expm

from hdd_sim_ros.core.airbearing.dynamics.modal_id import modes_of, realize
from hdd_sim_ros.core.airbearing.dynamics.modal_stiffness import modal_parameters, physical_matrices, real_shape

DT = 2e-7
"""Sampling of the free response (s): ~25 samples a period of the fastest mode (~200 kHz)."""


def _free_response(M, C, K, q0, steps=150):
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    step = expm(A * DT)
    x = np.r_[q0, np.zeros(n)]
    out = np.empty((steps, n))
    for k in range(steps):
        out[k] = x[:n]
        x = step @ x
    return out


def _system(rng, proportional):
    """A slider-like 3-DOF system: mass 1.6 mg, inertias of a femto block, air-bearing-like
    stiffness (frequencies ~100-300 kHz), non-symmetric unless ``proportional``."""
    M = np.diag([1.6e-6, 9.6e-14, 6.5e-14])
    w = 2 * np.pi * np.array([120e3, 180e3, 300e3])
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    Ms = np.sqrt(M)
    K = Ms @ Q @ np.diag(w**2) @ Q.T @ Ms   # mass-normalized modes Q, frequencies w
    if proportional:
        return M, 0.02 / w[0] * K + 0.01 * w[0] * M, K
    K = K + 0.05 * Ms @ rng.normal(size=(3, 3)) @ Ms * w[0] ** 2
    C = Ms @ (0.02 * w[1] * np.eye(3) + 0.01 * w[1] * rng.normal(size=(3, 3))) @ Ms
    return M, C, K


@pytest.mark.parametrize("proportional", [True, False], ids=["proportional", "general"])
def test_identified_modes_give_back_stiffness_and_damping(proportional):
    rng = np.random.default_rng(13)
    M, C, K = _system(rng, proportional)
    y = _free_response(M, C, K, q0=rng.normal(size=3) * np.array([1e-9, 1e-5, 1e-5]))
    model = realize(y, DT, order=6)
    K_id, C_id = physical_matrices(model.poles, model.shapes, M)
    assert np.linalg.norm(K_id - K) / np.linalg.norm(K) < 1e-7
    assert np.linalg.norm(C_id - C) / np.linalg.norm(C) < 1e-7


def test_modal_stiffness_of_real_modes_is_omega_squared_times_mass():
    rng = np.random.default_rng(7)
    M, C, K = _system(rng, proportional=True)
    model = realize(_free_response(M, C, K, q0=np.array([1e-9, 1e-5, -1e-5])), DT, order=6)
    K_id, C_id = physical_matrices(model.poles, model.shapes, M)
    for mode in modes_of(model):
        p = modal_parameters(real_shape(mode.shape), M, K_id, C_id)
        assert p.stiffness_n_m == pytest.approx((2 * np.pi * mode.frequency_hz) ** 2 * p.mass_kg, rel=1e-7)
        assert p.damping_n_s_m > 0


def test_negative_stiffness_is_seen():
    """A system with one statically unstable direction (a real pole > 0): its mode's modal
    stiffness comes out negative, the others' positive."""
    M = np.diag([1.0, 2.0, 3.0])
    K = np.diag([4e10, -1e10, 9e10])
    C = np.diag([2e3, 1e3, 3e3])
    model = realize(_free_response(M, C, K, q0=np.array([1.0, 1e-3, 1.0]), steps=100), DT, order=6)
    K_id, C_id = physical_matrices(model.poles, model.shapes, M)
    assert np.allclose(K_id, K, rtol=1e-6, atol=1e-6 * 9e10)
    signs = [np.sign(modal_parameters(e, M, K_id, C_id).stiffness_n_m) for e in np.eye(3)]
    assert signs == [1.0, -1.0, 1.0]


def test_missing_mode_is_refused():
    with pytest.raises(ValueError, match="need 2n = 6 poles"):
        physical_matrices(np.ones(4, complex), np.ones((3, 4), complex), np.eye(3))
