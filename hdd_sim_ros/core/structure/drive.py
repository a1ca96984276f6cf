"""Drive description -> parts -> Guyan reduction -> assembly: the models I-IV of section 3.3.1.

Workflow
--------
1. :func:`load_drive_config` turns the plain YAML mapping (sections ``disk hub housing fdb
   base pivot ball_bearings haa reduction``) into a frozen :class:`DriveConfig`; every
   part section is validated by the part's own parameter dataclass (unknown keys are
   reported with the valid ones).
2. :func:`build_drive` builds the parts the chosen model needs, Guyan-reduces the FE parts
   onto Shah-Raymund masters (interface DOFs always kept), ties and couples them
   (:mod:`.assembly`) and returns a :class:`DriveModel`.

Optional sections (absent: the always-closed linear dimple of :mod:`.parts_actuator`, no air
bearing; results unchanged):

* ``air_bearing: {stiffness: 3x3, damping: 3x3, preload_n}`` -- a linear air-bearing
  stand-in between the slider (uz, rx, ry) and the disk under it (w and its slopes),
  ``stiffness`` = d(F, M_pitch, M_roll)/d(fh, pitch, roll) of a steady solution
  (:func:`hdd_sim_ros.core.coupled.slider_stand_in.air_bearing_matrices`;
  :class:`AirBearingStandIn`), or ``air_bearing: {slider: DESIGN.yaml}`` to take both from
  flying that design (:func:`hdd_sim_ros.core.coupled.slider_stand_in.resolve_air_bearing`,
  which the coupled layer calls before building: validating a drive never flies a slider);
* ``dimple: {contact: true, limiter_gap_m, limiter_stiffness_n_m, preload_n, impulsive}`` --
  the dimple becomes a unilateral contact with preload (``preload_n``, default the air
  bearing's) and limiters (:mod:`.hga_contact`; :class:`DimpleSection`). The HAA is then
  built without the dimple spring, with the load-beam node at the dimple as a master.

The four models (dissertation section 3.3.1, Fig. 3.3):

=============== ===== =================================================================
name            model parts
=============== ===== =================================================================
``disk``        I     disk with fixed inner radius + HAA fixed at the pivot
``disk_support`` II   disk on hub, FDB, housing, base plate + HAA fixed at the pivot
``actuator``    III   disk with fixed inner radius + HAA on sleeve, ball bearings, shaft,
                      base plate
``full``        IV    disk, spindle motor (hub, FDB, housing), base plate, pivot, HAA
=============== ===== =================================================================

The base plate is held at its screw points (``base.support``), which is the
base-excitation boundary condition; "fixed" parts (the clamp of I/III, the pivot of I/II)
are fixed relative to the base.  Frames: the disk is written in the stationary frame
(eq. 2.1), so the axisymmetric hub is kept in the stationary frame too and the FDB
blocks are constant; the sleeve and HAA are built at the actuator angle, so the ball
bearing blocks are constant unless ``ball_bearings.seek_rate_rad_s`` is set (then the
sleeve turns at that rate and the bearings become time-varying blocks, eqs. 2.38-2.47).
"""
from __future__ import annotations

import dataclasses
import importlib
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np
import scipy.sparse as sp

from hdd_sim_ros.core.config import ConfigError, Section, apply_assignments, fields_of_dataclass, read_yaml
from hdd_sim_ros.core.structure.assembly import AssembledSystem, assemble
from hdd_sim_ros.core.structure.bearings import BearingParams, ball_bearing_coupling, fdb_coupling, spring_coupling
from hdd_sim_ros.core.structure.component import Component
from hdd_sim_ros.core.structure.disk import DiskParams, build_disk, point_operator
from hdd_sim_ros.core.structure.exported_part import is_exported, load_exported_part
from hdd_sim_ros.core.structure.guyan import guyan_reduce, select_masters
from hdd_sim_ros.core.structure.ties import RIGID_KINDS, fix, nodal_tie, rigid_tie

__all__ = ["DriveConfig", "DriveModel", "MODELS", "AirBearingStandIn", "DimpleSection", "load_drive_config",
           "build_drive", "apply_overrides", "load_drive_file"]

ROTATING_PARTS = ("hub", "sleeve", "haa")
"""Parts that turn with the disk (hub) or swing with the actuator (sleeve, HAA)."""

SECTIONS = ("disk", "hub", "housing", "fdb", "base", "pivot", "ball_bearings", "haa", "reduction")
OPTIONAL_SECTIONS = ("air_bearing", "dimple")

