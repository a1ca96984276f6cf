"""Head actuator assembly (section 2.2.5): arm, load beam, flexure, dimple and slider.

Geometry (all in the drive frame; the assembly is built along its own axis ``e_s`` from the
pivot toward the slider, ``e_s = (-cos a, sin a, 0)`` for ``arm_angle_rad = a``):

* **arm** -- MITC4 plate strip from the pivot bore (``arm_bore_radius_m``) to the swage point
  at ``arm_length_m``, width tapering ``arm_root_width_m`` -> ``arm_tip_width_m``, thickness
  ``arm_thickness_m``. Its root row is rigidly linked to the 6-DOF ``pivot`` node on the
  pivot axis (rigid bore; the sleeve's ``haa`` node ties there).
* **load beam** -- MITC4 strip from the swage point to the tab tip; the first
  ``hinge_length_m`` is the thin spring (hinge) region of thickness ``hinge_thickness_m``,
  the rest ``load_beam_thickness_m``, an *equivalent* flat thickness for the formed rails'
  bending stiffness, with the mass of ``load_beam_mass_thickness_m`` (sheet and rails as one
  flat stainless gauge: a railed load beam is far stiffer than a flat sheet of its mass);
  width tapering ``load_beam_root_width_m`` -> ``load_beam_tip_width_m``. The swage (boss)
  is rigid: arm tip row and load-beam root row are linked to one ``swage`` node.
* **flexure** -- two thin outrigger strips of frame elements (each ``flexure_width_m / 2``
  wide, ``flexure_thickness_m`` thick, ``flexure_length_m`` long, ``flexure_gap_m`` apart
  centre to centre; ``flexure_gap_m = 0`` gives one strip of the full width on the axis)
  from the weld line on the load beam (rigid across the load-beam width) to the tongue at
  the dimple, in the slider-back plane; their ends at the tongue move with the slider. It
  stands for the gimbal: bending/torsion of the outriggers give pitch and roll stiffness.
* **dimple** -- an axial (z) spring ``dimple_stiffness_n_m`` between the load beam's node at
  the dimple and the tongue node (dimple preload contact, always closed); with
  ``build_haa(p, dimple_contact=True)`` the spring is left out and the load-beam node is the
  interface ``dimple``, for the unilateral dimple/limiter contact of :mod:`.hga_contact`.
* **slider** -- a rigid 6-DOF mass at ``slider`` (centre of the slider), mass and inertias
  of a ``slider_length_m`` x ``slider_width_m`` x ``slider_thickness_m`` block of
  ``slider_density_kg_m3``, long axis along ``e_s``; the tongue node is rigidly attached.

Planes: slider centre at ``z = -(disk_thickness_m + slider_thickness_m) / 2`` (flying height
neglected), flexure in the slider-back plane, arm and load beam share the plane
``dimple_height_m`` below it (arm offset and preload bend ignored).

Interfaces: ``pivot`` (6 DOF), ``slider`` (6 DOF, node ``slider``), ``tab`` (ux uy uz rx ry of
the load beam's tip centre node). The part is free (6 rigid-body modes) until tied.

What drives what (tuning guide for Table 3.1: 472, 1631, 2489 Hz):
  1st bending  -- hinge thickness/length (the soft spring) and the load-beam mass;
  2nd bending  -- arm thickness, length and width (arm bending with the suspension);
  flexure      -- the gimbal: flexure width, thickness, length and outrigger gap, slider mass;
  3rd bending  -- load-beam thickness (kept above the flexure mode).

"Flexure" mode (Table 3.1's third HAA mode) is taken to be the lowest gimbal mode: the
slider rocking on the flexure outriggers (with the defaults a roll about the arm axis with
some lateral sway of the slider, the pitch mode next at about 2.86 kHz), i.e. a mode with
more than half of the kinetic energy in the slider and more than half of the strain energy
in the flexure and dimple (the ``flexure`` label of :mod:`.modes` uses the same slider
kinetic-energy criterion). Defaults (hinge, arm and flexure width) were fitted with
``tools/calibration/tune_parts.py``: 472.0 / 1631.0 / 2489.0 Hz with the pivot fixed (flexure gauge
14 um, 2 mm outriggers 1.4 mm apart, load beam 100 um equivalent thickness put the
third bending mode above the gimbal modes).

G-lift-off (:func:`dimple_unload_per_g`): the load beam's mass, not Table 3.1, sets the shock
at which the dimple opens; the reference's drive survives 400 G / 2 ms (Figs. 3.3-3.7), which a
flat 100 um load beam 15 mm long (39 mg, lift-off 117 G at 1.5 gf) cannot. The default load
beam is 10 mm long (on a 25 mm arm: the slider where it was), 3.5 -> 1.5 mm wide, with the
mass of a 25 um gauge (7 mg) and a 40 um hinge: it unloads the dimple by 0.0281 mN per G, so
1.5 gf lifts off at 523 G quasi-static.
"""
from __future__ import annotations

