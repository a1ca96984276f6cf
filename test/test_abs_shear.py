"""The ABS shear force on the tensor grid (:meth:`.balance.ForceBalance.shear_force`): its
pressure-driven part -(1/2) int h grad p dA from the faces' strip integrals, against the same
integral by parts with the gap's steps exact, (1/2) int (p - p_a) grad h dA (p = p_a on the
slider's edges): an independent quadrature of one identity, on a converged pressure. And its
derivatives, which the coupled Newton and the stiffness use: exact against differences."""
import numpy as np
import pytest

from conftest import ROOT
from hdd_sim_ros.core.airbearing.design.slider_file import load_slider
from hdd_sim_ros.core.airbearing.reynolds.equation import solve_reynolds
from hdd_sim_ros.core.airbearing.reynolds.face_coefficients import face_coefficients
from hdd_sim_ros.core.airbearing.reynolds.grid import make_grid
from hdd_sim_ros.core.airbearing.steady.attitude import build_setup
from hdd_sim_ros.core.airbearing.steady.balance import ForceBalance

FEMTO = ROOT / "config/sliders/femto_multidepth.yaml"
PICO = ROOT / "config/sliders/pico_taper_flat.yaml"


def _solved(path, theta, n=129):
    case = load_slider(path)
    geo, cond = case.geometry, case.conditions
    g = make_grid(geo, n, n, features_x=((0.0, 1.0),), features_y=((0.0, 1.0),))
    st = build_setup(geo, cond, g, theta[0], scheme="tvd")
    sol = solve_reynolds(st, face_coefficients(st, *theta), None)
    assert sol.converged
    return geo, cond, g, st, sol.P, ForceBalance(st, cond, geo, None, True, None)


def _by_parts(geo, g, theta, P, pa):
    """(1/2) int (p - p_a) dh/dx dA and dh/dy dA, h sampled on the CV bounds (steps exact:
    the node's pressure times the jump)."""
    xw, xe = g.cv_bounds_x()
    ys, yn = g.cv_bounds_y()
    dp = (P.reshape(g.ny, g.nx) - 1.0) * pa

    def gap(X, Y):
        return theta[0] + theta[1] * (g.length_m - X) - theta[2] * (Y - 0.5 * g.width_m) + \
            np.asarray(geo.recess_m(X.ravel(), Y.ravel())).reshape(X.shape)
    X, Y = np.meshgrid(np.r_[xw[0], xe], g.y_m)
    fx = 0.5 * float(np.sum(dp * np.diff(gap(X, Y), axis=1) * (yn - ys)[:, None]))
    X, Y = np.meshgrid(g.x_m, np.r_[ys[0], yn])
    fy = 0.5 * float(np.sum(dp * np.diff(gap(X, Y), axis=0) * (xe - xw)[None, :]))
    return fx, fy


@pytest.mark.parametrize("path, theta, tol", [
    (FEMTO, (10.6016e-9, 119.128e-6, -1.7952e-6), 0.02),
    (PICO, (97.466e-9, 60.50e-6, -4.70e-6), 0.02)])
def test_poiseuille_shear_is_the_by_parts_integral(path, theta, tol):
    """Uniform 129 x 129 at each design's flown attitude, within 2 % (of |Fx| for Fy).
    Measured (strip / by parts, uN): femto Fx -38.05 / -37.89, Fy 0.22 / 0.19; pico
    taper-flat Fx -10.76 / -10.91, Fy 0.10 / 0.10. The node gap times the nodal gradient this
    replaced gave on the pico Fy -97.8 uN (-50.7 on 257: first order, and wrong at the side
    rails' steps along x), on the femto Fx -34.6 uN."""
    geo, cond, g, st, P, bal = _solved(path, theta)
    fx, fy = bal.poiseuille_force(P, theta)
    rx, ry = _by_parts(geo, g, theta, P, st.ambient_pa)
    assert rx < 0 and fx / rx == pytest.approx(1.0, abs=tol)
    assert abs(fy - ry) < tol * abs(rx), (fy, ry, rx)


def test_shear_derivatives_are_exact():
    """pressure_weights (d loads/dP, shear moment included) and shear_force_derivative
    (d(Fx, Fy)/d theta at fixed P) against central differences, on the pico (slip on)."""
    theta = np.array([97.466e-9, 60.50e-6, -4.70e-6])
    _geo, _cond, _g, _st, P, bal = _solved(PICO, theta, n=65)
    rng = np.random.default_rng(3)
    dP = rng.standard_normal(P.size) * 1e-3 * (P - 0.5)
    w = bal.pressure_weights(P, theta)
    e = 1e-3
    fd = (bal.loads(P + e * dP, theta) - bal.loads(P - e * dP, theta)) / (2 * e)
    np.testing.assert_allclose(w @ dP, fd, rtol=1e-6, atol=1e-9 * np.abs(fd).max())
    steps = np.array([1e-3 * theta[0], 1e-3 * theta[1], 1e-2 * abs(theta[2])])
    d = bal.shear_force_derivative(P, theta)
    for k in range(3):
        tp, tm = theta.copy(), theta.copy()
        tp[k] += steps[k]
        tm[k] -= steps[k]
        fp = np.array(bal.shear_force(P, tp))   # steps far beyond the Taylor radius: exact
        fm = np.array(bal.shear_force(P, tm))
        np.testing.assert_allclose(d[:, k], (fp - fm) / (2 * steps[k]), rtol=1e-4,
                                   atol=1e-6 * np.abs(d).max())


def test_local_mesh_pressure_weights_are_exact():
    """The local mesh's d loads/dP (shear moment included) against central differences, on
    a refined femto mesh (level boundaries: the flux-matched sub-faces' extended values)."""
    from hdd_sim_ros.core.airbearing.reynolds.disk_velocity import disk_velocity
    from hdd_sim_ros.core.airbearing.reynolds.local_assembly import LocalSetup
    from hdd_sim_ros.core.airbearing.reynolds.local_mesh import refine
    from hdd_sim_ros.core.airbearing.steady.local_flight import LocalForceBalance, base_mesh
    case = load_slider(FEMTO)
    geo, cond = case.geometry, case.conditions
    theta = np.array([10.6016e-9, 119.128e-6, -1.7952e-6])
    mesh = base_mesh(geo, 32, 32)
    xc, _yc = mesh.centres_m()
    mesh = refine(mesh, xc > 0.7 * geo.length_m)

    def vel(x, y):
        return disk_velocity(x, y, length_m=geo.length_m, width_m=geo.width_m, radius_m=cond.radius_m,
                             omega_rad_s=cond.omega_rad_s, skew_rad=cond.skew_rad)
    air = cond.air
    ls = LocalSetup.build(geo, mesh, vel, ambient_pa=air.ambient_pa, mean_free_path_m=air.mean_free_path_m,
                          viscosity_pa_s=air.viscosity_pa_s, slip=cond.slip, h_ref_m=theta[0], scheme="tvd")
    sol = solve_reynolds(ls, face_coefficients(ls, *theta), None)
    assert sol.converged
    bal = LocalForceBalance(ls, cond, geo, None, True, vel)
    dP = np.random.default_rng(5).standard_normal(sol.P.size) * 1e-3
    e = 1e-3
    fd = (bal.loads(sol.P + e * dP, theta) - bal.loads(sol.P - e * dP, theta)) / (2 * e)
    np.testing.assert_allclose(bal.pressure_weights(sol.P, theta) @ dP, fd, rtol=1e-6,
                               atol=1e-9 * np.abs(fd).max())
