#!/usr/bin/env python3
"""Benchmark: the same 8-probe critical-shock sweep on 1 and on 2 dask workers.

    .venv/bin/python bench/critical_sweep.py [--scenario config/scenarios/opshock_lumped_femto.yaml]
        [--grid 17] [--settle-ms 0.5] [--workers 1 2] [--set NODE.PARAM=VALUE ...]

The sweep: pulse widths 0.2 and 0.5 ms, both signs, two amplitudes each (100 and 200 G), every
probe a whole coupled graph run (the lumped drive, femto film on --grid, rigid ramps; single
layout) through the sweep engine of ``hdd-sim critical`` (each probe its own point, bracket
of one probe: all 8 independent, so the workers never wait on each other). Every run of the
sweep starts from an empty results store. Prints, per worker count: the wall time of the
probes (cluster start-up apart), probes per hour, the mean probe's own wall time; then the
speed-up of 2 workers over 1 (target >= 1.8 on 2 free cores, issue 11). Worker occupancy
(the probes' own wall time over wall time x workers) tells the engine's share: near 1, the
workers were never idle, and a speed-up below the worker count comes from the probes running
slower side by side (cores shared with other work, memory bandwidth), not from the engine.
"""
import argparse
import json
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hdd_sim_ros import scenario as scn  # noqa: E402
from hdd_sim_ros.sweep import (PROBE_KEYS, ResultStore, SearchOptions, SweepSettings, make_point,  # noqa: E402
                               probe_duration_ms, run_sweep, scenario_hash)
from hdd_sim_ros.sweep.cluster import local_client  # noqa: E402

PULSES_MS = (0.2, 0.5)
AMPLITUDES_G = (100.0, 200.0)


def sweep_points(scenario, settle_ms):
    """The 8 one-probe points: a search whose start, top and tolerance are the amplitude ends
    after its one probe, pass or fail."""
    digest = scenario_hash(scenario, PROBE_KEYS)
    points = []
    for pulse in PULSES_MS:
        for sign in ("positive", "negative"):
            for amplitude in AMPLITUDES_G:
                options = SearchOptions(tolerance_g=amplitude, start_g=amplitude, max_g=amplitude)
                points.append(make_point(f"{amplitude:g}G", scenario, digest, pulse, sign,
                                         probe_duration_ms(pulse, settle_ms=settle_ms), options))
    return points


def run_once(scenario, settle_ms, workers):
    client = local_client(workers)
    try:
        with tempfile.TemporaryDirectory(prefix="hdd_bench_critical_") as tmp:
            points = sweep_points(scenario, settle_ms)
            stats = run_sweep(client, points, ResultStore(Path(tmp) / "probes.jsonl"), SweepSettings(tmp),
                              progress=None)
    finally:
        cluster = client.cluster
        client.close()
        cluster.close()
    outcomes = [p.records[-1]["outcome"] if p.records else "error" for p in points]
    return {"workers": workers, "probes": stats.run, "errors": stats.errors, "wall_s": stats.wall_s,
            "probes_per_hour": stats.tasks_per_hour,
            "mean_probe_s": sum(stats.task_wall_s) / max(1, len(stats.task_wall_s)), "outcomes": outcomes,
            "occupancy": sum(stats.task_wall_s) / (stats.wall_s * workers) if stats.wall_s else 0.0}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default=str(ROOT / "config/scenarios/opshock_lumped_femto.yaml"))
    parser.add_argument("--grid", type=int, default=17)
    parser.add_argument("--settle-ms", type=float, default=0.5)
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--set", action="append", default=[])
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    scenario = scn.apply_overrides(scn.load(args.scenario), [f"air_bearing_solver.grid={args.grid}", *args.set])
    rows = []
    for workers in args.workers:
        row = run_once(scenario, args.settle_ms, workers)
        rows.append(row)
        print(f"{workers} worker(s): {row['probes']} probes in {row['wall_s']:.1f} s, {row['probes_per_hour']:.0f} "
              f"probes per hour, mean probe {row['mean_probe_s']:.1f} s, worker occupancy {row['occupancy']:.2f}, "
              f"errors {row['errors']}; "
              f"outcomes {' '.join(row['outcomes'])}", flush=True)
    by = {r["workers"]: r for r in rows}
    if 1 in by and 2 in by:
        speedup = by[1]["wall_s"] / by[2]["wall_s"]
        print(f"speed-up 2 workers / 1: {speedup:.2f} (target >= 1.8 on 2 free cores)")
    if args.json:
        print(json.dumps(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
