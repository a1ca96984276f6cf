"""The spinning disk as a Component: parameters, mesh, assembly (dissertation section 2.2.1).

Workflow
--------
1. :class:`DiskParams` holds geometry, material, speed, mesh size and damping (validated).
2. :func:`assemble_disk` builds the annular mesh (``n_radial`` rings of ``n_theta`` sectors of
   :mod:`.disk_element` elements), assembles M, the gyroscopic matrix per unit Omega, the
   bending stiffness and the centrifugal and Omega^2 stiffnesses per unit Omega^2
   (:class:`DiskMatrices`), and applies dw/dr = 0 at the clamp radius (eq. 2.7) by removing
   the clamp ring's ``wr`` and ``wrt`` DOFs.
3. :func:`build_disk` returns the :class:`~.component.Component` at the disk speed
   (eqs. 2.10-2.13): ``C = alpha1 M + alpha2 K_bending + G``, ``K = K_b + K_c + K_Omega2``;
   the clamp ring's ``w`` and ``wt`` form interface ``"clamp"`` (tied to the hub, eq. 2.28).
   :func:`clamped` removes them too (rigid, fixed hub) for stand-alone analysis.
4. :func:`point_operator` interpolates w and dw/dr at any (r, theta) (slider, ramp).

Frame: stationary (eq. 2.1 with the 2 Omega w_t,theta and Omega^2 w_theta,theta terms); the
disk spins toward +theta (counter-clockwise about +z) at ``Omega = 2 pi rpm / 60``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from hdd_sim_ros.core.structure.structural_model import rayleigh_coefficients
from hdd_sim_ros.core.structure.component import Component
from hdd_sim_ros.core.structure.disk_element import ring_matrices, shape_functions

KINDS = ("w", "wr", "wt", "wrt")
__all__ = ["DiskParams", "DiskMesh", "DiskMatrices", "KINDS", "membrane_resultants", "assemble_disk", "build_disk", "clamped", "mesh_of", "point_operator"]



CLAMP_SLOPES = ("zero", "hub")
"""How the clamp ring's radial slope is held (see :attr:`DiskParams.clamp_slope`)."""


