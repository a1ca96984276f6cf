#!/usr/bin/env python3
"""Benchmark: slider dynamics on the transient air bearing (the tap test of `hdd-sim dynamics`).

    .venv/bin/python bench/slider_dynamics.py [--grids 33 65] [--duration-us 60] [--dt-us 0.05]

For each uniform grid, taps the femto design (config/sliders/femto_multidepth.yaml) and
prints the wall time per time step (median over the run; steady flight excluded), the
slider Newton iterations per step, the fresh LU factorisations of the pressure Jacobian
(the rest are chord iterations with the kept LU), and the identified air-bearing modes.
No issue sets a target yet; it tracks the cost of a dynamic step.
"""
import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hdd_sim_ros.core.airbearing.reynolds import transient  # noqa: E402
from hdd_sim_ros.core.airbearing.steady.fly import load_case  # noqa: E402
from hdd_sim_ros.core.airbearing.dynamics.modal_id import identify_modes  # noqa: E402
from hdd_sim_ros.core.airbearing.dynamics.slider_dynamics import SliderDynamics  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--grids", type=int, nargs="+", default=[33, 65])
    parser.add_argument("--duration-us", type=float, default=60.0)
    parser.add_argument("--dt-us", type=float, default=0.05)
    args = parser.parse_args()
    case = load_case(ROOT / "config/sliders/femto_multidepth.yaml")
    L, W = case.geometry.length_m, case.geometry.width_m
    dt, tap = args.dt_us * 1e-6, 0.5e-6
    steps = int(round(args.duration_us / args.dt_us))
    fresh = [0]
    solve = transient.solve_reynolds

    def counted(*a, **k):
        fresh[0] += 1
        return solve(*a, **k)

    transient.solve_reynolds = counted
    for n in args.grids:
        t0 = time.perf_counter()
        dyn = SliderDynamics(case.geometry, case.conditions, grid=(n, n), scheme="tvd")
        setup_s = time.perf_counter() - t0
        fresh[0] = 0
        amp = 0.05 * case.conditions.preload_n * np.array([1.0, 0.1 * L, 0.1 * W])
        wall, iters, ys = [], [], []
        for k in range(1, steps + 1):
            t = k * dt
            t1 = time.perf_counter()
            st = dyn.step(dt, amp * (np.sin(np.pi * t / tap) if t < tap else 0.0))
            wall.append(time.perf_counter() - t1)
            iters.append(st.iterations)
            if t > tap:
                ys.append((dyn.attitude() - dyn.T @ dyn.q_s) / dyn.scale)
        modes = [m for m in identify_modes(np.array(ys), dt, order=6) if m.frequency_hz > 0]
        print(f"grid {n:3d} x {n:<3d}: {np.median(wall) * 1e3:6.1f} ms/step median (p90 "
              f"{np.percentile(wall, 90) * 1e3:.1f}), {np.mean(iters):.2f} Newton iterations/step, "
              f"{fresh[0]} fresh LUs in {steps} steps; steady flight {setup_s:.2f} s; modes "
              + ", ".join(f"{m.frequency_hz / 1e3:.1f} kHz (zeta {m.damping_ratio:.4f})" for m in modes))


if __name__ == "__main__":
    sys.exit(main())
