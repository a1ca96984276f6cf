#!/usr/bin/env python3
"""Benchmark: the coupled op-shock graph, every node its own process.

    .venv/bin/python bench/opshock_graph.py [--grid 65] [--duration-ms 3] [--model full]
        [--layout processes|single] [--set NODE.PARAM=VALUE ...]

Runs config/scenarios/opshock_femto.yaml (the femto's transient film two-way coupled to the
FE drive, 400 G / 2 ms) and prints: wall time, ms per step, film exchanges per step (from the
recorded lockstep ticks), the CPU time of each node (sampled from /proc while it runs) and its
share, and the interface's minimum clearance. Target (issue 9): 3 ms, femto on 65 x 65, full
model, processes layout, <= 3 minutes on 2 cores.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hdd_sim_ros.bag.reader import read_messages  # noqa: E402

NODES = ("lockstep_clock", "shock_generator", "structural_integrator", "ramp_contact_monitor",
         "air_bearing_solver", "bag_recorder")
TICK = os.sysconf("SC_CLK_TCK")


def _cpu_s(pid):
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / TICK
    except (OSError, IndexError, ValueError):
        return None


def _sampler(namespace, cpu, stop):
    """Keep the last CPU time seen of every node process of the run."""
    while not stop.is_set():
        out = subprocess.run(["pgrep", "-af", f"__ns:={namespace}"], capture_output=True, text=True).stdout
        for line in out.splitlines():
            pid, _, cmd = line.partition(" ")
            node = next((n for n in NODES if f"hdd_sim_ros.nodes.{n}" in cmd), None)
            if node:
                t = _cpu_s(pid)
                if t is not None:
                    cpu[node] = max(cpu.get(node, 0.0), t)
        stop.wait(0.5)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--grid", type=int, default=65)
    parser.add_argument("--duration-ms", type=float, default=3.0)
    parser.add_argument("--model", default="full")
    parser.add_argument("--layout", default="processes", choices=("processes", "single"))
    parser.add_argument("--set", action="append", default=[])
    args = parser.parse_args()
    namespace = f"/bench_opshock_{os.getpid()}"
    with tempfile.TemporaryDirectory() as tmp:
        bag = Path(tmp) / "run"
        cmd = [sys.executable, "-m", "hdd_sim_ros.cli.main", "run", str(ROOT / "config/scenarios/opshock_femto.yaml"),
               "--layout", args.layout, "--bag", str(bag), "--json", "--namespace", namespace,
               "--set", f"air_bearing_solver.grid={args.grid}", "--set", f"lockstep_clock.duration_ms={args.duration_ms}",
               "--set", f"structural_integrator.drive_model={args.model}"]
        for s in args.set:
            cmd += ["--set", s]
        cpu, stop = {}, threading.Event()
        sampler = threading.Thread(target=_sampler, args=(namespace, cpu, stop), daemon=True)
        sampler.start()
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        stop.set()
        if proc.returncode != 0 and not proc.stdout.strip():
            print(proc.stderr[-3000:])
            return 1
        out = json.loads(proc.stdout.strip().splitlines()[-1])
        per_step = {}
        for _topic, _, _, msg in read_messages(bag / "bag", [t for t in _topics(bag / "bag") if t.endswith("lockstep/tick")]):
            step, iteration = int(msg.data[0]), int(msg.data[1])
            per_step[step] = max(per_step.get(step, 0), iteration + 1)
    steps = out["steps"]
    exchanges = sum(per_step.values()) / max(1, len(per_step))
    print(f"coupled op-shock graph: model {args.model}, film {args.grid} x {args.grid}, {args.layout} layout, "
          f"{args.duration_ms:g} ms")
    print(f"  ok {out['ok']} {out['reason']}")
    print(f"  wall time {wall:.1f} s (run {out['wall_time_s']:.1f} s), {steps} steps, "
          f"{1e3 * out['wall_time_s'] / max(1, steps):.1f} ms per step, {exchanges:.2f} exchanges per step")
    if cpu:
        total = sum(cpu.values())
        for node in NODES:
            if node in cpu:
                print(f"  {node:24s} CPU {cpu[node]:7.1f} s  ({100 * cpu[node] / total:4.1f} %)")
    iface = out.get("interface")
    if iface:
        print(f"  minimum clearance {iface['min_clearance_nm']:.3f} nm at {iface['min_clearance_time_ms']:.4f} ms; "
              f"failure {iface['failure']}")
    return 0


def _topics(bag):
    from hdd_sim_ros.bag.reader import open_bag
    return list(open_bag(bag).topics)


if __name__ == "__main__":
    sys.exit(main())
