"""Shared pieces of the parametric part models: materials, damping, and the FE part builder.

:class:`PartBuilder` collects nodes (6 DOFs ``ux uy uz rx ry rz`` each), frame and plate
elements, point masses, springs, rigid links and supports, and turns them into a
:class:`~.component.Component`:

1. assemble element matrices into global sparse ``K`` and ``M`` (COO -> CSR);
2. impose rigid links and supports by elimination, ``u = T q``, ``K_q = T^T K T`` (slave
   DOFs of a rigid link follow ``u_s = u_m + theta_m x (x_s - x_m)``, ``theta_s = theta_m``);
3. drop DOFs that carry neither stiffness nor mass (e.g. ``rz`` of plate-only nodes);
4. add proportional damping ``C = alpha M + beta K`` (dissertation eq. 2.11) through
   :func:`hdd_sim_ros.core.structure.structural_model.rayleigh_damping`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from hdd_sim_ros.core.structure.structural_model import rayleigh_damping
from hdd_sim_ros.core.structure.component import Component
from hdd_sim_ros.core.structure.frame_element import frame_global_matrices
from hdd_sim_ros.core.structure.plate_element import plate_matrices

__all__ = ["Material", "RayleighDamping", "PartBuilder", "STEEL", "STAINLESS", "ALUMINIUM",
           "check_positive", "KINDS6", "tube_section", "rect_section",
           "axis_grid", "axis_chain", "strip_mesh"]

KINDS6 = ("ux", "uy", "uz", "rx", "ry", "rz")


def check_positive(obj, *fields):
    """ValueError naming the first field of dataclass ``obj`` that is not finite and > 0."""
    for f in fields:
        v = getattr(obj, f)
        if not (np.isfinite(v) and v > 0):
            raise ValueError(f"{type(obj).__name__}.{f} must be a finite value > 0 (SI units), got {v!r}")


@dataclass(frozen=True)
class Material:
    """Isotropic linear-elastic material.

    E_pa : Young's modulus (Pa); nu : Poisson's ratio (0 <= nu < 0.5); rho_kg_m3 : density.
    """

    E_pa: float
    nu: float
    rho_kg_m3: float

    def __post_init__(self):
        check_positive(self, "E_pa", "rho_kg_m3")
        if not (0.0 <= self.nu < 0.5):
            raise ValueError(f"Material.nu must be in [0, 0.5), got {self.nu!r}")

    @property
    def G_pa(self) -> float:
        """Shear modulus E / (2 (1 + nu)), Pa."""
        return self.E_pa / (2.0 * (1.0 + self.nu))


STEEL = Material(200e9, 0.30, 7850.0)
"""Bearing/shaft steel (handbook values)."""
STAINLESS = Material(193e9, 0.29, 8000.0)
"""AISI 304 stainless steel, suspension load beams and flexures (handbook values)."""
ALUMINIUM = Material(71e9, 0.33, 2700.0)
"""Aluminium alloy (base plates, actuator arms; handbook values)."""


@dataclass(frozen=True)
class RayleighDamping:
    """Proportional damping targets: ratio ``zeta1`` at ``f1_hz`` and ``zeta2`` at ``f2_hz``.

    Defaults are the reference's choice for the disk (2 % at 10 Hz and 50 kHz, eq. 2.11).
    """

    zeta1: float = 0.02
    f1_hz: float = 10.0
    zeta2: float = 0.02
    f2_hz: float = 50e3


class PartBuilder:
    """Accumulates an FE model of one part; :meth:`build` returns its Component."""

    def __init__(self, name: str):
        self.name = name
        self._names: list[str] = []
        self._xyz: list = []
        self._index: dict[str, int] = {}
        self._blocks: list = []          # (dof indices (ne, nd), K (ne, nd, nd), M (ne, nd, nd))
        self._links: dict[int, int] = {}  # slave node -> master node
        self._fixed: set[int] = set()

    # ---------------------------------------------------------------- nodes
    def add_nodes(self, names, xyz) -> np.ndarray:
        """Add nodes; names without dots, xyz (k, 3) in m. Returns their indices."""
        xyz = np.atleast_2d(np.asarray(xyz, float))
        names = [str(n) for n in names]
        if xyz.shape != (len(names), 3):
            raise ValueError(f"{self.name}: need one (x, y, z) per node name")
        out = []
        for n, p in zip(names, xyz):
            if "." in n or n in self._index:
                raise ValueError(f"{self.name}: node name {n!r} has a dot or is used twice")
            self._index[n] = len(self._names)
            self._names.append(n)
            self._xyz.append(p)
            out.append(self._index[n])
        return np.array(out, dtype=int)

    def node(self, name: str) -> int:
        try:
            return self._index[name]
        except KeyError:
            raise ValueError(f"{self.name}: no node {name!r}") from None

    def xyz(self, node) -> np.ndarray:
        return np.asarray(self._xyz, float)[np.asarray(node)]

    def _dofs(self, nodes, kinds_idx):
        nodes = np.asarray(nodes, dtype=int)
        return (6 * nodes[..., :, None] + np.asarray(kinds_idx)[None, :]).reshape(nodes.shape[:-1] + (-1,))

    # ---------------------------------------------------------------- elements
    def add_frames(self, n1, n2, material: Material, A, Iy, Iz, J, ref=None, rho_scale=1.0):
        """Frame elements between node indices n1[e] and n2[e] (see :mod:`.frame_element`).

        ``rho_scale`` multiplies the density (0 gives massless connectors)."""
        n1, n2 = np.atleast_1d(n1), np.atleast_1d(n2)
        xyz = np.asarray(self._xyz, float)
        K, M = frame_global_matrices(xyz[n1], xyz[n2], material.E_pa, material.G_pa, A, Iy, Iz, J,
                                     material.rho_kg_m3 * rho_scale, ref)
        self._blocks.append((self._dofs(np.stack([n1, n2], axis=1), range(6)), K, M))

    def add_plates(self, quads, h, material: Material, membrane=True):
        """MITC4 plate elements on node quadruples (ne, 4), nodes in one plane z = const."""
        quads = np.atleast_2d(np.asarray(quads, dtype=int))
        xyz = np.asarray(self._xyz, float)[quads]
        if np.ptp(xyz[..., 2]) > 1e-12:
            raise ValueError(f"{self.name}: plate elements must lie in a plane z = const")
        K, M = plate_matrices(xyz[..., :2], h, material.E_pa, material.nu, material.rho_kg_m3, membrane)
        self._blocks.append((self._dofs(quads, range(5)), K, M))

    def add_mass(self, node: int, M6):
        """(6, 6) mass matrix (kg, kg m, kg m^2) at a node, global DOF order."""
        self._blocks.append((self._dofs([[node]], range(6)), np.zeros((1, 6, 6)),
                             np.asarray(M6, float)[None]))

    def add_spring(self, a: int, b, k_by_kind: dict):
        """Springs on same-kind DOFs between nodes a and b (b None: to ground), N/m or N m/rad."""
        for kind, k in k_by_kind.items():
            i = 6 * a + KINDS6.index(kind)
            if b is None:
                self._blocks.append((np.array([[i]]), np.array([[[k]]], float), np.zeros((1, 1, 1))))
            else:
                j = 6 * b + KINDS6.index(kind)
                self._blocks.append((np.array([[i, j]]), k * np.array([[[1.0, -1.0], [-1.0, 1.0]]]),
                                     np.zeros((1, 2, 2))))

    def rigid_link(self, master: int, slaves):
        """Slave nodes follow the master node as a rigid body (small rotations)."""
        for s in np.atleast_1d(slaves):
            s = int(s)
            if s == master or s in self._links or s in self._links.values() or master in self._links:
                raise ValueError(f"{self.name}: rigid links may not chain (node {self._names[s]!r})")
            self._links[s] = int(master)

    def fix(self, nodes, kinds):
        """Fix (remove) DOFs of the given kinds at the given nodes."""
        for n in np.atleast_1d(nodes):
            for kd in kinds:
                self._fixed.add(6 * int(n) + KINDS6.index(kd))

    # ---------------------------------------------------------------- assembly
    def _transform(self, n_full):
        """Sparse T (n_full, n_full) mapping independent DOFs to all; slave rows expressed."""
        xyz = np.asarray(self._xyz, float)
        rows, cols, vals = [], [], []
        slaves = np.array(sorted(self._links), dtype=int)
        is_slave = np.zeros(len(self._names), bool)
        is_slave[slaves] = True
        free_nodes = np.flatnonzero(~is_slave)
        d = self._dofs(free_nodes[:, None], range(6)).ravel()
        rows.append(d), cols.append(d), vals.append(np.ones(d.size))
        for s in slaves:
            m = self._links[s]
            r = xyz[s] - xyz[m]
            # u_s = u_m + theta_m x r ; theta_s = theta_m
            cross = np.array([[0.0, r[2], -r[1]], [-r[2], 0.0, r[0]], [r[1], -r[0], 0.0]])
            blk = np.block([[np.eye(3), cross], [np.zeros((3, 3)), np.eye(3)]])
            ii, jj = np.nonzero(blk)
            rows.append(6 * s + ii), cols.append(6 * m + jj), vals.append(blk[ii, jj])
        T = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                          shape=(n_full, n_full))
        independent = np.zeros(n_full, bool)
        independent[d] = True
        return T, independent

    def build(self, interfaces: dict, rotating: bool, damping: RayleighDamping | None = RayleighDamping()):
        """Assemble and return the Component.

        interfaces : dict name -> list of (node name, kinds tuple)
        """
        n_full = 6 * len(self._names)
        idx = np.concatenate([np.repeat(b[0][:, :, None], b[0].shape[1], 2).ravel() for b in self._blocks])
        jdx = np.concatenate([np.repeat(b[0][:, None, :], b[0].shape[1], 1).ravel() for b in self._blocks])
        K = sp.csr_matrix((np.concatenate([b[1].ravel() for b in self._blocks]), (idx, jdx)), (n_full, n_full))
        M = sp.csr_matrix((np.concatenate([b[2].ravel() for b in self._blocks]), (idx, jdx)), (n_full, n_full))
        T, independent = self._transform(n_full)
        for f in self._fixed:
            if not independent[f]:
                raise ValueError(f"{self.name}: cannot fix DOF {self._dof_name(f)} of a rigidly linked node")
        keep = independent.copy()
        keep[list(self._fixed)] = False
        T = T[:, np.flatnonzero(keep)]
        Kq = (T.T @ K @ T).tocsr()
        Mq = (T.T @ M @ T).tocsr()
        dofs = np.flatnonzero(keep)
        used = (np.abs(Kq).sum(axis=1).A1 > 0) | (np.abs(Mq).sum(axis=1).A1 > 0)
        Kq, Mq, dofs = Kq[used][:, used], Mq[used][:, used], dofs[used]
        Kq = ((Kq + Kq.T) * 0.5).tocsr()
        Mq = ((Mq + Mq.T) * 0.5).tocsr()
        pos = {int(g): i for i, g in enumerate(dofs)}
        ifaces = {}
        for key, members in interfaces.items():
            sel = []
            for node, kinds in members:
                for kd in kinds:
                    g = 6 * self.node(node) + KINDS6.index(kd)
                    if g not in pos:
                        raise ValueError(f"{self.name}: interface {key!r} DOF {node}.{kd} is fixed, linked "
                                         "or has no stiffness; choose another node or kind")
                    sel.append(pos[g])
            ifaces[key] = np.array(sel, dtype=int)
        C = (rayleigh_damping(Mq, Kq, damping.zeta1, damping.f1_hz, damping.zeta2, damping.f2_hz)
             if damping is not None else sp.csr_matrix(Kq.shape))
        xyz = np.asarray(self._xyz, float)
        return Component(name=self.name, M=Mq, C=C, K=Kq, dof_names=tuple(self._dof_name(g) for g in dofs),
                         coords=xyz[dofs // 6], interfaces=ifaces, rotating=rotating)

    def _dof_name(self, g: int) -> str:
        return f"{self._names[g // 6]}.{KINDS6[g % 6]}"


def tube_section(r_out_m: float, r_in_m: float = 0.0):
    """Area (m^2), Iy = Iz (m^4) and J (m^4) of a circular tube (solid if r_in = 0)."""
    A = np.pi * (r_out_m**2 - r_in_m**2)
    I = np.pi / 4.0 * (r_out_m**4 - r_in_m**4)
    return A, I, I, 2.0 * I


def rect_section(b_m: float, t_m: float):
    """Area, Iy (about the width axis, t^3 b/12), Iz (b^3 t/12) and St Venant J of a b x t strip.

    J from the thin-rectangle series b t^3 (1/3 - 0.21 (t/b)(1 - (t/b)^4/12)) (Roark, table 10.7)."""
    small, big = min(b_m, t_m), max(b_m, t_m)
    J = big * small**3 * (1.0 / 3.0 - 0.21 * small / big * (1.0 - (small / big) ** 4 / 12.0))
    return b_m * t_m, b_m * t_m**3 / 12.0, t_m * b_m**3 / 12.0, J


def axis_grid(points_m, max_len_m: float) -> np.ndarray:
    """Sorted coordinates containing every value of ``points_m`` with gaps <= ``max_len_m``."""
    pts = np.unique(np.asarray(points_m, float))
    out = [pts[:1]]
    for a, b in zip(pts[:-1], pts[1:]):
        k = max(1, int(np.ceil((b - a) / max_len_m - 1e-9)))
        out.append(np.linspace(a, b, k + 1)[1:])
    return np.concatenate(out)


def axis_chain(builder: PartBuilder, prefix: str, x_m: float, y_m: float, z_m, named: dict):
    """Nodes along a vertical axis at (x, y) for each z in ``z_m``; ``named`` maps a z value
    (m) to a node name (others are ``<prefix><i>``). Returns the node indices."""
    z_m = np.asarray(z_m, float)
    names = []
    for i, z in enumerate(z_m):
        hit = [n for zz, n in named.items() if abs(zz - z) < 1e-12]
        names.append(hit[0] if hit else f"{prefix}{i}")
    xyz = np.c_[np.full(z_m.size, x_m), np.full(z_m.size, y_m), z_m]
    return builder.add_nodes(names, xyz)


def strip_mesh(builder: PartBuilder, prefix: str, s_m, half_width_m, n_across: int, origin_xy,
               e_s, z_m: float):
    """Structured quad mesh of a strip in the plane z = z_m.

    s_m : (ns,) stations along the unit direction ``e_s`` from ``origin_xy`` (m);
    half_width_m : (ns,) half-width at each station (m); ``n_across`` nodes per row (odd, so
    a row has a centre node). The width direction is ``e_t = e_z x e_s``.
    Returns node ids (ns, n_across) and quads (ne, 4) counter-clockwise.
    """
    s_m = np.asarray(s_m, float)
    e_s = np.asarray(e_s, float) / np.linalg.norm(e_s)
    e_t = np.array([-e_s[1], e_s[0]])
    frac = np.linspace(-1.0, 1.0, n_across)
    t = np.asarray(half_width_m, float)[:, None] * frac[None, :]
    xy = np.asarray(origin_xy, float) + s_m[:, None, None] * e_s + t[..., None] * e_t
    names = [f"{prefix}{i}_{j}" for i in range(s_m.size) for j in range(n_across)]
    ids = builder.add_nodes(names, np.c_[xy.reshape(-1, 2), np.full(xy.shape[0] * n_across, z_m)])
    ids = ids.reshape(s_m.size, n_across)
    quads = np.stack([ids[:-1, :-1], ids[1:, :-1], ids[1:, 1:], ids[:-1, 1:]], -1).reshape(-1, 4)
    return ids, quads
