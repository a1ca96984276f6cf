"""At a fixed attitude the graded and the uniform grid families converge to ONE limit (issue 12).

Property proven, on the femto's film at a fixed attitude (no flight: the Reynolds equation
solved once per grid) in its width-averaged 1-D form (ny = 1, the exact face integrals
across the width; cheap enough for n up to 8193):

1. with every rail edge grid-aligned (the femto's chamfered corners and slanted step
   edges squared off), the uniform family and a graded family (the femto's pressure
   features, one fixed mapping) both converge at order ~2 and their Richardson limits of
   the load agree to < 1e-6 relative, with the limited ("tvd") and the unlimited ("fromm")
   second-order convection alike;
2. on the shipped femto, whose oblique edges every tensor grid cuts at n-dependent points,
   both families converge at order ~1 (the classic non-grid-aligned interface: the face
   conductances of a cut cell are first-order accurate), again to one limit.

So neither family is inconsistent; on the femto a Richardson extrapolation that assumes
(or fits from pre-asymptotic grids) an order near 2 is not a converged reference
(config/sliders/README.md, "Accuracy"; bench/fixed_attitude.py). When the oblique-edge
faces become second order, item 2's order bound is the one to tighten.
"""
import math
from pathlib import Path

import numpy as np
import pytest

from hdd_sim_ros.core.airbearing.design.slider_file import load_slider
from hdd_sim_ros.core.airbearing.reynolds.equation import face_coefficients, solve_reynolds
from hdd_sim_ros.core.airbearing.reynolds.grid import make_grid
from hdd_sim_ros.core.airbearing.steady.attitude import build_setup
from hdd_sim_ros.core.airbearing.steady.balance import ForceBalance

FEMTO = Path(__file__).resolve().parents[1] / "config" / "sliders" / "femto_multidepth.yaml"
THETA = (10.55e-9, 124e-6, 0.0)          # the femto's flying attitude (fh m, pitch rad, roll rad)
GRADED_X = ((0.0, 0.5), (6e-5, 0.35), (2.2e-4, 0.2), (2.4e-4, 0.2), (5.6e-4, 0.4),
            (7e-4, 0.08), (8.4e-4, 0.05), (8.5e-4, 0.05))
"""The femto's x features (position m, phi) as its 33 x 33 pressure flight picks them, rounded."""
FAMILIES = {"uniform": ((0.0, 1.0),), "graded": GRADED_X}
ALIGNED_RAILS = """rails:
  - name: leading_step_and_side_rails
    polygon_mm: [[0.0, 0.02], [0.62, 0.02], [0.62, 0.08], [0.24, 0.08], [0.24, 0.62],
                 [0.62, 0.62], [0.62, 0.68], [0.0, 0.68]]
    depth_um: 0.15
  - name: leading_pad
    polygon_mm: [[0.06, 0.05], [0.22, 0.05], [0.22, 0.65], [0.06, 0.65]]
    depth_um: 0.0
  - name: trailing_step
    polygon_mm: [[0.56, 0.18], [0.84, 0.18], [0.84, 0.52], [0.56, 0.52]]
    depth_um: 0.15
  - name: trailing_pad
    polygon_mm: [[0.70, 0.24], [0.84, 0.24], [0.84, 0.46], [0.70, 0.46]]
    depth_um: 0.0
"""


def _aligned_femto(tmp_path):
    text = FEMTO.read_text()
    i, j = text.index("rails:"), text.index("operating:")
    path = tmp_path / "femto_aligned.yaml"
    path.write_text(text[:i] + ALIGNED_RAILS + text[j:])
    return load_slider(path)


def _loads(case, family, ns, scheme="tvd"):
    out = []
    for n in ns:
        g = make_grid(case.geometry, n, 1, features_x=FAMILIES[family])
        st = build_setup(case.geometry, case.conditions, g, THETA[0], scheme=scheme)
        sol = solve_reynolds(st, face_coefficients(st, *THETA), None, tol=1e-11)
        assert sol.converged
        bal = ForceBalance(st, case.conditions, case.geometry, None, False, None)
        out.append(float(bal.loads(sol.P, np.asarray(THETA))[0]))
    return out


def _order_and_limit(values):
    """Observed order and Richardson limit of three loads on grids halving the spacing."""
    d1, d2 = values[1] - values[0], values[2] - values[1]
    assert d1 * d2 > 0, values                   # monotone
    p = math.log2(d1 / d2)
    return p, values[2] + d2 / (2.0**p - 1.0)


@pytest.mark.slow
def test_grid_aligned_femto_converges_at_second_order_to_one_limit(tmp_path):
    case = _aligned_femto(tmp_path)
    res = {(f, s): _order_and_limit(_loads(case, f, (1025, 2049, 4097), s)) for f in FAMILIES
           for s in ("tvd", "fromm")}
    for key, (p, _) in res.items():
        assert 1.6 < p < 2.5, (key, res)
    lim = [v for _, v in res.values()]
    assert max(lim) / min(lim) - 1.0 < 1e-6, res


@pytest.mark.slow
def test_oblique_edge_femto_converges_at_first_order_to_one_limit():
    case = load_slider(FEMTO)
    res = {f: _order_and_limit(_loads(case, f, (2049, 4097, 8193))) for f in FAMILIES}
    for f, (p, _) in res.items():
        assert 0.8 < p < 1.2, (f, res)
    lim = [v for _, v in res.values()]
    assert abs(lim[0] / lim[1] - 1.0) < 5e-6, res


@pytest.mark.slow
def test_unlimited_convection_removes_the_limiter_error_on_the_local_mesh(tmp_path):
    """The 2-D film on the local mesh (uniform cells, grid-aligned femto): van Albada's
    limiter clips the slope at every pressure maximum along the flow (first-order upwind
    there; a TVD scheme is at most first order at smooth extrema, Osher & Chakravarthy,
    SIAM J. Numer. Anal. 21, 1984). Measured 2026-12-25 at THETA on 64 / 128 / 256 / 512
    cells per side: tvd 20.834 / 21.773 / 22.262 / 22.466 mN (7.7 / 3.6 / 1.4 / 0.5 % below
    fromm's 512-cell load), fromm 22.532 / 22.531 / 22.568 / 22.579 mN. The unlimited mean
    slope (Fromm 1968, the kappa = 0 scheme) is second order there: its 128- and 256-cell
    loads agree within 0.5 % and lie above the limited ones, whose step is 1.5-3.5 %."""
    from hdd_sim_ros.core.airbearing.steady.local_flight import (LocalForceBalance, base_mesh, local_setup,
                                                                 velocity_field)

    case = _aligned_femto(tmp_path)
    c = case.conditions
    loads = {}
    for scheme in ("tvd", "fromm"):
        for n in (128, 256):
            mesh = base_mesh(case.geometry, n, n)
            vel = velocity_field(c, mesh)
            st = local_setup(case.geometry, c, mesh, vel, THETA[0], scheme)
            sol = solve_reynolds(st, face_coefficients(st, *THETA), None, tol=1e-10)
            assert sol.converged
            bal = LocalForceBalance(st, c, case.geometry, None, False, vel)
            loads[scheme, n] = float(bal.loads(sol.P, np.asarray(THETA))[0])
    assert abs(loads["fromm", 256] / loads["fromm", 128] - 1.0) < 5e-3, loads
    assert 0.015 < loads["tvd", 256] / loads["tvd", 128] - 1.0 < 0.035, loads
    assert loads["fromm", 256] > loads["tvd", 256], loads
