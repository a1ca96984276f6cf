"""Run a scenario: every node as its own process (default) or composed in one process.

Writes the bag, the resolved scenario.yaml and (with --plots) PNG plots into --bag DIR
(default bags/<scenario>_<time>). With --json prints one JSON object: steps, sim_time_s,
wall_time_s, bag, bag_steps (last step the bag holds on every per-step topic), bag_check,
peaks (peak |displacement| in m per output DOF), peaks_rad (slopes and rotations, rad), ok,
reason, exit_code.

A run is ok only when the bag holds every step the clock finished on every per-step topic.
SIGINT (Ctrl-C), SIGTERM and SIGHUP stop every node, close the bag and print the summary; a
second Ctrl-C forces the stop (the recorder still closes the bag; a third kills it too).

exit codes:
  0    ok: every step run and in the bag
  2    bad input, or a participant failed (its error in the reason)
  3    a node did not answer at start
  4    a participant or the recorder stalled during a step (named)
  5    a step did not converge within lockstep_clock.max_iterations
  6    a node died or stalled (named; the clock's watchdog included)
  7    the bag lacks a step the clock finished (the first gap named)
  128+N  interrupted by signal N: 130 SIGINT, 143 SIGTERM, 129 SIGHUP
"""
import json
import os
import sys
import time
from pathlib import Path

from hdd_sim_ros import launcher
from hdd_sim_ros.cli.arg_types import ros_namespace
from hdd_sim_ros.interface_analysis import interface_lines
from hdd_sim_ros import scenario as scn


def add_arguments(parser):
    parser.add_argument("scenario", help="scenario YAML (ROS parameters file), e.g. config/scenarios/default_shock.yaml")
    add_run_options(parser)


def add_run_options(parser, layout="processes", set_help="override a scenario value, e.g. "
                    "shock_generator.amplitude_g=300"):
    """The options of a graph run (also those of ``hdd-sim opshock``, which builds its scenario)."""
    parser.add_argument("--layout", choices=("processes", "single"), default=layout)
    parser.add_argument("--bag", help="bag folder to create (default bags/<scenario>_<timestamp>)")
    parser.add_argument("--set", action="append", default=[], metavar="NODE.PARAM=VALUE", help=set_help)
    parser.add_argument("--namespace", default=None, type=ros_namespace,
                        help="ROS namespace of the run, e.g. /lab/run1 (default /hdd_<pid>); one in use in the "
                             "domain is refused")
    parser.add_argument("--json", action="store_true", help="print the result as one JSON object")
    parser.add_argument("--plots", nargs="?", const="", default=None, metavar="DIR",
                        help="write PNG plots (default: into the bag folder)")


def main(args):
    with launcher.StopSignals() as signals:
        try:
            return _run(args, signals)
        except launcher.Interrupted as stop:
            print(f"hdd-sim run: interrupted by {stop} before the run started", file=sys.stderr)
            return launcher.SIGNAL_EXIT_BASE + int(stop.signum)


def _run(args, signals):
    try:
        scenario = scn.apply_overrides(scn.load(args.scenario), args.set)
        checked = launcher.check(scenario)
        bag = Path(args.bag) if args.bag else Path("bags") / f"{Path(args.scenario).stem}_{time.strftime('%Y%m%d_%H%M%S')}_{os.getpid()}"
        bag = launcher.prepare_bag_dir(bag)
    except ValueError as exc:
        print(f"hdd-sim run: {scn.locate(exc, args.scenario, args.set)}", file=sys.stderr)
        return 2
    namespace = args.namespace if args.namespace is not None else f"/hdd_{os.getpid()}"
    if args.layout != "single":   # two runs with one namespace in one domain would corrupt each other
        from hdd_sim_ros.lockstep.namespace import nodes_under
        taken = nodes_under(namespace, launcher.run_domain_id())
        if taken:
            print(f"hdd-sim run: --namespace {namespace}: in use in ROS domain {launcher.run_domain_id()} by "
                  f"{', '.join(taken[:3])}{' ...' if len(taken) > 3 else ''}; choose another namespace", file=sys.stderr)
            return 2
    print(f"hdd-sim run: layout {args.layout}, namespace {namespace or '/'}, bag {bag}", file=sys.stderr)
    run = launcher.run_single if args.layout == "single" else launcher.run_processes
    result = run(scenario, bag / "bag", namespace, checked=checked, signals=signals)
    signals.immediate = False   # the summary is printed whatever comes now
    scn.to_yaml(scenario, bag / "scenario.yaml")
    out = {"ok": result.ok, "reason": result.reason, "exit_code": 0 if result.ok else (result.exit_code or 1),
           "steps": result.steps, "sim_time_s": result.sim_time_s, "wall_time_s": result.wall_time_s,
           "bag": str(bag / "bag"), "bag_steps": result.bag_steps, "bag_check": result.bag_note,
           "layout": args.layout, "peaks": {}, "peaks_rad": {}}
    if (bag / "bag" / "metadata.yaml").exists():
        from hdd_sim_ros.analysis import summarize
        try:
            summary = summarize(bag / "bag")
        except ValueError as exc:
            print(f"hdd-sim run: cannot summarise the bag: {exc}", file=sys.stderr)
        else:
            out["peaks"] = summary["peaks"]
            out["peaks_rad"] = summary["peaks_rad"]
            if "interface" in summary:
                out["interface"] = summary["interface"]
            if args.plots is not None:
                from hdd_sim_ros.plots import write_plots
                out["plots"] = [str(p) for p in write_plots(bag / "bag", Path(args.plots or bag))]
    headline = "ok" if result.ok else ("INTERRUPTED" if out["exit_code"] >= launcher.SIGNAL_EXIT_BASE else "FAILED")
    if not result.ok:
        print(f"hdd-sim run: {headline}: {result.reason}", file=sys.stderr)
    if args.json:
        print(json.dumps(out))
    else:
        print(f"{headline}: {result.steps} steps, {result.sim_time_s * 1e3:.4f} ms simulated "
              f"in {result.wall_time_s:.2f} s; bag {out['bag']}")
        if result.bag_note:
            print(f"  {result.bag_note}")
        if not result.ok:
            print(f"  reason: {result.reason} (exit code {out['exit_code']})")
        for dof, peak in out["peaks"].items():
            print(f"  peak |{dof}| = {peak * 1e6:.4f} um")
        for dof, peak in out["peaks_rad"].items():
            print(f"  peak |{dof}| = {peak * 1e6:.4f} urad")
        if "interface" in out:
            print(interface_lines(out["interface"]))
    return out["exit_code"]
