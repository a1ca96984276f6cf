"""Steady flying attitude of a slider: FH, pitch, roll, forces, stiffness; pressure and gap maps.

    hdd-sim steady config/sliders/femto_multidepth.yaml [--set operating.rpm=7200] [--json] [--plots DIR]
    hdd-sim steady --cml FOLDER [--json] [--plots DIR]      (CML Air rail.dat + run.dat)
"""
import json
import sys

from hdd_sim_ros.units import M_PER_MM, M_PER_NM, N_PER_GF, RAD_PER_URAD


def add_arguments(parser, plots_help="write pressure.png and gap.png (and mesh.png on the local mesh) into DIR"):
    parser.add_argument("slider", nargs="?", help="slider design YAML (see config/sliders/README.md)")
    parser.add_argument("--cml", metavar="DIR", help="fly a CML Air design: a folder with rail.dat and run.dat")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="override a slider-file value, e.g. operating.rpm=7200 or solver.nx=257")
    parser.add_argument("--json", action="store_true", help="print the result as one JSON object")
    parser.add_argument("--plots", metavar="DIR", help=plots_help)


def _overrides(pairs):
    """``--set KEY=VALUE`` pairs as {KEY: value} (values read as YAML 1.2, the one dialect of
    :mod:`hdd_sim_ros.core.config`); the slider loader checks each key by its section."""
    from hdd_sim_ros.core.config import parse_assignment
    return dict(parse_assignment(pair, "operating.rpm=7200") for pair in pairs)


def load_case(args):
    """The SliderCase the arguments name (ValueError with a message on bad input)."""
    from hdd_sim_ros.core.airbearing.steady.fly import load_case as load
    return load(args.slider, args.cml, _overrides(args.set))


def result_summary(result):
    """JSON-ready summary with units in the key names (issue #3)."""
    return {
        "fh_nm": result.fh_m / M_PER_NM,
        "pitch_urad": result.pitch_rad / RAD_PER_URAD,
        "roll_urad": result.roll_rad / RAD_PER_URAD,
        "min_fh_nm": result.min_gap_m / M_PER_NM,
        "min_fh_xy_mm": [v / M_PER_MM for v in result.min_gap_xy_m],
        "load_gf": result.load_n / N_PER_GF,
        "positive_force_gf": result.positive_force_n / N_PER_GF,
        "negative_force_gf": result.negative_force_n / N_PER_GF,
        "stiffness": [[float(v) for v in row] for row in result.stiffness],
        "grid": {"nx": int(result.grid[0]), "ny": int(result.grid[1])},
        "iterations": int(result.iterations),
        "converged": bool(result.converged),
        "message": result.message,
        "wall_time_s": result.wall_time_s,
        **_local_summary(result),
    }


def _local_summary(result):
    """``local_mesh``: cells per level and the unknowns of a local-mesh flight (else nothing)."""
    local = getattr(result, "local_mesh", None)
    if local is None:
        return {}
    return {"local_mesh": {"cells_per_level": [int(v) for v in local.mesh.counts()], "nodes": local.nodes}}


def main(args):
    from hdd_sim_ros.core.airbearing.steady.fly import fly_case
    try:
        case = load_case(args)
    except (ValueError, OSError) as exc:
        print(f"hdd-sim steady: {exc}", file=sys.stderr)
        return 2
    result = fly_case(case)
    summary = result_summary(result)
    if args.plots:
        from hdd_sim_ros.airbearing_plots import write_steady_plots
        summary["plots"] = [str(p) for p in write_steady_plots(result, case.conditions.air.ambient_pa, args.plots)]
    if args.json:
        print(json.dumps(summary))
    else:
        print(f"FH {summary['fh_nm']:.3f} nm   pitch {summary['pitch_urad']:.2f} urad   "
              f"roll {summary['roll_urad']:.3f} urad")
        print(f"minimum gap {summary['min_fh_nm']:.3f} nm at x = {summary['min_fh_xy_mm'][0]:.4f} mm, "
              f"y = {summary['min_fh_xy_mm'][1]:.4f} mm")
        print(f"load {summary['load_gf']:.4f} gf (positive {summary['positive_force_gf']:.4f} gf, "
              f"negative {summary['negative_force_gf']:.4f} gf)")
        print(f"grid {summary['grid']['nx']} x {summary['grid']['ny']}, {summary['iterations']} iterations, "
              f"{summary['wall_time_s']:.2f} s")
        if "local_mesh" in summary:
            print(f"local mesh: {summary['local_mesh']['nodes']} nodes, cells per level "
                  f"{summary['local_mesh']['cells_per_level']}")
        for path in summary.get("plots", []):
            print(f"plot {path}")
    if not result.converged:
        print(f"hdd-sim steady: not converged: {result.message}", file=sys.stderr)
        return 1
    return 0
