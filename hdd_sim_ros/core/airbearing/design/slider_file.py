"""Slider design files (YAML, units in the key names) <-> SliderCase (SI dataclasses).

The format is documented in ``config/sliders/README.md``. Loading validates every key: an
unknown key names its section and lists the valid ones, a missing required key names its
path, and the geometry checks (polygons, depths, taper) name the rail and field.

Workflow: ``load_slider(path, overrides)`` -> read YAML -> apply dotted overrides (the CLI's
``--set operating.rpm=7200``) -> check keys per section -> convert units -> build
:class:`SliderGeometry`, :class:`OperatingConditions`, :class:`InterfaceForces` and the
solver option dict -> :class:`SliderCase`. ``save_slider(case, path)`` writes the inverse.
"""
from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from hdd_sim_ros.core.config import (OPTIONAL, REQUIRED, ConfigError, Field, Section, apply_assignments,
                                     read_yaml)
from hdd_sim_ros.units import M_PER_MM, M_PER_NM, M_PER_UM, RAD_PER_URAD, STANDARD_GRAVITY_M_S2
from hdd_sim_ros.core.validate import require_positive
from hdd_sim_ros.core.airbearing.bpm.homogenization import DISK_MOTIONS, MAX_TAYLOR_ORDER, METHODS, BitPattern
from hdd_sim_ros.core.airbearing.bpm.zones import Zone, ZonedDisk
from hdd_sim_ros.core.airbearing.design.conditions import SEA_LEVEL_PRESSURE_PA, SLIP_MODELS, STANDARD_TEMPERATURE_C, AirProperties, OperatingConditions
from hdd_sim_ros.core.airbearing.design.geometry import BUMP_SHAPES, BumpProtrusion, MapProtrusion, Rail, SliderGeometry, WallProfile
from hdd_sim_ros.core.airbearing.reynolds.cut_faces import CUT_FACES
from hdd_sim_ros.core.airbearing.reynolds.interface_forces import InterfaceForces

# Standard-air constants (CML Air convention, shared/reference/cml_rail_format.md); not in units.py.
GAS_CONSTANT_J_MOL_K = 8.314462618          # R, CODATA 2018
AVOGADRO_PER_MOL = 6.02214076e23            # N_A, SI 2019 exact
AIR_MOLECULE_DIAMETER_M = 3.65e-10          # d of the mean-free-path formula (CML note)
SUTHERLAND_C1 = 1.458e-6                    # Pa s K^-1/2, Sutherland's law for air
SUTHERLAND_S_K = 110.4                      # K
ZERO_CELSIUS_K = 273.15

SHEAR_MOMENT_DEFAULT = True
"""``operating.shear_moment`` when a design file says nothing: on, as CML Air (issue 12)."""

KG_PER_GRAM = 1.0e-3
NM_PER_UNM = 1.0e-6                         # 1 uN m = 1e-6 N m


def standard_air(temperature_c: float = STANDARD_TEMPERATURE_C, ambient_pa: float = SEA_LEVEL_PRESSURE_PA) -> AirProperties:
    """Air at ``temperature_c`` (deg C): Sutherland viscosity and kinetic mean free path.

    mu = 1.458e-6 T^1.5 / (T + 110.4); lambda = R T / (sqrt(2) pi d^2 N_A p0), d = 3.65e-10 m
    (CML Air's standard air; 1.837e-5 Pa s and 68.6 nm at 25 C, 101325 Pa).
    """
    if not (isinstance(temperature_c, (int, float)) and math.isfinite(temperature_c) and temperature_c > -ZERO_CELSIUS_K):
        raise ValueError(f"operating.air.temperature_c: must be a temperature above absolute zero, got {temperature_c!r}")
    T = temperature_c + ZERO_CELSIUS_K
    mu = SUTHERLAND_C1 * T ** 1.5 / (T + SUTHERLAND_S_K)
    mfp = GAS_CONSTANT_J_MOL_K * T / (math.sqrt(2.0) * math.pi * AIR_MOLECULE_DIAMETER_M ** 2 * AVOGADRO_PER_MOL * ambient_pa)
    return AirProperties(ambient_pa=ambient_pa, mean_free_path_m=mfp, viscosity_pa_s=mu)


