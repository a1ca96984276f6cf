"""Grid convergence of the steady flying attitude (issue: grid convergence benchmark).

Property proven: on a small two-rail taper-flat slider (the analytic design of
``test_attitude.py``) the flying height converges monotonically under grid refinement
with a positive, consistent observed order: successive FH differences on the grids
17, 33, 65 shrink by a factor > 1.5 (observed order log2(d1/d2) > 0.58; the CVM's
theoretical order is 1 in the convection-dominated (upwind) limit and 2 when the cell
Peclet number is small, reference 7.2.1 / Patankar 1980 ch. 5). No expected FH value is
asserted here: the numbers come only from the solver's own grid sequence.
Also proven: the graded grid of :func:`.grid.graded_coords` keeps neighbour spacing
ratios bounded and puts every feature on a node; on the shipped femto the adaptive graded
family with the "tvd" flux converges monotonically with an observed order > 1; the "tvd"
Jacobian and attitude derivatives match central differences.
"""
import math
from pathlib import Path

import numpy as np
import pytest

from hdd_sim_ros.core.airbearing.steady.attitude import build_setup, solve_attitude
from hdd_sim_ros.core.airbearing.steady.fly import fly_case, load_case
from hdd_sim_ros.core.airbearing.reynolds.grid import graded_coords, make_grid
from test_attitude import COND, GEO


@pytest.mark.slow
def test_flying_height_converges_with_consistent_observed_order():
    fh = []
    for n in (17, 33, 65):
        r = solve_attitude(GEO, COND, grid=(n, n), sequencing=False, initial=(30e-9, 100e-6, 0.0))
        assert r.converged, r.message
        fh.append(r.fh_m)
    d1, d2 = fh[1] - fh[0], fh[2] - fh[1]
    assert d1 * d2 > 0, fh                       # monotone
    assert abs(d1) / abs(d2) > 1.5, fh           # differences shrink
    order = math.log2(abs(d1) / abs(d2))
    assert order > 0.58, (fh, order)


@pytest.mark.parametrize("n", [65, 129, 257])
def test_graded_grid_is_smooth_and_hits_features(n):
    feats = ((0.84e-3, 0.05), (0.70e-3, 0.1))
    x = graded_coords(n, 0.85e-3, feats, grading=12.0)
    assert x[0] == 0.0 and x[-1] == 0.85e-3 and np.all(np.diff(x) > 0)
    for xe, _ in feats:
        assert np.min(np.abs(x - xe)) == 0.0
    h = np.diff(x)
    ratio = np.maximum(h[1:] / h[:-1], h[:-1] / h[1:])
    assert ratio.max() < 1.6, ratio.max()



@pytest.mark.parametrize("n", [129, 32769])
def test_graded_family_puts_rail_edges_on_nodes_exactly_at_any_size(n):
    # the femto's x edges (0.20 and 0.22 mm 20 um apart: one is skipped by the stretch) on
    # the uniform family; at n = 32769 a node once overtook its neighbour (issue 12)
    edges = [6e-05, 0.0002, 0.00022, 0.00024, 0.00028, 0.00056, 0.00062, 0.00066, 0.0007,
             0.00076, 0.00084]
    x = graded_coords(n, 0.85e-3, ((0.0, 1.0),), align=edges)
    assert np.all(np.diff(x) > 0)
    assert max(np.min(np.abs(x - e)) for e in edges) == 0.0

# --- graded family + second-order ("tvd") flux on the shipped femto design -------------
# Property: with the exact face integrals, the limited second-order convection flux and
# the pressure-adapted graded family (grid_options={"adapt": "pressure"}: one fixed mapping,
# n - 1 = 64 k), FH converges monotonically at a clear positive order (about 2 on
# k = 1, 2, 3: bench/air_bearing.py prints the full sequence). Only the solver's own
# sequence is used; no expected FH value.
FEMTO = Path(__file__).resolve().parents[1] / "config" / "sliders" / "femto_multidepth.yaml"


def _observed_order(d1, d2, k=(1, 2, 3)):
    """p with (k0^-p - k1^-p)/(k1^-p - k2^-p) = d1/d2 (bisection)."""
    lo, hi = 0.01, 8.0
    f = lambda p: (k[0]**-p - k[1]**-p) / (k[1]**-p - k[2]**-p) - d1 / d2  # noqa: E731
    if f(lo) * f(hi) > 0:
        return float("nan")
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f(lo) * f(mid) > 0 else (lo, mid)
    return 0.5 * (lo + hi)


