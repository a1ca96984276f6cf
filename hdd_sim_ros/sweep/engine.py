"""The sweep engine: the points' searches driven by probes that run as ``dask.distributed`` tasks.

1. every point (:class:`Point`: a scenario variant, a pulse width, a sign) has its own
   :class:`~.bisection.CriticalSearch`; its next amplitude is looked up in the
   :class:`~.store.ResultStore` first and answered from it when stored (a resumed sweep);
2. otherwise the probe (:class:`~.probe.ProbeSpec`, its own ROS namespace and a
   ``ROS_DOMAIN_ID`` no other probe in flight holds) is submitted to the cluster, at most one
   per free worker thread, so that a killed sweep loses only the probes that were running;
3. each finished probe is written to the store at once, then fed to its search, which
   names the next amplitude (points advance independently: the workers stay busy while
   any point has a probe to run);
4. a probe that errors (its run crashed, or its worker died) is stored as an error,
   reported with its log path and retried once; a second error abandons its point, which
   is reported, never counted as a pass or a fail;
5. progress (points done, probes running, ETA) goes to ``progress`` as one line per event.
"""
from __future__ import annotations

import dataclasses
import itertools
import os
import sys
import time
from dataclasses import dataclass, field

from hdd_sim_ros.sweep.bisection import CriticalSearch, SearchOptions
from hdd_sim_ros.sweep.probe import ProbeSpec, run_probe
from hdd_sim_ros.sweep.store import ResultStore, probe_key
from hdd_sim_ros.sweep.tasks import SweepStats, TaskRunner

__all__ = ["Point", "SweepSettings", "run_sweep", "DomainPool", "point_summary"]

DOMAIN_RANGE = range(1, 102)
"""ROS_DOMAIN_IDs given to probes (0..101 are the ids every platform's DDS ports allow)."""


@dataclass
class Point:
    """One (variant, pulse width, sign) of a sweep, with its search and its errors."""

    label: str
    scenario: dict
    scenario_hash: str
    pulse_ms: float
    sign: str
    duration_ms: float
    search: CriticalSearch
    errors: list = field(default_factory=list)
    records: list = field(default_factory=list)

    @property
    def name(self) -> str:
        return f"{self.label}/{self.pulse_ms:g}ms/{self.sign}"


@dataclass(frozen=True)
class SweepSettings:
    """Where and how probes run."""

    out_dir: str
    layout: str = "single"
    retries: int = 1
    keep_bags: bool = False
    run_id: str = ""


class DomainPool:
    """ROS_DOMAIN_IDs for the probes in flight: none is held by two of them at once (while
    fewer than ``len(DOMAIN_RANGE)`` are in flight), offset by ``seed`` (the sweep's pid) so
    that two sweeps on one machine are unlikely to start on the same ids."""

    def __init__(self, seed: int = 0):
        ids = list(DOMAIN_RANGE)
        k = seed % len(ids)
        self._free = ids[k:] + ids[:k]
        self._held = set()

    def take(self) -> int:
        if not self._free:   # more probes in flight than ids: reuse (their namespaces still differ)
            return min(self._held)
        value = self._free.pop(0)
        self._held.add(value)
        return value

    def give(self, value: int) -> None:
        if value in self._held:
            self._held.discard(value)
            self._free.append(value)


def _eta_text(points, stats, running, slots) -> str:
    remaining = sum(p.search.remaining_estimate() for p in points)
    mean = stats.mean_task_s
    if mean is None:
        return "ETA n/a (no probe finished yet)"
    eta = mean * max(remaining, running) / max(1, min(slots, max(1, remaining)))
    return f"ETA ~{eta / 60:.1f} min (~{remaining} probes left, {mean:.0f} s each)"


def _progress_line(points, stats, running, slots) -> str:
    done = sum(p.search.done for p in points)
    return (f"critical: {done}/{len(points)} points done, {running} probes running, {stats.run} run "
            f"({stats.from_store} from the store, {stats.errors} errors), {_eta_text(points, stats, running, slots)}")


def _record_outcome(point: Point, record: dict) -> None:
    point.records.append(record)
    point.search.record(record["amplitude_g"], record["outcome"] == "fail")


