"""Tune the default drive's disk to Table 3.1 (the HAA and base plate: tools/calibration/tune_parts.py).

    .venv/bin/python tools/calibration/tune_drive.py

Targets (reference Table 3.1): disk (0,0) 1043, (0,1) 1210/850, (0,2) 1604/885 Hz fwd/bwd
(clamped disk, stationary frame). scipy.optimize.least_squares on log-frequency errors over
thickness, clamp radius and rpm; prints the best parameters (copy them into
config/drives/drive_2p5in.yaml) and the errors.
"""
import sys
from pathlib import Path

import numpy as np
import scipy.optimize as so
import yaml

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from hdd_sim_ros.core.structure.assembly import assemble  # noqa: E402
from hdd_sim_ros.core.structure.drive import apply_overrides, build_part, load_drive_config  # noqa: E402
from hdd_sim_ros.core.structure.modes import drive_modes  # noqa: E402
from hdd_sim_ros.core.structure.ties import fix  # noqa: E402

RAW = yaml.safe_load((ROOT / "config" / "drives" / "drive_2p5in.yaml").read_text())


def part_modes(name, settings, count):
    cfg = load_drive_config(apply_overrides(RAW, settings))
    comp = build_part(cfg, name)
    fixes = [fix(comp, "clamp")]
    return drive_modes(assemble([comp], fixes=fixes), count)


def disk_freqs(x):
    h, b, rpm = x
    modes = part_modes("disk", [f"disk.thickness_m={h}", f"disk.clamp_radius_m={b}", f"disk.rpm={rpm}"], 10)
    pick = {}
    for m in modes:
        pick.setdefault((m.nodal_circles, m.nodal_diameters, m.direction), m.freq_hz)
    keys = [(0, 0, "standing"), (0, 1, "forward"), (0, 1, "backward"), (0, 2, "forward"), (0, 2, "backward")]
    return np.array([pick.get(k, 1e-3) for k in keys])


TUNE = {  # name: (function, start, lower, upper, targets)
    "disk": (disk_freqs, [8e-4, 1.05e-2, 10800.0], [3e-4, 6e-3, 3000.0], [2e-3, 1.6e-2, 20000.0],
             [1043.0, 1210.0, 850.0, 1604.0, 885.0]),
}


def tune(name):
    fn, x0, lo, hi, target = TUNE[name]
    scale = np.array(x0)
    res = so.least_squares(lambda z: np.log(fn(z * scale) / target), np.ones(len(x0)),
                           bounds=(np.array(lo) / scale, np.array(hi) / scale), diff_step=1e-3, max_nfev=40)
    x = res.x * scale
    f = fn(x)
    print(f"{name}: params {np.array2string(x, precision=5)}")
    for got, want in zip(f, target):
        print(f"   {got:8.1f} Hz  target {want:7.1f}  error {100 * (got / want - 1):+6.1f} %")
    return x, f


if __name__ == "__main__":
    for name in sys.argv[1:] or list(TUNE):
        tune(name)
