"""CML Air importer on the real tfc3 pair (shared/reference/cml_cases/tfc3).

Expected numbers are read off the files by hand (quoted below with their record) and
combined with the recess rules of shared/reference/cml_rail_format.md.
"""
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from hdd_sim_ros.core.airbearing.design.cml_import import CML_GRAVITY_M_S2, load_cml
from hdd_sim_ros.core.airbearing.design.slider_file import load_slider, save_slider

TFC3 = Path(__file__).resolve().parents[1] / "config" / "cml_cases" / "tfc3"
UM = 1e-6
pytestmark = pytest.mark.skipif(not TFC3.is_dir(), reason="reference CML case not present")


@pytest.fixture(scope="module")
def case():
    return load_cml(TFC3)


def _curvature(g, x, y):
    """Rule 5 of the note with rail.dat's crown 1.5e-8, camber 5e-9, twist 0."""
    xi, eta = x / g.length_m, y / g.width_m
    return 1.5e-8 * 4 * xi * (1 - xi) + 5e-9 * 4 * eta * (1 - eta)


def test_dimensions_rails_walls_and_levels_match_rail_dat(case):
    """rail.dat: '8.5000E-004 7.0000E-004 2.3000E-004', '8 4', base 1.6E-006, crown 1.5E-008."""
    g = case.geometry
    assert (g.length_m, g.width_m, g.thickness_m) == (8.5e-4, 7.0e-4, 2.3e-4)
    assert len(g.rails) == 8 and len(g.walls) == 4
    assert [len(r.vertices_m) for r in g.rails] == [40, 9, 21, 9, 16, 9, 9, 9]
    assert [r.depth_m for r in g.rails] == [1e-7, 0.0, 1e-7, 2e-8, 0.0, 2e-8, 2e-8, 0.0]
    assert g.base_recess_m == 1.6e-6 and g.taper_length_m == 0.0
    assert (g.crown_m, g.camber_m, g.twist_m) == (1.5e-8, 5e-9, 0.0)
    assert [len(w.distance_m) for w in g.walls] == [5, 7, 9, 7]
    assert g.points_of_interest_m[0] == (8.3e-4, 3.5e-4)


@pytest.mark.parametrize("label,x_um,y_um,level_um", [
    # cavity, > 44 um (widest wall) from every rail edge: baseRecess
    ("cavity", 420.0, 350.0, 1.6),
    # inside rail 2 (depth 0.0, the leading pad): rails tested last to first -> rail 2
    ("leading pad", 250.0, 100.0, 0.0),
    # inside rail 5 (depth 0.0, trailing pad at the head)
    ("trailing pad", 820.0, 350.0, 0.0),
    # inside rails 3 and 4, 27.7 um from rail 5 (its wall 1 reaches 10 um): rail 4's 2e-8
    ("trailing step", 740.0, 350.0, 0.02),
    # 22 um outside rail 1's edge x = 207 um (vertices 20-21, wallIndex 3) in the cavity:
    # wall 3 between (20.5 um, 1.405 um) and (27 um, 1.51 um): 1.405 + 1.5/6.5 * 0.105
    ("wall 3 slope", 229.0, 350.0, 1.405 + 1.5 / 6.5 * 0.105),
])
def test_recess_at_chosen_points_matches_hand_values(case, label, x_um, y_um, level_um):
    g = case.geometry
    x, y = x_um * UM, y_um * UM
    assert g.recess_m(x, y) == pytest.approx(level_um * UM - _curvature(g, x, y), abs=1e-14), label


