"""Critical shock against pulse width: bracket-and-bisect sweeps of coupled op-shock runs on dask.

    hdd-sim critical SCENARIO --pulse-ms 0.2 0.5 1 2 3 --sign positive|negative|both
        [--set NODE.PARAM=VALUE ...] [--tolerance-g 25] [--start-g 1000] [--max-g 20000]
        [--settle-ms 1.5] [--workers N | --scheduler tcp://HOST:PORT] [--layout single|processes]
        [--out DIR] [--json] [--plots [DIR]] [--label LABEL]
        [--compare 'LABEL=[SCENARIO] --set NODE.PARAM=VALUE ...' ...] [--keep-bags] [--retries 1]

For each pulse width and sign (and each ``--compare`` variant) the amplitude at which the
coupled run first fails (the minimum clearance reaches
``air_bearing_solver.failure_clearance_nm``) is bracketed and bisected to ``--tolerance-g``
(hdd_sim_ros/sweep/bisection.py). The critical shock reported is the largest amplitude that
survived; the bracket [survived, failed] contains the threshold. Each probe is a whole graph
run of the scenario (``--layout``, single by default) with the half-sine's amplitude, sign
(positive: the disk moves toward the slider) and width set, and a simulated time of the
pulse's start and width plus max(``--settle-ms``, half a pulse width) of settling (the rule
of hdd_sim_ros/sweep/probe.py). ``--set`` applies to every variant; a variant's own
``--set`` values come after it. SCENARIO must couple the film to the structure
(``air_bearing_solver.mode`` transient or linear), e.g. config/scenarios/opshock_lumped_femto.yaml.

Probes are tasks on dask.distributed: a local cluster with a worker process per core
(``--workers N`` to choose), or the running scheduler at ``--scheduler``. Each runs in its own
ROS namespace and ROS_DOMAIN_ID. Every finished probe is appended at once to
``DIR/probes.jsonl`` (``--out``, default bags/critical_<scenario>; one sweep at a time in a
folder); the same command again resumes from it and runs only the probes it lacks. A probe whose run crashes is reported
with its log (``DIR/logs/``) and retried once; twice, and its point is reported as an error.
Output: the table (or with ``--json`` one JSON object: points with critical_g, bracket_g,
probes; counts), ``DIR/critical.json``, and with ``--plots`` ``critical_shock.png``
(reference Figs. 3.18/3.19: one panel per sign, one line per variant).

exit codes: 0 every point found; 1 some point ended in errors (named); 2 bad input (nothing
started); 130 interrupted (the store keeps every finished probe).
"""
import argparse
import fcntl
import json
import shlex
import sys
import time
from pathlib import Path

from hdd_sim_ros import scenario as scn
from hdd_sim_ros.cli.arg_types import non_negative_float, positive_float, positive_int
from hdd_sim_ros.sweep import (PROBE_KEYS, ResultStore, SearchOptions, SweepSettings, make_point, point_summary,
                               probe_duration_ms, probe_scenario, run_sweep, scenario_hash, table_lines,
                               write_critical_plot)
from hdd_sim_ros.sweep.probe import SIGNS, remove_stale_runs

COUPLED_MODES = ("transient", "linear")


def non_negative_int(text):
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, got {text!r}")
    return value