@dataclass(frozen=True)
class SliderCase:
    """A slider design at an operating point.

    geometry : SliderGeometry; conditions : OperatingConditions;
    forces : InterfaceForces or None (air bearing only);
    solver : dict of solver options in SI (keys :data:`SOLVER_KEYS`, only those given);
    name : design name; source : the file(s) it came from.
    """

    geometry: SliderGeometry
    conditions: OperatingConditions
    forces: InterfaceForces | None = None
    solver: dict = field(default_factory=dict)
    name: str = ""
    source: str = ""


# -- schema: one Section per part of the file (hdd_sim_ros.core.config) ------------------------
def _f(name, kind, required=False, minimum=None, exclusive=False, choices=(), maximum=None):
    return Field(name, kind, REQUIRED if required else OPTIONAL, minimum, exclusive, choices, maximum=maximum)


def _section(name, *fields):
    return Section(name, fields)


SOLVER_PRESETS = {
    # the local adaptive mesh, its finest level 513-equivalent on two levels: within 0.3 % of
    # the grid-converged FH where that is known (pico taper-flat, tfc3; config/sliders/README.md,
    # accuracy); a case it does not model (a bit-patterned disk) flies "graded"
    "accurate": {"nx": 513, "ny": 513, "scheme": "tvd", "grid": "local", "criterion": "pressure+geometry",
                 "ratio": 0.02, "levels": 2},
    # the tensor grid graded toward the edges of both criteria (the accurate preset until
    # issue 12's local mesh): 2-3x faster; -0.3 % on the pico, -3.4 % on tfc3
    "graded": {"nx": 193, "ny": 193, "scheme": "tvd", "grid": "adaptive"},
    # the former defaults: 3-10x faster, FH 1-3 % off and not a convergent family
    "fast": {"nx": 129, "ny": 129, "scheme": "power_law", "grid": "uniform"},
    "coarse": {"nx": 65, "ny": 65, "scheme": "power_law", "grid": "uniform"},
}
"""Named solver settings (``solver.preset``); keys given in the file win over the preset's."""
DEFAULT_PRESET = "accurate"
"""The preset of a design (or CML import) that names none: accurate by default (issue 12)."""
TENSOR_PRESET = "graded"
"""What a preset's local mesh becomes for a case the local mesh does not model (fly.py)."""
LOCAL_MESH_KEYS = ("criterion", "ratio", "levels", "cut_faces")
"""Solver keys of the local mesh alone (``grid: local``)."""
SOLVER_CHOICES = {"scheme": ("power_law", "tvd", "fromm", "exponential"), "grid": ("uniform", "adaptive", "local"),
                  "preset": tuple(SOLVER_PRESETS), "criterion": ("pressure", "geometry", "pressure+geometry"),
                  "cut_faces": CUT_FACES}
"""Valid values of the solver's string options (flux scheme of reynolds.py; grid family)."""

