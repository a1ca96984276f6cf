"""Parametric part builders: structure, supports, interfaces, mass, and Guyan-reduced versions.

Sources
-------
* Rigid-body translation of a free body: r^T M r equals the body's total mass, computed by
  hand from the parameters (volume x density; a linearly tapered strip of length L has area
  L (w0 + w1) / 2, which bilinear quads represent exactly).
* A free, unconstrained solid has exactly six rigid-body modes: K r = 0 for the three
  translations and three small rotations r = theta x (x - x0) (any FE text, e.g. Cook et al.,
  "Concepts and Applications of Finite Element Analysis", 4th ed., sec. 11.6).
* Guyan accuracy rule as in test_guyan.py: modes below f_s1 / 4 within 1 %.
* Dissertation Table 3.1: base plate modes umbrella, bending, twisting (order of shapes).
"""
import numpy as np
import pytest
import scipy.linalg as sl

from hdd_sim_ros.core.structure.guyan import guyan_reduce, select_masters
from hdd_sim_ros.core.structure.parts import (ALUMINIUM, STAINLESS, STEEL, BasePlateParams, HAAParams,
                                              HousingParams, HubParams, PivotShaftParams, PivotSleeveParams,
                                              build_base_plate, build_haa, build_housing, build_hub,
                                              build_pivot_shaft, build_pivot_sleeve)

FREE_PARTS = {"hub": build_hub, "housing": build_housing, "shaft": build_pivot_shaft,
              "sleeve": build_pivot_sleeve, "haa": build_haa}
PROMISED = {
    "hub": {"clamp": "ux uy uz rx ry rz", "fdb_journal": "ux uy ux uy", "fdb_thrust": "uz rx ry"},
    "housing": {"fdb_journal": "ux uy ux uy", "fdb_thrust": "uz rx ry", "base": "ux uy uz rx ry rz"},
    "shaft": {"base": "ux uy uz rx ry rz", "bb_upper": "ux uy uz", "bb_lower": "ux uy uz"},
    "sleeve": {"bb_upper": "ux uy uz", "bb_lower": "ux uy uz", "haa": "ux uy uz rx ry rz"},
    "haa": {"pivot": "ux uy uz rx ry rz", "slider": "ux uy uz rx ry rz", "tab": "ux uy uz rx ry"},
    "base": {"spindle": "ux uy uz rx ry rz", "pivot": "ux uy uz rx ry rz"},
}
_CACHE = {}
COARSE = {"haa": lambda: build_haa(HAAParams(max_element_m=2e-3, n_across=3)),
          "base": lambda: build_base_plate(BasePlateParams(n_length=12, n_width=8))}



def _part(name):
    if name not in _CACHE:
        _CACHE[name] = build_base_plate() if name == "base" else FREE_PARTS[name]()
    return _CACHE[name]


def _freqs(c, count):
    w = sl.eigh(c.K.toarray(), c.M.toarray(), eigvals_only=True, subset_by_index=[0, count - 1])
    return np.sign(w) * np.sqrt(np.abs(w)) / (2 * np.pi)


def _rigid_modes(c):
    """(n, 6) rigid-body vectors from DOF names and coordinates (about the centroid)."""
    kinds = [d.rpartition(".")[2] for d in c.dof_names]
    x = c.coords - c.coords.mean(axis=0)
    R = np.zeros((c.n, 6))
    ax = {"ux": 0, "uy": 1, "uz": 2, "rx": 3, "ry": 4, "rz": 5}
    for i, k in enumerate(kinds):
        a = ax[k]
        if a < 3:
            R[i, a] = 1.0
            e = np.zeros(3)
            e[a] = 1.0
            for r in range(3):             # (theta_r e_r x x) . e_a
                R[i, 3 + r] = np.cross(np.eye(3)[r], x[i])[a]
        else:
            R[i, a] = 1.0
    return R


@pytest.mark.parametrize("name", list(PROMISED))
def test_part_matrices_symmetric_and_interfaces_promised(name):
    """M, C, K symmetric (1e-12 relative); every promised interface exists with the promised kinds."""
    c = _part(name)
    for A in (c.M, c.C, c.K):
        assert abs(A - A.T).max() <= 1e-12 * abs(A).max()
    for key, kinds in PROMISED[name].items():
        got = " ".join(c.dof_names[i].rpartition(".")[2] for i in c.interfaces[key])
        assert got == kinds, key
    assert c.rotating == (name in ("hub", "sleeve", "haa"))


