"""Live accelerometer samples mapped onto simulation time: :class:`LiveSampleBuffer`.

Besides the per-sample checks (finite, in range, stamps increasing), the buffer guards the
stream as a whole, so that one bad sample cannot poison the ones after it and missing
samples are never interpolated over unnoticed:

* a stamp far ahead of the stream (``max_ahead_s``) is rejected and does not become the
  reference for later samples;
* a gap between two accepted samples wider than ``max_gap_s`` is recorded as a
  :class:`LiveGap`; unless ``allow_gaps``, asking for the acceleration inside it raises
  :class:`LiveGapError` (the run stops there, every step before it being genuine).

:func:`stamp_seconds` checks a ``builtin_interfaces/Time`` given as (sec, nanosec).
"""
from __future__ import annotations

import bisect
import math
import statistics
from collections import deque
from dataclasses import dataclass

import numpy as np

from hdd_sim_ros.core.shock.checks import finite_float, start_time

__all__ = ["LiveSampleBuffer", "LiveGap", "LiveGapError", "stamp_seconds", "AUTO_GAP_FACTOR"]

NS_PER_S = 1_000_000_000

AUTO_GAP_FACTOR = 1.5
"""With ``max_gap_s = 0`` a gap is an interval longer than this many times the stream's
typical interval (the median of the last :data:`AUTO_GAP_WINDOW` intervals): one missing
sample in a steady stream doubles an interval, so any dropped sample is seen."""

GAP_EDGE_TOLERANCE = 1e-6
"""A query this fraction of the interval after a sample counts as at the sample (the
mapping ``start_s + (t_k - t_first)`` rounds at ~1e-13 s for stamps near 1e3 s)."""

AUTO_GAP_WINDOW = 16
AUTO_GAP_MIN_INTERVALS = 4
"""Intervals seen before the automatic gap limit applies (the first ones set the rate)."""


def stamp_seconds(sec, nanosec) -> float:
    """Seconds of a ``builtin_interfaces/Time`` (``sec``, ``nanosec``).

    Raises
    ------
    ValueError
        If either part is not an integer or ``nanosec`` is outside [0, 1e9): such a stamp
        is not a valid time (ROS keeps ``nanosec`` below one second), and reading it as
        ``sec + nanosec * 1e-9`` would put the sample seconds away from where it belongs.

    >>> stamp_seconds(1000, 500_000_000)
    1000.5
    >>> stamp_seconds(1000, 2_000_000_000)
    Traceback (most recent call last):
    ...
    ValueError: header.stamp.nanosec = 2000000000 is not below 1e9 (not a valid builtin_interfaces/Time); sample ignored
    """
    for name, part in (("sec", sec), ("nanosec", nanosec)):
        if isinstance(part, bool) or not isinstance(part, (int, np.integer)):
            raise ValueError(f"header.stamp.{name} = {part!r} is not an integer; sample ignored")
    if not 0 <= nanosec < NS_PER_S:
        raise ValueError(f"header.stamp.nanosec = {nanosec} is not below 1e9 (not a valid "
                         "builtin_interfaces/Time); sample ignored")
    return int(sec) + int(nanosec) / NS_PER_S


@dataclass(frozen=True)
class LiveGap:
    """Samples missing between two accepted ones: mapped simulation times (s) and stamps (s)."""

    from_t_s: float
    to_t_s: float
    from_stamp_s: float
    to_stamp_s: float
    limit_s: float

    @property
    def width_s(self) -> float:
        return self.to_stamp_s - self.from_stamp_s

    def describe(self) -> str:
        return (f"no sample between stamps {self.from_stamp_s!r} and {self.to_stamp_s!r} s: a gap of "
                f"{self.width_s:.6g} s (limit {self.limit_s:.6g} s), simulation time "
                f"{self.from_t_s:.9g} to {self.to_t_s:.9g} s")


