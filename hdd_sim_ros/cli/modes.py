"""Modal analysis of a drive model: labelled frequencies (reference Table 3.1).

hdd-sim modes DRIVE.yaml [--model NAME] [--set KEY=VALUE ...] [--json] [--count N]
"""
import json
import sys
from pathlib import Path

from hdd_sim_ros.cli.arg_types import positive_int

DISK_KEYS = ("outer_radius_m", "clamp_radius_m", "thickness_m", "youngs_modulus_pa", "density_kg_m3", "poisson",
             "rpm")


def add_arguments(parser):
    from hdd_sim_ros.core.structure.drive import MODELS
    parser.add_argument("drive", help="drive YAML (e.g. config/drives/drive_2p5in.yaml)")
    parser.add_argument("--model", default="full", help=f"structure model: {', '.join(MODELS)} (default full)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="override a drive parameter, e.g. --set disk.rpm=7200 (repeatable)")
    parser.add_argument("--json", action="store_true", help="print the modes as JSON")
    parser.add_argument("--count", type=positive_int, default=30, help="number of modes (default 30)")


def run_modes(path, model="full", settings=(), count=30):
    """The JSON-able result of ``hdd-sim modes`` (see module docstring); ValueError on bad input."""
    from hdd_sim_ros.core.structure.drive import build_drive, load_drive_file
    from hdd_sim_ros.core.structure.modes import drive_modes
    path = Path(path)
    config = load_drive_file(path, settings)
    drive = build_drive(config, model)
    modes = drive_modes(drive.system, min(count, drive.model.n - 2))
    disk = {k: getattr(config.disk, k) for k in DISK_KEYS}
    return {"model": model, "modes": [m.as_dict() for m in modes], "disk": disk}


def main(args):
    try:
        result = run_modes(args.drive, args.model, args.set, args.count)
    except ValueError as exc:
        print(f"hdd-sim modes: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(result))
    else:
        print(f"model {result['model']}: {len(result['modes'])} modes")
        for i, m in enumerate(result["modes"], 1):
            print(f"  {i:3d} {m['freq_hz']:10.1f} Hz  {m['component']:8s} {m['label']}")
    return 0