_F, _I, _B, _S, _L, _M = "float", "int", "bool", "str", "list", "map"
SCHEMA = {s.name: s for s in (
    _section("", _f("name", _S), _f("description", _S), _f("slider", _M, True), _f("rails", _L, True),
             _f("walls", _M), _f("tfc", _M), _f("operating", _M, True), _f("interface_forces", _M), _f("solver", _M)),
    _section("slider", _f("length_mm", _F, True, 0, True), _f("width_mm", _F, True, 0, True),
             _f("thickness_mm", _F, True, 0, True), _f("taper_length_mm", _F, minimum=0),
             _f("taper_angle_urad", _F, minimum=0), _f("base_recess_um", _F, minimum=0),
             _f("crown_nm", _F), _f("camber_nm", _F), _f("twist_nm", _F), _f("points_of_interest_mm", _L)),
    _section("rails[]", _f("name", _S), _f("polygon_mm", _L, True), _f("depth_um", _F, minimum=0),
             _f("plane_depths_um", _L), _f("edge_walls", "any")),
    _section("walls.*", _f("distance_um", _L, True), _f("recess_um", _L, True)),
    _section("tfc", _f("shape", _S, choices=BUMP_SHAPES), _f("peak_nm", _F), _f("center_mm", _L),
             _f("radius_um", _L), _f("map", _M)),
    _section("tfc.map", _f("x_mm", _L, True), _f("y_mm", _L, True), _f("height_nm", _L, True)),
    _section("operating", _f("rpm", _F, True, 0, True), _f("radius_mm", _F, True, 0, True), _f("skew_deg", _F),
             _f("preload_gf", _F, True, 0), _f("load_offset_x_mm", _F), _f("load_offset_y_mm", _F),
             _f("pitch_torque_unm", _F), _f("roll_torque_unm", _F), _f("slip", _S, choices=SLIP_MODELS),
             _f("air", _M), _f("disk_pattern", _M), _f("disk_zones", _L), _f("shear_moment", _B)),
    _section("operating.disk_pattern", _f("height_nm", _F, True, 0), _f("island_diameter_nm", _F, True, 0, True),
             _f("pitch_nm", _F, True, 0, True), _f("method", _S, choices=METHODS),
             _f("taylor_order", _I, minimum=0, maximum=MAX_TAYLOR_ORDER), _f("disk_motion", _S, choices=DISK_MOTIONS)),
    _section("operating.disk_zones[]", _f("wedge_deg", _F, True, 0, True), _f("pattern", _M), _f("name", _S)),
    _section("operating.air", _f("standard_air", _B), _f("temperature_c", _F, minimum=-ZERO_CELSIUS_K, exclusive=True),
             _f("ambient_kpa", _F, minimum=0, exclusive=True), _f("mean_free_path_nm", _F, minimum=0, exclusive=True),
             _f("viscosity_pa_s", _F, minimum=0, exclusive=True)),
    _section("interface_forces", _f("intermolecular", _B), _f("hamaker_a_j", _F, minimum=0),
             _f("hamaker_b_jm6", _F, minimum=0), _f("electrostatic", _B), _f("voltage_v", _F),
             _f("dielectric_constant", _F, minimum=0, exclusive=True), _f("contact", _B),
             _f("asperity_sigma_nm", _F, minimum=0, exclusive=True),
             _f("asperity_density_per_um2", _F, minimum=0, exclusive=True),
             _f("asperity_radius_nm", _F, minimum=0, exclusive=True),
             _f("composite_modulus_gpa", _F, minimum=0, exclusive=True), _f("min_gap_nm", _F, minimum=0, exclusive=True)),
    _section("solver", _f("nx", _I, minimum=3), _f("ny", _I, minimum=3), _f("initial_fh_nm", _F, minimum=0, exclusive=True),
             _f("initial_pitch_urad", _F), _f("initial_roll_urad", _F),
             _f("equilibrium_tolerance", _F, minimum=0, exclusive=True),
             _f("reynolds_tolerance", _F, minimum=0, exclusive=True),
             _f("scheme", _S, choices=SOLVER_CHOICES["scheme"]), _f("grid", _S, choices=SOLVER_CHOICES["grid"]),
             _f("preset", _S, choices=SOLVER_CHOICES["preset"]),
             _f("criterion", _S, choices=SOLVER_CHOICES["criterion"]), _f("ratio", _F, minimum=0, exclusive=True),
             _f("levels", _I, minimum=1), _f("cut_faces", _S, choices=SOLVER_CHOICES["cut_faces"])),
)}
"""Section name -> :class:`~hdd_sim_ros.core.config.schema.Section` of the design file
(``rails[]``: each rail; ``walls.*``: each wall profile)."""
SOLVER_KEYS = {"nx": ("nx", 1), "ny": ("ny", 1), "initial_fh_nm": ("initial_fh_m", M_PER_NM),
               "initial_pitch_urad": ("initial_pitch_rad", RAD_PER_URAD),
               "initial_roll_urad": ("initial_roll_rad", RAD_PER_URAD),
               "equilibrium_tolerance": ("equilibrium_tolerance", 1), "reynolds_tolerance": ("reynolds_tolerance", 1),
               "scheme": ("scheme", 1), "grid": ("grid", 1), "preset": ("preset", 1),
               "criterion": ("criterion", 1), "ratio": ("ratio", 1), "levels": ("levels", 1),
               "cut_faces": ("cut_faces", 1)}
