"""Operational shock of the head-disk interface on the nonlinear air bearing: a flexible disk
and a rigid arm, one-way coupled (simpler than the reference's model I of section 3.3.1,
whose head-actuator assembly is flexible: the suspension's inertia and bending are missing).

The slider (:class:`.slider_dynamics.SliderDynamics`, eqs. 5.20-5.22 on the transient
Reynolds equation) hangs from a rigid arm on the drive's base, which takes the shock
a(t) (the reference's sign: a positive shock moves the disk toward the slider, and pulls
the slider away from it: the film expands). The disk under the slider moves by d(t), the
change of the gap coordinates (h_lp, pitch, roll) it alone would cause. In gap coordinates
q (:mod:`.slider_dynamics`) the slider's equations become, with s = q_s + d - q the slider's
own motion toward the disk::

    M q'' + C q' + K (q - q_s) = Loads(q) - Loads_s + M (d'' + (a, 0, 0)) + K d + C d'

so the disk and the base enter as a generalized force, and the air bearing sees the true
gap q. One-way coupling: the disk's motion comes from a structural model that does not
feel the air bearing; the film's forces (~10 mN) are a fraction of a percent of the disk's
inertia load under a shock of hundreds of G (a 5 g disk at 400 G: ~20 N).

Disk motions: :func:`rigid_disk` (d = 0), :func:`lumped_disk_motion` (the
``disk_at_slider`` DOF of the lumped drive of :mod:`hdd_sim_ros.core.structure.lumped_model` under
the same shock; it has no slopes) and :func:`drive_disk_motion` (a finite-element drive
model of ``config/drives``: w and both slopes under the slider). Failure: the minimum clearance falls to
``failure_gap_m`` (default 0, the reference's criterion), or the slider touches the disk.
:func:`critical_shock` bisects the amplitude at which that first happens.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from hdd_sim_ros.core.validate import require_positive
from hdd_sim_ros.units import M_PER_NM, S_PER_MS

from hdd_sim_ros.core.airbearing.dynamics.slider_dynamics import SliderContact, SliderDynamics


@dataclass(frozen=True)
class DiskMotion:
    """Disk motion under the slider, sampled: t_s (N,), d, d_dot, d_ddot (N, 3): the changes
    of the attitude (fh m, pitch rad, roll rad) it alone causes, and their rates, linearly
    interpolated between samples."""

    t_s: np.ndarray
    d: np.ndarray
    d_dot: np.ndarray
    d_ddot: np.ndarray

    def at(self, t_s: float):
        """(d, d_dot, d_ddot) at time t_s (zero before the first sample, held after the last)."""
        if self.t_s.size == 0:
            z = np.zeros(3)
            return z, z, z
        return tuple(np.array([np.interp(t_s, self.t_s, x[:, k]) for k in range(3)])
                     for x in (self.d, self.d_dot, self.d_ddot))


def rigid_disk() -> DiskMotion:
    """A disk that does not move."""
    z = np.zeros((0, 3))
    return DiskMotion(np.zeros(0), z, z, z)


def _disk_motion(M, C, K, r, rows, shock, duration_s: float, dt_s: float) -> DiskMotion:
    """Newmark (average acceleration) response of ``M u'' + C u' + K u = -M r a(t)`` from rest,
    seen through ``rows`` ((3, n): the attitude changes the disk's motion causes)."""
    from hdd_sim_ros.core.integrate.newmark import NewmarkSolver
    from hdd_sim_ros.units import ns_to_s, s_to_ns
    solver = NewmarkSolver(M, C, K)
    Mr = np.asarray(M @ r, dtype=float).ravel()      # the shock load is -Mr a(t)
    dt_ns = s_to_ns(dt_s)
    n = int(math.ceil(duration_s / dt_s)) + 1
    state = solver.initial_state(np.zeros(solver.n), np.zeros(solver.n), -Mr * shock.acceleration_m_s2(0.0))
    t, d, v, a = np.zeros(n), np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3))
    a[0] = rows @ state.a
    for i in range(1, n):
        state = solver.step(state, dt_ns, -Mr * shock.acceleration_m_s2(ns_to_s(i * dt_ns)))
        t[i], d[i], v[i], a[i] = state.t_s, rows @ state.u, rows @ state.v, rows @ state.a
    return DiskMotion(t, d, v, a)


def lumped_disk_motion(shock, duration_s: float, dt_s: float = 1e-6) -> DiskMotion:
    """The lumped drive's ``disk_at_slider`` under ``shock``, its displacement toward +z (away
    from the head: the gap opens) as the fh change (the lumped disk has no slopes)."""
    from hdd_sim_ros.core.structure.lumped_model import build_lumped_model
    model = build_lumped_model()
    rows = np.zeros((3, len(model.dof_names)))
    rows[0, model.dof_names.index("disk_at_slider")] = 1.0
    return _disk_motion(model.M, model.C, model.K, model.r, rows, shock, duration_s, dt_s)


