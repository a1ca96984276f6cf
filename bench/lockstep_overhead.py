#!/usr/bin/env python3
"""Benchmark: lockstep overhead per step (median, p90) with N do-nothing participants.

    .venv/bin/python bench/lockstep_overhead.py [--steps 1000] [--participants 4]
        [--layout single|processes|hosts|both|all]

Each participant takes the tick, publishes one data message and reports final: one exchange
per step, no physics, no recording. Targets (issue #2, this 2-core machine): processes
<= 1 ms per step, single <= 0.1 ms per step. ``hosts`` (root only; ``all`` = the three):
the processes layout across three network namespaces joined by a bridge
(``hdd_sim_ros.netns``), the clock on one, the participants alternating between the two
others, so every exchange crosses the bridge over UDP as on a LAN (less the wire's latency). The processes figure depends on the nodes'
waiting and transport (README, "DDS transport and waiting"): compare with
HDD_SIM_POLL_US=0 (always sleep) or FASTDDS_BUILTIN_TRANSPORTS=DEFAULT (shared memory).
"""
import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hdd_sim_ros.lockstep.clock import ClockConfig, LockstepClock  # noqa: E402
from hdd_sim_ros.lockstep.participant import ParticipantRuntime, Result  # noqa: E402


class NullComponent:
    """A participant with no physics: echoes the step index."""

    inputs = {}
    fields = ("step",)

    def __init__(self, name):
        self.name = name

    def compute(self, tick, inputs):
        return Result((float(tick.step),))

    def commit(self):
        pass

    def outputs(self, t_ns):
        return []


class TimedClock(LockstepClock):
    """Records the wall time of every finished step."""

    def _publish_clock(self):
        super()._publish_clock()
        self.stamps.append(time.perf_counter())


def _clock(bus, names, steps):
    cfg = ClockConfig(tuple(names), 1000, 1000 * steps, start_timeout_s=60.0, progress_interval_s=1e9)
    clock = TimedClock(bus, cfg)
    clock.stamps = []
    return clock


def _figures(stamps):
    per_step = np.diff(np.array(stamps))[1:] * 1e3
    return np.median(per_step), np.percentile(per_step, 90)


def bench_single(steps, n):
    from hdd_sim_ros.lockstep.bus import LocalBus
    bus = LocalBus()
    names = [f"p{i}" for i in range(n)]
    runtimes = [ParticipantRuntime(NullComponent(name), bus) for name in names]
    clock = _clock(bus, names, steps)
    for runtime in runtimes:
        runtime.announce_ready()
    assert clock.run().ok
    return _figures(clock.stamps)


def participant_process(name):
    from hdd_sim_ros.nodes._common import NodeProcess
    proc = NodeProcess(name, [sys.argv[0]])
    runtime = ParticipantRuntime(NullComponent(name), proc.bus)
    proc.node.create_timer(0.25, runtime.announce_ready)
    while not runtime.finished and not proc.stop:
        proc.bus.spin(0.1)
    proc.flush()
    proc.shutdown()


def clock_process(steps, names):
    """The clock of the processes layout in this process; prints its figures as one line."""
    from hdd_sim_ros.nodes._common import NodeProcess
    proc = NodeProcess("bench_clock", [sys.argv[0]])
    try:
        clock = _clock(proc.bus, names, steps)
        result = clock.run()
        assert result.ok, result.reason
        median, p90 = _figures(clock.stamps)
        print(f"figures {median} {p90}", flush=True)
    finally:
        proc.shutdown()


def bench_processes(steps, n, lan=None):
    """Clock and participants as processes: on this machine, or (``lan``: a netns.VirtualLan
    with hosts clock, a, b) the clock on one host and the participants alternating on two."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(os.getpid() % 100 + 120))
    names = [f"p{i}" for i in range(n)]

    def on(host, argv):
        return lan.command(host, argv) if lan is not None else argv

    children = [subprocess.Popen(on("ab"[i % 2], [sys.executable, __file__, "--participant", name]), env=env,
                                 stdin=subprocess.DEVNULL) for i, name in enumerate(names)]
    clock = subprocess.Popen(on("clock", [sys.executable, __file__, "--clock", ",".join(names), "--steps", str(steps)]),
                             env=env, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, text=True)
    try:
        out, _ = clock.communicate(timeout=600)
        # the figures count, not a teardown that hung after them (nodes._common.SHUTDOWN_WATCHDOG_S)
        assert "figures" in out, f"the clock exited {clock.returncode} without figures"
        median, p90 = (float(x) for x in out.split("figures", 1)[1].split()[:2])
        return median, p90
    finally:
        for child in [clock, *children]:
            try:
                child.wait(timeout=10)
            except subprocess.TimeoutExpired:  # never leave a participant behind
                child.kill()
                child.wait()


def bench_hosts(steps, n):
    from hdd_sim_ros import netns
    reason = netns.unavailable()
    if reason:
        raise SystemExit(f"--layout hosts: {reason}")
    with netns.VirtualLan(["clock", "a", "b"]) as lan:
        return bench_processes(steps, n, lan)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--participants", type=int, default=4)
    parser.add_argument("--layout", choices=("single", "processes", "hosts", "both", "all"), default="both",
                        help="both: single and processes; all: the three")
    parser.add_argument("--participant", help=argparse.SUPPRESS)
    parser.add_argument("--clock", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.participant:
        return participant_process(args.participant)
    if args.clock:
        return clock_process(args.steps, args.clock.split(","))
    layouts = {"single": (bench_single, "target <= 0.1 ms"), "processes": (bench_processes, "target <= 1.0 ms"),
               "hosts": (bench_hosts, "3 network namespaces on a bridge")}
    chosen = {"both": ("single", "processes"), "all": tuple(layouts)}.get(args.layout, (args.layout,))
    print(f"load average before: {os.getloadavg()[0]:.2f} (1 min), {os.cpu_count()} cores", flush=True)
    for layout in chosen:
        bench, note = layouts[layout]
        median, p90 = bench(args.steps, args.participants)
        print(f"{layout:9s}: {args.participants} participants, {args.steps} steps: "
              f"median {median:.3f} ms/step, p90 {p90:.3f} ms/step ({note})", flush=True)


if __name__ == "__main__":
    sys.exit(main())
