"""Stability map of the air bearing over a grid of bit-pattern designs (reference section 6.3).

    hdd-sim stability config/sliders/femto_multidepth.yaml --pattern-height-nm 1 2 3
        --recess-ratio 0.25 0.5 0.75 [--pitch-nm 25] [--pattern-method taylor|complete|averaging]
        [--grid 33] [--dt-us 0.1] [--duration-us 60] [--tap-us 0.5]
        [--workers N | --scheduler tcp://HOST:PORT] [--out DIR] [--plots DIR] [--json] [--set KEY=VALUE ...]

Every (pattern height, recess ratio) pair is a design: islands h_p high on a square lattice of
``--pitch-nm`` (the P of ``--pattern H/D/P``) whose diameter gives the recess area ratio
(D = P sqrt(4 (1 - r) / pi); circular islands need 1 - pi/4 <= r < 1). Height 0 is the smooth
disk. For each design the slider flies (steady minimum clearance: Fig. 6.11), is tapped and its
modes identified (frequency, damping ratio, nodal line, modal stiffness and damping: Table 6.1,
Figs. 6.13-6.17; hdd_sim_ros/core/airbearing/dynamics/stability.py); a design with a negative
modal stiffness, modal damping or damping ratio is flagged unstable.

Designs are tasks on dask.distributed, the engine of ``hdd-sim critical``: a local cluster of a
worker process per core (``--workers N``), or the running scheduler at ``--scheduler``. Each
finished design is appended at once to ``DIR/designs.jsonl`` (``--out``, default
bags/stability_<slider>); the same command again runs only the designs it lacks. Output:
``DIR/stability.json`` (every design, units in the key names), ``stability_map.png`` (into
``--plots`` or DIR), the table (or ``--json``).

exit codes: 0 every design assessed (stable or not); 1 some design's solve failed (named);
2 bad input (nothing started); 130 interrupted.
"""
import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path

from hdd_sim_ros.cli.arg_types import grid_nodes, non_negative_float, positive_float, positive_int
from hdd_sim_ros.cli.steady import add_arguments as add_slider_arguments, load_case
from hdd_sim_ros.units import M_PER_NM, S_PER_US

METHODS = ("taylor", "complete", "averaging")


def _ratio(text):
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not 0.0 < value < 1.0:
        raise argparse.ArgumentTypeError(f"expected a recess area ratio in (0, 1), got {text!r}")
    return value


def add_arguments(parser):
    add_slider_arguments(parser, plots_help="write stability_map.png into DIR (default: the output folder)")
    parser.add_argument("--pattern-height-nm", nargs="+", type=non_negative_float, required=True, metavar="H",
                        help="pattern heights in nm (0: smooth disk)")
    parser.add_argument("--recess-ratio", nargs="+", type=_ratio, required=True, metavar="R",
                        help="recess area ratios, each in [1 - pi/4, 1)")
    parser.add_argument("--pitch-nm", type=positive_float, default=25.0,
                        help="lattice pitch in nm (the P of --pattern H/D/P; default 25)")
    parser.add_argument("--pattern-method", choices=METHODS, default="taylor",
                        help="effective-gap method (default taylor, as the reference's section 6.3)")
    parser.add_argument("--grid", type=grid_nodes, default=33, metavar="N", help="N x N uniform grid (default 33)")
    parser.add_argument("--dt-us", type=positive_float, default=0.1, help="time step in us (default 0.1)")
    parser.add_argument("--duration-us", type=positive_float, default=60.0, help="simulated time in us (default 60)")
    parser.add_argument("--tap-us", type=positive_float, default=0.5, help="tap pulse width in us (default 0.5)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=positive_int, default=None,
                       help="worker processes of the local dask cluster (default: one per core)")
    where.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                       help="the address of a running dask scheduler to send the designs to")
    parser.add_argument("--out", default=None, metavar="DIR",
                        help="output folder: designs.jsonl, stability.json, stability_map.png "
                             "(default bags/stability_<slider>)")
    parser.add_argument("--retries", type=positive_int, default=1, help="retries of a design whose worker died")


def build_tasks(args, case):
    """The map's :class:`~hdd_sim_ros.sweep.stability_map.DesignTask` s (ValueError naming the option)."""
    from hdd_sim_ros.core.airbearing.design.slider_file import case_to_dict
    from hdd_sim_ros.core.airbearing.dynamics.stability import PatternDesign, TapSettings
    from hdd_sim_ros.sweep.stability_map import DesignTask, case_hash, design_key
    settings = TapSettings(grid=args.grid, dt_s=args.dt_us * S_PER_US, duration_s=args.duration_us * S_PER_US,
                           tap_s=args.tap_us * S_PER_US)
    if settings.tap_s >= settings.duration_s / 4 or settings.duration_s / settings.dt_s < 20 * settings.modes:
        raise ValueError(f"--duration-us {args.duration_us:g}: too short for a {args.tap_us:g} us tap at --dt-us "
                         f"{args.dt_us:g}; record at least 4 tap widths and {20 * settings.modes} steps")
    digest = case_hash(case_to_dict(case), settings)
    tasks = []
    for ratio in args.recess_ratio:
        for h in args.pattern_height_nm:
            try:
                design = PatternDesign(h * M_PER_NM, ratio, args.pitch_nm * M_PER_NM)
            except ValueError as exc:
                raise ValueError(f"--recess-ratio {ratio:g}: {exc}") from None
            tasks.append(DesignTask(case, design, settings, args.pattern_method,
                                    design_key(digest, design, args.pattern_method)))
    return tasks, settings