def run_sweep(client, points, store: ResultStore, settings: SweepSettings, probe=run_probe,
              progress=sys.stderr) -> SweepStats:
    """Drive every point's search to its end (module docstring); returns the counts.

    ``client``: a ``distributed.Client``; ``probe``: the task function, ``ProbeSpec -> record``
    (:func:`~.probe.run_probe`; tests pass a stand-in with a known threshold).
    """
    stats = SweepStats()
    wall0 = time.monotonic()
    runner = TaskRunner(client)
    slots = runner.slots
    domains = DomainPool(os.getpid())
    counter = itertools.count(1)
    run_id = settings.run_id or f"crit_{os.getpid()}"
    ready = []          # (point, spec) waiting for a free worker

    def say(text):
        if progress is not None:
            print(text, file=progress, flush=True)

    def advance(point):
        """Answer the point's next amplitudes from the store; queue the first one it lacks."""
        while True:
            amplitude = point.search.next_amplitude()
            if amplitude is None:
                return
            key = probe_key(point.scenario_hash, point.pulse_ms, point.sign, amplitude)
            stored = store.get(key)
            if stored is not None:
                stats.from_store += 1
                _record_outcome(point, stored)
                continue
            n = next(counter)
            name = f"{run_id}_{n:04d}"
            ready.append((point, ProbeSpec(
                scenario=point.scenario, scenario_hash=point.scenario_hash, key=key, label=point.label,
                pulse_ms=point.pulse_ms, sign=point.sign, amplitude_g=amplitude, duration_ms=point.duration_ms,
                out_dir=str(settings.out_dir), name=name, namespace=f"/{name}", domain_id=0,
                layout=settings.layout, keep_bag=settings.keep_bags)))
            return

    def submit(point, spec):
        spec = dataclasses.replace(spec, domain_id=domains.take())
        runner.submit(probe, spec, key=f"probe-{spec.name}", payload=(point, spec))

    def finished(done):
        point, spec = done.payload
        domains.give(spec.domain_id)
        record = done.result
        if done.error is not None:   # the worker died or the task could not run
            exc = done.error
            record = {"key": spec.key, "scenario_hash": spec.scenario_hash, "label": spec.label,
                      "pulse_ms": spec.pulse_ms, "sign": spec.sign, "amplitude_g": spec.amplitude_g,
                      "attempt": spec.attempt, "outcome": "error", "reason": f"{type(exc).__name__}: {exc}",
                      "log": os.path.join(str(settings.out_dir), "logs", f"{spec.name}.log")}
        store.put(record)
        if record["outcome"] == "error":
            stats.errors += 1
            point.errors.append(record)
            say(f"critical: probe {point.name} at {spec.amplitude_g:g} G errored (attempt {spec.attempt}): "
                f"{record.get('reason', '')}; log {record.get('log')}")
            if spec.attempt <= settings.retries:
                ready.append((point, spec.retry()))
            else:
                point.search.abandon(f"the probe at {spec.amplitude_g:g} G errored {spec.attempt} times; "
                                     f"log {record.get('log')}")
            return
        stats.run += 1
        if record.get("wall_s"):
            stats.task_wall_s.append(float(record["wall_s"]))
        _record_outcome(point, record)
        advance(point)

    for point in points:
        advance(point)
    while ready or len(runner):
        while ready and runner.has_room:
            submit(*ready.pop(0))
        say(_progress_line(points, stats, len(runner), slots))
        finished(runner.next_finished())
    say(_progress_line(points, stats, 0, slots))
    stats.wall_s = time.monotonic() - wall0
    return stats


def point_summary(point: Point) -> dict:
    """JSON-ready result of a point: critical shock, bracket, probes, failure mechanism."""
    s = point.search
    failing = [r for r in point.records if r["outcome"] == "fail" and s.hi is not None
               and abs(r["amplitude_g"] - s.hi) < 1e-9]
    mechanism = (failing[0].get("failure") or {}).get("mechanism") if failing else None
    if s.abandoned:
        status = "error"
    elif s.above_range:
        status = "above_range"
    else:
        status = "ok"
    return {"label": point.label, "pulse_ms": point.pulse_ms, "sign": point.sign, "status": status,
            "critical_g": s.lo if status == "ok" else None, "bracket_g": [s.lo, s.hi],
            "tolerance_g": s.options.tolerance_g, "mechanism": mechanism, "n_probes": len(s.probes),
            "probes": [{"amplitude_g": a, "failed": f} for a, f in s.probes],
            "errors": [{"amplitude_g": e["amplitude_g"], "reason": e.get("reason"), "log": e.get("log")}
                       for e in point.errors],
            "abandoned": s.abandoned or None, "duration_ms": point.duration_ms, "scenario_hash": point.scenario_hash}


def make_point(label, scenario, scenario_hash, pulse_ms, sign, duration_ms, options: SearchOptions) -> Point:
    """A :class:`Point` with a fresh search."""
    return Point(label, scenario, scenario_hash, float(pulse_ms), sign, float(duration_ms), CriticalSearch(options))
