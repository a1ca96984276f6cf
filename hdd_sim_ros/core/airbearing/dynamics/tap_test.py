"""Tap test of a flying slider: the air-bearing modes, as reference section 6.3 finds them.

The slider flies at its steady attitude (:class:`.slider_dynamics.SliderDynamics`); a short
half-sine pulse of force and moments taps it; the free response that follows is recorded
and :func:`.modal_id.identify_modes` extracts the air-bearing modes (natural frequency,
damping ratio, shape). The pulse acts on all three coordinates with unequal weights so
that every mode is excited; its size (``tap_fraction`` of the preload, and of the preload
times L/10 and W/10 for the moments) keeps the response linear (gap changes of a few
hundredths of the flying height).

Each mode is labelled by what moves most at the air-bearing surface: ``pitch`` (the gap
change pitch * L along the slider), ``roll`` (roll * W across it) or ``vertical`` (the gap
change at the centre); ``nodal_x_m`` is where the pitch part of the mode leaves the gap
unchanged on the slider's centre line (the reference's nodal lines: near the trailing edge
for the first pitch mode, near the leading edge for the second), None off the slider.

With three modes sought (an order-6 model of the three coordinates) the identified poles
and shapes also give the system's stiffness and damping matrices and each mode's modal
mass, stiffness and damping (:mod:`.modal_stiffness`), per metre of the mode's largest gap
change over the slider (fh, pitch * L, roll * W); ``TapResult.stiffness`` and ``damping``
are in the load-point coordinates q = (h_lp, pitch, roll) of :class:`.SliderDynamics`.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from hdd_sim_ros.core.validate import require_positive
from hdd_sim_ros.units import S_PER_US

from hdd_sim_ros.core.airbearing.dynamics.modal_id import Mode, modes_of, realize
from hdd_sim_ros.core.airbearing.dynamics.modal_stiffness import (ModalParameters, modal_parameters,
                                                                  physical_matrices, real_shape)
from hdd_sim_ros.core.airbearing.dynamics.slider_dynamics import SliderDynamics

TAP_WEIGHTS = (1.0, 0.1, 0.1)
"""Pulse of (force, pitch moment / L, roll moment / W) per unit of tap force: all modes excited."""


@dataclass(frozen=True)
class AirBearingMode:
    """An identified air-bearing mode: ``mode`` (frequency, damping, shape in (fh m,
    pitch rad, roll rad) per unit, largest scaled component 1), ``label``, ``nodal_x_m``,
    ``modal`` (its modal mass, stiffness, damping per metre of its largest gap change; None
    unless three modes were sought)."""

    mode: Mode
    label: str
    nodal_x_m: float | None
    modal: ModalParameters | None = None


@dataclass(frozen=True)
class TapResult:
    """t_s (N,), attitude (N, 3) fh m, pitch rad, roll rad, min_gap_m (N,), the steady
    attitude (3,), the pulse's end tap_end_s, the modes, steps, wall_time_s."""

    t_s: np.ndarray
    attitude: np.ndarray
    min_gap_m: np.ndarray
    steady: np.ndarray
    tap_end_s: float
    modes: list
    steps: int
    wall_time_s: float
    stiffness: np.ndarray | None = None
    damping: np.ndarray | None = None


def _label(shape, length_m, width_m):
    """(label, nodal_x_m) of a mode shape (fh, pitch, roll) made real by its phase."""
    fh, pitch, roll = real_shape(shape, (1.0, length_m, width_m))
    parts = {"vertical": abs(fh + pitch * length_m / 2), "pitch": abs(pitch) * length_m, "roll": abs(roll) * width_m}
    label = max(parts, key=parts.get)
    nodal = None
    if pitch != 0:
        x = length_m + fh / pitch   # fh + pitch (L - x) = 0
        nodal = float(x) if 0.0 <= x <= length_m else None
    return label, nodal


