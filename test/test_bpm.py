"""Bit-patterned media: the homogenization cell problems (reference eqs. 5.16-5.17) against
exact results of periodic conduction problems, and the averaging method's table.

Sources: stripes have closed-form cell solutions (1-D: harmonic mean across the flow,
arithmetic along it; for the Couette coefficient <H^-2>/<H^-3> across, <H> along); a
two-phase checkerboard has sigma_eff = sqrt(sigma_1 sigma_2) (Dykhne, Sov. Phys. JETP 32
(1971) 63; Keller, J. Math. Phys. 5 (1964) 548); any square-symmetric two-phase cell obeys
Keller's reciprocal theorem sigma_eff(s1, s2) sigma_eff(s2, s1) = s1 s2; dilute circles on a
square lattice follow Rayleigh's formula (Phil. Mag. 34 (1892) 481)
sigma_eff / sigma_m = 1 + 2 f b / (1 - f b - 0.305827 f^4 b^2), b = (s_i - s_m)/(s_i + s_m).
Here the conductivity is k = H^3.
"""
import math

import numpy as np
import pytest

from hdd_sim_ros.core.airbearing.bpm.homogenization import (MIXING_RATIO_TABLE, BitPattern, averaged_gap, cell_coefficients,
                                             homogenized_gap, mixing_ratio)

H1, H2 = 1.0, 2.0


