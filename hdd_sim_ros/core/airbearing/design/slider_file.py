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

import copy
import dataclasses
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from hdd_sim_ros.units import M_PER_MM, M_PER_NM, M_PER_UM, RAD_PER_URAD, STANDARD_GRAVITY_M_S2
from hdd_sim_ros.core.validate import require_positive
from hdd_sim_ros.core.airbearing.bpm.homogenization import DISK_MOTIONS, MAX_TAYLOR_ORDER, METHODS, BitPattern
from hdd_sim_ros.core.airbearing.bpm.zones import Zone, ZonedDisk
from hdd_sim_ros.core.airbearing.design.conditions import SEA_LEVEL_PRESSURE_PA, SLIP_MODELS, STANDARD_TEMPERATURE_C, AirProperties, OperatingConditions
from hdd_sim_ros.core.airbearing.design.geometry import BUMP_SHAPES, BumpProtrusion, MapProtrusion, Rail, SliderGeometry, WallProfile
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


# -- schema: section -> {yaml key: (required, kind)} ------------------------------------------
NUM, INT, BOOL, STR, LIST, MAP = "number", "integer", "boolean", "string", "list", "mapping"
SCHEMA = {
    "": {"name": (False, STR), "description": (False, STR), "slider": (True, MAP), "rails": (True, LIST),
         "walls": (False, MAP), "tfc": (False, MAP), "operating": (True, MAP),
         "interface_forces": (False, MAP), "solver": (False, MAP)},
    "slider": {"length_mm": (True, NUM), "width_mm": (True, NUM), "thickness_mm": (True, NUM),
               "taper_length_mm": (False, NUM), "taper_angle_urad": (False, NUM), "base_recess_um": (False, NUM),
               "crown_nm": (False, NUM), "camber_nm": (False, NUM), "twist_nm": (False, NUM),
               "points_of_interest_mm": (False, LIST)},
    "rails[]": {"name": (False, STR), "polygon_mm": (True, LIST), "depth_um": (False, NUM),
                "plane_depths_um": (False, LIST), "edge_walls": (False, None)},
    "walls.*": {"distance_um": (True, LIST), "recess_um": (True, LIST)},
    "tfc": {"shape": (False, STR), "peak_nm": (False, NUM), "center_mm": (False, LIST),
            "radius_um": (False, LIST), "map": (False, MAP)},
    "tfc.map": {"x_mm": (True, LIST), "y_mm": (True, LIST), "height_nm": (True, LIST)},
    "operating": {"rpm": (True, NUM), "radius_mm": (True, NUM), "skew_deg": (False, NUM),
                  "preload_gf": (True, NUM), "load_offset_x_mm": (False, NUM), "load_offset_y_mm": (False, NUM),
                  "pitch_torque_unm": (False, NUM), "roll_torque_unm": (False, NUM), "slip": (False, STR),
                  "air": (False, MAP), "disk_pattern": (False, MAP), "disk_zones": (False, LIST), "shear_moment": (False, BOOL)},
    "operating.disk_pattern": {"height_nm": (True, NUM), "island_diameter_nm": (True, NUM), "pitch_nm": (True, NUM),
                               "method": (False, STR), "taylor_order": (False, INT), "disk_motion": (False, STR)},
    "operating.disk_zones[]": {"wedge_deg": (True, NUM), "pattern": (False, MAP), "name": (False, STR)},
    "operating.air": {"standard_air": (False, BOOL), "temperature_c": (False, NUM), "ambient_kpa": (False, NUM),
                      "mean_free_path_nm": (False, NUM), "viscosity_pa_s": (False, NUM)},
    "interface_forces": {"intermolecular": (False, BOOL), "hamaker_a_j": (False, NUM), "hamaker_b_jm6": (False, NUM),
                         "electrostatic": (False, BOOL), "voltage_v": (False, NUM),
                         "dielectric_constant": (False, NUM), "contact": (False, BOOL),
                         "asperity_sigma_nm": (False, NUM), "asperity_density_per_um2": (False, NUM),
                         "asperity_radius_nm": (False, NUM), "composite_modulus_gpa": (False, NUM),
                         "min_gap_nm": (False, NUM)},
    "solver": {"nx": (False, INT), "ny": (False, INT), "initial_fh_nm": (False, NUM),
               "initial_pitch_urad": (False, NUM), "initial_roll_urad": (False, NUM),
               "equilibrium_tolerance": (False, NUM), "reynolds_tolerance": (False, NUM),
               "scheme": (False, STR), "grid": (False, STR), "preset": (False, STR),
               "criterion": (False, STR), "ratio": (False, NUM), "levels": (False, INT)},
}
SOLVER_KEYS = {"nx": ("nx", 1), "ny": ("ny", 1), "initial_fh_nm": ("initial_fh_m", M_PER_NM),
               "initial_pitch_urad": ("initial_pitch_rad", RAD_PER_URAD),
               "initial_roll_urad": ("initial_roll_rad", RAD_PER_URAD),
               "equilibrium_tolerance": ("equilibrium_tolerance", 1), "reynolds_tolerance": ("reynolds_tolerance", 1),
               "scheme": ("scheme", 1), "grid": ("grid", 1), "preset": ("preset", 1),
               "criterion": ("criterion", 1), "ratio": ("ratio", 1), "levels": ("levels", 1)}
