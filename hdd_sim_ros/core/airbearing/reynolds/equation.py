"""Generalized Reynolds equation with slip: control-volume discretisation and Newton solve.

Equation (reference eq. 2.24 / 7.1), dimensionless with P = p/p_a, H = h/h_ref,
X = x/L, Y = y/L, Lambda_x,y = 6 mu (U, V) L / (p_a h_ref^2) (local, U and V vary over
the slider), sigma = 12 mu omega L^2 / (p_a h_ref^2)::

    d/dX (Q P H^3 dP/dX - Lambda_x P H) + d/dY (Q P H^3 dP/dY - Lambda_y P H)
        = sigma d(PH)/dT

with ``Q = q(D)`` the flow factor of :mod:`.flow_factor`, D = sqrt(pi)/2 P h/lambda_a.

Discretisation (reference 7.2.1, Patankar 1980 ch. 5): integrating over the CV of node P
gives ``J_e - J_w + J_n - J_s = -(storage)`` with face fluxes ``J = (Lambda P H - Q P H^3
dP/dn) * face length``. On a face between nodes a and b the mass flux is written in
Patankar's power-law form for the variable P convected with strength F::

    J = (D A(|F/D|) + max(F, 0)) P_a - (D A(|F/D|) + max(-F, 0)) P_b,
    A(s) = max(0, (1 - 0.1 s)^5)

where the face coefficients come from the gap *integrated* along the node-to-node
segment (strips of :class:`.grid.GapSampling`), not from the gap at one point::

    G = < 1 / int H^-3 dX >_strips * face length      (series conductance)
    F = Lambda_face < int H^-2 dX / int H^-3 dX >_strips * face length
    D = q(P_bar, H_e) P_bar G,  H_e = (G dX / face length)^(1/3), P_bar = (P_a + P_b)/2

In the incompressible limit (``compressible=False``: J = F + G (P_a - P_b)) these are the
exact fluxes of the 1-D Reynolds equation for any H(x) in the segment, so a rail edge or
etch step anywhere inside a cell is represented without shifting the load.
``ReynoldsSetup(scheme="exponential")`` replaces the power-law face flux by the
exponentially fitted flux of :func:`exponential_flux` (exact 1-D flux for a frozen Q P and
the piecewise-constant strip gap; upwinds the product P H, not P, at high Peclet number).
Default stays ``"power_law"``: on the femto the exponential flux alone did not make the
grid sequence monotone (bench/air_bearing.py notes), and the 2-D taper-flat test's
observed order drops from ~1.8 to ~1.4 although every grid is more accurate.
``ReynoldsSetup(scheme="tvd")``: central diffusion plus a limited second-order upwind
convection flux (:func:`tvd_face_value`)::

    J = D (P_a - P_b) + F P_f,  D = q(P_bar, H_e) P_bar G,
    P_f = P_up + sigma l/2  (van Albada-limited slope from the upwind side)

The power law drops the diffusion once |F/D| > 10 and upwinds P: a first-order error
over the whole pad (on the femto the cell Peclet number is ~300 at 129 x 129), which
made FH converge at order ~0.7 (10.68, 10.58, 10.53, 10.50 nm on 85k x 70k grids,
k = 1..4). With "tvd" the same grids give 9.97, 10.28, 10.34, 10.36, 10.37 (k = 1..5):
order ~2 on k = 1..4, then the first-order part of the limiter at the rail edges shows;
the graded family of :func:`.grid.graded_coords` removes it (bench/air_bearing.py). Its
Jacobian has the 9-point stencil (the node upstream of each face), ~2-3x the LU fill of
the 5-point one; the y faces keep the 5-point coupling when |V| is small
(:data:`WIDE_Y_RATIO`). Default stays "power_law" (other callers' numbers); the
attitude solver exposes ``scheme=``.
``ReynoldsSetup(scheme="fromm")``: the same flux with the mean slope sigma = (s1 + s2)/2
unlimited (Fromm 1968, the kappa = 0 upwind-biased scheme; linear in P, so no limiter
kinks in Newton). The limiter clips the slope at every pressure maximum along the flow, a
first-order error there (a TVD scheme is at most first order at smooth extrema, Osher and
Chakravarthy 1984): on the local mesh's uniform cells at a fixed attitude it leaves the
grid-aligned femto's load 3.6 / 1.4 / 0.5 % low on 128 / 256 / 512 cells per side, where
"fromm" is within 0.2 % from 128 on (test_fixed_attitude_convergence.py). On designs with
oblique edges that limiter error had been cancelling the cut cells' first-order positive
one (README, "How much of the local mesh's -0.18 %"), so "fromm" alone flies those higher;
not yet a preset.
Ambient pressure (P = 1) on all four edges (on the two x ends when ny = 1).

Solver: Newton's method with the exact Jacobian of these fluxes (the power-law weight
and the flow factor are differentiated, including dQ/dP), assembled vectorized into a
precomputed CSC pattern, solved with ``scipy.sparse.linalg.splu``; damping keeps P > 0
and a backtracking line search on the residual norm makes it robust from P = 1.
Choice of Newton + sparse LU over FAS multigrid (reference 7.2.2), measured on the bench
femto slider (bench/air_bearing.py, shared 2-core machine, timings noisy): a cold solve
from P = 1 takes 6-8 Newton steps, a warm start from a neighbouring attitude 2-4. The LU
with minimum-degree ordering of A^T + A and diagonal pivots costs ~0.03-0.1 s on
129 x 129 and ~0.3 s on 257 x 257 (COLAMD with partial pivoting: 2-3x more fill and
time). FAS multigrid was not implemented (no time to measure it); the LU has the extra
benefit that one factorisation gives the attitude sensitivities dP/d(fh, pitch, roll) by
back-substitution, with the exact dR/d(fh, pitch, roll) of
:func:`residual_theta_derivative`, and serves the chord steps of the coupled
attitude-pressure Newton of :mod:`.attitude`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from hdd_sim_ros.core.airbearing.reynolds.face_coefficients import FaceCoefficients, Strips, face_coefficients  # noqa: F401
from hdd_sim_ros.core.airbearing.reynolds.flow_factor import flow_factor
from hdd_sim_ros.core.airbearing.reynolds.grid import GapSampling

SQRT_PI = math.sqrt(math.pi)
SCHEMES = ("exponential", "power_law", "tvd", "fromm")
UPWIND_BIASED = ("tvd", "fromm")
"""Schemes with the second-order upwind-biased convection of :func:`tvd_face_value` (the
node upstream of each face in the stencil): "tvd" van Albada-limited, "fromm" unlimited."""
WIDE_Y_RATIO = 0.1
"""Scheme "tvd": the y faces get the limited second-order convection only if max|V| >
WIDE_Y_RATIO max|U| (else first-order upwind in y: an O(h |V|/|U|) error, and 3x less
LU fill)."""


@dataclass(frozen=True)
class ReynoldsSetup:
    """Everything of a Reynolds problem that does not change with the attitude.

    sampling : recess sampled on the grid (:func:`.grid.sample_gap`)
    u_xface_m_s : (ny, nx-1) disk velocity U at the x-face centres (x_{i+1/2}, y_j)
    v_yface_m_s : (ny-1, nx) disk velocity V at the y-face centres (x_i, y_{j+1/2})
    ambient_pa, mean_free_path_m, viscosity_pa_s : air (SI)
    slip : flow-factor model name; h_ref_m : reference gap for the scaling (m)
    compressible : False gives the incompressible equation (tests, constant density)
    disk_pattern : None (smooth disk) or a :class:`.bpm.EffectiveGap` (bit-patterned media:
        the homogenized H^3 and Couette gap replace h^3 and h; the faces are then sampled)
    """

    sampling: GapSampling
    u_xface_m_s: np.ndarray
    v_yface_m_s: np.ndarray
    ambient_pa: float
    mean_free_path_m: float
    viscosity_pa_s: float
    slip: str = "fukui_kaneko"
    h_ref_m: float = 10e-9
    compressible: bool = True
    pattern: "_Pattern" = field(default=None, repr=False)
    scheme: str = "power_law"
    _lengths: tuple = field(default=None, repr=False, compare=False)
    disk_pattern: object = field(default=None, repr=False)

    def __post_init__(self):
        g = self.sampling.grid
        if self.u_xface_m_s.shape != (g.ny, g.nx - 1):
            raise ValueError(f"u_xface_m_s: shape {self.u_xface_m_s.shape}, need {(g.ny, g.nx - 1)}")
        if self.v_yface_m_s.shape != (max(g.ny - 1, 0), g.nx):
            raise ValueError(f"v_yface_m_s: shape {self.v_yface_m_s.shape}, need {(g.ny - 1, g.nx)}")
        if not self.h_ref_m > 0:
            raise ValueError(f"h_ref_m: must be > 0, got {self.h_ref_m!r}")
        flow_factor(self.slip)  # validates the name
        if self.scheme not in SCHEMES:
            raise ValueError(f"scheme: {self.scheme!r} unknown; valid: {', '.join(SCHEMES)}")
        wide = self.scheme in UPWIND_BIASED
        # the upstream-node entries only where the disk moves along the faces (V = 0
        # without skew: y faces keep the 5-point coupling, no extra LU fill)
        vmax = np.abs(self.v_yface_m_s).max(initial=0.0)
        wide_y = wide and bool(vmax > WIDE_Y_RATIO * np.abs(self.u_xface_m_s).max(initial=0.0))
        if self.pattern is None or self.pattern.wide != wide or self.pattern.wide_y != wide_y:
            object.__setattr__(self, "pattern", _Pattern(g.nx, g.ny, wide=wide, wide_y=wide_y))
        if wide:
            object.__setattr__(self, "_lengths", _face_lengths(self.pattern, g))

    @property
    def lambda_scale(self) -> float:
        """6 mu L / (p_a h_ref^2) (s/m): bearing number per unit velocity."""
        L = self.sampling.grid.length_m
        return 6.0 * self.viscosity_pa_s * L / (self.ambient_pa * self.h_ref_m**2)


class _Pattern:
    """Index pattern of residual and Jacobian, built once per grid: the 5-point stencil,
    or (``wide``, scheme "tvd") the 9-point one whose face fluxes also depend on the node
    upstream of each face end: ``aa`` before a, ``bb`` after b (the end itself at the
    domain edge, and on y faces unless ``wide_y``)."""

    def __init__(self, nx, ny, wide=False, wide_y=True):
        self.nx, self.ny, self.n, self.wide = nx, ny, nx * ny, bool(wide)
        self.wide_y = bool(wide and wide_y)
        k = np.arange(self.n).reshape(ny, nx)
        self.xa, self.xb = k[:, :-1].ravel(), k[:, 1:].ravel()
        self.ya, self.yb = k[:-1, :].ravel(), k[1:, :].ravel()
        bnd = np.zeros((ny, nx), bool)
        bnd[:, [0, -1]] = True
        if ny > 1:
            bnd[[0, -1], :] = True
        self.boundary = bnd.ravel()
        self.interior = ~self.boundary
        a = np.r_[self.xa, self.ya]
        b = np.r_[self.xb, self.yb]
        self.a, self.b = a, b    # face end nodes, in face order (x faces, then y faces)
        # per face 4 entries: (a,a) +dJa, (a,b) +dJb, (b,a) -dJa, (b,b) -dJb; then diagonal
        rows, cols = [a, a, b, b], [a, b, a, b]
        offs = np.array([-nx, -1, 0, 1, nx])
        if self.wide:
            # then (a,aa) +dJaa, (a,bb) +dJbb, (b,aa) -dJaa, (b,bb) -dJbb
            xaa = np.where(self.xa % nx > 0, self.xa - 1, self.xa)
            xbb = np.where(self.xb % nx < nx - 1, self.xb + 1, self.xb)
            if self.wide_y:
                yaa = np.where(self.ya >= nx, self.ya - nx, self.ya)
                ybb = np.where(self.yb < self.n - nx, self.yb + nx, self.yb)
            else:   # no upstream node in y (first-order upwind there: only for V = 0)
                yaa, ybb = self.ya, self.yb
            self.aa, self.bb = np.r_[xaa, yaa], np.r_[xbb, ybb]
            rows += [a, a, b, b]
            cols += [self.aa, self.bb, self.aa, self.bb]
            offs = np.array([-2 * nx, -nx, -2, -1, 0, 1, 2, nx, 2 * nx])
        nfe = len(rows) * a.size
        rows = np.concatenate(rows + [k.ravel()])
        cols = np.concatenate(cols + [k.ravel()])
        keep = self.interior[rows] | (np.arange(rows.size) >= nfe)
        self.keep = keep
        rows, cols = rows[keep], cols[keep]
        # dedupe in O(n): key = len(offs) col + rank of the row offset (offs sorted), which
        # sorts like (col, row)
        no = offs.size
        rank = np.searchsorted(offs, rows - cols)
        key = no * cols.astype(np.int64) + rank
        used = np.zeros(no * self.n, bool)
        used[key] = True
        ukey = np.flatnonzero(used)
        slot = np.cumsum(used) - 1
        self.inverse = slot[key]
        ucols = ukey // no
        self.indices = (ucols + offs[ukey % no]).astype(np.int32)
        self.indptr = np.searchsorted(ucols, np.arange(self.n + 1)).astype(np.int32)
        read_only(self.indices, self.indptr)
        self.nnz = ukey.size
        self.ordering = FillOrdering()

    def csc(self, data_full):
        """The Jacobian of the raw entries; it shares the pattern's (read-only) index arrays."""
        data = np.bincount(self.inverse, weights=data_full[self.keep], minlength=self.nnz)
        return sp.csc_matrix((data, self.indices, self.indptr), shape=(self.n, self.n))


