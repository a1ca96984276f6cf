"""Local adaptive mesh (reference 7.2.3-7.2.4): mesh, interface nodes, options.

Sources of the expected values: the patch test's exact solutions (a linear pressure solves
the incompressible Reynolds equation with a uniform gap and no sliding; a uniform P solves
the compressible one with uniform sliding), and the
telescoping of face fluxes (a conservative scheme's cell residuals and edge fluxes sum to
zero). Tolerances: round-off (1e-12 relative to the largest face flux).
"""
import dataclasses
from pathlib import Path

import numpy as np
import pytest

from hdd_sim_ros.core.airbearing.design.slider_file import load_slider
from hdd_sim_ros.core.airbearing.reynolds.equation import residual_and_jacobian
from hdd_sim_ros.core.airbearing.reynolds.face_coefficients import face_coefficients
from hdd_sim_ros.core.airbearing.reynolds.local_assembly import LocalSetup, _ExtPattern, _ExtSetup
from hdd_sim_ros.core.airbearing.reynolds.local_mesh import KIND_SUB, mesh_faces, refine, uniform_mesh
from hdd_sim_ros.core.airbearing.steady.local_flight import LocalMeshOptions

ROOT = Path(__file__).resolve().parents[1]
FEMTO = ROOT / "config" / "sliders" / "femto_multidepth.yaml"
L_M, W_M = 1.0e-3, 0.8e-3


class _Flat:
    """A flat slider: uniform gap at zero pitch and roll."""

    length_m, width_m = L_M, W_M

    def recess_m(self, x, y):
        return np.zeros_like(np.asarray(x, float))


def _mesh(seed=1, rounds=3):
    """Three rounds of random halving on 8 x 8: every kind of level boundary (2:1)."""
    rng = np.random.default_rng(seed)
    m = uniform_mesh(L_M, W_M, 8, 8)
    for _ in range(rounds):
        m = refine(m, rng.random(m.n) < 0.2)
    return m


def _setup(mesh, interface="flux", scheme="tvd", compressible=False, slip="continuum", u=0.0):
    return LocalSetup.build(_Flat(), mesh, lambda x, y: (u + 0 * x, 0 * x), ambient_pa=1e5,
                            mean_free_path_m=65e-9, viscosity_pa_s=1.8e-5, slip=slip, h_ref_m=10e-9,
                            compressible=compressible, scheme=scheme, interface=interface)


def _positions(st):
    """(X, Y) = (x, y)/L of every unknown: cell centres, then the ghosts on the edge faces."""
    ef, mesh = st.faces, st.mesh
    xc, yc = mesh.centres_m()
    nu = st.pattern.n
    X, Y = np.r_[xc, np.zeros(nu - mesh.n)], np.r_[yc, np.zeros(nu - mesh.n)]
    for node, s in ((ef.a, ef.s_a), (ef.b, ef.s_b)):
        g = (node >= mesh.n) & (node < nu)
        t = 0.5 * (ef.t0[g] + ef.t1[g])
        X[node[g]] = np.where(ef.axis[g] == 0, s[g], t)
        Y[node[g]] = np.where(ef.axis[g] == 0, t, s[g])
    return X / L_M, Y / L_M


def test_unique_inverse_is_numpys():
    """The pattern's one-sort unique (local_assembly._unique_inverse) gives np.unique's
    values and inverse, on empty, repeated and random keys."""
    from hdd_sim_ros.core.airbearing.reynolds.local_assembly import _unique_inverse
    rng = np.random.default_rng(0)
    for key in (np.zeros(0, np.int64), np.full(5, 3, np.int64), rng.integers(0, 40, 999).astype(np.int64),
                np.sort(rng.integers(0, 10**9, 500)).astype(np.int64)):
        u, inv = _unique_inverse(key)
        u_np, inv_np = np.unique(key, return_inverse=True)
        assert np.array_equal(u, u_np) and np.array_equal(inv, inv_np.ravel())


def test_local_mesh_tiles_the_slider_two_to_one():
    m = _mesh()
    assert np.isclose(m.area_m2().sum(), L_M * W_M, rtol=1e-14)
    assert m.max_level == 3
    f = mesh_faces(m)
    inner = (f.lo >= 0) & (f.hi >= 0)
    assert np.all(np.abs(m.level[f.lo[inner]] - m.level[f.hi[inner]]) <= 1)
    # every cell's faces cover its perimeter exactly once
    x0, x1, y0, y1 = m.bounds_m()
    per = np.zeros(m.n)
    for side in (f.lo, f.hi):
        ok = side >= 0
        np.add.at(per, side[ok], (f.t1_m - f.t0_m)[ok])
    assert np.allclose(per, 2 * ((x1 - x0) + (y1 - y0)), rtol=1e-13)
    assert np.count_nonzero(f.kind == KIND_SUB) > 0


