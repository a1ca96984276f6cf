"""hdd_sim_ros.core.airbearing.bpm: flight over bit-patterned media (reference chapters 5-6).

Workflow
--------
1. Describe the disk: a :class:`.homogenization.BitPattern` (islands: height, diameter,
   pitch; ``method`` complete | taylor | averaging; ``disk_motion`` moving | static), or a
   :class:`.zones.ZonedDisk` of patterned and smooth zones repeating around the disk.
2. :func:`.homogenization.effective_gap` turns it into what the Reynolds face
   coefficients ask for: a(h), t(h) (homogenized H^3 and Couette gap of the moving disk)
   and the mean-gap shift of the storage term, tabulated once per pattern; a zoned disk
   answers per point and time.
3. The steady solver, the transient solver and the slider dynamics take it through
   ``ReynoldsSetup.disk_pattern`` (``operating.disk_pattern`` / ``operating.disk_zones``
   of a design file).

Modules
-------
:mod:`.homogenization`
    The cell problems (eqs. 5.9-5.10, 5.16-5.17) of a lattice of islands, the moving-disk
    Couette gap, the averaging method (eqs. 5.4-5.5) and the effective-gap tables.
:mod:`.taylor`
    Taylor-expansion homogenization (eqs. 5.18-5.19): the cell problem differentiated to
    order n about a few expansion gaps.
:mod:`.zones`
    Zoned disks (data/servo sectors) moving under the slider.
"""
from hdd_sim_ros.core.airbearing.bpm.homogenization import BitPattern, EffectiveGap, effective_gap
from hdd_sim_ros.core.airbearing.bpm.zones import Zone, ZonedDisk, ZonedGap

__all__ = ["BitPattern", "EffectiveGap", "effective_gap", "Zone", "ZonedDisk", "ZonedGap"]