# part name -> (config path, module, params class, builder)
_PARTS = {
    "hub": (("hub",), "parts_spindle", "HubParams", "build_hub"),
    "housing": (("housing",), "parts_spindle", "HousingParams", "build_housing"),
    "base": (("base",), "parts_base", "BasePlateParams", "build_base_plate"),
    "shaft": (("pivot", "shaft"), "parts_pivot", "PivotShaftParams", "build_pivot_shaft"),
    "sleeve": (("pivot", "sleeve"), "parts_pivot", "PivotSleeveParams", "build_pivot_sleeve"),
    "haa": (("haa",), "parts_actuator", "HAAParams", "build_haa"),
}


@dataclass(frozen=True)
class _ModelSpec:
    number: str
    parts: tuple
    spindle: bool       # disk on hub + FDB + housing (else clamp fixed)
    pivot: bool         # HAA on sleeve + BB + shaft (else pivot fixed)


MODELS = {
    "disk": _ModelSpec("I", ("disk", "haa"), False, False),
    "disk_support": _ModelSpec("II", ("disk", "hub", "housing", "base", "haa"), True, False),
    "actuator": _ModelSpec("III", ("disk", "base", "shaft", "sleeve", "haa"), False, True),
    "full": _ModelSpec("IV", ("disk", "hub", "housing", "base", "shaft", "sleeve", "haa"), True, True),
}
"""Models of section 3.3.1 by name."""


@dataclass(frozen=True)
class AirBearingStandIn:
    """Linear air bearing between slider and disk (section ``air_bearing``), SI.

    stiffness : (3, 3) d(F, M_pitch, M_roll)/d(fh, pitch, roll) (F > 0 away from the disk)
    damping : (3, 3) the same with respect to (fh', pitch', roll') (N s/m, ...), or None
    preload_n : the gram load the bearing carries at the operating point (N)
    enabled : false keeps the numbers in the file without using them (the loader drops it)
    slider : a slider design (YAML, ``config/sliders/README.md``) flown by the steady
        air-bearing solver to give ``stiffness`` and ``preload_n`` instead of writing them
        (:func:`hdd_sim_ros.core.coupled.slider_stand_in.resolve_air_bearing`, before the
        plant is built); None = the numbers given
    """

    stiffness: tuple | None = None
    damping: tuple | None = None
    preload_n: float = 0.0
    enabled: bool = True
    slider: str | None = None

    def __post_init__(self):
        if self.stiffness is None and self.enabled is True and not self.slider:
            raise ValueError("drive config air_bearing.stiffness: required (a 3x3 list), or give "
                             "slider: a design to fly")
        for name in ("stiffness", "damping"):
            value = getattr(self, name)
            if value is None:
                continue
            arr = np.asarray(value, dtype=float) if isinstance(value, (list, tuple)) else np.zeros(0)
            if arr.shape != (3, 3) or not np.isfinite(arr).all():
                raise ValueError(f"drive config air_bearing.{name} must be a finite 3x3 list "
                                 "(rows F, M_pitch, M_roll; columns fh, pitch, roll)")
            object.__setattr__(self, name, tuple(tuple(float(v) for v in row) for row in arr))
        if not isinstance(self.enabled, bool):
            raise ValueError(f"drive config air_bearing.enabled must be true or false, got {self.enabled!r}")
        if not (np.isfinite(self.preload_n) and self.preload_n >= 0):
            raise ValueError(f"drive config air_bearing.preload_n must be a finite force >= 0 (N), got "
                             f"{self.preload_n!r}")


@dataclass(frozen=True)
class DimpleSection:
    """Dimple / limiter contact (section ``dimple``), SI; see :mod:`.hga_contact`.

    ``preload_n`` None: the air bearing's ``preload_n``. ``limiter_gap_m`` inf: no limiter;
    ``limiter_stiffness_n_m`` inf: rigid limiter.
    """

    contact: bool = False
    limiter_gap_m: float = float("inf")
    limiter_stiffness_n_m: float = float("inf")
    preload_n: float | None = None
    impulsive: bool = True

    def __post_init__(self):
        for name in ("contact", "impulsive"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"drive config dimple.{name} must be true or false, got {getattr(self, name)!r}")
        for name in ("limiter_gap_m", "limiter_stiffness_n_m", "preload_n"):
            value = getattr(self, name)
            if value is None and name == "preload_n":
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)) or np.isnan(value) or value < 0:
                raise ValueError(f"drive config dimple.{name} must be a number >= 0, got {value!r}")
            object.__setattr__(self, name, float(value))


