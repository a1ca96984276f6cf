"""Tasks in flight on a dask cluster: the plumbing every sweep shares.

:class:`TaskRunner` submits a task function with one argument as a ``dask.distributed`` task
(``pure=False``: every submission runs), keeps at most one task per worker thread in flight
(so a killed sweep loses only the tasks that were running, and each finished task can be
stored before the next is sent), and hands back each finished task with the payload it was
submitted with, in the order they finish; an exception of the task (or a dead worker) is
handed back, not raised.
"""
from __future__ import annotations

__all__ = ["TaskRunner", "Finished", "SweepStats"]

from dataclasses import dataclass, field


@dataclass
class SweepStats:
    """Counts of a sweep run (critical-shock probes, stability-map designs): tasks run here,
    answered by the store, errored; the wall time and each finished task's own wall time."""

    run: int = 0
    from_store: int = 0
    errors: int = 0
    wall_s: float = 0.0
    task_wall_s: list = field(default_factory=list)

    @property
    def tasks_per_hour(self) -> float:
        return 3600.0 * self.run / self.wall_s if self.wall_s > 0 else 0.0

    @property
    def mean_task_s(self) -> float | None:
        """Mean wall time of the finished tasks (None before the first)."""
        return sum(self.task_wall_s) / len(self.task_wall_s) if self.task_wall_s else None


@dataclass(frozen=True)
class Finished:
    """A finished task: its ``payload``, its ``result`` (None if it raised) and ``error``."""

    payload: object
    result: object
    error: BaseException | None


class TaskRunner:
    """Tasks on ``client`` (module docstring)."""

    def __init__(self, client):
        from distributed import as_completed
        self.client = client
        self.slots = max(1, sum(client.nthreads().values()))
        self._in_flight = {}
        self._pending = as_completed()

    def __len__(self) -> int:
        """Tasks in flight."""
        return len(self._in_flight)

    @property
    def has_room(self) -> bool:
        """True while fewer tasks than worker threads are in flight."""
        return len(self._in_flight) < self.slots

    def submit(self, fn, arg, key: str, payload=None) -> None:
        """Run ``fn(arg)`` as the task ``key``; ``payload`` comes back with it."""
        future = self.client.submit(fn, arg, key=key, pure=False)
        self._in_flight[future] = payload
        self._pending.add(future)

    def next_finished(self) -> Finished:
        """Wait for the next task to finish (one must be in flight)."""
        future = next(self._pending)
        payload = self._in_flight.pop(future)
        try:
            return Finished(payload, future.result(), None)
        except Exception as exc:   # the task raised, or its worker died
            return Finished(payload, None, exc)
