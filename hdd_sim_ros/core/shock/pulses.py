"""Analytic base-acceleration pulses: :class:`HalfSine` and :class:`Haversine`, both
:class:`Pulse` objects (see :mod:`hdd_sim_ros.core.shock`)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from hdd_sim_ros.core.shock.checks import finite_float, pulse_width, same_shape, start_time, time_array

__all__ = ["Pulse", "HalfSine", "Haversine"]


@runtime_checkable
class Pulse(Protocol):
    """What the simulation needs from a base-acceleration pulse."""

    @property
    def end_s(self) -> float:
        """Time in s after which the acceleration is identically zero."""
        ...

    def acceleration_m_s2(self, t_s):
        """Base acceleration in m/s^2 at time(s) ``t_s`` in s (same shape)."""
        ...


# --------------------------------------------------------------------------
# analytic pulses
# --------------------------------------------------------------------------

def _phase(t: np.ndarray, start_s: float, width_s: float):
    """Normalized pulse phase u = (t - t0)/T and the mask 0 <= u <= 1."""
    u = (t - start_s) / width_s
    inside = (u >= 0.0) & (u <= 1.0)
    # Evaluate sin(pi u) as sin(pi min(u, 1 - u)): exactly 0 at both ends and
    # exactly symmetric about mid-pulse, where it is exactly 1.
    return np.minimum(u, 1.0 - u), inside


@dataclass(frozen=True)
class _WindowedPulse:
    """Common part of the pulses ``A s((t - t0) / T)`` on ``[t0, t0 + T]``."""

    amplitude_m_s2: float
    pulse_width_s: float
    start_s: float = 0.0

    def __post_init__(self):
        owner = type(self).__name__
        object.__setattr__(
            self, "amplitude_m_s2",
            finite_float("amplitude_m_s2", self.amplitude_m_s2, owner))
        object.__setattr__(
            self, "pulse_width_s", pulse_width(self.pulse_width_s, owner))
        object.__setattr__(self, "start_s", start_time(self.start_s, owner))

    @property
    def end_s(self) -> float:
        """Pulse end ``t0 + T`` in s; the acceleration is 0 afterwards."""
        return self.start_s + self.pulse_width_s

    @staticmethod
    def _shape(u: np.ndarray) -> np.ndarray:
        """Unit pulse shape of the phase ``min(u, 1 - u)``, u = (t - t0)/T."""
        raise NotImplementedError

    def acceleration_m_s2(self, t_s):
        """Base acceleration in m/s^2.

        Parameters
        ----------
        t_s : float or ndarray
            Simulation time(s) in s, any shape, finite.

        Returns
        -------
        float or ndarray
            Acceleration in m/s^2: a float for a scalar ``t_s``, otherwise an
            ndarray of the shape of ``t_s``.

        Raises
        ------
        ValueError
            If ``t_s`` is not numeric or not finite.
        """
        t, scalar = time_array(t_s, type(self).__name__)
        u, inside = _phase(t, self.start_s, self.pulse_width_s)
        a = np.where(inside, self.amplitude_m_s2 * self._shape(u), 0.0)
        return same_shape(a, scalar)


@dataclass(frozen=True)
class HalfSine(_WindowedPulse):
    """Half-sine base acceleration (dissertation section 3.2, eq. 3.3).

    ``a(t) = A sin(pi (t - t0) / T)`` for ``t0 <= t <= t0 + T``, else 0.
    Its velocity change is ``2 A T / pi``.

    Parameters
    ----------
    amplitude_m_s2 : float
        Signed peak acceleration A in m/s^2, reached at mid-pulse
        ``t0 + T/2``. A < 0 is a negative shock.
    pulse_width_s : float
        Pulse duration T in s (> 0). The equivalent excitation frequency is
        ``1 / (2 T)`` Hz (eq. 3.3).
    start_s : float, optional
        Pulse start t0 in s of simulation time (>= 0), default 0.

    Raises
    ------
    ValueError
        If a parameter is not finite, ``pulse_width_s <= 0`` or
        ``start_s < 0``.
    """

    @staticmethod
    def _shape(u: np.ndarray) -> np.ndarray:
        return np.sin(np.pi * u)


@dataclass(frozen=True)
class Haversine(_WindowedPulse):
    """Haversine (versed-sine) base acceleration.

    ``a(t) = A sin^2(pi (t - t0) / T)`` for ``t0 <= t <= t0 + T``, else 0.
    Same peak A at mid-pulse as :class:`HalfSine`, but with zero slope at both
    ends (no jerk discontinuity); its velocity change is ``A T / 2``.

    Parameters
    ----------
    amplitude_m_s2 : float
        Signed peak acceleration A in m/s^2 (at ``t0 + T/2``).
    pulse_width_s : float
        Pulse duration T in s (> 0).
    start_s : float, optional
        Pulse start t0 in s (>= 0), default 0.

    Raises
    ------
    ValueError
        If a parameter is not finite, ``pulse_width_s <= 0`` or
        ``start_s < 0``.
    """

    @staticmethod
    def _shape(u: np.ndarray) -> np.ndarray:
        return np.sin(np.pi * u) ** 2
