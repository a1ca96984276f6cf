"""Many-run studies: the critical shock against pulse width, swept on dask.distributed.

No physics here: a probe is a whole scenario run by the project's launcher, and this package
only decides which runs to make, runs them as tasks and keeps their outcomes.

1. :mod:`.bisection`: the search of one (pulse width, sign) point: bracket the failing
   amplitude (start, then doubling), then bisect to the tolerance;
2. :mod:`.probe`: one probe, the task a worker runs: the scenario with the half-sine and the
   simulated time set (:func:`probe_duration_ms`), run in its own namespace and domain,
   outcome ``pass``, ``fail`` (the interface failed) or ``error`` (the run crashed);
3. :mod:`.store`: every finished probe appended at once to a JSON-lines file, keyed by the
   scenario's hash, pulse, sign and amplitude (what a rerun resumes from);
4. :mod:`.engine`: the points' searches driven to their ends with probes on a dask cluster
   (:mod:`.cluster`: local, or a running scheduler), store first, errors retried once;
5. :mod:`.report`: the table and ``critical_shock.png`` (reference Figs. 3.18/3.19).

``hdd-sim critical`` (hdd_sim_ros/cli/critical.py) is the command line of it.

The same engine runs the stability maps of bit-pattern designs (reference 6.3):
:mod:`.tasks` (tasks in flight on the cluster, at most one per worker thread: the plumbing
both share) and :mod:`.stability_map` (a design per task, stored as it finishes; ``hdd-sim
stability``, hdd_sim_ros/cli/stability.py).
"""
from hdd_sim_ros.sweep.bisection import CriticalSearch, SearchOptions
from hdd_sim_ros.sweep.engine import DomainPool, Point, SweepSettings, make_point, point_summary, run_sweep
from hdd_sim_ros.sweep.probe import PROBE_KEYS, ProbeSpec, probe_duration_ms, probe_scenario, run_probe
from hdd_sim_ros.sweep.report import PLOT_NAME, table_lines, write_critical_plot
from hdd_sim_ros.sweep.store import ResultStore, probe_key, scenario_hash
from hdd_sim_ros.sweep.tasks import SweepStats

__all__ = ["CriticalSearch", "SearchOptions", "DomainPool", "Point", "SweepSettings", "SweepStats", "make_point",
           "point_summary", "run_sweep", "PROBE_KEYS", "ProbeSpec", "probe_duration_ms", "probe_scenario",
           "run_probe", "PLOT_NAME", "table_lines", "write_critical_plot", "ResultStore", "probe_key",
           "scenario_hash"]