def read_only(*arrays):
    """Make a pattern's index arrays read-only: every Jacobian of the pattern shares them, so
    an in-place sparse operation on one (``eliminate_zeros``) raises instead of silently
    changing the structure of all later ones."""
    for a in arrays:
        a.setflags(write=False)


def _phi(z):
    """(1 - exp(-z)) / z, stable for z -> 0 (any sign)."""
    small = np.abs(z) < 1e-8
    zs = np.where(small, 1.0, z)
    return np.where(small, 1.0 - 0.5 * z, -np.expm1(-zs) / zs)


def exponential_flux(strips: "Strips", k):
    """Face flux J = alpha P_a - beta P_b of the exponentially fitted scheme.

    On each strip the 1-D flux J = Lambda H P - k H^3 dP/dX is constant; with k = Q P_bar
    frozen over the segment and H constant on each sub-interval, the ODE integrates
    exactly (Scharfetter-Gummel / Allen-Southwell form generalised to a piecewise-constant
    gap)::

        z_m = Lambda dX_m / (k H_m^2),  A_m = z_1 + ... + z_m,
        I = sum_m exp(-A_{m-1}) (1 - exp(-z_m))/z_m * dX_m / (k H_m^3),
        J = (P_a - P_b exp(-A)) / I

    (scaled by exp(min(0, A)) so no exponent is positive). It tends to the series
    conductance (Lambda -> 0) and to the exact inviscid flux Lambda H P_a (Lambda -> inf),
    uniformly in the cell Peclet number, for steps anywhere in the segment.

    k : (nf,) Q * P_bar. Returns alpha, beta : (nf,) already times the face length.
    """
    kk = k[:, None, None]
    z = strips.lam_d * strips.inv_h2 / kk
    A = np.cumsum(z, axis=2)
    At = A[..., -1]
    c = np.minimum(0.0, At)
    w = np.exp(c[..., None] - (A - z)) * _phi(z) * strips.d_h3
    inv_I = kk[..., 0] / np.sum(w, axis=2)
    alpha = np.sum(np.exp(c) * inv_I, axis=1) * strips.width
    beta = np.sum(np.exp(c - At) * inv_I, axis=1) * strips.width
    return alpha, beta


