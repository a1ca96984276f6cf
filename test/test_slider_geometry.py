"""ABS geometry (rails, walls, taper, curvature, TFC) and the slider YAML format.

Expected values are closed forms of the recess rules of shared/reference/cml_rail_format.md
(a flat depth, a plane through three points, linear wall profiles, the taper and crown
formulas, the Gaussian peak) or the independent point-in-polygon of matplotlib.path.
"""
import copy
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from matplotlib.path import Path as MplPath

from hdd_sim_ros.core.airbearing.design.geometry import (BumpProtrusion, MapProtrusion, Rail, SliderGeometry,
                                                 WallProfile)
from hdd_sim_ros.core.airbearing.design.polygon import PointIndex, contains
from hdd_sim_ros.core.airbearing.design.slider_file import case_from_dict, load_slider, standard_air

SLIDERS = Path(__file__).resolve().parents[1] / "config" / "sliders"
UM, MM, NM = 1e-6, 1e-3, 1e-9

BOX = ((0.2 * MM, 0.2 * MM), (0.6 * MM, 0.2 * MM), (0.6 * MM, 0.5 * MM), (0.2 * MM, 0.5 * MM))


def _slider(**kw):
    base = dict(length_m=1 * MM, width_m=0.8 * MM, thickness_m=0.3 * MM, base_recess_m=2 * UM)
    base.update(kw)
    return SliderGeometry(**base)


def test_recess_is_base_outside_and_depth_inside_with_edges_inside():
    """Rule 1-2 of the CML note: base outside, rail depth inside, on-edge and vertex inside."""
    g = _slider(rails=(Rail("box", BOX, depth_m=0.1 * UM),))
    x = np.array([0.1, 0.4, 0.2, 0.4, 0.6, 0.61]) * MM
    y = np.array([0.1, 0.3, 0.2, 0.5, 0.35, 0.35]) * MM
    expected = np.array([2, 0.1, 0.1, 0.1, 0.1, 2]) * UM
    np.testing.assert_allclose(g.recess_m(x, y), expected, rtol=0, atol=1e-18)


def test_later_rail_wins_where_rails_overlap():
    """CML precedence: rails tested from last to first, the first containing sets the depth."""
    inner = ((0.3 * MM, 0.3 * MM), (0.5 * MM, 0.3 * MM), (0.5 * MM, 0.4 * MM), (0.3 * MM, 0.4 * MM))
    a = _slider(rails=(Rail("box", BOX, depth_m=0.1 * UM), Rail("pad", inner, depth_m=0.0)))
    b = _slider(rails=(Rail("pad", inner, depth_m=0.0), Rail("box", BOX, depth_m=0.1 * UM)))
    p = (0.4 * MM, 0.35 * MM)
    assert a.recess_m(*p) == 0.0
    assert b.recess_m(*p) == pytest.approx(0.1 * UM, abs=1e-18)


def test_plane_rail_matches_plane_through_three_vertices():
    """istep == 0: recess = the plane through (x_i, y_i, d_i), i = 1..3 (closed form)."""
    d = (0.0, 0.2 * UM, 0.5 * UM)
    g = _slider(rails=(Rail("ramp", BOX, plane_depths_m=d),))
    # plane through (0.2,0.2,0), (0.6,0.2,0.2), (0.6,0.5,0.5) mm/um: d = 0.5 (x-0.2)/1 ... solve by hand:
    # along x: 0.2 um per 0.4 mm -> 0.5 um/mm; along y: 0.3 um per 0.3 mm -> 1 um/mm
    x, y = 0.45 * MM, 0.33 * MM
    expected = (0.5 * (0.45 - 0.2) + 1.0 * (0.33 - 0.2)) * UM
    assert g.recess_m(x, y) == pytest.approx(expected, rel=1e-12)


