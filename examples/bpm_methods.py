"""Taylor against complete homogenization (issue 13, item 2; reference 5.3.2, Fig. 5.6,
Table 5.2): the coefficient error against expansion order on the femto's range of gaps,
and the flying-height difference on Fig. 5.7's cases with the cost of each method.

Flies ``config/sliders/femto_multidepth.yaml`` (N x N uniform grid, scheme tvd) over
islands of pitch 25 nm at the recess ratios and pattern heights asked for, with the
complete cell solves, the Taylor expansion (orders asked for) and the averaging method;
prints the FH loss of each, the Taylor and averaging FH difference from the complete one
in % of the FH loss, and the seconds each took (effective-gap table, flight). Writes
``OUT/bpm_methods.json``.

Usage::

    PYTHONPATH=. .venv/bin/python examples/bpm_methods.py [--grid 65] [--out bags/bpm_methods]
        [--heights-nm 1 2 3] [--recess 0.25 0.5 0.75] [--orders 2 3 4]
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

PITCH_NM = 25.0


def coefficient_errors(heights_nm, orders, h_min_nm=5.0):
    """{h_p: {order: (max rel error of a, of t)}} on gaps h_min .. 100 h_p (the table range
    above the femto's smallest gap)."""
    from hdd_sim_ros.core.airbearing.bpm.homogenization import BitPattern
    from hdd_sim_ros.core.airbearing.bpm.taylor import taylor_error_table
    out = {}
    for hp in heights_nm:
        p = BitPattern(hp * 1e-9, 18e-9, PITCH_NM * 1e-9)
        out[hp] = taylor_error_table(p, np.geomspace(h_min_nm * 1e-9, 100 * hp * 1e-9, 40), orders=orders)
    return out


def fly(grid, pattern=None):
    from hdd_sim_ros.core.airbearing.bpm.homogenization import effective_gap
    from hdd_sim_ros.core.airbearing.steady.fly import fly_case, load_case
    over = {"solver.nx": grid, "solver.ny": grid, "solver.grid": "uniform", "solver.scheme": "tvd"}
    table_s = 0.0
    if pattern is not None:
        over["operating.disk_pattern"] = pattern
        case = load_case(ROOT / "config/sliders/femto_multidepth.yaml", overrides=over)
        t0 = time.perf_counter()
        effective_gap(case.conditions.disk_pattern)   # the cached table the flight will use
        table_s = time.perf_counter() - t0
    else:
        case = load_case(ROOT / "config/sliders/femto_multidepth.yaml", overrides=over)
    r = fly_case(case)
    if not r.converged:
        raise SystemExit(f"flight did not converge: {r.message}")
    return r.min_gap_m * 1e9, table_s, r.wall_time_s


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--grid", type=int, default=65)
    parser.add_argument("--out", default="bags/bpm_methods")
    parser.add_argument("--heights-nm", type=float, nargs="+", default=[1.0, 2.0, 3.0])
    parser.add_argument("--recess", type=float, nargs="+", default=[0.25, 0.5, 0.75])
    parser.add_argument("--orders", type=int, nargs="+", default=[2, 3, 4])
    args = parser.parse_args()
    report = {"grid": args.grid, "coefficient_error": {}, "cases": []}
    for hp, errs in coefficient_errors(args.heights_nm, list(range(0, 7))).items():
        report["coefficient_error"][str(hp)] = {str(k): {"a": v[0], "t": v[1]} for k, v in errs.items()}
        print(f"h_p {hp:g} nm: Taylor error vs order (a, t): "
              + "  ".join(f"{k}: {v[0]:.1e}/{v[1]:.1e}" for k, v in errs.items()), flush=True)
    smooth, _t, smooth_s = fly(args.grid)
    print(f"smooth: min FH {smooth:.4f} nm ({smooth_s:.1f} s)", flush=True)
    report["smooth_min_fh_nm"] = smooth
    for recess in args.recess:
        d = PITCH_NM * math.sqrt(4 * (1 - recess) / math.pi)
        for hp in args.heights_nm:
            base = {"height_nm": hp, "island_diameter_nm": d, "pitch_nm": PITCH_NM}
            case = {"recess": recess, "height_nm": hp, "methods": {}}
            runs = [("complete", base)] + [(f"taylor{n}", {**base, "method": "taylor", "taylor_order": n})
                                           for n in args.orders] + [("averaging", {**base, "method": "averaging"})]
            for name, pattern in runs:
                fh, table_s, flight_s = fly(args.grid, pattern)
                case["methods"][name] = {"min_fh_nm": fh, "loss_nm": smooth - fh, "table_s": table_s,
                                         "flight_s": flight_s}
            ref = case["methods"]["complete"]["loss_nm"]
            for m in case["methods"].values():
                m["fh_difference_pct_of_loss"] = 100.0 * (m["loss_nm"] - ref) / ref
            print(f"recess {recess:.2f} h_p {hp:g} nm: loss complete {ref:.4f} nm; "
                  + "; ".join(f"{k} {m['fh_difference_pct_of_loss']:+.3f} % (table {m['table_s']:.2f} s, "
                              f"flight {m['flight_s']:.1f} s)" for k, m in case["methods"].items() if k != "complete")
                  + f"; complete table {case['methods']['complete']['table_s']:.2f} s", flush=True)
            report["cases"].append(case)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "bpm_methods.json").write_text(json.dumps(report, indent=1))
    print(f"wrote {out / 'bpm_methods.json'}")


if __name__ == "__main__":
    sys.exit(main())