@dataclass(frozen=True)
class DriveConfig:
    """Validated drive description (SI). ``raw`` keeps the plain mapping for the part builders."""

    disk: DiskParams
    fdb_journal: BearingParams
    fdb_thrust: BearingParams
    bb_upper: BearingParams
    bb_lower: BearingParams
    seek_rate_rad_s: float
    motor_torsion_nm_rad: float
    vcm_torsion_nm_rad: float
    reduction: Mapping[str, int]
    raw: Mapping = field(repr=False)
    air_bearing: AirBearingStandIn | None = None
    dimple: DimpleSection | None = None

    @property
    def dimple_contact(self) -> bool:
        """True when the ``dimple`` section asks for the unilateral contact."""
        return self.dimple is not None and self.dimple.contact

    def haa_params(self):
        """The :class:`.parts_actuator.HAAParams` of the ``haa`` section (built-in HAA)."""
        from hdd_sim_ros.core.structure.parts_actuator import HAAParams
        return _dataclass_from(HAAParams, _section(self.raw, ("haa",)), "haa")

    def dimple_params(self):
        """:class:`.hga_contact.DimpleParams` of the ``dimple`` section (with the HAA's
        ``dimple_stiffness_n_m``), or None without the contact."""
        if not self.dimple_contact:
            return None
        from hdd_sim_ros.core.contact.hga_contact import DimpleParams
        haa = self.haa_params()
        d = self.dimple
        preload = d.preload_n if d.preload_n is not None else self.air_bearing.preload_n
        return DimpleParams(preload, haa.dimple_stiffness_n_m, d.limiter_gap_m, d.limiter_stiffness_n_m, d.impulsive)


def _section(raw, path):
    node = raw
    for key in path:
        if not isinstance(node, Mapping) or key not in node:
            raise ValueError(f"drive config: missing section {'.'.join(path)!r}")
        node = node[key]
    if not isinstance(node, Mapping):
        raise ValueError(f"drive config: section {'.'.join(path)!r} must be a mapping of parameters")
    return dict(node)


def _dataclass_from(cls, values: Mapping, where: str):
    """``cls(**values)`` with nested Material / RayleighDamping dicts and lists -> tuples; the
    keys and their kinds checked by the dataclass's own schema (:func:`.fields_of_dataclass`)."""
    values = Section(where, fields_of_dataclass(cls)).parse(dict(values))
    fields = {f.name: f for f in dataclasses.fields(cls)}
    kwargs = {}
    for key, value in values.items():
        default = fields[key].default
        if isinstance(value, Mapping) and dataclasses.is_dataclass(default):
            value = _dataclass_from(type(default), value, f"{where}.{key}")
        elif isinstance(value, Mapping) and key == "damping":
            from hdd_sim_ros.core.structure.parts_builder import RayleighDamping
            value = _dataclass_from(RayleighDamping, value, f"{where}.{key}")
        elif isinstance(value, list):
            value = tuple(tuple(v) if isinstance(v, list) else v for v in value)
        kwargs[key] = value
    try:
        return cls(**kwargs)
    except TypeError as exc:
        raise ConfigError(f"{where}: {exc}", where) from None


def apply_overrides(raw: Mapping, settings) -> dict:
    """Copy of ``raw`` with ``KEY=VALUE`` strings (or a ``{key: value}`` dict) applied:
    :func:`hdd_sim_ros.core.config.apply_assignments`, the one applier of every file. A new
    leaf key is allowed (part sections may be empty); :func:`load_drive_config` refuses typos."""
    return apply_assignments(raw, settings, "disk.rpm=7200")


def load_drive_file(path, settings=()) -> DriveConfig:
    """The :class:`DriveConfig` of drive YAML ``path`` with ``settings`` applied; ConfigError
    naming the file and the field (``drive file X: disk.poisson: ...``) otherwise."""
    raw = read_yaml(path, "drive file")
    try:
        return load_drive_config(apply_overrides(raw, settings))
    except ValueError as exc:
        raise ConfigError(f"drive file {path}: {str(exc).removeprefix('drive config ')}",
                          getattr(exc, "field", None)) from None