@pytest.mark.parametrize("scheme", ["power_law", "tvd"])
def test_patch_linear_pressure_is_exact_across_levels(scheme):
    """Incompressible, uniform gap, no sliding: P = a + bX + cY is the exact solution; with
    flux matching every cell's residual vanishes to round-off."""
    st = _setup(_mesh(), scheme=scheme)
    X, Y = _positions(st)
    P = 1.5 + 0.3 * X - 0.7 * Y
    R, _ = residual_and_jacobian(st, face_coefficients(st, 10e-9, 0.0, 0.0), P)
    scale = np.abs(face_coefficients(st, 10e-9, 0.0, 0.0).G).max()
    assert np.abs(R[:st.mesh.n]).max() < 1e-12 * scale


@pytest.mark.parametrize("scheme", ["power_law", "tvd"])
def test_patch_uniform_pressure_is_exact_with_sliding(scheme):
    st = _setup(_mesh(3), compressible=True, slip="fukui_kaneko", scheme=scheme, u=10.0)
    c = face_coefficients(st, 10e-9, 0.0, 0.0)
    R, _ = residual_and_jacobian(st, c, np.ones(st.pattern.n))
    assert np.abs(R[:st.mesh.n]).max() < 1e-12 * np.abs(c.F).max()


def test_interpolation_fallback_is_not_exact_for_a_linear_field():
    """The reference's interpolated interface nodes (for comparison) miss the linear patch."""
    st = _setup(_mesh(), interface="interpolation")
    X, Y = _positions(st)
    R, _ = residual_and_jacobian(st, face_coefficients(st, 10e-9, 0.0, 0.0), 1.5 + 0.3 * X - 0.7 * Y)
    assert np.abs(R[:st.mesh.n]).max() > 1e-6 * np.abs(face_coefficients(st, 10e-9, 0.0, 0.0).G).max()


def _imbalance(st, P, th):
    """Sum of every face flux into the cells and out through the edge (the ghosts' rows with
    their Dirichlet rows undone): zero iff no flux is lost at the level boundaries."""
    ef = st.faces
    ext = dataclasses.replace(ef, boundary=np.zeros(ef.n_ext, bool))
    pat = _ExtPattern(ext, st.pattern.n, st.scheme == "tvd", True)
    e = _ExtSetup(pat, st.compressible, st.scheme, st.slip, st.ext._lengths)
    c = face_coefficients(st, *th)
    R_ext, _ = residual_and_jacobian(e, c, ef.T @ P, jacobian=False)
    return abs(float(pat.rows(R_ext).sum())), float(np.abs(c.F).max() + np.abs(c.G).max())


@pytest.mark.parametrize("interface, conserves", [("flux", True), ("interpolation", False)])
def test_mass_is_conserved_across_level_boundaries(interface, conserves):
    """A rail slider, sliding, a non-trivial pressure: the face fluxes telescope exactly with
    flux matching (sum zero to round-off); the interpolated interface loses mass."""
    case = load_slider(FEMTO)
    g = case.geometry
    rng = np.random.default_rng(4)
    m = uniform_mesh(g.length_m, g.width_m, 12, 10)
    for _ in range(2):
        m = refine(m, rng.random(m.n) < 0.3)
    st = LocalSetup.build(g, m, lambda x, y: (20.0 + 0 * x, 2.0 + 0 * x), ambient_pa=1.013e5,
                          mean_free_path_m=65e-9, viscosity_pa_s=1.8e-5, h_ref_m=10e-9,
                          scheme="tvd", interface=interface)
    P = 1.0 + rng.random(st.pattern.n)
    P[st.pattern.boundary] = 1.0
    imb, scale = _imbalance(st, P, (10e-9, 100e-6, 0.0))
    if conserves:
        assert imb < 1e-12 * scale * st.faces.a.size
    else:
        assert imb > 1e-6 * scale


@pytest.mark.parametrize("field, value, needle", [
    ("criterion", "curvature", "solver.criterion"),
    ("ratio", 1.5, "solver.ratio"),
    ("ratio", 0.0, "solver.ratio"),
    ("levels", 0, "solver.levels"),
])
def test_local_mesh_bad_input_names_the_field(field, value, needle):
    with pytest.raises(ValueError, match=needle) as err:
        LocalMeshOptions(**{field: value})
    assert "\n" not in str(err.value)
    with pytest.raises(ValueError, match=needle) as err:
        load_slider(FEMTO, {"solver.grid": "local", f"solver.{field}": value})
    assert "\n" not in str(err.value)


