"""Bit-patterned media in time (issue 13): the homogenized transient Reynolds equation of the
moving disk (reference eq. 5.12) in the transient solver and the slider dynamics, and zoned
disks (reference 6.2).

Sources: a pattern of zero height is the smooth disk (a = h^3, t = h exactly; the patterned
code path then differs from the smooth one by round-off only); the squeeze film of a plate
over a uniform pattern is the smooth closed form of test_transient_reynolds.py with the
homogenized coefficients (derivation in the test); a zoned disk whose zones are all the same
pattern is that pattern.
"""
import math

import numpy as np
import pytest

from conftest import ROOT
from hdd_sim_ros.core.airbearing.bpm.homogenization import BitPattern, effective_gap
from hdd_sim_ros.core.airbearing.bpm.zones import Zone, ZonedDisk
from hdd_sim_ros.core.airbearing.dynamics.slider_dynamics import SliderDynamics
from hdd_sim_ros.core.airbearing.reynolds.equation import ReynoldsSetup
from hdd_sim_ros.core.airbearing.reynolds.grid import make_grid, sample_gap
from hdd_sim_ros.core.airbearing.reynolds.transient import TransientReynolds
from hdd_sim_ros.core.airbearing.steady.fly import load_case
from test_transient_reynolds import H0, L_M, MU, PA, Flat, squeeze_force_closed_form

FEMTO = ROOT / "config/sliders/femto_multidepth.yaml"
PATTERN = {"height_nm": 2.0, "island_diameter_nm": 18.0, "pitch_nm": 25.0}


def _tapped(conditions_over, grid=33, steps=12, dt=0.1e-6):
    case = load_case(FEMTO, overrides=conditions_over)
    dyn = SliderDynamics(case.geometry, case.conditions, grid=(grid, grid))
    out = []
    for k in range(steps):
        dyn.step(dt, force=(2e-4 if k < 3 else 0.0, 0.0, 0.0))
        out.append(dyn.attitude())
    return np.array(out)


def test_zero_pattern_height_gives_the_smooth_dynamics_to_round_off():
    """A tapped femto (33 x 33, 12 steps of 0.1 us) over islands of height 0 follows the
    smooth disk's attitude to 1e-12 of each coordinate's range (the patterned path's
    ratio correction and storage shift are exact identities there)."""
    smooth = _tapped({})
    flat = _tapped({"operating.disk_pattern": {**PATTERN, "height_nm": 0.0}})
    scale = np.abs(smooth).max(axis=0)
    assert np.max(np.abs(flat - smooth) / scale) < 1e-12
    assert np.ptp(smooth[:, 0]) > 1e-11    # the tap moved the slider


@pytest.mark.slow
def test_a_zoned_disk_of_one_pattern_flies_as_that_pattern():
    """Two zones of the same pattern are the uniform pattern (1e-12): the zone lookup
    and the per-point coefficients change nothing."""
    uniform = _tapped({"operating.disk_pattern": PATTERN}, steps=6)
    zoned = _tapped({"operating.disk_zones": [{"wedge_deg": 10.0, "pattern": PATTERN},
                                              {"wedge_deg": 8.0, "pattern": PATTERN}]}, steps=6)
    assert np.max(np.abs(zoned - uniform) / np.abs(uniform).max(axis=0)) < 1e-12


class _ConstantPattern:
    """A uniform pattern whose homogenized coefficients are those of a given BitPattern."""

    position_dependent = False

    def __init__(self, gap):
        self.gap, self.mean_shift_m = gap, gap.mean_shift_m

    def __call__(self, h):
        return self.gap(h)


@pytest.mark.slow
@pytest.mark.parametrize("s", [1.0, 10.0], ids=lambda s: f"sigma={s:g}")
def test_squeeze_film_over_a_pattern_matches_the_homogenized_closed_form(s):
    """A square plate vibrating over a uniform pattern (no sliding, continuum flow). The
    linearised eq. 5.12, with A0 = a(h0)/h0^3 and M0 = H-bar/h0 = 1 + recess h_p/h0::

        A0 lap p - i s M0 p = i s eps   ->   lap p - i s' p = i s' eps / M0,  s' = s M0 / A0

    so F(s) = F_smooth(s') / M0 (the smooth closed form of test_transient_reynolds.py): the
    Poiseuille coefficient and the storage gap H-bar of the pattern, in time. Islands of
    height 0.5 h0: within 1 % of |F| (41 x 41, 80 BDF2 steps per period, as the smooth test)."""
    pattern = BitPattern(0.5 * H0, 18e-9, 25e-9)
    gap = effective_gap(pattern)
    A0 = float(gap(np.array([H0]))[0][0]) / H0**3
    M0 = 1.0 + pattern.recess_ratio * pattern.height_m / H0
    ref = squeeze_force_closed_form(s * M0 / A0, 1.0) / M0
    nx, per_period, periods, eps = 41, 80, 4, 1e-3
    geo = Flat(L_M)
    g = make_grid(geo, nx, nx)
    st = ReynoldsSetup(sample_gap(geo, g), np.zeros((nx, nx - 1)), np.zeros((nx - 1, nx)), PA, 68e-9, MU,
                       "continuum", H0, disk_pattern=gap)
    w = s * PA * H0**2 / (12 * MU * L_M**2)
    dt = 2 * math.pi / w / per_period
    tr = TransientReynolds(st, 1000.0, (H0, 0.0, 0.0), np.ones(nx * nx))
    area = g.cv_area_m2().ravel()
    t = dt * np.arange(1, per_period * periods + 1)
    force = np.array([PA * np.sum((tr.step(dt, (H0 * (1 + eps * math.sin(w * tk)), 0.0, 0.0)) - 1) * area)
                      for tk in t])
    tail = slice(-per_period, None)
    a, b = np.linalg.lstsq(np.c_[np.sin(w * t[tail]), np.cos(w * t[tail])], force[tail], rcond=None)[0]
    got = complex(a, b) / (PA * L_M**2 * eps)
    assert abs(got - ref) < 0.01 * abs(ref), (got, ref)
    # and the pattern matters: the smooth plate's force is far from it
    assert abs(squeeze_force_closed_form(s, 1.0) - ref) > 0.05 * abs(ref)


