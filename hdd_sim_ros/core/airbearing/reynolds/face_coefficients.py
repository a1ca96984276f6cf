"""Face coefficients of the control-volume Reynolds equation from the gap (:mod:`.reynolds`).

For every face between nodes a and b (:mod:`.reynolds` docstring)::

    G = < 1 / int H^-3 dX >_across * face length                 (series conductance)
    F = Lambda_face < int H^-2 dX / int H^-3 dX >_across * face length
    kd = sqrt(pi)/2 h_ref/lambda_a * H_e,  H_e = (G dX / face length)^(1/3)

Two ways to form the strip integrals, chosen by ``Grid.faces`` (:func:`.grid.make_grid`,
``faces=``):

* ``"exact"`` -- :meth:`.grid.GapSampling.face_integrals` (:mod:`.face_integrals`): the
  polygon-edge crossings of each strip, closed-form integrals of ``(A + B s)^-n`` along and
  of the interpolated ``1/I3`` across; no staircase error, so a rail edge moving inside a
  cell moves the load smoothly (test/test_face_integrals.py). The attitude derivatives
  (``derivatives=True``) are exact too: forward-mode differentiation of the same closed
  forms (:meth:`.face_integrals.FaceQuadrature.integrals`).
* ``"sampled"`` -- ``sub_along`` x ``sub_across`` sub-point samples of the recess per
  face (:class:`.grid.GapSampling` arrays), for duck-typed geometries that only offer
  ``recess_m``.
* ``"auto"`` (default) -- exact when the geometry has ``rails`` (a
  :class:`.geometry.SliderGeometry`), sampled otherwise.

The CV-average gap ``H_cv`` (storage terms) and the strips of the exponentially fitted
flux always come from the sub-point samples.

A bit-patterned disk (``setup.disk_pattern``, :mod:`..bpm`) replaces h^3 and h in the strip
sums by the homogenized a(h) and t(h) of the samples (the rail edges stay exact through
:func:`_ratio_corrected`) and the storage gap by the cell-mean gap h + shift (H-bar of
reference eq. 5.12). A zoned disk (:class:`..bpm.zones.ZonedGap`, ``position_dependent``)
answers per sample point and time: ``t_s`` says where its zones are under the slider.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hdd_sim_ros.core.airbearing.reynolds.grid import FACE_METHODS  # noqa: F401  (the valid Grid.faces)

SQRT_PI = math.sqrt(math.pi)
TOUCHING = "attitude: the gap is <= 0 somewhere (slider touches the disk); raise fh or reduce pitch/roll"


def uses_exact_faces(sampling) -> bool:
    """True if ``face_coefficients`` takes the exact path for this sampling."""
    mode = getattr(sampling.grid, "faces", "auto")
    if mode == "exact":
        return True
    if mode == "sampled":
        return False
    return hasattr(sampling.geometry, "rails")


@dataclass(frozen=True)
class FaceCoefficients:
    """Attitude-dependent face coefficients (dimensionless), flattened in _Pattern order.

    F : (nf,) convective strength, G : (nf,) conductance, kd : (nf,) D per unit P
    (D = kd * P_bar), H_cv : (ny, nx) CV-average dimensionless gap (for storage terms).
    dtheta : None, or (dF, dG, dkd), each (3, nf): their derivatives with respect to
    (fh, pitch, roll) (per m, per rad, per rad), from ``face_coefficients(...,
    derivatives=True)``.
    """

    F: np.ndarray
    G: np.ndarray
    kd: np.ndarray
    H_cv: np.ndarray
    strips: "Strips" = None
    dtheta: tuple = None


@dataclass(frozen=True)
class Strips:
    """Gap along every face strip, for the exponentially fitted flux.

    h : (nf, mc, ma) dimensionless gap on the ma sub-intervals of the mc strips of each face
    inv_h3 : h**-3; lam_d : (nf, 1, 1) Lambda_face * sub-interval length (dimensionless)
    d_h3 : (nf, mc, ma) sub-interval length * h**-3; width : (nf,) strip width (face length / mc)
    """

    inv_h2: np.ndarray
    d_h3: np.ndarray
    lam_d: np.ndarray
    width: np.ndarray


def face_coefficients(setup, fh_m, pitch_rad, roll_rad, *,
                      derivatives: bool = False, t_s: float | None = None) -> FaceCoefficients:
    """Face coefficients for the attitude (fh_m, pitch_rad, roll_rad); gap must be > 0.

    ``derivatives=True`` adds their exact derivatives with respect to the attitude
    (``dtheta``; the gap is linear in it: dh = dfh + (L - x) dpitch - (y - W/2) droll),
    for :func:`.reynolds.residual_theta_derivative`. ``setup`` : a
    :class:`.reynolds.ReynoldsSetup`; the strip integrals exact or sampled as
    ``setup.sampling.grid.faces`` says (module docstring). ``t_s``: the time (s) for a
    disk pattern that moves zones under the slider (None: its layout at t = 0; ignored
    otherwise). The last result is kept on ``setup`` (the coupled Newton asks for the same
    attitude with and without derivatives); treat the returned arrays as read-only.
    """
    timed = getattr(setup.disk_pattern, "position_dependent", False)
    t_key = (0.0 if t_s is None else float(t_s)) if timed else None
    key = (float(fh_m), float(pitch_rad), float(roll_rad), t_key)
    last = getattr(setup, "_fc_last", None)
    if last is not None and last[0] == key and (last[1].dtheta is not None or not derivatives):
        return last[1]
    local = getattr(setup, "local", None)
    if local is not None:   # the local mesh's faces (:mod:`.local_assembly`)
        out = local.coefficients(fh_m, pitch_rad, roll_rad, derivatives=derivatives)
    else:
        out = _face_coefficients(setup, fh_m, pitch_rad, roll_rad, derivatives=derivatives, t_s=t_key)
    object.__setattr__(setup, "_fc_last", (key, out))
    return out


def smooth_mean_gaps(setup, fh_m, pitch_rad, roll_rad, derivatives: bool = False):
    """The faces' convective gaps hc = <int H^-2 dX / int H^-3 dX>_across of the slider over
    a smooth disk (dimensionless, x faces (ny, nx-1), y faces (ny-1, nx)), exact or sampled
    as :func:`face_coefficients` forms them; with ``derivatives`` also their (3, ...)
    d/d(fh, pitch, roll). What the ABS shear's Poiseuille part needs
    (:meth:`..steady.balance.ForceBalance.shear_force`): on a node-to-node segment the
    pressure-driven flux is constant, so int h dp/ds ds = (p_b - p_a) h_ref hc."""
    s = setup.sampling
    if uses_exact_faces(s):
        out = s.face_integrals(fh_m, pitch_rad, roll_rad, setup.h_ref_m, derivatives=derivatives)
    else:
        g, L = s.grid, s.grid.length_m
        out = _sampled_sums(setup, fh_m, pitch_rad, roll_rad, np.diff(g.x_m) / L, np.diff(g.y_m) / L, derivatives)
    return (out[1], out[3], out[5], out[7]) if derivatives else (out[1], out[3])


def _face_coefficients(setup, fh_m, pitch_rad, roll_rad, *,
                      derivatives: bool = False, t_s: float | None = None) -> FaceCoefficients:
    """:func:`face_coefficients` without its one-entry cache."""
    s = setup.sampling
    g = s.grid
    L, href = g.length_m, setup.h_ref_m
    ys, yn = g.cv_bounds_y()
    xw, xe = g.cv_bounds_x()
    dY_cv = (yn - ys) / L
    dX_cv = (xe - xw) / L
    lam = setup.lambda_scale
    kq = 0.5 * SQRT_PI * href / setup.mean_free_path_m
    exponential = setup.compressible and setup.scheme == "exponential"
    dX = np.diff(g.x_m) / L
    dY = np.diff(g.y_m) / L
    args = (setup, fh_m, pitch_rad, roll_rad, dX, dY, derivatives)
    if setup.disk_pattern is not None:
        out = _patterned_sums(*args, t_s=t_s)
        if uses_exact_faces(s):   # rail edges as exact as on a smooth disk
            out = _ratio_corrected(s.face_integrals(fh_m, pitch_rad, roll_rad, href, derivatives=derivatives),
                                   out, _sampled_sums(*args))
    elif uses_exact_faces(s):
        out = s.face_integrals(fh_m, pitch_rad, roll_rad, href, derivatives=derivatives)
    else:
        out = _sampled_sums(*args)
    if derivatives:
        g3x, hcx, g3y, hcy, dg3x, dhcx, dg3y, dhcy = out
    else:
        g3x, hcx, g3y, hcy = out
    hex_ = np.cbrt(g3x * dX[None, :])
    hey = np.cbrt(g3y * dY[:, None])
    F = np.r_[(lam * setup.u_xface_m_s * hcx * dY_cv[:, None]).ravel(),
              (lam * setup.v_yface_m_s * hcy * dX_cv[None, :]).ravel()]
    G = np.r_[(g3x * dY_cv[:, None]).ravel(), (g3y * dX_cv[None, :]).ravel()]
    kd = kq * np.r_[hex_.ravel(), hey.ravel()]
    Hcv = np.einsum("iakb->ik", s.cv_gap_m(fh_m, pitch_rad, roll_rad)) / (g.sub_cell**2 * href)
    if setup.disk_pattern is not None:   # the storage gap is the cell mean, H-bar of eq. 5.12
        Hcv = Hcv + _cv_mean_shift(setup, t_s) / href
    strips = None
    if exponential:
        ma, mc = g.sub_along, g.sub_across
        Hx = s.xface_gap_m(fh_m, pitch_rad, roll_rad) / href
        Hy = s.yface_gap_m(fh_m, pitch_rad, roll_rad) / href
        hx = Hx.transpose(0, 2, 1, 3).reshape(-1, mc, ma)
        hy = Hy.transpose(0, 2, 3, 1).reshape(-1, mc, ma)
        h = np.concatenate([hx, hy])
        dlen = np.r_[np.broadcast_to(dX[None, :], (g.ny, g.nx - 1)).ravel(),
                     np.broadcast_to(dY[:, None], (max(g.ny - 1, 0), g.nx)).ravel()] / ma
        lamf = np.r_[(lam * setup.u_xface_m_s).ravel(), (lam * setup.v_yface_m_s).ravel()]
        width = np.r_[np.broadcast_to(dY_cv[:, None], (g.ny, g.nx - 1)).ravel(),
                      np.broadcast_to(dX_cv[None, :], (max(g.ny - 1, 0), g.nx)).ravel()] / mc
        inv_h2 = 1.0 / (h * h)
        strips = Strips(inv_h2, dlen[:, None, None] * inv_h2 / h, (lamf * dlen)[:, None, None], width)
    dtheta = None
    if derivatives:
        ux = (lam * setup.u_xface_m_s * dY_cv[:, None])[None]
        vy = (lam * setup.v_yface_m_s * dX_cv[None, :])[None]
        dF = np.concatenate([(ux * dhcx).reshape(3, -1), (vy * dhcy).reshape(3, -1)], axis=1)
        dG = np.concatenate([(dg3x * dY_cv[None, :, None]).reshape(3, -1),
                             (dg3y * dX_cv[None, None, :]).reshape(3, -1)], axis=1)
        rel = np.concatenate([(dg3x / g3x[None]).reshape(3, -1),
                              (dg3y / g3y[None]).reshape(3, -1)], axis=1)
        dtheta = (dF, dG, (kd / 3.0)[None] * rel)
    return FaceCoefficients(F, G, kd, Hcv, strips, dtheta)




def _strip_integrals(H, along, across, dlen):
    """Per face: series conductance <1/int H^-3> and convective gap <int H^-2 / int H^-3>."""
    h2 = 1.0 / (H * H)
    I3 = np.mean(h2 / H, axis=along) * dlen
    I2 = np.mean(h2, axis=along) * dlen
    return np.mean(1.0 / I3, axis=across), np.mean(I2 / I3, axis=across)


def _inverse_gap(r, ax, ay, fh_m, pitch_rad, roll_rad, href):
    """1/H on a 4-D sample layout of :class:`.grid.GapSampling` (``r`` the recess, ``ax``,
    ``ay`` its plane factors), and min H; one buffer, no temporaries of the full size."""
    buf = r * (1.0 / href)
    if buf.size == 0:
        return buf, np.inf
    buf += ((fh_m - roll_rad * ay) / href)[:, :, None, None]
    buf += ((pitch_rad / href) * ax)[None, None]
    hmin = float(buf.min())
    np.reciprocal(buf, out=buf)
    return buf, hmin


def _strip_sums(inv_h, along, across, dlen):
    """:func:`_strip_integrals` from 1/H, with einsum sums
    (``along``/``across`` the subscripts of the two averages): 2-3x faster than np.mean
    over the short sub-point axes."""
    if inv_h.size == 0:
        shape = np.einsum(across, np.einsum(along, inv_h)).shape
        return np.zeros(shape), np.zeros(shape)
    ma = inv_h.shape[3] if along == "ijkl->ijk" else inv_h.shape[1]
    mc = inv_h.shape[1] if along == "ijkl->ijk" else inv_h.shape[3]
    h2 = inv_h * inv_h
    I2 = np.einsum(along, h2) * (dlen / ma)
    h3 = np.multiply(h2, inv_h, out=h2)
    I3 = np.einsum(along, h3) * (dlen / ma)
    inv = np.reciprocal(I3, out=I3)
    I2 *= inv
    return np.einsum(across, inv) / mc, np.einsum(across, I2) / mc


def _sampled_sums(setup, fh_m, pitch_rad, roll_rad, dX, dY, derivatives):
    """Strip sums (g3x, hcx, g3y, hcy[, dg3x, dhcx, dg3y, dhcy]) of the smooth disk from the
    sub-point samples of the recess."""
    s, href = setup.sampling, setup.h_ref_m
    # x faces: strips (ny, mc, nx-1, ma), along axis 3, across axis 1
    ix, hmin_x = _inverse_gap(s.xf_r, s.xf_ax, s.xf_ay, fh_m, pitch_rad, roll_rad, href)
    # y faces: strips (ny-1, ma, nx, mc), along axis 1, across axis 3
    iy, hmin_y = _inverse_gap(s.yf_r, s.yf_ax, s.yf_ay, fh_m, pitch_rad, roll_rad, href)
    if hmin_x <= 0 or hmin_y <= 0:
        raise ValueError(TOUCHING)
    if derivatives:
        g3x, hcx, dg3x, dhcx = _strip_sums_d(ix, True, s.xf_ax, s.xf_ay, dX[None, None, :], href)
        g3y, hcy, dg3y, dhcy = _strip_sums_d(iy, False, s.yf_ax, s.yf_ay, dY[:, None, None], href)
        return g3x, hcx, g3y, hcy, dg3x, dhcx, dg3y, dhcy
    g3x, hcx = _strip_sums(ix, "ijkl->ijk", "ijk->ik", dX[None, None, :])
    g3y, hcy = _strip_sums(iy, "ijkl->ikl", "ikl->ik", dY[:, None, None])
    return g3x, hcx, g3y, hcy


def _ratio_corrected(exact, patterned, smooth):
    """Exact smooth strip sums times the sampled patterned / sampled smooth ratio (and the
    product rule for the derivatives): the pattern's effect from the samples, the rail edges'
    from the exact integrals; a vanishing pattern gives the exact smooth sums."""
    values = [e * (p / q) for e, p, q in zip(exact[:4], patterned[:4], smooth[:4])]
    if len(exact) == 4:
        return tuple(values)
    derivs = [de * (p / q)[None] + e[None] * (dp * q[None] - p[None] * dq) / (q * q)[None]
              for e, p, q, de, dp, dq in zip(exact[:4], patterned[:4], smooth[:4], exact[4:], patterned[4:], smooth[4:])]
    return (*values, *derivs)


def _plane_weighted(qk, Qk, x_faces, ax, ay, c):
    """sum q w dX over each strip for the gap derivatives w = 1, ax, -ay (fh, pitch, roll),
    stacked (3, ...); ``Qk`` is the w = 1 sum. On x faces ax varies along the strips and ay
    across, on y faces the reverse."""
    if x_faces:
        return np.stack([Qk, np.einsum("ijkl,kl->ijk", qk, ax) * c, -ay[:, :, None] * Qk])
    return np.stack([Qk, ax[None] * Qk, -np.einsum("ijkl,ij->ikl", qk, ay) * c])


def _sample_points(setup, ax, ay):
    """(x_m, y_m) of a sample layout from its plane factors ax = L - x, ay = y - W/2
    (broadcast as :meth:`.grid.GapSampling.plane` does)."""
    g = setup.sampling.grid
    return g.length_m - ax[None, None], ay[:, :, None, None] + 0.5 * g.width_m


def _cv_mean_shift(setup, t_s):
    """(ny, nx) CV average of the pattern's mean-gap shift (m): a constant for a uniform
    pattern, the zones' shifts over the CV sub-points for a zoned disk at ``t_s``."""
    pat, s = setup.disk_pattern, setup.sampling
    if not pat.position_dependent:
        return pat.mean_shift_m
    x, y = _sample_points(setup, s.cv_ax, s.cv_ay)
    shift = np.broadcast_to(pat.mean_shift(x, y, t_s), s.cv_r.shape)
    return np.einsum("iakb->ik", shift) / s.grid.sub_cell**2


