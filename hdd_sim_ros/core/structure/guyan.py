"""Guyan (static) reduction of a Component and the Shah-Raymund choice of master DOFs.

Guyan reduction (R. J. Guyan, "Reduction of stiffness and mass matrices", AIAA J. 3 (1965)
380; dissertation sections 2.2.2-2.2.5): split the DOFs into masters m and slaves s and
assume the slaves follow the masters statically,

    u_s = -K_ss^{-1} K_sm u_m,   u = T u_m,   T = [I; -K_ss^{-1} K_sm],
    M_r = T^T M T,   C_r = T^T C T,   K_r = T^T K T.

``K_r`` is exact for static loads on the masters; the low modes are kept accurately while
their frequencies stay well below the lowest frequency of the slave structure with the
masters fixed, ``omega_s1^2 = min eig(K_ss, M_ss)`` (:func:`slave_cutoff_hz`). The usual
rule -- modes below a quarter to a third of that frequency are accurate to about 1 % -- is
what ``test/test_guyan.py`` checks (f_s1 / 4 on a beam and a plate); it is a guide, not a
bound: on the base plate a mode at 0.25 f_s1 was 2 % off, so check the modes you need.

Master selection (V. N. Shah and M. Raymund, "Analytical selection of masters for the
reduced eigenvalue problem", Int. J. Numer. Methods Eng. 18 (1982) 89-98): slaves are
eliminated one after another, each time the DOF with the largest ratio K_ii / M_ii of the
*current* (already condensed) matrices; after each elimination the remaining matrices are
updated by the Guyan condensation of that DOF. This module runs the criterion in batches:
each round removes the ``batch_fraction`` of remaining candidates with the largest ratios
(a batch of one is the exact sequential algorithm), then condenses them all at once with a
dense block solve, so the cost stays at about one dense factorization. ``method="one_pass"``
is the common cheap approximation: rank the diagonal ratios of the full matrices once.
DOFs without mass (M_ii = 0) have an infinite ratio and go first.
"""
from __future__ import annotations

from typing import Iterable, Sequence

import numpy as np
import scipy.linalg as sl
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from hdd_sim_ros.core.structure.component import Component

__all__ = ["guyan_reduce", "select_masters", "slave_cutoff_hz", "master_indices"]


def master_indices(component: Component, masters) -> np.ndarray:
    """Sorted unique DOF indices from DOF names and/or integer indices (ValueError if unknown)."""
    out = []
    for m in masters:
        if isinstance(m, (int, np.integer)):
            if not 0 <= int(m) < component.n:
                raise ValueError(f"component {component.name}: master index {m} outside 0..{component.n - 1}")
            out.append(int(m))
        else:
            if m not in component.dof_names:
                raise ValueError(f"component {component.name}: unknown master DOF {m!r}; DOF names are "
                                 "'<node>.<kind>', see component.dof_names")
            out.append(component.dof_names.index(m))
    return np.unique(np.array(out, dtype=int))


def _required(component: Component, keep) -> np.ndarray:
    keys = list(component.interfaces) if keep is None else list(keep)
    for k in keys:
        if k not in component.interfaces:
            raise ValueError(f"component {component.name}: no interface {k!r}; interfaces are "
                             f"{', '.join(component.interfaces) or '(none)'}")
    if not keys:
        return np.zeros(0, dtype=int)
    return np.unique(np.concatenate([component.interfaces[k] for k in keys]).astype(int))


def guyan_reduce(component: Component, masters, keep: Iterable[str] | None = None) -> Component:
    """Guyan-reduce ``component`` onto ``masters``.

    Parameters
    ----------
    component : Component
        Full model; K must be non-singular on the slave set (the masters must hold every
        rigid-body and mechanism motion of the slaves).
    masters : sequence of str (DOF names) or int (indices)
    keep : iterable of interface names, optional
        Interfaces whose DOFs must all be masters (default: every interface). Interfaces
        not in ``keep`` survive only if all their DOFs happen to be masters.

    Returns
    -------
    Component
        Same name and rotating flag; M, C, K reduced (m x m, stored sparse); DOF names and
        coords of the masters in ascending original order; interfaces remapped.
    """
    m = master_indices(component, masters)
    if m.size == 0:
        raise ValueError(f"component {component.name}: give at least one master DOF")
    is_master = np.zeros(component.n, bool)
    is_master[m] = True
    keys = list(component.interfaces) if keep is None else list(keep)
    _required(component, keys)
    for k in keys:
        missing = [i for i in component.interfaces[k] if not is_master[i]]
        if missing:
            raise ValueError(f"component {component.name}: master set misses interface {k!r} DOF "
                             f"{component.dof_names[missing[0]]!r}; add it or leave {k!r} out of keep")
    s = np.flatnonzero(~is_master)
    K = component.K.tocsr()
    T = np.zeros((component.n, m.size))
    T[m, np.arange(m.size)] = 1.0
    if s.size:
        Kss = K[s][:, s].tocsc()
        Ksm = K[s][:, m].toarray()
        try:
            lu = spla.splu(Kss)
        except RuntimeError as err:
            raise ValueError(f"component {component.name}: K_ss is singular ({err}); the masters must "
                             "restrain every rigid-body motion of the slave DOFs") from None
        T[s] = -lu.solve(Ksm)
    Ts = sp.csr_matrix(T)

    def red(A):
        R = (Ts.T @ (A @ T))
        R = 0.5 * (R + R.T)
        return sp.csr_matrix(R)

    pos = -np.ones(component.n, dtype=int)
    pos[m] = np.arange(m.size)
    ifaces = {k: pos[v] for k, v in component.interfaces.items() if np.all(pos[v] >= 0)}
    return Component(name=component.name, M=red(component.M), C=red(component.C), K=red(K),
                     dof_names=tuple(component.dof_names[i] for i in m), coords=component.coords[m],
                     interfaces=ifaces, rotating=component.rotating)


