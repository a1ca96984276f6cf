"""The floored gap of the Reynolds solve at and past contact (issue 9, item 4).

Where the slider touches the disk (gap h <= 0) the Reynolds equation has no meaning and its
face integrals of ``H^-3`` diverge; the contact pressure of the asperities carries the load
there (:mod:`.interface_forces`). So that a run goes on past first contact, the film is
solved on the floored gap::

    h_f = max(h, h_floor)

wherever h falls below the floor (``GAP_FLOOR_M`` by default, one atomic layer: no
continuum or slip film is physical below it). The floor acts locally: the rest of the ABS
keeps its exact gap, so a slider touching with its trailing-edge corner still flies on
the rest of its pads.

The exact face integrals of :mod:`.face_integrals` stay exact with the floor: on a piece
whose gap is linear, ``H = A + B s``, the floored integral splits at the crossing
``H = phi`` (phi = h_floor / h_ref) into the closed form on the part above and
``l_below / phi^n`` below::

    int max(H, phi)^-n ds = l [s J_n(H_hi, max(H_lo, phi)) + (1 - s) phi^-n],
    s = (H_hi - phi) / (H_hi - H_lo) clipped to [0, 1],
    J_2(a, b) = 1/(a b),  J_3(a, b) = (1/a + 1/b) / (2 a b)     (mean of H^-n on [a, b])

It is continuous in the attitude with a continuous derivative (the integral of
``-n h^-n-1 dh/dtheta`` over the part above the floor), so a Newton iteration on the
attitude sees no jump when a piece starts touching. The CV-average gap of the storage
term is the mean of ``max(h, h_floor)`` over the CV sub-points, its derivative the mean
of ``[h > h_floor] dh/dtheta``.

Above the floor everywhere nothing changes: :class:`FlooredFaces` is consulted only
when :meth:`FlooredFaces.lowest_gap_m` is below the floor (one vector operation over
the piece ends and CV sub-points per trial).
"""
from __future__ import annotations

import dataclasses

import numpy as np

from hdd_sim_ros.core.airbearing.reynolds.face_coefficients import FaceCoefficients, face_coefficients, uses_exact_faces
from hdd_sim_ros.core.airbearing.reynolds.face_integrals import FaceQuadrature, build_face_quadrature

GAP_FLOOR_M = 0.25e-9
"""Default floor of the gap the Reynolds equation sees (m): about one atomic layer, an
order below the smallest clearance of a flying slider (~1 nm with thermal flying-height
control) and the asperity height scale (sigma ~ 0.3 nm)."""

__all__ = ["GAP_FLOOR_M", "FlooredQuadrature", "FlooredFaces", "floored_line_integrals"]


def _segment_mean(a, b, n):
    """Mean of H^-n over a linear segment from a to b (> 0), n = 2 or 3, and its partial
    derivatives with respect to a and b."""
    j2 = 1.0 / (a * b)
    if n == 2:
        return j2, -j2 / a, -j2 / b
    ia, ib = 1.0 / a, 1.0 / b
    j3 = 0.5 * j2 * (ia + ib)
    return j3, -0.5 * j2 * ia * (2.0 * ia + ib), -0.5 * j2 * ib * (ia + 2.0 * ib)


def _excess_over_floor(a, phi, n):
    """(phi - J_n(a, phi) + phi^-n) / (a - phi) >= 0 for a > phi, without cancellation:
    J_2(a, phi) - phi^-2 = -(a - phi) / (a phi^2), J_3(a, phi) - phi^-3 =
    -(a - phi)(phi + 2a) / (2 a^2 phi^3)."""
    if n == 2:
        return 1.0 / (a * phi * phi)
    return (phi + 2.0 * a) / (2.0 * a * a * phi**3)


def floored_line_integrals(ha, hb, length, phi, n):
    """int_0^l max(H, phi)^-n ds over pieces whose gap is linear from ``ha`` to ``hb``
    (module docstring), and its derivatives with respect to ``ha`` and ``hb``.

    ha, hb : (k,) dimensionless end gaps (any sign); length : (k,) piece lengths;
    phi : the dimensionless floor (> 0); n : 2 or 3. Returns (I, dI/dha, dI/dhb), (k,) each.

    On a piece crossing the floor (H_lo < phi < H_hi, d = H_hi - H_lo) with
    u = H_hi - phi, s = u/d and J_n(H_hi, phi) - phi^-n = -u g (g of
    :func:`_excess_over_floor`): I = l (phi^-n - s u g), dI/dH_lo = -l u^2 g / d^2,
    dI/dH_hi = l [-(phi - H_lo) u g / d^2 + s dJ_n/da] -- bounded and free of
    cancellation however close the two ends are.
    """
    swap = hb > ha
    hi = np.where(swap, hb, ha)
    lo = np.where(swap, ha, hb)
    above = lo >= phi                     # the whole piece above the floor
    below = hi <= phi                     # the whole piece on the floor
    mixed = ~above & ~below
    m = np.where(above, lo, phi)          # lower end of the part above the floor
    hs = np.where(below, phi, hi)         # (any positive value where nothing is above)
    d = np.where(mixed, hi - lo, 1.0)
    u = np.where(mixed, hi - phi, 0.0)
    s = np.where(above, 1.0, u / d)
    j, dj_hi, dj_m = _segment_mean(hs, m, n)
    g = _excess_over_floor(hs, phi, n)
    floor_n = phi ** (-n)
    value = length * np.where(above, j, floor_n - s * u * g)
    dd = d * d
    d_hi = length * np.where(above, dj_hi, np.where(mixed, -(phi - lo) * u * g / dd + s * dj_hi, 0.0))
    d_lo = length * np.where(above, dj_m, np.where(mixed, -u * u * g / dd, 0.0))
    return value, np.where(swap, d_lo, d_hi), np.where(swap, d_hi, d_lo)