def test_held_attitude_over_a_pattern_keeps_the_steady_patterned_film():
    """Holding the femto's attitude, the transient over a pattern started from the steady
    homogenized solution stays there (1e-9 of max P; 20 steps of 1 us on 25 x 25): the
    storage of H-bar adds nothing at rest, and the steady and transient coefficients agree."""
    from hdd_sim_ros.core.airbearing.reynolds.equation import face_coefficients, solve_reynolds
    from hdd_sim_ros.core.airbearing.steady.attitude import build_setup
    case = load_case(FEMTO, overrides={"operating.disk_pattern": PATTERN})
    g = make_grid(case.geometry, 25, 25)
    theta = (10e-9, 100e-6, 0.0)
    st = build_setup(case.geometry, case.conditions, g, theta[0], scheme="power_law")
    steady = solve_reynolds(st, face_coefficients(st, *theta), tol=1e-12)
    tr = TransientReynolds(st, case.conditions.omega_rad_s, theta, steady.P)
    for _ in range(20):
        P = tr.step(1e-6, theta)
    assert np.max(np.abs(P - steady.P)) < 1e-9 * np.max(steady.P)
    assert np.max(steady.P) > 2.0


# -- zoned disks ---------------------------------------------------------------------------

def _zoned(wedges_deg, **frame):
    f = dict(length_m=1.25e-3, width_m=1.0e-3, radius_m=20e-3, skew_rad=0.0, omega_rad_s=2 * math.pi * 90)
    f.update(frame)
    zones = tuple(Zone(math.radians(w), None if k % 2 else BitPattern(1e-9, 18e-9, 25e-9))
                  for k, w in enumerate(wedges_deg))
    return ZonedDisk(zones, **f)


def test_zone_boundaries_move_with_the_disk():
    """At t = 0 the whole slider is on zone 0 (its leading boundary at the trailing-edge
    corner); zone 1 reaches the leading edge's centre when the disk has turned zone 0's
    wedge less the slider's angular span there (geometry of disk_velocity.py; 1e-9 s)."""
    disk = _zoned([20.0, 2.0])
    x = np.linspace(0, disk.length_m, 11)[None, :]
    y = np.linspace(0, disk.width_m, 7)[:, None]
    assert np.all(disk.zone_index(x, y, 0.0) == 0)
    psi_le = float(disk.polar_angle(0.0, 0.5 * disk.width_m))
    t1 = (math.radians(20.0) - disk.psi_max + psi_le) / disk.omega_rad_s
    assert disk.zone_index(0.0, 0.5 * disk.width_m, t1 - 1e-9) == 0
    assert disk.zone_index(0.0, 0.5 * disk.width_m, t1 + 1e-9) == 1
    # the trailing edge is still on zone 0 then, and the sequence repeats after the period
    assert disk.zone_index(disk.length_m, 0.5 * disk.width_m, t1 + 1e-9) == 0
    period = math.radians(22.0) / disk.omega_rad_s
    assert disk.zone_index(0.0, 0.5 * disk.width_m, t1 + 1e-9 + period) == 1


@pytest.mark.parametrize("wedges, text", [
    ([20.0, 0.0], r"disk_zones\[1\]\.wedge_deg: must be > 0"),
    ([200.0, 170.0], r"add up to 370 deg, more than 360: the zones would overlap"),
], ids=["zero-width", "overlap"])
def test_bad_zones_are_named(wedges, text):
    with pytest.raises(ValueError, match=text):
        _zoned(wedges)
    zones = [{"wedge_deg": w, "pattern": PATTERN} for w in wedges]
    with pytest.raises(ValueError, match=text):
        load_case(FEMTO, overrides={"operating.disk_zones": zones})


def test_zones_yaml_is_checked_and_round_trips():
    from hdd_sim_ros.core.airbearing.design.slider_file import case_to_dict
    zones = [{"wedge_deg": 20.0, "name": "data", "pattern": PATTERN}, {"wedge_deg": 2.0, "name": "servo"}]
    case = load_case(FEMTO, overrides={"operating.disk_zones": zones})
    disk = case.conditions.disk_pattern
    assert [z.pattern is None for z in disk.zones] == [False, True]
    assert case_to_dict(case)["operating"]["disk_zones"] == [
        {"wedge_deg": pytest.approx(20.0), "name": "data", "pattern": pytest.approx(PATTERN)},
        {"wedge_deg": pytest.approx(2.0), "name": "servo"}]
    with pytest.raises(ValueError, match="give either disk_pattern .* or disk_zones"):
        load_case(FEMTO, overrides={"operating.disk_zones": zones, "operating.disk_pattern": PATTERN})
    with pytest.raises(ValueError, match=r"disk_zones\[0\]\.pattern\.method: 'x' unknown"):
        load_case(FEMTO, overrides={"operating.disk_zones": [{"wedge_deg": 20.0, "pattern": {**PATTERN, "method": "x"}}]})
