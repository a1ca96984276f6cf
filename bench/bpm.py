#!/usr/bin/env python3
"""Benchmark: flying over bit-patterned media (homogenized Reynolds equation).

    .venv/bin/python bench/bpm.py [--grids 129 193] [--height-nm 2] [--diameter-nm 18] [--pitch-nm 25]

Prints the time to tabulate the pattern's effective gap (cell solves, once per pattern),
and per grid the femto design's smooth and patterned flights (FH, loss, wall time; the
design's own solver settings otherwise). No issue sets a target; it tracks what a
patterned flight costs against a smooth one.
"""
import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hdd_sim_ros.core.airbearing.bpm.homogenization import BitPattern, effective_gap  # noqa: E402
from hdd_sim_ros.core.airbearing.steady.fly import fly_case, load_case  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--grids", type=int, nargs="+", default=[129, 193])
    parser.add_argument("--height-nm", type=float, default=2.0)
    parser.add_argument("--diameter-nm", type=float, default=18.0)
    parser.add_argument("--pitch-nm", type=float, default=25.0)
    args = parser.parse_args()
    pattern = {"height_nm": args.height_nm, "island_diameter_nm": args.diameter_nm, "pitch_nm": args.pitch_nm}
    t0 = time.perf_counter()
    effective_gap(BitPattern(args.height_nm * 1e-9, args.diameter_nm * 1e-9, args.pitch_nm * 1e-9))
    print(f"effective-gap table: {time.perf_counter() - t0:.2f} s")
    design = ROOT / "config/sliders/femto_multidepth.yaml"
    for n in args.grids:
        grid = {"solver.nx": n, "solver.ny": n}
        smooth = fly_case(load_case(design, overrides=grid))
        patterned = fly_case(load_case(design, overrides={**grid, "operating.disk_pattern": pattern}))
        print(f"grid {n:3d}: smooth FH {smooth.fh_m * 1e9:.3f} nm in {smooth.wall_time_s:.2f} s; patterned FH "
              f"{patterned.fh_m * 1e9:.3f} nm (loss {(smooth.fh_m - patterned.fh_m) * 1e9:.3f} nm) in "
              f"{patterned.wall_time_s:.2f} s")


if __name__ == "__main__":
    sys.exit(main())