def _face_lengths(pat: "_Pattern", grid):
    """Dimensionless node distances per face (X = x/L): (l_ab, l_a, l_b) = |b - a|,
    |a - aa|, |bb - b| (0 where the upstream node does not exist), for scheme "tvd"."""
    L = grid.length_m
    X = np.broadcast_to(grid.x_m[None, :] / L, (grid.ny, grid.nx)).ravel()
    Y = np.broadcast_to(grid.y_m[:, None] / L, (grid.ny, grid.nx)).ravel()
    nfx = pat.xa.size
    pos = [X, Y]

    def d(u, v):
        return np.r_[pos[0][v[:nfx]] - pos[0][u[:nfx]], pos[1][v[nfx:]] - pos[1][u[nfx:]]]

    return d(pat.a, pat.b), d(pat.aa, pat.a), d(pat.b, pat.bb)


TVD_EPS = 1e-10
"""Regularisation of the van Albada limiter (slopes are O(1..1e4) per unit X)."""


def tvd_face_value(setup, F, P, derivatives=True):
    """Upwind-biased face value P_f of the "tvd" convection flux F P_f, and its
    derivatives with respect to (P_up, P_down, P_far).

    Linear reconstruction from the upwind node with the van Albada-limited slope
    (van Albada, van Leer & Roberts 1982; Versteeg & Malalasekera 2007 ch. 5)::

        s1 = (P_up - P_far)/l1,  s2 = (P_down - P_up)/l2,
        sigma = max(s1 s2, 0) (s1 + s2) / (s1^2 + s2^2 + eps),  P_f = P_up + sigma l2/2

    (up/down/far = a/b/aa if F >= 0, b/a/bb otherwise; sigma = 0 without a far node):
    second order where P is smooth, first-order upwind at a pressure step (s1 s2 <= 0 or
    very different slopes), no new extrema. ``setup._lengths`` is (l2, l_a, l_b), or with
    (d_a, d_b) the distances from a and b to the face when it is not midway (the local
    mesh's sub-faces and edge faces): then P_f = P_up + sigma d_up. Scheme "fromm": sigma =
    (s1 + s2)/2 unlimited (module docstring).
    """
    pat = setup.pattern
    l2, la, lb = setup._lengths[:3]
    pos = F >= 0
    up = np.where(pos, pat.a, pat.b)
    down = np.where(pos, pat.b, pat.a)
    far = np.where(pos, pat.aa, pat.bb)
    l1 = np.where(pos, la, lb)
    has = l1 > 0
    l1s = np.where(has, l1, 1.0)
    Pu = P[up]
    s1 = np.where(has, (Pu - P[far]) / l1s, 0.0)
    s2 = (P[down] - Pu) / l2
    half = 0.5 * l2 if len(setup._lengths) == 3 else np.where(pos, setup._lengths[3], setup._lengths[4])
    if setup.scheme == "fromm":   # the mean slope, unlimited (linear in P)
        Pf = Pu + half * np.where(has, 0.5 * (s1 + s2), 0.0)
        if not derivatives:
            return Pf, None
        ds1 = ds2 = np.where(has, 0.5, 0.0)
    else:
        u = s1 * s2
        w = 1.0 / (s1 * s1 + s2 * s2 + TVD_EPS)
        act = u > 0
        sig = np.where(act, u * (s1 + s2) * w, 0.0)
        Pf = Pu + half * sig
        if not derivatives:
            return Pf, None
        ds1 = np.where(act, (s2 * s2 + 2.0 * u - 2.0 * s1 * sig) * w, 0.0)
        ds2 = np.where(act, (s1 * s1 + 2.0 * u - 2.0 * s2 * sig) * w, 0.0)
    d_far = -half * ds1 / l1s
    d_down = (half / l2) * ds2
    d_up = 1.0 - d_far - d_down
    return Pf, (pos, d_up, d_down, d_far)


