"""Independent 1-D compressible Reynolds solution for the tests (scipy.integrate.solve_bvp).

Infinitely wide slider, continuum (Q = 1), dimensionless: X in [0, 1], P = p/p_a,
H(X) given. The mass flux J = Lambda P H - P H^3 dP/dX is constant, so the problem is the
first-order BVP (reference eq. 7.1 reduced to 1-D)::

    dP/dX = (Lambda P H - J) / (P H^3),  dJ/dX = 0,  P(0) = P(1) = 1.

Solved with solve_bvp to tolerance 1e-9 on a mesh clustered at the trailing edge (the
boundary layer of thickness ~1/Lambda). Not used by the library.
"""
import numpy as np
from scipy.integrate import quad, solve_bvp


def plane_slider_1d(bearing_number, h_inlet_ratio, tol=1e-9):
    """Load per unit width int (P - 1) dX and centre of pressure X_cp of the plane slider
    H(X) = a - (a - 1) X (H = 1 at the trailing edge, a = h_inlet_ratio)."""
    lam, a = float(bearing_number), float(h_inlet_ratio)
    lam_now = [lam]

    def H(X):
        return a - (a - 1.0) * X

    def rhs(X, y):
        P, J = y
        lam = lam_now[0]
        h = H(X)
        return np.vstack([(lam * P * h - J) / (P * h**3), np.zeros_like(P)])

    def bc(ya, yb):
        return np.array([ya[0] - 1.0, yb[0] - 1.0])

    # continuation in Lambda from 1 (each solution is the next initial guess)
    X = np.linspace(0.0, 1.0, 300)
    y = np.vstack([np.ones_like(X), np.full_like(X, (a + 1) / 2)])
    sol = None
    steps = np.unique(np.r_[np.geomspace(1.0, max(lam, 1.0), 1 + int(np.log10(max(lam, 1.0)) * 3)), lam])
    if lam < 1.0:   # continuation downward: the last solve must be at lam (np.unique sorts)
        steps = steps[::-1]
    for lam_k in steps:
        lam_now[0] = lam_k
        sol = solve_bvp(rhs, bc, X, y, tol=tol, max_nodes=500_000)
        if not sol.success:
            raise RuntimeError(f"reference BVP failed at Lambda={lam_k}: {sol.message}")
        X, y = sol.x, sol.y
    w, _ = quad(lambda x: sol.sol(x)[0] - 1.0, 0, 1, limit=500, points=[1 - 1 / lam] if lam > 1 else None)
    m, _ = quad(lambda x: x * (sol.sol(x)[0] - 1.0), 0, 1, limit=500, points=[1 - 1 / lam] if lam > 1 else None)
    return w, m / w, sol
