"""Drive models I-IV in a scenario: the ``model: drive`` branch of the structural participant.

:func:`load_drive_spec` reads ``drive_path`` (YAML), applies the ``drive.<key>`` overrides one
at a time and validates the result with
:func:`hdd_sim_ros.core.structure.drive.load_drive_config`; ``drive_model`` must be a key of
:data:`~hdd_sim_ros.core.structure.drive.MODELS`. Cheap: nothing is built or flown, so the
launcher's check and the node can both construct the participant. Building the plant (and
its cache) is :func:`hdd_sim_ros.core.coupled.drive_plant.build_plant`.
"""
from __future__ import annotations

import json
from pathlib import Path

import yaml

from hdd_sim_ros.core.coupled.drive_plant import DriveSpec
from hdd_sim_ros.core.structure import drive as drive_mod
from hdd_sim_ros.scenario import ScenarioError

__all__ = ["DEFAULT_DRIVE", "load_drive_spec", "resolve_drive_path"]

SECTION = "structural_integrator"
ROOT = Path(__file__).resolve().parents[2]
DEFAULT_DRIVE = "config/drives/drive_2p5in.yaml"
PREFIX = "drive."


def resolve_drive_path(text: str) -> Path:
    """``text`` as given; a relative path not found from the working directory is looked up in
    the checkout, then in the installed package's share folder (``config/drives/...``)."""
    path = Path(text).expanduser()
    if path.is_absolute() or path.exists():
        return path
    bases = [ROOT]
    try:
        from ament_index_python.packages import get_package_share_directory
        bases.append(Path(get_package_share_directory("hdd_sim_ros")))
    except Exception:   # not installed with colcon, or no ament index: the checkout only
        pass
    for base in bases:
        if (base / path).exists():
            return base / path
    return path


def load_drive_spec(cfg) -> DriveSpec:
    """Validate the drive part of a parsed ``structural_integrator`` section (see module doc)."""
    if cfg["drive_model"] not in drive_mod.MODELS:   # Schema choices catch this first; kept for direct use
        raise ScenarioError(f"{SECTION}.drive_model: {cfg['drive_model']!r} is not one of "
                            f"{', '.join(drive_mod.MODELS)}")
    path = resolve_drive_path(cfg["drive_path"] or DEFAULT_DRIVE)
    try:
        raw = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise ScenarioError(f"{SECTION}.drive_path: cannot read {path} ({exc.strerror}); give a drive YAML "
                            f"such as {DEFAULT_DRIVE}") from None
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{SECTION}.drive_path: {path} is not valid YAML: {exc}") from None
    if not isinstance(raw, dict):
        raise ScenarioError(f"{SECTION}.drive_path: {path} must hold a mapping of drive sections "
                            f"({', '.join(drive_mod.SECTIONS)})")
    for key in sorted(k for k in cfg if k.startswith(PREFIX)):
        dotted = key.removeprefix(PREFIX)
        try:
            raw = drive_mod.apply_overrides(raw, [f"{dotted}={json.dumps(cfg[key])}"])
        except ValueError as exc:
            raise ScenarioError(f"{SECTION}.{key}: {exc}") from None
    try:
        config = drive_mod.load_drive_config(raw)
    except ValueError as exc:
        keys = [k for k in cfg if k.startswith(PREFIX)]
        hint = f" (after the overrides {', '.join(keys)})" if keys else ""
        raise ScenarioError(f"{SECTION}.drive: {path}{hint}: {exc}") from None
    return DriveSpec(config, cfg["drive_model"], float(cfg["ramp_angle_rad"]), path)
