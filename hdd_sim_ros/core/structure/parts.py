"""Parametric FE models of the drive's structural parts (dissertation sections 2.2.2-2.2.5).

Each builder takes a small frozen, validated parameter dataclass and returns the *full*
FE :class:`~.component.Component` (before Guyan reduction, :mod:`.guyan`) with named
interfaces. Default parameters describe one consistent 2.5-inch single-disk layout
(spindle axis at the origin, pivot at x = 32 mm, base-plate mid-plane at z = -6 mm, arm
plane at z = -0.68 mm), so interfaces that the assembly ties sit at matching positions.

======================  =================  ==========  =====================================
builder                 params             rotating    interfaces (kinds)
======================  =================  ==========  =====================================
:func:`build_hub`       HubParams          yes (I)     clamp (6), fdb_journal (ux uy),
                                                       fdb_thrust (uz rx ry)
:func:`build_housing`   HousingParams      no          fdb_journal, fdb_thrust, base (6)
:func:`build_base_plate` BasePlateParams   no          spindle (6), pivot (6)
:func:`build_pivot_shaft` PivotShaftParams no          base (6), bb_upper, bb_lower (ux uy uz)
:func:`build_pivot_sleeve` PivotSleeveParams yes (II)  bb_upper, bb_lower (ux uy uz), haa (6)
:func:`build_haa`       HAAParams          yes (II)    pivot (6), slider (6), tab (ux uy uz
                                                       rx ry)
======================  =================  ==========  =====================================

Workflow
--------
1. ``part = build_haa(HAAParams(hinge_thickness_m=...))``
2. ``masters = select_masters(part, 60)`` (interface DOFs always kept)
3. ``reduced = guyan_reduce(part, masters)``

Elements: :mod:`.frame_element` (shafts, sleeves, flexure), :mod:`.plate_element` (base
plate, arm, load beam); assembly, rigid links and supports: :mod:`.parts_builder`.
"""
from hdd_sim_ros.core.structure.parts_actuator import HAAParams, build_haa
from hdd_sim_ros.core.structure.parts_base import BASE_SUPPORTS, BasePlateParams, build_base_plate
from hdd_sim_ros.core.structure.parts_builder import ALUMINIUM, STAINLESS, STEEL, Material, RayleighDamping
from hdd_sim_ros.core.structure.parts_pivot import PivotShaftParams, PivotSleeveParams, build_pivot_shaft, build_pivot_sleeve
from hdd_sim_ros.core.structure.parts_spindle import HousingParams, HubParams, build_housing, build_hub

__all__ = ["HAAParams", "build_haa", "BASE_SUPPORTS", "BasePlateParams", "build_base_plate",
           "ALUMINIUM", "STAINLESS", "STEEL", "Material", "RayleighDamping",
           "PivotShaftParams", "PivotSleeveParams", "build_pivot_shaft", "build_pivot_sleeve",
           "HousingParams", "HubParams", "build_housing", "build_hub", "PART_BUILDERS"]

PART_BUILDERS = {
    "hub": (build_hub, HubParams),
    "housing": (build_housing, HousingParams),
    "base": (build_base_plate, BasePlateParams),
    "shaft": (build_pivot_shaft, PivotShaftParams),
    "sleeve": (build_pivot_sleeve, PivotSleeveParams),
    "haa": (build_haa, HAAParams),
}
"""Registry: part name -> (builder, parameter dataclass)."""