def _patterned_sums(setup, fh_m, pitch_rad, roll_rad, dX, dY, derivatives, t_s=None):
    """Strip sums of a bit-patterned disk (:mod:`.bpm`), sampled faces: the homogenized
    a(h) stands for h^3 and t(h) for h, so per strip I3 = sum h_ref^3/a dX and I2 = sum
    h_ref^2 t/a dX; g3 = <1/I3>, hc = <I2/I3>. Returns (g3x, hcx, g3y, hcy[, dg3x, dhcx,
    dg3y, dhcy]) as :func:`_sampled_sums`. A zoned disk is asked per sample point at ``t_s``."""
    s, href = setup.sampling, setup.h_ref_m
    pat = setup.disk_pattern
    out = []
    for x_faces, r, ax, ay, dlen in ((True, s.xf_r, s.xf_ax, s.xf_ay, dX[None, None, :]),
                                     (False, s.yf_r, s.yf_ax, s.yf_ay, dY[:, None, None])):
        along, across, m_a, m_c = _strip_axes(x_faces)
        if r.size == 0:
            out.append(_no_faces(r, along, across))
            continue
        h = s.plane(ax, ay, fh_m, pitch_rad, roll_rad) + r
        if h.min() <= 0:
            raise ValueError(TOUCHING)
        if pat.position_dependent:
            a, t, da, dt = pat.coefficients(h, *_sample_points(setup, ax, ay), t_s)
        else:
            a, t, da, dt = pat(h)
        c = dlen / r.shape[m_a]
        u, v = href**3 / a, href**2 * t / a
        I3, I2 = np.einsum(along, u) * c, np.einsum(along, v) * c
        dI2 = dI3 = None
        if derivatives:
            du = -u * da / a                     # d(u)/dh, per m: the plane factors carry dh/dtheta
            dv = href**2 * (dt * a - t * da) / (a * a)
            dI3 = _plane_weighted(du, np.einsum(along, du) * c, x_faces, ax, ay, c)
            dI2 = _plane_weighted(dv, np.einsum(along, dv) * c, x_faces, ax, ay, c)
        out.append(_face_averages(I2, I3, dI2, dI3, across, r.shape[m_c]))
    (g3x, hcx, dg3x, dhcx), (g3y, hcy, dg3y, dhcy) = out
    if not derivatives:
        return g3x, hcx, g3y, hcy
    return g3x, hcx, g3y, hcy, dg3x, dhcx, dg3y, dhcy