def add_arguments(parser):
    parser.add_argument("scenario", help="coupled op-shock scenario YAML, e.g. config/scenarios/opshock_lumped_femto.yaml")
    parser.add_argument("--pulse-ms", nargs="+", type=positive_float, default=[0.2, 0.5, 1.0, 2.0, 3.0],
                        metavar="MS", help="half-sine widths in ms (default 0.2 0.5 1 2 3)")
    parser.add_argument("--sign", choices=("positive", "negative", "both"), default="both")
    parser.add_argument("--set", action="append", default=[], metavar="NODE.PARAM=VALUE",
                        help="a scenario value for every variant, e.g. air_bearing_solver.grid=17")
    parser.add_argument("--tolerance-g", type=positive_float, default=25.0,
                        help="bisect until the bracket is this narrow, G (default 25)")
    parser.add_argument("--start-g", type=positive_float, default=1000.0, help="first amplitude probed, G (default 1000)")
    parser.add_argument("--max-g", type=positive_float, default=20000.0,
                        help="largest amplitude probed, G; a point that survives it is reported as above (default 20000)")
    parser.add_argument("--settle-ms", type=non_negative_float, default=1.5,
                        help="least simulated time after the pulse, ms (default 1.5; or half a pulse width if longer)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=positive_int, default=None,
                       help="worker processes of the local dask cluster (default: one per core)")
    where.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                       help="the address of a running dask scheduler to send the probes to")
    parser.add_argument("--layout", choices=("single", "processes"), default="single",
                        help="how each probe's graph runs (default single: one process)")
    parser.add_argument("--out", default=None, metavar="DIR",
                        help="output folder: results store, logs, critical.json (default bags/critical_<scenario>)")
    parser.add_argument("--json", action="store_true", help="print the result as one JSON object")
    parser.add_argument("--plots", nargs="?", const="", default=None, metavar="DIR",
                        help="write critical_shock.png (default: into the output folder)")
    parser.add_argument("--label", default=None, help="the scenario's label in the table and plot (default its name)")
    parser.add_argument("--compare", action="append", default=[], metavar="'LABEL=[SCENARIO] --set K=V ...'",
                        help="another variant on the same plot: another scenario and/or more --set values")
    parser.add_argument("--keep-bags", action="store_true", help="keep every probe's bag (default: only errored ones)")
    parser.add_argument("--retries", type=non_negative_int, default=1, help="retries of an errored probe (default 1)")


def parse_compare(text, default_scenario):
    """(label, scenario path, [--set values]) of one ``--compare`` value."""
    label, sep, rest = text.partition("=")
    label = label.strip()
    if not sep or not label:
        raise scn.ScenarioError(f"--compare {text!r}: expected LABEL=[SCENARIO] --set NODE.PARAM=VALUE ...")
    try:
        tokens = shlex.split(rest)
    except ValueError as exc:
        raise scn.ScenarioError(f"--compare {text!r}: {exc}") from None
    path = default_scenario
    if tokens and not tokens[0].startswith("--"):
        path = tokens.pop(0)
    sets = []
    while tokens:
        flag = tokens.pop(0)
        if flag.startswith("--set="):
            sets.append(flag.removeprefix("--set="))
        elif flag == "--set" and tokens:
            sets.append(tokens.pop(0))
        else:
            raise scn.ScenarioError(f"--compare {text!r}: unexpected {flag!r}; expected --set NODE.PARAM=VALUE")
    return label, path, sets


def _check_coupled(where, scenario):
    participants = scenario.get("lockstep_clock", {}).get("participants") or []
    film = scenario.get("air_bearing_solver", {})
    if "shock_generator" not in participants:
        raise scn.ScenarioError(f"{where}: lockstep_clock.participants has no shock_generator")
    if "air_bearing_solver" not in participants or film.get("mode", "steady") not in COUPLED_MODES:
        raise scn.ScenarioError(f"{where}: air_bearing_solver.mode must be one of {', '.join(COUPLED_MODES)} with "
                                "air_bearing_solver among the participants (a film coupled to the structure fails "
                                "or survives; a steady one cannot)")


def resolve_variants(args):
    """[(label, resolved scenario, its hash)], every one validated as a probe would run it
    (raises ScenarioError/ValueError naming the bad value)."""
    from hdd_sim_ros import launcher
    specs = [(args.label or Path(args.scenario).stem, args.scenario, [])]
    specs += [parse_compare(text, args.scenario) for text in args.compare]
    labels = [s[0] for s in specs]
    if len(set(labels)) != len(labels):
        raise scn.ScenarioError(f"--compare: labels must differ (got {', '.join(labels)})")
    if args.start_g > args.max_g:
        raise scn.ScenarioError(f"--start-g {args.start_g:g} is above --max-g {args.max_g:g}")
    out = []
    for label, path, sets in specs:
        where = f"{path}" + (f" ({label})" if label != Path(path).stem else "")
        try:
            scenario = scn.apply_overrides(scn.load(path), list(args.set) + sets)
        except ValueError as exc:
            raise scn.ScenarioError(scn.locate(exc, where, list(args.set) + sets)) from None
        _check_coupled(where, scenario)
        start = float(scenario.get("shock_generator", {}).get("start_ms", 0.0) or 0.0)
        pulse = args.pulse_ms[0]
        probe = probe_scenario(scenario, pulse, "negative", args.start_g, probe_duration_ms(pulse, start, args.settle_ms))
        try:
            launcher.check(probe)
        except ValueError as exc:
            raise scn.ScenarioError(scn.locate(exc, where, list(args.set) + sets)) from None
        out.append((label, scenario, scenario_hash(scenario, PROBE_KEYS), start))
    return out