class LiveGapError(ValueError):
    """The acceleration was asked for inside a gap of the live samples that is not allowed."""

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
    max_ahead_s : float or None, optional
        A sample stamped more than this many seconds after the previous accepted one (plus
        the wall time between their arrivals, when :meth:`add` is given ``received_s``) is
        rejected as far ahead of the stream: a corrupted stamp or a clock jump. It does not
        become the reference for later samples. The first sample has nothing before it: if
        the next one is stamped more than this *before* it, the first was the bad one; it is
        dropped (its stamp appended to :attr:`dropped_anchors`) and the stream re-anchored
        on the new sample. None (default): no limit.
    max_gap_s : float or None, optional
        Accepted samples further apart than this (s) leave a :class:`LiveGap`; 0 means
        :data:`AUTO_GAP_FACTOR` times the stream's typical interval. None (default): no
        gap check.
    allow_gaps : bool, optional
        False (default): :meth:`acceleration_at` inside a gap raises :class:`LiveGapError`;
        True: it interpolates across the gap (which is still recorded in :attr:`gaps`).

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
                 max_samples: int = 100000, max_ahead_s: float | None = None,
                 max_gap_s: float | None = None, allow_gaps: bool = False):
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
        for name, value in (("max_ahead_s", max_ahead_s), ("max_gap_s", max_gap_s)):
            if value is not None and not finite_float(name, value, owner) >= 0.0:
                raise ValueError(f"{owner}: {name} must be >= 0 s or None, got {value!r}")
        self._max_ahead = None if max_ahead_s is None else float(max_ahead_s)
        self._max_gap = None if max_gap_s is None else float(max_gap_s)
        self._allow_gaps = bool(allow_gaps)
        self._intervals: deque[float] = deque(maxlen=AUTO_GAP_WINDOW)
        self._last_received: float | None = None
        self.gaps: list[LiveGap] = []
        """Gaps seen among the retained samples, oldest first (older ones are dropped with
        the samples around them)."""
        self.gaps_seen = 0
        """Gaps seen since the start (never decreases)."""
        self.dropped_anchors: list[float] = []
        """Stamps of first samples dropped because the stream behind them proved them far
        ahead (see ``max_ahead_s``)."""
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

    def add(self, stamp_s: float, accel_m_s2: float,
            received_s: float | None = None) -> str | None:
        """Offer one accelerometer sample.

        Parameters
        ----------
        stamp_s : float
            Sample timestamp in s (any origin, e.g. the ROS header stamp).
        accel_m_s2 : float
            Measured base acceleration in m/s^2.
        received_s : float, optional
            When the sample arrived, on a monotonic clock in s: the stream may run ahead
            of its previous accepted sample by the wall time in between (plus
            ``max_ahead_s``), so a real pause of the stream is a gap, not a jump.

        Returns
        -------
        str or None
            None when the sample is accepted; otherwise a human-readable
            reason, and the sample is ignored. Reasons: a non-numeric or
            non-finite stamp or value, ``|accel_m_s2| > max_abs_m_s2``, a
            stamp not strictly later than the previous accepted one, a stamp
            far ahead of it (``max_ahead_s``), or a full buffer. An accepted
            sample after a gap appends to :attr:`gaps` (and counts in
            :attr:`gaps_seen`).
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
        if self._anchor_far_ahead_of(stamp, received_s):
            self.dropped_anchors.append(self._last_stamp)
            self._first_stamp = self._last_stamp = self._last_received = None
            self._t.clear()
            self._a.clear()
            self._head = 0
        if self._last_stamp is not None and stamp <= self._last_stamp:
            return (
                f"stamp_s {stamp!r} is not later than the previous accepted "
                f"stamp {self._last_stamp!r} (duplicate or out-of-order "
                "sample); sample ignored"
            )
        if self._last_stamp is not None and self._max_ahead is not None:
            wall = 0.0
            if received_s is not None and self._last_received is not None:
                wall = max(0.0, float(received_s) - self._last_received)
            if stamp - self._last_stamp > self._max_ahead + wall:
                return (
                    f"stamp_s {stamp!r} is {stamp - self._last_stamp:.6g} s ahead of the "
                    f"previous accepted stamp {self._last_stamp!r} (more than max_ahead_s = "
                    f"{self._max_ahead:g} s plus {wall:.3g} s of wall time since it arrived): far "
                    "ahead of the stream (corrupted stamp or clock jump?); sample ignored"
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
        t = self._start + (stamp - self._first_stamp)
        if self._last_stamp is not None:
            self._note_interval(stamp, t)
        self._last_stamp = stamp
        if received_s is not None:
            self._last_received = float(received_s)
        self._t.append(t)
        self._a.append(accel)
        return None

    def _anchor_far_ahead_of(self, stamp: float, received_s: float | None) -> bool:
        """Whether the only sample accepted so far is stamped more than ``max_ahead_s`` (plus
        the wall time since it arrived) after ``stamp``: then it, not the stream, is wrong."""
        if self._max_ahead is None or self._first_stamp is None or len(self._t) != 1:
            return False
        wall = 0.0
        if received_s is not None and self._last_received is not None:
            wall = max(0.0, float(received_s) - self._last_received)
        return self._last_stamp - stamp > self._max_ahead + wall

    def gap_limit_s(self) -> float | None:
        """The widest interval that is not a gap now (s), or None when gaps are not checked
        (or, in the automatic mode, the stream's rate is not known yet)."""
        if self._max_gap is None:
            return None
        if self._max_gap > 0.0:
            return self._max_gap
        if len(self._intervals) < AUTO_GAP_MIN_INTERVALS:
            return None
        return AUTO_GAP_FACTOR * statistics.median(self._intervals)

    def _note_interval(self, stamp: float, t: float) -> None:
        interval = stamp - self._last_stamp
        limit = self.gap_limit_s()
        if limit is not None and interval > limit:
            self.gaps.append(LiveGap(self._t[-1], t, self._last_stamp, stamp, limit))
            self.gaps_seen += 1
        self._intervals.append(interval)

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
        LiveGapError
            If ``t_s`` lies inside a gap of the samples and gaps are not
            allowed.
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
            # at a sample up to the float mapping's rounding (stamps near 1e3..1e9 s): not in the gap
            if not self._allow_gaps and t - t0 > GAP_EDGE_TOLERANCE * (t1 - t0):
                self._refuse_gap(t0, t)
            a0, a1 = self._a[i], self._a[i + 1]
            value = a0 + (a1 - a0) * ((t - t0) / (t1 - t0))
        self._head = max(self._head, i)  # older samples are no longer needed
        self._compact()
        return float(value)

    def _refuse_gap(self, t0: float, t: float) -> None:
        for gap in self.gaps:
            if gap.from_t_s == t0:
                raise LiveGapError(
                    f"live samples missing at simulation time t = {t!r} s: {gap.describe()}; "
                    "not interpolated over (allow gaps to interpolate across them)")

    def _compact(self) -> None:
        if self._head and self._head * 2 >= len(self._t):
            del self._t[:self._head]
            del self._a[:self._head]
            self._head = 0
            oldest = self._t[0]
            self.gaps = [g for g in self.gaps if g.to_t_s > oldest]