@dataclasses.dataclass(frozen=True)
class FlooredQuadrature(FaceQuadrature):
    """A :class:`.face_integrals.FaceQuadrature` whose line integrals see the floored gap
    ``max(h, floor_m)`` (module docstring); identical to it where no piece end is below."""

    floor_m: float = GAP_FLOOR_M

    @classmethod
    def of(cls, quadrature: FaceQuadrature, floor_m: float) -> "FlooredQuadrature":
        """The same pieces and line pairs, floored at ``floor_m``."""
        return cls(**{f.name: getattr(quadrature, f.name) for f in dataclasses.fields(FaceQuadrature)},
                   floor_m=float(floor_m))

    def line_integrals(self, fh_m, pitch_rad, roll_rad, length_m, width_m, h_ref_m,
                       derivatives=False):
        """As :meth:`.face_integrals.FaceQuadrature.line_integrals`, floored."""
        c = fh_m + pitch_rad * length_m + 0.5 * roll_rad * width_m
        ha = (c - pitch_rad * self.xa - roll_rad * self.ya + self.ra) / h_ref_m
        hb = (c - pitch_rad * self.xb - roll_rad * self.yb + self.rb) / h_ref_m
        phi = self.floor_m / h_ref_m
        if not ha.size or min(ha.min(), hb.min()) >= phi:
            return super().line_integrals(fh_m, pitch_rad, roll_rad, length_m, width_m, h_ref_m, derivatives)
        ln = self.ln / length_m
        n = self.n_lines
        i3, a3, b3 = floored_line_integrals(ha, hb, ln, phi, 3)
        i2, a2, b2 = floored_line_integrals(ha, hb, ln, phi, 2)
        r3, r2 = np.bincount(self.line, i3, n), np.bincount(self.line, i2, n)
        e3, e2 = self._extrapolate(r3), self._extrapolate(r2)
        # as the base class: an end line whose extrapolation overshoots (a neighbour line
        # far thicker in H^-3, at a pad edge) keeps 1e-12 of its sum -- and here its
        # derivative follows the value it took
        c3, c2 = e3 < 1e-12 * r3, e2 < 1e-12 * r2
        I3 = np.where(c3, 1e-12 * r3, e3)
        I2 = np.where(c2, 1e-12 * r2, e2)
        if not derivatives:
            return I3, I2
        a3, b3, a2, b2 = (v / h_ref_m for v in (a3, b3, a2, b2))
        dI3, dI2 = np.empty((3, n)), np.empty((3, n))
        for k, (s3, s2) in enumerate(self._attitude_sums(a3, b3, a2, b2, length_m, width_m, n)):
            dI3[k] = np.where(c3, 1e-12 * s3, self._extrapolate(s3))
            dI2[k] = np.where(c2, 1e-12 * s2, self._extrapolate(s2))
        return I3, I2, dI3, dI2


def _quadratures(sampling):
    """The exact face quadratures of a sampling (x faces, y faces or None): its own, or
    built as :class:`.grid.GapSampling` builds them for a sampled-face grid."""
    g = sampling.grid
    if sampling.xq is not None:
        return sampling.xq, sampling.yq
    geometry = sampling.geometry
    ys, yn = g.cv_bounds_y()
    xw, xe = g.cv_bounds_x()
    mc = int(g.sub_across)
    exact = hasattr(geometry, "rails") or hasattr(geometry, "edges_x_m")
    ua = 0 if exact else int(g.sub_along)
    xq = build_face_quadrature(geometry, g.x_m[:-1], g.x_m[1:], ys, yn, along_x=True, m=mc, uniform_along=ua)
    yq = None if g.one_d else build_face_quadrature(geometry, g.y_m[:-1], g.y_m[1:], xw, xe,
                                                    along_x=False, m=mc, uniform_along=ua)
    return xq, yq