def select_masters(component: Component, n_masters: int, required: Sequence | None = None,
                   method: str = "sequential", batch_fraction: float = 0.1) -> list[str]:
    """Master DOF names by the Shah-Raymund criterion.

    Parameters
    ----------
    n_masters : int
        Total number of masters wanted, including ``required``.
    required : sequence of DOF names/indices, optional
        Always kept (default: every interface DOF of the component).
    method : ``"sequential"`` (eliminate in batches, recomputing the condensed ratios
        after each batch) or ``"one_pass"`` (rank the full-matrix ratios once).
    batch_fraction : float in (0, 1]
        Fraction of the remaining candidates removed per round of the sequential method;
        ``1 / n`` reproduces the one-DOF-at-a-time algorithm.

    Returns
    -------
    list of str, the master DOF names in ascending index order.
    """
    n = component.n
    req = _required(component, None) if required is None else master_indices(component, required)
    if not (isinstance(n_masters, (int, np.integer)) and req.size <= n_masters <= n):
        raise ValueError(f"component {component.name}: n_masters must be an int between the "
                         f"{req.size} required DOFs and {n} DOFs, got {n_masters!r}")
    if not 0.0 < batch_fraction <= 1.0:
        raise ValueError(f"batch_fraction must be in (0, 1], got {batch_fraction!r}")
    n_elim = n - n_masters
    if method == "one_pass":
        ratio = _ratio(component.K.diagonal(), component.M.diagonal())
        ratio[req] = -np.inf
        slaves = np.argsort(-ratio, kind="stable")[:n_elim]
        keep = np.setdiff1d(np.arange(n), slaves)
        return [component.dof_names[i] for i in keep]
    if method != "sequential":
        raise ValueError(f"method must be 'sequential' or 'one_pass', got {method!r}")
    K = component.K.toarray()
    M = component.M.toarray()
    alive = np.arange(n)                       # indices (into the original) of K, M rows
    protected = np.zeros(n, bool)
    protected[req] = True
    while n_elim > 0:
        ratio = _ratio(np.diag(K), np.diag(M))
        ratio[protected[alive]] = -np.inf
        cand = int(np.sum(~protected[alive]))
        batch = min(n_elim, max(1, int(np.ceil(batch_fraction * cand))))
        out = np.argsort(-ratio, kind="stable")[:batch]
        stay = np.setdiff1d(np.arange(alive.size), out)
        K, M = _condense(K, M, stay, out)
        alive = alive[stay]
        n_elim -= batch
    return [component.dof_names[i] for i in alive]


def _ratio(kd, md):
    kd = np.asarray(kd, float)
    md = np.asarray(md, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.where(md > 0, kd / np.where(md > 0, md, 1.0), np.inf)
    return r


def _condense(K, M, m, s):
    """Dense Guyan condensation of DOFs s onto m (positions into K, M)."""
    Kss = K[np.ix_(s, s)]
    X = -np.linalg.solve(Kss, K[np.ix_(s, m)])
    Kr = K[np.ix_(m, m)] + K[np.ix_(m, s)] @ X
    Mms = M[np.ix_(m, s)] @ X
    Mr = M[np.ix_(m, m)] + Mms + Mms.T + X.T @ M[np.ix_(s, s)] @ X
    return 0.5 * (Kr + Kr.T), 0.5 * (Mr + Mr.T)


def slave_cutoff_hz(component: Component, masters) -> float:
    """Lowest natural frequency (Hz) of the slave structure with all masters fixed,
    ``sqrt(min eig(K_ss, M_ss)) / (2 pi)``; the accuracy scale of a Guyan reduction."""
    m = master_indices(component, masters)
    s = np.setdiff1d(np.arange(component.n), m)
    if s.size == 0:
        return np.inf
    Kss = component.K[s][:, s].tocsc()
    Mss = component.M[s][:, s].tocsc()
    if s.size <= 200:
        kd, md = Kss.toarray(), Mss.toarray()
        massive = np.diag(md) > 0
        if not np.all(massive):    # massless slaves: condense them out statically first
            kd, md = _condense(kd, md, np.flatnonzero(massive), np.flatnonzero(~massive))
        lam = sl.eigh(kd, md, eigvals_only=True, subset_by_index=[0, 0])[0]
    else:                          # shift-invert about 0 (K_ss is positive definite; M_ss may be singular)
        lam = spla.eigsh(Kss, k=1, M=Mss, sigma=0.0, which="LM", return_eigenvectors=False)[0]
    return float(np.sqrt(max(lam, 0.0)) / (2 * np.pi))
