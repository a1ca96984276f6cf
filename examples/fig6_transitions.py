"""Reference 6.2 (Figs. 6.2-6.9) in our seconds: the femto flown across data/servo zones.

Three zoned disks, each a data zone followed by a servo zone, repeating:

* "different": data and servo patterns of the same height, different recess ratios
  (6.2.1: they fly at different clearances), servo wedge ``--servo-deg``;
* "shorter": the same patterns with a servo wedge ten times shorter (Fig. 6.5);
* "same": a servo pattern of another height whose recess ratio is chosen (secant on the
  island diameter, steady flights) to give the data pattern's steady minimum clearance
  (6.2.2, Fig. 6.7).

Prints the steady clearances and each run's peak-to-peak clearance, pitch and roll after
the slider first meets the servo zone; writes ``OUT/<case>/transition.png`` and
``OUT/fig6_transitions.json``. The data wedge defaults to 3 deg (just longer than the
slider's 2.4 deg at 20 mm) so that the servo arrives after ~13 us; the reference's 20 deg
only adds steady flight between the transitions.

Usage::

    PYTHONPATH=. .venv/bin/python examples/fig6_transitions.py [--grid 33] [--dt-us 1]
        [--duration-us 200] [--out bags/fig6]
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

PITCH_NM = 25.0
DESIGN = ROOT / "config/sliders/femto_multidepth.yaml"


def diameter(recess):
    return PITCH_NM * math.sqrt(4 * (1 - recess) / math.pi)


def steady_clearance_nm(grid, pattern):
    from hdd_sim_ros.core.airbearing.steady.attitude import solve_attitude
    from hdd_sim_ros.core.airbearing.steady.fly import load_case
    case = load_case(DESIGN, overrides={"operating.disk_pattern": pattern})
    r = solve_attitude(case.geometry, case.conditions, grid=(grid, grid), scheme="tvd", tol=1e-6)
    if not r.converged:
        raise SystemExit(f"steady flight did not converge: {r.message}")
    return r.min_gap_m * 1e9


def same_clearance_partner(grid, target_nm, height_nm, d0, d1, tol_nm=2e-3):
    """Island diameter of a pattern of ``height_nm`` with steady clearance ``target_nm``."""
    f0 = steady_clearance_nm(grid, {"height_nm": height_nm, "island_diameter_nm": d0, "pitch_nm": PITCH_NM}) - target_nm
    f1 = steady_clearance_nm(grid, {"height_nm": height_nm, "island_diameter_nm": d1, "pitch_nm": PITCH_NM}) - target_nm
    for _ in range(8):
        if abs(f1) < tol_nm:
            break
        d0, d1, f0 = d1, min(PITCH_NM, max(1.0, d1 - f1 * (d1 - d0) / (f1 - f0))), f1
        f1 = steady_clearance_nm(grid, {"height_nm": height_nm, "island_diameter_nm": d1, "pitch_nm": PITCH_NM}) - target_nm
    return d1, f1 + target_nm


def run(grid, dt_us, duration_us, zones, plots):
    from hdd_sim_ros.cli.transition import write_plots
    from hdd_sim_ros.core.airbearing.dynamics.transition import fly_transitions
    from hdd_sim_ros.core.airbearing.steady.fly import load_case
    case = load_case(DESIGN, overrides={"operating.disk_zones": zones})
    r = fly_transitions(case.geometry, case.conditions, grid=(grid, grid), dt_s=dt_us * 1e-6,
                        duration_s=duration_us * 1e-6)
    write_plots(r, plots)
    met = r.zone_share[:, 1] > 0
    start = float(r.t_s[met.argmax()]) if met.any() else float(r.t_s[-1])
    pp = r.peak_to_peak(after_s=start)
    return {"zones": zones, "steady_min_clearance_nm": r.min_gap_m[0] * 1e9,
            "min_clearance_nm": [float(r.min_gap_m.min()) * 1e9, float(r.min_gap_m.max()) * 1e9],
            "servo_reached_us": start * 1e6,
            "peak_to_peak": {"min_clearance_nm": pp["min_gap_m"] * 1e9, "pitch_urad": pp["pitch_rad"] * 1e6,
                             "roll_urad": pp["roll_rad"] * 1e6},
            "steps": r.steps, "wall_time_s": r.wall_time_s, "step_s": r.step_s}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--grid", type=int, default=33)
    parser.add_argument("--dt-us", type=float, default=1.0)
    parser.add_argument("--duration-us", type=float, default=200.0)
    parser.add_argument("--height-nm", type=float, default=2.0)
    parser.add_argument("--data-deg", type=float, default=3.0)
    parser.add_argument("--servo-deg", type=float, default=2.0)
    parser.add_argument("--out", default="bags/fig6")
    args = parser.parse_args()
    data = {"height_nm": args.height_nm, "island_diameter_nm": diameter(0.75), "pitch_nm": PITCH_NM}
    servo = {"height_nm": args.height_nm, "island_diameter_nm": diameter(0.5), "pitch_nm": PITCH_NM}
    c_data = steady_clearance_nm(args.grid, data)
    c_servo = steady_clearance_nm(args.grid, servo)
    print(f"steady min clearance: data (recess 0.75) {c_data:.3f} nm, servo (recess 0.50) {c_servo:.3f} nm", flush=True)
    h2 = 1.5 * args.height_nm
    d_same, c_same = same_clearance_partner(args.grid, c_data, h2, diameter(0.5), diameter(0.45))
    same = {"height_nm": h2, "island_diameter_nm": d_same, "pitch_nm": PITCH_NM}
    print(f"same-clearance servo: h_p {h2:g} nm, d {d_same:.3f} nm (recess "
          f"{1 - math.pi * d_same**2 / (4 * PITCH_NM**2):.3f}): {c_same:.3f} nm", flush=True)
    out = Path(args.out)
    report = {"grid": args.grid, "dt_us": args.dt_us, "steady_nm": {"data": c_data, "servo": c_servo, "same": c_same},
              "cases": {}}
    cases = {"different": [{"wedge_deg": args.data_deg, "pattern": data}, {"wedge_deg": args.servo_deg, "pattern": servo}],
             "shorter": [{"wedge_deg": args.data_deg, "pattern": data}, {"wedge_deg": args.servo_deg / 10, "pattern": servo}],
             "same": [{"wedge_deg": args.data_deg, "pattern": data}, {"wedge_deg": args.servo_deg, "pattern": same}]}
    for name, zones in cases.items():
        res = run(args.grid, args.dt_us, args.duration_us, zones, out / name)
        report["cases"][name] = res
        pp = res["peak_to_peak"]
        print(f"{name}: peak-to-peak clearance {pp['min_clearance_nm']:.4f} nm, pitch {pp['pitch_urad']:.3f} urad, "
              f"roll {pp['roll_urad']:.3f} urad ({res['steps']} steps, {res['step_s'] * 1e3:.0f} ms per step)",
              flush=True)
    out.mkdir(parents=True, exist_ok=True)
    (out / "fig6_transitions.json").write_text(json.dumps(report, indent=1))
    print(f"wrote {out / 'fig6_transitions.json'}")


if __name__ == "__main__":
    sys.exit(main())
