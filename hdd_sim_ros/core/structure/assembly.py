"""System assembly by tie elimination (dissertation section 2.3, eqs. 2.28-2.48).

Workflow
--------
1. Stack the parts' matrices block-diagonally: ``u_full = [u_disk, u_hub, ...]``.
2. Ties (eqs. 2.28, 2.30, 2.31, 2.33) and fixed DOFs state ``u_full = T u`` with ``u`` the
   independent (master and free) DOFs; chains (a master that is itself a slave) are
   resolved by substitution.  Then ``M = T^T M_full T`` and likewise C, K: rotating part I,
   the stationary part and rotating part II (eqs. 2.29, 2.32, 2.34) in one product.
3. Bearings (eq. 2.48): each coupling block acts on ``u_full`` rows ``b``; on the
   assembled DOFs it is ``T_b^T K_b T_b``.  Constant blocks are added to C and K;
   time-varying ones become :class:`~hdd_sim_ros.core.integrate.newmark.TimeVaryingBlock` objects.
4. Base excitation: the drive is held at its base-plate screw points, which are fixed
   DOFs (motion relative to the base is zero); the shock enters as ``F = -M r a(t)``
   with ``r`` the rigid translation of the whole drive along z (1 on ``uz`` and ``w``).

Assembled DOF names are ``"<part>.<node>.<kind>"``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np
import scipy.sparse as sp

from hdd_sim_ros.core.integrate.newmark import TimeVaryingBlock
from hdd_sim_ros.core.structure.structural_model import StructuralModel
from hdd_sim_ros.core.structure.bearings import BearingCoupling
from hdd_sim_ros.core.structure.component import Component
from hdd_sim_ros.core.structure.ties import Fix, Tie

__all__ = ["AssembledSystem", "assemble"]


@dataclass(frozen=True, eq=False)
class AssembledSystem:
    """The assembled drive structure.

    Attributes
    ----------
    model : StructuralModel
        M, C, K (constant bearing blocks included), r (z base acceleration), names.
    varying : tuple of TimeVaryingBlock
        Time-varying bearing blocks (empty when every bearing is constant), for
        ``NewmarkSolver(..., varying=system.varying)``.
    T : (n_full, n) csr_matrix
        ``u_full = T u``: every part DOF (tied, fixed or free) from the assembled DOFs.
    parts : mapping name -> Component
    offsets : mapping name -> int
        Position of each part's first DOF in ``u_full``.
    """

    model: StructuralModel
    varying: tuple
    T: sp.csr_matrix
    parts: Mapping[str, Component]
    offsets: Mapping[str, int]

    @property
    def n(self) -> int:
        return self.model.n

    def part_rows(self, part: str, rows) -> sp.csr_matrix:
        """Map a (k, n_part) operator on one part's DOFs to a (k, n) operator on ``u``.

        Use it for disk ``w`` at ``(r, theta)`` (the disk's point operator) and any part DOF.
        """
        comp = self._part(part)
        rows = sp.csr_matrix(rows)
        if rows.shape[1] != comp.n:
            raise ValueError(f"operator on part {part!r} has {rows.shape[1]} columns, the part has {comp.n} DOFs")
        o = self.offsets[part]
        return sp.csr_matrix(rows @ self.T[o:o + comp.n])

    def dof_row(self, part: str, dof_name: str) -> np.ndarray:
        """(n,) row giving ``part``'s DOF ``dof_name`` (e.g. ``"haa", "slider.uz"``) from ``u``."""
        comp = self._part(part)
        return np.asarray(self.T[self.offsets[part] + comp.index(dof_name)].toarray()).ravel()

    def _part(self, part: str) -> Component:
        try:
            return self.parts[part]
        except KeyError:
            raise ValueError(f"no part {part!r} in the assembly; parts: {', '.join(self.parts)}") from None


def _dependency_rows(parts, offsets, ties: Sequence[Tie], fixes: Sequence[Fix]):
    n_full = sum(p.n for p in parts.values())
    owner = {}
    rows, cols, vals = [], [], []

    def claim(gidx, what):
        for g in gidx:
            if g in owner:
                raise ValueError(f"DOF {_full_name(parts, offsets, g)} is constrained twice: by {owner[g]} and {what}")
            owner[g] = what

    for tie in ties:
        for label in (tie.slave_part, tie.master_part):
            if label not in parts:
                raise ValueError(f"tie {tie.slave_part}->{tie.master_part}: no part {label!r}; "
                                 f"parts: {', '.join(parts)}")
        gs = offsets[tie.slave_part] + tie.slave_dofs
        gm = offsets[tie.master_part] + tie.master_dofs
        claim(gs.tolist(), f"tie {tie.slave_part}->{tie.master_part}")
        r, c = np.nonzero(tie.T)
        rows.append(gs[r])
        cols.append(gm[c])
        vals.append(tie.T[r, c])
    for f in fixes:
        if f.part not in parts:
            raise ValueError(f"fixed DOFs: no part {f.part!r}; parts: {', '.join(parts)}")
        claim((offsets[f.part] + f.dofs).tolist(), f"fix of {f.part}")
    dep = np.zeros(n_full, dtype=bool)
    dep[list(owner)] = True
    free = np.flatnonzero(~dep)
    rows.append(free)
    cols.append(free)
    vals.append(np.ones(free.size))
    S = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n_full, n_full))
    return S, dep, free


