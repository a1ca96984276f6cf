"""Four-DOF lumped disk-and-suspension model of a 2.5-inch mobile drive.

This is the small but physical default structural model used until the full FE
drive model lands.  DOFs (transverse z displacements relative to the base; +z from
the head toward the disk surface it flies over, see :mod:`hdd_sim_ros.core.integrate.newmark`):

=================  ==============================================================
``disk_at_slider``  disk transverse displacement at the slider's radius
``disk_at_ramp``    disk at its outer edge, where the load/unload ramp sits
``arm_tip``         head-actuator arm / load beam at the gimbal
``slider``          the slider body
=================  ==============================================================

Springs::

    base --k_hub-- disk_at_slider --k_disk-- disk_at_ramp      (disk, clamped at the hub)
    base --k_arm-- arm_tip --k_gimbal-- slider                 (head-actuator assembly)
    slider --k_air_bearing-- disk_at_slider                    (linearised air-bearing film)

How the values are chosen
-------------------------
*Disk.*  A 2.5-inch disk is an annular plate, outer radius 32.5 mm (65 mm OD),
clamped at the hub radius 10 mm (20 mm ID; the reference's "fixed inner radius"),
0.635 mm thick, aluminosilicate glass (2540 kg/m^3, E = 84 GPa, nu = 0.22); mass
``rho h pi (r_o^2 - r_i^2)`` = 4.85 g.  The axisymmetric umbrella mode (0,0) shape
``phi(r)`` of the clamped-free plate is computed by a Rayleigh-Ritz analysis
(Kirchhoff plate, polynomial basis ``xi^2..xi^9`` with ``xi = (r - r_i)/(r_o - r_i)``,
which satisfies ``w = w' = 0`` at the clamp; the free edge is natural).  For a
centre-clamped plate this Ritz model reproduces the classical ``lambda^2 = 3.752``
(Leissa, Vibration of Plates, NASA SP-160, 1969).  With ``phi(r_o) = 1``:
modal mass ``m_mod = int rho h phi^2 dA`` = 0.362 m_disk, shock participation
``L = int rho h phi dA`` = 0.518 m_disk and ``phi(r_slider)`` = 0.431 at the
22 mm slider radius (mid-radius of the recording band).  The plate-theory
frequency of this mode, 1091 Hz, is within 5 % of the reference's 1043 Hz
(Table 3.1, spinning disk in the drive), which is used as the target.

The two disk DOFs are lumped so the chain ``base - disk_at_slider - disk_at_ramp``
has exactly the plate's umbrella mode: frequency ``f_umb``, mode shape
``[phi_s, 1]``, modal mass ``m_mod`` and participation ``L``::

    m_ds = (L - m_mod) / (phi_s (1 - phi_s)),   m_dr = m_mod - m_ds phi_s^2,
    k_disk = w^2 m_dr / (1 - phi_s),            k_hub = w^2 (m_ds + m_dr / phi_s),

so the modal shock response ``L a / (m_mod w^2)`` (about 130 um at the disk edge
for 400 G) matches the plate.  The chain's second mode is not physical (the next
axisymmetric plate mode is several times higher); non-axisymmetric modes (0,1),
(0,2) are not represented by a point model.

*Slider.*  Femto slider 0.85 x 0.70 x 0.23 mm (dissertation section 3.3) of
Al2O3-TiC (4250 kg/m^3): 0.58 mg.

*Head-actuator assembly.*  Effective mass at the gimbal 3.0 mg (a mobile-drive
stainless load beam weighs ~10 mg; a cantilever's first mode refers ~1/4 of the
beam mass to its tip, plus the flexure and dimple).  ``k_arm`` is chosen so that
the HAA alone (arm tip + slider, no air bearing) has its first bending mode at the
reference's 472 Hz (Table 3.1); the result, ~31 N/m, is in the range of mobile
suspension vertical spring rates (roughly 15-40 N/m), a consistency check on the
3 mg mass.  ``k_gimbal`` = 1e3 N/m (flexure tongue/dimple; stiff against the
suspension spring, soft against the air bearing): the unloaded slider-on-gimbal
resonance is ~6.6 kHz and, with the slider held by the air bearing, the loaded
arm-tip mode lands near 3 kHz, the range of loaded load-beam modes.

*Air bearing.*  Linearised film stiffness 5e5 N/m, typical of a femto slider at
~10 nm flying height; slider-on-film mode ~150 kHz.

*Damping.*  Rayleigh, 2 % at 10 Hz and 50 kHz (dissertation eq. 2.11).

Resulting frequencies (default parameters)
------------------------------------------
Components alone (:func:`component_modal_frequencies_hz`): disk umbrella 1043 Hz
and HAA first bending 472 Hz, exactly the Table 3.1 targets by construction.
Assembled model (:func:`~hdd_sim_ros.core.structure.structural_model.modal_frequencies_hz`):
1042.8 Hz (disk umbrella; target band 1043 Hz +- 1 %, the HAA being ~500 times
lighter than the disk's modal mass), 1898 Hz (second disk-chain mode, an artefact
of the two-mass lumping), 2950 Hz (loaded HAA, slider held by the air bearing;
band 2-4 kHz) and 147.7 kHz (slider on the air-bearing film; band 100-200 kHz).
The 472 Hz HAA mode of Table 3.1 is a mode of the unloaded component: once the
slider flies, the air bearing pins it to the disk.
"""
from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Dict

