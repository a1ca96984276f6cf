"""Live accelerometer samples mapped onto simulation time: :class:`LiveSampleBuffer`."""
from __future__ import annotations

import bisect
import math

import numpy as np

from hdd_sim_ros.core.shock.checks import finite_float, start_time

__all__ = ["LiveSampleBuffer"]




# --------------------------------------------------------------------------
# live accelerometer samples
# --------------------------------------------------------------------------

class LiveSampleBuffer:
    """Live accelerometer samples mapped onto simulation time.

    A lab accelerometer publishes (timestamp, acceleration) samples while the
    simulation runs; this buffer turns them into a base acceleration a(t) in
    simulation time.

    Mapping rule
    ------------
    * The first accepted sample, with timestamp ``t_first``, is placed at
      simulation time ``start_s``.
    * A later accepted sample with timestamp ``t_k`` is placed at
      ``start_s + (t_k - t_first)``: the live time axis is shifted, never
      scaled.
    * The acceleration at simulation time ``t`` is the linear interpolation
      between the two mapped samples that bracket ``t`` (exactly the sample
      value at a sample's own time).
    * Before ``start_s`` the acceleration is 0.
    * After the newest mapped sample the value is not yet known:
      :meth:`acceleration_at` returns None and the caller must wait for more
      samples.

    Memory is bounded. Samples that can no longer bracket a query are dropped:
    once ``acceleration_at(t)`` has answered, every sample older than the
    left neighbour of ``t`` is discarded, so queries are expected to be
    (mostly) non-decreasing in time. At most ``max_samples`` samples are
    retained; when that many are waiting unconsumed (the simulation lags the
    accelerometer by ``max_samples`` samples), new samples are rejected
    with a reason instead of evicting data the simulation has not used yet.

    Parameters
    ----------
    max_abs_m_s2 : float
        Largest plausible ``|acceleration|`` in m/s^2 (> 0); samples beyond
        it are rejected (e.g. a sensor overload or a G/(m/s^2) unit mix-up).
    start_s : float, optional
        Simulation time in s (>= 0) of the first accepted sample, default 0.
    max_samples : int, optional
        Maximum number of retained samples (>= 2), default 100000.

    Raises
    ------
    ValueError
        If a parameter is out of range.

    Notes
    -----
    Timestamps are float seconds. Near Unix-epoch values (~1.7e9 s) a double
    resolves about 0.24 us, which bounds the timing precision of the mapping;
    pass timestamps relative to a nearby origin if that matters.
    """

    def __init__(self, max_abs_m_s2: float, start_s: float = 0.0,
                 max_samples: int = 100000):
        owner = type(self).__name__
        limit = finite_float("max_abs_m_s2", max_abs_m_s2, owner)
        if limit <= 0.0:
            raise ValueError(
                f"{owner}: max_abs_m_s2 must be > 0 m/s^2, got {limit!r}"
            )
        if isinstance(max_samples, bool) or not isinstance(
                max_samples, (int, np.integer)):
            raise ValueError(
                f"{owner}: max_samples must be an integer, got {max_samples!r}"
            )
        if max_samples < 2:
            raise ValueError(
                f"{owner}: max_samples must be >= 2 (interpolation needs two "
                f"samples), got {max_samples}"
            )
        self._max_abs = limit
        self._start = start_time(start_s, owner)
        self._max_samples = int(max_samples)
        self._first_stamp: float | None = None
        self._last_stamp: float | None = None
        # Mapped times and values; entries before _head are discarded and
        # removed in bulk by _compact (amortized O(1) per sample).
        self._t: list[float] = []
        self._a: list[float] = []
        self._head = 0

    @property
    def max_abs_m_s2(self) -> float:
        """Rejection threshold for ``|acceleration|`` in m/s^2."""
        return self._max_abs

    @property
    def start_s(self) -> float:
        """Simulation time in s of the first accepted sample."""
        return self._start

    @property
    def max_samples(self) -> int:
        """Maximum number of retained samples."""
        return self._max_samples

    @property
    def newest_time_s(self) -> float | None:
        """Mapped simulation time in s of the newest sample, None if empty."""
        return self._t[-1] if self._t else None

    def __len__(self) -> int:
        """Number of retained samples."""
        return len(self._t) - self._head

    def add(self, stamp_s: float, accel_m_s2: float) -> str | None:
        """Offer one accelerometer sample.

        Parameters
        ----------
        stamp_s : float
            Sample timestamp in s (any origin, e.g. the ROS header stamp).
        accel_m_s2 : float
            Measured base acceleration in m/s^2.

        Returns
        -------
        str or None
            None when the sample is accepted; otherwise a human-readable
            reason, and the sample is ignored. Reasons: a non-numeric or
            non-finite stamp or value, ``|accel_m_s2| > max_abs_m_s2``, a
            stamp not strictly later than the previous accepted one, or a
            full buffer.
        """
        try:
            stamp = float(stamp_s)
        except (TypeError, ValueError):
            return f"stamp_s {stamp_s!r} is not a number; sample ignored"
        try:
            accel = float(accel_m_s2)
        except (TypeError, ValueError):
            return f"accel_m_s2 {accel_m_s2!r} is not a number; sample ignored"
        if not math.isfinite(stamp):
            return f"stamp_s {stamp!r} is not finite; sample ignored"
        if not math.isfinite(accel):
            return f"accel_m_s2 {accel!r} is not finite; sample ignored"
        if abs(accel) > self._max_abs:
            return (
                f"|accel_m_s2| = {abs(accel)!r} exceeds max_abs_m_s2 = "
                f"{self._max_abs!r}; sample ignored (sensor overload or wrong "
                "unit? values must be in m/s^2)"
            )
        if self._last_stamp is not None and stamp <= self._last_stamp:
            return (
                f"stamp_s {stamp!r} is not later than the previous accepted "
                f"stamp {self._last_stamp!r} (duplicate or out-of-order "
                "sample); sample ignored"
            )
        if len(self) >= self._max_samples:
            lag = self._t[-1] - self._t[self._head]
            return (
                f"buffer full: {len(self)} samples ({lag:.6g} s of live data) "
                "are waiting for the simulation; sample ignored (the "
                "simulation is too slow for the live stream, raise "
                "max_samples or lower the sample rate)"
            )
        if self._first_stamp is None:
            self._first_stamp = stamp
        self._last_stamp = stamp
        self._t.append(self._start + (stamp - self._first_stamp))
        self._a.append(accel)
        return None

    def acceleration_at(self, t_s: float) -> float | None:
        """Base acceleration in m/s^2 at simulation time ``t_s``.

        Parameters
        ----------
        t_s : float
            Simulation time in s, finite.

        Returns
        -------
        float or None
            0.0 before ``start_s``; the interpolated acceleration in m/s^2
            when ``t_s`` lies within the received samples; None when the
            newest mapped sample is still earlier than ``t_s`` (wait for more
            samples and ask again).

        Raises
        ------
        ValueError
            If ``t_s`` is not finite, or lies before the oldest retained
            sample because the samples around it were already discarded
            (queries went backwards by more than one sample interval).
        """
        t = finite_float("t_s", t_s, "LiveSampleBuffer.acceleration_at")
        if t < self._start:
            return 0.0
        if not self._t or self._t[-1] < t:
            return None
        lo = self._head
        if t < self._t[lo]:
            raise ValueError(
                f"LiveSampleBuffer.acceleration_at: t_s = {t!r} s is before "
                f"the oldest retained sample ({self._t[lo]!r} s); samples "
                "are discarded once a later time has been queried, so query "
                "times must not go backwards"
            )
        # i: last sample with mapped time <= t (exists, since t >= _t[lo]).
        i = bisect.bisect_right(self._t, t, lo=lo) - 1
        if i == len(self._t) - 1:
            value = self._a[i]
        else:
            t0, t1 = self._t[i], self._t[i + 1]
            a0, a1 = self._a[i], self._a[i + 1]
            value = a0 + (a1 - a0) * ((t - t0) / (t1 - t0))
        self._head = max(self._head, i)  # older samples are no longer needed
        self._compact()
        return float(value)

    def _compact(self) -> None:
        if self._head and self._head * 2 >= len(self._t):
            del self._t[:self._head]
            del self._a[:self._head]
            self._head = 0