def load_drive_config(raw: Mapping) -> DriveConfig:
    """Validate a parsed drive YAML mapping (sections :data:`SECTIONS`)."""
    if not isinstance(raw, Mapping):
        raise ValueError(f"drive config must be a mapping with sections {', '.join(SECTIONS)}")
    unknown = sorted(set(raw) - set(SECTIONS) - set(OPTIONAL_SECTIONS) - {"name", "description"})
    if unknown:
        raise ConfigError(f"{unknown[0]}: unknown section; valid: {', '.join(SECTIONS + OPTIONAL_SECTIONS)}",
                          unknown[0])
    disk = _dataclass_from(DiskParams, _section(raw, ("disk",)), "disk")
    bearing = {}
    for path in (("fdb", "journal"), ("fdb", "thrust"), ("ball_bearings", "upper"), ("ball_bearings", "lower")):
        bearing[path] = _dataclass_from(BearingParams, _section(raw, path), ".".join(path))
    for sec, extra in (("fdb", {"journal", "thrust", "motor_torsion_nm_rad"}),
                       ("ball_bearings", {"upper", "lower", "seek_rate_rad_s", "vcm_torsion_nm_rad"})):
        unknown = sorted(set(_section(raw, (sec,))) - extra)
        if unknown:
            raise ConfigError(f"{sec}.{unknown[0]}: unknown key; valid: {', '.join(sorted(extra))}",
                              f"{sec}.{unknown[0]}")
    bb = _section(raw, ("ball_bearings",))
    seek = float(bb.get("seek_rate_rad_s", 0.0))
    if not np.isfinite(seek):
        raise ValueError("drive config ball_bearings.seek_rate_rad_s must be finite (rad/s)")
    motor = float(_section(raw, ("fdb",)).get("motor_torsion_nm_rad", 0.0))
    vcm = float(bb.get("vcm_torsion_nm_rad", 0.0))
    for label, v in (("fdb.motor_torsion_nm_rad", motor), ("ball_bearings.vcm_torsion_nm_rad", vcm)):
        if not (np.isfinite(v) and v >= 0):
            raise ValueError(f"drive config {label} must be a finite stiffness >= 0 (N m/rad), got {v!r}")
    red = dict(raw.get("reduction", {}) or {})
    for name, n in red.items():
        if name not in _PARTS:
            raise ValueError(f"drive config reduction: unknown part {name!r}; parts: {', '.join(_PARTS)}")
        if isinstance(n, bool) or not isinstance(n, int) or n < 0:
            raise ValueError(f"drive config reduction.{name} must be a number of master DOFs >= 0 "
                             f"(0 keeps the full model), got {n!r}")
    optional = {}
    for key, cls in (("air_bearing", AirBearingStandIn), ("dimple", DimpleSection)):
        if raw.get(key) is not None:
            optional[key] = _dataclass_from(cls, _section(raw, (key,)), key)
    if "air_bearing" in optional and not optional["air_bearing"].enabled:
        del optional["air_bearing"]
    dimple = optional.get("dimple")
    if dimple is not None and dimple.contact:
        if dimple.preload_n is None and "air_bearing" not in optional:
            raise ValueError("drive config dimple.preload_n: required without an air_bearing section "
                             "(the dimple's preload is the air bearing's preload_n otherwise)")
        if is_exported(_section(raw, ("haa",))):
            raise ValueError("drive config dimple.contact needs the built-in HAA (haa: exported matrices have "
                             "no dimple interface)")
    if "air_bearing" in optional and is_exported(_section(raw, ("haa",))):
        raise ValueError("drive config air_bearing needs the built-in HAA (its slider geometry)")
    for path, module, cls, _ in _PARTS.values():   # every part's keys now, not at build time
        section = _section(raw, path)
        if not is_exported(section):
            _dataclass_from(getattr(importlib.import_module(f"hdd_sim_ros.core.structure.{module}"), cls), section,
                            ".".join(path))
    return DriveConfig(disk, bearing[("fdb", "journal")], bearing[("fdb", "thrust")],
                       bearing[("ball_bearings", "upper")], bearing[("ball_bearings", "lower")], seek, motor, vcm,
                       red, raw, **optional)


def build_part(config: DriveConfig, name: str, reduce: bool = True) -> Component:
    """One part from its config section, Guyan-reduced onto ``reduction[name]`` masters."""
    if name == "disk":
        return build_disk(config.disk)
    path, module, cls, builder = _PARTS[name]
    section = _section(config.raw, path)
    if is_exported(section):  # reduced matrices from an FE tool: used as they are
        return load_exported_part(name, section, ".".join(path), rotating=name in ROTATING_PARTS)
    mod = importlib.import_module(f"hdd_sim_ros.core.structure.{module}")
    params = _dataclass_from(getattr(mod, cls), section, ".".join(path))
    extra = {"dimple_contact": True} if name == "haa" and config.dimple_contact else {}
    comp = getattr(mod, builder)(params, **extra)
    n = config.reduction.get(name, 0) if reduce else 0
    if n and n < comp.n:
        comp = guyan_reduce(comp, select_masters(comp, n))
    return comp