"""YAML solver key -> (SI key in SliderCase.solver, factor)."""
FORCE_KEYS = {"intermolecular": ("intermolecular", None), "hamaker_a_j": ("hamaker_a_j", 1.0),
              "hamaker_b_jm6": ("hamaker_b_jm6", 1.0), "electrostatic": ("electrostatic", None),
              "voltage_v": ("voltage_v", 1.0), "dielectric_constant": ("dielectric_constant", 1.0),
              "contact": ("contact", None), "asperity_sigma_nm": ("asperity_sigma_m", M_PER_NM),
              "asperity_density_per_um2": ("asperity_density_per_m2", 1.0 / M_PER_UM ** 2),
              "asperity_radius_nm": ("asperity_radius_m", M_PER_NM),
              "composite_modulus_gpa": ("composite_modulus_pa", 1.0e9), "min_gap_nm": ("min_gap_m", M_PER_NM)}


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _check_section(body, section: str, path: str) -> dict:
    """``body`` checked against :data:`SCHEMA` ``[section]``, errors named by ``path``."""
    return SCHEMA[section].parse(body, prefix=path)


def _points(value, where, n=None):
    ok = isinstance(value, list) and all(
        isinstance(p, list) and len(p) == 2 and all(_is_number(c) for c in p) for p in value)
    if not ok or (n is not None and len(value) != n):
        raise ValueError(f"{where}: must be a list of [x, y] number pairs, e.g. [[0.1, 0.2], [0.3, 0.2], ...]")
    return value


def _numbers(value, where, n=None):
    if not (isinstance(value, list) and all(_is_number(c) for c in value)) or (n is not None and len(value) != n):
        raise ValueError(f"{where}: must be a list of {n if n else ''} numbers".replace("  ", " "))
    return [float(c) for c in value]


def apply_overrides(raw: dict, overrides) -> dict:
    """Copy of the raw YAML dict with dotted-key overrides applied (``rails[1].depth_um``):
    :func:`hdd_sim_ros.core.config.apply_assignments`, the one applier of every file."""
    return apply_assignments(raw, overrides, "operating.rpm=7200")


def _geometry(raw: dict) -> SliderGeometry:
    s = _check_section(raw["slider"], "slider", "slider")
    if s.get("taper_length_mm", 0.0) > s["length_mm"]:
        raise ConfigError(f"slider.taper_length_mm: {s['taper_length_mm']:g} mm exceeds slider.length_mm "
                          f"{s['length_mm']:g} mm; shorten the taper", "slider.taper_length_mm")
    walls = []
    for wname, w in (raw.get("walls") or {}).items():
        _check_section(w, "walls.*", f"walls.{wname}")
        walls.append(WallProfile(str(wname), tuple(d * M_PER_UM for d in _numbers(w["distance_um"], f"walls.{wname}.distance_um")),
                                 tuple(d * M_PER_UM for d in _numbers(w["recess_um"], f"walls.{wname}.recess_um"))))
    rails = []
    for i, r in enumerate(raw["rails"]):
        where = f"rails[{i}]"
        _check_section(r, "rails[]", where)
        verts = tuple((x * M_PER_MM, y * M_PER_MM) for x, y in _points(r["polygon_mm"], f"{where}.polygon_mm"))
        if ("depth_um" in r) == ("plane_depths_um" in r):
            raise ValueError(f"{where}: give exactly one of depth_um or plane_depths_um ([d1, d2, d3] at the first three vertices)")
        plane = r.get("plane_depths_um")
        plane = None if plane is None else tuple(d * M_PER_UM for d in _numbers(plane, f"{where}.plane_depths_um", 3))
        ew = r.get("edge_walls")
        if isinstance(ew, str):
            ew = (ew,) * len(verts)
        elif isinstance(ew, list):
            if not all(e is None or isinstance(e, str) for e in ew):
                raise ValueError(f"{where}.edge_walls: list entries must be wall names or null")
            ew = tuple(ew)
        elif ew is not None:
            raise ValueError(f"{where}.edge_walls: a wall name (all edges) or a list of names/null per vertex")
        rails.append(Rail(r.get("name", f"rail{i}"), verts,
                          None if "depth_um" not in r else r["depth_um"] * M_PER_UM, plane, ew))
    poi = tuple((x * M_PER_MM, y * M_PER_MM) for x, y in _points(s.get("points_of_interest_mm", []),
                                                                   "slider.points_of_interest_mm"))
    return SliderGeometry(
        length_m=s["length_mm"] * M_PER_MM, width_m=s["width_mm"] * M_PER_MM, thickness_m=s["thickness_mm"] * M_PER_MM,
        rails=tuple(rails), walls=tuple(walls), taper_length_m=s.get("taper_length_mm", 0.0) * M_PER_MM,
        taper_angle_rad=s.get("taper_angle_urad", 0.0) * RAD_PER_URAD, base_recess_m=s.get("base_recess_um", 0.0) * M_PER_UM,
        crown_m=s.get("crown_nm", 0.0) * M_PER_NM, camber_m=s.get("camber_nm", 0.0) * M_PER_NM,
        twist_m=s.get("twist_nm", 0.0) * M_PER_NM, protrusion=_protrusion(raw.get("tfc")),
        points_of_interest_m=poi, name=str(raw.get("name", "")))