import numpy as np
import scipy.linalg
import scipy.sparse as sp

from hdd_sim_ros.core.structure.structural_model import StructuralModel, rayleigh_damping

__all__ = [
    "LUMPED_DOF_NAMES",
    "LumpedDriveParams",
    "LumpedDriveDerived",
    "UmbrellaMode",
    "umbrella_mode",
    "derive_lumped_values",
    "build_lumped_model",
    "component_modal_frequencies_hz",
]

LUMPED_DOF_NAMES = ("disk_at_slider", "disk_at_ramp", "arm_tip", "slider")


@dataclass(frozen=True)
class LumpedDriveParams:
    """Physical inputs of the lumped 2.5-inch drive model (SI units).

    See the module docstring for how every default was chosen.

    Attributes
    ----------
    disk_outer_radius_m, disk_clamp_radius_m, disk_thickness_m : float
        Disk geometry (m): 32.5 mm, 10 mm, 0.635 mm.
    disk_density_kg_m3, disk_youngs_modulus_pa, disk_poisson_ratio : float
        Glass substrate: 2540 kg/m^3, 84 GPa, 0.22.  E is used only when
        ``disk_umbrella_hz`` is None (plate-theory frequency).
    disk_umbrella_hz : float or None
        Target (0,0) umbrella frequency (Hz), 1043 (dissertation Table 3.1).
    slider_radius_m : float
        Radius at which the slider flies (m), 22 mm.
    slider_length_m, slider_width_m, slider_thickness_m, slider_density_kg_m3 : float
        Femto slider 0.85 x 0.70 x 0.23 mm, Al2O3-TiC 4250 kg/m^3.
    arm_tip_mass_kg : float
        Effective HAA mass at the gimbal (kg), 3.0 mg.
    haa_first_bending_hz : float
        HAA first bending frequency (Hz), 472 (Table 3.1).
    gimbal_stiffness_n_m : float
        Arm tip - slider stiffness (N/m), 1e3.
    air_bearing_stiffness_n_m : float
        Linearised air-bearing stiffness (N/m), 5e5.
    damping_ratio_1, damping_freq_1_hz, damping_ratio_2, damping_freq_2_hz : float
        Rayleigh damping targets: 2 % at 10 Hz and 2 % at 50 kHz (eq. 2.11).
    """

    disk_outer_radius_m: float = 32.5e-3
    disk_clamp_radius_m: float = 10.0e-3
    disk_thickness_m: float = 0.635e-3
    disk_density_kg_m3: float = 2540.0
    disk_youngs_modulus_pa: float = 84.0e9
    disk_poisson_ratio: float = 0.22
    disk_umbrella_hz: float | None = 1043.0
    slider_radius_m: float = 22.0e-3
    slider_length_m: float = 0.85e-3
    slider_width_m: float = 0.70e-3
    slider_thickness_m: float = 0.23e-3
    slider_density_kg_m3: float = 4250.0
    arm_tip_mass_kg: float = 3.0e-6
    haa_first_bending_hz: float = 472.0
    gimbal_stiffness_n_m: float = 1.0e3
    air_bearing_stiffness_n_m: float = 5.0e5
    damping_ratio_1: float = 0.02
    damping_freq_1_hz: float = 10.0
    damping_ratio_2: float = 0.02
    damping_freq_2_hz: float = 50.0e3

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "disk_umbrella_hz" and value is None:
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
                raise ValueError(f"LumpedDriveParams.{f.name} must be a number, got {value!r}")
            if not np.isfinite(value):
                raise ValueError(f"LumpedDriveParams.{f.name} must be finite, got {value!r}")
            if f.name == "disk_poisson_ratio":
                if not -1.0 < value < 0.5:
                    raise ValueError(f"LumpedDriveParams.disk_poisson_ratio = {value} must lie in (-1, 0.5)")
            elif f.name.startswith("damping_ratio"):
                if value < 0.0:
                    raise ValueError(f"LumpedDriveParams.{f.name} = {value} must be >= 0 (a damping ratio)")
            elif f.name == "air_bearing_stiffness_n_m":
                if value < 0.0:
                    raise ValueError(f"LumpedDriveParams.air_bearing_stiffness_n_m = {value} must be >= 0 "
                                     "(0: no film spring, the film coupled from outside)")
            elif value <= 0.0:
                raise ValueError(f"LumpedDriveParams.{f.name} = {value} must be > 0 (a physical mass, stiffness, "
                                 "size, density or frequency)")
        if not self.disk_clamp_radius_m < self.slider_radius_m < self.disk_outer_radius_m:
            raise ValueError(
                "LumpedDriveParams.slider_radius_m must lie between disk_clamp_radius_m and disk_outer_radius_m, "
                f"got {self.disk_clamp_radius_m} < {self.slider_radius_m} < {self.disk_outer_radius_m} violated"
            )
        if self.damping_freq_1_hz == self.damping_freq_2_hz:
            raise ValueError("LumpedDriveParams.damping_freq_1_hz and damping_freq_2_hz must differ")


