"""Operating conditions of a flying slider: disk motion, air, suspension load (SI).

The contract between the geometry/importer side (which fills it from YAML or a CML
``run.dat``) and the solver side (Reynolds equation, flying attitude). Conventions follow
``shared/reference/cml_rail_format.md``: slider x from the leading edge (0) to the trailing
edge (L), y across the width (0..W), +y toward the disk OD.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from hdd_sim_ros.core.validate import require_positive

SLIP_MODELS = ("continuum", "first_order", "second_order", "fukui_kaneko")
"""Poiseuille flow factor models of the generalized Reynolds equation (reference eq. 2.24)."""

STANDARD_TEMPERATURE_C = 25.0
SEA_LEVEL_PRESSURE_PA = 101325.0


@dataclass(frozen=True)
class AirProperties:
    """Ambient air: pressure (Pa), mean free path at that pressure (m), viscosity (Pa s)."""

    ambient_pa: float = SEA_LEVEL_PRESSURE_PA
    mean_free_path_m: float = 68.6e-9
    viscosity_pa_s: float = 1.837e-5

    def __post_init__(self):
        for name in ("ambient_pa", "mean_free_path_m", "viscosity_pa_s"):
            require_positive(f"air.{name}", getattr(self, name))


@dataclass(frozen=True)
class OperatingConditions:
    """Where and how the slider flies.

    Parameters
    ----------
    rpm : disk speed (rev/min)
    radius_m : radial position of the slider centre (x = L/2, y = W/2) on the disk (m)
    skew_rad : skew angle (rad), CML's sign: > 0 sends the air toward -y, the ID
        (:mod:`..reynolds.disk_velocity`)
    preload_n : suspension preload pushing the slider toward the disk (N)
    load_offset_x_m, load_offset_y_m : load point relative to the slider centre (m)
    pitch_torque_nm, roll_torque_nm : static pitch and roll torques of the suspension (N m),
        CML's sign: > 0 tends to increase pitch (lift the leading edge) / roll
        (:mod:`..steady.attitude`)
    air : ambient air
    slip : one of :data:`SLIP_MODELS`
    disk_pattern : None (smooth disk) or a :class:`.bpm.BitPattern` (bit-patterned media;
        the gaps are then measured to the island tops)
    shear_moment : add the ABS shear force times the slider thickness (the pivot height)
        to the pitch and roll moments, as CML Air does (:class:`..steady.balance.ForceBalance`).
        The dataclass default is off (the pressure-only balance of the reference's
        equations, what the closed-form tests check); the design file
        (``operating.shear_moment``) and the CML importer default it on.
    """

    rpm: float
    radius_m: float
    skew_rad: float = 0.0
    preload_n: float = 0.0
    load_offset_x_m: float = 0.0
    load_offset_y_m: float = 0.0
    pitch_torque_nm: float = 0.0
    roll_torque_nm: float = 0.0
    air: AirProperties = AirProperties()
    slip: str = "fukui_kaneko"
    disk_pattern: object = None
    shear_moment: bool = False

    def __post_init__(self):
        for name in ("rpm", "radius_m"):
            require_positive(f"conditions.{name}", getattr(self, name))
        if self.preload_n < 0:
            raise ValueError(f"conditions.preload_n: must be >= 0, got {self.preload_n!r}")
        if not isinstance(self.shear_moment, bool):
            raise ValueError(f"conditions.shear_moment: must be true or false, got {self.shear_moment!r}")
        if self.slip not in SLIP_MODELS:
            raise ValueError(f"conditions.slip: {self.slip!r} unknown; valid: {', '.join(SLIP_MODELS)}")

    @property
    def omega_rad_s(self) -> float:
        return 2.0 * math.pi * self.rpm / 60.0
