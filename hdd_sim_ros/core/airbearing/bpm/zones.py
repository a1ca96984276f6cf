"""Zoned disks: a circumferential sequence of patterned (or smooth) zones -- data and servo
sectors -- that the disk carries under the slider (reference section 6.2, Fig. 6.1).

A :class:`ZonedDisk` is a sequence of zones, each a :class:`.homogenization.BitPattern`
or None (smooth) with its angular wedge; the sequence repeats around the disk with the
period of its wedges' sum, which must not exceed 360 degrees (else the zones would
overlap); a sum that does not divide 360 leaves the join at 360 degrees unmodelled (a run
sees the periodic sequence). Zone k covers the disk's material angle

    s in [S_k, S_k + w_k)  (mod the period),  S_k = w_0 + ... + w_{k-1},

where s grows *against* the disk's rotation: a fixed point under the slider sees zone 0,
then 1, 2, ... as the disk turns. Where a point of the slider is at time t: its polar
angle psi about the disk centre, measured from the slider centre's radius in the disk's
direction of motion (the geometry of :mod:`..reynolds.disk_velocity`), gives

    s(x, y, t) = omega t - psi(x, y) + psi_max

with psi_max the largest psi over the slider (its trailing-edge corner): at t = 0 zone
0's leading boundary has just reached the trailing edge, so a zone 0 at least as long as
the slider covers all of it and a steady flight there starts the run on zone 0. Zone
boundaries are radial lines, so a boundary crosses the slider at an angle set by the
skew and by the slider's radial extent.

:class:`ZonedGap` is the disk's effective gap for the face coefficients
(:mod:`..reynolds.face_coefficients`): per sample point and time it answers the
homogenized a(h), t(h) (moving disk) of the zone the point is on, and the zone's
mean-gap shift for the storage term; each sample takes its zone whole (a boundary moves
in steps of one sample spacing, a few tenths of a microsecond at disk speed).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hdd_sim_ros.core.airbearing.bpm.homogenization import BitPattern, effective_gap

ZONE_PERIOD_TOLERANCE = 1e-9
"""The wedges may add up to 360 degrees times (1 + this) (rounding of degree inputs)."""


@dataclass(frozen=True)
class Zone:
    """One zone: ``wedge_rad`` (> 0) and ``pattern`` (a BitPattern, or None for smooth)."""

    wedge_rad: float
    pattern: BitPattern | None = None
    name: str = ""


@dataclass(frozen=True)
class ZonedDisk:
    """The zones and the slider frame they are seen from (module docstring).

    zones : sequence of :class:`Zone` (at least one), repeating around the disk
    length_m, width_m : slider length and width (m); radius_m : radius of the slider
    centre (m); skew_rad : skew (CML's sign); omega_rad_s : disk speed (rad/s)
    """

    zones: tuple
    length_m: float
    width_m: float
    radius_m: float
    skew_rad: float
    omega_rad_s: float

    def __post_init__(self):
        if not self.zones:
            raise ValueError("operating.disk_zones: give at least one zone")
        for k, z in enumerate(self.zones):
            if not (math.isfinite(z.wedge_rad) and z.wedge_rad > 0):
                raise ValueError(f"operating.disk_zones[{k}].wedge_deg: must be > 0 (a zone of zero width), "
                                 f"got {math.degrees(z.wedge_rad)!r}")
            if z.pattern is not None and not isinstance(z.pattern, BitPattern):
                raise ValueError(f"operating.disk_zones[{k}].pattern: need a BitPattern or None (smooth)")
        total = self.period_rad
        if total > 2 * math.pi * (1 + ZONE_PERIOD_TOLERANCE):
            raise ValueError(f"operating.disk_zones: the wedges add up to {math.degrees(total):g} deg, more than "
                             f"360: the zones would overlap")
        for name in ("length_m", "width_m", "radius_m", "omega_rad_s"):
            if not getattr(self, name) > 0:
                raise ValueError(f"zoned disk {name}: must be > 0, got {getattr(self, name)!r}")

    @property
    def period_rad(self) -> float:
        return float(sum(z.wedge_rad for z in self.zones))

    @property
    def starts_rad(self) -> np.ndarray:
        """(nzones,) S_k, the start of each zone within the period."""
        return np.r_[0.0, np.cumsum([z.wedge_rad for z in self.zones])[:-1]]

    @property
    def patterns(self) -> tuple:
        return tuple(z.pattern for z in self.zones)

    def polar_angle(self, x_m, y_m) -> np.ndarray:
        """psi (rad) of slider points (x, y) about the disk centre, from the slider centre's
        radius, positive in the disk's direction of motion (:mod:`..reynolds.disk_velocity`:
        x_hat = cos(skew) e_t + sin(skew) e_r, y_hat = -sin(skew) e_t + cos(skew) e_r)."""
        xi = np.asarray(x_m, float) - 0.5 * self.length_m
        eta = np.asarray(y_m, float) - 0.5 * self.width_m
        c, s = math.cos(self.skew_rad), math.sin(self.skew_rad)
        return np.arctan2(xi * c - eta * s, self.radius_m + xi * s + eta * c)

    @property
    def psi_max(self) -> float:
        """The largest psi over the slider (one of its corners)."""
        x = np.array([0.0, self.length_m, 0.0, self.length_m])
        y = np.array([0.0, 0.0, self.width_m, self.width_m])
        return float(np.max(self.polar_angle(x, y)))

    def zone_index(self, x_m, y_m, t_s) -> np.ndarray:
        """Index of the zone under slider points (x, y) at time ``t_s`` (0 if None)."""
        t = 0.0 if t_s is None else float(t_s)
        s = np.mod(self.omega_rad_s * t - self.polar_angle(x_m, y_m) + self.psi_max, self.period_rad)
        k = np.searchsorted(self.starts_rad, s, side="right") - 1
        return np.clip(k, 0, len(self.zones) - 1)

    def check_frame(self, length_m, width_m, radius_m, skew_rad, omega_rad_s) -> None:
        """ValueError naming the first quantity in which this disk's slider frame differs."""
        for name, v in (("length_m", length_m), ("width_m", width_m), ("radius_m", radius_m),
                        ("skew_rad", skew_rad), ("omega_rad_s", omega_rad_s)):
            if not math.isclose(getattr(self, name), v, rel_tol=1e-12, abs_tol=1e-15):
                raise ValueError(f"operating.disk_zones: built for {name} {getattr(self, name)!r}, the slider case "
                                 f"has {v!r}; rebuild the zoned disk with the case's conditions")


