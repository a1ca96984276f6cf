"""Stiffness and damping of the air bearing from its identified modes (reference section 6.3,
Figs. 6.14, 6.16, 6.17: the stiffness of each mode; negative stiffness is instability).

The slider with its film, linearized about the steady flight, is taken to be the 3-DOF
system ``M q'' + C q' + K q = f`` (Zeng and Bogy's identification of the air bearing). Its
state-space form x = (q, q') has the matrix::

    A = [[0, I], [-M^-1 K, -M^-1 C]]

whose eigenvalues are the 2n poles lambda_r and whose eigenvectors are (psi_r, lambda_r psi_r),
psi_r the mode's shape in q. So with the identified poles and shapes (every pole of an order
2n ERA model, :func:`.modal_id.realize`) and the known mass matrix M::

    V = [[Psi], [Psi Lambda]],   A = V Lambda V^-1,   K = -M A_21,   C = -M A_22

(real to round-off: the poles come in conjugate pairs). The modal mass, stiffness and
damping of mode r are the quadratic forms of its real shape phi_r (the shape turned to its
largest component's phase, real part)::

    m_r = phi^T M phi,   k_r = phi^T K phi,   c_r = phi^T C phi

(K and C of the film are not symmetric: the forms see their symmetric parts). For real
modes of a symmetric system this is the classical modal stiffness, k_r = omega_r^2 m_r.
A negative k_r (the film pushes the slider further the way it moved) or c_r (it feeds the
motion energy) marks an unstable design.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ModalParameters:
    """mass_kg, stiffness_n_m, damping_n_s_m of one mode, per unit of its real shape."""

    mass_kg: float
    stiffness_n_m: float
    damping_n_s_m: float


def physical_matrices(poles, shapes, M):
    """(K, C) of ``M q'' + C q' + K q = f`` from every pole and its shape (module docstring).

    Parameters
    ----------
    poles : (2n,) complex continuous poles, 1/s
    shapes : (n, 2n) complex shape of each pole in the coordinates of M (any scale)
    M : (n, n) mass matrix

    Returns
    -------
    K : (n, n) stiffness (force per unit of q); C : (n, n) damping (force per unit of q')
    """
    lam = np.asarray(poles, complex)
    psi = np.asarray(shapes, complex)
    M = np.asarray(M, float)
    n = M.shape[0]
    if psi.shape != (n, 2 * n) or lam.shape != (2 * n,):
        raise ValueError(f"physical_matrices: need 2n = {2 * n} poles with their {n}-component shapes, got "
                         f"{lam.shape[0]} poles and shapes {psi.shape}")
    V = np.vstack([psi, psi * lam[None, :]])
    try:
        A = np.linalg.solve(V.T, (V * lam[None, :]).T).T   # V Lambda V^-1
    except np.linalg.LinAlgError:
        raise ValueError("physical_matrices: the identified shapes are linearly dependent (a mode is missing "
                         "or identified twice); record a longer response or seek fewer modes") from None
    A = A.real
    return -M @ A[n:, :n], -M @ A[n:, n:]


def real_shape(shape, weights=None) -> np.ndarray:
    """The complex ``shape`` turned to the phase of its largest (``weights``-scaled) component,
    real part."""
    shape = np.asarray(shape, complex)
    w = np.ones(shape.shape) if weights is None else np.asarray(weights, float)
    return np.real(shape * np.exp(-1j * np.angle(shape[np.argmax(np.abs(shape * w))])))


def modal_parameters(phi, M, K, C) -> ModalParameters:
    """m_r, k_r, c_r of the real shape ``phi`` (n,) (module docstring)."""
    phi = np.asarray(phi, float)
    return ModalParameters(float(phi @ M @ phi), float(phi @ K @ phi), float(phi @ C @ phi))


__all__ = ["ModalParameters", "modal_parameters", "physical_matrices", "real_shape"]