from dataclasses import dataclass, fields, replace

import numpy as np
import scipy.sparse.linalg as spla

from hdd_sim_ros.core.structure.component import Component
from hdd_sim_ros.core.structure.parts_builder import (ALUMINIUM, KINDS6, STAINLESS, Material, PartBuilder, RayleighDamping, axis_grid,
                            check_positive, rect_section, strip_mesh)
from hdd_sim_ros.units import STANDARD_GRAVITY_M_S2

__all__ = ["HAAParams", "build_haa", "dimple_unload_per_g"]


@dataclass(frozen=True)
class HAAParams:
    """Head actuator assembly parameters; m, Pa, kg, N/m (see module docstring)."""

    pivot_xy_m: tuple = (0.032, 0.0)
    arm_angle_rad: float = 0.6
    arm_length_m: float = 0.025
    arm_bore_radius_m: float = 4.0e-3
    arm_root_width_m: float = 9.0e-3
    arm_tip_width_m: float = 5.0e-3
    arm_thickness_m: float = 0.731e-3        # Table 3.1 fit (2nd bending), tools/calibration/tune_parts.py
    arm_material: Material = ALUMINIUM
    hinge_length_m: float = 2.0e-3
    hinge_thickness_m: float = 39.8e-6       # Table 3.1 fit (1st bending), tools/calibration/tune_parts.py
    load_beam_length_m: float = 0.010
    load_beam_root_width_m: float = 3.5e-3
    load_beam_tip_width_m: float = 1.5e-3
    load_beam_thickness_m: float = 0.10e-3
    load_beam_mass_thickness_m: float = 25e-6   # sheet + rails as a flat stainless gauge: G-lift-off 523 G
    load_beam_material: Material = STAINLESS
    tab_length_m: float = 1.5e-3
    flexure_length_m: float = 2.0e-3
    flexure_width_m: float = 0.1744e-3       # Table 3.1 fit (flexure mode), tools/calibration/tune_parts.py
    flexure_thickness_m: float = 14e-6
    flexure_gap_m: float = 1.4e-3            # two gimbal outriggers 1.4 mm apart (0: one strip)
    flexure_material: Material = STAINLESS
    dimple_stiffness_n_m: float = 1.0e6
    dimple_height_m: float = 0.05e-3
    slider_length_m: float = 0.85e-3
    slider_width_m: float = 0.70e-3
    slider_thickness_m: float = 0.23e-3
    slider_density_kg_m3: float = 4250.0
    disk_thickness_m: float = 0.8e-3
    n_across: int = 5
    max_element_m: float = 1.0e-3
    damping: RayleighDamping | None = RayleighDamping()

    def __post_init__(self):
        positive = [f.name for f in fields(self) if f.name.endswith(("_m", "_n_m", "_kg_m3"))
                    and f.name not in ("pivot_xy_m",)]
        check_positive(self, *[f for f in positive if f != "flexure_gap_m"])
        if not (np.isfinite(self.flexure_gap_m) and 0.0 <= self.flexure_gap_m < self.load_beam_tip_width_m):
            raise ValueError("HAAParams.flexure_gap_m must be in [0, load_beam_tip_width_m) (0: one strip)")
        if not (isinstance(self.n_across, int) and self.n_across >= 3 and self.n_across % 2 == 1):
            raise ValueError(f"HAAParams.n_across must be an odd int >= 3 (a centre node), got {self.n_across!r}")
        if not self.arm_bore_radius_m < self.arm_length_m:
            raise ValueError("HAAParams.arm_bore_radius_m must be shorter than arm_length_m")
        if not self.hinge_length_m + self.flexure_length_m < self.load_beam_length_m:
            raise ValueError("HAAParams: hinge_length_m + flexure_length_m must be below load_beam_length_m")

    @property
    def e_s(self) -> np.ndarray:
        """Unit vector (x, y) from the pivot toward the slider."""
        return np.array([-np.cos(self.arm_angle_rad), np.sin(self.arm_angle_rad)])

    @property
    def plane_z_m(self) -> float:
        """Mid-plane z of arm and load beam (m); the sleeve's ``haa`` node must sit here."""
        return -(0.5 * self.disk_thickness_m + self.slider_thickness_m + self.dimple_height_m)

    @property
    def slider_xyz_m(self) -> np.ndarray:
        """(3,) slider centre in the drive frame, m."""
        s = self.arm_length_m + self.load_beam_length_m
        xy = np.asarray(self.pivot_xy_m, float) + s * self.e_s
        return np.array([xy[0], xy[1], -0.5 * (self.disk_thickness_m + self.slider_thickness_m)])

    @property
    def slider_mass_kg(self) -> float:
        return self.slider_density_kg_m3 * self.slider_length_m * self.slider_width_m * self.slider_thickness_m