def residual_theta_derivative(setup: ReynoldsSetup, coeffs: FaceCoefficients, P):
    """dR/d(fh, pitch, roll) at fixed P, (n, 3) (per m, per rad, per rad), exact.

    Needs ``coeffs`` from ``face_coefficients(..., derivatives=True)``; returns None for
    the exponential scheme (no analytic form: difference the residual instead). Chain
    rule through the power-law flux of :func:`residual_and_jacobian`::

        dJ = (P_a - P_b) [(A - s A') dD + A' sgn(F) dF] + ([F > 0] P_a + [F < 0] P_b) dF,
        dD = q P_bar dG + P_bar^2 G q'(D) dkd
    """
    if coeffs.dtheta is None or coeffs.strips is not None:
        return None
    local = getattr(setup, "local", None)
    if local is not None:   # the local mesh (:mod:`.local_assembly`)
        return local.theta_derivative(coeffs, P)
    pat = setup.pattern
    dF, dG, dkd = coeffs.dtheta
    Pa, Pb = P[pat.a], P[pat.b]
    F, G = coeffs.F, coeffs.G
    if setup.compressible and setup.scheme in UPWIND_BIASED:
        Pm = 0.5 * (Pa + Pb)
        q, dq = flow_factor(setup.slip)(coeffs.kd * Pm)
        Pf, _d = tvd_face_value(setup, F, P, derivatives=False)
        dD = (q * Pm) * dG + (Pm * Pm * G * dq) * dkd
        dJ = (Pa - Pb) * dD + Pf * dF
    elif setup.compressible:
        Pm = 0.5 * (Pa + Pb)
        q, dq = flow_factor(setup.slip)(coeffs.kd * Pm)
        Dc = q * Pm * G
        s = np.abs(F) / Dc
        A, dA = power_law(s)
        dD = (q * Pm) * dG + (Pm * Pm * G * dq) * dkd
        dJ = (Pa - Pb) * ((A - s * dA) * dD + (dA * np.sign(F)) * dF) \
            + (np.where(F > 0, Pa, 0.0) + np.where(F < 0, Pb, 0.0)) * dF
    else:
        dJ = dF + dG * (Pa - Pb)
    out = np.empty((pat.n, 3))
    for k in range(3):
        out[:, k] = np.bincount(pat.a, dJ[k], pat.n) - np.bincount(pat.b, dJ[k], pat.n)
    out[pat.boundary] = 0.0
    return out