"""YAML solver key -> (SI key in SliderCase.solver, factor)."""
SOLVER_PRESETS = {
    # within 0.5 % of the grid-converged FH and load (config/sliders/README.md, accuracy)
    "accurate": {"nx": 193, "ny": 193, "scheme": "tvd", "grid": "adaptive"},
    # the former defaults: 3-10x faster, FH 1-3 % off and not a convergent family
    "fast": {"nx": 129, "ny": 129, "scheme": "power_law", "grid": "uniform"},
    "coarse": {"nx": 65, "ny": 65, "scheme": "power_law", "grid": "uniform"},
}
"""Named solver settings (``solver.preset``); keys given in the file win over the preset's."""
DEFAULT_PRESET = "accurate"
"""The preset of a design (or CML import) that names none: accurate by default (issue 12)."""
SOLVER_CHOICES = {"scheme": ("power_law", "tvd", "exponential"), "grid": ("uniform", "adaptive", "local"),
                  "preset": tuple(SOLVER_PRESETS), "criterion": ("pressure", "geometry", "pressure+geometry")}
"""Valid values of the solver's string options (flux scheme of reynolds.py; grid family)."""
FORCE_KEYS = {"intermolecular": ("intermolecular", None), "hamaker_a_j": ("hamaker_a_j", 1.0),
              "hamaker_b_jm6": ("hamaker_b_jm6", 1.0), "electrostatic": ("electrostatic", None),
              "voltage_v": ("voltage_v", 1.0), "dielectric_constant": ("dielectric_constant", 1.0),
              "contact": ("contact", None), "asperity_sigma_nm": ("asperity_sigma_m", M_PER_NM),
              "asperity_density_per_um2": ("asperity_density_per_m2", 1.0 / M_PER_UM ** 2),
              "asperity_radius_nm": ("asperity_radius_m", M_PER_NM),
              "composite_modulus_gpa": ("composite_modulus_pa", 1.0e9), "min_gap_nm": ("min_gap_m", M_PER_NM)}


def _kind_ok(value, kind) -> bool:
    if kind is None:
        return True
    if kind == NUM:
        return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if kind == INT:
        return isinstance(value, int) and not isinstance(value, bool)
    return isinstance(value, {BOOL: bool, STR: str, LIST: list, MAP: dict}[kind])


def _check_section(body, section: str, path: str) -> None:
    spec = SCHEMA[section]
    if not isinstance(body, dict):
        raise ValueError(f"{path or 'file'}: expected a mapping with keys {', '.join(spec)}")
    for key in body:
        if key not in spec:
            raise ValueError(f"{path + '.' if path else ''}{key}: unknown key; valid keys here: {', '.join(spec)}")
    for key, (required, kind) in spec.items():
        where = f"{path + '.' if path else ''}{key}"
        if key not in body:
            if required:
                raise ValueError(f"{where}: required key missing")
        elif not _kind_ok(body[key], kind):
            raise ValueError(f"{where}: must be a {kind}, got {body[key]!r}")