def _protrusion(t):
    if t is None:
        return None
    _check_section(t, "tfc", "tfc")
    if "map" in t:
        if set(t) != {"map"}:
            raise ValueError("tfc: give either map or the bump keys (shape, peak_nm, center_mm, radius_um), not both")
        m = t["map"]
        _check_section(m, "tfc.map", "tfc.map")
        rows = m["height_nm"]
        if not all(isinstance(row, list) for row in rows):
            raise ValueError("tfc.map.height_nm: must be a list of rows (one per y value) of numbers")
        return MapProtrusion(tuple(v * M_PER_MM for v in _numbers(m["x_mm"], "tfc.map.x_mm")),
                             tuple(v * M_PER_MM for v in _numbers(m["y_mm"], "tfc.map.y_mm")),
                             tuple(tuple(v * M_PER_NM for v in _numbers(row, "tfc.map.height_nm[]")) for row in rows))
    for key in ("peak_nm", "center_mm", "radius_um"):
        if key not in t:
            raise ValueError(f"tfc.{key}: required key missing (or give tfc.map)")
    shape = t.get("shape", "gaussian")
    if shape not in BUMP_SHAPES:
        raise ValueError(f"tfc.shape: {shape!r} unknown; valid: {', '.join(BUMP_SHAPES)}")
    cx, cy = _numbers(t["center_mm"], "tfc.center_mm", 2)
    rx, ry = _numbers(t["radius_um"], "tfc.radius_um", 2)
    return BumpProtrusion(t["peak_nm"] * M_PER_NM, cx * M_PER_MM, cy * M_PER_MM, rx * M_PER_UM, ry * M_PER_UM, shape)


def _conditions(o: dict) -> OperatingConditions:
    _check_section(o, "operating", "operating")
    a = o.get("air", {})
    _check_section(a, "operating.air", "operating.air")
    explicit = [k for k in ("mean_free_path_nm", "viscosity_pa_s") if k in a]
    if a.get("standard_air", not explicit):
        if explicit:
            raise ValueError(f"operating.air: standard_air computes {', '.join(explicit)}; "
                             "remove them or set standard_air: false")
        air = standard_air(a.get("temperature_c", STANDARD_TEMPERATURE_C), a.get("ambient_kpa", SEA_LEVEL_PRESSURE_PA / 1e3) * 1e3)
    else:
        for k in ("ambient_kpa", "mean_free_path_nm", "viscosity_pa_s"):
            if k not in a:
                raise ValueError(f"operating.air.{k}: required when standard_air is false")
        if "temperature_c" in a:
            raise ValueError("operating.air.temperature_c: only used with standard_air: true")
        air = AirProperties(a["ambient_kpa"] * 1e3, a["mean_free_path_nm"] * M_PER_NM, float(a["viscosity_pa_s"]))
    slip = o.get("slip", "fukui_kaneko")
    if slip not in SLIP_MODELS:
        raise ValueError(f"operating.slip: {slip!r} unknown; valid: {', '.join(SLIP_MODELS)}")
    pattern = _disk_pattern(o["disk_pattern"], "operating.disk_pattern") if "disk_pattern" in o else None
    if "disk_zones" in o and pattern is not None:
        raise ValueError("operating.disk_zones: give either disk_pattern (one pattern everywhere) or disk_zones, not both")
    return OperatingConditions(
        rpm=float(o["rpm"]), radius_m=o["radius_mm"] * M_PER_MM, skew_rad=math.radians(o.get("skew_deg", 0.0)),
        preload_n=o["preload_gf"] * KG_PER_GRAM * STANDARD_GRAVITY_M_S2,
        load_offset_x_m=o.get("load_offset_x_mm", 0.0) * M_PER_MM, load_offset_y_m=o.get("load_offset_y_mm", 0.0) * M_PER_MM,
        pitch_torque_nm=o.get("pitch_torque_unm", 0.0) * NM_PER_UNM, roll_torque_nm=o.get("roll_torque_unm", 0.0) * NM_PER_UNM,
        air=air, slip=slip, disk_pattern=pattern, shear_moment=o.get("shear_moment", SHEAR_MOMENT_DEFAULT))