def _tie(master: Component, mi: str, slave: Component, si: str):
    """Nodal tie where the meshes match, else the slave follows the master's 6-DOF node rigidly."""
    try:
        return nodal_tie(master, mi, slave, si)
    except ValueError:
        return rigid_tie(master, mi, slave, si)


@dataclass(frozen=True, eq=False)
class DriveModel:
    """An assembled drive model with the lookups the integrator node needs.

    Attributes
    ----------
    name : str
        Model name (key of :data:`MODELS`).
    system : AssembledSystem
        ``system.model`` (StructuralModel) and ``system.varying`` (bearing blocks).
    config : DriveConfig
    slider_xyz_m : (3,) ndarray
        Slider node position (m), drive frame.
    """

    name: str
    system: AssembledSystem
    config: DriveConfig
    slider_xyz_m: np.ndarray

    @property
    def model(self):
        return self.system.model

    def disk_point_rows(self, r_m: float, theta_rad: float) -> sp.csr_matrix:
        """(2, n) operator: disk ``[w (m), dw/dr]`` at (r, theta) from the assembled DOFs."""
        disk = self.system.parts["disk"]
        return self.system.part_rows("disk", point_operator(disk, r_m, theta_rad))

    def disk_at_slider_rows(self) -> sp.csr_matrix:
        """(2, n) operator: disk w and dw/dr under the slider centre."""
        x, y = self.slider_xyz_m[:2]
        return self.disk_point_rows(float(np.hypot(x, y)), float(np.arctan2(y, x)))

    def slider_row(self, kind: str = "uz") -> np.ndarray:
        """(n,) row of the slider node's DOF ``kind`` (``uz``, ``rx``, ``ry``, ...)."""
        if kind not in RIGID_KINDS:
            raise ValueError(f"slider DOF kind must be one of {', '.join(RIGID_KINDS)}, got {kind!r}")
        return self.system.dof_row("haa", f"slider.{kind}")

    def _unit_dof(self, part: str, dof_name: str) -> int:
        row = self.system.dof_row(part, dof_name)
        nz = np.flatnonzero(row)
        if nz.size != 1 or row[nz[0]] != 1.0:
            raise ValueError(f"drive model {self.name}: {part}.{dof_name} is not an independent DOF")
        return int(nz[0])

    def dimple_dofs(self) -> tuple:
        """(load-beam dimple ``uz``, slider ``uz``) DOF indices (needs ``dimple.contact``)."""
        haa = self.system.parts["haa"]
        if "dimple" not in haa.interfaces:
            raise ValueError("the HAA has no dimple interface: set dimple.contact: true in the drive config")
        name = haa.dof_names[int(haa.interfaces["dimple"][0])]
        return self._unit_dof("haa", name), self._unit_dof("haa", "slider.uz")

    def air_bearing_rows(self, slider_axis_xy, slider_length_m: float) -> sp.csr_matrix:
        """(3, n) rows giving the changes of (fh, pitch, roll) of the air bearing from the DOFs.

        The slider's leading edge faces the pivot, its trailing edge (x = L, where fh is
        measured) lies along ``slider_axis_xy`` (``HAAParams.e_s``); its y axis is
        e_z x e_s. The gap change at a point d (drive xy, from the slider centre) is
        ``(w - u_z) + g.d`` with ``g = grad w - (-r_y, r_x)``; matching
        ``h = fh + pitch (L - x) - roll (y - W/2)`` gives pitch = -g.e_s, roll = -g.e_y,
        fh = (w - u_z) - pitch L / 2. The tangential slope is a central difference of the
        disk interpolation (+-1e-4 rad).
        """
        wr, grad = self._disk_under_slider()
        uz, rx, ry = (sp.csr_matrix(self.slider_row(k)) for k in ("uz", "rx", "ry"))
        g = [grad[0] + ry, grad[1] - rx]
        return self._gap_rows(wr[0] - uz, g, slider_axis_xy, slider_length_m)

    def disk_gap_rows(self, slider_axis_xy, slider_length_m: float) -> sp.csr_matrix:
        """(3, n) rows of the changes of (fh, pitch, roll) the disk's motion alone causes
        under a slider that does not move (the disk part of :meth:`air_bearing_rows`)."""
        wr, grad = self._disk_under_slider()
        return self._gap_rows(wr[0], grad, slider_axis_xy, slider_length_m)

    def _disk_under_slider(self):
        """(w and dw/dr rows at the slider centre, [dw/dx, dw/dy] rows): the tangential slope
        is a central difference of the disk interpolation (+-1e-4 rad)."""
        x, y = self.slider_xyz_m[:2]
        r, th = float(np.hypot(x, y)), float(np.arctan2(y, x))
        wr = self.disk_at_slider_rows()
        h = 1e-4
        w_t = (self.disk_point_rows(r, th + h)[0] - self.disk_point_rows(r, th - h)[0]) / (2 * h * r)
        e_r, e_t = np.array([np.cos(th), np.sin(th)]), np.array([-np.sin(th), np.cos(th)])
        return wr, [wr[1] * e_r[k] + w_t * e_t[k] for k in range(2)]

    @staticmethod
    def _gap_rows(centre, g, slider_axis_xy, slider_length_m):
        """(fh, pitch, roll) rows from the gap change at the slider centre and its gradient g."""
        es = np.asarray(slider_axis_xy, float)
        ey = np.array([-es[1], es[0]])
        pitch = -(g[0] * es[0] + g[1] * es[1])
        roll = -(g[0] * ey[0] + g[1] * ey[1])
        fh = centre - 0.5 * slider_length_m * pitch
        return sp.csr_matrix(sp.vstack([fh, pitch, roll]))


