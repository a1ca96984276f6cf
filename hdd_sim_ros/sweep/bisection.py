"""Bracket-then-bisect search for the critical shock of one (pulse width, sign) point.

The critical shock is the largest half-sine amplitude the interface survives (reference
section 3.3.3). Survival is taken to be monotone in the amplitude: everything below the
threshold survives, everything at or above it fails. The search keeps

* ``lo``, the largest amplitude known to survive (0 G at the start: no shock, the steady
  flight), and
* ``hi``, the smallest amplitude known to fail (None until one has failed),

and asks for one amplitude at a time:

1. bracket: ``start_g`` first, then twice the largest survivor until a probe fails, capped at
   ``max_g`` (a point that survives ``max_g`` is done: its critical shock is above the range);
2. bisect: the midpoint of ``[lo, hi]`` until ``hi - lo <= tolerance_g``.

The critical shock reported is ``lo``; the threshold lies in ``[lo, hi]``, so ``lo`` is within
``tolerance_g`` of it. A failure at ``start_g`` is bracketed by ``[0, start_g]`` and bisected
the same way. The sequence of amplitudes depends only on the outcomes, so a rerun asks for
the same amplitudes again (what lets a results store resume a sweep).

Pure: no dask, no runs; :mod:`.engine` feeds it outcomes.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

__all__ = ["SearchOptions", "CriticalSearch", "AMPLITUDE_DIGITS"]

AMPLITUDE_DIGITS = 6
"""Amplitudes are rounded to this many decimals of a G (keys of the results store)."""


@dataclass(frozen=True)
class SearchOptions:
    """Bracket and bisection settings, in G."""

    tolerance_g: float = 25.0
    start_g: float = 1000.0
    max_g: float = 20000.0
    growth: float = 2.0

    def __post_init__(self):
        for name in ("tolerance_g", "start_g", "max_g"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name}: expected a positive number, got {value!r}")
        if self.growth <= 1.0:
            raise ValueError(f"growth: expected a factor > 1, got {self.growth!r}")
        if self.start_g > self.max_g:
            raise ValueError(f"start_g ({self.start_g}) is above max_g ({self.max_g})")


@dataclass
class CriticalSearch:
    """The search of one point (module docstring); ``probes`` lists (amplitude_g, failed)."""

    options: SearchOptions = field(default_factory=SearchOptions)
    lo: float = 0.0
    hi: float | None = None
    probes: list = field(default_factory=list)
    abandoned: str = ""

    @property
    def above_range(self) -> bool:
        """True when the point survived ``max_g`` (the critical shock is above the range)."""
        return self.hi is None and self.lo >= self.options.max_g

    @property
    def done(self) -> bool:
        if self.abandoned or self.above_range:
            return True
        return self.hi is not None and self.hi - self.lo <= self.options.tolerance_g

    def next_amplitude(self) -> float | None:
        """The amplitude to probe next (G, > 0), or None when the search is done."""
        if self.done:
            return None
        o = self.options
        if self.hi is None:
            value = o.start_g if not self.probes else min(self.lo * o.growth, o.max_g)
        else:
            value = 0.5 * (self.lo + self.hi)
        return round(value, AMPLITUDE_DIGITS)

    def record(self, amplitude_g: float, failed: bool) -> None:
        """Take the outcome of a probe at ``amplitude_g`` (failed: the interface failed)."""
        amplitude_g = round(float(amplitude_g), AMPLITUDE_DIGITS)
        self.probes.append((amplitude_g, bool(failed)))
        if failed:
            if self.hi is None or amplitude_g < self.hi:
                self.hi = amplitude_g
            if amplitude_g <= self.lo:
                raise ValueError(f"{amplitude_g} G failed below {self.lo} G, which survived: the interface's "
                                 "survival is not monotone in the amplitude here")
        else:
            if amplitude_g > self.lo:
                self.lo = amplitude_g
            if self.hi is not None and amplitude_g >= self.hi:
                raise ValueError(f"{amplitude_g} G survived above {self.hi} G, which failed: the interface's "
                                 "survival is not monotone in the amplitude here")

    def abandon(self, why: str) -> None:
        """Stop searching (a probe kept erroring): the point is reported with ``why``."""
        self.abandoned = why

    def remaining_estimate(self) -> int:
        """About how many probes are still to run (for an ETA)."""
        if self.done:
            return 0
        o = self.options
        if self.hi is None:
            width = max(self.lo, o.start_g)
            bracket = 1
        else:
            width = self.hi - self.lo
            bracket = 0
        return bracket + max(0, math.ceil(math.log2(width / o.tolerance_g)))