def _points(value, where, n=None):
    ok = isinstance(value, list) and all(
        isinstance(p, list) and len(p) == 2 and all(_kind_ok(c, NUM) for c in p) for p in value)
    if not ok or (n is not None and len(value) != n):
        raise ValueError(f"{where}: must be a list of [x, y] number pairs, e.g. [[0.1, 0.2], [0.3, 0.2], ...]")
    return value


def _numbers(value, where, n=None):
    if not (isinstance(value, list) and all(_kind_ok(c, NUM) for c in value)) or (n is not None and len(value) != n):
        raise ValueError(f"{where}: must be a list of {n if n else ''} numbers".replace("  ", " "))
    return [float(c) for c in value]


_TOKEN = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)(?:\[(\d+)\])?$")


def apply_overrides(raw: dict, overrides: dict | None) -> dict:
    """Copy of the raw YAML dict with dotted-key overrides applied (``rails[1].depth_um``).

    String values are parsed as YAML (``"7200"`` -> 7200). Keys must be valid in the
    schema; the result is validated later by the loader like the file itself.
    """
    raw = copy.deepcopy(raw)
    for key, value in (overrides or {}).items():
        if isinstance(value, str):
            try:
                value = yaml.safe_load(value)
            except yaml.YAMLError:
                raise ValueError(f"override {key}: value {value!r} is not valid YAML") from None
        node, parts = raw, key.split(".")
        for depth, part in enumerate(parts):
            m = _TOKEN.match(part)
            if not m:
                raise ValueError(f"override {key}: cannot parse {part!r}; use dotted keys like operating.rpm")
            name, idx = m.group(1), m.group(2)
            last = depth == len(parts) - 1
            if idx is not None:
                seq = node.get(name) if isinstance(node, dict) else None
                if not isinstance(seq, list) or int(idx) >= len(seq):
                    raise ValueError(f"override {key}: {name}[{idx}] does not exist in the file")
                if last:
                    seq[int(idx)] = value
                node = seq[int(idx)]
            elif last:
                if not isinstance(node, dict):
                    raise ValueError(f"override {key}: parent of {name!r} is not a mapping")
                node[name] = value
            else:
                node = node.setdefault(name, {}) if isinstance(node, dict) else None
                if node is None:
                    raise ValueError(f"override {key}: {name!r} is not a mapping")
    return raw


def _geometry(raw: dict) -> SliderGeometry:
    s = raw["slider"]
    _check_section(s, "slider", "slider")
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


def case_from_dict(raw: dict, source: str = "") -> SliderCase:
    """Validated SliderCase from an already parsed YAML mapping."""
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
        _check_section(raw["solver"], "solver", "solver")
        for k, v in raw["solver"].items():
            if k in ("nx", "ny") and v < 3:
                raise ValueError(f"solver.{k}: need >= 3 grid points, got {v}")
            if k == "ratio" and not 0 < v < 1:   # grid: local (reference eq. 7.13)
                raise ValueError(f"solver.ratio: must be in (0, 1), got {v}")
            if k == "levels" and v < 1:
                raise ValueError(f"solver.levels: must be >= 1, got {v}")
            if k in SOLVER_CHOICES and v not in SOLVER_CHOICES[k]:
                raise ValueError(f"solver.{k}: {v!r} unknown; valid: {', '.join(SOLVER_CHOICES[k])}")
            si, factor = SOLVER_KEYS[k]
            solver[si] = v * factor if factor != 1 else v
    return SliderCase(geometry, conditions, forces, solver, str(raw.get("name", geometry.name)), source)


def load_slider(path, overrides: dict | None = None) -> SliderCase:
    """Read a slider YAML file, apply ``overrides`` ({"operating.rpm": 7200, ...}), validate."""
    path = Path(path)
    try:
        raw = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise ValueError(f"slider file {path}: cannot read ({exc.strerror}); check the path") from None
    except yaml.YAMLError as exc:
        raise ValueError(f"slider file {path}: not valid YAML: {exc}") from None
    if not isinstance(raw, dict):
        raise ValueError(f"slider file {path}: expected a mapping with sections {', '.join(SCHEMA[''])}")
    try:
        return case_from_dict(apply_overrides(raw, overrides), str(path))
    except ValueError as exc:
        raise ValueError(f"slider file {path}: {exc}") from None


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