def _full_name(parts, offsets, g: int) -> str:
    for name, comp in parts.items():
        o = offsets[name]
        if o <= g < o + comp.n:
            return f"{name}.{comp.dof_names[g - o]}"
    return str(g)  # pragma: no cover


def assemble(parts: Sequence[Component], ties: Sequence[Tie] = (), fixes: Sequence[Fix] = (),
             couplings: Sequence[BearingCoupling] = (), description: str = "assembled drive") -> AssembledSystem:
    """Assemble parts, ties, boundary conditions and bearings (eqs. 2.28-2.48).

    Parameters
    ----------
    parts : sequence of Component
        Unique names.
    ties : sequence of Tie
        Compatibility conditions (slave DOFs eliminated).
    fixes : sequence of Fix
        DOFs held at zero relative to the base (base screw points, clamps of models I-III).
    couplings : sequence of BearingCoupling
        FDB and ball bearings.

    Raises
    ------
    ValueError
        Duplicate part names, unknown parts, a DOF constrained twice, circular ties.
        (Bearing DOFs that are tied are mapped through T; fixed ones drop out.)
    """
    parts = list(parts)
    names = [p.name for p in parts]
    if len(set(names)) != len(names):
        raise ValueError(f"assemble: duplicate part names in {names}")
    pmap = {p.name: p for p in parts}
    offsets, o = {}, 0
    for p in parts:
        offsets[p.name] = o
        o += p.n
    S, dep, free = _dependency_rows(pmap, offsets, ties, fixes)
    # 2. resolve chains: substitute until no column points at a dependent DOF
    for _ in range(16):
        bad = S[:, np.flatnonzero(dep)]
        if bad.nnz == 0:
            break
        S = sp.csr_matrix(S @ S)
        S.eliminate_zeros()
    else:
        raise ValueError("assemble: ties form a cycle (a part tied to itself through other parts)")
    T = sp.csr_matrix(S[:, free])
    M_full = sp.block_diag([p.M for p in parts], format="csr")
    C_full = sp.block_diag([p.C for p in parts], format="csr")
    K_full = sp.block_diag([p.K for p in parts], format="csr")
    Tt = T.T.tocsr()
    M = Tt @ M_full @ T
    C = Tt @ C_full @ T
    K = Tt @ K_full @ T
    # 3. bearings
    varying = []
    C_add, K_add = sp.csr_matrix(C.shape), sp.csr_matrix(K.shape)
    for cp in couplings:
        for label in (cp.stationary_part, cp.rotating_part):
            if label not in pmap:
                raise ValueError(f"bearing {cp.name}: no part {label!r}; parts: {', '.join(pmap)}")
        gb = np.concatenate([offsets[cp.stationary_part] + cp.stationary_dofs,
                             offsets[cp.rotating_part] + cp.rotating_dofs])
        Tb = T[gb]
        J = np.unique(Tb.indices)
        if J.size == 0:
            continue  # both sides fixed: the bearing carries nothing
        TbJ = Tb[:, J].toarray()
        if cp.constant:
            c_b, k_b = cp.coefficients(0.0)
            C_add = C_add + _scatter(TbJ.T @ c_b @ TbJ, J, C.shape[0])
            K_add = K_add + _scatter(TbJ.T @ k_b @ TbJ, J, K.shape[0])
        else:
            def coeff(t_s, f=cp.coefficients, A=TbJ):
                c_b, k_b = f(t_s)
                return A.T @ c_b @ A, A.T @ k_b @ A
            varying.append(TimeVaryingBlock(J.astype(np.intp), coeff))
    C = sp.csr_matrix(C + C_add)
    K = sp.csr_matrix(K + K_add)
    # 4. shock influence: rigid z translation of every part, restricted to the free DOFs
    r_full = np.concatenate([p.influence(2) for p in parts])
    r = r_full[free]
    full_names = [f"{p.name}.{d}" for p in parts for d in p.dof_names]
    dof_names = tuple(full_names[i] for i in free)
    M = sp.csr_matrix(0.5 * (M + M.T))
    K = sp.csr_matrix(0.5 * (K + K.T)) if _nearly_symmetric(K) else K
    model = StructuralModel(M, C, K, r, dof_names, description)
    return AssembledSystem(model, tuple(varying), T, dict(pmap), dict(offsets))


def _scatter(block: np.ndarray, J: np.ndarray, n: int) -> sp.csr_matrix:
    jj, ii = np.meshgrid(J, J)
    return sp.csr_matrix((block.ravel(), (ii.ravel(), jj.ravel())), shape=(n, n))


def _nearly_symmetric(A: sp.csr_matrix) -> bool:
    scale = abs(A).max() if A.nnz else 0.0
    if scale == 0.0:
        return True
    d = A - A.T
    return (abs(d).max() if d.nnz else 0.0) <= 1e-10 * scale