def test_wall_profile_interpolates_outward_distance():
    """A linear wall 0.1 -> 2 um over 10 um outside a 0.1 um rail: r(d) = 0.1 + 0.19 d/um."""
    wall = WallProfile("w", (0.0, 10 * UM), (0.1 * UM, 2.0 * UM))
    g = _slider(rails=(Rail("box", BOX, depth_m=0.1 * UM, edge_walls=("w",) * 4),), walls=(wall,))
    d = np.array([0.0, 2.5, 5.0, 9.0, 12.0]) * UM
    r = g.recess_m(0.6 * MM + d, np.full(d.shape, 0.35 * MM))
    expected = np.minimum(0.1 * UM + 0.19 * d, 2 * UM)
    np.testing.assert_allclose(r, expected, rtol=1e-12, atol=1e-18)
    # a wall does not rise above a deeper etch: inside the rail it is not applied
    assert g.recess_m(0.55 * MM, 0.35 * MM) == pytest.approx(0.1 * UM, abs=1e-18)


def test_taper_gives_angle_times_distance_from_taper_end():
    """Rule 4: r = max(angle (Lt - x), r) for x < Lt."""
    g = _slider(rails=(Rail("all", ((0, 0), (1 * MM, 0), (1 * MM, 0.8 * MM), (0, 0.8 * MM)), depth_m=0.0),),
                taper_length_m=0.2 * MM, taper_angle_rad=0.01)
    x = np.array([0.0, 0.05, 0.1999, 0.3]) * MM
    expected = np.maximum(0.01 * (0.2 * MM - x), 0.0)
    np.testing.assert_allclose(g.recess_m(x, np.full(4, 0.4 * MM)), expected, rtol=1e-12, atol=1e-18)


def test_crown_camber_twist_follow_cml_formula():
    """Rule 5 at chosen points: centre -crown-camber; corners only twist (xi, eta in {0, 1})."""
    g = _slider(crown_m=20 * NM, camber_m=5 * NM, twist_m=3 * NM)
    L, W = g.length_m, g.width_m
    assert g.recess_m(L / 2, W / 2) == pytest.approx(2 * UM - 25 * NM, rel=1e-12)
    assert g.recess_m(0.0, 0.0) == pytest.approx(2 * UM - 3 * NM, rel=1e-12)      # 4 (-1/2)(-1/2) = 1
    assert g.recess_m(L, 0.0) == pytest.approx(2 * UM + 3 * NM, rel=1e-12)        # 4 (1/2)(-1/2) = -1


@pytest.mark.parametrize("shape", ["gaussian", "cosine"])
def test_tfc_bump_lowers_recess_by_peak_at_centre(shape):
    """Rule 6: the protrusion peak is subtracted at its centre; far away nothing changes."""
    bump = BumpProtrusion(8 * NM, 0.5 * MM, 0.4 * MM, 20 * UM, 30 * UM, shape)
    g = _slider(protrusion=bump)
    assert g.recess_m(0.5 * MM, 0.4 * MM) == pytest.approx(2 * UM - 8 * NM, rel=1e-12)
    assert g.recess_m(0.1 * MM, 0.1 * MM) == pytest.approx(2 * UM, rel=1e-12)
    assert g.recess_m(0.5 * MM, 0.4 * MM, protrusion_scale=0.0) == pytest.approx(2 * UM, rel=1e-12)


def test_height_map_is_exact_for_bilinear_surface():
    """Bilinear interpolation reproduces h = a + b x + c y + d x y exactly."""
    gx, gy = np.array([0.0, 0.3, 1.0]) * MM, np.array([0.0, 0.5, 0.8]) * MM
    f = lambda x, y: 1 * NM + 2e-6 * x + 3e-6 * y + 4e-3 * x * y  # noqa: E731
    X, Y = np.meshgrid(gx, gy)
    m = MapProtrusion(tuple(gx), tuple(gy), tuple(map(tuple, f(X, Y))))
    rng = np.random.default_rng(1)
    x, y = rng.uniform(0, 1 * MM, 50), rng.uniform(0, 0.8 * MM, 50)
    np.testing.assert_allclose(m.height_m(x, y), f(x, y), rtol=1e-12)


def test_point_in_polygon_matches_matplotlib_on_random_star():
    """Crossing-number kernel vs matplotlib.path (independent), points off the edges."""
    rng = np.random.default_rng(7)
    ang = np.sort(rng.uniform(0, 2 * np.pi, 25))
    rad = rng.uniform(0.3, 1.0, 25)
    poly = np.column_stack([rad * np.cos(ang), rad * np.sin(ang)])
    pts = rng.uniform(-1, 1, (20000, 2))
    idx = PointIndex(pts[:, 0], pts[:, 1])
    mine = np.empty(len(pts), bool)
    mine[idx.order] = contains(idx, poly)
    ref = MplPath(poly).contains_points(pts)
    assert np.array_equal(mine, ref)


