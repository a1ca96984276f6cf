"""Pivot (section 2.2.4): stationary pivot shaft and rotating pivot sleeve, frame elements along z.

The pivot axis is vertical at ``pivot_xy_m`` (default on the +x axis: the drive frame's x
points toward the pivot). The two ball-bearing sets couple shaft and sleeve at
``bb_lower_z_m`` and ``bb_upper_z_m`` through the assembly's spring-dashpots (eq. 2.22);
both parts carry nodes at those heights with interfaces on ``ux uy uz``.

Shaft (stationary): solid (or hollow) round shaft from its foot on the base plate
(``foot_z_m``, interface ``base``, 6 DOF) to ``top_z_m``.
Sleeve (rotating part II, ``rotating=True``): tube from ``bottom_z_m`` to ``top_z_m`` with
the bearing nodes and the ``haa`` node (6 DOF) at the actuator arm's mid-plane ``haa_z_m``,
where the head actuator assembly's ``pivot`` node is tied (eq. 2.33).

Simplifications: Euler-Bernoulli beams on the axis; the bearing balls, races and preload
are not here (they are the BB springs); the E-block/VCM coil is not part of the sleeve. Both
parts are free (6 rigid-body modes) until tied.
"""
from __future__ import annotations

from dataclasses import dataclass

from hdd_sim_ros.core.structure.component import Component
from hdd_sim_ros.core.structure.parts_builder import (KINDS6, STEEL, Material, PartBuilder, RayleighDamping, axis_chain, axis_grid,
                            check_positive, tube_section)

__all__ = ["PivotShaftParams", "PivotSleeveParams", "build_pivot_shaft", "build_pivot_sleeve"]

_BB = ("ux", "uy", "uz")


def _between(obj, field, lo, hi):
    v = getattr(obj, field)
    if not lo < v < hi:
        raise ValueError(f"{type(obj).__name__}.{field} = {v!r} must lie strictly between {lo!r} and {hi!r} m")


@dataclass(frozen=True)
class PivotShaftParams:
    """Pivot shaft; m."""

    pivot_xy_m: tuple = (0.032, 0.0)
    radius_m: float = 1.5e-3
    inner_radius_m: float = 0.0
    foot_z_m: float = -6.0e-3
    top_z_m: float = 1.0e-3
    bb_lower_z_m: float = -4.0e-3
    bb_upper_z_m: float = 0.5e-3
    material: Material = STEEL
    max_element_m: float = 0.5e-3
    damping: RayleighDamping | None = RayleighDamping()

    def __post_init__(self):
        check_positive(self, "radius_m", "max_element_m")
        if not 0.0 <= self.inner_radius_m < self.radius_m:
            raise ValueError("PivotShaftParams.inner_radius_m must be >= 0 and below radius_m")
        _between(self, "bb_lower_z_m", self.foot_z_m, self.bb_upper_z_m)
        _between(self, "bb_upper_z_m", self.bb_lower_z_m, self.top_z_m)


@dataclass(frozen=True)
class PivotSleeveParams:
    """Pivot sleeve (cartridge outer tube carrying the actuator); m."""

    pivot_xy_m: tuple = (0.032, 0.0)
    inner_radius_m: float = 3.0e-3
    outer_radius_m: float = 4.0e-3
    bottom_z_m: float = -4.5e-3
    top_z_m: float = 1.0e-3
    bb_lower_z_m: float = -4.0e-3
    bb_upper_z_m: float = 0.5e-3
    haa_z_m: float = -0.68e-3
    material: Material = STEEL
    max_element_m: float = 0.5e-3
    damping: RayleighDamping | None = RayleighDamping()

    def __post_init__(self):
        check_positive(self, "inner_radius_m", "outer_radius_m", "max_element_m")
        if not self.inner_radius_m < self.outer_radius_m:
            raise ValueError("PivotSleeveParams.inner_radius_m must be below outer_radius_m")
        _between(self, "bb_lower_z_m", self.bottom_z_m, self.bb_upper_z_m)
        _between(self, "bb_upper_z_m", self.bb_lower_z_m, self.top_z_m)
        _between(self, "haa_z_m", self.bottom_z_m, self.top_z_m)
        if self.haa_z_m in (self.bb_lower_z_m, self.bb_upper_z_m):
            raise ValueError("PivotSleeveParams.haa_z_m must differ from the bearing heights")


def build_pivot_shaft(p: PivotShaftParams = PivotShaftParams()) -> Component:
    """Full FE model of the stationary pivot shaft (see module docstring)."""
    b = PartBuilder("shaft")
    named = {p.foot_z_m: "foot", p.bb_lower_z_m: "bb_lower", p.bb_upper_z_m: "bb_upper"}
    z = axis_grid([p.foot_z_m, p.top_z_m, *named], p.max_element_m)
    ids = axis_chain(b, "s", p.pivot_xy_m[0], p.pivot_xy_m[1], z, named)
    b.add_frames(ids[:-1], ids[1:], p.material, *tube_section(p.radius_m, p.inner_radius_m))
    return b.build({"base": [("foot", KINDS6)], "bb_upper": [("bb_upper", _BB)],
                    "bb_lower": [("bb_lower", _BB)]}, rotating=False, damping=p.damping)


def build_pivot_sleeve(p: PivotSleeveParams = PivotSleeveParams()) -> Component:
    """Full FE model of the rotating pivot sleeve (see module docstring)."""
    b = PartBuilder("sleeve")
    named = {p.bb_lower_z_m: "bb_lower", p.bb_upper_z_m: "bb_upper", p.haa_z_m: "haa"}
    z = axis_grid([p.bottom_z_m, p.top_z_m, *named], p.max_element_m)
    ids = axis_chain(b, "v", p.pivot_xy_m[0], p.pivot_xy_m[1], z, named)
    b.add_frames(ids[:-1], ids[1:], p.material, *tube_section(p.outer_radius_m, p.inner_radius_m))
    return b.build({"bb_upper": [("bb_upper", _BB)], "bb_lower": [("bb_lower", _BB)],
                    "haa": [("haa", KINDS6)]}, rotating=True, damping=p.damping)