def test_wall_4_slopes_leading_pad_edge_into_step(case):
    """Rail 2 edge (300, 15) -> (336.9, 65) um carries wall 4; 10 um outward (inside rail 1,
    0.1 um) the recess is wall 4 between (7.7 um, 0.080 um) and (13.2 um, 0.092 um)."""
    g = case.geometry
    a, b = np.array([300.0, 15.0]), np.array([336.9, 65.0])
    t = (b - a) / np.linalg.norm(b - a)
    outward = np.array([t[1], -t[0]])          # away from the pad interior (250, 100)
    p = (0.5 * (a + b) + 10.0 * outward) * UM
    expected = (0.080 + 2.3 / 5.5 * 0.012) * UM
    assert g.recess_m(*p) == pytest.approx(expected - _curvature(g, *p), abs=1e-14)


def test_operating_conditions_match_run_dat(case):
    """run.dat: f0 8.0E-004 kgf (CML's g, 9.81 m/s^2, cml_import docstring), radius 2.7E-002 m,
    skew 5.5 deg (CML's sign, kept), 1.0E+004 rpm, xf0 6.3E-005, xfs 0.32 uN m, imodel 3
    (Fukui-Kaneko), hm 5E-9 pitch 1E-4; the shear moment on, as CML."""
    c = case.conditions
    assert CML_GRAVITY_M_S2 == 9.81
    assert c.preload_n == pytest.approx(0.8e-3 * 9.81, rel=1e-12)
    assert c.shear_moment is True
    assert c.radius_m == pytest.approx(0.027)
    assert c.skew_rad == pytest.approx(math.radians(5.5))
    assert c.rpm == 10000
    assert c.load_offset_x_m == pytest.approx(6.3e-5) and c.load_offset_y_m == 0.0
    assert c.pitch_torque_nm == pytest.approx(0.32e-6) and c.roll_torque_nm == 0.0
    assert c.slip == "fukui_kaneko"
    assert case.forces is None           # icmodel 0, use_imf 0, elecpot 0
    assert case.solver["initial_fh_m"] == 5e-9 and case.solver["initial_pitch_rad"] == 1e-4


def test_standard_air_replaces_file_air(case):
    """use_standard_air 1 at 25 C: the note's 1.837e-5 Pa s and 68.6 nm, not the file's 55.3 nm."""
    air = case.conditions.air
    assert air.ambient_pa == 101325.0
    assert air.viscosity_pa_s == pytest.approx(1.837e-5, rel=5e-4)
    assert air.mean_free_path_m == pytest.approx(68.6e-9, rel=1e-3)


def _copy_with(tmp_path, old, new):
    shutil.copy(TFC3 / "rail.dat", tmp_path / "rail.dat")
    text = (TFC3 / "run.dat").read_bytes().replace(old, new)
    (tmp_path / "run.dat").write_bytes(text)
    return tmp_path


def test_file_air_used_without_standard_air_and_latin1_header(tmp_path):
    """use_standard_air 0 -> run.dat's p0 1.0135E+005, al 5.53E-008, vis 1.806E-005; a micro
    sign (latin-1 byte 0xB5) in a header line does not break the reader."""
    folder = _copy_with(tmp_path, b"  0              0              1\n", b"  0              0              0\n")
    text = (folder / "run.dat").read_bytes().replace(b"vis(nsm^-2)", b"vis(\xb5Pa s)")
    (folder / "run.dat").write_bytes(text)
    air = load_cml(folder).conditions.air
    assert (air.ambient_pa, air.mean_free_path_m, air.viscosity_pa_s) == (1.0135e5, 5.53e-8, 1.806e-5)


def test_unknown_slip_code_is_rejected(tmp_path):
    folder = _copy_with(tmp_path, b" 2              3             1.0000E-007", b" 2              7             1.0000E-007")
    with pytest.raises(ValueError, match="slip model code 7.*0 \\(continuum\\)"):
        load_cml(folder)


def test_missing_file_is_named(tmp_path):
    with pytest.raises(ValueError, match="no rail.dat"):
        load_cml(tmp_path)