def _disk_pattern(b, where: str) -> BitPattern:
    """A BitPattern from a ``disk_pattern`` mapping at ``where`` (errors name the field)."""
    _check_section(b, "operating.disk_pattern", where)
    if not (b["height_nm"] >= 0 and math.isfinite(b["height_nm"])):
        raise ValueError(f"{where}.height_nm: must be >= 0 (0: a smooth disk), got {b['height_nm']!r}")
    for key in ("island_diameter_nm", "pitch_nm"):
        require_positive(f"{where}.{key}", b[key])
    if b["island_diameter_nm"] > b["pitch_nm"]:
        raise ValueError(f"{where}.island_diameter_nm: {b['island_diameter_nm']!r} exceeds "
                         f"pitch_nm {b['pitch_nm']!r} (islands would overlap)")
    method = b.get("method", "complete")
    if method not in METHODS:
        raise ValueError(f"{where}.method: {method!r} unknown; valid: {', '.join(METHODS)}")
    motion = b.get("disk_motion", "moving")
    if motion not in DISK_MOTIONS:
        raise ValueError(f"{where}.disk_motion: {motion!r} unknown; valid: {', '.join(DISK_MOTIONS)}")
    order = b.get("taylor_order", 4)
    if not 0 <= order <= MAX_TAYLOR_ORDER:
        raise ValueError(f"{where}.taylor_order: must be 0..{MAX_TAYLOR_ORDER}, got {order!r}")
    if "taylor_order" in b and method != "taylor":
        raise ValueError(f"{where}.taylor_order: only used with method: taylor (method is {method!r})")
    return BitPattern(b["height_nm"] * M_PER_NM, b["island_diameter_nm"] * M_PER_NM, b["pitch_nm"] * M_PER_NM,
                      method=method, taylor_order=int(order), disk_motion=motion)


def _pattern_dict(b: BitPattern) -> dict:
    nm = 1.0 / M_PER_NM
    out = {"height_nm": b.height_m * nm, "island_diameter_nm": b.diameter_m * nm, "pitch_nm": b.pitch_m * nm}
    if b.method != "complete":
        out["method"] = b.method
    if b.method == "taylor":
        out["taylor_order"] = b.taylor_order
    if b.disk_motion != "moving":
        out["disk_motion"] = b.disk_motion
    return out


def _disk_zones(zones, geometry, conditions) -> ZonedDisk:
    """A ZonedDisk from the ``operating.disk_zones`` list, seen from this slider's frame."""
    if not isinstance(zones, list) or not zones:
        raise ValueError("operating.disk_zones: must be a non-empty list of zones "
                         "({wedge_deg: ..., pattern: {...}} or {wedge_deg: ...} for a smooth zone)")
    out = []
    for k, z in enumerate(zones):
        where = f"operating.disk_zones[{k}]"
        _check_section(z, "operating.disk_zones[]", where)
        if not (math.isfinite(z["wedge_deg"]) and z["wedge_deg"] > 0):
            raise ValueError(f"{where}.wedge_deg: must be > 0 (a zone of zero width), got {z['wedge_deg']!r}")
        pattern = _disk_pattern(z["pattern"], f"{where}.pattern") if "pattern" in z else None
        out.append(Zone(math.radians(z["wedge_deg"]), pattern, str(z.get("name", ""))))
    return ZonedDisk(tuple(out), geometry.length_m, geometry.width_m, conditions.radius_m, conditions.skew_rad,
                     conditions.omega_rad_s)


FILE_NAMES = [(re.compile(pattern), name) for pattern, name in (
    (r"\.polygon\b(?!_)", ".polygon_mm"), (r"\.plane_depths\b(?!_)", ".plane_depths_um"),
    (r"\.depth\b(?!_)", ".depth_um"), (r"\.distance\b(?!_)", ".distance_um"), (r"\.recess\b(?!_)", ".recess_um"),
    (r"\btfc\.map\.height\b(?!_)", "tfc.map.height_nm"), (r"\bslider\.(length|width|thickness)_m\b", r"slider.\1_mm"),
    (r"\bconditions\.(rpm|slip|shear_moment)\b", r"operating.\1"), (r"\bconditions\.radius_m\b", "operating.radius_mm"))]
