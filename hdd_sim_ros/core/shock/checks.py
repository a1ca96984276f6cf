"""Input checks shared by the pulse, profile and live-sample classes: each returns the
checked value or raises a ValueError that names the owner and the field."""
from __future__ import annotations

import math

import numpy as np

__all__ = ["finite_float", "start_time", "pulse_width", "time_array", "same_shape", "readonly_vector"]


def finite_float(name: str, value, owner: str) -> float:
    """``float(value)`` or a ValueError naming ``owner.name``."""
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise ValueError(
            f"{owner}: {name} must be a real number, got {value!r}"
        ) from None
    if not math.isfinite(out):
        raise ValueError(f"{owner}: {name} must be finite, got {out!r}")
    return out


def start_time(value, owner: str) -> float:
    start = finite_float("start_s", value, owner)
    if start < 0.0:
        raise ValueError(
            f"{owner}: start_s must be >= 0 (simulation time starts at 0 s), "
            f"got {start!r}"
        )
    return start


def pulse_width(value, owner: str) -> float:
    width = finite_float("pulse_width_s", value, owner)
    if width <= 0.0:
        raise ValueError(
            f"{owner}: pulse_width_s must be > 0 s, got {width!r} "
            "(give the pulse duration in seconds, e.g. 2.0e-3 for 2 ms)"
        )
    return width


def time_array(t_s, owner: str):
    """Times as a float ndarray, and whether the input was a scalar."""
    try:
        t = np.asarray(t_s, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(
            f"{owner}.acceleration_m_s2: t_s must be a float or an array of "
            f"floats (s), got {t_s!r}"
        ) from None
    if not np.all(np.isfinite(t)):
        raise ValueError(
            f"{owner}.acceleration_m_s2: t_s must be finite; got non-finite "
            "time(s)"
        )
    return t, t.ndim == 0


def same_shape(values: np.ndarray, scalar: bool):
    return float(values) if scalar else values


def readonly_vector(name: str, values, owner: str) -> np.ndarray:
    try:
        arr = np.array(values, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(
            f"{owner}: {name} must be a 1-D sequence of numbers"
        ) from None
    if arr.ndim != 1:
        raise ValueError(
            f"{owner}: {name} must be 1-D, got an array of shape {arr.shape}"
        )
    arr.setflags(write=False)
    return arr
