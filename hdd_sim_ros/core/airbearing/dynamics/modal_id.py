"""Air-bearing system identification: modal frequencies, damping and shapes from a free
response (reference section 6.3, after Zeng and Bogy's identification from the CML dynamic
simulator's response).

Method: the Eigensystem Realization Algorithm (Juang and Pappa, J. Guidance 8 (1985) 620).
A free response of a linear system sampled every dt is y_k = C A^k x_0; the block Hankel
matrices H_0 = [y_{i+j}] and H_1 = [y_{i+j+1}] (i < rows, j < columns) factor as O R and
O A R. With the rank-n truncated SVD H_0 ~ U S V^T::

    A = S^-1/2 U^T H_1 V S^-1/2,   C = (U S^1/2)[first p rows]

the eigenvalues z of A give the continuous poles lambda = ln(z)/dt, hence the natural
frequency |lambda| / 2 pi and the damping ratio -Re lambda / |lambda|; C times an eigenvector is
the mode's shape in the output coordinates. Each mode's share of the response is
reported so that spurious (noise, numerical) poles can be told from physical ones.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Mode:
    """One identified mode: frequency_hz (natural, |lambda| / 2 pi; 0 for a real pole),
    damping_ratio, shape (p,) complex (largest component 1), share (fraction of the
    response's energy it carries)."""

    frequency_hz: float
    damping_ratio: float
    shape: np.ndarray
    share: float

    @property
    def damped_frequency_hz(self) -> float:
        """Frequency of the decaying oscillation, f sqrt(1 - zeta^2)."""
        return self.frequency_hz * math.sqrt(max(0.0, 1.0 - self.damping_ratio**2))


@dataclass(frozen=True)
class Realization:
    """The ERA model of a free response: ``poles`` (n,) complex continuous poles lambda
    (1/s, conjugate pairs both present), ``shapes`` (p, n) complex output shape of each pole
    (C psi, any scale), ``share`` (n,) each pole's fraction of the response's energy."""

    poles: np.ndarray
    shapes: np.ndarray
    share: np.ndarray


def realize(y, dt_s: float, order: int = 6, rows: int | None = None) -> Realization:
    """Every pole of the order-``order`` ERA model of the free response ``y`` (module
    docstring); arguments as for :func:`identify_modes`."""
    y = np.asarray(y, float)
    if y.ndim == 1:
        y = y[:, None]
    n_samples, p = y.shape
    if not dt_s > 0:
        raise ValueError(f"dt_s: need a positive sampling interval, got {dt_s!r}")
    if not (isinstance(order, int) and order >= 1):
        raise ValueError(f"order: need a positive integer model order, got {order!r}")
    rows = n_samples // 3 if rows is None else int(rows)
    cols = n_samples - rows - 1
    if rows * p < order or cols < order:
        raise ValueError(f"y: {n_samples} samples are too few for a model of order {order}; "
                         f"record a longer free response")
    idx = np.arange(rows)[:, None] + np.arange(cols)[None, :]
    H0 = y[idx].transpose(0, 2, 1).reshape(rows * p, cols)
    H1 = y[idx + 1].transpose(0, 2, 1).reshape(rows * p, cols)
    U, S, Vt = np.linalg.svd(H0, full_matrices=False)
    U, S, Vt = U[:, :order], S[:order], Vt[:order]
    Sh = 1.0 / np.sqrt(S)
    A = (Sh[:, None] * (U.T @ H1 @ Vt.T)) * Sh[None, :]
    C = (U * np.sqrt(S)[None, :])[:p]
    z, psi = np.linalg.eig(A)
    lam = np.log(z.astype(complex)) / dt_s
    # each pole's contribution: its column of the output sequence C psi z^k times the
    # initial modal amplitude (from the first Hankel column, R = S^1/2 V^T)
    x0 = np.linalg.solve(psi, (np.sqrt(S) * Vt[:, 0]))
    k = np.arange(n_samples)
    energy = np.array([np.sum(np.abs(np.outer(z[i] ** k, C @ psi[:, i]) * x0[i]) ** 2) for i in range(order)])
    share = energy / np.sum(energy) if np.sum(energy) > 0 else energy
    return Realization(lam, C @ psi, share)


def identify_modes(y, dt_s: float, order: int = 6, rows: int | None = None) -> list[Mode]:
    """Modes of the free response ``y`` (N, p) sampled every ``dt_s`` (module docstring).

    Parameters
    ----------
    y : (N,) or (N, p) free response (after the excitation has ended), any units per column
    dt_s : sampling interval (s)
    order : model order n (twice the number of oscillating modes sought)
    rows : block rows of the Hankel matrix (default N // 3)

    Returns
    -------
    list of :class:`Mode`, oscillating ones (Im lambda > 0) sorted by frequency, then
    real (non-oscillating) poles with frequency 0.
    """
    return modes_of(realize(y, dt_s, order, rows))


def modes_of(model: Realization) -> list[Mode]:
    """The :class:`Mode` list of a realization (as :func:`identify_modes` returns it)."""
    lam, share = model.poles, model.share
    modes = []
    for i in np.argsort(np.abs(lam.imag)):
        if lam[i].imag < 0:   # the conjugate of a pole kept below
            continue
        shape = model.shapes[:, i]
        shape = shape / shape[np.argmax(np.abs(shape))]
        w = abs(lam[i])
        pair = share[i] * (2.0 if lam[i].imag > 0 else 1.0)   # a complex pair carries two poles
        modes.append(Mode(w / (2 * math.pi) if lam[i].imag > 0 else 0.0,
                          float(-lam[i].real / w) if w else 0.0, shape, float(pair)))
    oscillating = sorted((m for m in modes if m.frequency_hz > 0), key=lambda m: m.frequency_hz)
    return oscillating + [m for m in modes if m.frequency_hz == 0]


__all__ = ["Mode", "Realization", "identify_modes", "modes_of", "realize"]
