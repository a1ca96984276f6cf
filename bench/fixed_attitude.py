#!/usr/bin/env python3
"""Benchmark: grid convergence of the loads at a FIXED attitude (issue 12, graded vs uniform).

    .venv/bin/python bench/fixed_attitude.py [--slider FILE] [--attitude FH_NM PITCH_URAD ROLL_URAD]
        [--family graded|adaptive|uniform] [--grids 129 257 513] [--one-d]

A flight mixes the film's discretisation error with the attitude's response to it; at a
fixed attitude (fh, pitch, roll) the Reynolds equation is solved once per grid and the
load, pitch and roll moments (pressure part, and with the shear moment) are printed, so
two grid families can be compared on the same problem. Families as in
``bench/air_bearing.py``: ``graded`` (pressure+geometry criterion of a 33 x 33
flight: one fixed mapping for all n), ``adaptive`` (pressure criterion), ``uniform``
(uniform nodes, rail edges on nodes by the same stretch). ``--one-d``: ny = 1 (the film
averaged across the width by the exact face integrals; cheap, so n up to ~16k).

Each quantity gets the Richardson extrapolation and observed order of every three
consecutive grids (:func:`air_bearing.richardson`).

Measured (femto at 10.55 nm / 124 urad / -1.5 urad, README "Accuracy"): every family is
first order on the femto, whose rail edges are partly oblique (chamfered pad corners,
slanted step edges): a tensor grid cuts an oblique step at n-dependent points, and the
series/parallel face conductances are then first-order accurate there (the classic
non-grid-aligned interface). The same design with its oblique edges made grid-aligned
converges at order 2 on both families (``--one-d`` shows it in seconds).
"""
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")   # before numpy (bench/air_bearing.py)

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from air_bearing import FAMILIES, richardson  # noqa: E402
from hdd_sim_ros.core.airbearing.reynolds.equation import face_coefficients, solve_reynolds  # noqa: E402
from hdd_sim_ros.core.airbearing.reynolds.grid import make_grid  # noqa: E402
from hdd_sim_ros.core.airbearing.steady.attitude import _adapt, build_setup  # noqa: E402
from hdd_sim_ros.core.airbearing.steady.balance import ForceBalance  # noqa: E402
from hdd_sim_ros.core.airbearing.steady.fly import load_case  # noqa: E402

FEMTO = ROOT / "config" / "sliders" / "femto_multidepth.yaml"
QUANTITIES = (("F", "load (mN)", 1e3), ("Mp", "M_pitch (uN m)", 1e6), ("Mp_shear", "M_pitch+shear (uN m)", 1e6),
              ("Mr", "M_roll (uN m)", 1e6), ("Mr_shear", "M_roll+shear (uN m)", 1e6))


def family_options(case, family):
    """make_grid options of ``family``: the graded ones pick their features once (33 x 33 flight)."""
    opts = dict(FAMILIES[family])
    if "adapt" in opts:
        opts, _initial, _start = _adapt(case.geometry, case.conditions, opts, None, None, None, 1e-4,
                                        None, 40, "tvd")
    return opts


def loads_at(case, grid, theta, scheme="tvd"):
    """dict of F, Mp, Mr (pressure part) and Mp_shear, Mr_shear at ``theta`` on ``grid``."""
    st = build_setup(case.geometry, case.conditions, grid, theta[0], scheme=scheme)
    sol = solve_reynolds(st, face_coefficients(st, *theta), None, tol=1e-10)
    if not sol.converged:
        raise RuntimeError(f"Reynolds solve did not converge on {grid.nx} x {grid.ny}")
    th = np.asarray(theta, float)
    F, Mp, Mr = ForceBalance(st, case.conditions, case.geometry, None, False, None).loads(sol.P, th)
    _, Mps, Mrs = ForceBalance(st, case.conditions, case.geometry, None, True, None).loads(sol.P, th)
    return {"F": F, "Mp": Mp, "Mr": Mr, "Mp_shear": Mps, "Mr_shear": Mrs}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument("--slider", default=str(FEMTO))
    ap.add_argument("--attitude", nargs=3, type=float, default=(10.55, 124.0, -1.5),
                    metavar=("FH_NM", "PITCH_URAD", "ROLL_URAD"))
    ap.add_argument("--family", default="graded", choices=[f for f in FAMILIES if f != "snapped"])
    ap.add_argument("--grids", nargs="+", type=int, default=[129, 193, 257])
    ap.add_argument("--one-d", action="store_true", help="ny = 1 (width-averaged film)")
    ap.add_argument("--scheme", default="tvd")
    a = ap.parse_args(argv)
    case = load_case(a.slider)
    theta = (a.attitude[0] * 1e-9, a.attitude[1] * 1e-6, 0.0 if a.one_d else a.attitude[2] * 1e-6)
    opts = family_options(case, a.family)
    if a.one_d:
        opts.pop("features_y", None)
    rows = []
    for n in a.grids:
        t0 = time.perf_counter()
        g = make_grid(case.geometry, n, 1 if a.one_d else n, **opts)
        r = loads_at(case, g, theta, a.scheme)
        rows.append(r)
        print(f"{a.family} {n:5d}: " + "  ".join(f"{q} {r[q] * s:10.6f}" for q, _, s in QUANTITIES)
              + f"  ({time.perf_counter() - t0:.1f} s)", flush=True)
    for q, label, s in QUANTITIES:
        vals = [r[q] for r in rows]
        parts = []
        for k in range(3, len(vals) + 1):
            ext, p = richardson(a.grids[k - 3:k], vals[k - 3:k])
            parts.append(f"{a.grids[k - 3:k]}: " + (f"{ext * s:.6f} (order {p:.2f})" if ext is not None else p))
        print(f"Richardson {label}: " + ("; ".join(parts) if parts else "need 3 grids"))


if __name__ == "__main__":
    main()