@dataclass(frozen=True)
class UmbrellaMode:
    """Umbrella (0,0) mode of the clamped-free annular disk (shape normalised to 1 at r_o).

    Attributes
    ----------
    shape_at_slider : float
        ``phi(r_slider)`` (dimensionless).
    modal_mass_kg : float
        ``int rho h phi^2 dA`` (kg).
    participation_kg : float
        ``int rho h phi dA`` (kg): generalised shock force per unit base acceleration.
    disk_mass_kg : float
        Total disk mass (kg).
    plate_frequency_hz : float
        Kirchhoff-plate frequency of the mode (Hz), non-rotating.
    """

    shape_at_slider: float
    modal_mass_kg: float
    participation_kg: float
    disk_mass_kg: float
    plate_frequency_hz: float


def umbrella_mode(params: LumpedDriveParams, n_basis: int = 8, n_quad: int = 64) -> UmbrellaMode:
    """Rayleigh-Ritz umbrella mode of the clamped-free annular plate.

    Strain energy of axisymmetric Kirchhoff bending (Timoshenko & Woinowsky-Krieger,
    Theory of Plates and Shells, 1959, ch. 3)::

        U = pi D int_{r_i}^{r_o} [ (w'' + w'/r)^2 - 2 (1 - nu) w'' w' / r ] r dr,
        T = pi rho h w^2 int w^2 r dr,     D = E h^3 / (12 (1 - nu^2)),

    basis ``xi^k``, ``k = 2..n_basis+1`` (clamped at r_i), Gauss-Legendre quadrature.
    """
    ri, ro = params.disk_clamp_radius_m, params.disk_outer_radius_m
    h, rho, nu = params.disk_thickness_m, params.disk_density_kg_m3, params.disk_poisson_ratio
    span = ro - ri
    x, wq = np.polynomial.legendre.leggauss(n_quad)
    r = ri + 0.5 * (x + 1.0) * span
    wq = wq * 0.5 * span
    xi = (r - ri) / span
    p = np.arange(2, n_basis + 2, dtype=float)[:, None]
    psi = xi[None, :] ** p
    d1 = p * xi[None, :] ** (p - 1) / span
    d2 = p * (p - 1) * xi[None, :] ** (p - 2) / span ** 2
    lap = d2 + d1 / r
    # matrices without the common factors 2 pi D and 2 pi rho h
    k_r = (lap * wq * r) @ lap.T - (1.0 - nu) * ((d2 * wq) @ d1.T + (d1 * wq) @ d2.T)
    m_r = (psi * wq * r) @ psi.T
    lam, vec = scipy.linalg.eigh(k_r, m_r)
    c = vec[:, 0] / np.sum(vec[:, 0])  # xi = 1 at r_o: phi(r_o) = sum of coefficients
    phi_q = psi.T @ c
    xi_s = (params.slider_radius_m - ri) / span
    shape_s = float(np.sum(c * xi_s ** p[:, 0]))
    rho_h = rho * h
    modal_mass = 2.0 * np.pi * rho_h * float(np.sum(wq * r * phi_q ** 2))
    participation = 2.0 * np.pi * rho_h * float(np.sum(wq * r * phi_q))
    disk_mass = rho_h * np.pi * (ro ** 2 - ri ** 2)
    D = params.disk_youngs_modulus_pa * h ** 3 / (12.0 * (1.0 - nu ** 2))
    f_plate = float(np.sqrt(lam[0] * D / rho_h) / (2.0 * np.pi))
    return UmbrellaMode(shape_s, modal_mass, participation, disk_mass, f_plate)