@pytest.mark.slow
@pytest.mark.parametrize("name", list(FREE_PARTS))
def test_free_part_has_six_rigid_body_modes(name):
    """K r = 0 (1e-9 relative) for the 6 rigid-body vectors, and exactly 6 frequencies below
    1 % of the first elastic one (HAA on its coarse mesh, for speed)."""
    c = COARSE[name]() if name in COARSE else _part(name)
    R = _rigid_modes(c)
    K = c.K.toarray()
    assert np.linalg.norm(K @ R) <= 1e-9 * np.linalg.norm(K) * np.linalg.norm(R)
    f = _freqs(c, 7)
    assert np.all(np.abs(f[:6]) < 0.01 * f[6])


@pytest.mark.slow
def test_base_plate_is_positive_definite_on_its_screws():
    """Held at its screw points the plate has no rigid-body mode: K is positive definite
    (Cholesky succeeds). Its mode shapes (umbrella, bending, twisting of Table 3.1) are
    tested in test/test_part_frequencies.py."""
    c = _part("base")
    sl.cholesky(c.K.toarray())


@pytest.mark.parametrize("support", ["elastic", "free"])
def test_base_plate_support_options(support):
    """Elastic screws: positive definite; free: 6 rigid-body modes (K r = 0, 1e-9 relative)."""
    c = build_base_plate(BasePlateParams(support=support, n_length=8, n_width=6))
    if support == "elastic":
        sl.cholesky(c.K.toarray())
    else:
        R = _rigid_modes(c)
        assert np.linalg.norm(c.K.toarray() @ R) <= 1e-9 * np.linalg.norm(c.K.toarray()) * np.linalg.norm(R)


def _rigid_mass(c, axis):
    r = c.influence(axis)
    return float(r @ (c.M @ r))


def test_rigid_translation_mass_equals_hand_computed_mass():
    """r^T M r along x, y, z equals the total mass from the parameters (1e-9 relative) for the
    base plate, hub and HAA (tapered strips, hinge, flexure, slider block; the load beam weighs its
    mass gauge)."""
    p = BasePlateParams()
    expect = {"base": ALUMINIUM.rho_kg_m3 * p.length_m * p.width_m * p.thickness_m}
    h = HubParams()
    shaft = np.pi * h.shaft_radius_m**2 * (h.hub_top_z_m - h.thrust_z_m)
    cup = np.pi * (h.cup_outer_radius_m**2 - h.cup_inner_radius_m**2) * (h.hub_top_z_m - h.cup_bottom_z_m)
    flange = np.pi * (h.flange_outer_radius_m**2 - h.clamp_radius_m**2) * h.flange_thickness_m
    expect["hub"] = STEEL.rho_kg_m3 * (shaft + cup + flange)
    a = HAAParams()
    arm = (a.arm_length_m - a.arm_bore_radius_m) * (a.arm_root_width_m + a.arm_tip_width_m) / 2 * a.arm_thickness_m
    w_at = lambda s: a.load_beam_root_width_m + s / a.load_beam_length_m * (a.load_beam_tip_width_m - a.load_beam_root_width_m)
    hinge = a.hinge_length_m * (w_at(0) + w_at(a.hinge_length_m)) / 2 * a.hinge_thickness_m
    beam = ((a.load_beam_length_m - a.hinge_length_m) * (w_at(a.hinge_length_m) + w_at(a.load_beam_length_m)) / 2
            + a.tab_length_m * a.load_beam_tip_width_m) * a.load_beam_mass_thickness_m
    flex = a.flexure_length_m * a.flexure_width_m * a.flexure_thickness_m
    expect["haa"] = (ALUMINIUM.rho_kg_m3 * arm + STAINLESS.rho_kg_m3 * (hinge + beam + flex) + a.slider_mass_kg)
    comps = {"base": build_base_plate(BasePlateParams(support="free")), "hub": _part("hub"), "haa": _part("haa")}
    for name, c in comps.items():
        for axis in range(3):
            assert abs(_rigid_mass(c, axis) / expect[name] - 1) < 1e-9, (name, axis)


@pytest.mark.slow
@pytest.mark.parametrize("name,n_masters", [("hub", 30), ("housing", 36), ("shaft", 48), ("sleeve", 48),
                                            ("haa", 60), ("base", 60)])
def test_reduced_part_keeps_low_modes(name, n_masters):
    """Guyan-reduced part (Shah-Raymund masters, interfaces kept) reproduces its first 4 elastic
    modes within 1 % and, for free parts, its 6 rigid-body modes (coarser meshes for the HAA
    and base plate to keep the test fast). Below f_s1 / 4 is checked in test_guyan.py; on the
    base plate that rule alone is not sufficient (a mode at 0.25 f_s1 was 2 % off), so parts
    are checked on the modes of interest."""
    c = COARSE[name]() if name in COARSE else _part(name)
    r = guyan_reduce(c, select_masters(c, n_masters))
    assert set(r.interfaces) == set(c.interfaces)
    n_rigid = 0 if name == "base" else 6
    full = _freqs(c, n_rigid + 4)
    red = _freqs(r, n_rigid + 4)
    if n_rigid:
        assert np.all(np.abs(red[:6]) < 0.01 * red[6])
    assert np.all(np.abs(red[n_rigid:] / full[n_rigid:] - 1) < 0.01)


