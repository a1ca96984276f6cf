"""Launcher: run a scenario as separate processes or composed in one process.

``processes``: every node is its own OS process (what ``ros2 launch`` would do), talking over
DDS in the run's own namespace; the launcher supervises them. ``single``: the same components
share one in-process bus. Either way the bag folder holds the recorded bag (split MCAP files +
metadata.yaml) and ``scenario.yaml``, the resolved scenario that produced it.

Supervision (processes layout):

1. every node is watched: one that exits before the clock stops the run, named, with its own
   failure text (``<node>.failure`` in the launch folder) when it wrote one; so does one that
   stays stopped (SIGSTOP, process state ``T``) for :data:`STOPPED_GRACE_S`;
2. the clock beats a heartbeat file while it waits and steps; no beat for
   :data:`CLOCK_WATCHDOG_S` (a SIGSTOP, a hang) stops the run naming it; participants and
   recorder are watched by the clock (step and acknowledgement timeouts);
3. stopping: every node is resumed (SIGCONT: a stopped recorder must take what the others
   still hold for it before they exit); the clock is asked first (SIGINT) so it ends the
   lockstep, waits for the recorder and writes its result with the real step count;
   then every other node; whatever does not exit within the grace is killed; every process is
   reaped. Nodes get SIGTERM if the launcher itself dies (they set PR_SET_PDEATHSIG,
   ``hdd_sim_ros.nodes._common``, given the launcher's pid in :data:`LAUNCHER_ENV`).
4. SIGINT, SIGTERM and SIGHUP (:class:`StopSignals`) stop the run that way and it exits
   ``128 + signal``; a second signal (Ctrl-C again) kills all nodes but the recorder at once (the recorder
   still closes the bag within the grace; a third signal kills it too).

The processes it starts are :func:`process_plan`'s, made from :func:`node_launches`: the
same node plan the launch files are written from (``hdd-sim run --print-launch``,
``launch/hdd_sim.launch.py``; :mod:`hdd_sim_ros.launch_plan`). ``only`` starts a subset here
(a run split over hosts, the others started elsewhere in the same namespace and domain): with
the clock, this launcher supervises and reports the run as usual; without it, it watches its
own nodes until the clock's stop ends them (:class:`PartResult`).

After either layout the launcher counts the bag's messages per per-step topic against the
clock's steps (:func:`hdd_sim_ros.bag.completeness.check_bag`): a run is ``ok`` only if the
bag holds every step; otherwise it fails with :data:`~hdd_sim_ros.lockstep.clock.EXIT_BAG_INCOMPLETE`
naming the first missing step.
"""
import dataclasses
import os
import signal
import subprocess
import time
from pathlib import Path

from hdd_sim_ros import scenario as scn
from hdd_sim_ros.participants import PARTICIPANTS, check_graph, output_types
from hdd_sim_ros.lockstep.clock import EXIT_BAG_INCOMPLETE, ClockResult, LockstepClock, clock_config

RECORDER = "bag_recorder"
CLOCK = "lockstep_clock"

EXIT_NODE_FAILED = 6
"""Exit code of a run stopped because a node died or stalled (launcher's supervision)."""

CLOCK_WATCHDOG_S = 4.0
"""Longest the clock may go without a heartbeat (it beats every 0.25 s while alive)."""

CLOCK_FIRST_BEAT_S = 60.0
"""Longest a clock process may take to start and beat for the first time."""

STOPPED_GRACE_S = 1.0
"""Longest a node may stay stopped (SIGSTOP) before the run is stopped naming it."""

CLOCK_STOP_S = 6.0
"""Longest the clock may take to end a stopped run (stop answers, recorder, result)."""

FAILURE_ENV = "HDD_SIM_FAILURE_DIR"
"""Folder where a node writes ``<name>.failure``: its own error text, read by the launcher
(the same name as ``hdd_sim_ros.nodes._common.FAILURE_ENV``, not imported: it needs rclpy)."""

