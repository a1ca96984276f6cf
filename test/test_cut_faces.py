"""Faces an oblique rail edge cuts: the flux of the local solution with the step's jump
conditions (:mod:`hdd_sim_ros.core.airbearing.reynolds.cut_faces`, ``solver.cut_faces: jump``).

Proven here:

1. patch test: a pressure field that is piecewise linear across the edge and meets its jump
   conditions (P and its tangential gradient continuous, the normal mass flux continuous)
   gets the exact flux of that field through every cut face, on the femto's real cut faces
   (the immersed-interface construction, LeVeque and Li, SIAM J. Numer. Anal. 31, 1994):
   what makes those faces second order where the strip integrals are first order;
2. the attitude derivatives (complex step) are the coefficients' central differences;
3. the femto at a fixed attitude: the loads on 112-144 cells per side lose the strips'
   first-order excess and most of its scatter, and the uniform family converges
   monotonically; flown, the FH scatters several times less over n;
4. bad input names the field.
"""
from pathlib import Path

import numpy as np
import pytest

from hdd_sim_ros.core.airbearing.design.slider_file import load_slider
from hdd_sim_ros.core.airbearing.reynolds.cut_faces import _coefficients, cut_face_coefficients
from hdd_sim_ros.core.airbearing.reynolds.equation import solve_reynolds
from hdd_sim_ros.core.airbearing.reynolds.face_coefficients import face_coefficients
from hdd_sim_ros.core.airbearing.reynolds.local_assembly import LocalSetup
from hdd_sim_ros.core.airbearing.steady.local_flight import (LocalForceBalance, LocalMeshOptions, base_mesh,
                                                             local_setup, velocity_field)

FEMTO = Path(__file__).resolve().parents[1] / "config" / "sliders" / "femto_multidepth.yaml"
THETA = (10.55e-9, 124e-6, -1.5e-6)   # the femto's fixed attitude (config/sliders/README.md, Accuracy)


def _setup(case, cells, cut_faces="jump", scheme="fromm"):
    mesh = base_mesh(case.geometry, cells, cells)
    vel = velocity_field(case.conditions, mesh)
    return local_setup(case.geometry, case.conditions, mesh, vel, THETA[0], scheme, cut_faces=cut_faces), vel


def test_piecewise_linear_field_with_the_jump_gets_its_exact_flux():
    """For g1 and a convection strength u = Lambda_nu / q of our choosing, the field
    P = 1 + g1 . (X - Xs) + beta max(0, nu . (X - Xs)), beta from the flux continuity, at
    the cells' real centres: c1 (P_a - P_b) - c2 Dt + F / (q P) (q P = 1 here) equals the
    field's flux over the face's two parts, with the gaps the faces use (rounding only)."""
    case = load_slider(FEMTO)
    st, _vel = _setup(case, 48)
    cut = st.cut
    assert cut is not None and cut.size > 100
    L, W, h = st.mesh.length_m, st.mesh.width_m, st.h_ref_m
    c1, c2, F = _coefficients(cut, L, W, h, st.lambda_scale, THETA)
    xc, yc = st.mesh.centres_m()
    cen = np.stack([xc, yc], 1)

    def gap(p, r):
        return (THETA[0] + THETA[1] * (L - p[:, 0]) - THETA[2] * (p[:, 1] - 0.5 * W) + r) / h

    H1, H2 = gap(cut.p1, cut.r1), gap(cut.p2, cut.r2)
    k1, k2 = H1**3, H2**3
    rng = np.random.default_rng(3)
    g1 = rng.normal(size=(cut.size, 2))
    lam_nu = st.lambda_scale * cut.u_nu                     # q P = 1, P at the edge = 1
    beta = (k1 - k2) / k2 * np.einsum("ij,ij->i", cut.nu, g1) + lam_nu * (H2 - H1) / k2
    # the jump: the normal flux Lambda_nu H - K grad P . nu is the same on both sides
    g2 = g1 + beta[:, None] * cut.nu
    np.testing.assert_allclose(lam_nu * H1 - k1 * np.einsum("ij,ij->i", g1, cut.nu),
                               lam_nu * H2 - k2 * np.einsum("ij,ij->i", g2, cut.nu), rtol=1e-12, atol=1e-9)

    def field(cells):
        d = (cen[cells] - cut.edge_m) / L
        return 1.0 + np.einsum("ij,ij->i", g1, d) + beta * np.maximum(0.0, np.einsum("ij,ij->i", d, cut.nu))

    Pa, Pb = field(cut.a), field(cut.b)
    Dt = 0.5 * (field(cut.nbr["aN"]) + field(cut.nbr["bN"]) - field(cut.nbr["aS"]) - field(cut.nbr["bS"]))
    scheme_flux = c1 * (Pa - Pb) - c2 * Dt + F
    lam_s = st.lambda_scale * cut.u_s
    exact = (cut.l1 * (lam_s * gap(cut.f1, cut.rf1) - k1 * np.einsum("ij,ij->i", g1, cut.es))
             + cut.l2 * (lam_s * gap(cut.f2, cut.rf2) - k2 * np.einsum("ij,ij->i", g2, cut.es)))
    scale = np.abs(c1 * (Pa - Pb)) + np.abs(F) + np.abs(exact)
    assert np.max(np.abs(scheme_flux - exact) / scale) < 1e-10