def test_default_layout_interfaces_coincide():
    """Default parameters put tied interfaces at the same drive-frame position (1e-12 m):
    housing base / base-plate spindle, shaft base / base-plate pivot, sleeve haa / HAA pivot,
    hub and housing journal and thrust nodes, shaft and sleeve bearing nodes."""
    def at(c, key):
        return np.unique(np.round(c.coords[c.interfaces[key]], 12), axis=0)
    pairs = [(("housing", "base"), ("base", "spindle")), (("shaft", "base"), ("base", "pivot")),
             (("sleeve", "haa"), ("haa", "pivot")), (("hub", "fdb_journal"), ("housing", "fdb_journal")),
             (("hub", "fdb_thrust"), ("housing", "fdb_thrust")), (("shaft", "bb_upper"), ("sleeve", "bb_upper")),
             (("shaft", "bb_lower"), ("sleeve", "bb_lower"))]
    for (a, ka), (b, kb) in pairs:
        assert np.allclose(at(_part(a), ka), at(_part(b), kb), atol=1e-12), (a, ka, b, kb)


@pytest.mark.parametrize("cls,field,value,match", [
    (BasePlateParams, "thickness_m", -1e-3, "BasePlateParams.thickness_m"),
    (BasePlateParams, "support", "glued", "BasePlateParams.support must be one of"),
    (HubParams, "shaft_radius_m", 0.0, "HubParams.shaft_radius_m"),
    (HousingParams, "stator_mass_kg", -1.0, "HousingParams.stator_mass_kg"),
    (PivotShaftParams, "bb_upper_z_m", 5e-3, "PivotShaftParams.bb_upper_z_m"),
    (PivotSleeveParams, "outer_radius_m", 1e-3, "inner_radius_m must be below outer_radius_m"),
    (HAAParams, "hinge_thickness_m", -1e-5, "HAAParams.hinge_thickness_m"),
    (HAAParams, "n_across", 4, "HAAParams.n_across must be an odd int"),
])
def test_bad_parameters_name_the_field(cls, field, value, match):
    """Invalid parameters raise ValueError naming the field (and the fix)."""
    with pytest.raises(ValueError, match=match):
        cls(**{field: value})


def test_dimple_unload_per_g_is_the_propped_cantilever_reaction():
    """``dimple_unload_per_g`` on a load beam that is a uniform beam clamped at the swage (rigid,
    massless arm), propped at the dimple and overhanging by the tab (massless, soft flexure):
    the prop reaction of a uniform load q on span L with overhang a is
    q (3 L / 8 + a + 3 a^2 / (4 L)) whatever the bending stiffness (beam theory, superposition
    of cantilever deflections); 1 % for the plate strip's shear and anticlastic terms."""
    import dataclasses
    from hdd_sim_ros.core.structure.parts_actuator import dimple_unload_per_g
    from hdd_sim_ros.units import STANDARD_GRAVITY_M_S2 as G_STANDARD
    from hdd_sim_ros.core.structure.parts_builder import Material
    t, w = 80e-6, 2.0e-3
    p = dataclasses.replace(
        HAAParams(), arm_material=Material(1e15, 0.3, 1e-6), flexure_material=Material(1e3, 0.3, 1e-6),
        hinge_thickness_m=t, load_beam_thickness_m=t, load_beam_mass_thickness_m=t,
        load_beam_root_width_m=w, load_beam_tip_width_m=w, flexure_gap_m=0.0, damping=None)
    q = STAINLESS.rho_kg_m3 * t * w * G_STANDARD
    L, a = p.load_beam_length_m, p.tab_length_m
    expect = q * (3 * L / 8 + a + 3 * a**2 / (4 * L))
    assert abs(dimple_unload_per_g(p) / expect - 1) < 0.01


def test_default_haa_lifts_off_at_523_g():
    """The default HAA keeps the femto's 1.5 gf preload at the dimple up to 523 G quasi-static
    (config/drives/README.md: the load beam was sized for it; 1 %)."""
    from hdd_sim_ros.core.structure.parts_actuator import dimple_unload_per_g
    from hdd_sim_ros.units import STANDARD_GRAVITY_M_S2 as G_STANDARD
    lift_off_g = 1.5e-3 * G_STANDARD / dimple_unload_per_g()
    assert abs(lift_off_g / 523.0 - 1) < 0.01