@dataclass(frozen=True)
class LumpedDriveDerived:
    """Lumped masses (kg) and spring stiffnesses (N/m) derived from :class:`LumpedDriveParams`."""

    umbrella: UmbrellaMode
    umbrella_hz: float
    m_disk_at_slider: float
    m_disk_at_ramp: float
    m_arm_tip: float
    m_slider: float
    k_hub: float
    k_disk: float
    k_arm: float
    k_gimbal: float
    k_air_bearing: float


def derive_lumped_values(params: LumpedDriveParams = LumpedDriveParams()) -> LumpedDriveDerived:
    """Compute the lumped masses and stiffnesses (formulas in the module docstring)."""
    if not isinstance(params, LumpedDriveParams):
        raise ValueError(f"params must be a LumpedDriveParams, got {type(params).__name__}")
    umb = umbrella_mode(params)
    f_umb = params.disk_umbrella_hz if params.disk_umbrella_hz is not None else umb.plate_frequency_hz
    w2 = (2.0 * np.pi * f_umb) ** 2
    phi = umb.shape_at_slider
    m_ds = (umb.participation_kg - umb.modal_mass_kg) / (phi * (1.0 - phi))
    m_dr = umb.modal_mass_kg - m_ds * phi ** 2
    if not (0.0 < phi < 1.0 and m_ds > 0.0 and m_dr > 0.0):
        raise ValueError(
            "disk geometry gives a non-physical two-mass lumping (phi_s = "
            f"{phi:.3g}, m_ds = {m_ds:.3g}, m_dr = {m_dr:.3g}); move slider_radius_m toward mid-radius"
        )
    k_disk = w2 * m_dr / (1.0 - phi)
    k_hub = w2 * (m_ds + m_dr / phi)
    m_s = (params.slider_length_m * params.slider_width_m * params.slider_thickness_m
           * params.slider_density_kg_m3)
    m_a = params.arm_tip_mass_kg
    wa2 = (2.0 * np.pi * params.haa_first_bending_hz) ** 2
    k_g = params.gimbal_stiffness_n_m
    if k_g <= wa2 * m_s:
        raise ValueError(
            f"LumpedDriveParams.gimbal_stiffness_n_m = {k_g} is too soft: it must exceed "
            f"(2 pi haa_first_bending_hz)^2 m_slider = {wa2 * m_s:.3g} N/m for the HAA first bending "
            "mode to be an in-phase arm/slider mode"
        )
    # det([[k_a + k_g - w^2 m_a, -k_g], [-k_g, k_g - w^2 m_s]]) = 0 solved for k_a
    k_a = k_g * k_g / (k_g - wa2 * m_s) - k_g + wa2 * m_a
    return LumpedDriveDerived(umb, float(f_umb), m_ds, m_dr, m_a, m_s, k_hub, k_disk, k_a, k_g,
                              params.air_bearing_stiffness_n_m)


