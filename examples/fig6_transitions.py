"""Reference 6.2 (Figs. 6.2-6.9) in our seconds: the femto flown across data/servo zones.

Three zoned disks, each a data zone followed by a servo zone, repeating:

* "different": data and servo patterns of the same height, different recess ratios
  (6.2.1: they fly at different clearances), servo wedge ``--servo-deg``;
* "shorter": the same patterns with a servo wedge ten times shorter (Fig. 6.5);
* "same": a servo pattern of another height whose island diameter is chosen (Brent's root
  on the steady minimum clearance, to 1e-3 nm) to give the data pattern's steady minimum
  clearance (6.2.2, Fig. 6.7);
* "same_shorter": the "same" patterns with the servo wedge ten times shorter (the
  reference's 6.2.2 used 0.2 deg; compare with "shorter");
* "same_film": the same height with the diameter that gives the data pattern's effective
  H^3 a(h) at the data's steady minimum clearance: the film under the trailing pad matched
  locally rather than the whole flight (what the trailing pad sees when it crosses a
  boundary).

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


def same_clearance_partner(grid, target_nm, height_nm, d_lo, d_hi, tol_nm=1e-3):
    """Island diameter of a pattern of ``height_nm`` whose steady minimum clearance is
    ``target_nm`` within ``tol_nm``: Brent's root of clearance(d) - target on [d_lo, d_hi]."""
    from scipy.optimize import brentq

    def miss(d):
        return steady_clearance_nm(grid, {"height_nm": height_nm, "island_diameter_nm": d, "pitch_nm": PITCH_NM}) - target_nm
    d = brentq(miss, d_lo, d_hi, xtol=1e-4, rtol=1e-12)
    c = miss(d) + target_nm
    if abs(c - target_nm) > tol_nm:
        raise SystemExit(f"same-clearance partner: {c:.4f} nm, not within {tol_nm} nm of {target_nm:.4f} nm")
    return d, c


def same_film_partner(gap_nm, data, height_nm, d_lo, d_hi):
    """Island diameter of a pattern of ``height_nm`` with the data pattern's effective H^3
    (a, the Poiseuille coefficient) at the gap ``gap_nm``: the film under the trailing pad
    matched locally instead of the whole flight (cell problems only, no flights)."""
    from scipy.optimize import brentq

    from hdd_sim_ros.core.airbearing.bpm.homogenization import BitPattern, EffectiveGap
    h = [gap_nm * 1e-9]
    target = EffectiveGap(BitPattern(data["height_nm"] * 1e-9, data["island_diameter_nm"] * 1e-9, PITCH_NM * 1e-9))(h)[0][0]

    def miss(d):
        return EffectiveGap(BitPattern(height_nm * 1e-9, d * 1e-9, PITCH_NM * 1e-9))(h)[0][0] / target - 1.0
    return brentq(miss, d_lo, d_hi, xtol=1e-6)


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
    d_same, c_same = same_clearance_partner(args.grid, c_data, h2, diameter(0.6), diameter(0.3))
    same = {"height_nm": h2, "island_diameter_nm": d_same, "pitch_nm": PITCH_NM}
    print(f"same-clearance servo: h_p {h2:g} nm, d {d_same:.4f} nm (recess "
          f"{1 - math.pi * d_same**2 / (4 * PITCH_NM**2):.4f}): {c_same:.4f} nm", flush=True)
    d_film = same_film_partner(c_data, data, h2, diameter(0.7), diameter(0.3))
    film = {"height_nm": h2, "island_diameter_nm": d_film, "pitch_nm": PITCH_NM}
    c_film = steady_clearance_nm(args.grid, film)
    print(f"same-film servo (a(h) of the data pattern at {c_data:.3f} nm): h_p {h2:g} nm, d {d_film:.4f} nm (recess "
          f"{1 - math.pi * d_film**2 / (4 * PITCH_NM**2):.4f}): {c_film:.4f} nm", flush=True)
    out = Path(args.out)
    report = {"grid": args.grid, "dt_us": args.dt_us,
              "steady_nm": {"data": c_data, "servo": c_servo, "same": c_same, "same_film": c_film}, "cases": {}}
    cases = {"different": [{"wedge_deg": args.data_deg, "pattern": data}, {"wedge_deg": args.servo_deg, "pattern": servo}],
             "shorter": [{"wedge_deg": args.data_deg, "pattern": data}, {"wedge_deg": args.servo_deg / 10, "pattern": servo}],
             "same": [{"wedge_deg": args.data_deg, "pattern": data}, {"wedge_deg": args.servo_deg, "pattern": same}],
             "same_shorter": [{"wedge_deg": args.data_deg, "pattern": data},
                              {"wedge_deg": args.servo_deg / 10, "pattern": same}],
             "same_film": [{"wedge_deg": args.data_deg, "pattern": data}, {"wedge_deg": args.servo_deg, "pattern": film}]}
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