class ZonedGap:
    """Effective gap of a :class:`ZonedDisk` (module docstring): ``coefficients(h, x, y,
    t)`` -> (a, t, da/dh, dt/dh) and ``mean_shift(x, y, t)`` per point."""

    position_dependent = True

    def __init__(self, disk: ZonedDisk):
        self.disk = disk
        self.gaps = [None if p is None else effective_gap(p) for p in disk.patterns]
        self.shifts = np.array([0.0 if g is None else g.mean_shift_m for g in self.gaps])

    def coefficients(self, h_m, x_m, y_m, t_s):
        """(a, t, da/dh, dt/dh) at gaps ``h_m`` of the points (x_m, y_m) (broadcastable to
        h_m's shape) at time ``t_s``: each point its zone's (smooth: h^3, h, 3 h^2, 1)."""
        h = np.asarray(h_m, float)
        k = np.broadcast_to(self.disk.zone_index(x_m, y_m, t_s), h.shape)
        a, t = h * h * h, h.copy()
        da, dt = 3.0 * h * h, np.ones_like(h)
        for i, g in enumerate(self.gaps):
            if g is None:
                continue
            on = k == i
            if not on.any():
                continue
            a[on], t[on], da[on], dt[on] = g(h[on])
        return a, t, da, dt

    def mean_shift(self, x_m, y_m, t_s):
        """The mean-gap shift (m) of the zone under each point at ``t_s``."""
        return self.shifts[self.disk.zone_index(x_m, y_m, t_s)]

    def zone_fraction(self, x_m, y_m, t_s) -> np.ndarray:
        """(nzones,) fraction of the points on each zone at ``t_s``."""
        k = np.ravel(self.disk.zone_index(x_m, y_m, t_s))
        return np.bincount(k, minlength=len(self.gaps)) / max(k.size, 1)


__all__ = ["Zone", "ZonedDisk", "ZonedGap", "ZONE_PERIOD_TOLERANCE"]