@pytest.mark.slow
def test_adaptive_graded_family_converges_monotonically_with_positive_order():
    case = load_case(slider=FEMTO)
    fh = []
    for n in (65, 129, 193):
        r = fly_case(case, grid=(n, n), grid_options={"adapt": "pressure"}, scheme="tvd")
        assert r.converged, r.message
        fh.append(r.fh_m)
    d1, d2 = fh[1] - fh[0], fh[2] - fh[1]
    assert d1 * d2 > 0, fh                                   # monotone
    p = _observed_order(d1, d2)
    assert p > 1.0, (fh, p)                                  # clear, positive order


@pytest.mark.parametrize("wide_y", [False, True])
def test_tvd_jacobian_and_attitude_derivatives_match_differences(wide_y, monkeypatch):
    import hdd_sim_ros.core.airbearing.reynolds.equation as R
    monkeypatch.setattr(R, "WIDE_Y_RATIO", 0.0 if wide_y else 1e9)
    case = load_case(slider=FEMTO)
    g = make_grid(case.geometry, 33, 29)
    st = build_setup(case.geometry, case.conditions, g, 10e-9, scheme="tvd")
    assert st.pattern.wide_y == wide_y
    th = np.array([10.5e-9, 125e-6, -1.5e-6])
    c = R.face_coefficients(st, *th, derivatives=True)
    rng = np.random.default_rng(3)
    P = R.solve_reynolds(st, c).P * (1 + 0.01 * rng.standard_normal(g.nx * g.ny))
    _R, J = R.residual_and_jacobian(st, c, P)
    v, e = rng.standard_normal(P.size), 1e-7
    Rp = R.residual_and_jacobian(st, c, P + e * v, jacobian=False)[0]
    Rm = R.residual_and_jacobian(st, c, P - e * v, jacobian=False)[0]
    Jv = J @ v
    assert np.abs((Rp - Rm) / (2 * e) - Jv).max() < 1e-6 * np.abs(Jv).max()
    B = R.residual_theta_derivative(st, c, P)
    for k, h in enumerate((1e-13, 1e-9, 1e-9)):
        tp, tm = th.copy(), th.copy()
        tp[k] += h
        tm[k] -= h
        Rp = R.residual_and_jacobian(st, R.face_coefficients(st, *tp), P, jacobian=False)[0]
        Rm = R.residual_and_jacobian(st, R.face_coefficients(st, *tm), P, jacobian=False)[0]
        assert np.abs((Rp - Rm) / (2 * h) - B[:, k]).max() < 1e-6 * np.abs(B[:, k]).max()


def test_geometry_criterion_picks_the_edges_of_a_steep_relative_gap():
    """Reference eq. 7.12-7.14, geometry criterion on ln h (grid.geometry_features): a
    box rail whose gap is 0.11 um in a 0.21 um surround: |d ln h| is ln(0.21/0.11) per
    interval at the box's four edges and 0 elsewhere, so exactly the box edges (and no
    slider end) are features, each at phi_min (they are equally steep)."""
    from hdd_sim_ros.core.airbearing.design.geometry import Rail, SliderGeometry
    from hdd_sim_ros.core.airbearing.reynolds.grid import geometry_features
    mm, um = 1e-3, 1e-6
    box = ((0.25 * mm, 0.25 * mm), (0.75 * mm, 0.25 * mm), (0.75 * mm, 0.55 * mm), (0.25 * mm, 0.55 * mm))
    geo = SliderGeometry(1 * mm, 0.8 * mm, 0.3 * mm, rails=(Rail("box", box, depth_m=1.9 * um),),
                         base_recess_m=2 * um)
    g = make_grid(geo, 41, 33)
    h = 10e-9 + geo.recess_m(g.x_m[None, :], g.y_m[:, None]) - 1.9 * um + 0.1 * um
    fx, fy = geometry_features(geo, g, h, ratio=0.1, phi_min=0.05)
    assert [e for e, _ in fx] == pytest.approx([0.25 * mm, 0.75 * mm])
    assert [e for e, _ in fy] == pytest.approx([0.25 * mm, 0.55 * mm])
    assert all(phi == pytest.approx(0.05) for _, phi in fx + fy)


def test_unknown_adapt_criterion_is_named():
    with pytest.raises(ValueError, match="grid_options.adapt.*pressure, geometry, pressure\\+geometry"):
        solve_attitude(GEO, COND, grid=(33, 33), grid_options={"adapt": "curvature"})