@pytest.mark.slow
def test_local_flight_balances_the_suspension_and_plots_its_mesh(tmp_path):
    """The femto on a coarse local mesh (grid: local from the design file, 64 base cells; on
    32 the base flight fails to balance, which the result reports): the attitude Newton
    converges, the film carries the preload (to the balance tolerance, 1e-4), the result
    carries the mesh, and the pressure, gap and mesh plots are written."""
    from hdd_sim_ros.airbearing_plots import write_steady_plots
    from hdd_sim_ros.core.airbearing.steady.fly import fly_case
    case = load_slider(FEMTO, {"solver.grid": "local", "solver.nx": 129, "solver.ny": 129,
                               "solver.levels": 1, "solver.ratio": 0.2})
    r = fly_case(case)
    assert r.converged, r.message
    assert abs(r.load_n / case.conditions.preload_n - 1) < 1e-4
    counts = r.local_mesh.mesh.counts()
    assert counts.size == 2 and counts[1] > 0
    assert r.local_mesh.nodes > r.local_mesh.mesh.n
    paths = write_steady_plots(r, case.conditions.air.ambient_pa, tmp_path)
    assert [p.name for p in paths] == ["pressure.png", "gap.png", "mesh.png"]
    assert all(p.stat().st_size > 0 for p in paths)


@pytest.mark.slow
def test_local_flight_takes_the_design_files_reynolds_tolerance(monkeypatch):
    """``solver.reynolds_tolerance`` reaches the local flight's final mesh (it was a
    TypeError from ``fly_case``), and the cold start on the coarser mesh keeps its own
    looser tolerances (:data:`.local_flight.START_TOLERANCES`)."""
    import hdd_sim_ros.core.airbearing.steady.local_flight as lf
    from hdd_sim_ros.core.airbearing.steady.fly import fly_case
    seen = []
    build = lf.LevelProblem.build

    def spy(setup, balance, conditions, tol, max_iter, reynolds_tol=1e-8):
        seen.append((setup.mesh.n, tol, reynolds_tol))
        return build(setup, balance, conditions, tol, max_iter, reynolds_tol)
    monkeypatch.setattr(lf.LevelProblem, "build", spy)
    case = load_slider(FEMTO, {"solver.grid": "local", "solver.nx": 257, "solver.ny": 257, "solver.levels": 1,
                               "solver.ratio": 0.2, "solver.reynolds_tolerance": 1e-6})
    r = fly_case(case)
    assert r.converged, r.message
    assert seen[0][1:] == lf.START_TOLERANCES and seen[0][0] == 64 * 64
    assert seen[-1][1:] == (1e-4, 1e-6) and seen[-1][0] == r.local_mesh.mesh.n
    with pytest.raises(ValueError, match="reynolds_tol"):
        lf.solve_attitude_local(case.geometry, case.conditions, reynolds_tol=0.0)


@pytest.mark.slow
def test_local_flight_stiffness_from_the_last_linearisation_is_the_re_formed_one(monkeypatch):
    """A converged level reports its last fresh linearisation's total derivative as the
    stiffness when that was formed within STIFFNESS_REUSE (1e-3) of the solution; forming
    it again at the solution (STIFFNESS_REUSE = 0) gives the same within 1e-3 of the
    largest entry (measured <= 2e-4) and the same attitude."""
    import hdd_sim_ros.core.airbearing.steady.coupled_newton as cn
    from hdd_sim_ros.core.airbearing.steady.fly import fly_case
    case = load_slider(FEMTO, {"solver.grid": "local", "solver.nx": 257, "solver.ny": 257, "solver.levels": 1,
                               "solver.ratio": 0.2})
    calls = []
    real = cn._Bordered.stiffness

    def counted(self):
        calls.append(1)
        return real(self)
    monkeypatch.setattr(cn._Bordered, "stiffness", counted)
    reused = fly_case(case)
    assert calls, "the flight did not take its stiffness from the last linearisation"
    monkeypatch.setattr(cn, "STIFFNESS_REUSE", 0.0)
    formed = fly_case(case)
    assert reused.converged and formed.converged
    assert reused.fh_m == formed.fh_m
    np.testing.assert_allclose(reused.stiffness, formed.stiffness, rtol=0,
                               atol=1e-3 * np.abs(formed.stiffness).max())