def power_law(s):
    """Patankar's power-law weight A(s) = max(0, (1 - 0.1 s)^5) and dA/ds, s >= 0."""
    t = np.maximum(0.0, 1.0 - 0.1 * s)
    t4 = t**4
    return t4 * t, -0.5 * t4


@dataclass(frozen=True)
class Storage:
    """Linear storage (squeeze) term added to the residual: ``a * P - b`` at each node
    (:func:`squeeze_storage`). The steady problem has no storage (``None``)."""

    a: np.ndarray
    b: np.ndarray


def squeeze_storage(setup: ReynoldsSetup, H_cv_new, PH_old, dt_s, omega_rad_s, c0: float = 1.0):
    """Storage of a backward-difference step of ``sigma d(PH)/dT`` (T = omega t), reference
    eq. 2.24, over CVs of dimensionless area A_cv::

        sigma A_cv [c0 (PH)^{n+1} - PH_old] / dT:   a = sigma A_cv c0 H^{n+1} / dT,
                                                     b = sigma A_cv PH_old / dT

    H_cv_new : (ny, nx) or (n,) CV-average dimensionless gap at t_{n+1}
    PH_old : (n,) the history part, H^n P^n for implicit Euler (c0 = 1), c1 (PH)^n -
        c2 (PH)^{n-1} for BDF2 (:func:`.transient.bdf2_coefficients`)
    dt_s : step (s); omega_rad_s : the time scale (the disk speed)
    """
    g = setup.sampling.grid
    L = g.length_m
    sigma = 12.0 * setup.viscosity_pa_s * omega_rad_s * L**2 / (setup.ambient_pa * setup.h_ref_m**2)
    k = sigma * (g.cv_area_m2() / L**2).ravel() / (omega_rad_s * dt_s)
    return Storage(k * c0 * np.ravel(H_cv_new), k * np.ravel(PH_old))


