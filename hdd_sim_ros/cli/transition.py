"""Slider flown across data/servo zones of a zoned disk: FH, clearance, pitch, roll against time.

    hdd-sim transition config/sliders/femto_multidepth.yaml --zones 20:2/18/25 2:2/12.5/25
        [--duration-us 1000] [--dt-us 0.5] [--grid 65] [--json] [--out FILE.json] [--plots DIR]

Each zone is WEDGE_DEG[:HEIGHT/DIAMETER/PITCH] in nm (or WEDGE_DEG:smooth); the sequence
repeats around the disk (operating.disk_zones of the design, which --zones replaces). The
slider starts in steady flight over zone 0 and the transient homogenized film carries it
across the transitions (reference 6.2, Figs. 6.2-6.9). See
hdd_sim_ros/core/airbearing/dynamics/transition.py.
"""
import json
import sys
from pathlib import Path

import numpy as np

from hdd_sim_ros.cli.arg_types import grid_nodes, positive_float
from hdd_sim_ros.cli.pattern_args import zone_spec
from hdd_sim_ros.cli.steady import add_arguments as add_slider_arguments, load_case
from hdd_sim_ros.units import M_PER_NM, RAD_PER_URAD, S_PER_US


def add_arguments(parser):
    add_slider_arguments(parser, plots_help="write transition.png (clearance, FH, pitch, roll, zones) into DIR")
    parser.add_argument("--zones", type=zone_spec, nargs="+", metavar="WEDGE[:H/D/P]",
                        help="the zone sequence (degrees; nm), e.g. 20:2/18/25 2:2/12.5/25; default the design's")
    parser.add_argument("--grid", type=grid_nodes, default=65, metavar="N", help="N x N uniform grid (default 65)")
    parser.add_argument("--dt-us", type=positive_float, default=0.5, help="time step in us (default 0.5)")
    parser.add_argument("--duration-us", type=positive_float, default=1000.0, help="simulated time in us (default 1000)")
    parser.add_argument("--out", metavar="FILE", help="write the time histories as JSON to FILE")


def _progress(step, steps, t_s, wall_s):
    eta = wall_s * (steps - step) / step
    print(f"[transition] step {step}/{steps}  t = {t_s / S_PER_US:.1f} us  elapsed {wall_s:.1f} s  ETA {eta:.1f} s",
          file=sys.stderr, flush=True)


def histories(result) -> dict:
    """JSON-ready time histories, units in the key names."""
    return {"t_us": (result.t_s / S_PER_US).tolist(), "fh_nm": (result.attitude[:, 0] / M_PER_NM).tolist(),
            "min_clearance_nm": (result.min_gap_m / M_PER_NM).tolist(),
            "pitch_urad": (result.attitude[:, 1] / RAD_PER_URAD).tolist(),
            "roll_urad": (result.attitude[:, 2] / RAD_PER_URAD).tolist(),
            "zone_share": result.zone_share.tolist()}


def summary(result, disk, args) -> dict:
    pp = result.peak_to_peak()
    return {
        "zones": [{"wedge_deg": float(np.degrees(z.wedge_rad)),
                   "pattern": None if z.pattern is None else {"height_nm": z.pattern.height_m / M_PER_NM,
                                                              "island_diameter_nm": z.pattern.diameter_m / M_PER_NM,
                                                              "pitch_nm": z.pattern.pitch_m / M_PER_NM,
                                                              "method": z.pattern.method}} for z in disk.zones],
        "steady": {"fh_nm": result.attitude[0, 0] / M_PER_NM, "min_clearance_nm": result.min_gap_m[0] / M_PER_NM,
                   "pitch_urad": result.attitude[0, 1] / RAD_PER_URAD, "roll_urad": result.attitude[0, 2] / RAD_PER_URAD},
        "min_clearance_nm": {"min": float(result.min_gap_m.min()) / M_PER_NM,
                             "max": float(result.min_gap_m.max()) / M_PER_NM},
        "peak_to_peak": {"min_clearance_nm": pp["min_gap_m"] / M_PER_NM, "fh_nm": pp["fh_m"] / M_PER_NM,
                         "pitch_urad": pp["pitch_rad"] / RAD_PER_URAD, "roll_urad": pp["roll_rad"] / RAD_PER_URAD},
        "grid": {"nx": int(args.grid), "ny": int(args.grid)}, "dt_us": args.dt_us, "steps": int(result.steps),
        "wall_time_s": result.wall_time_s, "step_s": result.step_s,
    }