def test_export_to_yaml_and_reload_gives_same_recess(case, tmp_path):
    """save_slider -> load_slider round trip: same recess on a 211 x 173 grid (1e-15 m)."""
    path = tmp_path / "tfc3.yaml"
    save_slider(case, path)
    back = load_slider(path)
    g = case.geometry
    X, Y = np.meshgrid(np.linspace(0, g.length_m, 211), np.linspace(0, g.width_m, 173))
    np.testing.assert_allclose(back.geometry.recess_m(X, Y), g.recess_m(X, Y), rtol=0, atol=1e-15)
    assert back.conditions.preload_n == pytest.approx(case.conditions.preload_n, rel=1e-12)
    assert back.conditions.skew_rad == pytest.approx(case.conditions.skew_rad, rel=1e-12)
    assert back.conditions.air.mean_free_path_m == pytest.approx(case.conditions.air.mean_free_path_m, rel=1e-12)
    assert back.solver == pytest.approx(case.solver)


def test_cml_grid_settings_leave_the_accurate_default(case, tmp_path):
    """run.dat's nx, ny and adaptive flag size CML's own grid (cml_import docstring,
    difference 1): an import names no solver grid, so it flies on the accurate preset,
    with iadpt 1 (tfc3) and 0 alike; ``--set solver.nx=...`` still sets one."""
    from hdd_sim_ros.core.airbearing.steady.fly import load_case, solver_settings
    from hdd_sim_ros.core.airbearing.design.slider_file import SOLVER_PRESETS
    assert not {"nx", "ny", "grid", "scheme"} & set(case.solver)
    assert solver_settings(case) == {**SOLVER_PRESETS["accurate"], **case.solver}
    folder = _copy_with(tmp_path, b" 1      1       0       1       1", b" 1      1       0       0       1")
    assert load_cml(folder).solver == case.solver
    assert solver_settings(load_case(cml_dir=TFC3, overrides={"solver.nx": 257}))["nx"] == 257


@pytest.mark.parametrize("old,new,field", [
    (b"0.0000E+000    0.0000E+000    0\n", b"0.0000E+000    0.0000E+000    1\n", "usestiff"),
    (b"6.0000E+000    1.0000E+000", b"6.0000E+000    0.9000E+000", "accommodation"),
    (b"  0              25.000000", b"  1              25.000000", "do_humidity"),
])
def test_physics_this_solver_does_not_model_is_refused_by_name(tmp_path, old, new, field):
    """An importer that silently changes a design's physics is worse than none (issue 12)."""
    assert (TFC3 / "run.dat").read_bytes().count(old) == 1
    with pytest.raises(ValueError, match=field):
        load_cml(_copy_with(tmp_path, old, new))


PICO_RAIL_DAT = """symmetric two-rail taper-flat pico (config/sliders/pico_taper_flat.yaml as rail.dat)
written by test_cml_import.py
1.2500E-003  1.0000E-003  3.0000E-004
 2  0
 4  1
0.0000E+000  5.0000E-005  0
1.2500E-003  5.0000E-005  0
1.2500E-003  2.5000E-004  0
0.0000E+000  2.5000E-004  0
0.0000E+000
 4  1
0.0000E+000  7.5000E-004  0
1.2500E-003  7.5000E-004  0
1.2500E-003  9.5000E-004  0
0.0000E+000  9.5000E-004  0
0.0000E+000
2.0000E-004  1.0000E-002  1.0000E-005
2.5000E-008  0.0000E+000  0.0000E+000
 1.2400E-003  1.2400E-003  6.2500E-004  1.0000E-004
 1.5000E-004  8.5000E-004  5.0000E-004  5.0000E-004
"""


