"""Bearing couplings: the FDB of the spindle motor (eq. 2.18) and the pivot ball bearings (eq. 2.22).

Both bearings are spring-dashpot systems between a stationary unit (housing, pivot shaft)
and a rotating unit (hub, pivot sleeve)::

    f^s = -f^r = -K (u^s - u~^r) - C (u'^s - u~'^r)                     (eqs. 2.18, 2.22, 2.38)

where ``u~^r`` is the rotating unit's motion seen in the stationary frame at the stationary
node.  The coupling adds to the stationary-rotating blocks of eq. 2.48::

    K_b = G(t)^T Kd G(t),   C_b = G(t)^T Cd G(t),   d = G(t) [u^s; u^r]

with ``Kd``, ``Cd`` the diagonal spring/dashpot values along the bearing directions.

Two geometries are handled (:func:`bearing_coupling` picks by the number of nodes):

* **axis nodes** -- nodes on one vertical bearing axis (spindle or pivot), paired by height, each pair
  coupled on the DOF kinds both carry (e.g. ``ux uy`` at the journals, ``uz rx ry`` at the
  thrust plate).  ``G = [I, -R(theta)]`` (eq. 2.42, R acting on the (x, y) and (rx, ry)
  pairs), ``Kd`` = ``k_radial`` on ux, uy, ``k_axial`` on uz, ``k_tilt`` on rx, ry,
  ``k_torsion`` on rz, each total shared equally by the pairs carrying that kind (two
  journals at spacing L then give the tilt stiffness k_radial L^2 / 4 on their own).
  Because this bearing is axisymmetric,
  ``R^T Kd R = Kd``, and when ``theta`` is constant the whole block is constant: it is
  folded into K and C once (``BearingCoupling.constant``), costing nothing per step.
* **rings** -- several nodes on each side (translations only).  Each stationary node at
  polar angle ``theta_s`` springs to the point of the rotating ring that is currently
  opposite it, interpolated between the two adjacent rotating nodes m, n
  (eqs. 2.39-2.41, ``c1 = (theta_n - a)/(theta_n - theta_m)``, ``c2 = 1 - c1``), rotated to
  the stationary frame (eq. 2.42) and projected on the radial and axial directions
  (eq. 2.43); forces go back through the transposes (eqs. 2.44-2.47).  The totals
  ``k_radial`` (lateral), ``k_axial`` are shared equally by the ``N`` stationary nodes
  (``2 k_radial / N`` radial, ``k_axial / N`` axial per node); tilt stiffness then follows
  from the ring geometry.  With a time-varying angle this is a
  :class:`~hdd_sim_ros.core.integrate.newmark.TimeVaryingBlock`.

``theta(t)`` is the angle of the rotating unit's frame in the stationary frame (rad):
``Omega t`` for a hub modelled in its rotating frame, the actuator angle for the sleeve.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Union

import numpy as np

from hdd_sim_ros.core.structure.component import Component
from hdd_sim_ros.core.structure.ties import interface_dofs

__all__ = ["BearingParams", "BearingCoupling", "bearing_coupling", "fdb_coupling", "spring_coupling",
           "ball_bearing_coupling", "rotation_z"]

Angle = Union[float, Callable[[float], float]]


@dataclass(frozen=True)
class BearingParams:
    """Equivalent spring-dashpot values of one bearing (totals over the bearing).

    Attributes
    ----------
    k_radial_n_m, k_axial_n_m : float
        Lateral (per direction x, y) and axial stiffness, N/m (>= 0).
    c_radial_n_s_m, c_axial_n_s_m : float
        Lateral and axial damping, N s/m (>= 0).
    k_tilt_nm_rad, c_tilt_nm_s_rad : float
        Tilt (rx, ry) stiffness N m/rad and damping N m s/rad, axis nodes only.
    k_torsion_nm_rad, c_torsion_nm_s_rad : float
        Rotation about the bearing axis (rz), axis nodes only; a small value stands for the
        motor / VCM servo that keeps the free spin of the bearing from being a 0 Hz mode.
    """

    k_radial_n_m: float
    k_axial_n_m: float
    c_radial_n_s_m: float = 0.0
    c_axial_n_s_m: float = 0.0
    k_tilt_nm_rad: float = 0.0
    c_tilt_nm_s_rad: float = 0.0
    k_torsion_nm_rad: float = 0.0
    c_torsion_nm_s_rad: float = 0.0

    def __post_init__(self):
        for name in self.__dataclass_fields__:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)) \
                    or not np.isfinite(value) or value < 0:
                raise ValueError(f"BearingParams.{name} must be a finite number >= 0, got {value!r}")
            object.__setattr__(self, name, float(value))

    def undamped(self) -> "BearingParams":
        """Copy with all dashpots zero (energy tests)."""
        return BearingParams(self.k_radial_n_m, self.k_axial_n_m, k_tilt_nm_rad=self.k_tilt_nm_rad,
                             k_torsion_nm_rad=self.k_torsion_nm_rad)


@dataclass(frozen=True)
class BearingCoupling:
    """A bearing between a stationary and a rotating part (component-local DOFs).

    Attributes
    ----------
    name : str
    stationary_part, rotating_part : str
    stationary_dofs, rotating_dofs : int ndarrays
        Local DOF indices; the coupling block acts on ``[stationary_dofs, rotating_dofs]``.
    coefficients : callable
        ``coefficients(t_s) -> (C_b, K_b)``, each (m, m), m = total DOFs, N s/m and N/m.
    constant : bool
        True when the block does not depend on time (fold it into C and K once).
    """

    name: str
    stationary_part: str
    stationary_dofs: np.ndarray
    rotating_part: str
    rotating_dofs: np.ndarray
    coefficients: Callable[[float], tuple]
    constant: bool


def rotation_z(theta_rad: float) -> np.ndarray:
    """(3, 3) rotation about z by ``theta_rad`` (rotating frame -> stationary frame, eq. 2.42)."""
    c, s = np.cos(theta_rad), np.sin(theta_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _nodes(comp: Component, idx: np.ndarray):
    """Ordered {node: {kind: local index}} of an interface."""
    out: dict = {}
    for i in idx:
        node, _, kind = comp.dof_names[i].rpartition(".")
        out.setdefault(node, {})[kind] = int(i)
    return out


def _angle_fn(angle: Angle):
    if callable(angle):
        return angle, False
    if not np.isfinite(angle):
        raise ValueError(f"bearing angle must be a finite number of rad or a callable t_s -> rad, got {angle!r}")
    value = float(angle)
    return (lambda t_s: value), True


_AXIS_GROUPS = (("ux", "uy"), ("uz",), ("rx", "ry"), ("rz",))
"""Kind groups of an axis node; pairs rotate together with R(theta) (eq. 2.42)."""


def _axis_coupling(name, stat, s_nodes, rot, r_nodes, p: BearingParams, angle: Angle, tol_m: float):
    """Axis nodes paired by height; per pair, the kinds both carry; totals shared per kind."""
    s_pos = {n: stat.coords[next(iter(k.values()))] for n, k in s_nodes.items()}
    r_pos = {n: rot.coords[next(iter(k.values()))] for n, k in r_nodes.items()}
    values = {"ux": (p.k_radial_n_m, p.c_radial_n_s_m), "uy": (p.k_radial_n_m, p.c_radial_n_s_m),
              "uz": (p.k_axial_n_m, p.c_axial_n_s_m), "rx": (p.k_tilt_nm_rad, p.c_tilt_nm_s_rad),
              "ry": (p.k_tilt_nm_rad, p.c_tilt_nm_s_rad), "rz": (p.k_torsion_nm_rad, p.c_torsion_nm_s_rad)}
    pairs = []                       # (stationary dofs, rotating dofs, kinds) per group
    for sn, skinds in s_nodes.items():
        match = [rn for rn in r_nodes if abs(r_pos[rn][2] - s_pos[sn][2]) <= tol_m]
        if len(match) != 1:
            raise ValueError(f"bearing {name}: axis node {stat.name}.{sn} at z = {s_pos[sn][2]:.6g} m needs exactly "
                             f"one {rot.name} node at its height (tol {tol_m:g} m), found {len(match)}")
        rkinds = r_nodes[match[0]]
        for group in _AXIS_GROUPS:
            have = [k in skinds and k in rkinds for k in group]
            if any(have) and not all(have):
                raise ValueError(f"bearing {name}: {stat.name}.{sn} and {rot.name}.{match[0]} must both carry "
                                 f"all of {', '.join(group)}")
            if all(have):
                pairs.append(([skinds[k] for k in group], [rkinds[k] for k in group], group))
    if not pairs:
        raise ValueError(f"bearing {name}: the two interfaces share no DOF kinds")
    count = {}
    for _, _, group in pairs:
        for k in group:
            count[k] = count.get(k, 0) + 1
    sd = np.concatenate([np.array(a) for a, _, _ in pairs])
    rd = np.concatenate([np.array(b) for _, b, _ in pairs])
    kinds = [k for _, _, g in pairs for k in g]
    kd = np.array([values[k][0] / count[k] for k in kinds])
    cd = np.array([values[k][1] / count[k] for k in kinds])
    ns = sd.size
    fn, const = _angle_fn(angle)

    def coefficients(t_s):
        th = fn(t_s)
        c, s_ = np.cos(th), np.sin(th)
        G = np.zeros((ns, 2 * ns))
        G[np.arange(ns), np.arange(ns)] = 1.0
        a = 0
        for _, _, group in pairs:
            if len(group) == 2:     # -R(theta) on the (x, y) pair, eq. 2.42
                G[a:a + 2, ns + a:ns + a + 2] = -np.array([[c, -s_], [s_, c]])
            else:
                G[a, ns + a] = -1.0
            a += len(group)
        return G.T @ (cd[:, None] * G), G.T @ (kd[:, None] * G)

    return BearingCoupling(name, stat.name, sd, rot.name, rd, coefficients, const)


def _rings(comp: Component, nodes: dict, tol_m: float):
    """Translation DOFs, positions and z-level labels of ring nodes."""
    dofs, pos = [], []
    for node, kinds in nodes.items():
        if not all(k in kinds for k in ("ux", "uy", "uz")):
            raise ValueError(f"bearing ring node {comp.name}.{node} needs ux, uy, uz DOFs")
        dofs.append([kinds["ux"], kinds["uy"], kinds["uz"]])
        pos.append(comp.coords[kinds["ux"]])
    return np.array(dofs), np.array(pos)


def _ring_coupling(name, stat, s_nodes, rot, r_nodes, p: BearingParams, angle: Angle, tol_m: float):
    s_dofs, s_pos = _rings(stat, s_nodes, tol_m)
    r_dofs, r_pos = _rings(rot, r_nodes, tol_m)
    ns, nr = len(s_dofs), len(r_dofs)
    # each stationary node pairs with the rotating ring at its own height
    centre = s_pos[:, :2].mean(axis=0)         # bearing axis (x, y)
    r_angle = np.mod(np.arctan2(r_pos[:, 1] - centre[1], r_pos[:, 0] - centre[0]), 2 * np.pi)
    ring_of = []
    for i in range(ns):
        same = np.flatnonzero(np.abs(r_pos[:, 2] - s_pos[i, 2]) <= tol_m)
        if same.size < 2:
            raise ValueError(f"bearing {name}: stationary node {list(s_nodes)[i]} at z = {s_pos[i, 2]:.6g} m has "
                             f"fewer than 2 rotating nodes at its height in {rot.name} (tol {tol_m:g} m)")
        ring_of.append(same[np.argsort(r_angle[same])])
    theta_s = np.arctan2(s_pos[:, 1] - centre[1], s_pos[:, 0] - centre[0])
    k_node = np.array([2.0 * p.k_radial_n_m / ns, p.k_axial_n_m / ns])
    c_node = np.array([2.0 * p.c_radial_n_s_m / ns, p.c_axial_n_s_m / ns])
    m = 3 * (ns + nr)
    fn, const = _angle_fn(angle)

    def coefficients(t_s):
        th = fn(t_s)
        R = rotation_z(th)
        C = np.zeros((m, m))
        K = np.zeros((m, m))
        for i in range(ns):
            ring = ring_of[i]
            phi = r_angle[ring]
            a = np.mod(theta_s[i] - th, 2 * np.pi)           # stationary node seen in the rotating frame
            j = np.searchsorted(phi, a, side="right") - 1     # node m: last with phi_m <= a (wraps to -1)
            im, inn = ring[j % ring.size], ring[(j + 1) % ring.size]
            phi_m = phi[j % ring.size] - (2 * np.pi if j < 0 else 0.0)
            phi_n = phi[(j + 1) % ring.size] + (2 * np.pi if j + 1 >= ring.size else 0.0)
            c1 = (phi_n - a) / (phi_n - phi_m)                # eq. 2.40
            c2 = 1.0 - c1                                     # eq. 2.41
            ct, st = np.cos(theta_s[i]), np.sin(theta_s[i])
            P = np.array([[ct, st, 0.0], [0.0, 0.0, 1.0]])    # eq. 2.43
            PR = P @ R
            G = np.zeros((2, m))
            G[:, 3 * i:3 * i + 3] = P
            G[:, 3 * (ns + im):3 * (ns + im) + 3] -= c1 * PR
            G[:, 3 * (ns + inn):3 * (ns + inn) + 3] -= c2 * PR
            K += G.T @ (k_node[:, None] * G)
            C += G.T @ (c_node[:, None] * G)
        return C, K

    return BearingCoupling(name, stat.name, s_dofs.ravel(), rot.name, r_dofs.ravel(), coefficients, const)


def bearing_coupling(name: str, stationary: Component, stationary_interface: str, rotating: Component,
                     rotating_interface: str, params: BearingParams, angle_rad: Angle = 0.0,
                     tol_m: float = 1e-6) -> BearingCoupling:
    """Spring-dashpot bearing between two interfaces (axis nodes or rings, see module notes).

    Parameters
    ----------
    name : str
        Label (``fdb_journal``, ``bb_upper``, ...).
    stationary, rotating : Component
        The stationary unit (housing, shaft) and the rotating unit (hub, sleeve).
    stationary_interface, rotating_interface : str
        Interface names on each.
    params : BearingParams
    angle_rad : float or callable t_s -> float
        Angle of the rotating unit's frame in the stationary frame, rad.  A float gives a
        constant block.
    tol_m : float
        Height tolerance (m) pairing stationary ring nodes with a rotating ring.
    """
    if not isinstance(params, BearingParams):
        raise ValueError(f"bearing {name}: params must be a BearingParams, got {type(params).__name__}")
    s_nodes = _nodes(stationary, interface_dofs(stationary, stationary_interface))
    r_nodes = _nodes(rotating, interface_dofs(rotating, rotating_interface))
    if not s_nodes or not r_nodes:
        raise ValueError(f"bearing {name}: interface {stationary.name}.{stationary_interface} or "
                         f"{rotating.name}.{rotating_interface} is empty")
    xy = np.array([c.coords[i, :2] for c, nodes in ((stationary, s_nodes), (rotating, r_nodes))
                   for kinds in nodes.values() for i in kinds.values()])
    if np.ptp(xy, axis=0).max() <= tol_m:      # every node on one vertical axis
        return _axis_coupling(name, stationary, s_nodes, rotating, r_nodes, params, angle_rad, tol_m)
    return _ring_coupling(name, stationary, s_nodes, rotating, r_nodes, params, angle_rad, tol_m)


def fdb_coupling(housing: Component, hub: Component, interface: str, params: BearingParams,
                 angle_rad: Angle = 0.0) -> BearingCoupling:
    """Fluid-dynamic bearing between housing and hub at ``interface`` (eq. 2.18)."""
    return bearing_coupling(interface, housing, interface, hub, interface, params, angle_rad)


def ball_bearing_coupling(shaft: Component, sleeve: Component, interface: str, params: BearingParams,
                          angle_rad: Angle = 0.0) -> BearingCoupling:
    """Pivot ball bearing between shaft and sleeve at ``interface`` (eq. 2.22)."""
    return bearing_coupling(interface, shaft, interface, sleeve, interface, params, angle_rad)


def spring_coupling(name: str, stationary: Component, stationary_dof: str, rotating: Component,
                    rotating_dof: str, k: float, c: float = 0.0) -> BearingCoupling:
    """A single spring-dashpot ``k``, ``c`` between two same-kind DOFs (e.g. the spindle motor
    or VCM torque loop holding ``rz``), constant block ``[[k, -k], [-k, k]]``."""
    for label, v in (("k", k), ("c", c)):
        if not (np.isfinite(v) and v >= 0):
            raise ValueError(f"spring {name}: {label} must be a finite number >= 0, got {v!r}")
    a, b = stationary.index(stationary_dof), rotating.index(rotating_dof)
    unit = np.array([[1.0, -1.0], [-1.0, 1.0]])
    return BearingCoupling(name, stationary.name, np.array([a]), rotating.name, np.array([b]),
                           lambda t_s: (c * unit, k * unit), True)
