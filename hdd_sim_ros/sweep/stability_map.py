"""Stability maps: a grid of bit-pattern designs, each one tap test, as tasks on the sweep's dask engine.

1. every design of the grid (:class:`DesignTask`: the slider case, a
   :class:`~hdd_sim_ros.core.airbearing.dynamics.stability.PatternDesign`, the tap settings,
   the method) has a key: the case's hash with the design, method and settings; a design
   the store holds is answered from it (a rerun resumes);
2. the others run as tasks (:func:`run_design`, :class:`~.tasks.TaskRunner`: at most one per
   worker thread), each finished one written to the :class:`~.store.ResultStore` at once;
3. a design whose solve fails (a pattern taller than its flying height, a step that does
   not converge) is a record with outcome ``error`` and the reason, not retried (it would
   fail again); a task that crashed its worker is retried ``retries`` times;
4. progress (designs done/total, running, ETA) goes to ``progress`` one line per event.

A record is JSON-ready, units in the key names: the design (height_nm, recess_ratio,
pitch_nm, island_diameter_nm), the tap test's summary (:func:`hdd_sim_ros.cli.dynamics.summary`:
steady attitude, modes with frequency, damping ratio, nodal line and modal stiffness) and
``unstable`` with its ``reasons``.
"""
from __future__ import annotations

import hashlib
import json
import os
import sys
import time
from dataclasses import asdict, dataclass

from hdd_sim_ros.core.airbearing.dynamics.stability import PatternDesign, TapSettings, assess_design
from hdd_sim_ros.sweep.store import ResultStore
from hdd_sim_ros.sweep.tasks import SweepStats, TaskRunner
from hdd_sim_ros.units import M_PER_NM

__all__ = ["DesignTask", "case_hash", "design_key", "design_record", "run_design", "run_map"]


@dataclass(frozen=True)
class DesignTask:
    """One design of a map: ``case`` (a loaded SliderCase), ``design``, ``settings``, ``method``, ``key``."""

    case: object
    design: PatternDesign
    settings: TapSettings
    method: str
    key: str


def case_hash(case_dict: dict, settings: TapSettings) -> str:
    """SHA-256 (hex, 16 digits) of the slider case (as a dict, its disk pattern left out: the
    map sets it) and the tap settings."""
    operating = {k: v for k, v in case_dict.get("operating", {}).items() if k not in ("disk_pattern", "disk_zones")}
    text = json.dumps({**case_dict, "operating": operating, "tap": asdict(settings)}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def design_key(digest: str, design: PatternDesign, method: str) -> str:
    """``<hash>/<method>/<height>nm/<recess>/<pitch>nm``: what a design is stored under."""
    return (f"{digest}/{method}/{design.height_m / M_PER_NM:.6g}nm/{design.recess_ratio:.6g}/"
            f"{design.pitch_m / M_PER_NM:.6g}nm")


def design_fields(design: PatternDesign, method: str) -> dict:
    return {"height_nm": design.height_m / M_PER_NM, "recess_ratio": design.recess_ratio,
            "pitch_nm": design.pitch_m / M_PER_NM, "island_diameter_nm": design.diameter_m / M_PER_NM,
            "method": method}


def design_record(result, settings: TapSettings) -> dict:
    """JSON-ready record of a :class:`~hdd_sim_ros.core.airbearing.dynamics.stability.DesignStability`."""
    from hdd_sim_ros.cli.dynamics import summary
    tap = summary(result.tap, settings.grid, settings.dt_s)
    return {**design_fields(result.design, result.method), "min_clearance_nm": result.min_clearance_m / M_PER_NM,
            "steady": tap["steady"], "modes": tap["modes"], "unstable": result.unstable,
            "reasons": list(result.reasons), "steps": tap["steps"]}


def run_design(task: DesignTask) -> dict:
    """The task a worker runs: assess one design; a record with outcome ``ok``, or ``error``
    with the reason when its solve fails."""
    from hdd_sim_ros.core.airbearing.reynolds.transient import FilmStepFailed
    t0 = time.perf_counter()
    base = {"key": task.key, **design_fields(task.design, task.method)}
    forces = task.case.forces if task.case.forces is not None and task.case.forces.any else None
    try:
        result = assess_design(task.case.geometry, task.case.conditions, task.design, task.settings, task.method,
                               forces=forces)
    except (ValueError, FilmStepFailed, ArithmeticError) as exc:
        return {**base, "outcome": "error", "reason": f"{type(exc).__name__}: {exc}",
                "wall_s": time.perf_counter() - t0, "pid": os.getpid()}
    record = design_record(result, task.settings)
    return {**base, **record, "outcome": "ok", "wall_s": time.perf_counter() - t0, "pid": os.getpid()}


def _eta(stats: SweepStats, left: int, slots: int) -> str:
    mean = stats.mean_task_s
    if mean is None:
        return "ETA n/a (no design finished yet)"
    return f"ETA ~{mean * left / max(1, min(slots, left)) / 60:.1f} min ({mean:.0f} s a design)"


def run_map(client, tasks, store: ResultStore, retries: int = 1, task=run_design, progress=sys.stderr,
            run_id: str = ""):
    """Every design's record, in the order of ``tasks`` (module docstring); returns (records, SweepStats).

    ``task``: the task function, ``DesignTask -> record`` (tests pass a stand-in)."""
    stats = SweepStats()
    wall0 = time.monotonic()
    run_id = run_id or f"stab_{os.getpid()}"
    records = {}
    ready = []
    for t in tasks:
        stored = store.get(t.key)
        if stored is not None:
            records[t.key] = stored
            stats.from_store += 1
        else:
            ready.append((t, 1))
    runner = TaskRunner(client)

    def say():
        if progress is not None:
            left = len(tasks) - len(records)
            print(f"stability: {len(records)}/{len(tasks)} designs done, {len(runner)} running, {stats.run} run "
                  f"({stats.from_store} from the store, {stats.errors} errors), {_eta(stats, left, runner.slots)}",
                  file=progress, flush=True)

    n = 0
    while ready or len(runner):
        while ready and runner.has_room:
            t, attempt = ready.pop(0)
            n += 1
            runner.submit(task, t, key=f"design-{run_id}-{n:04d}", payload=(t, attempt))
        say()
        done = runner.next_finished()
        t, attempt = done.payload
        record = done.result
        if done.error is not None:   # the worker died or the task could not run
            record = {"key": t.key, **design_fields(t.design, t.method), "outcome": "error", "attempt": attempt,
                      "reason": f"{type(done.error).__name__}: {done.error}"}
        store.put(record)
        if record["outcome"] == "error":
            stats.errors += 1
            if done.error is not None and attempt <= retries:
                ready.append((t, attempt + 1))
                continue
        else:
            stats.run += 1
            if record.get("wall_s"):
                stats.task_wall_s.append(float(record["wall_s"]))
        records[t.key] = record
    say()
    stats.wall_s = time.monotonic() - wall0
    return [records[t.key] for t in tasks], stats