def _slider_mass_matrix(p: HAAParams) -> np.ndarray:
    """(6, 6) rigid-block mass at the slider centre, inertia rotated to the drive frame."""
    m, L, W, T = p.slider_mass_kg, p.slider_length_m, p.slider_width_m, p.slider_thickness_m
    I_local = np.diag([m * (W**2 + T**2), m * (L**2 + T**2), m * (L**2 + W**2)]) / 12.0
    es = np.r_[p.e_s, 0.0]
    R = np.column_stack([es, np.cross([0.0, 0.0, 1.0], es), [0.0, 0.0, 1.0]])
    out = np.zeros((6, 6))
    out[:3, :3] = m * np.eye(3)
    out[3:, 3:] = R @ I_local @ R.T
    return out


def _load_beam_section(p: HAAParams) -> Material:
    """The load beam's equivalent flat plate: stiffness of ``load_beam_thickness_m``, mass of
    ``load_beam_mass_thickness_m`` (the density scaled by their ratio)."""
    m = p.load_beam_material
    return replace(m, rho_kg_m3=m.rho_kg_m3 * p.load_beam_mass_thickness_m / p.load_beam_thickness_m)


def build_haa(p: HAAParams = HAAParams(), dimple_contact: bool = False) -> Component:
    """Full FE model of the head actuator assembly (see module docstring); rotating part II.

    ``dimple_contact=True`` leaves the dimple spring out of K and adds the interface
    ``dimple`` (``uz`` of the load beam's node at the dimple), so that the unilateral dimple
    and limiter contact of :mod:`.hga_contact` can act between it and ``slider.uz`` (the
    tongue sits at the slider's xy and is rigidly attached, so its ``uz`` is the slider's).
    """
    b = PartBuilder("haa")
    z_lb = p.plane_z_m
    z_back = z_lb + p.dimple_height_m
    piv = np.asarray(p.pivot_xy_m, float)
    es = p.e_s
    mid = p.n_across // 2
    s_swage = p.arm_length_m
    s_dimple = s_swage + p.load_beam_length_m
    s_weld = s_dimple - p.flexure_length_m
    s_tip = s_dimple + p.tab_length_m

    pivot = b.add_nodes(["pivot"], [[piv[0], piv[1], z_lb]])[0]
    swage_xy = piv + s_swage * es
    swage = b.add_nodes(["swage"], [[swage_xy[0], swage_xy[1], z_lb]])[0]

    # 1. arm strip, rigid bore at the pivot, rigid swage at the tip
    s_arm = axis_grid([p.arm_bore_radius_m, s_swage], p.max_element_m)
    frac = (s_arm - s_arm[0]) / (s_arm[-1] - s_arm[0])
    half = 0.5 * (p.arm_root_width_m + frac * (p.arm_tip_width_m - p.arm_root_width_m))
    arm, quads = strip_mesh(b, "a", s_arm, half, p.n_across, piv, es, z_lb)
    b.add_plates(quads, p.arm_thickness_m, p.arm_material)
    b.rigid_link(pivot, arm[0])

    # 2. load beam strip: hinge, beam, tab
    s_lb = axis_grid([s_swage, s_swage + p.hinge_length_m, s_weld, s_dimple, s_tip], 0.5 * p.max_element_m)
    frac = np.clip((s_lb - s_swage) / p.load_beam_length_m, 0.0, 1.0)
    half = 0.5 * (p.load_beam_root_width_m + frac * (p.load_beam_tip_width_m - p.load_beam_root_width_m))
    lb, quads = strip_mesh(b, "l", s_lb, half, p.n_across, piv, es, z_lb)
    s_mid = 0.5 * (s_lb[:-1] + s_lb[1:])
    in_hinge = np.repeat(s_mid < s_swage + p.hinge_length_m - 1e-12, p.n_across - 1)
    b.add_plates(quads[in_hinge], p.hinge_thickness_m, p.load_beam_material)
    b.add_plates(quads[~in_hinge], p.load_beam_thickness_m, _load_beam_section(p))
    b.rigid_link(swage, np.r_[arm[-1], lb[0]])

    # 3. flexure: one strip on the axis (flexure_gap_m = 0) or two outrigger strips at
    #    +-flexure_gap_m / 2, each half the width, from the weld line (rigid across the
    #    load beam) to the tongue, whose nodes are rigidly attached to the slider
    i_weld = int(np.argmin(np.abs(s_lb - s_weld)))
    i_dimple = int(np.argmin(np.abs(s_lb - s_dimple)))
    s_fx = axis_grid([s_weld, s_dimple], 0.5e-3)
    et = np.array([-es[1], es[0]])
    weld = b.add_nodes(["weld"], [[*(piv + s_weld * es), z_back]])[0]
    tongue = b.add_nodes(["tongue"], [[*(piv + s_dimple * es), z_back]])[0]
    b.rigid_link(weld, lb[i_weld])
    tongue_ends = []
    if p.flexure_gap_m > 0:
        A, Iy, Iz, J = rect_section(0.5 * p.flexure_width_m, p.flexure_thickness_m)
        offsets = {"fl": 0.5 * p.flexure_gap_m, "fr": -0.5 * p.flexure_gap_m}
    else:
        A, Iy, Iz, J = rect_section(p.flexure_width_m, p.flexure_thickness_m)
        offsets = {"f": 0.0}
    for prefix, off in offsets.items():
        if off == 0.0:
            inner = b.add_nodes([f"{prefix}{i}" for i in range(1, s_fx.size - 1)],
                                np.c_[piv + s_fx[1:-1, None] * es, np.full(s_fx.size - 2, z_back)])
            chain = np.r_[weld, inner, tongue]
        else:
            xy = piv + s_fx[:, None] * es + off * et
            chain = b.add_nodes([f"{prefix}{i}" for i in range(s_fx.size)], np.c_[xy, np.full(s_fx.size, z_back)])
            b.rigid_link(weld, [chain[0]])
            tongue_ends.append(chain[-1])
        # local e2 = drive z, e3 in-plane: the soft out-of-plane bending (w t^3/12) is about e3
        b.add_frames(chain[:-1], chain[1:], p.flexure_material, A, Iz, Iy, J, ref=[0.0, 0.0, 1.0])
    fx = np.array([weld, tongue])

    # 4. slider rigid mass with the tongue attached; dimple spring to the load beam
    slider = b.add_nodes(["slider"], [p.slider_xyz_m])[0]
    b.add_mass(slider, _slider_mass_matrix(p))
    b.rigid_link(slider, [fx[-1], *tongue_ends])
    interfaces = {"pivot": [("pivot", KINDS6)], "slider": [("slider", KINDS6)],
                  "tab": [(b._names[lb[-1, mid]], ("ux", "uy", "uz", "rx", "ry"))]}
    if dimple_contact:
        interfaces["dimple"] = [(b._names[lb[i_dimple, mid]], ("uz",))]
    else:
        b.add_spring(int(lb[i_dimple, mid]), int(fx[-1]), {"uz": p.dimple_stiffness_n_m})
    return b.build(interfaces, rotating=True, damping=p.damping)


def dimple_unload_per_g(p: HAAParams = HAAParams()) -> float:
    """Quasi-static loss of dimple force per G of positive shock, N/G (the HAA's G-lift-off is
    the preload divided by this).

    The HAA fixed at the pivot, the slider held by the air bearing (its uz, rx, ry fixed) and
    the load beam's dimple node held: under a uniform 1 G body load along z the reaction at the
    dimple node is what the suspension's own inertia takes off the dimple (the slider's inertia
    goes to the air bearing, not the dimple)."""
    c = build_haa(p, dimple_contact=True)
    dimple = int(c.interfaces["dimple"][0])
    held = set(c.interfaces["pivot"].tolist()) | {c.index("slider.uz"), c.index("slider.rx"),
                                                  c.index("slider.ry"), dimple}
    free = np.array(sorted(set(range(c.n)) - held))
    load = -(c.M @ c.influence(2)) * STANDARD_GRAVITY_M_S2
    K = c.K.tocsc()
    u = np.zeros(c.n)
    u[free] = spla.spsolve(K[free][:, free], load[free])
    return float(abs((K @ u - load)[dimple]))
