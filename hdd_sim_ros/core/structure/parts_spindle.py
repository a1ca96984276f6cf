"""Spindle motor parts: rotating hub (with shaft) and stationary motor housing (section 2.2.2).

Both are frame-element models along the spindle axis (x = y = 0), the reference's
~100 000-DOF solid models replaced by beams (its eqs. 2.14-2.15 only need the reduced
matrices at the FDB, clamp and base DOFs).

Hub (rotating part I, ``rotating=True``)
    A solid shaft from the thrust bearing (``thrust_z_m``) up to ``hub_top_z_m``, carrying the
    journal-bearing nodes, plus a cylindrical hub cup (tube ``cup_inner_radius_m`` ..
    ``cup_outer_radius_m``) from ``cup_bottom_z_m`` up to the same top node, where it joins
    the shaft. The clamp flange (disk seat) is a rigid annulus (``clamp_radius_m`` inner to
    ``flange_outer_radius_m``, ``flange_thickness_m``) lumped as mass and inertia at the clamp
    node on the axis at z = 0, where the assembly ties the disk's clamp ring with rigid-ring
    kinematics. Interfaces: ``clamp`` (6 DOF at z = 0), ``fdb_journal`` (ux, uy at each
    journal), ``fdb_thrust`` (uz, rx, ry at the thrust plate).
Housing (stationary)
    A tube sleeve (``sleeve_inner_radius_m`` .. ``sleeve_outer_radius_m``) from its foot on the
    base plate (``foot_z_m``) to ``sleeve_top_z_m``, with nodes at the same journal and thrust
    heights as the hub; the stator mass (``stator_mass_kg``) is lumped at the stator height.
    Interfaces: ``fdb_journal``, ``fdb_thrust`` (same kinds as the hub) and ``base`` (6 DOF at
    the foot).

Simplifications: Euler-Bernoulli beams on one axis (radial dimensions enter only through
the section properties; the cup's radial compliance and the flange's bending are absent);
the FDB gap is not modelled here (the bearings couple hub and housing nodes at equal
heights); the parts are free (6 rigid-body modes each) until tied and coupled.

What drives what: the hub's rocking mode on the FDB is set mostly by the bearing stiffness
(not here) and the clamp/flange inertia; shaft radius and length drive the shaft bending;
the housing sleeve's section and height drive its rocking on the base.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hdd_sim_ros.core.structure.component import Component
from hdd_sim_ros.core.structure.parts_builder import (KINDS6, STEEL, Material, PartBuilder, RayleighDamping, axis_chain, axis_grid,
                            check_positive, tube_section)

__all__ = ["HubParams", "HousingParams", "build_hub", "build_housing"]


def _check_order(obj, lower: str, upper: str):
    if not getattr(obj, lower) < getattr(obj, upper):
        raise ValueError(f"{type(obj).__name__}: {lower} must be below {upper} "
                         f"({getattr(obj, lower)!r} >= {getattr(obj, upper)!r})")


@dataclass(frozen=True)
class HubParams:
    """Rotating hub with shaft; lengths in m, z in the drive frame (disk mid-plane z = 0)."""

    shaft_radius_m: float = 1.25e-3
    thrust_z_m: float = -5.0e-3
    journal_z_m: tuple = (-4.0e-3, -2.0e-3)
    hub_top_z_m: float = 1.0e-3
    cup_bottom_z_m: float = -3.0e-3
    cup_inner_radius_m: float = 8.0e-3
    cup_outer_radius_m: float = 10.0e-3
    clamp_radius_m: float = 10.0e-3
    flange_outer_radius_m: float = 11.5e-3
    flange_thickness_m: float = 1.0e-3
    material: Material = STEEL
    max_element_m: float = 0.5e-3
    damping: RayleighDamping | None = RayleighDamping()

    def __post_init__(self):
        check_positive(self, "shaft_radius_m", "cup_inner_radius_m", "cup_outer_radius_m",
                       "clamp_radius_m", "flange_thickness_m", "max_element_m")
        _check_order(self, "cup_inner_radius_m", "cup_outer_radius_m")
        _check_order(self, "clamp_radius_m", "flange_outer_radius_m")
        _check_order(self, "thrust_z_m", "hub_top_z_m")
        _check_order(self, "cup_bottom_z_m", "hub_top_z_m")
        if not self.cup_bottom_z_m < 0.0 < self.hub_top_z_m:
            raise ValueError("HubParams: the clamp (z = 0) must lie between cup_bottom_z_m and hub_top_z_m")
        for z in self.journal_z_m:
            if not self.thrust_z_m < z < self.hub_top_z_m:
                raise ValueError(f"HubParams.journal_z_m: {z!r} must lie between thrust_z_m and hub_top_z_m")


@dataclass(frozen=True)
class HousingParams:
    """Stationary motor housing (sleeve around the shaft); m, kg."""

    sleeve_inner_radius_m: float = 1.3e-3
    sleeve_outer_radius_m: float = 3.0e-3
    foot_z_m: float = -6.0e-3
    sleeve_top_z_m: float = -1.5e-3
    thrust_z_m: float = -5.0e-3
    journal_z_m: tuple = (-4.0e-3, -2.0e-3)
    stator_z_m: float = -3.5e-3
    stator_mass_kg: float = 2.0e-3
    material: Material = STEEL
    max_element_m: float = 0.5e-3
    damping: RayleighDamping | None = RayleighDamping()

    def __post_init__(self):
        check_positive(self, "sleeve_inner_radius_m", "sleeve_outer_radius_m", "max_element_m")
        _check_order(self, "sleeve_inner_radius_m", "sleeve_outer_radius_m")
        _check_order(self, "foot_z_m", "sleeve_top_z_m")
        if not (np.isfinite(self.stator_mass_kg) and self.stator_mass_kg >= 0):
            raise ValueError(f"HousingParams.stator_mass_kg must be >= 0 kg, got {self.stator_mass_kg!r}")
        for f in ("thrust_z_m", "stator_z_m"):
            z = getattr(self, f)
            if not self.foot_z_m < z <= self.sleeve_top_z_m:
                raise ValueError(f"HousingParams.{f} must lie between foot_z_m and sleeve_top_z_m")
        for z in self.journal_z_m:
            if not self.foot_z_m < z <= self.sleeve_top_z_m:
                raise ValueError(f"HousingParams.journal_z_m: {z!r} must lie between foot_z_m and sleeve_top_z_m")


def _journal_names(zs):
    return {float(z): f"journal{i + 1}" for i, z in enumerate(zs)}


def build_hub(p: HubParams = HubParams()) -> Component:
    """Full FE model of the rotating hub (see module docstring). Returns a Component."""
    b = PartBuilder("hub")
    named = {p.thrust_z_m: "thrust", p.hub_top_z_m: "top", **_journal_names(p.journal_z_m)}
    z_shaft = axis_grid([p.thrust_z_m, p.hub_top_z_m, *p.journal_z_m], p.max_element_m)
    shaft = axis_chain(b, "s", 0.0, 0.0, z_shaft, named)
    b.add_frames(shaft[:-1], shaft[1:], p.material, *tube_section(p.shaft_radius_m))
    z_cup = axis_grid([p.cup_bottom_z_m, 0.0, p.hub_top_z_m], p.max_element_m)[:-1]
    cup = np.append(axis_chain(b, "c", 0.0, 0.0, z_cup, {0.0: "clamp"}), b.node("top"))
    b.add_frames(cup[:-1], cup[1:], p.material, *tube_section(p.cup_outer_radius_m, p.cup_inner_radius_m))
    # rigid clamp flange: annulus clamp_radius .. flange_outer_radius, lumped at the clamp node
    ri, ro, t = p.clamp_radius_m, p.flange_outer_radius_m, p.flange_thickness_m
    m = p.material.rho_kg_m3 * np.pi * (ro**2 - ri**2) * t
    izz = 0.5 * m * (ro**2 + ri**2)
    ixx = 0.5 * izz + m * t**2 / 12.0
    b.add_mass(b.node("clamp"), np.diag([m, m, m, ixx, ixx, izz]))
    journals = [(n, ("ux", "uy")) for n in _journal_names(p.journal_z_m).values()]
    return b.build({"clamp": [("clamp", KINDS6)], "fdb_journal": journals,
                    "fdb_thrust": [("thrust", ("uz", "rx", "ry"))]}, rotating=True, damping=p.damping)


def build_housing(p: HousingParams = HousingParams()) -> Component:
    """Full FE model of the stationary motor housing (see module docstring)."""
    b = PartBuilder("housing")
    named = {p.foot_z_m: "foot", p.thrust_z_m: "thrust", **_journal_names(p.journal_z_m)}
    if p.stator_z_m not in named:
        named[p.stator_z_m] = "stator"
    z = axis_grid([p.foot_z_m, p.sleeve_top_z_m, p.thrust_z_m, p.stator_z_m, *p.journal_z_m], p.max_element_m)
    ids = axis_chain(b, "h", 0.0, 0.0, z, named)
    b.add_frames(ids[:-1], ids[1:], p.material, *tube_section(p.sleeve_outer_radius_m, p.sleeve_inner_radius_m))
    if p.stator_mass_kg > 0:
        b.add_mass(b.node(named[p.stator_z_m]), np.diag([p.stator_mass_kg] * 3 + [0.0] * 3))
    journals = [(n, ("ux", "uy")) for n in _journal_names(p.journal_z_m).values()]
    return b.build({"fdb_journal": journals, "fdb_thrust": [("thrust", ("uz", "rx", "ry"))],
                    "base": [("foot", KINDS6)]}, rotating=False, damping=p.damping)