def residual_and_jacobian(setup: ReynoldsSetup, coeffs: FaceCoefficients, P,
                          storage: Storage | None = None, jacobian: bool = True):
    """Residual R(P) (n,) of the discrete equation and, if asked, its exact Jacobian (CSC).

    P : (ny*nx,) pressure ratio, row-major (j, i); boundary rows are ``P - 1``.
    A setup with a ``local`` discretisation (:class:`.local_assembly.LocalSetup`) answers
    itself (the same face fluxes on its extended node set).
    """
    local = getattr(setup, "local", None)
    if local is not None:
        return local.residual_and_jacobian(coeffs, P, storage, jacobian)
    pat = setup.pattern
    a_idx, b_idx = pat.a, pat.b
    Pa, Pb = P[a_idx], P[b_idx]
    F, G = coeffs.F, coeffs.G
    if setup.compressible and coeffs.strips is not None:
        Pm = 0.5 * (Pa + Pb)
        q, dq = flow_factor(setup.slip)(coeffs.kd * Pm)
        k = q * Pm
        al, be = exponential_flux(coeffs.strips, k)
        J = al * Pa - be * Pb
        if jacobian:
            eps = 1e-6
            al2, be2 = exponential_flux(coeffs.strips, k * (1.0 + eps))
            dk = (q + Pm * dq * coeffs.kd) / (eps * k)   # dk/dPm / (eps k)
            cross = 0.5 * ((al2 - al) * Pa - (be2 - be) * Pb) * dk
            dJa = al + cross
            dJb = -be + cross
        else:
            dJa = dJb = None
    elif setup.compressible and setup.scheme in UPWIND_BIASED:
        # central diffusion D (P_a - P_b) + upwind-biased convection F P_f (tvd: limited)
        Pm = 0.5 * (Pa + Pb)
        q, dq = flow_factor(setup.slip)(coeffs.kd * Pm)
        Dc = q * Pm * G
        Pf, dpf = tvd_face_value(setup, F, P, derivatives=jacobian)
        J = Dc * (Pa - Pb) + F * Pf
        if jacobian:
            pos, d_up, d_down, d_far = dpf
            cross = 0.5 * (Pa - Pb) * G * (q + Pm * dq * coeffs.kd)
            dJa = Dc + cross + F * np.where(pos, d_up, d_down)
            dJb = -Dc + cross + F * np.where(pos, d_down, d_up)
            dJaa = np.where(pos, F * d_far, 0.0)
            dJbb = np.where(pos, 0.0, F * d_far)
    elif setup.compressible:
        Pm = 0.5 * (Pa + Pb)
        q, dq = flow_factor(setup.slip)(coeffs.kd * Pm)
        Dc = q * Pm * G
        dDc = G * (q + Pm * dq * coeffs.kd)
        s = np.abs(F) / Dc
        A, dA = power_law(s)
        E = Dc * A
        Fp, Fm = np.maximum(F, 0.0), np.maximum(-F, 0.0)
        J = E * (Pa - Pb) + Fp * Pa - Fm * Pb
        dE = (A - s * dA) * dDc
        cross = 0.5 * (Pa - Pb) * dE
        dJa = E + Fp + cross
        dJb = -E - Fm + cross
    else:
        J = F + G * (Pa - Pb)
        dJa, dJb = G, -G
    R = np.bincount(a_idx, J, pat.n) - np.bincount(b_idx, J, pat.n)
    diag = np.zeros(pat.n)
    if storage is not None:
        R += storage.a * P - storage.b
        diag += storage.a
    R[pat.boundary] = P[pat.boundary] - 1.0
    diag[pat.boundary] = 1.0
    if not jacobian:
        return R, None
    if pat.wide:
        if not (setup.compressible and setup.scheme in UPWIND_BIASED):
            dJaa = dJbb = np.zeros_like(dJa)
        data = np.r_[dJa, dJb, -dJa, -dJb, dJaa, dJbb, -dJaa, -dJbb, diag]
    else:
        data = np.r_[dJa, dJb, -dJa, -dJb, diag]
    return R, pat.csc(data)


