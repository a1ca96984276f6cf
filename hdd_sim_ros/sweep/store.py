"""The results store of a sweep: one JSON line per finished probe, written at once.

A line is a JSON object with at least ``key``, ``scenario_hash``, ``pulse_ms``, ``sign``,
``amplitude_g`` and ``outcome`` (``fail``: the interface failed; ``pass``: it survived;
``error``: the run itself crashed, neither; ``ok``: a task that is not a pass/fail probe, such as a
stability map's design, finished). Each line is appended, flushed and fsync'ed as
soon as its probe finishes, so a sweep killed at any moment leaves every finished probe on
disk (a line cut short by the kill is skipped on reading). Rerunning the same sweep looks
every probe up by its key first and runs only those the store does not hold; ``error``
lines are history only and never answer a look-up (the probe is run again).

The key is the resolved scenario's hash (:func:`scenario_hash`: the scenario with the probe's
own values left out) with the pulse width, sign and amplitude.
"""
from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

__all__ = ["ResultStore", "scenario_hash", "probe_key", "OUTCOMES"]

OUTCOMES = ("pass", "fail", "ok", "error")


def scenario_hash(scenario: dict, leave_out=()) -> str:
    """SHA-256 (hex, 16 digits) of the scenario ``{node: {param: value}}`` as canonical JSON,
    without the ``node.param`` names in ``leave_out``."""
    skip = set(leave_out)
    canonical = {node: {k: v for k, v in sorted(params.items()) if f"{node}.{k}" not in skip}
                 for node, params in sorted(scenario.items())}
    text = json.dumps(canonical, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def probe_key(scenario_hash_: str, pulse_ms: float, sign: str, amplitude_g: float) -> str:
    """``<hash>/<pulse>ms/<sign>/<amplitude>G``: what a probe is stored under."""
    return f"{scenario_hash_}/{float(pulse_ms):.6g}ms/{sign}/{float(amplitude_g):.6f}G"


class ResultStore:
    """Append-only JSON-lines store at ``path`` (created with its folder)."""

    def __init__(self, path):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._results = {}
        self.errors = []
        self.skipped_lines = 0
        if self.path.exists():
            for line in self.path.read_text().splitlines():
                try:
                    record = json.loads(line)
                except json.JSONDecodeError:
                    self.skipped_lines += 1   # a line cut short by a kill
                    continue
                self._remember(record)

    def _remember(self, record: dict) -> None:
        if record.get("outcome") in ("pass", "fail", "ok"):
            self._results[record["key"]] = record
        else:
            self.errors.append(record)

    def __len__(self) -> int:
        return len(self._results)

    def get(self, key: str) -> dict | None:
        """The stored pass/fail/ok record of ``key``, or None."""
        return self._results.get(key)

    def put(self, record: dict) -> None:
        """Append ``record`` (a dict with ``key`` and ``outcome``) and make it durable."""
        if record.get("outcome") not in OUTCOMES:
            raise ValueError(f"outcome: expected one of {OUTCOMES}, got {record.get('outcome')!r}")
        line = json.dumps(record, sort_keys=True, default=str)
        with open(self.path, "a", encoding="utf-8") as f:
            if f.tell() > 0 and not self._ends_with_newline():
                f.write("\n")   # after a line cut short by a kill
            f.write(line + "\n")
            f.flush()
            os.fsync(f.fileno())
        self._remember(record)

    def _ends_with_newline(self) -> bool:
        with open(self.path, "rb") as f:
            f.seek(-1, os.SEEK_END)
            return f.read(1) == b"\n"

    def records(self) -> list:
        """Every pass/fail record held (one per key)."""
        return list(self._results.values())