def tap_test(geometry, conditions, *, grid=(65, 65), dt_s=0.05e-6, duration_s=100e-6, tap_s=0.5e-6,
             tap_fraction=0.05, modes=3, scheme="tvd", body=None, forces=None, progress=None) -> TapResult:
    """Fly, tap and identify (module docstring).

    Parameters
    ----------
    geometry, conditions : the slider case (:func:`.fly.load_case`)
    grid : (nx, ny) uniform grid of the dynamic solve
    dt_s : time step (s); 40 or more steps per period of the highest mode wanted
    duration_s : simulated time (s), pulse included
    tap_s : pulse width (s); shorter than the periods of the modes wanted
    tap_fraction : peak tap force per preload
    modes : oscillating modes sought (the ERA order is twice that)
    progress : callable(step, steps, t_s, wall_s) called about every 2 s, or None
    """
    for name, value in (("dt_s", dt_s), ("duration_s", duration_s), ("tap_s", tap_s), ("tap_fraction", tap_fraction)):
        require_positive(f"tap test {name}", value)
    steps = int(round(duration_s / dt_s))
    if tap_s >= duration_s / 4 or steps < 20 * modes:
        raise ValueError(f"tap test: a duration of {duration_s / S_PER_US:g} us is too short for a "
                         f"{tap_s / S_PER_US:g} us tap and {modes} modes at dt {dt_s / S_PER_US:g} us; record at "
                         f"least 4 tap widths and {20 * modes} steps")
    t0 = time.perf_counter()
    dyn = SliderDynamics(geometry, conditions, body, grid=grid, scheme=scheme, forces=forces)
    L, W = geometry.length_m, geometry.width_m
    preload = conditions.preload_n if conditions.preload_n > 0 else float(abs(dyn.static[0]))
    amplitude = tap_fraction * preload * np.array([TAP_WEIGHTS[0], TAP_WEIGHTS[1] * L, TAP_WEIGHTS[2] * W])
    t = np.empty(steps + 1)
    att = np.empty((steps + 1, 3))
    gap = np.empty(steps + 1)
    t[0], att[0], gap[0] = 0.0, dyn.attitude(), dyn.min_gap_m()
    last = time.perf_counter()
    for n in range(1, steps + 1):
        tn = n * dt_s
        pulse = math.sin(math.pi * tn / tap_s) if tn < tap_s else 0.0
        st = dyn.step(dt_s, amplitude * pulse)
        t[n], att[n], gap[n] = st.t_s, dyn.attitude(), dyn.min_gap_m()
        if progress is not None and time.perf_counter() - last > 2.0:
            last = time.perf_counter()
            progress(n, steps, tn, last - t0)
    free = t > tap_s
    scale = dyn.scale
    y = (att[free] - att[0]) / scale
    model = realize(y, dt_s, order=2 * modes)
    K = C = None
    if model.poles.shape[0] == 2 * len(scale):   # one mode per coordinate: the 3-DOF system
        T_inv = np.linalg.inv(dyn.T)
        K, C = physical_matrices(model.poles, T_inv @ (model.shapes * scale[:, None]), dyn.M)
    gap_per_unit = np.array([1.0, L, W])
    found = []
    for m in modes_of(model):
        if m.frequency_hz <= 0:
            continue
        shape = m.shape * scale
        shape = shape / np.max(np.abs(shape / scale))
        label, nodal = _label(shape, L, W)
        modal = None
        if K is not None:
            phi = real_shape(shape, gap_per_unit)
            phi = T_inv @ (phi / np.max(np.abs(phi * gap_per_unit)))
            modal = modal_parameters(phi, dyn.M, K, C)
        found.append(AirBearingMode(Mode(m.frequency_hz, m.damping_ratio, shape, m.share), label, nodal, modal))
    return TapResult(t, att, gap, att[0].copy(), float(tap_s), found, steps, time.perf_counter() - t0, K, C)


__all__ = ["AirBearingMode", "TapResult", "tap_test", "TAP_WEIGHTS"]
