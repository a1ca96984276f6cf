"""A drive model I-IV as the structural integrator uses it: assembled, cached, with its rows.

Workflow:

1. A :class:`DriveSpec` names a validated drive config
   (:func:`hdd_sim_ros.core.structure.drive.load_drive_config`), the model, the ramp's angle
   and the YAML it came from (:func:`hdd_sim_ros.participants.drive_outputs.load_drive_spec`
   makes one from a scenario section).
2. :func:`build_plant` flies the ``air_bearing.slider`` design if there is one
   (:mod:`.slider_stand_in`), assembles the model
   (:func:`~hdd_sim_ros.core.structure.drive.build_drive`) and the (7, n) operator that
   gives the published quantities :data:`OUTPUT_NAMES` from the DOFs. The Guyan-reduced
   parts are shared between the models of one drive config built in one process (the four
   models of Fig. 3.3 reduce the HAA and the base plate once), and the assembled matrices
   are cached on disk under ``cache_dir`` keyed by a hash of the drive config, the model,
   the ramp angle and the source of the structure package, so a second run (or the second
   process of the ``processes`` layout) loads them in well under a second. Models with
   time-varying bearing blocks (``ball_bearings.seek_rate_rad_s != 0``) hold callables and
   are rebuilt every time.

The ramp sits on the disk's outer edge at ``ramp_angle_rad``; it acts on one DOF, the ``w`` of
the outer-ring node whose angle is nearest (``2 pi j / n_theta``; the node's angle is
:attr:`DrivePlant.ramp_node_angle_rad`), so the ramp monitor's one-DOF contact solve is exact.

Optional HGA sections of the drive YAML (``air_bearing``, ``dimple``; absent: the plant is
exactly as before): the linear air-bearing stand-in is added to K and C here
(:func:`.slider_stand_in.air_bearing_matrices` on the rows of
:meth:`~hdd_sim_ros.core.structure.drive.DriveModel.air_bearing_rows`), and with
``dimple.contact`` the plant carries the dimple's DOF pair (:attr:`DrivePlant.dimple_dofs`)
and contact parameters for the integrator. :attr:`DrivePlant.gap_rows` gives the changes of
the air bearing's gap coordinates that the disk's motion causes under a still slider.

Signs (core/integrate/newmark.py): z from the head toward the disk; a positive shock moves the
disk toward the slider, i.e. ``disk_at_slider_w`` goes negative.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.sparse as sp

from hdd_sim_ros.core.coupled import slider_stand_in
from hdd_sim_ros.core.coupled.slider_stand_in import air_bearing_matrices
from hdd_sim_ros.core.structure import drive as drive_mod
from hdd_sim_ros.core.structure.disk import mesh_of

LOG = logging.getLogger(__name__)

__all__ = ["OUTPUT_NAMES", "CONTACT_POINTS", "DriveSpec", "DrivePlant", "build_plant", "resolve_spec", "without_stand_in", "default_cache_dir"]

OUTPUT_NAMES = ("disk_at_slider_w", "disk_at_slider_slope", "disk_at_ramp_w", "disk_at_ramp_slope",
                "slider_uz", "slider_rx", "slider_ry")
"""Published quantities: disk w (m) and dw/dr (rad) under the slider centre and at the ramp node;
the slider node's z translation (m) and rotations about x and y (rad)."""

CONTACT_POINTS = ("disk_at_ramp",)
"""``contact_dof`` values a drive model accepts (empty: no ramp coupling)."""

_PARTS_CACHES: dict = {}   # drive config key -> build_drive parts_cache (this process)


@dataclass(frozen=True)
class DriveSpec:
    """A validated drive choice (nothing built yet)."""

    config: drive_mod.DriveConfig
    model: str
    ramp_angle_rad: float
    path: Path