class _Wavy:
    """A smooth slider (no rails): a 5 nm sinusoidal recess, so the level boundaries, not rail
    edges inside cells, are what a refinement changes."""

    length_m, width_m = 0.85e-3, 0.7e-3

    def recess_m(self, x, y):
        x, y = np.asarray(x, float), np.asarray(y, float)
        return 5e-9 * np.sin(np.pi * x / self.length_m) ** 2 * np.cos(2 * np.pi * y / self.width_m)


def _wavy_load(mesh, interface):
    from hdd_sim_ros.core.airbearing.reynolds.equation import solve_reynolds
    st = LocalSetup.build(_Wavy(), mesh, lambda x, y: (15.0 + 0 * x, 2.0 + 0 * x), ambient_pa=1.01325e5,
                          mean_free_path_m=6.5e-8, viscosity_pa_s=1.85e-5, h_ref_m=10e-9, scheme="tvd",
                          interface=interface)
    th = (15e-9, 100e-6, 2e-6)
    sol = solve_reynolds(st, face_coefficients(st, *th), None)
    assert sol.converged
    return float(st.mesh.area_m2() @ (sol.P[:mesh.n] - 1.0))


@pytest.mark.slow
def test_level_boundaries_keep_the_converged_load_with_flux_matching():
    """Smooth film, compressible, slip, sliding in x and y: the uniform 32 x 32 and 64 x 64
    meshes agree on the load to 0.05 % (the converged reference); two rounds of random
    halving (half the cells on level boundaries) keep it within 0.1 % with flux matching,
    while the reference's interpolated interface nodes lose > 3 % (measured 7 %: the
    non-conservative fluxes leak mass at every level boundary)."""
    w = _Wavy()
    ref = _wavy_load(uniform_mesh(w.length_m, w.width_m, 32, 32), "flux")
    fine = _wavy_load(uniform_mesh(w.length_m, w.width_m, 64, 64), "flux")
    assert abs(fine / ref - 1) < 5e-4
    rng = np.random.default_rng(0)
    m = uniform_mesh(w.length_m, w.width_m, 32, 32)
    for _ in range(2):
        m = refine(m, rng.random(m.n) < 0.4)
    assert abs(_wavy_load(m, "flux") / ref - 1) < 1e-3
    assert _wavy_load(m, "interpolation") / ref - 1 < -0.03


FEMTO_CONVERGED_FH_M = 10.4985e-9
"""The femto's converged FH (measured 2026-12-25, shear moment on): the local mesh refined
everywhere (uniform 256 / 384 / 512 cells per side) flown with fromm and the jump cut faces
(``solver.cut_faces: jump``), 10.5106 / 10.5028 / 10.5006 nm, monotone at order ~2.6, limit
10.4985 nm; the same meshes with the strip integrals, 10.7937 / 10.6834 / 10.6368 nm, first
order, limit 10.497 nm; with tvd and the jump faces 10.2804 / 10.3723 / 10.4113 nm, order
~1.4, limit ~10.49 (``bench/air_bearing.py --compare --ref-local 257 385 513``). The
tensor uniform family's 10.548 nm (Richardson of 385 / 513 / 641, tvd) extrapolated grids
whose oblique cut cells are first order: its fitted order 1.72 overshoots (README)."""


@pytest.mark.slow
@pytest.mark.parametrize("n,levels", [(257, 1), (513, 2)])
def test_local_mesh_femto_fh_within_half_a_percent_of_the_converged(n, levels):
    """The femto on the local mesh with a 128-cell base (pressure criterion, ratio 0.02, tvd,
    strip cut faces): FH within 0.5 % of the converged value (measured 10.5286 / 10.5217 nm,
    +0.29 / +0.22 %, 27k / 51k nodes; there by the cancellation of the limiter's and the cut
    cells' errors, README). A 64-cell base does not get there by levels alone
    (10.395 / 10.435 / 10.460 nm with 2 / 3 / 4 levels): its unflagged cells keep the base
    mesh's error."""
    from hdd_sim_ros.core.airbearing.steady.fly import fly_case
    case = load_slider(FEMTO, {"solver.grid": "local", "solver.nx": n, "solver.ny": n,
                               "solver.levels": levels, "solver.ratio": 0.02})
    r = fly_case(case)
    assert r.converged, r.message
    assert abs(r.fh_m / FEMTO_CONVERGED_FH_M - 1) < 5e-3, r.fh_m


