#!/usr/bin/env python3
"""Benchmark: a dynamic step of the slider over bit-patterned media against a smooth disk.

    PYTHONPATH=. .venv/bin/python bench/bpm_dynamics.py [--grid 65] [--steps 40] [--dt-us 0.1]
        [--pattern 2/18/25]

Times ``SliderDynamics.step`` on the femto design (N x N uniform, scheme tvd) after a
small tap, per step, for the smooth disk, a uniform pattern (complete and taylor tables:
the same film cost) and a two-zone disk (zones move: the face coefficients are rebuilt at
every step's time). Target (issue 13): the uniform pattern within 1.5x of smooth.
"""
import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hdd_sim_ros.core.airbearing.dynamics.slider_dynamics import SliderDynamics  # noqa: E402
from hdd_sim_ros.core.airbearing.steady.fly import load_case  # noqa: E402


def per_step(over, grid, steps, dt_s):
    case = load_case(ROOT / "config/sliders/femto_multidepth.yaml", overrides=over)
    dyn = SliderDynamics(case.geometry, case.conditions, grid=(grid, grid))
    for _ in range(3):   # warm: the tap, the first LUs
        dyn.step(dt_s, force=(2e-4, 0.0, 0.0))
    t0, c0 = time.perf_counter(), time.process_time()
    for _ in range(steps):
        dyn.step(dt_s)
    return (time.perf_counter() - t0) / steps, (time.process_time() - c0) / steps


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--grid", type=int, default=65)
    parser.add_argument("--steps", type=int, default=40)
    parser.add_argument("--dt-us", type=float, default=0.1)
    parser.add_argument("--pattern", default="2/18/25", help="H/D/P in nm")
    args = parser.parse_args()
    h, d, p = (float(v) for v in args.pattern.split("/"))
    pattern = {"height_nm": h, "island_diameter_nm": d, "pitch_nm": p}
    cases = {"smooth": {}, "pattern (complete)": {"operating.disk_pattern": pattern},
             "pattern (taylor 4)": {"operating.disk_pattern": {**pattern, "method": "taylor"}},
             "zones 3 deg + 2 deg": {"operating.disk_zones": [
                 {"wedge_deg": 3.0, "pattern": pattern},
                 {"wedge_deg": 2.0, "pattern": {**pattern, "island_diameter_nm": 0.75 * d}}]}}
    base = None
    for name, over in cases.items():
        wall, cpu = per_step(over, args.grid, args.steps, args.dt_us * 1e-6)
        base = cpu if base is None else base
        print(f"{name:22s} {wall * 1e3:7.1f} ms/step wall, {cpu * 1e3:7.1f} ms/step cpu, {cpu / base:5.2f}x smooth (cpu)",
              flush=True)


if __name__ == "__main__":
    sys.exit(main())