class FillOrdering:
    """The fill-reducing ordering of one Jacobian sparsity pattern, kept from its first
    minimum-degree LU (:func:`factor_solve`) so that later LUs of the pattern skip the
    ordering: they factor the symmetrically permuted matrix in its natural order, with the
    same fill (femto, local mesh 257 / 1, 27k unknowns: 105 instead of 131 ms per LU).
    A pattern object holds one (``pattern.ordering``); a matrix of another structure is
    factored afresh and its ordering kept instead."""

    def __init__(self):
        self._kept = None   # (indptr, indices, q): the pattern, and the LU is of A[q][:, q]

    def order(self, Jm):
        """q of ``Jm``'s pattern, or None if it is not the kept one."""
        if self._kept is None:
            return None
        indptr, indices, q = self._kept   # (each Jacobian holds views, never the same arrays)
        return q if np.array_equal(Jm.indptr, indptr) and np.array_equal(Jm.indices, indices) else None

    def keep(self, Jm, perm_c):
        """Keep the column permutation of a SuperLU factorization of ``Jm``."""
        self._kept = (Jm.indptr, Jm.indices, np.argsort(perm_c))


class _PermutedLU:
    """An LU of A[q][:, q] solving with A (``solve`` of a SuperLU object, 1-D or 2-D)."""

    def __init__(self, lu, q):
        self._lu, self._q = lu, q

    def solve(self, b):
        b = np.asarray(b)
        x = np.empty_like(b, dtype=float)
        x[self._q] = self._lu.solve(np.ascontiguousarray(b[self._q]))
        return x


DIAGONAL_PIVOTS = dict(diag_pivot_thresh=0.0, options=dict(SymmetricMode=True))
"""``splu`` options of :func:`factor_solve`'s fast path: pivots on the diagonal."""


def factor_solve(Jm, R, permc_spec, ordering: FillOrdering | None = None):
    """LU of the Jacobian and the Newton update.

    Fast path: minimum-degree ordering of A^T + A with diagonal pivots (the power-law
    Jacobian is diagonally dominant; 2-3x less fill than COLAMD on these grids), the
    ordering taken from ``ordering`` when it holds this pattern's (and kept there
    otherwise); falls back to COLAMD with partial pivoting if the update is not finite."""
    if permc_spec == "MMD_AT_PLUS_A":
        q = None if ordering is None else ordering.order(Jm)
        if q is not None:
            try:
                lu = _PermutedLU(spla.splu(Jm[q][:, q].tocsc(), permc_spec="NATURAL", **DIAGONAL_PIVOTS), q)
                dP = -lu.solve(R)
                if np.all(np.isfinite(dP)):
                    return lu, dP
            except RuntimeError:
                pass
        try:
            lu = spla.splu(Jm, permc_spec=permc_spec, **DIAGONAL_PIVOTS)
            dP = -lu.solve(R)
            if np.all(np.isfinite(dP)):
                if ordering is not None:
                    ordering.keep(Jm, lu.perm_c)
                return lu, dP
        except RuntimeError:
            pass
        permc_spec = "COLAMD"
    try:
        lu = spla.splu(Jm, permc_spec=permc_spec)
    except RuntimeError as exc:   # callers treat ValueError as "attitude not admissible"
        raise ValueError(f"Reynolds Jacobian singular ({exc}): degenerate gap or attitude") from None
    return lu, -lu.solve(R)


