"""Air-bearing modes of a flying slider: tap it, record the response, identify the modes.

    hdd-sim dynamics config/sliders/femto_multidepth.yaml [--grid 65] [--dt-us 0.05]
        [--duration-us 100] [--pattern 2/18/25 [--pattern-method taylor]] [--json] [--plots DIR]
    hdd-sim dynamics --cml FOLDER ...                        (CML Air rail.dat + run.dat)

Over bit-patterned media (the design's operating.disk_pattern, or --pattern H/D/P in nm)
the film is the homogenized one of the moving disk (reference eq. 5.12, section 6.3).

The slider flies at its steady attitude on a uniform grid, a short pulse of force and
moments taps it, and the free response gives the air-bearing modes (natural frequency,
damping ratio, pitch/roll/vertical, nodal line; with three modes, each mode's modal stiffness
per metre of its largest gap change): reference section 6.3. See
hdd_sim_ros/core/airbearing/dynamics/tap_test.py.
"""
import json
import sys

import numpy as np

from hdd_sim_ros.cli.arg_types import grid_nodes, positive_float, positive_int
from hdd_sim_ros.cli.pattern_args import add_pattern_arguments, pattern_overrides
from hdd_sim_ros.cli.steady import add_arguments as add_slider_arguments, load_case
from hdd_sim_ros.units import HZ_PER_KHZ, M_PER_MM, M_PER_NM, RAD_PER_URAD, S_PER_US


def add_arguments(parser):
    add_slider_arguments(parser, plots_help="write tap_response.png and tap_spectrum.png into DIR")
    parser.add_argument("--grid", type=grid_nodes, default=65, metavar="N", help="N x N uniform grid (default 65)")
    parser.add_argument("--dt-us", type=positive_float, default=0.05, help="time step in us (default 0.05)")
    parser.add_argument("--duration-us", type=positive_float, default=100.0,
                        help="simulated time in us (default 100)")
    parser.add_argument("--tap-us", type=positive_float, default=0.5, help="tap pulse width in us (default 0.5)")
    parser.add_argument("--modes", type=positive_int, default=3, help="oscillating modes sought (default 3)")
    add_pattern_arguments(parser)


def _progress(step, steps, t_s, wall_s):
    eta = wall_s * (steps - step) / step
    print(f"[dynamics] step {step}/{steps}  t = {t_s / S_PER_US:.2f} us  elapsed {wall_s:.1f} s  ETA {eta:.1f} s",
          file=sys.stderr, flush=True)


def pattern_summary(pattern):
    """JSON-ready description of a disk pattern (None: smooth)."""
    if pattern is None:
        return None
    return {"height_nm": pattern.height_m / M_PER_NM, "island_diameter_nm": pattern.diameter_m / M_PER_NM,
            "pitch_nm": pattern.pitch_m / M_PER_NM, "recess_ratio": pattern.recess_ratio, "method": pattern.method,
            "disk_motion": pattern.disk_motion}


def summary(result, grid, dt_s, pattern=None):
    """JSON-ready summary, units in the key names."""
    def shape(m):
        fh, pitch, roll = np.real(m.mode.shape)
        return {"fh_nm": fh / M_PER_NM, "pitch_urad": pitch / RAD_PER_URAD, "roll_urad": roll / RAD_PER_URAD}
    def modal(m):
        if m.modal is None:
            return {}
        return {"modal_mass_kg": m.modal.mass_kg, "modal_stiffness_n_m": m.modal.stiffness_n_m,
                "modal_damping_n_s_m": m.modal.damping_n_s_m}
    fh, pitch, roll = result.steady
    return {
        "steady": {"fh_nm": fh / M_PER_NM, "pitch_urad": pitch / RAD_PER_URAD, "roll_urad": roll / RAD_PER_URAD},
        "modes": [{"frequency_khz": m.mode.frequency_hz / HZ_PER_KHZ, "damping_ratio": m.mode.damping_ratio,
                   "label": m.label, "nodal_x_mm": None if m.nodal_x_m is None else m.nodal_x_m / M_PER_MM,
                   "share": m.mode.share, "shape": shape(m), **modal(m)} for m in result.modes],
        "min_gap_nm": float(np.min(result.min_gap_m)) / M_PER_NM,
        "grid": {"nx": int(grid), "ny": int(grid)},
        "dt_us": dt_s / S_PER_US,
        "steps": int(result.steps),
        "wall_time_s": result.wall_time_s,
        "disk_pattern": pattern_summary(pattern),
    }


def main(args):
    from hdd_sim_ros.core.airbearing.dynamics.tap_test import tap_test
    try:
        args.set = list(args.set) + [f"{k}={json.dumps(v)}" for k, v in pattern_overrides(args).items()]
        case = load_case(args)
        if hasattr(case.conditions.disk_pattern, "zones"):
            raise ValueError("operating.disk_zones: a tap test needs one pattern (or none); fly zones with "
                             "hdd-sim transition")
        result = tap_test(case.geometry, case.conditions, grid=(args.grid, args.grid), dt_s=args.dt_us * S_PER_US,
                          duration_s=args.duration_us * S_PER_US, tap_s=args.tap_us * S_PER_US, modes=args.modes,
                          forces=case.forces if case.forces is not None and case.forces.any else None,
                          progress=_progress)
    except (ValueError, OSError) as exc:
        print(f"hdd-sim dynamics: {exc}", file=sys.stderr)
        return 2
    out = summary(result, args.grid, args.dt_us * S_PER_US, case.conditions.disk_pattern)
    if args.plots:
        from hdd_sim_ros.airbearing_plots import write_tap_plots
        out["plots"] = [str(p) for p in write_tap_plots(result, args.plots)]
    if args.json:
        print(json.dumps(out))
        return 0
    s = out["steady"]
    if out["disk_pattern"] is not None:
        b = out["disk_pattern"]
        print(f"disk pattern: islands {b['height_nm']:g} nm high, {b['island_diameter_nm']:g} nm across, pitch "
              f"{b['pitch_nm']:g} nm (recess ratio {b['recess_ratio']:.3f}, {b['method']})")
    print(f"steady: FH {s['fh_nm']:.3f} nm   pitch {s['pitch_urad']:.2f} urad   roll {s['roll_urad']:.3f} urad")
    print(f"{'mode':>4} {'f [kHz]':>9} {'damping':>8}  {'kind':8} {'nodal x [mm]':>12}  share  {'k [N/m]':>10}")
    for k, m in enumerate(out["modes"], 1):
        nodal = "-" if m["nodal_x_mm"] is None else f"{m['nodal_x_mm']:.3f}"
        stiff = f"{m['modal_stiffness_n_m']:10.4g}" if "modal_stiffness_n_m" in m else f"{'-':>10}"
        print(f"{k:>4} {m['frequency_khz']:9.1f} {m['damping_ratio']:8.4f}  {m['label']:8} {nodal:>12}  "
              f"{m['share']:.3f}  {stiff}")
    print(f"minimum gap during the run {out['min_gap_nm']:.3f} nm; {out['steps']} steps of {out['dt_us']:g} us "
          f"on {args.grid} x {args.grid} in {out['wall_time_s']:.1f} s")
    for path in out.get("plots", []):
        print(f"plot {path}")
    return 0