LAUNCHER_ENV = "HDD_SIM_LAUNCHER_PID"
"""The launcher's pid, for its nodes to die with it (same name as in ``nodes._common``)."""

SIGNAL_EXIT_BASE = 128
"""An interrupted run exits 128 + signal number (130 SIGINT, 143 SIGTERM, 129 SIGHUP)."""


class Interrupted(Exception):
    """A stop signal arrived while nothing could be stopped cleanly (before the run, or forced)."""

    def __init__(self, signum):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


class StopSignals:
    """SIGINT, SIGTERM and SIGHUP while a run is set up and runs (a context manager).

    ``immediate`` (set up phase): a signal raises :class:`Interrupted` at once. Otherwise the
    first signal is only noted (``received``) and ``on_stop`` callbacks run; the run polls it
    and stops cleanly. A second signal is ``forced``; with ``raise_when_forced`` it raises
    :class:`Interrupted` (the single layout, where nothing else could end the loop).
    """

    SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)

    def __init__(self):
        self.received = []
        self.immediate = True
        self.raise_when_forced = False
        self.on_stop = []
        self._old = {}

    def __enter__(self):
        for signum in self.SIGNALS:
            self._old[signum] = signal.signal(signum, self._on_signal)
        return self

    def __exit__(self, *exc):
        for signum, handler in self._old.items():
            signal.signal(signum, handler)
        return False

    def _on_signal(self, signum, frame):
        self.received.append(signum)
        if self.immediate:
            raise Interrupted(signum)
        if len(self.received) == 1:
            for callback in self.on_stop:
                callback()
        elif self.raise_when_forced:
            raise Interrupted(signum)

    @property
    def first(self):
        """The first signal received, or None."""
        return self.received[0] if self.received else None

    @property
    def forced(self):
        return len(self.received) >= 2

    def reason(self, steps):
        name = signal.Signals(self.first).name
        forced = " (forced by a second signal)" if self.forced else ""
        return f"interrupted by {name} after step {steps}{forced}"

    def exit_code(self):
        return SIGNAL_EXIT_BASE + int(self.first)


def check(scenario):
    """Validate every section the run uses before anything starts (fail fast, named).

    Returns ``(clock config, {participant name: component})``: the components are built
    (models loaded) once here and reused by the single layout.
    """
    from hdd_sim_ros.schemas import check_sections
    check_sections(scenario)   # no unknown section, and every section's values typed and in range
    cfg, _ = clock_config(scn.section(scenario, CLOCK))
    unknown = [n for n in cfg.participants if n not in PARTICIPANTS]
    if unknown:
        raise scn.ScenarioError(f"lockstep_clock.participants: unknown node {unknown[0]!r}; "
                                f"valid: {', '.join(PARTICIPANTS)}")
    components = {name: PARTICIPANTS[name](scn.section(scenario, name)) for name in cfg.participants}
    check_graph(components)
    for component in components.values():
        if hasattr(component, "check_clock"):   # rules between a section and the clock's
            component.check_clock(cfg)
    from hdd_sim_ros.recorder import SCHEMA, parse_drop
    parse_drop(SCHEMA.parse(scn.section(scenario, RECORDER))["drop_for_test"])
    return dataclasses.replace(cfg, recorder=RECORDER), components


def expected_topics(components):
    """Relative names of the topics the run will publish (the recorder waits for all of them)."""
    from hdd_sim_ros.lockstep.protocol import DATA_PREFIX, REPORT_TOPIC, TICK_TOPIC
    topics = {TICK_TOPIC, REPORT_TOPIC, "clock"}
    for name, component in components.items():
        topics.add(DATA_PREFIX + name)
        topics.update(topic for topic, _ in output_types(component))
    return sorted(topics)