def write_plots(result, out_dir) -> list:
    """``transition.png``: minimum clearance, FH, pitch and roll against time (reference Figs.
    6.2-6.5, 6.7-6.9), the zone under the slider shaded."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t_us = result.t_s / S_PER_US
    rows = [(result.min_gap_m / M_PER_NM, "min clearance [nm]"), (result.attitude[:, 0] / M_PER_NM, "FH [nm]"),
            (result.attitude[:, 1] / RAD_PER_URAD, "pitch [urad]"), (result.attitude[:, 2] / RAD_PER_URAD, "roll [urad]")]
    fig = Figure(figsize=(8.0, 10.0), dpi=110)
    FigureCanvasAgg(fig)
    for k, (values, label) in enumerate(rows):
        ax = fig.add_subplot(len(rows) + 1, 1, k + 1)
        ax.plot(t_us, values, lw=0.9)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        if k == 0:
            ax.set_title("slider across the zones of the disk")
    ax = fig.add_subplot(len(rows) + 1, 1, len(rows) + 1)
    ax.stackplot(t_us, result.zone_share.T, labels=[f"zone {i}" for i in range(result.zone_share.shape[1])])
    ax.set_ylabel("share of ABS")
    ax.set_xlabel("time [us]")
    ax.legend(loc="upper right", fontsize="small")
    fig.tight_layout()
    path = out / "transition.png"
    fig.savefig(path)
    return [path]


def main(args):
    from hdd_sim_ros.core.airbearing.dynamics.transition import fly_transitions
    try:
        if args.zones:
            args.set = list(args.set) + [f"operating.disk_zones={json.dumps(args.zones)}"]
        case = load_case(args)
        disk = case.conditions.disk_pattern
        if not hasattr(disk, "zones"):
            raise ValueError("operating.disk_zones: give the zones (--zones or the design's operating.disk_zones)")
        result = fly_transitions(case.geometry, case.conditions, grid=(args.grid, args.grid),
                                 dt_s=args.dt_us * S_PER_US, duration_s=args.duration_us * S_PER_US,
                                 forces=case.forces if case.forces is not None and case.forces.any else None,
                                 progress=_progress)
    except (ValueError, OSError) as exc:
        print(f"hdd-sim transition: {exc}", file=sys.stderr)
        return 2
    out = summary(result, disk, args)
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(json.dumps({**out, "history": histories(result)}))
        out["history_file"] = args.out
    if args.plots:
        out["plots"] = [str(p) for p in write_plots(result, args.plots)]
    if args.json:
        print(json.dumps(out))
        return 0
    s, pp = out["steady"], out["peak_to_peak"]
    print(f"steady on zone 0: FH {s['fh_nm']:.3f} nm  min clearance {s['min_clearance_nm']:.3f} nm  "
          f"pitch {s['pitch_urad']:.2f} urad  roll {s['roll_urad']:.3f} urad")
    print(f"min clearance {out['min_clearance_nm']['min']:.3f} .. {out['min_clearance_nm']['max']:.3f} nm; "
          f"peak-to-peak: clearance {pp['min_clearance_nm']:.3f} nm, pitch {pp['pitch_urad']:.3f} urad, "
          f"roll {pp['roll_urad']:.3f} urad")
    print(f"{out['steps']} steps of {args.dt_us:g} us on {args.grid} x {args.grid} in {out['wall_time_s']:.1f} s "
          f"({out['step_s'] * 1e3:.1f} ms per step)")
    for path in out.get("plots", []):
        print(f"plot {path}")
    return 0