def drive_disk_motion(spec, shock, duration_s: float, dt_s: float = 1e-6, cache_dir=None) -> DiskMotion:
    """The disk under the slider of a drive model (``spec``: a
    :class:`hdd_sim_ros.core.coupled.drive_plant.DriveSpec`, e.g. model ``disk``) under
    ``shock``: its gap rows (w at the slider centre and the slopes along and across the
    slider, as (fh, pitch, roll) changes) applied to the Newmark response of the whole model
    with its own air-bearing stand-in if the config has one. Time-varying bearings (seeks)
    are refused."""
    from hdd_sim_ros.core.coupled.drive_plant import build_plant, default_cache_dir, resolve_spec
    plant = build_plant(resolve_spec(spec), default_cache_dir() if cache_dir is None else cache_dir)
    if plant.varying:
        raise ValueError("drive config ball_bearings.seek_rate_rad_s: a seeking actuator is not supported "
                         "as the op-shock disk motion; set it to 0")
    return _disk_motion(plant.M, plant.C, plant.K, plant.r, plant.gap_rows, shock, duration_s, dt_s)


@dataclass(frozen=True)
class OpShockResult:
    """t_s (N,), attitude (N, 3) of the gap (fh m, pitch rad, roll rad), min_gap_m (N,),
    steady min gap, the minimum and when, failed (clearance reached failure_gap_m or
    contact), message, steps, wall_time_s."""

    t_s: np.ndarray
    attitude: np.ndarray
    min_gap_m: np.ndarray
    steady_min_gap_m: float
    min_clearance_m: float
    min_clearance_time_s: float
    failed: bool
    message: str
    steps: int
    wall_time_s: float


def op_shock(dynamics: SliderDynamics, shock, disk: DiskMotion | None = None, *, duration_s: float,
             dt_s: float = 0.2e-6, failure_gap_m: float = 0.0, progress=None) -> OpShockResult:
    """Run the slider through ``shock`` (a :mod:`hdd_sim_ros.core.shock` pulse) over ``disk``.

    ``dynamics`` is used up (its state advances); build a fresh one per run, or
    :func:`critical_shock` does. ``dt_s``: 0.2 us resolves the air-bearing modes (~100-400
    kHz) with 12-50 steps per period. Stops at the first failure.
    """
    for name, value in (("duration_s", duration_s), ("dt_s", dt_s)):
        require_positive(f"op-shock {name}", value)
    disk = rigid_disk() if disk is None else disk
    t0 = time.perf_counter()
    M, K, C = dynamics.M, dynamics.K, dynamics.C
    steps = int(math.ceil(duration_s / dt_s))
    t = [0.0]
    att = [dynamics.attitude().copy()]
    gaps = [dynamics.min_gap_m()]
    failed, message = False, ""
    last = t0
    to_q = np.linalg.inv(dynamics.T)   # attitude changes -> gap coordinates (h_lp, pitch, roll)
    for n in range(1, steps + 1):
        tn = n * dt_s
        d, dv, da = (to_q @ x for x in disk.at(tn))
        force = M @ (da + np.array([shock.acceleration_m_s2(tn), 0.0, 0.0])) + K @ d + C @ dv
        try:
            dynamics.step(dt_s, force)
        except SliderContact:
            failed, message = True, f"t = {tn / S_PER_MS:.4f} ms: the slider touches the disk"
            break
        t.append(tn)
        att.append(dynamics.attitude().copy())
        gaps.append(dynamics.min_gap_m())
        if gaps[-1] <= failure_gap_m:
            failed, message = True, f"t = {tn / S_PER_MS:.4f} ms: minimum clearance {gaps[-1] / M_PER_NM:.3f} nm"
            break
        if progress is not None and time.perf_counter() - last > 2.0:
            last = time.perf_counter()
            progress(n, steps, tn, last - t0)
    gaps = np.array(gaps)
    k = int(np.argmin(gaps))
    return OpShockResult(np.array(t), np.array(att), gaps, float(gaps[0]), float(gaps[k]), float(t[k]),
                         failed, message, len(t) - 1, time.perf_counter() - t0)


def critical_shock(make_dynamics, make_shock, *, disk_for=None, duration_s: float, dt_s: float = 0.2e-6,
                   failure_gap_m: float = 0.0, low_g: float = 0.0, high_g: float = 2000.0,
                   tolerance_g: float = 10.0, progress=None):
    """Smallest amplitude (G, bisection to ``tolerance_g``) at which the slider fails.

    make_dynamics() -> a fresh :class:`.slider_dynamics.SliderDynamics` per run;
    make_shock(amplitude_g) -> the pulse; disk_for(shock) -> :class:`DiskMotion` (default
    rigid). Returns (critical_g or None if ``high_g`` does not fail, [(amplitude_g,
    min_clearance_m, failed), ...] of every run).
    """
    if not (0.0 <= low_g < high_g and tolerance_g > 0):
        raise ValueError(f"critical shock: need 0 <= low_g < high_g and tolerance_g > 0, got "
                         f"{low_g!r}, {high_g!r}, {tolerance_g!r}")
    runs = []

    def fails(amplitude_g):
        shock = make_shock(amplitude_g)
        disk = disk_for(shock) if disk_for is not None else None
        r = op_shock(make_dynamics(), shock, disk, duration_s=duration_s, dt_s=dt_s, failure_gap_m=failure_gap_m)
        runs.append((float(amplitude_g), r.min_clearance_m, r.failed))
        if progress is not None:
            progress(amplitude_g, r)
        return r.failed

    if not fails(high_g):
        return None, runs
    lo, hi = low_g, high_g
    while hi - lo > tolerance_g:
        mid = 0.5 * (lo + hi)
        if fails(mid):
            hi = mid
        else:
            lo = mid
    return hi, runs


__all__ = ["DiskMotion", "rigid_disk", "lumped_disk_motion", "drive_disk_motion", "OpShockResult", "op_shock", "critical_shock"]