def _norm(v):
    return float(np.sqrt(np.einsum("i,i", v, v)))


@dataclass(frozen=True)
class ReynoldsSolution:
    """Converged (or not) pressure field. P : (ny*nx,) p/p_a; lu : last LU (for sensitivities)."""

    P: np.ndarray
    iterations: int
    converged: bool
    max_update: float
    residual_norm: float
    lu: object = field(default=None, repr=False)


LIMITER_STALL = 1e-4
"""A Newton solve whose updates stall below this max|dP| (the limiter of scheme "tvd"
switching between iterates: its van Albada slope has a kink where two slopes change sign)
is good to that level; callers may accept it, and say so (the transient film, the steady
attitude Newtons). Above it a non-converged solve is a failure."""
STALL_ITERATIONS = 4
"""Damped Newton steps in a row below LIMITER_STALL after which :func:`solve_reynolds`
stops (not converged, ``max_update`` below LIMITER_STALL) instead of running to max_iter:
Newton in its quadratic range takes full steps."""


def settled(sol) -> bool:
    """A solution converged, or stalled by the limiter below :data:`LIMITER_STALL`."""
    return bool(sol.converged or (np.isfinite(sol.max_update) and sol.max_update < LIMITER_STALL))


def solve_reynolds(setup: ReynoldsSetup, coeffs: FaceCoefficients, P0=None, *,
                   tol: float = 1e-9, max_iter: int = 60, storage: Storage | None = None,
                   permc_spec: str = "MMD_AT_PLUS_A") -> ReynoldsSolution:
    """Newton's method with line search from P0 (default ambient P = 1).

    Converged when the largest Newton update max|dP| < tol (P is O(1)). Returns the LU of
    the Jacobian at the last iterate (``lu.solve`` gives sensitivities).
    """
    n = setup.pattern.n
    P = np.ones(n) if P0 is None else np.array(P0, float).ravel().copy()
    if P.size != n:
        raise ValueError(f"P0: size {P.size}, need {n} (= nx*ny)")
    P[setup.pattern.boundary] = 1.0
    R, Jm = residual_and_jacobian(setup, coeffs, P, storage)
    rn = _norm(R)
    lu, du = None, np.inf
    stalled = 0
    for it in range(1, max_iter + 1):
        lu, dP = factor_solve(Jm, R, permc_spec, getattr(setup.pattern, "ordering", None))
        du = float(np.max(np.abs(dP)))
        # keep P > 0: at most a 80 % drop of any node per step
        neg = dP < -0.8 * P
        alpha = 1.0 if not np.any(neg) else float(np.min(-0.8 * P[neg] / dP[neg]))
        for _ in range(12):
            Pn = P + alpha * dP
            Rn, _j = residual_and_jacobian(setup, coeffs, Pn, storage, jacobian=False)
            rnn = _norm(Rn)
            if rnn <= (1.0 - 1e-4 * alpha) * rn or rnn < 1e-13 or du * alpha < tol:
                break
            alpha *= 0.5
        P = Pn
        if alpha * du < tol and alpha == 1.0 or du < tol:
            R, Jm = residual_and_jacobian(setup, coeffs, P, storage)
            return ReynoldsSolution(P, it, True, du, _norm(R), lu)
        R, Jm = residual_and_jacobian(setup, coeffs, P, storage)
        rn = _norm(R)
        stalled = stalled + 1 if (alpha < 1.0 and du < LIMITER_STALL) else 0
        if stalled >= STALL_ITERATIONS:   # the limiter's kink: more iterations only creep
            return ReynoldsSolution(P, it, False, du, float(rn), lu)
    return ReynoldsSolution(P, max_iter, False, du, float(rn), lu)


__all__ = ["ReynoldsSetup", "FaceCoefficients", "FillOrdering", "Storage", "ReynoldsSolution",
           "face_coefficients", "residual_and_jacobian", "residual_theta_derivative",
           "solve_reynolds", "squeeze_storage", "tvd_face_value", "SCHEMES", "UPWIND_BIASED", "LIMITER_STALL", "settled",
           "power_law"]