def step_topics(components):
    """Relative names of the per-step topics: a message for every step (see bag.completeness).

    ``/clock``, the ticks, every participant's data, and its outputs: those it publishes
    for the initial state (``outputs(0)``), unless it declares ``step_topics``. A component
    that declares ``topics()`` (outputs that exist only once something is solved, such as the
    air bearing's) has no per-step outputs unless it declares ``step_topics``.
    """
    from hdd_sim_ros.lockstep.protocol import DATA_PREFIX, TICK_TOPIC
    topics = {TICK_TOPIC, "clock"}
    for name, component in components.items():
        topics.add(DATA_PREFIX + name)
        declared = getattr(component, "step_topics", None)
        if declared is None:
            declared = () if hasattr(component, "topics") else [topic for topic, _ in component.outputs(0)]
        topics.update(declared)
    return sorted(topics)


def _recorder_params(scenario, components, cfg):
    """The recorder's section plus what the launcher decides: per-step topics, ack stride."""
    from hdd_sim_ros.recorder import SCHEMA
    params = SCHEMA.parse(scn.section(scenario, RECORDER))   # a new dict
    params["step_topics"] = step_topics(components)
    params["ack_every_steps"] = max(1, cfg.window_steps // 4)
    return params


def run_domain_id():
    """The ROS domain of a processes run: ``ROS_DOMAIN_ID`` if set, else one from the launcher's pid."""
    return os.environ.get("ROS_DOMAIN_ID") or str(os.getpid() % 200 + 10)


def prepare_bag_dir(bag):
    """Create the run folder ``bag`` (new or empty, in a writable place) before any node starts."""
    from hdd_sim_ros.bag.writer import check_bag_path
    bag = Path(bag)
    try:
        check_bag_path(bag)
        bag.mkdir(parents=True, exist_ok=True)
    except (ValueError, OSError) as exc:
        raise scn.ScenarioError(f"--bag {bag}: {exc}") from None
    return bag


def run_single(scenario, bag, namespace="", checked=None, signals=None):
    """All participants, the clock and the recorder in this process on a LocalBus.

    ``checked``: the result of :func:`check` when the caller already validated the scenario;
    ``signals``: a :class:`StopSignals` in force (a first signal stops the clock cleanly).
    """
    from hdd_sim_ros.lockstep.bus import LocalBus
    from hdd_sim_ros.lockstep.participant import ParticipantRuntime
    from hdd_sim_ros.lockstep.protocol import REPORT_TOPIC
    from hdd_sim_ros.recorder import Recorder, ack_report

    cfg, components = checked or check(scenario)
    cfg = dataclasses.replace(cfg, recorder=RECORDER)
    bus = LocalBus(namespace)
    params = _recorder_params(scenario, components, cfg)
    recorder = Recorder(bag, params, namespace, ack=lambda step: bus.publish(REPORT_TOPIC, ack_report(step)))
    bus.taps.append(recorder.record)
    clock = LockstepClock(bus, cfg)
    if signals is not None:
        signals.raise_when_forced = True
        signals.on_stop.append(lambda: setattr(clock, "stop_requested", True))
        signals.immediate = False
    wall0 = time.monotonic()
    try:
        runtimes = [ParticipantRuntime(component, bus) for component in components.values()]
        for runtime in runtimes:
            runtime.announce_ready()
        result = clock.run()
    except Interrupted:
        result = ClockResult(False, clock.step, clock.t_ns, time.monotonic() - wall0, "", 1, recorder.acked,
                             tuple(tuple(s) for s in clock.segments))
    finally:
        if signals is not None:
            signals.immediate = True
        recorder.close()
    if signals is not None and signals.first is not None:
        result = dataclasses.replace(result, ok=False, reason=signals.reason(result.steps),
                                     exit_code=signals.exit_code())
    return verify_bag(result, bag, namespace, params["step_topics"])


def verify_bag(result, bag, namespace, topics):
    """``result`` with the bag counted against its steps (``bag_check``); an ``ok`` run whose bag
    lacks a step becomes a failure naming it (:data:`EXIT_BAG_INCOMPLETE`)."""
    from hdd_sim_ros.bag.completeness import check_bag
    from hdd_sim_ros.lockstep.bus import resolve
    from hdd_sim_ros.recorder import first_step
    if not (Path(bag) / "metadata.yaml").exists():
        note = f"no bag at {bag}"
        return dataclasses.replace(result, ok=False, bag_note=note, reason=result.reason or note,
                                   exit_code=result.exit_code or EXIT_BAG_INCOMPLETE)
    try:
        checked = check_bag(bag, {resolve(namespace, t): first_step(t) for t in topics}, result.segments)
    except ValueError as exc:
        checked = None
        note = f"bag unreadable: {exc}"
    else:
        note = checked.describe()
    bag_steps = checked.complete if checked is not None else -1
    result = dataclasses.replace(result, bag_note=note, bag_steps=bag_steps)
    if result.ok and (checked is None or not checked.ok):
        result = dataclasses.replace(result, ok=False, reason=note, exit_code=EXIT_BAG_INCOMPLETE)
    return result


def run_nodes(cfg):
    """Every node of the run, in start order: the recorder first (it must hear step 0), the
    participants, the clock last."""
    return [RECORDER, *cfg.participants, CLOCK]


def parse_only(text, cfg):
    """The nodes ``--only NODE[,NODE]`` names, checked against the run (ScenarioError naming
    the fix): known nodes of this run; the clock and the recorder together or neither (the
    host with the clock checks the bag the recorder writes)."""
    names = [n.strip() for n in str(text).split(",") if n.strip()]
    nodes = run_nodes(cfg)
    if not names:
        raise scn.ScenarioError(f"--only: name at least one node; this run's nodes: {','.join(nodes)}")
    for name in names:
        if name not in nodes:
            where = ("not in this run (lockstep_clock.participants)" if name in PARTICIPANTS else "an unknown node")
            raise scn.ScenarioError(f"--only: {name!r} is {where}; this run's nodes: {','.join(nodes)}")
    if (CLOCK in names) != (RECORDER in names):
        raise scn.ScenarioError(f"--only: {CLOCK} and {RECORDER} run on the same host (the clock's host checks the "
                                f"bag the recorder writes): name both or neither")
    return tuple(n for n in nodes if n in names)


SUPERVISION_PARAMS = ("result_path", "heartbeat_path")
"""The clock's parameters that only the launcher's supervision reads (its result and heartbeat
files): the launcher adds them to :func:`node_launches`; a launch file has no use for them."""


def node_launches(scenario, bag, namespace, params_file, checked=None, only=None):
    """The run's nodes as :class:`~hdd_sim_ros.launch_plan.NodeLaunch` (start order; ``only``: a
    subset, :func:`parse_only`): the scenario as parameters file, the recorder's topics, bag and
    acknowledgement stride, the clock's observer, ``/clock`` remapped into ``namespace``."""
    from hdd_sim_ros.launch_plan import NodeLaunch, clock_remap
    cfg, components = checked or check(scenario)
    rec = _recorder_params(scenario, components, cfg)
    own = {RECORDER: (("bag_path", str(bag)), ("expect_topics", expected_topics(components)),
                      ("step_topics", rec["step_topics"]), ("ack_every_steps", rec["ack_every_steps"])),
           CLOCK: (("observers", [RECORDER]), ("recorder", RECORDER))}
    return [NodeLaunch(name, str(params_file), namespace, own.get(name, ()), (clock_remap(namespace),),
                       ends_run=name == CLOCK)
            for name in run_nodes(cfg) if only is None or name in only]


def write_launch_files(scenario, run_dir, namespace, checked=None, only=None):
    """Write ``run_dir/params.yaml`` (the scenario, namespace-agnostic keys) and return the
    nodes that record into ``run_dir/bag`` (``hdd-sim run --print-launch``, launch/)."""
    params_file = Path(run_dir).resolve() / "params.yaml"
    scn.to_params_file(scenario, params_file)
    return node_launches(scenario, params_file.parent / "bag", namespace, params_file, checked, only)


@dataclasses.dataclass(frozen=True)
class ProcessPlan:
    """What :func:`run_processes` starts: argv per node (start order), their environment, and
    the launch folder with the clock's result and heartbeat files."""

    commands: dict
    env: dict
    work: Path
    result_path: Path
    heartbeat: Path
    step_topics: list


def process_plan(scenario, bag, namespace, checked=None, only=None, domain_id=None):
    """The processes of a run (writes the launch folder's params.yaml); ``domain_id``: the ROS
    domain (default: ``ROS_DOMAIN_ID`` if set, else one of the launcher's pid)."""
    from hdd_sim_ros.launch_plan import argv
    cfg, components = checked or check(scenario)
    bag = Path(bag)
    work = bag.parent / f".{bag.name}.launch"
    work.mkdir(parents=True, exist_ok=True)
    params_file = work / "params.yaml"
    scn.to_params_file(scenario, params_file)
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(domain_id) if domain_id is not None else run_domain_id()
    env["PYTHONUNBUFFERED"] = "1"
    env[FAILURE_ENV] = str(work)
    env[LAUNCHER_ENV] = str(os.getpid())
    result_path, heartbeat = work / "clock_result.yaml", work / "clock_heartbeat"
    supervision = dict(zip(SUPERVISION_PARAMS, (str(result_path), str(heartbeat))))
    commands = {}
    for node in node_launches(scenario, bag, namespace, params_file, (cfg, components), only):
        if node.name == CLOCK:
            node = dataclasses.replace(node, parameters=node.parameters + tuple(supervision.items()))
        commands[node.name] = argv(node)
    return ProcessPlan(commands, env, work, result_path, heartbeat,
                       _recorder_params(scenario, components, cfg)["step_topics"])


@dataclasses.dataclass(frozen=True)
class PartResult:
    """The outcome of a host that runs part of a run without the clock (``--only``): its nodes
    ran until the clock's stop (ok) or one failed (named); the clock's host reports the run."""

    ok: bool
    reason: str
    exit_code: int
    nodes: tuple
    wall_time_s: float


def run_processes(scenario, bag, namespace, stop_grace_s=3.0, checked=None, signals=None, only=None,
                  domain_id=None):
    """Every node in its own OS process; returns when the clock finishes or the run is stopped.

    ``only`` (:func:`parse_only`): start just these nodes here, the others are started on
    other hosts (same namespace, domain and scenario). With the clock among them the result is
    the run's, as without ``only``; without it a :class:`PartResult`."""
    plan = process_plan(scenario, bag, namespace, checked, only, domain_id)
    signals = signals if signals is not None else StopSignals()
    procs = {}
    wall0 = time.monotonic()
    failure = ""
    signals.immediate = False   # from here on a signal is a clean stop (_watch sees it at once)
    try:
        for name, command in plan.commands.items():
            procs[name] = subprocess.Popen(command, env=plan.env, stdin=subprocess.DEVNULL, start_new_session=True)
        if CLOCK in procs:
            failure = _watch(procs, plan.heartbeat, signals, plan.work)
        else:
            failure = _watch_part(procs, signals, plan.work)
    finally:
        _stop_all(procs, stop_grace_s, signals, plan.result_path)
        signals.immediate = True
    wall = time.monotonic() - wall0
    if CLOCK not in procs:
        reason = failure or (signals.reason("?") if signals.first is not None else "")
        code = (signals.exit_code() if signals.first is not None else EXIT_NODE_FAILED) if reason else 0
        return PartResult(not reason, reason, code, tuple(procs), wall)
    return verify_bag(_result(procs, failure, signals, plan.result_path, bag, namespace, wall), bag, namespace,
                      plan.step_topics)


def _result(procs, failure, signals, result_path, bag, namespace, wall):
    """The run's ClockResult from the clock's result file (or the bag, when the clock died)."""
    status = _read_status(result_path) if result_path.exists() else None
    if status is not None:
        result = ClockResult(bool(status["ok"]), int(status["steps"]), int(status["t_ns"]), wall,
                             status.get("reason", ""), int(status.get("exit_code", 0)),
                             int(status.get("recorded_step", -1)),
                             tuple(tuple(s) for s in status.get("segments", ())))
    else:
        segments = _segments_from_bag(bag, namespace)
        steps = sum(n for _, n in segments)
        t_ns = sum(dt * n for dt, n in segments)
        result = ClockResult(False, steps, t_ns, wall, f"lockstep_clock left no result ({_exit_text(procs.get(CLOCK))}); "
                             f"steps counted from the bag's /clock", EXIT_NODE_FAILED, -1, segments)
    if signals.first is not None and not failure.startswith("node "):
        return dataclasses.replace(result, ok=False, reason=signals.reason(result.steps), exit_code=signals.exit_code())
    if failure:
        culprit = failure.split()[1]
        if status is not None and not result.ok and " failed: " in failure and culprit in result.reason:
            return dataclasses.replace(result, wall_time_s=wall)   # the clock's account names it already
        detail = f" (clock: {result.reason})" if result.reason and status is not None else ""
        return dataclasses.replace(result, ok=False, reason=failure + detail, exit_code=EXIT_NODE_FAILED)
    return dataclasses.replace(result, wall_time_s=wall)


def _segments_from_bag(bag, namespace):
    """The steps the bag's /clock shows, as clock segments (a clock that died left no result)."""
    from hdd_sim_ros.bag.reader import open_bag
    from hdd_sim_ros.lockstep.bus import resolve
    topic = resolve(namespace, "clock")
    try:
        with open_bag(bag) as b:
            times = sorted({t for _, t in b.timestamps([topic] if topic in b.topics else [])})
    except ValueError:
        return ()
    from hdd_sim_ros.lockstep.clock import add_step
    segments = []
    for before, after in zip(times, times[1:]):
        add_step(segments, after - before)
    return tuple(tuple(s) for s in segments)


def _exit_text(proc):
    if proc is None or proc.returncode is None:
        return "still running"
    if proc.returncode < 0:
        return f"killed by {signal.Signals(-proc.returncode).name}"
    return f"exit code {proc.returncode}"


def _failure_text(work, name):
    path = Path(work) / f"{name}.failure" if work else None
    if path is None or not path.exists():
        return ""
    return path.read_text(errors="replace").strip()


def _process_state(pid):
    """'T' for a stopped process (SIGSTOP), other /proc states, '' when unknown."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return ""


CLOCK_WRAP_UP_S = 10.0  # a participant that exits 0 gives the clock this long to finish first


def _watch(procs, heartbeat=None, signals=None, work=None):
    """Wait for the clock; returns "" when it finished, else why the run must stop.

    A node that exits with code 0 was told to stop by the clock (end of run, or the clock's
    own failure): the clock then has the reason, so it gets :data:`CLOCK_WRAP_UP_S` to finish
    before the early exit counts as the failure. A node that fails is named with its own
    failure text when it left one.
    """
    stopped_at = {}
    frozen_since = {}
    started = time.monotonic()
    while True:
        if signals is not None and signals.first is not None:
            return signals.reason("?")
        clock = procs[CLOCK]
        finished = work is not None and (Path(work) / "clock_result.yaml").exists()
        if clock.poll() is not None:
            if not heartbeat or finished:
                return ""
            return f"node {CLOCK} exited unexpectedly ({_exit_text(clock)}); run stopped"
        now = time.monotonic()
        for name, proc in procs.items():
            if name == CLOCK or proc.poll() is None:
                continue
            if proc.returncode == 0 and now - stopped_at.setdefault(name, now) < CLOCK_WRAP_UP_S:
                continue
            text = _failure_text(work, name)
            if text:
                return f"node {name} failed: {text} ({_exit_text(proc)}); run stopped"
            return f"node {name} exited unexpectedly ({_exit_text(proc)}); run stopped"
        stalled = _stalled(procs, frozen_since, now)
        if stalled:
            return stalled
        if heartbeat and not finished:   # a finished clock tearing down no longer beats
            stale = _stale_heartbeat(heartbeat, started)
            if stale:
                return f"node {CLOCK} stalled: {stale}; run stopped"
        time.sleep(0.05)


def _watch_part(procs, signals=None, work=None):
    """Wait for a host's nodes without the clock (``--only``): "" once every one has exited 0
    (the clock told them to stop), else why the run must stop here."""
    frozen_since = {}
    while True:
        if signals is not None and signals.first is not None:
            return signals.reason("?")
        for name, proc in procs.items():
            if proc.poll() is not None and proc.returncode != 0:
                text = _failure_text(work, name)
                return f"node {name} {'failed: ' + text if text else 'exited unexpectedly'} ({_exit_text(proc)})"
        if all(proc.poll() is not None for proc in procs.values()):
            return ""
        stalled = _stalled(procs, frozen_since, time.monotonic())
        if stalled:
            return stalled
        time.sleep(0.05)


def _stalled(procs, frozen_since, now):
    """Why a node is stalled (stopped, SIGSTOP, for more than :data:`STOPPED_GRACE_S`), or ""."""
    for name, proc in procs.items():
        if getattr(proc, "pid", None) is None or _process_state(proc.pid) != "T":
            frozen_since.pop(name, None)
        elif now - frozen_since.setdefault(name, now) > STOPPED_GRACE_S:
            return f"node {name} stalled: process stopped (SIGSTOP) for {now - frozen_since[name]:.1f} s; run stopped"
    return ""


def _stale_heartbeat(path, started):
    """Why the clock's heartbeat is overdue, or ""."""
    try:
        age = time.time() - os.stat(path).st_mtime
    except OSError:
        waited = time.monotonic() - started
        return f"no heartbeat {waited:.0f} s after start" if waited > CLOCK_FIRST_BEAT_S else ""
    return f"no heartbeat for {age:.1f} s" if age > CLOCK_WATCHDOG_S else ""


def _signal(proc, sig):
    if proc.poll() is None:
        try:
            os.kill(proc.pid, sig)
        except ProcessLookupError:
            pass


def _wait_until(condition, timeout_s, signals, forced_after):
    """Poll ``condition`` for up to ``timeout_s``; False early once ``signals`` holds more
    than ``forced_after`` signals (the user insists)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return True
        if signals is not None and len(signals.received) > forced_after:
            return False
        time.sleep(0.05)
    return condition()


def _stop_all(procs, grace_s, signals=None, result_path=None):
    """Stop every node (module docstring, point 3) and reap it; never leaves one running."""
    def alive(names):
        return [n for n in names if n in procs and procs[n].poll() is None]

    def soft(names):
        for name in alive(names):
            _signal(procs[name], signal.SIGINT)
            _signal(procs[name], signal.SIGCONT)   # a stopped (SIGSTOP) node must wake to see it

    for proc in procs.values():
        _signal(proc, signal.SIGCONT)
    others = [n for n in procs if n not in (CLOCK, RECORDER)]
    forced_at = len(signals.received) if signals is not None else 0
    forced_at = max(forced_at, 1)   # a first signal is the clean stop; a second one forces
    if CLOCK in procs:
        soft([CLOCK])
        finished = (lambda: procs[CLOCK].poll() is not None or (result_path is not None and result_path.exists()))
        _wait_until(finished, CLOCK_STOP_S, signals, forced_at)
    # participants exit on the clock's stop by themselves; then everyone is asked
    _wait_until(lambda: not alive(others), 1.0, signals, forced_at)
    soft([*others, CLOCK] + ([RECORDER] if RECORDER in procs else []))
    nodes = [n for n in procs if n != RECORDER]
    _wait_until(lambda: not alive(nodes), grace_s, signals, forced_at)
    for name in alive(nodes):
        _signal(procs[name], signal.SIGKILL)
    if RECORDER in procs:   # last: it closes the bag (a second signal does not rush it, a third does)
        if not _wait_until(lambda: not alive([RECORDER]), grace_s, signals, forced_at + 1):
            _signal(procs[RECORDER], signal.SIGKILL)
    for proc in procs.values():
        proc.wait()


def _read_status(path):
    import yaml
    return yaml.safe_load(Path(path).read_text())