def check_heights(args, case, settings):
    """ValueError naming --pattern-height-nm if a height reaches the smooth disk's steady
    minimum clearance on the map's grid (a pattern only lowers it)."""
    from hdd_sim_ros.core.airbearing.steady.attitude import solve_attitude
    tallest = max(args.pattern_height_nm)
    conditions = dataclasses.replace(case.conditions, disk_pattern=None)
    forces = case.forces if case.forces is not None and case.forces.any else None
    r = solve_attitude(case.geometry, conditions, grid=(settings.grid, settings.grid), forces=forces, scheme="tvd")
    if not r.converged:
        raise ValueError(f"the steady flight over the smooth disk did not converge: {r.message}")
    if tallest * M_PER_NM >= r.min_gap_m:
        raise ValueError(f"--pattern-height-nm {tallest:g}: taller than the flying height (steady minimum clearance "
                         f"{r.min_gap_m / M_PER_NM:.3f} nm over the smooth disk on {settings.grid} x {settings.grid}); "
                         "the homogenized film needs islands below the slider's lowest point")


def first_pitch(record):
    """The lowest-frequency mode labelled pitch of a design record, or None."""
    pitch = [m for m in record.get("modes", []) if m["label"] == "pitch"]
    return pitch[0] if pitch else None


def table_lines(records):
    lines = [f"{'h_p nm':>6} {'recess':>6} {'min cl nm':>9}  {'f1 pitch kHz':>12} {'k1 pitch N/m':>12}  "
             f"modes (kHz, zeta, k N/m)  verdict"]
    for r in records:
        if r["outcome"] != "ok":
            lines.append(f"{r['height_nm']:6g} {r['recess_ratio']:6.3f}  error: {r.get('reason', '')}")
            continue
        fp = first_pitch(r)
        f1 = f"{fp['frequency_khz']:12.2f}" if fp else f"{'-':>12}"
        k1 = f"{fp.get('modal_stiffness_n_m', float('nan')):12.4g}" if fp else f"{'-':>12}"
        modes = "; ".join(f"{m['label']} {m['frequency_khz']:.1f} {m['damping_ratio']:.4f} "
                          f"{m.get('modal_stiffness_n_m', float('nan')):.3g}" for m in r["modes"])
        verdict = "UNSTABLE: " + "; ".join(r["reasons"]) if r["unstable"] else "stable"
        lines.append(f"{r['height_nm']:6g} {r['recess_ratio']:6.3f} {r['min_clearance_nm']:9.3f}  {f1} {k1}  "
                     f"{modes}  {verdict}")
    return lines


def main(args):
    from hdd_sim_ros.sweep.store import ResultStore
    from hdd_sim_ros.sweep.stability_map import run_map
    try:
        case = load_case(args)
        if args.scheduler:
            from hdd_sim_ros.sweep.cluster import check_scheduler
            check_scheduler(args.scheduler)
        tasks, settings = build_tasks(args, case)
        check_heights(args, case, settings)
    except (ValueError, OSError) as exc:
        print(f"hdd-sim stability: {exc}", file=sys.stderr)
        return 2
    name = Path(args.slider).stem if args.slider else Path(args.cml).name
    out_dir = Path(args.out) if args.out else Path("bags") / f"stability_{name}"
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        print(f"hdd-sim stability: --out {out_dir}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    store = ResultStore(out_dir / "designs.jsonl")
    print(f"hdd-sim stability: {len(tasks)} designs, store {store.path} ({len(store)} held)", file=sys.stderr)
    wall0 = time.monotonic()
    from hdd_sim_ros.sweep.cluster import ClusterStartError, sweep_client
    try:
        with sweep_client(args.scheduler, args.workers, "hdd-sim stability") as (client, workers):
            records, stats = run_map(client, tasks, store, retries=args.retries)
    except ClusterStartError as exc:
        print(f"hdd-sim stability: cannot start the dask cluster: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"hdd-sim stability: interrupted; finished designs are in {store.path} (the same command resumes)",
              file=sys.stderr)
        return 130
    from hdd_sim_ros.stability_plots import write_stability_map
    result = {"slider": str(args.slider or args.cml), "pattern_method": args.pattern_method, "pitch_nm": args.pitch_nm,
              "pattern_height_nm": list(args.pattern_height_nm), "recess_ratio": list(args.recess_ratio),
              "grid": {"nx": args.grid, "ny": args.grid}, "dt_us": args.dt_us, "duration_us": args.duration_us,
              "tap_us": args.tap_us, "workers": workers, "designs": records,
              "unstable": [{"height_nm": r["height_nm"], "recess_ratio": r["recess_ratio"], "reasons": r["reasons"]}
                           for r in records if r.get("unstable")],
              "designs_run": stats.run, "designs_from_store": stats.from_store, "design_errors": stats.errors,
              "wall_time_s": time.monotonic() - wall0, "store": str(store.path), "out": str(out_dir)}
    result["plot"] = str(write_stability_map(records, Path(args.plots or out_dir)))
    (out_dir / "stability.json").write_text(json.dumps(result, indent=1))
    if args.json:
        print(json.dumps(result))
    else:
        print("\n".join(table_lines(records)))
        print(f"{stats.run} designs run, {stats.from_store} from the store, {stats.errors} errors, "
              f"{result['wall_time_s']:.1f} s on {workers} workers; {out_dir / 'stability.json'}; plot {result['plot']}")
    failed = [r for r in records if r["outcome"] != "ok"]
    for r in failed:
        print(f"hdd-sim stability: design h_p {r['height_nm']:g} nm, recess {r['recess_ratio']:g}: {r.get('reason')}",
              file=sys.stderr)
    return 1 if failed else 0