def _strip_axes(x_faces):
    """(along, across, along axis, across axis) of a face family's 4-D sample layout: x
    faces (ny, mc, nx-1, ma), y faces (ny-1, ma, nx, mc); the einsum subscripts sum along the
    strips, then average across them (with a leading derivative axis)."""
    return ("ijkl->ijk", "nijk->nik", 3, 1) if x_faces else ("ijkl->ikl", "nikl->nik", 1, 3)


def _no_faces(samples, along, across):
    """(g3, hc, dg3, dhc) of an empty face family (the y faces of a 1-D grid)."""
    shape = np.einsum(across, np.einsum(along, samples)[None]).shape
    return np.zeros(shape[1:]), np.zeros(shape[1:]), np.zeros(shape), np.zeros(shape)


def _face_averages(I2, I3, dI2, dI3, across, mc):
    """g3 = <1/I3> and hc = <I2/I3> across each face (``mc`` strips) from the strip sums, and
    with their attitude derivatives dI2, dI3 (3, ...) also dg3 = < -dI3 / I3^2 > and
    dhc = < dI2 / I3 - I2 dI3 / I3^2 > (None without)."""
    inv = 1.0 / I3
    g3 = np.einsum(across, inv[None])[0] / mc
    hc = np.einsum(across, (I2 * inv)[None])[0] / mc
    if dI3 is None:
        return g3, hc, None, None
    inv2 = (inv * inv)[None]
    dg3 = -np.einsum(across, dI3 * inv2) / mc
    dhc = np.einsum(across, dI2 * inv[None] - I2[None] * dI3 * inv2) / mc
    return g3, hc, dg3, dhc