def test_cut_face_attitude_derivatives_are_the_central_differences():
    case = load_slider(FEMTO)
    st, _vel = _setup(case, 48)
    args = (st.cut, st.mesh.length_m, st.mesh.width_m, st.h_ref_m, st.lambda_scale)
    _values, d = cut_face_coefficients(*args, THETA, derivatives=True)
    steps = (1e-4 * THETA[0], 1e-4 * THETA[0] / st.mesh.length_m, 1e-4 * THETA[0] / st.mesh.width_m)
    for k in range(3):
        tp, tm = list(THETA), list(THETA)
        tp[k] += steps[k]
        tm[k] -= steps[k]
        plus, minus = _coefficients(*args, tuple(tp)), _coefficients(*args, tuple(tm))
        for dk, p, m in zip(d, plus, minus):
            fd = (p - m) / (2 * steps[k])
            np.testing.assert_allclose(dk[k], fd, rtol=1e-5, atol=1e-6 * np.max(np.abs(fd)))
    # and LocalSetup hands them on: its cut faces' dG are dc1
    c = face_coefficients(st, *THETA, derivatives=True)
    np.testing.assert_allclose(c.dtheta[1][:, st.cut.face], d[0], rtol=1e-12)


def test_a_face_without_a_positive_conductance_keeps_its_strip_flux(monkeypatch):
    """The guard: where the local solution gives c1 <= 0 (or a non-finite value) at an
    attitude, that face keeps the strip integrals' F and G and gets no cross conductance."""
    from hdd_sim_ros.core.airbearing.reynolds import local_assembly
    case = load_slider(FEMTO)
    st, _vel = _setup(case, 48)
    strip, _ = _setup(case, 48, "strip")
    good = face_coefficients(st, *THETA)
    real = local_assembly.cut_face_coefficients

    def spoiled(*args, **kwargs):
        (c1, c2, F), d = real(*args, **kwargs)
        c1 = c1.copy()
        c1[:5] = -1.0
        c1[5] = np.nan
        return (c1, c2, F), d
    monkeypatch.setattr(local_assembly, "cut_face_coefficients", spoiled)
    c = face_coefficients(st, *THETA, derivatives=True)
    f = st.cut.face
    ref = face_coefficients(strip, *THETA)
    np.testing.assert_array_equal(c.G[f[:6]], ref.G[f[:6]])
    np.testing.assert_array_equal(c.F[f[:6]], ref.F[f[:6]])
    pos, neg = st.cross_faces
    assert np.all(c.G[pos[:6]] <= local_assembly.NO_CONDUCTANCE) and np.all(c.G[neg[:6]] <= local_assembly.NO_CONDUCTANCE)
    np.testing.assert_array_equal(c.G[f[6:]], good.G[f[6:]])
    assert np.all(np.isfinite(c.dtheta[1]))


def test_strip_setting_changes_nothing():
    """``cut_faces: strip`` (the default) is the strip integrals' setup: no cut data, no
    extra faces."""
    case = load_slider(FEMTO)
    strip, _ = _setup(case, 48, "strip")
    jump, _ = _setup(case, 48, "jump")
    assert strip.cut is None and strip.cross_faces is None
    assert jump.faces.a.size == strip.faces.a.size + 2 * jump.cut.size


