"""One probe of a sweep: a whole graph run of the scenario at one half-sine shock.

:func:`run_probe` is the task a dask worker executes. It sets the probe's shock
(``shock_generator``: half-sine, amplitude with its sign, pulse width) and the simulated time
(:func:`probe_duration_ms`) into the sweep's resolved scenario, runs it with the project's
launcher (``single`` layout: in the worker's process; ``processes``: every node its own
process) in the probe's own ROS namespace and ``ROS_DOMAIN_ID``, and reads the interface from
the bag (:func:`hdd_sim_ros.interface_analysis.interface_summary`). The outcome:

* ``fail``: the run is ok and the interface failed (the minimum clearance reached
  ``air_bearing_solver.failure_clearance_nm``; head-slap or crush);
* ``pass``: the run is ok, every step ran, and the interface never failed;
* ``error``: anything else (an exception, a run that is not ok, a bag without the
  interface): neither a pass nor a fail. The log (``logs/<name>.log`` in the output folder:
  everything the run printed and logged, and the traceback) and the bag are kept.

Positive shocks move the disk toward the slider (the sign convention of
``shock_generator.amplitude_g``).
"""
from __future__ import annotations

import contextlib
import copy
import dataclasses
import logging
import os
import shutil
import socket
import sys
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

__all__ = ["ProbeSpec", "run_probe", "probe_duration_ms", "probe_scenario", "remove_stale_runs", "PROBE_KEYS",
           "SIGNS", "DEFAULT_SETTLE_MS", "DEFAULT_SETTLE_PULSES"]

SIGNS = ("positive", "negative")

PROBE_KEYS = ("shock_generator.shape", "shock_generator.amplitude_g", "shock_generator.pulse_width_ms",
              "lockstep_clock.duration_ms")
"""The scenario values a probe sets (left out of the scenario's hash)."""

DEFAULT_SETTLE_MS = 1.5
"""Least simulated time after the pulse, ms. After a lift-off the slider comes back within
about half a period of the unloaded head stack's first bending mode (472 Hz, reference
Table 3.1: 1.06 ms), and the disk's umbrella mode (1043 Hz) peaks within half its period
(0.48 ms) after the pulse; 1.5 ms covers both with margin. Measured: the lumped drive's
+1500 G / 0.5 ms head-slap comes at 1.1 ms, 0.6 ms after the pulse."""

DEFAULT_SETTLE_PULSES = 0.5
"""Least simulated time after the pulse in pulse widths (``hdd-sim opshock --settle``'s
default): the response to a long pulse lags it by a fraction of the pulse."""


def probe_duration_ms(pulse_ms: float, start_ms: float = 0.0, settle_ms: float = DEFAULT_SETTLE_MS,
                      settle_pulses: float = DEFAULT_SETTLE_PULSES) -> float:
    """Simulated time of a probe: the pulse's start and width, then
    ``max(settle_ms, settle_pulses * pulse_ms)`` of settling."""
    return start_ms + pulse_ms + max(settle_ms, settle_pulses * pulse_ms)


@dataclass(frozen=True)
class ProbeSpec:
    """Everything a worker needs for one probe (picklable; no open resources)."""

    scenario: dict
    scenario_hash: str
    key: str
    label: str
    pulse_ms: float
    sign: str
    amplitude_g: float
    duration_ms: float
    out_dir: str
    name: str
    namespace: str
    domain_id: int
    layout: str = "single"
    attempt: int = 1
    keep_bag: bool = False

    def __post_init__(self):
        if self.sign not in SIGNS:
            raise ValueError(f"sign: expected one of {SIGNS}, got {self.sign!r}")

    def retry(self) -> "ProbeSpec":
        """The same probe again, as its next attempt (its own name, namespace and bag)."""
        return dataclasses.replace(self, attempt=self.attempt + 1, name=f"{self.name}_try{self.attempt + 1}",
                                   namespace=f"{self.namespace}_t{self.attempt + 1}")


def probe_scenario(scenario: dict, pulse_ms: float, sign: str, amplitude_g: float, duration_ms: float) -> dict:
    """``scenario`` with the probe's half-sine and simulated time set (:data:`PROBE_KEYS`)."""
    out = copy.deepcopy(scenario)
    shock = out.setdefault("shock_generator", {})
    shock["shape"] = "half_sine"
    shock["amplitude_g"] = float(amplitude_g) if sign == "positive" else -float(amplitude_g)
    shock["pulse_width_ms"] = float(pulse_ms)
    out.setdefault("lockstep_clock", {})["duration_ms"] = float(duration_ms)
    return out