def _stripes(n=32):
    H = np.full((n, n), H1)
    H[:, n // 3:] = H2     # varies along the second axis (the flow direction 1)
    return H


def test_stripes_give_the_closed_forms():
    """Across the stripes: A = 1/<H^-3>, T = <H^-2>/<H^-3>; along them: A = <H^3>, T = <H>."""
    H = _stripes()
    a11, a22, t11, t22 = cell_coefficients(H)
    assert a11 == pytest.approx(1.0 / np.mean(H**-3), rel=1e-12)
    assert t11 == pytest.approx(np.mean(H**-2) / np.mean(H**-3), rel=1e-12)
    assert a22 == pytest.approx(np.mean(H**3), rel=1e-12)
    assert t22 == pytest.approx(np.mean(H), rel=1e-12)


@pytest.mark.slow
def test_checkerboard_tends_to_the_geometric_mean():
    """Dykhne/Keller: sqrt(k1 k2) for a checkerboard; the error falls with the grid (the
    corners are singular: about n^-0.9) and is below 2 % at 128 x 128."""
    errors = []
    for n in (32, 64, 128):
        i, j = np.meshgrid(range(n), range(n), indexing="ij")
        H = np.where((i // (n // 2) + j // (n // 2)) % 2 == 0, H1, H2)
        a11, a22, _t11, _t22 = cell_coefficients(H)
        assert a11 == pytest.approx(a22, rel=1e-12)     # square symmetry
        errors.append(abs(a11 / math.sqrt(H1**3 * H2**3) - 1.0))
    assert errors[0] > errors[1] > errors[2] and errors[2] < 0.02, errors


def test_island_lattice_obeys_keller_reciprocity():
    """Islands d/p = 0.7: a(k_island, k_recess) a(k_recess, k_island) = k_island k_recess
    within 0.3 % (64 x 64)."""
    phi = BitPattern(1.0, 0.7, 1.0).island_fraction(64)
    a_ir = cell_coefficients(H1 * phi + H2 * (1 - phi))[0]
    a_ri = cell_coefficients(H2 * phi + H1 * (1 - phi))[0]
    assert a_ir * a_ri == pytest.approx(H1**3 * H2**3, rel=3e-3)


@pytest.mark.parametrize("d_over_p", [0.2, 0.3])
def test_dilute_islands_follow_rayleigh(d_over_p):
    """Islands of area fraction 3-7 %: Rayleigh's square-array formula within 0.2 % (64 x 64)."""
    H_island, H_recess = 1.0, 1.5
    phi = BitPattern(0.5, d_over_p, 1.0).island_fraction(64)
    a = cell_coefficients(H_island * phi + H_recess * (1 - phi))[0]
    ki, km = H_island**3, H_recess**3
    f, b = math.pi * d_over_p**2 / 4, (ki - km) / (ki + km)
    assert a == pytest.approx(km * (1 + 2 * f * b / (1 - f * b - 0.305827 * f**4 * b**2)), rel=2e-3)


def test_homogenized_gap_limits_and_order():
    """A vanishing pattern height gives the smooth disk (h^3, h); a real pattern lies
    between the island-top and recess values, and between harmonic and arithmetic bounds."""
    h = 10e-9
    a, t = homogenized_gap(BitPattern(1e-15, 18e-9, 25e-9), h)
    assert a == pytest.approx(h**3, rel=1e-5) and t == pytest.approx(h, rel=1e-6)
    p = BitPattern(5e-9, 18e-9, 25e-9)
    a, t = homogenized_gap(p, h)
    phi = p.island_fraction()
    H = h + (1 - phi) * p.height_m
    assert 1.0 / np.mean(H**-3) < a < np.mean(H**3)            # Wiener bounds
    assert h < t < h + p.height_m
    assert p.recess_ratio == pytest.approx(1 - math.pi * 18**2 / (4 * 25**2), rel=1e-12)


def test_averaging_method_table_and_limits():
    """Table 5.1 reproduced at its nodes; the averaged gaps of a vanishing pattern are h^3, h."""
    for ph, alpha in MIXING_RATIO_TABLE:
        assert mixing_ratio(ph) == pytest.approx(alpha, abs=1e-12)
    h = 10e-9
    a, t = averaged_gap(BitPattern(1e-15, 18e-9, 25e-9), h, ph=1e-6)
    assert a == pytest.approx(h**3, rel=1e-5) and t == pytest.approx(h, rel=1e-6)


def test_bad_patterns_are_named():
    with pytest.raises(ValueError, match="height_m"):
        BitPattern(-1e-9, 18e-9, 25e-9)
    with pytest.raises(ValueError, match="diameter_m .* exceeds pitch_m"):
        BitPattern(5e-9, 30e-9, 25e-9)
    with pytest.raises(ValueError, match="cell gap"):
        cell_coefficients(np.zeros((8, 8)))


# -- flying over a patterned disk ---------------------------------------------------------

from conftest import ROOT  # noqa: E402
from hdd_sim_ros.core.airbearing.steady.attitude import solve_attitude  # noqa: E402
from hdd_sim_ros.core.airbearing.steady.fly import load_case  # noqa: E402

FEMTO = ROOT / "config/sliders/femto_multidepth.yaml"


def _fly(pattern=None, grid=65, tol=1e-4):
    over = {} if pattern is None else {"operating.disk_pattern": pattern}
    case = load_case(FEMTO, overrides=over)
    r = solve_attitude(case.geometry, case.conditions, grid=(grid, grid), scheme="tvd", tol=tol)
    assert r.converged, r.message
    return r


@pytest.fixture(scope="module")
def smooth():
    return _fly()


@pytest.mark.slow
@pytest.mark.parametrize("height_nm, diameter_nm", [(1.0, 12.5), (1.0, 22.5), (2.0, 12.5)])
def test_flying_height_loss_follows_knigge(smooth, height_nm, diameter_nm):
    """Reference eq. 5.23 (Knigge et al., the empirical relation the reference confirms for
    small pattern heights; its Fig. 5.7: the slope is close to, not exactly, the recess
    ratio): FH loss = h_p * A_recess / A_total within 15 % (femto, 65 x 65, pitch 25 nm)."""
    r = _fly({"height_nm": height_nm, "island_diameter_nm": diameter_nm, "pitch_nm": 25.0})
    recess = 1 - math.pi * diameter_nm**2 / (4 * 25.0**2)
    loss_nm = (smooth.fh_m - r.fh_m) * 1e9
    assert loss_nm == pytest.approx(height_nm * recess, rel=0.15), (loss_nm, height_nm * recess)
    assert (smooth.min_gap_m - r.min_gap_m) * 1e9 == pytest.approx(loss_nm, rel=0.02)


@pytest.mark.slow
def test_a_vanishing_pattern_is_a_mean_gap_shift():
    """As h_p -> 0 the islands only lower the mean disk surface by h_p * A_recess/A_total,
    and a uniformly lowered disk is the same bearing translated: the FH loss tends to
    exactly h_p * A_recess/A_total (here 0.01 nm, within 1 %; tight force balance)."""
    smooth = _fly(tol=1e-8)
    r = _fly({"height_nm": 0.01, "island_diameter_nm": 18.0, "pitch_nm": 25.0}, tol=1e-8)
    recess = 1 - math.pi * 18.0**2 / (4 * 25.0**2)
    assert (smooth.fh_m - r.fh_m) == pytest.approx(0.01e-9 * recess, rel=1e-2)


def test_pattern_yaml_is_checked_and_round_trips():
    from hdd_sim_ros.core.airbearing.design.slider_file import case_to_dict
    for bad, text in [({"height_nm": -1.0, "island_diameter_nm": 18.0, "pitch_nm": 25.0}, "disk_pattern.height_nm"),
                      ({"height_nm": 1.0, "island_diameter_nm": 30.0, "pitch_nm": 25.0}, "island_diameter_nm"),
                      ({"height_nm": 1.0, "pitch_nm": 25.0}, "island_diameter_nm"),
                      ({"height_nm": 1.0, "island_diameter_nm": 18.0, "pitch_nm": 25.0, "depth": 1}, "depth")]:
        with pytest.raises(ValueError, match=text):
            load_case(FEMTO, overrides={"operating.disk_pattern": bad})
    case = load_case(FEMTO, overrides={"operating.disk_pattern": {"height_nm": 2.0, "island_diameter_nm": 18.0,
                                                                  "pitch_nm": 25.0}})
    b = case.conditions.disk_pattern
    assert (b.height_m, b.diameter_m, b.pitch_m) == pytest.approx((2e-9, 18e-9, 25e-9), rel=1e-12)
    assert case_to_dict(case)["operating"]["disk_pattern"] == pytest.approx(
        {"height_nm": 2.0, "island_diameter_nm": 18.0, "pitch_nm": 25.0})


@pytest.mark.slow
def test_a_pattern_taller_than_the_flying_height_is_refused_by_name():
    """Issue 13, bad input: islands taller than the steady minimum gap (~10 nm here)."""
    from hdd_sim_ros.core.airbearing.dynamics.slider_dynamics import SliderDynamics
    case = load_case(FEMTO, overrides={"operating.disk_pattern": {"height_nm": 20.0, "island_diameter_nm": 18.0,
                                                                  "pitch_nm": 25.0}})
    with pytest.raises(ValueError, match=r"operating\.disk_pattern\.height_nm: 20 nm is taller than the flying height"):
        SliderDynamics(case.geometry, case.conditions, grid=(17, 17))


@pytest.mark.parametrize("bad, text", [
    ({"method": "exact"}, r"disk_pattern\.method: 'exact' unknown; valid: complete, taylor, averaging"),
    ({"disk_motion": "spinning"}, r"disk_pattern\.disk_motion: 'spinning' unknown"),
    ({"method": "taylor", "taylor_order": 9}, r"disk_pattern\.taylor_order: must be 0\.\.6"),
    ({"taylor_order": 2}, r"disk_pattern\.taylor_order: only used with method: taylor"),
], ids=["method", "disk_motion", "order", "order-without-taylor"])
def test_bad_pattern_options_are_named(bad, text):
    base = {"height_nm": 1.0, "island_diameter_nm": 18.0, "pitch_nm": 25.0}
    with pytest.raises(ValueError, match=text):
        load_case(FEMTO, overrides={"operating.disk_pattern": {**base, **bad}})
    with pytest.raises(ValueError, match="disk pattern method"):
        BitPattern(1e-9, 18e-9, 25e-9, method="exact")


def test_pattern_options_round_trip():
    from hdd_sim_ros.core.airbearing.design.slider_file import case_to_dict
    b = {"height_nm": 1.0, "island_diameter_nm": 18.0, "pitch_nm": 25.0, "method": "taylor", "taylor_order": 3,
         "disk_motion": "static"}
    case = load_case(FEMTO, overrides={"operating.disk_pattern": b})
    p = case.conditions.disk_pattern
    assert (p.method, p.taylor_order, p.disk_motion) == ("taylor", 3, "static")
    assert case_to_dict(case)["operating"]["disk_pattern"] == pytest.approx(b)


# -- the moving disk (eqs. 5.9-5.10 with the pattern carried at the disk speed) -----------

def test_moving_disk_stripes_give_the_closed_forms():
    """Moving disk: across the flow the Couette gap is Mitsuya's moving-roughness value
    2<H> - <H^-2>/<H^-3> (eq. 5.5 with alpha = 0, beta = 1); along the stripes (a pattern
    uniform in the sliding direction, which the motion does not change) <H> as for the
    static disk; the Poiseuille coefficients are those of the static cell (1e-12)."""
    H = _stripes()
    a11, a22, t11, t22 = cell_coefficients(H, moving=True)
    s11, s22, _t11, _t22 = cell_coefficients(H)
    assert (a11, a22) == pytest.approx((s11, s22), rel=1e-12)
    assert t11 == pytest.approx(2 * np.mean(H) - np.mean(H**-2) / np.mean(H**-3), rel=1e-12)
    assert t22 == pytest.approx(np.mean(H), rel=1e-12)


def test_moving_couette_gap_mirrors_the_static_one_about_the_mean_gap():
    """t_moving + t_static = 2 <H> for the island lattice (module docstring; 1e-12), and the
    averaging method's beta = 1 (moving) and beta = 0 (static) gaps obey the same rule."""
    h = 10e-9
    p = BitPattern(3e-9, 18e-9, 25e-9)
    phi = p.island_fraction()
    mean = float(np.mean(h + (1 - phi) * p.height_m))
    tm = homogenized_gap(p, h, moving=True)[1]
    ts = homogenized_gap(p, h, moving=False)[1]
    assert tm + ts == pytest.approx(2 * mean, rel=1e-12)
    assert ts < mean < tm
    # eq. 5.5: H~(beta = 1) - H~(beta = 0) = 2 (1 - alpha) (<H> - Hh)
    am, bm = averaged_gap(p, h, 0.3, moving_disk=True)[1], averaged_gap(p, h, 0.3, moving_disk=False)[1]
    f = 1 - p.recess_ratio
    exact_mean = f * h + (1 - f) * (h + p.height_m)
    alpha = mixing_ratio(0.3)
    Hh = (f * h**-2 + (1 - f) * (h + p.height_m)**-2) / (f * h**-3 + (1 - f) * (h + p.height_m)**-3)
    assert am - bm == pytest.approx(2 * (1 - alpha) * (exact_mean - Hh), rel=1e-12)


# -- Taylor-expansion homogenization (eqs. 5.18-5.19) -----------------------------------

from hdd_sim_ros.core.airbearing.bpm.taylor import cell_jets, taylor_error_table  # noqa: E402


def test_taylor_jets_are_the_cell_problem_and_its_derivatives():
    """Order 0 is the complete cell solve (1e-12); the first and second Taylor
    coefficients match central differences of complete solves (1e-6 and 1e-4, the
    differences' own truncation error)."""
    p = BitPattern(2e-9, 18e-9, 25e-9)
    phi = p.island_fraction(32)
    h0, dh = 10e-9, 1e-11
    a, t = cell_jets(h0 + (1 - phi) * p.height_m, 4)
    ref = [homogenized_gap(p, h0 + k * dh, 32, phi) for k in (-1, 0, 1)]
    assert (a[0], t[0]) == pytest.approx(ref[1], rel=1e-12)
    for j, c in ((0, a), (1, t)):
        d1 = (ref[2][j] - ref[0][j]) / (2 * dh)
        d2 = (ref[2][j] - 2 * ref[1][j] + ref[0][j]) / dh**2 / 2
        assert c[1] == pytest.approx(d1, rel=1e-6)
        assert c[2] == pytest.approx(d2, rel=1e-4)


def test_taylor_error_falls_with_order_on_the_femto_range():
    """Taylor against complete homogenization on the femto's gaps (5 nm .. 100 h_p to the
    island tops; h_p 2 nm): the error of a falls by orders of magnitude from order 2 to 4
    and is below 1e-4 at order 4 for both coefficients (module docstring: ~0.41^(n+1) times
    the pattern's share; measured 1.1e-6 and 1.2e-5)."""
    p = BitPattern(2e-9, 18e-9, 25e-9)
    err = taylor_error_table(p, np.geomspace(5e-9, 100 * p.height_m, 25), orders=(2, 3, 4), n=32)
    assert err[4][0] < 1e-2 * err[2][0]
    assert err[4][1] < err[3][1] < err[2][1]
    assert max(err[4]) < 1e-4, err


def test_methods_agree_on_a_small_pattern():
    """For h_p << h the three methods give the same effective gap to O((h_p/h)^2): the
    Taylor table equals the complete one to 1e-6, averaging within 0.1 % (h_p = 0.5 nm, h
    = 10 nm)."""
    from hdd_sim_ros.core.airbearing.bpm.homogenization import method_table
    h = np.array([10e-9])
    out = {m: method_table(BitPattern(0.5e-9, 18e-9, 25e-9, method=m), h, 32)[0] for m in ("complete", "taylor",
                                                                                         "averaging")}
    assert out["taylor"] == pytest.approx(out["complete"], rel=1e-6)
    assert out["averaging"] == pytest.approx(out["complete"], rel=1e-3)
