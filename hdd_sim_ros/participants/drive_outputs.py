"""Drive models I-IV in a scenario: the ``model: drive`` branch of the structural participant.

:func:`load_drive_spec` reads ``drive_path`` with the ``drive.<key>`` overrides applied and
validated (:func:`hdd_sim_ros.core.structure.drive.load_drive_file`, the one dialect of
:mod:`hdd_sim_ros.core.config`); ``drive_model`` must be a key of
:data:`~hdd_sim_ros.core.structure.drive.MODELS`. Cheap: nothing is built or flown, so the
launcher's check and the node can both construct the participant. Building the plant (and
its cache) is :func:`hdd_sim_ros.core.coupled.drive_plant.build_plant`.
"""
from __future__ import annotations

from pathlib import Path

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
    settings = {k.removeprefix(PREFIX): cfg[k] for k in sorted(cfg) if k.startswith(PREFIX)}
    try:
        config = drive_mod.load_drive_file(path, settings)
    except ValueError as exc:
        field = getattr(exc, "field", None) or ""
        given = [k for k in settings if field and (k == field or k.startswith(field + ".") or field.startswith(k + "."))]
        if given:   # the scenario's drive.<key> gave it: name that
            key = f"{SECTION}.{PREFIX}{given[0]}"
            raise ScenarioError(f"{key}: {exc}", key) from None
        raise ScenarioError(f"{SECTION}.drive_path: {exc}", f"{SECTION}.drive_path") from None
    return DriveSpec(config, cfg["drive_model"], float(cfg["ramp_angle_rad"]), path)