def test_recess_of_half_a_million_points_takes_under_a_second():
    """Speed contract of the solver engineer (measured ~0.1 s for the shipped femto)."""
    case = load_slider(SLIDERS / "femto_multidepth_tfc.yaml")
    g = case.geometry
    X, Y = np.meshgrid(np.linspace(0, g.length_m, 801), np.linspace(0, g.width_m, 641))
    t0 = time.perf_counter()
    r = g.recess_m(X, Y)
    assert time.perf_counter() - t0 < 1.0
    assert r.shape == X.shape


def test_edges_are_sorted_unique_vertex_coordinates():
    g = _slider(rails=(Rail("box", BOX, depth_m=0.0),), taper_length_m=0.1 * MM)
    np.testing.assert_allclose(g.edges_x_m(), np.array([0, 0.1, 0.2, 0.6, 1.0]) * MM)
    np.testing.assert_allclose(g.edges_y_m(), np.array([0, 0.2, 0.5, 0.8]) * MM)


# -- shipped designs ------------------------------------------------------------------------
@pytest.mark.parametrize("name,point_mm,depth_um", [
    ("pico_taper_flat", (0.6, 0.15), 0.0), ("pico_taper_flat", (0.6, 0.5), 10.0),
    ("femto_multidepth", (0.03, 0.35), 0.15), ("femto_multidepth", (0.15, 0.35), 0.0),
    ("femto_multidepth", (0.45, 0.35), 1.5), ("femto_multidepth", (0.80, 0.35), 0.0),
    ("femto_multidepth", (0.62, 0.35), 0.15)])
def test_shipped_design_has_its_documented_depths(name, point_mm, depth_um):
    """Depths stated in the design file at points on each level, curvature removed by hand."""
    g = load_slider(SLIDERS / f"{name}.yaml").geometry
    x, y = point_mm[0] * MM, point_mm[1] * MM
    xi, eta = x / g.length_m, y / g.width_m
    curv = g.crown_m * 4 * xi * (1 - xi) + g.camber_m * 4 * eta * (1 - eta)
    taper = max(g.taper_angle_rad * (g.taper_length_m - x), 0.0)
    assert g.recess_m(x, y) == pytest.approx(max(depth_um * UM, taper) - curv, abs=1e-15)


def test_tfc_design_protrudes_peak_at_head():
    plain = load_slider(SLIDERS / "femto_multidepth.yaml").geometry
    tfc = load_slider(SLIDERS / "femto_multidepth_tfc.yaml").geometry
    p = (0.835 * MM, 0.35 * MM)
    assert plain.recess_m(*p) - tfc.recess_m(*p) == pytest.approx(8 * NM, rel=1e-9)


def test_standard_air_matches_cml_note_values():
    """CML note: 1.837e-5 Pa s and 68.6 nm at 25 C, 101325 Pa (4 significant digits)."""
    air = standard_air(25.0)
    assert air.viscosity_pa_s == pytest.approx(1.837e-5, rel=5e-4)
    assert air.mean_free_path_m == pytest.approx(68.6e-9, rel=1e-3)


def test_override_changes_operating_point():
    case = load_slider(SLIDERS / "femto_multidepth.yaml", {"operating.rpm": "5400", "rails[1].depth_um": 0.01})
    assert case.conditions.rpm == 5400
    assert case.geometry.rails[1].depth_m == pytest.approx(0.01 * UM)


def test_interface_force_and_solver_sections_convert_to_si():
    """nm -> m, 1/um^2 -> 1/m^2, GPa -> Pa, urad -> rad (units.py factors)."""
    raw = copy.deepcopy(RAW)
    raw["interface_forces"] = {"contact": True, "asperity_sigma_nm": 0.5, "asperity_density_per_um2": 2.0,
                               "asperity_radius_nm": 20.0, "composite_modulus_gpa": 50.0, "intermolecular": True}
    case = case_from_dict(raw)
    f = case.forces
    assert (f.contact, f.intermolecular, f.electrostatic) == (True, True, False)
    assert f.asperity_sigma_m == pytest.approx(0.5e-9) and f.asperity_density_per_m2 == pytest.approx(2e12)
    assert f.asperity_radius_m == pytest.approx(20e-9) and f.composite_modulus_pa == pytest.approx(50e9)
    numeric = {k: v for k, v in case.solver.items() if not isinstance(v, str)}
    assert numeric == pytest.approx({"nx": 193, "ny": 193, "initial_fh_m": 10e-9,
                                     "initial_pitch_rad": 100e-6, "initial_roll_rad": 0.0})
    assert (case.solver["scheme"], case.solver["grid"]) == ("tvd", "adaptive")