class FlooredFaces:
    """Face coefficients of one :class:`.equation.ReynoldsSetup` on the floored gap.

    setup : the problem (smooth disk: a bit-patterned disk is not supported here);
    floor_m : the floor (m, > 0). The face integrals are the exact ones of
    :mod:`.face_integrals`, floored, also for a grid whose faces are otherwise sampled
    (there the film changes by the sampling error when the floor first acts).
    """

    def __init__(self, setup, floor_m: float = GAP_FLOOR_M):
        if not floor_m > 0:
            raise ValueError(f"gap_floor_m: must be > 0, got {floor_m!r}")
        if setup.disk_pattern is not None or (setup.compressible and setup.scheme == "exponential"):
            raise ValueError("gap floor: not available on a bit-patterned disk or with the "
                             "'exponential' scheme (no exact floored face integrals there)")
        self.setup, self.floor_m = setup, float(floor_m)
        self.proxy = None    # the setup on floored exact face integrals, built on first use
        s = setup.sampling
        g = s.grid
        # every point whose gap the solve sees: the face pieces' ends (exact faces) or the
        # face samples (sampled faces), and the CV sub-points of the storage term
        if uses_exact_faces(s) and s.xq is not None:
            qs = [q for q in (s.xq, s.yq) if q is not None]
            ax = [np.r_[g.length_m - q.xa, g.length_m - q.xb] for q in qs]
            ay = [np.r_[q.ya - 0.5 * g.width_m, q.yb - 0.5 * g.width_m] for q in qs]
            r = [np.r_[q.ra, q.rb] for q in qs]
        else:
            ax, ay, r = [], [], []
            for rr, px, py in ((s.xf_r, s.xf_ax, s.xf_ay), (s.yf_r, s.yf_ax, s.yf_ay)):
                ax.append(np.broadcast_to(px[None, None], rr.shape).ravel())
                ay.append(np.broadcast_to(py[:, :, None, None], rr.shape).ravel())
                r.append(rr.ravel())
        ax.append(np.broadcast_to(s.cv_ax[None, None], s.cv_r.shape).ravel())
        ay.append(np.broadcast_to(s.cv_ay[:, :, None, None], s.cv_r.shape).ravel())
        r.append(s.cv_r.ravel())
        self._ax, self._ay, self._r = np.concatenate(ax), np.concatenate(ay), np.concatenate(r)
        # a point recessed deeper than the shallowest by more than the plane's span over
        # the slider (|pitch| L + |roll| W) can never be the lowest: sorted by recess, the
        # search runs over the shallow ones only (exact)
        order = np.argsort(self._r, kind="stable")
        self._ax, self._ay, self._r = self._ax[order], self._ay[order], self._r[order]
        self._ax_span = float(np.ptp(self._ax)) if self._ax.size else 0.0
        self._ay_span = float(np.ptp(self._ay)) if self._ay.size else 0.0

    def _build(self):
        s = self.setup.sampling
        xq, yq = _quadratures(s)
        self.xq = FlooredQuadrature.of(xq, self.floor_m)
        self.yq = None if yq is None else FlooredQuadrature.of(yq, self.floor_m)
        sampling = dataclasses.replace(s, grid=dataclasses.replace(s.grid, faces="exact"), xq=self.xq, yq=self.yq)
        self.proxy = dataclasses.replace(self.setup, sampling=sampling)

    def floored_setup(self):
        """The setup whose face integrals are the floored exact ones (built on first use)."""
        if self.proxy is None:
            self._build()
        return self.proxy

    def lowest_gap_m(self, theta) -> float:
        """The smallest gap (m) of the face pieces and CV sub-points at ``theta`` (the
        floor acts when it is below ``floor_m``)."""
        fh, pitch, roll = (float(v) for v in theta)
        span = abs(pitch) * self._ax_span + abs(roll) * self._ay_span
        k = int(np.searchsorted(self._r, self._r[0] + span * (1.0 + 1e-9) + 1e-15, side="right"))
        ax, ay, r = self._ax[:k], self._ay[:k], self._r[:k]
        return float(np.min(r + pitch * ax - roll * ay)) + fh

    def coefficients(self, theta) -> tuple[FaceCoefficients, np.ndarray]:
        """Face coefficients on the floored gap at ``theta`` (with their attitude
        derivatives) and d(H_cv)/d(fh, pitch, roll), (3, ny*nx), of the floored CV gap."""
        fh, pitch, roll = (float(v) for v in theta)
        c = face_coefficients(self.floored_setup(), fh, pitch, roll, derivatives=True)
        s = self.setup.sampling
        g = s.grid
        h = s.cv_gap_m(fh, pitch, roll)
        k = 1.0 / (g.sub_cell**2 * self.setup.h_ref_m)
        H_cv = np.einsum("iakb->ik", np.maximum(h, self.floor_m)) * k
        free = (h > self.floor_m).astype(float)
        dH = np.stack([np.einsum("iakb->ik", free),
                       np.einsum("iakb,kb->ik", free, s.cv_ax),
                       -np.einsum("iakb,ia->ik", free, s.cv_ay)]).reshape(3, -1) * k
        return dataclasses.replace(c, H_cv=H_cv), dH