def _strip_sums_d(inv_h, x_faces, ax, ay, dlen, href):
    """:func:`_strip_sums` and the derivatives of g3 and hc with respect to (fh, pitch,
    roll), each (3, ...). The gap derivative is w/h_ref with w = 1, ax, -ay (the plane
    factors of :class:`.grid.GapSampling`); on x faces ax varies along the strips and ay
    across, on y faces the reverse::

        dI2 = -2/h_ref sum H^-3 w dX,  dI3 = -3/h_ref sum H^-4 w dX,
        dg3 = < -dI3 / I3^2 >,  dhc = < dI2 / I3 - I2 dI3 / I3^2 >
    """
    along, across, m_a, m_c = _strip_axes(x_faces)
    ma, mc = inv_h.shape[m_a], inv_h.shape[m_c]
    if inv_h.size == 0:
        return _no_faces(inv_h, along, across)
    c = dlen / ma
    h2 = inv_h * inv_h
    I2 = np.einsum(along, h2) * c
    h3 = np.multiply(h2, inv_h, out=h2)
    I3 = np.einsum(along, h3) * c
    dI2 = (-2.0 / href) * _plane_weighted(h3, I3, x_faces, ax, ay, c)
    h4 = np.multiply(h3, inv_h, out=h3)
    dI3 = (-3.0 / href) * _plane_weighted(h4, np.einsum(along, h4) * c, x_faces, ax, ay, c)
    return _face_averages(I2, I3, dI2, dI3, across, mc)


__all__ = ["FaceCoefficients", "face_coefficients", "uses_exact_faces", "FACE_METHODS"]