def build_points(args, variants):
    options = SearchOptions(tolerance_g=args.tolerance_g, start_g=args.start_g, max_g=args.max_g)
    signs = SIGNS if args.sign == "both" else (args.sign,)
    return [make_point(label, scenario, digest, pulse, sign, probe_duration_ms(pulse, start, args.settle_ms), options)
            for label, scenario, digest, start in variants for pulse in args.pulse_ms for sign in signs]


def main(args):
    try:
        variants = resolve_variants(args)
        if args.scheduler:
            from hdd_sim_ros.sweep.cluster import check_scheduler
            check_scheduler(args.scheduler)
    except ValueError as exc:
        print(f"hdd-sim critical: {exc}", file=sys.stderr)
        return 2
    out_dir = Path(args.out) if args.out else Path("bags") / f"critical_{Path(args.scenario).stem}"
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        lock = open(out_dir / ".lock", "w")
    except OSError as exc:
        print(f"hdd-sim critical: --out {out_dir}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)   # released when this process ends, however
    except OSError:
        print(f"hdd-sim critical: --out {out_dir}: another sweep is running in this folder", file=sys.stderr)
        return 2
    store = ResultStore(out_dir / "probes.jsonl")
    remove_stale_runs(out_dir, [r.get("run_dir") for r in store.errors])
    points = build_points(args, variants)
    settings = SweepSettings(out_dir=str(out_dir.resolve()), layout=args.layout, retries=args.retries,
                             keep_bags=args.keep_bags)
    print(f"hdd-sim critical: {len(points)} points, store {store.path} ({len(store)} probes held)", file=sys.stderr)
    wall0 = time.monotonic()
    from hdd_sim_ros.sweep.cluster import ClusterStartError, sweep_client
    try:
        with sweep_client(args.scheduler, args.workers, "hdd-sim critical") as (client, workers):
            stats = run_sweep(client, points, store, settings)
    except ClusterStartError as exc:
        print(f"hdd-sim critical: cannot start the dask cluster: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"hdd-sim critical: interrupted; {len(store)} finished probes are in {store.path} "
              "(the same command resumes from them)", file=sys.stderr)
        return 130
    summaries = [point_summary(p) for p in points]
    result = {"scenario": str(args.scenario), "variants": [v[0] for v in variants], "tolerance_g": args.tolerance_g,
              "layout": args.layout, "workers": workers, "points": summaries, "probes_run": stats.run,
              "probes_from_store": stats.from_store, "probe_errors": stats.errors,
              "wall_time_s": time.monotonic() - wall0, "probes_per_hour": stats.tasks_per_hour,
              "store": str(store.path), "out": str(out_dir)}
    if args.plots is not None:
        result["plot"] = str(write_critical_plot(summaries, Path(args.plots or out_dir)))
    (out_dir / "critical.json").write_text(json.dumps(result, indent=1))
    if args.json:
        print(json.dumps(result))
    else:
        print("\n".join(table_lines(summaries)))
        print(f"{stats.run} probes run, {stats.from_store} from the store, {stats.errors} errors, "
              f"{result['wall_time_s']:.1f} s ({stats.tasks_per_hour:.0f} probes per hour); {out_dir / 'critical.json'}")
        if "plot" in result:
            print(f"plot {result['plot']}")
    failed = [p for p in summaries if p["status"] == "error"]
    for p in failed:
        print(f"hdd-sim critical: {p['label']} {p['pulse_ms']:g} ms {p['sign']}: {p['abandoned']}", file=sys.stderr)
    return 1 if failed else 0