def build_drive(config: DriveConfig, model: str = "full", damping: bool = True,
                parts_cache: dict | None = None) -> DriveModel:
    """Assemble model ``model`` (``disk``, ``disk_support``, ``actuator``, ``full``).

    ``damping=False`` drops all damping (proportional, gyroscopic and bearing dashpots),
    for energy checks.  ``parts_cache`` (a dict you keep) reuses the parts built for another
    model of the same config.
    """
    if model not in MODELS:
        raise ValueError(f"unknown drive model {model!r}; valid models: {', '.join(MODELS)} "
                         "(I disk, II disk_support, III actuator, IV full)")
    spec = MODELS[model]
    cache = {} if parts_cache is None else parts_cache
    for name in spec.parts:
        if name not in cache:
            cache[name] = build_part(config, name)
    parts = {name: cache[name] for name in spec.parts}
    if not damping:
        parts = {k: dataclasses.replace(p, C=0 * p.C) for k, p in parts.items()}
    ties, fixes, couplings = [], [], []
    disk, haa = parts["disk"], parts["haa"]
    bp = (lambda p: p) if damping else (lambda p: p.undamped())
    if spec.spindle:
        hub, housing, base = parts["hub"], parts["housing"], parts["base"]
        ties += [rigid_tie(hub, "clamp", disk, "clamp"), _tie(base, "spindle", housing, "base")]
        couplings += [fdb_coupling(housing, hub, "fdb_journal", bp(config.fdb_journal)),
                      fdb_coupling(housing, hub, "fdb_thrust", bp(config.fdb_thrust))]
        if config.motor_torsion_nm_rad:   # speed loop holding the hub's spin angle (no 0 Hz mode)
            couplings.append(spring_coupling("motor", housing, "foot.rz", hub, "clamp.rz",
                                             config.motor_torsion_nm_rad))
    else:
        fixes.append(fix(disk, "clamp"))
    if spec.pivot:
        base, shaft, sleeve = parts["base"], parts["shaft"], parts["sleeve"]
        ties += [_tie(base, "pivot", shaft, "base"), _tie(sleeve, "haa", haa, "pivot")]
        rate = config.seek_rate_rad_s
        angle = (lambda t_s: rate * t_s) if rate else 0.0
        couplings += [ball_bearing_coupling(shaft, sleeve, "bb_upper", bp(config.bb_upper), angle),
                      ball_bearing_coupling(shaft, sleeve, "bb_lower", bp(config.bb_lower), angle)]
        if config.vcm_torsion_nm_rad:     # VCM servo holding the actuator angle (no 0 Hz mode)
            couplings.append(spring_coupling("vcm", base, "pivot.rz", sleeve, "haa.rz", config.vcm_torsion_nm_rad))
    else:
        fixes.append(fix(haa, "pivot"))
    system = assemble(list(parts.values()), ties, fixes, couplings,
                      description=f"drive model {spec.number} ({model})")
    slider = haa.coords[haa.index("slider.uz")]
    return DriveModel(model, system, config, np.array(slider))
