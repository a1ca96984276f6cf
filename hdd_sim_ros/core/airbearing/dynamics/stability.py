"""Dynamic stability of the air bearing over one bit-pattern design (reference section 6.3).

A design is a lattice of cylindrical islands given as the reference gives it: the pattern
height h_p, the recess area ratio r (recess area / total area, eq. 5.23) and the lattice
pitch p, so the island diameter is d = p sqrt(4 (1 - r) / pi); circular islands no wider
than the pitch need 1 - pi/4 <= r < 1 (r = 1 - pi/4: touching islands).

:func:`assess_design` flies the slider over the design on the tap test's grid (the steady
minimum clearance: Fig. 6.11), taps it and identifies its modes (Table 6.1, Figs.
6.13-6.17: frequency, damping ratio, nodal line, and with three modes each mode's modal
stiffness and damping, :mod:`.modal_stiffness`). A design is flagged unstable when a mode
has a negative modal stiffness, modal damping or damping ratio.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from hdd_sim_ros.core.airbearing.bpm.homogenization import METHODS, BitPattern
from hdd_sim_ros.core.airbearing.dynamics.tap_test import TapResult, tap_test

MIN_RECESS_RATIO = 1.0 - math.pi / 4.0
"""Smallest recess area ratio of circular islands on a square lattice (touching islands)."""


@dataclass(frozen=True)
class PatternDesign:
    """height_m (>= 0; 0 is the smooth disk), recess_ratio in [1 - pi/4, 1), pitch_m > 0."""

    height_m: float
    recess_ratio: float
    pitch_m: float

    def __post_init__(self):
        if not (math.isfinite(self.height_m) and self.height_m >= 0):
            raise ValueError(f"pattern height: must be >= 0, got {self.height_m!r}")
        if not (math.isfinite(self.recess_ratio) and 0.0 < self.recess_ratio < 1.0):
            raise ValueError(f"recess ratio: must be in (0, 1), got {self.recess_ratio!r}")
        if self.recess_ratio < MIN_RECESS_RATIO:
            raise ValueError(f"recess ratio: {self.recess_ratio:g} is below {MIN_RECESS_RATIO:.4f} = 1 - pi/4, the "
                             "ratio of circular islands touching on a square lattice")
        if not (math.isfinite(self.pitch_m) and self.pitch_m > 0):
            raise ValueError(f"pattern pitch: must be > 0, got {self.pitch_m!r}")

    @property
    def diameter_m(self) -> float:
        """Island diameter d = p sqrt(4 (1 - r) / pi) (eq. 5.23 solved for d)."""
        return min(self.pitch_m, self.pitch_m * math.sqrt(4.0 * (1.0 - self.recess_ratio) / math.pi))

    def pattern(self, method: str = "taylor") -> BitPattern:
        """The :class:`.BitPattern` of this design, effective gap by ``method``."""
        if method not in METHODS:
            raise ValueError(f"pattern method: {method!r} unknown; valid: {', '.join(METHODS)}")
        return BitPattern(self.height_m, self.diameter_m, self.pitch_m, method=method)


@dataclass(frozen=True)
class TapSettings:
    """The tap test of every design: N x N ``grid``, ``dt_s``, ``duration_s``, ``tap_s``,
    ``modes`` sought (3: one per coordinate, what gives the modal stiffness)."""

    grid: int = 33
    dt_s: float = 0.1e-6
    duration_s: float = 60e-6
    tap_s: float = 0.5e-6
    modes: int = 3


@dataclass(frozen=True)
class DesignStability:
    """The steady minimum clearance (m), the tap test (its modes, stiffness and damping
    matrices) and the reasons the design is unstable (empty: stable)."""

    design: PatternDesign
    method: str
    min_clearance_m: float
    tap: TapResult
    reasons: tuple

    @property
    def unstable(self) -> bool:
        return bool(self.reasons)


def instability_reasons(modes) -> tuple:
    """Why a design with these :class:`.tap_test.AirBearingMode` s is unstable ((): it is not)."""
    reasons = []
    for k, m in enumerate(modes, 1):
        if m.mode.damping_ratio < 0:
            reasons.append(f"mode {k} ({m.label}): negative damping ratio {m.mode.damping_ratio:.3g}")
        if m.modal is not None and m.modal.stiffness_n_m < 0:
            reasons.append(f"mode {k} ({m.label}): negative modal stiffness {m.modal.stiffness_n_m:.3g} N/m")
        if m.modal is not None and m.modal.damping_n_s_m < 0:
            reasons.append(f"mode {k} ({m.label}): negative modal damping {m.modal.damping_n_s_m:.3g} N s/m")
    return tuple(reasons)


def assess_design(geometry, conditions, design: PatternDesign, settings: TapSettings = TapSettings(),
                  method: str = "taylor", forces=None, progress=None) -> DesignStability:
    """Fly, tap and judge the slider over ``design`` (module docstring); ``conditions``'
    own disk pattern is replaced by the design's (a smooth disk at zero height)."""
    pattern = design.pattern(method) if design.height_m > 0 else None
    conditions = dataclasses.replace(conditions, disk_pattern=pattern)
    n = settings.grid
    tap = tap_test(geometry, conditions, grid=(n, n), dt_s=settings.dt_s, duration_s=settings.duration_s,
                   tap_s=settings.tap_s, modes=settings.modes, forces=forces, progress=progress)
    return DesignStability(design, method, float(tap.min_gap_m[0]), tap, instability_reasons(tap.modes))


__all__ = ["DesignStability", "MIN_RECESS_RATIO", "PatternDesign", "TapSettings", "assess_design",
           "instability_reasons"]