def _assemble(masses, springs, n):
    M = np.diag(masses)
    K = np.zeros((n, n))
    for i, j, k in springs:
        if j is None:
            K[i, i] += k
        else:
            K[i, i] += k
            K[j, j] += k
            K[i, j] -= k
            K[j, i] -= k
    return M, K


def build_lumped_model(params: LumpedDriveParams = LumpedDriveParams()) -> StructuralModel:
    """Build the four-DOF lumped drive model (DOF order :data:`LUMPED_DOF_NAMES`).

    Returns
    -------
    StructuralModel
        M (kg), Rayleigh C (N s/m), K (N/m), ``r = ones(4)`` (all DOFs translate
        along z).
    """
    d = derive_lumped_values(params)
    ds, dr, at, sl = range(4)
    M, K = _assemble(
        [d.m_disk_at_slider, d.m_disk_at_ramp, d.m_arm_tip, d.m_slider],
        [(ds, None, d.k_hub), (ds, dr, d.k_disk), (at, None, d.k_arm),
         (at, sl, d.k_gimbal), (sl, ds, d.k_air_bearing)],
        4,
    )
    C = rayleigh_damping(M, K, params.damping_ratio_1, params.damping_freq_1_hz,
                         params.damping_ratio_2, params.damping_freq_2_hz)
    desc = (
        "lumped 2.5-inch drive: disk umbrella {:.0f} Hz (phi_s = {:.3f}), HAA first bending {:.0f} Hz, "
        "air bearing {:.3g} N/m, Rayleigh {:.0%} at {:g} Hz / {:.0%} at {:g} Hz"
    ).format(d.umbrella_hz, d.umbrella.shape_at_slider, params.haa_first_bending_hz, d.k_air_bearing,
             params.damping_ratio_1, params.damping_freq_1_hz, params.damping_ratio_2, params.damping_freq_2_hz)
    return StructuralModel(sp.csr_matrix(M), sp.csr_matrix(C), sp.csr_matrix(K), np.ones(4),
                           LUMPED_DOF_NAMES, desc)


def component_modal_frequencies_hz(params: LumpedDriveParams = LumpedDriveParams()) -> Dict[str, float]:
    """First frequencies (Hz) of the components alone, by eigen-solution.

    ``disk_umbrella``: disk chain without the air bearing (target Table 3.1 (0,0),
    1043 Hz).  ``haa_first_bending``: arm tip + slider without the air bearing
    (target Table 3.1 HAA 1st bending, 472 Hz).
    """
    d = derive_lumped_values(params)
    out = {}
    M, K = _assemble([d.m_disk_at_slider, d.m_disk_at_ramp], [(0, None, d.k_hub), (0, 1, d.k_disk)], 2)
    out["disk_umbrella"] = float(np.sqrt(scipy.linalg.eigh(K, M, eigvals_only=True)[0]) / (2 * np.pi))
    M, K = _assemble([d.m_arm_tip, d.m_slider], [(0, None, d.k_arm), (0, 1, d.k_gimbal)], 2)
    out["haa_first_bending"] = float(np.sqrt(scipy.linalg.eigh(K, M, eigvals_only=True)[0]) / (2 * np.pi))
    return out