@dataclass(frozen=True)
class DiskParams:
    """Spinning annular disk, clamped at the inner radius, free at the outer (SI).

    Defaults: a 2.5-inch aluminium disk at 5400 rpm; mesh 8 x 32 (see bench/disk_fem.py).
    ``damping_ratio`` at ``damping_f1_hz`` and ``damping_f2_hz`` fixes the Rayleigh
    coefficients of eq. 2.11 (2 % at 10 Hz and 50 kHz in the reference).
    """

    outer_radius_m: float = 0.0325
    clamp_radius_m: float = 0.0105
    thickness_m: float = 0.0008
    youngs_modulus_pa: float = 69e9
    density_kg_m3: float = 2700.0
    poisson: float = 0.33
    rpm: float = 5400.0
    n_radial: int = 8
    n_theta: int = 32
    damping_ratio: float = 0.02
    damping_f1_hz: float = 10.0
    damping_f2_hz: float = 50000.0
    clamp_slope: str = "zero"
    """``"zero"``: dw/dr = 0 on the clamp ring (eq. 2.7; the clamp ring's ``wr``, ``wrt`` are
    removed). ``"hub"``: they are kept and join interface ``"clamp"``, so that the assembly can
    tie them to a rocking hub (a rigidly tilted clamp ring has dw/dr = tilt . (cos, sin))."""

    def __post_init__(self):
        if self.clamp_slope not in CLAMP_SLOPES:
            raise ValueError(f"DiskParams.clamp_slope must be one of {', '.join(CLAMP_SLOPES)}, "
                             f"got {self.clamp_slope!r}")
        def positive(name):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"DiskParams.{name} must be a finite number > 0, got {v!r}")
        for name in ("outer_radius_m", "clamp_radius_m", "thickness_m", "youngs_modulus_pa",
                     "density_kg_m3", "damping_f1_hz", "damping_f2_hz"):
            positive(name)
        if self.clamp_radius_m >= self.outer_radius_m:
            raise ValueError(f"DiskParams.clamp_radius_m ({self.clamp_radius_m!r}) must be smaller than "
                             f"outer_radius_m ({self.outer_radius_m!r}); give the clamp radius a value below it")
        if not (0.0 < self.poisson < 0.5):
            raise ValueError(f"DiskParams.poisson must lie in (0, 0.5), got {self.poisson!r}")
        if not (np.isfinite(self.rpm) and self.rpm >= 0):
            raise ValueError(f"DiskParams.rpm must be a finite number >= 0, got {self.rpm!r}")
        if not (np.isfinite(self.damping_ratio) and self.damping_ratio >= 0):
            raise ValueError(f"DiskParams.damping_ratio must be >= 0, got {self.damping_ratio!r}")
        if self.damping_f1_hz == self.damping_f2_hz:
            raise ValueError("DiskParams.damping_f1_hz and damping_f2_hz must differ")
        for name, low in (("n_radial", 1), ("n_theta", 8)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < low:
                raise ValueError(f"DiskParams.{name} must be an integer >= {low}, got {v!r}")

    @property
    def omega_rad_s(self) -> float:
        """Spin speed, rad/s."""
        return 2.0 * np.pi * self.rpm / 60.0

    @property
    def flexural_rigidity_nm(self) -> float:
        """``D = E h^3 / (12 (1 - nu^2))``, N m."""
        return self.youngs_modulus_pa * self.thickness_m**3 / (12.0 * (1.0 - self.poisson**2))


def membrane_resultants(r_m, params: DiskParams, omega_rad_s: float = 1.0):
    """In-plane stress resultants of the spinning disk, eqs. 2.2-2.4, u(r_i) = 0, q_r(r_o) = 0.

    Plane stress with membrane stiffness ``E h / (1 - nu^2)`` (the reference's eqs. 2.2-2.3
    print ``E h / (12 (1 - nu^2))``, a typo: that is D / h^2, not a membrane stiffness).
    Eq. 2.4 with eqs. 2.2-2.3 is ``u'' + u'/r - u/r^2 = -(1 - nu^2) rho Omega^2 r / E``, whose
    solution is ``u = A r + B / r - k r^3`` with ``k = (1 - nu^2) rho Omega^2 / (8 E)``
    (the classical rotating-disk solution); A, B from the two edge conditions.

    Parameters
    ----------
    r_m : ndarray, m
    params : DiskParams
    omega_rad_s : float, rad/s (default 1: resultants per unit Omega^2)

    Returns
    -------
    q_r, q_t : ndarrays like ``r_m``, N/m (``h sigma_r``, ``h sigma_theta``)
    """
    E, nu, h = params.youngs_modulus_pa, params.poisson, params.thickness_m
    ri, ro = params.clamp_radius_m, params.outer_radius_m
    k = (1 - nu**2) * params.density_kg_m3 * omega_rad_s**2 / (8 * E)
    # u(ri) = 0:           A ri + B / ri = k ri^3
    # sigma_r(ro) = 0:     (1 + nu) A - (1 - nu) B / ro^2 = (3 + nu) k ro^2
    a_mat = np.array([[ri, 1 / ri], [1 + nu, -(1 - nu) / ro**2]])
    A, B = np.linalg.solve(a_mat, np.array([k * ri**3, (3 + nu) * k * ro**2]))
    r = np.asarray(r_m, dtype=float)
    c = E * h / (1 - nu**2)
    q_r = c * ((1 + nu) * A - (1 - nu) * B / r**2 - (3 + nu) * k * r**2)
    q_t = c * ((1 + nu) * A + (1 - nu) * B / r**2 - (1 + 3 * nu) * k * r**2)
    return q_r, q_t


@dataclass(frozen=True)
class DiskMesh:
    """Nodes at ``radii_m[i]`` (i = 0 the clamp ring) and ``theta = 2 pi j / n_theta``.

    Node ``(i, j)`` is named ``"r{i}t{j}"``; its full-mesh DOFs are ``4 (i n_theta + j) + kind``.
    """

    radii_m: np.ndarray
    n_theta: int

    @property
    def n_nodes(self) -> int:
        return len(self.radii_m) * self.n_theta

    def element_dofs(self):
        """(n_rings, n_theta, 16) full-mesh DOF indices of each element (local order of
        :mod:`.disk_element`)."""
        nr, nt = len(self.radii_m) - 1, self.n_theta
        i = np.arange(nr)[:, None]
        j = np.arange(nt)[None, :]
        jn = (j + 1) % nt
        nodes = np.stack(np.broadcast_arrays(i * nt + j, (i + 1) * nt + j, (i + 1) * nt + jn, i * nt + jn),
                         axis=-1)
        return (4 * nodes[..., :, None] + np.arange(4)).reshape(nr, nt, 16)


@dataclass(frozen=True)
class DiskMatrices:
    """Assembled disk matrices on the kept DOFs (clamp ring without wr, wrt), SI.

    ``G(Omega) = Omega * G_per_rad_s``; stationary-frame stiffness
    ``K(Omega) = K_bending + Omega^2 (K_centrifugal_per_rad2_s2 + K_omega2_per_rad2_s2)``;
    rotating-frame stiffness ``K_bending + Omega^2 K_centrifugal_per_rad2_s2``.
    """

    params: DiskParams
    mesh: DiskMesh
    M: sp.csr_matrix
    G_per_rad_s: sp.csr_matrix
    K_bending: sp.csr_matrix
    K_centrifugal_per_rad2_s2: sp.csr_matrix
    K_omega2_per_rad2_s2: sp.csr_matrix
    dof_names: tuple
    coords: np.ndarray
    full_index: np.ndarray
    """(n,) full-mesh DOF index of each kept DOF."""
    clamp: np.ndarray
    """Indices (into the kept DOFs) of the clamp ring's w and wt."""

    def gyroscopic(self, omega_rad_s=None):
        """G (N s/m, skew-symmetric) at ``omega_rad_s`` (default: the params' speed)."""
        om = self.params.omega_rad_s if omega_rad_s is None else omega_rad_s
        return (om * self.G_per_rad_s).tocsr()

    def stiffness(self, omega_rad_s=None):
        """Stationary-frame K (N/m) at ``omega_rad_s`` (default: the params' speed)."""
        om = self.params.omega_rad_s if omega_rad_s is None else omega_rad_s
        return (self.K_bending + om**2 * (self.K_centrifugal_per_rad2_s2 + self.K_omega2_per_rad2_s2)).tocsr()

    def rotating_stiffness(self, omega_rad_s=None):
        """Rotating-frame K (N/m): bending plus centrifugal stiffening."""
        om = self.params.omega_rad_s if omega_rad_s is None else omega_rad_s
        return (self.K_bending + om**2 * self.K_centrifugal_per_rad2_s2).tocsr()


def _assemble(ring_mats, edofs, n, keep):
    """Sparse (kept x kept) matrix from ring matrices (n_rings, 16, 16) broadcast over theta."""
    nr, nt, _ = edofs.shape
    vals = np.broadcast_to(ring_mats[:, None, :, :], (nr, nt, 16, 16))
    rows = np.broadcast_to(edofs[..., :, None], vals.shape)
    cols = np.broadcast_to(edofs[..., None, :], vals.shape)
    A = sp.coo_matrix((vals.ravel(), (rows.ravel(), cols.ravel())), shape=(n, n)).tocsr()
    return A[keep][:, keep].tocsr()


def assemble_disk(params: DiskParams) -> DiskMatrices:
    """Mesh and assemble the disk (uniform radial and angular spacing)."""
    radii = np.linspace(params.clamp_radius_m, params.outer_radius_m, params.n_radial + 1)
    mesh = DiskMesh(radii_m=radii, n_theta=params.n_theta)
    rho_h = params.density_kg_m3 * params.thickness_m
    rm = ring_matrices(radii[:-1], radii[1:], 2 * np.pi / params.n_theta, rho_h,
                       params.flexural_rigidity_nm, params.poisson,
                       lambda r: membrane_resultants(r, params, 1.0))
    n_full = 4 * mesh.n_nodes
    kinds = np.tile(np.arange(4), mesh.n_nodes)
    node = np.repeat(np.arange(mesh.n_nodes), 4)
    ring = node // params.n_theta
    if params.clamp_slope == "zero":
        keep = np.flatnonzero(~((ring == 0) & ((kinds == 1) | (kinds == 3))))  # eq. 2.7
    else:
        keep = np.arange(n_full)
    edofs = mesh.element_dofs()
    mats = [_assemble(m, edofs, n_full, keep) for m in
            (rm.mass, rm.gyro_per_omega, rm.bending, rm.membrane, rm.omega2_per_omega2)]
    jt = node % params.n_theta
    names = tuple(f"r{ring[k]}t{jt[k]}.{KINDS[kinds[k]]}" for k in keep)
    theta = 2 * np.pi * jt[keep] / params.n_theta
    r = radii[ring[keep]]
    coords = np.column_stack([r * np.cos(theta), r * np.sin(theta), np.zeros_like(r)])
    clamp = np.flatnonzero(ring[keep] == 0)
    return DiskMatrices(params, mesh, *mats, dof_names=names, coords=coords, full_index=keep, clamp=clamp)


def build_disk(params: DiskParams, matrices: DiskMatrices = None) -> Component:
    """The disk Component at ``params.rpm`` (eqs. 2.10-2.13), interface ``"clamp"``.

    ``C = alpha1 M + alpha2 K_bending + G`` with (alpha1, alpha2) from
    :func:`~hdd_sim_ros.core.structure.structural_model.rayleigh_coefficients` (eq. 2.11). The
    stiffness-proportional part uses the bending stiffness only, so that it does not change
    with speed (eq. 2.11 writes K_disk; at 5400 rpm the centrifugal part is a few % of it).
    """
    m = assemble_disk(params) if matrices is None else matrices
    a1, a2 = rayleigh_coefficients(params.damping_ratio, params.damping_f1_hz,
                                   params.damping_ratio, params.damping_f2_hz)
    C = a1 * m.M + a2 * m.K_bending + m.gyroscopic()
    return Component(name="disk", M=m.M, C=C, K=m.stiffness(), dof_names=m.dof_names, coords=m.coords,
                     interfaces={"clamp": m.clamp}, rotating=True)


def clamped(component: Component) -> Component:
    """The component without its ``"clamp"`` DOFs (a rigid hub fixed in space)."""
    if "clamp" not in component.interfaces:
        raise ValueError(f"component {component.name}: no 'clamp' interface to fix; pass the disk "
                         "Component from build_disk")
    drop = np.zeros(component.n, dtype=bool)
    drop[component.interfaces["clamp"]] = True
    keep = np.flatnonzero(~drop)
    new_pos = -np.ones(component.n, dtype=int)
    new_pos[keep] = np.arange(keep.size)
    ifaces = {k: new_pos[v][new_pos[v] >= 0] for k, v in component.interfaces.items() if k != "clamp"}
    sub = lambda A: A[keep][:, keep]  # noqa: E731
    return Component(name=component.name, M=sub(component.M), C=sub(component.C), K=sub(component.K),
                     dof_names=tuple(component.dof_names[k] for k in keep), coords=component.coords[keep],
                     interfaces=ifaces, rotating=component.rotating)


def mesh_of(disk) -> DiskMesh:
    """The :class:`DiskMesh` of DiskMatrices, or rebuilt from a disk Component's names and
    coordinates (node ``r{i}t{j}`` at radius hypot(x, y)). If the clamp ring is gone
    (:func:`clamped`), its radius is recovered from the uniform radial spacing of
    :func:`assemble_disk`."""
    if isinstance(disk, DiskMatrices):
        return disk.mesh
    if not isinstance(disk, Component):
        raise ValueError(f"disk must be a DiskMatrices or a disk Component, got {type(disk).__name__}")
    radii, n_theta = {}, 0
    for name, xyz in zip(disk.dof_names, disk.coords):
        node = name.rpartition(".")[0]
        if not (node.startswith("r") and "t" in node):
            raise ValueError(f"component {disk.name}: DOF {name!r} is not a disk node 'r<i>t<j>'")
        i, j = (int(s) for s in node[1:].split("t"))
        radii[i] = float(np.hypot(xyz[0], xyz[1]))
        n_theta = max(n_theta, j + 1)
    if 0 not in radii and 1 in radii and 2 in radii:
        radii[0] = 2 * radii[1] - radii[2]
    if sorted(radii) != list(range(len(radii))):
        raise ValueError(f"component {disk.name}: rings {sorted(radii)} are not 0..{len(radii) - 1}")
    return DiskMesh(radii_m=np.array([radii[i] for i in range(len(radii))]), n_theta=n_theta)


def point_operator(disk, r_m: float, theta_rad: float) -> sp.csr_matrix:
    """(2, n) sparse operator giving ``[w (m), dw/dr (-)]`` at the point (r, theta).

    Parameters
    ----------
    disk : DiskMatrices or disk Component (also after :func:`clamped`)
    r_m : float, m, within [clamp radius, outer radius]
    theta_rad : float, rad (any value; taken modulo 2 pi)

    Interpolates with the element's shape functions; DOFs that the component no longer has
    (the clamped ones) are zero and simply left out.
    """
    mesh = mesh_of(disk)
    radii = mesh.radii_m
    if not (radii[0] <= r_m <= radii[-1]):
        raise ValueError(f"r_m={r_m!r} lies outside the disk [{radii[0]!r}, {radii[-1]!r}] m")
    nt = mesh.n_theta
    dth = 2 * np.pi / nt
    th = float(np.mod(theta_rad, 2 * np.pi))
    i = min(int(np.searchsorted(radii, r_m, side="right")) - 1, len(radii) - 2)
    j = min(int(th // dth), nt - 1)
    N, N_r = shape_functions(radii[i], radii[i + 1], j * dth, (j + 1) * dth, np.array([r_m]), np.array([th]))
    edofs = mesh.element_dofs()[i, j]
    names = [f"r{d // 4 // nt}t{d // 4 % nt}.{KINDS[d % 4]}" for d in edofs]
    lookup = {n: k for k, n in enumerate(disk.dof_names)}
    cols = np.array([lookup.get(n, -1) for n in names])
    ok = cols >= 0
    n = len(disk.dof_names)
    data = np.concatenate([N[0, ok], N_r[0, ok]])
    rows = np.repeat([0, 1], ok.sum())
    return sp.csr_matrix((data, (rows, np.tile(cols[ok], 2))), shape=(2, n))