"""The geometry's SI names in its messages -> the design file's names (``rails[0].polygon`` ->
``rails[0].polygon_mm``): the file's ranges are checked first, these are the checks that need
the whole design (polygons, planes, walls)."""


def case_from_dict(raw: dict, source: str = "") -> SliderCase:
    """Validated SliderCase from an already parsed YAML mapping; messages name the file's keys."""
    try:
        return _case_from_dict(raw, source)
    except ConfigError:
        raise
    except ValueError as exc:
        text = str(exc)
        for pattern, name in FILE_NAMES:
            text = pattern.sub(name, text)
        raise ConfigError(text) from None


def _case_from_dict(raw: dict, source: str = "") -> SliderCase:
    _check_section(raw, "", "")
    geometry = _geometry(raw)
    conditions = _conditions(raw["operating"])
    if "disk_zones" in raw["operating"]:
        conditions = dataclasses.replace(conditions, disk_pattern=_disk_zones(raw["operating"]["disk_zones"],
                                                                              geometry, conditions))
    forces = None
    if "interface_forces" in raw:
        f = raw["interface_forces"]
        _check_section(f, "interface_forces", "interface_forces")
        forces = InterfaceForces(**{FORCE_KEYS[k][0]: (v if FORCE_KEYS[k][1] is None else v * FORCE_KEYS[k][1])
                                    for k, v in f.items()})
    solver = {}
    if "solver" in raw:
        for k, v in _check_section(raw["solver"], "solver", "solver").items():
            if k == "ratio" and not v < 1:   # grid: local (reference eq. 7.13)
                raise ValueError(f"solver.ratio: must be in (0, 1), got {v}")
            si, factor = SOLVER_KEYS[k]
            solver[si] = v * factor if factor != 1 else v
    case = SliderCase(geometry, conditions, forces, solver, str(raw.get("name", geometry.name)), source)
    solver_settings(case)   # the preset and the grid it resolves to must fit the case
    return case


def why_not_local(case) -> str:
    """Why the local mesh cannot fly ``case`` ("" if it can)."""
    if getattr(case.conditions, "disk_pattern", None) is not None:
        return "a bit-patterned disk"
    return ""


def solver_settings(case, tensor: bool = False) -> dict:
    """The case's solver options over its preset's (``accurate`` unless it names one).

    A preset's local mesh becomes the ``graded`` preset for a case the local mesh does not
    model (:func:`why_not_local`) and for a caller that needs a tensor grid (``tensor``: the
    transient film); a local mesh the case asks for itself (``grid: local``) is refused for
    the former (ValueError naming the field) and for the latter flies the graded grid with
    the case's other keys."""
    s = dict(case.solver or {})
    name = s.pop("preset", DEFAULT_PRESET)
    if name not in SOLVER_PRESETS:
        raise ValueError(f"solver.preset: {name!r} unknown; valid: {', '.join(SOLVER_PRESETS)}")
    why = why_not_local(case)
    if why and not tensor:
        if s.get("grid") == "local":
            raise ValueError(f"solver.grid: local does not model {why}; use grid: adaptive (or preset {TENSOR_PRESET})")
        given = [k for k in LOCAL_MESH_KEYS if k in s]
        if given and "grid" not in s and SOLVER_PRESETS[name].get("grid") == "local":
            raise ValueError(f"solver.{given[0]}: an option of the local mesh, but {why} flies on the tensor "
                             f"grid (preset {TENSOR_PRESET}); remove it")
    settings = {**SOLVER_PRESETS[name], **s}
    if settings.get("grid") == "local" and (why or tensor):
        kept = {k: v for k, v in s.items() if k not in LOCAL_MESH_KEYS and k != "grid"}
        settings = {**SOLVER_PRESETS[TENSOR_PRESET], **kept}
    return settings


def load_slider(path, overrides: dict | None = None) -> SliderCase:
    """Read a slider YAML file, apply ``overrides`` ({"operating.rpm": 7200, ...}), validate."""
    path = Path(path)
    raw = read_yaml(path, "slider file")
    try:
        return case_from_dict(apply_overrides(raw, overrides), str(path))
    except ValueError as exc:
        raise ConfigError(f"slider file {path}: {exc}", getattr(exc, "field", None)) from None