@contextlib.contextmanager
def _captured(log_path: Path):
    """Everything written to fd 1 and 2 (the run's prints, its node processes' output) and every
    log record goes to ``log_path`` meanwhile."""
    sys.stdout.flush()
    sys.stderr.flush()
    with open(log_path, "a", buffering=1) as log:
        saved = os.dup(1), os.dup(2)
        handler = logging.StreamHandler(log)
        handler.setFormatter(logging.Formatter("%(asctime)s %(name)s %(levelname)s: %(message)s"))
        root = logging.getLogger()
        os.dup2(log.fileno(), 1)
        os.dup2(log.fileno(), 2)
        root.addHandler(handler)
        try:
            with contextlib.redirect_stdout(log), contextlib.redirect_stderr(log):
                yield log
        finally:
            root.removeHandler(handler)
            log.flush()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])


def _outcome(result, summary) -> tuple[str, str]:
    """(outcome, why) of a finished run (module docstring)."""
    if not result.ok:
        return "error", f"run not ok (exit code {result.exit_code}): {result.reason}"
    if summary is None:
        return "error", "the bag has no interface (air_bearing/clearance): is the film coupled?"
    if summary.get("failure") is not None:
        return "fail", result.reason
    return "pass", result.reason


def run_probe(spec: ProbeSpec) -> dict:
    """Run the probe (module docstring); returns its store record (never raises for a run's
    own error: that is the ``error`` outcome)."""
    from hdd_sim_ros import launcher
    from hdd_sim_ros.interface_analysis import interface_summary

    out = Path(spec.out_dir)
    (out / "logs").mkdir(parents=True, exist_ok=True)
    log_path = out / "logs" / f"{spec.name}.log"
    run_dir = out / "runs" / spec.name
    record = {"key": spec.key, "scenario_hash": spec.scenario_hash, "label": spec.label, "pulse_ms": spec.pulse_ms,
              "sign": spec.sign, "amplitude_g": spec.amplitude_g, "duration_ms": spec.duration_ms,
              "attempt": spec.attempt, "layout": spec.layout, "namespace": spec.namespace,
              "domain_id": spec.domain_id, "host": socket.gethostname(), "pid": os.getpid(), "log": str(log_path),
              "failure": None, "min_clearance_nm": None, "steps": None, "sim_time_ms": None}
    wall0 = time.monotonic()
    os.environ["ROS_DOMAIN_ID"] = str(spec.domain_id)   # a worker runs one task at a time (one thread)
    with _captured(log_path) as log:
        print(f"probe {spec.key} (attempt {spec.attempt}): {spec.sign} {spec.amplitude_g} G / {spec.pulse_ms} ms, "
              f"{spec.duration_ms} ms simulated, layout {spec.layout}, namespace {spec.namespace}, "
              f"ROS_DOMAIN_ID {spec.domain_id}", file=log, flush=True)
        try:
            scenario = probe_scenario(spec.scenario, spec.pulse_ms, spec.sign, spec.amplitude_g, spec.duration_ms)
            if run_dir.exists():
                shutil.rmtree(run_dir)   # a probe in flight when its sweep was killed
            bag = launcher.prepare_bag_dir(run_dir) / "bag"
            run = launcher.run_single if spec.layout == "single" else launcher.run_processes
            result = run(scenario, bag, spec.namespace)
            gap_nm = float(scenario.get("air_bearing_solver", {}).get("failure_clearance_nm", 0.0))
            summary = interface_summary(bag, failure_gap_nm=gap_nm) if (bag / "metadata.yaml").exists() else None
            outcome, why = _outcome(result, summary)
            record.update(steps=result.steps, sim_time_ms=result.sim_time_s * 1e3, reason=why)
            if summary is not None:
                record.update(failure=summary.get("failure"), min_clearance_nm=summary["min_clearance_nm"],
                              steady_clearance_nm=summary["steady_clearance_nm"])
        except Exception as exc:   # the run crashed: reported as an error, never a pass or fail
            traceback.print_exc(file=log)
            outcome, why = "error", f"{type(exc).__name__}: {exc}"
            record["reason"] = why
        print(f"probe {spec.key}: {outcome} ({why})", file=log, flush=True)
    record.update(outcome=outcome, wall_s=time.monotonic() - wall0)
    if outcome != "error" and not spec.keep_bag:
        shutil.rmtree(run_dir, ignore_errors=True)
    else:
        record["run_dir"] = str(run_dir)
    return record


def remove_stale_runs(out_dir, keep=()) -> list:
    """Delete the run folders under ``out_dir/runs`` that no error record keeps (``keep``: their
    ``run_dir`` paths): what probes in flight left when their sweep was killed. Call it only
    while holding the folder (no probe of another sweep running there). Returns the removed."""
    runs = Path(out_dir) / "runs"
    kept = {Path(k).resolve() for k in keep if k}
    removed = []
    if runs.is_dir():
        for child in sorted(runs.iterdir()):
            if child.is_dir() and child.resolve() not in kept:
                shutil.rmtree(child, ignore_errors=True)
                removed.append(child)
    return removed