@dataclass(frozen=True, eq=False)
class DrivePlant:
    """What the integrator needs of an assembled drive model.

    Attributes
    ----------
    M, C, K : (n, n) csr_matrix, SI
    r : (n,) ndarray, shock influence vector (F = -M r a)
    varying : tuple of TimeVaryingBlock
    dof_names : tuple of n str
    rows : (7, n) csr_matrix
        ``rows @ u`` gives :data:`OUTPUT_NAMES` (m, rad) from the DOFs.
    ramp_dof : int
        The DOF the ramp acts on (``w`` of the outer-ring node at the ramp).
    ramp_node_angle_rad : float
    slider_xyz_m : (3,) ndarray
    dimple_dofs : () or (lb, slider)
        The dimple contact's DOF pair (``dimple.contact`` in the drive config), else empty.
    gap_rows : (3, n) csr_matrix or None
        Changes of the air bearing's (fh, pitch, roll) that the disk's motion alone causes
        under a still slider (:meth:`~hdd_sim_ros.core.structure.drive.DriveModel.disk_gap_rows`).
    slider_gap_rows : (3, n) csr_matrix or None
        Changes of (fh, pitch, roll) from the slider's and the disk's motion together
        (:meth:`~hdd_sim_ros.core.structure.drive.DriveModel.air_bearing_rows`): the gap
        coordinates of the two-way coupled film.
    """

    M: sp.csr_matrix
    C: sp.csr_matrix
    K: sp.csr_matrix
    r: np.ndarray
    varying: tuple
    dof_names: tuple
    rows: sp.csr_matrix
    ramp_dof: int
    ramp_node_angle_rad: float
    slider_xyz_m: np.ndarray
    dimple_dofs: tuple = ()
    gap_rows: sp.csr_matrix = None
    slider_gap_rows: sp.csr_matrix = None


