"""Run a scenario: every node as its own process (default) or composed in one process.

Writes the bag, the resolved scenario.yaml and (with --plots) PNG plots into --bag DIR
(default bags/<scenario>_<time>). With --json prints one JSON object: steps, sim_time_s,
wall_time_s, bag, peaks (peak |displacement| in m per output DOF), peaks_rad (slopes and
rotations, rad), ok, reason.
"""
import json
import os
import sys
import time
from pathlib import Path

from hdd_sim_ros import launcher
from hdd_sim_ros.interface_analysis import interface_lines
from hdd_sim_ros import scenario as scn


def add_arguments(parser):
    parser.add_argument("scenario", help="scenario YAML (ROS parameters file), e.g. config/scenarios/default_shock.yaml")
    parser.add_argument("--layout", choices=("processes", "single"), default="processes")
    parser.add_argument("--bag", help="bag folder to create (default bags/<scenario>_<timestamp>)")
    parser.add_argument("--set", action="append", default=[], metavar="NODE.PARAM=VALUE",
                        help="override a scenario value, e.g. shock_generator.amplitude_g=300")
    parser.add_argument("--namespace", default=None, help="ROS namespace of the run (default /hdd_<pid>)")
    parser.add_argument("--json", action="store_true", help="print the result as one JSON object")
    parser.add_argument("--plots", nargs="?", const="", default=None, metavar="DIR",
                        help="write PNG plots (default: into the bag folder)")


def main(args):
    try:
        scenario = scn.apply_overrides(scn.load(args.scenario), args.set)
        checked = launcher.check(scenario)
        bag = Path(args.bag) if args.bag else Path("bags") / f"{Path(args.scenario).stem}_{time.strftime('%Y%m%d_%H%M%S')}_{os.getpid()}"
        bag = launcher.prepare_bag_dir(bag)
    except ValueError as exc:
        print(f"hdd-sim run: {exc}", file=sys.stderr)
        return 2
    namespace = args.namespace if args.namespace is not None else f"/hdd_{os.getpid()}"
    print(f"hdd-sim run: layout {args.layout}, namespace {namespace or '/'}, bag {bag}", file=sys.stderr)
    if args.layout == "single":
        result = launcher.run_single(scenario, bag / "bag", namespace, checked=checked)
    else:
        result = launcher.run_processes(scenario, bag / "bag", namespace, checked=checked)
    scn.to_yaml(scenario, bag / "scenario.yaml")
    out = {"ok": result.ok, "reason": result.reason, "steps": result.steps, "sim_time_s": result.sim_time_s,
           "wall_time_s": result.wall_time_s, "bag": str(bag / "bag"), "layout": args.layout, "peaks": {},
           "peaks_rad": {}}
    if (bag / "bag" / "metadata.yaml").exists():
        from hdd_sim_ros.analysis import summarize
        summary = summarize(bag / "bag")
        out["peaks"] = summary["peaks"]
        out["peaks_rad"] = summary["peaks_rad"]
        if "interface" in summary:
            out["interface"] = summary["interface"]
        if args.plots is not None:
            from hdd_sim_ros.plots import write_plots
            out["plots"] = [str(p) for p in write_plots(bag / "bag", Path(args.plots or bag))]
    if not result.ok:
        print(f"hdd-sim run: FAILED: {result.reason}", file=sys.stderr)
    if args.json:
        print(json.dumps(out))
    else:
        print(f"{'ok' if result.ok else 'FAILED'}: {result.steps} steps, {result.sim_time_s * 1e3:.4f} ms simulated "
              f"in {result.wall_time_s:.2f} s; bag {out['bag']}")
        for dof, peak in out["peaks"].items():
            print(f"  peak |{dof}| = {peak * 1e6:.4f} um")
        for dof, peak in out["peaks_rad"].items():
            print(f"  peak |{dof}| = {peak * 1e6:.4f} urad")
        if "interface" in out:
            print(interface_lines(out["interface"]))
    return 0 if result.ok else (result.exit_code or 1)