@pytest.mark.slow
def test_local_shear_and_pitch_moment_match_the_tensor_grid_at_a_fixed_attitude():
    """The ABS shear force's pressure-driven part -(1/2) int h dp/dx dA on the femto at a fixed
    attitude (the graded 129 x 129 flight's: 10.60 nm, 119.1 urad, -1.80 urad). Reference: the
    tensor grid's 129 x 129 solution integrated by parts, (1/2) int (p - p_a) dh/dx dA with
    the gap's steps exact (the pressure at the edge node times the step): -0.0379 mN, and
    -0.0382 mN on 513 x 513, the converged value the nodal form approaches (-0.0346 /
    -0.0361 / -0.0371 mN on 129 / 257 / 513). The local mesh's face form on 128 x 128 cells:
    -0.0366 mN (64 / 256 cells: -0.0350 / -0.0373), so within 5 %; the cell-gradient form
    it replaces gave +0.024 mN (the mean-of-cells pressure at the step onto the deep
    trailing recess at x = 0.84 mm). And the pitch moment, shear moment included, within
    0.2 % of load x length of the tensor grid's (measured figures below)."""
    from hdd_sim_ros.core.airbearing.reynolds.equation import solve_reynolds
    from hdd_sim_ros.core.airbearing.reynolds.grid import make_grid
    from hdd_sim_ros.core.airbearing.steady.attitude import build_setup
    from hdd_sim_ros.core.airbearing.steady.local_flight import base_mesh
    case = load_slider(FEMTO)
    geo, cond = case.geometry, case.conditions
    th = (10.6016e-9, 119.128e-6, -1.7952e-6)
    pa = cond.air.ambient_pa
    g = make_grid(geo, 129, 129, features_x=((0.0, 1.0),), features_y=((0.0, 1.0),))
    st = build_setup(geo, cond, g, th[0], scheme="tvd")
    sol = solve_reynolds(st, face_coefficients(st, *th), None)
    assert sol.converged
    xw, xe = g.cv_bounds_x()
    ys, yn = g.cv_bounds_y()
    X, Y = np.meshgrid(np.r_[xw[0], xe], g.y_m)
    h = th[0] + th[1] * (g.length_m - X) - th[2] * (Y - 0.5 * g.width_m) + \
        np.asarray(geo.recess_m(X.ravel(), Y.ravel())).reshape(X.shape)
    ref = 0.5 * float(np.sum((sol.P.reshape(g.ny, g.nx) - 1) * pa * np.diff(h, axis=1) * (yn - ys)[:, None]))
    mesh = base_mesh(geo, 128, 128)
    air = cond.air
    ls = LocalSetup.build(geo, mesh, lambda x, y: _disk_velocity(cond, geo, x, y), ambient_pa=pa,
                          mean_free_path_m=air.mean_free_path_m, viscosity_pa_s=air.viscosity_pa_s,
                          slip=cond.slip, h_ref_m=th[0], scheme="tvd")
    lsol = solve_reynolds(ls, face_coefficients(ls, *th), None)
    assert lsol.converged
    fx, _fy = ls.poiseuille_force(lsol.P, th)
    assert ref < 0
    assert abs(fx / ref - 1) < 0.05, (fx, ref)
    # the pitch moment about the load point, shear moment included, agrees with the tensor
    # grid's: measured 0.2221 / 0.2222 uN m on 128 cells / 129 nodes (0.2336 / 0.2255 on 256 /
    # 257), within 0.2 % of load x length (19 uN m); the graded 129 x 129 grid balances
    # 0 there (its own attitude), 1.2 % of load x length off (README)
    from hdd_sim_ros.core.airbearing.steady.balance import ForceBalance
    from hdd_sim_ros.core.airbearing.steady.local_flight import LocalForceBalance
    forces = case.forces if case.forces is not None and case.forces.any else None
    m_t = ForceBalance(st, cond, geo, forces, True, None).loads(sol.P, th)
    m_l = LocalForceBalance(ls, cond, geo, forces, True, lambda x, y: _disk_velocity(cond, geo, x, y)).loads(lsol.P, th)
    fl = m_t[0] * geo.length_m
    assert abs(m_l[1] - m_t[1]) < 2e-3 * fl, (m_l[1], m_t[1], fl)


def _disk_velocity(cond, geo, x, y):
    """The rotating disk's velocity under the slider (m/s), as the flights use it."""
    from hdd_sim_ros.core.airbearing.reynolds.disk_velocity import disk_velocity
    return disk_velocity(x, y, length_m=geo.length_m, width_m=geo.width_m, radius_m=cond.radius_m,
                         omega_rad_s=cond.omega_rad_s, skew_rad=cond.skew_rad)