def case_to_dict(case: SliderCase) -> dict:
    """The YAML mapping of a SliderCase (inverse of :func:`case_from_dict`)."""
    g, c = case.geometry, case.conditions
    mm, um, nm = 1 / M_PER_MM, 1 / M_PER_UM, 1 / M_PER_NM
    slider = {"length_mm": g.length_m * mm, "width_mm": g.width_m * mm, "thickness_mm": g.thickness_m * mm,
              "taper_length_mm": g.taper_length_m * mm, "taper_angle_urad": g.taper_angle_rad / RAD_PER_URAD,
              "base_recess_um": g.base_recess_m * um, "crown_nm": g.crown_m * nm, "camber_nm": g.camber_m * nm,
              "twist_nm": g.twist_m * nm}
    if g.points_of_interest_m:
        slider["points_of_interest_mm"] = [[x * mm, y * mm] for x, y in g.points_of_interest_m]
    out = {"name": case.name or g.name, "slider": slider}
    if g.walls:
        out["walls"] = {w.name: {"distance_um": [d * um for d in w.distance_m], "recess_um": [r * um for r in w.recess_m]}
                        for w in g.walls}
    rails = []
    for rail in g.rails:
        r = {"name": rail.name, "polygon_mm": [[x * mm, y * mm] for x, y in rail.vertices_m]}
        if rail.plane_depths_m is None:
            r["depth_um"] = rail.depth_m * um
        else:
            r["plane_depths_um"] = [d * um for d in rail.plane_depths_m]
        if rail.edge_walls is not None and any(w is not None for w in rail.edge_walls):
            ew = list(rail.edge_walls)
            r["edge_walls"] = ew[0] if len(set(ew)) == 1 else ew
        rails.append(r)
    out["rails"] = rails
    p = g.protrusion
    if isinstance(p, BumpProtrusion):
        out["tfc"] = {"shape": p.shape, "peak_nm": p.peak_m * nm, "center_mm": [p.center_x_m * mm, p.center_y_m * mm],
                      "radius_um": [p.radius_x_m * um, p.radius_y_m * um]}
    elif isinstance(p, MapProtrusion):
        out["tfc"] = {"map": {"x_mm": [v * mm for v in p.x_m], "y_mm": [v * mm for v in p.y_m],
                              "height_nm": [[v * nm for v in row] for row in p.height_m_grid]}}
    out["operating"] = {
        "rpm": c.rpm, "radius_mm": c.radius_m * mm, "skew_deg": math.degrees(c.skew_rad),
        "preload_gf": c.preload_n / (KG_PER_GRAM * STANDARD_GRAVITY_M_S2),
        "load_offset_x_mm": c.load_offset_x_m * mm, "load_offset_y_mm": c.load_offset_y_m * mm,
        "pitch_torque_unm": c.pitch_torque_nm / NM_PER_UNM, "roll_torque_unm": c.roll_torque_nm / NM_PER_UNM,
        "slip": c.slip, "shear_moment": c.shear_moment,
        "air": {"standard_air": False, "ambient_kpa": c.air.ambient_pa / 1e3,
                "mean_free_path_nm": c.air.mean_free_path_m * nm, "viscosity_pa_s": c.air.viscosity_pa_s}}
    if isinstance(c.disk_pattern, ZonedDisk):
        out["operating"]["disk_zones"] = [
            {"wedge_deg": math.degrees(z.wedge_rad), **({"name": z.name} if z.name else {}),
             **({} if z.pattern is None else {"pattern": _pattern_dict(z.pattern)})} for z in c.disk_pattern.zones]
    elif c.disk_pattern is not None:
        out["operating"]["disk_pattern"] = _pattern_dict(c.disk_pattern)
    if case.forces is not None:
        out["interface_forces"] = {k: (getattr(case.forces, si) if f is None else getattr(case.forces, si) / f)
                                   for k, (si, f) in FORCE_KEYS.items()}
    if case.solver:
        back = {si: (k, f) for k, (si, f) in SOLVER_KEYS.items()}
        out["solver"] = {back[k][0]: (v / back[k][1] if back[k][1] != 1 else v) for k, v in case.solver.items() if k in back}
    return out


def save_slider(case: SliderCase, path) -> None:
    """Write ``case`` as a slider YAML file (explicit air properties, SI -> file units)."""
    Path(path).write_text(yaml.safe_dump(case_to_dict(case), sort_keys=False, default_flow_style=None))