def default_cache_dir() -> Path:
    """``$XDG_CACHE_HOME/hdd_sim_ros/drives`` (``~/.cache/hdd_sim_ros/drives`` without it)."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "hdd_sim_ros" / "drives"


def _config_key(spec: DriveSpec) -> str:
    return json.dumps(spec.config.raw, sort_keys=True, default=str)


def cache_key(spec: DriveSpec) -> str:
    """Hash of everything the plant depends on (config, model, ramp angle, builder source)."""
    h = hashlib.sha256()
    h.update(_config_key(spec).encode())
    h.update(f"|{spec.model}|{spec.ramp_angle_rad!r}|".encode())
    sources = sorted(Path(drive_mod.__file__).parent.glob("*.py")) + [Path(__file__), Path(slider_stand_in.__file__)]
    for src in sources:
        h.update(src.name.encode())
        h.update(src.read_bytes())
    return h.hexdigest()[:32]


def _canonical(mat) -> sp.csr_matrix:
    out = sp.csr_matrix(mat, dtype=float, copy=True)
    out.sum_duplicates()
    out.sort_indices()
    return out


def _assemble_plant(spec: DriveSpec) -> DrivePlant:
    parts = _PARTS_CACHES.setdefault(_config_key(spec), {})
    while len(_PARTS_CACHES) > 4:
        _PARTS_CACHES.pop(next(iter(_PARTS_CACHES)))
    dm = drive_mod.build_drive(spec.config, spec.model, parts_cache=parts)
    system, model = dm.system, dm.model
    # 1. ramp: w of the outer-ring node nearest ramp_angle_rad (an independent DOF in every model)
    disk = system.parts["disk"]
    mesh = mesh_of(disk)
    ring, nt = len(mesh.radii_m) - 1, mesh.n_theta
    j = int(np.round(np.mod(spec.ramp_angle_rad, 2 * np.pi) / (2 * np.pi / nt))) % nt
    w_row = system.dof_row("disk", f"r{ring}t{j}.w")
    nz = np.flatnonzero(w_row)
    if nz.size != 1 or w_row[nz[0]] != 1.0:
        raise ValueError(f"drive model {spec.model}: the ramp node r{ring}t{j} is not a free disk DOF")
    slope_row = system.dof_row("disk", f"r{ring}t{j}.wr")
    # 2. the published quantities
    rows = sp.vstack([dm.disk_at_slider_rows(), sp.csr_matrix(w_row), sp.csr_matrix(slope_row),
                      *(sp.csr_matrix(dm.slider_row(k)) for k in ("uz", "rx", "ry"))])
    # 3. optional HGA sections: air-bearing stand-in in K and C, the dimple's DOF pair
    K, C = model.K, model.C
    cfg = spec.config
    haa = cfg.haa_params()
    gap_rows = dm.disk_gap_rows(haa.e_s, haa.slider_length_m)
    T = dm.air_bearing_rows(haa.e_s, haa.slider_length_m)
    if cfg.air_bearing is not None:
        K_ab, C_ab = air_bearing_matrices(T, cfg.air_bearing.stiffness, cfg.air_bearing.damping, haa.slider_length_m)
        K, C = K + K_ab, C + C_ab
    dimple = dm.dimple_dofs() if cfg.dimple_contact else ()
    return DrivePlant(_canonical(model.M), _canonical(C), _canonical(K),
                      np.array(model.r, dtype=float), tuple(system.varying), tuple(model.dof_names),
                      _canonical(rows), int(nz[0]), 2 * np.pi * j / nt, np.array(dm.slider_xyz_m, dtype=float),
                      tuple(int(i) for i in dimple), _canonical(gap_rows), _canonical(T))


_MATS = ("M", "C", "K", "rows", "gap_rows", "slider_gap_rows")
CACHE_ENTRIES = 24
"""Newest cache files kept per folder (a full default model is ~1.3 MB)."""


def _save(plant: DrivePlant, path: Path) -> None:
    arrays = {"r": plant.r, "dof_names": np.array(plant.dof_names), "ramp_dof": plant.ramp_dof,
              "ramp_node_angle_rad": plant.ramp_node_angle_rad, "slider_xyz_m": plant.slider_xyz_m}
    if plant.dimple_dofs:
        arrays["dimple_dofs"] = np.array(plant.dimple_dofs, dtype=int)
    for name in _MATS:
        mat = getattr(plant, name)
        arrays.update({f"{name}_data": mat.data, f"{name}_indices": mat.indices, f"{name}_indptr": mat.indptr,
                       f"{name}_shape": np.array(mat.shape)})
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "wb") as fh:
        np.savez(fh, **arrays)
    os.replace(tmp, path)   # atomic: a concurrent reader sees the old file or the whole new one
    entries = sorted(path.parent.glob("*.npz"), key=lambda p: p.stat().st_mtime, reverse=True)
    for old in entries[CACHE_ENTRIES:]:   # keep the cache bounded (stale keys after edits pile up)
        old.unlink(missing_ok=True)


def _load(path: Path) -> DrivePlant:
    with np.load(path, allow_pickle=False) as data:
        mats = {name: sp.csr_matrix((data[f"{name}_data"], data[f"{name}_indices"], data[f"{name}_indptr"]),
                                    shape=tuple(data[f"{name}_shape"])) for name in _MATS}
        dimple = tuple(int(i) for i in data["dimple_dofs"]) if "dimple_dofs" in data.files else ()
        return DrivePlant(mats["M"], mats["C"], mats["K"], data["r"], (), tuple(str(s) for s in data["dof_names"]),
                          mats["rows"], int(data["ramp_dof"]), float(data["ramp_node_angle_rad"]),
                          data["slider_xyz_m"], dimple, mats["gap_rows"], mats["slider_gap_rows"])


def without_stand_in(spec: DriveSpec) -> DriveSpec:
    """``spec`` without the linear air-bearing stand-in in K and C (the two-way coupled film
    takes its place); the dimple keeps the preload the stand-in gave it."""
    config = spec.config
    if config.air_bearing is None:
        return spec
    raw = {k: v for k, v in config.raw.items() if k != "air_bearing"}
    dimple = config.dimple
    if dimple is not None and dimple.preload_n is None:
        dimple = dataclasses.replace(dimple, preload_n=config.air_bearing.preload_n)
        raw["dimple"] = {**raw["dimple"], "preload_n": dimple.preload_n}
    return dataclasses.replace(spec, config=dataclasses.replace(config, air_bearing=None, dimple=dimple, raw=raw))


def resolve_spec(spec: DriveSpec) -> DriveSpec:
    """``spec`` with its ``air_bearing.slider`` design flown into numbers
    (:func:`.slider_stand_in.resolve_air_bearing`); unchanged without one."""
    return dataclasses.replace(spec, config=slider_stand_in.resolve_air_bearing(spec.config))


def build_plant(spec: DriveSpec, cache_dir: Path | None = None) -> DrivePlant:
    """The :class:`DrivePlant` of ``spec``: from ``cache_dir`` if there, else built (and stored).

    ``cache_dir=None`` never touches the disk. Time-varying models are never cached.
    ``spec`` must have its stand-in's numbers (:func:`resolve_spec` flies an
    ``air_bearing.slider`` design); they are part of the cache key.
    """
    stand_in = spec.config.air_bearing
    if stand_in is not None and stand_in.stiffness is None:
        raise ValueError(f"{spec.path}: air_bearing.slider {stand_in.slider} not flown yet (resolve_spec first)")
    varying = bool(spec.config.seek_rate_rad_s)
    path = None if cache_dir is None or varying else Path(cache_dir) / f"{spec.model}-{cache_key(spec)}.npz"
    if path is not None and path.exists():
        try:
            plant = _load(path)
            LOG.info("drive model %s loaded from %s", spec.model, path)
            return plant
        except (OSError, ValueError, KeyError) as exc:   # damaged cache entry: rebuild it
            LOG.warning("drive cache %s unreadable (%s); rebuilding", path, exc)
    plant = _assemble_plant(spec)
    if path is not None:
        try:
            _save(plant, path)
        except OSError as exc:
            LOG.warning("drive cache %s not written (%s)", path, exc)
    return plant