def test_cut_faces_bad_input_names_the_field():
    with pytest.raises(ValueError, match="solver.cut_faces") as err:
        LocalMeshOptions(cut_faces="laminate")
    assert "\n" not in str(err.value)
    with pytest.raises(ValueError, match="solver.cut_faces") as err:
        load_slider(FEMTO, {"solver.grid": "local", "solver.cut_faces": "laminate"})
    assert "\n" not in str(err.value)
    case = load_slider(FEMTO)
    mesh = base_mesh(case.geometry, 16, 16)
    with pytest.raises(ValueError, match="cut_faces"):
        LocalSetup.build(case.geometry, mesh, velocity_field(case.conditions, mesh), ambient_pa=101325.0,
                         mean_free_path_m=6.5e-8, viscosity_pa_s=1.8e-5, cut_faces="laminate")


def _load(case, cells, cut_faces):
    st, vel = _setup(case, cells, cut_faces)
    sol = solve_reynolds(st, face_coefficients(st, *THETA), None, tol=1e-10)
    assert sol.converged
    return float(LocalForceBalance(st, case.conditions, case.geometry, None, False, vel).loads(sol.P, np.array(THETA))[0])


@pytest.mark.slow
def test_femto_fixed_attitude_loads_lose_the_cut_cells_error():
    """Femto at THETA with fromm (measured 2026-12-25): the strips give 15.244 / 15.313 /
    15.541 / 15.114 mN on 112 / 128 / 136 / 144 cells per side (+2.8 to +5.7 %, spread 2.9 %),
    the jump fluxes 14.784 / 14.868 / 14.829 / 14.771 (spread 0.7 %), and 14.734 / 14.716 / 14.707 mN on 256 /
    384 / 512 (monotone, shrinking steps). Reference: 14.70 mN, that family's limit; the
    tensor uniform family's Richardson value at THETA is 14.725 (tvd, config/sliders/README.md),
    and the strips with the oblique-edge band resolved 3 levels on 256 cells 14.691."""
    case = load_slider(FEMTO)
    ref = 14.70e-3
    cells = (112, 128, 136, 144)
    strip = [_load(case, n, "strip") for n in cells]
    jump = [_load(case, n, "jump") for n in cells]
    spread = lambda v: (max(v) - min(v)) / ref   # noqa: E731
    assert min(strip) / ref - 1 > 0.015, strip                  # the strips: first-order high
    assert all(-0.005 < v / ref - 1 < 0.013 for v in jump), jump
    assert spread(jump) < 0.4 * spread(strip), (jump, strip)
    fine = _load(case, 256, "jump")
    assert -0.002 < fine / ref - 1 < 0.004, fine


@pytest.mark.slow
def test_femto_flights_with_the_jump_faces_scatter_less_and_land_on_the_limit():
    """The femto flown on the local mesh (257-equivalent, 1 level, pressure criterion, ratio
    0.02) with fromm, n moved by -16 / 0 / +16: with the jump faces FH 10.4869 / 10.4886 /
    10.4582 nm (spread 0.3 %, within 0.4 % of the converged 10.4985 nm,
    test_local_mesh.FEMTO_CONVERGED_FH_M), with the strips 10.8 nm (+2.9 %, spread ~1.7 %
    over n and the ratio, README)."""
    from hdd_sim_ros.core.airbearing.steady.fly import fly_case
    converged = 10.4985e-9
    fh = {}
    for cut in ("jump", "strip"):
        for n in (241, 257, 273):
            case = load_slider(FEMTO, {"solver.grid": "local", "solver.nx": n, "solver.ny": n, "solver.levels": 1,
                                       "solver.ratio": 0.02, "solver.criterion": "pressure", "solver.scheme": "fromm",
                                       "solver.cut_faces": cut})
            r = fly_case(case)
            assert r.converged, r.message
            fh[cut, n] = r.fh_m
    jump = np.array([fh["jump", n] for n in (241, 257, 273)])
    strip = np.array([fh["strip", n] for n in (241, 257, 273)])
    assert np.all(np.abs(jump / converged - 1) < 5e-3), jump
    assert (jump.max() - jump.min()) / converged < 5e-3, jump
    assert np.all(strip / converged - 1 > 0.015), strip