def test_preload_gram_force_converts_with_standard_gravity():
    case = load_slider(SLIDERS / "femto_multidepth.yaml")
    assert case.conditions.preload_n == pytest.approx(1.5e-3 * 9.80665, rel=1e-12)


# -- validation -----------------------------------------------------------------------------
RAW = yaml.safe_load((SLIDERS / "femto_multidepth.yaml").read_text())


def _edit(path, value):
    raw = copy.deepcopy(RAW)
    node = raw
    for key in path[:-1]:
        node = node[key]
    if value is KeyError:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return raw


@pytest.mark.parametrize("path,value,words", [
    (("rails", 0, "polygon_mm"), [[0, 0], [0.5, 0.5], [0.5, 0], [0, 0.5]], ["rails[0]", "self-intersecting"]),
    (("rails", 1, "polygon_mm"), [[0.1, 0.1], [0.2, 0.1]], ["rails[1]", ">= 3 vertices"]),
    (("rails", 1, "polygon_mm"), [[0.1, 0.1], [0.9, 0.1], [0.2, 0.3]], ["rails[1]", "outside the slider"]),
    (("rails", 2, "depth_um"), -0.1, ["rails[2]", "depth", ">= 0"]),
    (("slider", "length_mm"), 0.0, ["slider.length_mm: must be > 0"]),   # the file's name and unit
    (("slider", "thickness_mm"), -1.0, ["slider.thickness_mm: must be > 0"]),
    (("slider", "taper_length_mm"), 1.0, ["slider.taper_length_mm", "exceeds", "mm"]),
    (("slider", "lenght_mm"), 1.0, ["lenght_mm", "unknown", "length_mm"]),
    (("operating", "rpm"), KeyError, ["operating.rpm", "missing"]),
    (("operating", "slip"), "second", ["operating.slip", "fukui_kaneko"]),
    (("operating", "shear_moment"), "yes", ["operating.shear_moment", "true or false"]),
    (("rails", 0, "plane_depths_um"), [0, 0, 0], ["rails[0]", "exactly one"]),
])
def test_bad_design_is_rejected_naming_the_field(path, value, words):
    with pytest.raises(ValueError) as err:
        case_from_dict(_edit(path, value))
    for w in words:
        assert w in str(err.value)


def test_unknown_override_key_lists_valid_keys():
    with pytest.raises(ValueError, match="operating.rmp: unknown key; valid: rpm"):
        load_slider(SLIDERS / "femto_multidepth.yaml", {"operating.rmp": 1})


def test_shear_moment_is_on_unless_the_design_says_off():
    """operating.shear_moment: default true, as CML Air (issue 12); false is kept; the
    YAML round trip writes it."""
    from hdd_sim_ros.core.airbearing.design.slider_file import case_to_dict
    on = load_slider(SLIDERS / "pico_taper_flat.yaml")
    off = load_slider(SLIDERS / "pico_taper_flat.yaml", {"operating.shear_moment": "false"})
    assert on.conditions.shear_moment is True and off.conditions.shear_moment is False
    assert case_to_dict(off)["operating"]["shear_moment"] is False


def test_solver_scheme_fromm_reaches_the_flight():
    """solver.scheme: fromm is validated and flown with (the unlimited flux changes the femto's
    load where the limiter clips: a different attitude on the same grid)."""
    from hdd_sim_ros.core.airbearing.steady.fly import fly_case

    fh = {}
    for scheme in ("tvd", "fromm"):
        raw = _edit(("solver", "scheme"), scheme)
        raw["solver"].update(nx=33, ny=33, grid="uniform")
        r = fly_case(case_from_dict(raw))
        assert r.converged, r.message
        fh[scheme] = r.fh_m
    assert abs(fh["fromm"] / fh["tvd"] - 1.0) > 1e-3, fh
