"""Run a scenario: every node as its own process (default) or composed in one process.

Writes the bag, the resolved scenario.yaml and (with --plots) PNG plots into --bag DIR
(default bags/<scenario>_<time>). With --json prints one JSON object: steps, sim_time_s,
wall_time_s, bag, bag_steps (last step the bag holds on every per-step topic), bag_check,
peaks (peak |displacement| in m per output DOF), peaks_rad (slopes and rotations, rad), ok,
reason, exit_code.

A run is ok only when the bag holds every step the clock finished on every per-step topic.

Several hosts: ``--only NODE[,NODE]`` starts just those nodes here; the others are started on
other hosts with the same scenario, ``--set`` values, ``--namespace`` and ``--domain-id`` (one
``hdd-sim run ... --only ...`` per host, or the node by hand: ``shock_generator --ros-args
--params-file PARAMS -r __ns:=NS -r /clock:=NS/clock`` with ``ROS_DOMAIN_ID`` set). The clock
waits for every participant (``lockstep_clock.start_timeout_s``); the host with the clock and
the recorder reports the run and checks the bag; the others report their nodes.

``--print-launch`` starts nothing: it writes ``launch.xml`` (ROS 2 XML launch file: the nodes
this command would start, ``ros2 launch launch.xml [namespace:=NS]``) and ``params.yaml`` (the
resolved scenario) into the run folder and prints the launch file.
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
from hdd_sim_ros.cli.arg_types import domain_id, ros_namespace
from hdd_sim_ros.interface_analysis import interface_lines
from hdd_sim_ros import scenario as scn


def add_arguments(parser):
    parser.add_argument("scenario", help="scenario YAML (ROS parameters file), e.g. config/scenarios/default_shock.yaml")
    add_run_options(parser)
    parser.add_argument("--only", metavar="NODE[,NODE]",
                        help="start only these nodes here (the rest on other hosts: same scenario, --set, "
                             "--namespace and --domain-id); lockstep_clock and bag_recorder go together")
    parser.add_argument("--domain-id", type=domain_id, default=None, metavar="N",
                        help="ROS_DOMAIN_ID of the nodes (default: $ROS_DOMAIN_ID, else one of this process)")
    parser.add_argument("--print-launch", action="store_true",
                        help="write launch.xml and params.yaml into the run folder, print the launch file, "
                             "start nothing")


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
    only = getattr(args, "only", None)   # hdd-sim opshock passes the graph options only
    domain = getattr(args, "domain_id", None)
    try:
        scenario = scn.apply_overrides(scn.load(args.scenario), args.set)
        checked = launcher.check(scenario)
        if only is not None:
            only = launcher.parse_only(only, checked[0])
            _check_split(args, domain)
        bag = Path(args.bag) if args.bag else Path("bags") / f"{Path(args.scenario).stem}_{time.strftime('%Y%m%d_%H%M%S')}_{os.getpid()}"
        bag = launcher.prepare_bag_dir(bag)
    except ValueError as exc:
        print(f"hdd-sim run: {scn.locate(exc, args.scenario, args.set)}", file=sys.stderr)
        return 2
    namespace = args.namespace if args.namespace is not None else f"/hdd_{os.getpid()}"
    if args.layout != "single" and not only:   # two runs with one namespace in one domain would corrupt
        from hdd_sim_ros.lockstep.namespace import nodes_under   # each other (a split run's parts share it)
        in_domain = str(domain) if domain is not None else launcher.run_domain_id()
        from hdd_sim_ros.schemas import node_schemas
        taken = [] if getattr(args, "print_launch", False) else nodes_under(namespace, in_domain,
                                                                            names=tuple(node_schemas()))
        if taken:
            print(f"hdd-sim run: --namespace {namespace}: in use in ROS domain {in_domain} by "
                  f"{', '.join(taken[:3])}{' ...' if len(taken) > 3 else ''}; choose another namespace", file=sys.stderr)
            return 2
    if getattr(args, "print_launch", False):
        return _print_launch(args, scenario, checked, bag, namespace, only)
    here = f", only {','.join(only)}" if only else ""
    print(f"hdd-sim run: layout {args.layout}, namespace {namespace or '/'}{here}, bag {bag}", file=sys.stderr)
    if args.layout == "single":
        result = launcher.run_single(scenario, bag / "bag", namespace, checked=checked, signals=signals)
    else:
        result = launcher.run_processes(scenario, bag / "bag", namespace, checked=checked, signals=signals, only=only,
                                        domain_id=domain)
    if isinstance(result, launcher.PartResult):
        return _report_part(args, result, namespace)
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


def _check_split(args, domain):
    """A run split over hosts needs the same namespace and domain on every host, and DDS."""
    if args.layout != "processes":
        raise scn.ScenarioError("--only: needs --layout processes (the single layout has no DDS between hosts)")
    if args.namespace is None:
        raise scn.ScenarioError("--namespace: required with --only (every host of the run uses the same one), "
                                "e.g. --namespace /run1")
    if domain is None and "ROS_DOMAIN_ID" not in os.environ and not getattr(args, "print_launch", False):
        raise scn.ScenarioError("--domain-id: required with --only unless ROS_DOMAIN_ID is set (every host of the "
                                "run uses the same domain), e.g. --domain-id 42")


def _print_launch(args, scenario, checked, run_dir, namespace, only):
    """Write launch.xml and params.yaml into ``run_dir``; print the launch file."""
    from hdd_sim_ros.launch_plan import to_xml
    nodes = launcher.write_launch_files(scenario, run_dir, namespace, checked, only)
    header = (f"Written by hdd-sim run (print-launch) for {args.scenario}: the nodes hdd-sim run starts for it "
              f"(processes layout), recording into {Path(run_dir).resolve() / 'bag'}. Start with: ros2 launch "
              f"{Path(run_dir).resolve() / 'launch.xml'} [namespace:=NS]; every host of a run uses the same "
              f"ROS_DOMAIN_ID.")
    text = to_xml(nodes, namespace, nodes[0].params_file, header)
    (Path(run_dir) / "launch.xml").write_text(text)
    print(text, end="")
    print(f"hdd-sim run: wrote {Path(run_dir) / 'launch.xml'} and {nodes[0].params_file}", file=sys.stderr)
    return 0


def _report_part(args, result, namespace):
    """The summary of a host without the clock (``--only``): its nodes, ok or the failure."""
    out = {"ok": result.ok, "reason": result.reason, "exit_code": result.exit_code, "nodes": list(result.nodes),
           "namespace": namespace, "wall_time_s": result.wall_time_s, "layout": args.layout}
    if args.json:
        print(json.dumps(out))
    elif result.ok:
        print(f"ok: {', '.join(result.nodes)} ran their part of the run in {namespace or '/'} "
              f"({result.wall_time_s:.2f} s); the clock's host reports the run")
    else:
        print(f"FAILED: {result.reason} (exit code {result.exit_code})")
    return result.exit_code
