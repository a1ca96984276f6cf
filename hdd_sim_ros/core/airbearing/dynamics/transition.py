"""A slider flown across the zones of a zoned disk: data/servo transitions (reference 6.2,
Figs. 6.2-6.9).

The slider flies steadily over zone 0 (the zones where they are at t = 0,
:mod:`..bpm.zones`: zone 0 under the whole slider if it is at least as long), then
:class:`.slider_dynamics.SliderDynamics` advances it with the transient homogenized film
while the disk carries the zone boundaries under it, part of the slider on each zone
during a transition. Recorded every step: FH (the gap at the trailing-edge centre),
minimum clearance (to the island tops), pitch, roll and the share of the air-bearing
surface over each zone.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from hdd_sim_ros.core.validate import require_positive

from hdd_sim_ros.core.airbearing.dynamics.slider_dynamics import SliderDynamics


@dataclass(frozen=True)
class TransitionResult:
    """t_s (N,), attitude (N, 3) fh m, pitch rad, roll rad, min_gap_m (N,), zone_share
    (N, nzones) fraction of the CV sub-points on each zone, steps, wall_time_s, and the
    wall time per step of the dynamic part (step_s)."""

    t_s: np.ndarray
    attitude: np.ndarray
    min_gap_m: np.ndarray
    zone_share: np.ndarray
    steps: int
    wall_time_s: float
    step_s: float

    def peak_to_peak(self, after_s: float = 0.0) -> dict:
        """Peak-to-peak of (min_gap_m, fh_m, pitch_rad, roll_rad) over t >= ``after_s``."""
        sel = self.t_s >= after_s
        a = self.attitude[sel]
        return {"min_gap_m": float(np.ptp(self.min_gap_m[sel])), "fh_m": float(np.ptp(a[:, 0])),
                "pitch_rad": float(np.ptp(a[:, 1])), "roll_rad": float(np.ptp(a[:, 2]))}


def fly_transitions(geometry, conditions, *, grid=(65, 65), dt_s=0.5e-6, duration_s=1e-3, scheme="tvd",
                    body=None, forces=None, progress=None) -> TransitionResult:
    """Fly over ``conditions.disk_pattern`` (a :class:`..bpm.zones.ZonedDisk`) for
    ``duration_s`` in steps of ``dt_s`` (module docstring); ``progress``: callable(step,
    steps, t_s, wall_s) about every 2 s, or None."""
    require_positive("transition dt_s", dt_s)
    require_positive("transition duration_s", duration_s)
    disk = getattr(conditions, "disk_pattern", None)
    if not hasattr(disk, "zones"):
        raise ValueError("operating.disk_zones: a transition run needs a zoned disk (give disk_zones or --zones)")
    steps = int(round(duration_s / dt_s))
    if steps < 1:
        raise ValueError(f"transition: duration_s {duration_s!r} is shorter than one step of {dt_s!r} s")
    t0 = time.perf_counter()
    dyn = SliderDynamics(geometry, conditions, body, grid=grid, scheme=scheme, forces=forces)
    gap = dyn.setup.disk_pattern
    s = dyn.setup.sampling
    cx = geometry.length_m - s.cv_ax[None, None]
    cy = s.cv_ay[:, :, None, None] + 0.5 * geometry.width_m
    t = np.empty(steps + 1)
    att = np.empty((steps + 1, 3))
    mg = np.empty(steps + 1)
    share = np.empty((steps + 1, len(disk.zones)))
    t[0], att[0], mg[0], share[0] = 0.0, dyn.attitude(), dyn.min_gap_m(), gap.zone_fraction(cx, cy, 0.0)
    t_dyn = time.perf_counter()
    last = t_dyn
    for n in range(1, steps + 1):
        st = dyn.step(dt_s)
        t[n], att[n], mg[n] = st.t_s, dyn.attitude(), dyn.min_gap_m()
        share[n] = gap.zone_fraction(cx, cy, st.t_s)
        if progress is not None and time.perf_counter() - last > 2.0:
            last = time.perf_counter()
            progress(n, steps, st.t_s, last - t0)
    end = time.perf_counter()
    return TransitionResult(t, att, mg, share, steps, end - t0, (end - t_dyn) / steps)


__all__ = ["TransitionResult", "fly_transitions"]
