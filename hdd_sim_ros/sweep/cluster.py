"""The dask cluster a sweep runs on: a local one, or an existing scheduler.

* :func:`local_client`: a ``distributed.LocalCluster`` of ``workers`` worker processes (default
  one per core), one thread each (a probe is a whole graph run: one per process), started
  with this process's environment (its ``PYTHONPATH`` included).
* :func:`remote_client`: ``tcp://HOST:PORT`` of a running scheduler (``dask scheduler``, with
  ``dask worker ADDRESS --nthreads 1`` on each machine); every worker needs this package
  importable and the sweep's output folder at the same path (a shared file system) for its
  logs, while the results store is written here. :func:`check_scheduler` answers whether the
  address takes a connection, before anything starts.
* :func:`sweep_client`: the one of the two a sweep's ``--scheduler`` / ``--workers`` ask for,
  announced on stderr and closed (with its local cluster) when the sweep ends.
"""
from __future__ import annotations

import contextlib
import logging
import os
import socket
import sys
from urllib.parse import urlsplit

__all__ = ["ClusterStartError", "local_client", "remote_client", "sweep_client", "check_scheduler",
           "scheduler_host_port"]

SCHEMES = ("tcp", "tls")


def scheduler_host_port(address: str) -> tuple[str, int]:
    """(host, port) of ``tcp://HOST:PORT`` (or ``HOST:PORT``); ValueError naming what is wrong."""
    text = address if "://" in address else f"tcp://{address}"
    parts = urlsplit(text)
    if parts.scheme not in SCHEMES:
        raise ValueError(f"--scheduler {address}: expected tcp://HOST:PORT (scheme {parts.scheme!r} is not "
                         f"one of {', '.join(SCHEMES)})")
    try:
        port = parts.port
    except ValueError:
        port = None
    if not parts.hostname or port is None:
        raise ValueError(f"--scheduler {address}: expected tcp://HOST:PORT")
    return parts.hostname, port


def check_scheduler(address: str, timeout_s: float = 3.0) -> None:
    """Raise ValueError (one line, naming the address) unless ``address`` accepts a connection."""
    host, port = scheduler_host_port(address)
    try:
        with socket.create_connection((host, port), timeout=timeout_s):
            pass
    except OSError as exc:
        raise ValueError(f"--scheduler {address}: unreachable ({exc.strerror or exc})") from None


def local_client(workers: int | None = None):
    """A Client of a new LocalCluster: ``workers`` processes (default ``os.cpu_count()``), one
    thread each, no dashboard."""
    from distributed import Client, LocalCluster
    n = workers or os.cpu_count() or 1
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                           silence_logs=logging.ERROR)
    return Client(cluster)


def remote_client(address: str, timeout_s: float = 10.0):
    """A Client of the running scheduler at ``address``."""
    from distributed import Client
    check_scheduler(address, timeout_s)
    return Client(address, timeout=timeout_s)


class ClusterStartError(RuntimeError):
    """The sweep's dask cluster could not be started or reached (the message says why)."""


@contextlib.contextmanager
def sweep_client(scheduler: str | None, workers: int | None, prog: str):
    """``(client, worker threads)`` for a sweep: :func:`remote_client` of ``scheduler`` if given,
    else :func:`local_client` of ``workers``; printed on stderr under ``prog``. A failure to
    start raises :class:`ClusterStartError`; errors of the sweep itself pass through. The client
    and its local cluster are closed on the way out, however the sweep ends."""
    try:
        client = remote_client(scheduler) if scheduler else local_client(workers)
    except (OSError, ValueError) as exc:
        raise ClusterStartError(str(exc)) from None
    try:
        threads = sum(client.nthreads().values())
        print(f"{prog}: dask cluster {client.scheduler.address}, {threads} worker threads", file=sys.stderr)
        yield client, threads
    finally:
        cluster = client.cluster
        client.close()
        if cluster is not None:
            cluster.close()
