#!/usr/bin/env python3
"""Benchmark: time per steady flying-attitude solve (issue: steady attitude in <= 3 s).

    .venv/bin/python bench/air_bearing_speed.py [--grids 129 257] [--repeat 3] [--case femto tfc3]
                                                [--profile]

Designs: the shipped femto (``config/sliders/femto_multidepth.yaml``) and the CML case
``config/cml_cases/tfc3``, loaded with ``fly.load_case`` and flown with
``fly.fly_case(case, tensor=True, grid=(n, n))`` (the graded tensor grid for a case that names none). For each case and grid: the median over ``--repeat``
runs of the wall time and of the process (CPU) time of the whole solve, of which the
time of :func:`.attitude.build_setup` on the finest grid (recess sampling and face
quadrature: attitude-independent), the attitude iterations and FH, pitch, roll (printed
with 9 digits so runs of two versions can be compared to the solver tolerance). The
machine load (``os.getloadavg``) is printed before and after: on a shared machine the wall
time is noisy, the CPU time less so.
"""
import argparse
import cProfile
import os
import pstats
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hdd_sim_ros.core.airbearing.steady.attitude import build_setup  # noqa: E402
from hdd_sim_ros.core.airbearing.steady.fly import fly_case, load_case  # noqa: E402
from hdd_sim_ros.core.airbearing.reynolds.grid import make_grid  # noqa: E402

CASES = {"femto": dict(slider=ROOT / "config" / "sliders" / "femto_multidepth.yaml"),
         "tfc3": dict(cml_dir=ROOT / "config" / "cml_cases" / "tfc3")}


def load():
    return "load average %.2f %.2f %.2f" % os.getloadavg()


def time_solve(case, n, repeat):
    """Medians (wall_s, cpu_s, setup_s) over ``repeat`` solves and the last result."""
    walls, cpus, setups = [], [], []
    r = None
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        r = fly_case(case, tensor=True, grid=(n, n))
        walls.append(time.perf_counter() - t)
        cpus.append(time.process_time() - c)
        g = make_grid(case.geometry, n, n)
        t = time.perf_counter()
        build_setup(case.geometry, case.conditions, g, r.fh_m)
        setups.append(time.perf_counter() - t)
    return float(np.median(walls)), float(np.median(cpus)), float(np.median(setups)), r


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grids", type=int, nargs="+", default=[129, 257])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--case", nargs="+", default=list(CASES), choices=list(CASES))
    ap.add_argument("--profile", action="store_true", help="cProfile one solve per grid")
    a = ap.parse_args(argv)
    print(load())
    print(f"{'case':6s} {'grid':>9s} {'wall s':>7s} {'cpu s':>7s} {'setup s':>7s} {'it':>3s} "
          f"{'FH nm':>12s} {'pitch urad':>12s} {'roll urad':>12s}  converged")
    for name in a.case:
        case = load_case(**CASES[name])
        for n in a.grids:
            if a.profile:
                pr = cProfile.Profile()
                pr.enable()
                fly_case(case, tensor=True, grid=(n, n))
                pr.disable()
                pstats.Stats(pr).sort_stats("tottime").print_stats(15)
            wall, cpu, setup, r = time_solve(case, n, a.repeat)
            print(f"{name:6s} {n:4d}x{n:<4d} {wall:7.2f} {cpu:7.2f} {setup:7.2f} {r.iterations:3d} "
                  f"{r.fh_m * 1e9:12.9f} {r.pitch_rad * 1e6:12.9f} {r.roll_rad * 1e6:12.9f}  "
                  f"{r.converged} {'' if r.converged else r.message}", flush=True)
    print(load())


if __name__ == "__main__":
    main()