def _pico_cml(folder: Path, skew_deg: float) -> Path:
    """The pico taper-flat (symmetric about y = W/2) as a CML pair: tfc3's run.dat with
    the pico's operating point (20 mm, 5400 rpm, 3.5 gf, no offset or torque) at ``skew_deg``."""
    folder.mkdir()
    (folder / "rail.dat").write_text(PICO_RAIL_DAT)
    text = (TFC3 / "run.dat").read_bytes()
    for old, new in [(b"2.7000E-002", b"2.0000E-002"), (b"5.5000E+000", f"{skew_deg:.4E}".encode()),
                     (b"1.0000E+004", b"5.4000E+003"), (b"8.0000E-004    6.3000E-005", b"3.5000E-003    0.0000E+000"),
                     (b"3.2000E-001", b"0.0000E+000"), (b"5.0000E-009    1.0000E-004", b"5.0000E-008    1.5000E-004")]:
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    (folder / "run.dat").write_bytes(text)
    return folder


@pytest.mark.slow
def test_positive_cml_skew_rolls_a_symmetric_slider_od_side_down(tmp_path):
    """Skew sign pinned (issue 12): CML's field V = -Omega (R sin s + xi) sends the air
    toward the ID (-y) at s > 0, so the ID side of a symmetric slider carries more pressure
    and the OD side comes down: roll > 0 (gap - roll (y - W/2)), as CML's own +32.8 urad
    on a symmetric femto at +10 deg (issue 12). At -10 deg the roll is negative, and the
    zero-skew roll (the OD's higher speed lifts the OD side: < 0) lies between. The same
    number as ``skew_deg`` in a design file means the same. Coarse 33 x 33 grid: the sign
    is many times the grid error there (|roll| > 2 urad against ~0.3 urad grid changes)."""
    from hdd_sim_ros.core.airbearing.steady.fly import fly_case, load_case

    coarse = dict(grid=(33, 33), grid_options={}, scheme="power_law")
    roll = {}
    for s in (10.0, 0.0, -10.0):
        case = load_cml(_pico_cml(tmp_path / f"skew{s:+.0f}", s))
        assert case.conditions.skew_rad == pytest.approx(math.radians(s))
        r = fly_case(case, **coarse)
        assert r.converged, r.message
        roll[s] = r.roll_rad
    assert roll[10.0] > 2e-6
    assert roll[-10.0] < roll[0.0] < 0.0 < roll[10.0]
    pico = Path(__file__).resolve().parents[1] / "config" / "sliders" / "pico_taper_flat.yaml"
    yaml_case = load_case(slider=pico, overrides={"operating.skew_deg": 10.0})
    assert yaml_case.conditions.skew_rad == pytest.approx(math.radians(10.0))
    assert fly_case(yaml_case, **coarse).roll_rad > 2e-6


# CML Air Quick4 on tfc3 (issue 12, run outside the repo, shear moment on): its 769 grid.
CML_TFC3_769 = {"fh_nm": 7.045, "pitch_urad": 123.11, "roll_urad": -6.10}


@pytest.mark.slow
def test_tfc3_flies_at_cmls_attitude_on_the_accurate_default():
    """tfc3 imported as is and flown on the default (the accurate preset: local mesh 513 /
    2 levels, pressure + geometry, tvd): FH within 1.5 % and pitch within 3 % of CML's
    769-grid result, roll negative (issue 12's must-show). Measured: 7.072 nm (+0.4 %),
    121.6 urad (-1.2 %), -6.17 urad; the local sequence 6.970 / 7.072 / 7.087 nm on 257/1,
    513/2, 1025/3 converges at order 2.7 to 7.090 nm (config/cml_cases/README.md). Needs
    CML's pitch-torque sign (a positive torque raises pitch): with the other sign pitch is
    ~10 urad low."""
    from hdd_sim_ros.core.airbearing.steady.fly import fly_case
    r = fly_case(load_cml(TFC3))
    assert r.converged, r.message
    assert r.local_mesh is not None
    assert r.fh_m * 1e9 == pytest.approx(CML_TFC3_769["fh_nm"], rel=0.015)
    assert r.fh_m * 1e9 == pytest.approx(7.090, rel=0.005)      # the local family's own limit
    assert r.pitch_rad * 1e6 == pytest.approx(CML_TFC3_769["pitch_urad"], rel=0.03)
    assert r.roll_rad < 0
