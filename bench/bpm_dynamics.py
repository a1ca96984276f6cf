#!/usr/bin/env python3
"""Benchmark: a dynamic step of the slider over bit-patterned media against a smooth disk.

    PYTHONPATH=. .venv/bin/python bench/bpm_dynamics.py [--grid 65] [--steps 20] [--rounds 3] [--dt-us 0.1]
        [--pattern 2/18/25] [--map-grid 33] [--map-workers 2] [--skip-steps | --skip-map]

Times ``SliderDynamics.step`` on the femto design (N x N uniform, scheme tvd) after a
small tap, per step (the least of ``--rounds`` interleaved rounds of ``--steps``), for the smooth disk, a uniform pattern (complete and taylor tables:
the same film cost) and a two-zone disk (zones move: the face coefficients are rebuilt at
every step's time). Target (issue 13): the uniform pattern within 1.5x of smooth.

Then the wall time of a 9-design stability map (``hdd-sim stability``: pattern heights 1, 2,
3 nm x recess ratios 0.25, 0.5, 0.75, pitch 25 nm, taylor, the map's default tap test on
``--map-grid``) on a local dask cluster of ``--map-workers``, with its table; the map's
folder (``--map-out``, default a temporary one) keeps stability.json and stability_map.png.
"""
import argparse
import contextlib
import io
import json
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hdd_sim_ros.core.airbearing.dynamics.slider_dynamics import SliderDynamics  # noqa: E402
from hdd_sim_ros.core.airbearing.steady.fly import load_case  # noqa: E402


def warmed(over, grid, dt_s):
    """The femto's SliderDynamics over ``over``, warmed (the tap, the first LUs)."""
    case = load_case(ROOT / "config/sliders/femto_multidepth.yaml", overrides=over)
    dyn = SliderDynamics(case.geometry, case.conditions, grid=(grid, grid))
    for _ in range(3):
        dyn.step(dt_s, force=(2e-4, 0.0, 0.0))
    return dyn


def per_step(dyn, steps, dt_s):
    """(wall s, cpu s) per step of ``steps`` steps."""
    t0, c0 = time.perf_counter(), time.process_time()
    for _ in range(steps):
        dyn.step(dt_s)
    return (time.perf_counter() - t0) / steps, (time.process_time() - c0) / steps


def stability_map(grid, workers, out):
    """(wall s, the map's JSON) of the 9-design map (module docstring)."""
    from hdd_sim_ros.cli.main import main as hdd_sim
    argv = ["stability", str(ROOT / "config/sliders/femto_multidepth.yaml"), "--pattern-height-nm", "1", "2", "3",
            "--recess-ratio", "0.25", "0.5", "0.75", "--grid", str(grid), "--workers", str(workers), "--out", out,
            "--json"]
    stdout = io.StringIO()
    t0 = time.perf_counter()
    with contextlib.redirect_stdout(stdout):
        code = hdd_sim(argv)
    wall = time.perf_counter() - t0
    if code not in (0, 1):
        raise SystemExit(f"hdd-sim stability failed (exit {code})")
    return wall, json.loads(stdout.getvalue())


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--grid", type=int, default=65)
    parser.add_argument("--steps", type=int, default=20, help="steps per round (default 20)")
    parser.add_argument("--rounds", type=int, default=3, help="interleaved rounds; the least time counts (default 3)")
    parser.add_argument("--dt-us", type=float, default=0.1)
    parser.add_argument("--pattern", default="2/18/25", help="H/D/P in nm")
    parser.add_argument("--map-grid", type=int, default=33)
    parser.add_argument("--map-workers", type=int, default=2)
    parser.add_argument("--map-out", default=None, help="the map's folder (default: a temporary one)")
    skip = parser.add_mutually_exclusive_group()
    skip.add_argument("--skip-steps", action="store_true", help="only the stability map")
    skip.add_argument("--skip-map", action="store_true", help="only the time per step")
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores", flush=True)
    if not args.skip_steps:
        step_times(args)
    if not args.skip_map:
        from hdd_sim_ros.cli.stability import table_lines
        with tempfile.TemporaryDirectory() as tmp:
            wall, out = stability_map(args.map_grid, args.map_workers, args.map_out or tmp)
        print(f"stability map, 9 designs on {args.map_grid} x {args.map_grid}, {out['workers']} workers: "
              f"{wall:.1f} s wall ({out['designs_run']} run, {out['designs_from_store']} from the store)")
        print("\n".join(table_lines(out["designs"])))
    print(f"load average {os.getloadavg()[0]:.2f} at the end", flush=True)


def step_times(args):
    h, d, p = (float(v) for v in args.pattern.split("/"))
    pattern = {"height_nm": h, "island_diameter_nm": d, "pitch_nm": p}
    cases = {"smooth": {}, "pattern (complete)": {"operating.disk_pattern": pattern},
             "pattern (taylor 4)": {"operating.disk_pattern": {**pattern, "method": "taylor"}},
             "zones 3 deg + 2 deg": {"operating.disk_zones": [
                 {"wedge_deg": 3.0, "pattern": pattern},
                 {"wedge_deg": 2.0, "pattern": {**pattern, "island_diameter_nm": 0.75 * d}}]}}
    dt_s = args.dt_us * 1e-6
    dyns = {name: warmed(over, args.grid, dt_s) for name, over in cases.items()}
    best = {name: (float("inf"), float("inf")) for name in cases}
    for _ in range(args.rounds):   # interleaved rounds, the least per case: the load's noise falls out
        for name, dyn in dyns.items():
            wall, cpu = per_step(dyn, args.steps, dt_s)
            best[name] = (min(best[name][0], wall), min(best[name][1], cpu))
    base = best["smooth"][1]
    for name, (wall, cpu) in best.items():
        print(f"{name:22s} {wall * 1e3:7.1f} ms/step wall, {cpu * 1e3:7.1f} ms/step cpu, {cpu / base:5.2f}x smooth (cpu)",
              flush=True)


if __name__ == "__main__":
    sys.exit(main())
