"""Launcher: run a scenario as separate processes or composed in one process.

``processes``: every node is its own OS process (what ``ros2 launch`` would do), talking over
DDS in the run's own namespace; the launcher watches them and stops the run cleanly, naming
the culprit, if one dies. ``single``: the same components share one in-process bus.

Either way the bag folder holds the recorded bag (split MCAP files + metadata.yaml) and
``scenario.yaml``, the resolved scenario that produced it.
"""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from hdd_sim_ros import scenario as scn
from hdd_sim_ros.participants import PARTICIPANTS, output_types
from hdd_sim_ros.lockstep.clock import ClockResult, LockstepClock, clock_config

RECORDER = "bag_recorder"
CLOCK = "lockstep_clock"


def check(scenario):
    """Validate every section the run uses before anything starts (fail fast, named).

    Returns ``(clock config, {participant name: component})``: the components are built
    (models loaded) once here and reused by the single layout.
    """
    cfg, _ = clock_config(scn.section(scenario, CLOCK))
    unknown = [n for n in cfg.participants if n not in PARTICIPANTS]
    if unknown:
        raise scn.ScenarioError(f"lockstep_clock.participants: unknown node {unknown[0]!r}; "
                                f"valid: {', '.join(PARTICIPANTS)}")
    components = {name: PARTICIPANTS[name](scn.section(scenario, name)) for name in cfg.participants}
    from hdd_sim_ros.recorder import SCHEMA
    SCHEMA.parse(scn.section(scenario, RECORDER))
    return cfg, components


def expected_topics(components):
    """Relative names of the topics the run will publish (the recorder waits for all of them)."""
    from hdd_sim_ros.lockstep.protocol import DATA_PREFIX, REPORT_TOPIC, TICK_TOPIC
    topics = {TICK_TOPIC, REPORT_TOPIC, "clock"}
    for name, component in components.items():
        topics.add(DATA_PREFIX + name)
        topics.update(topic for topic, _ in output_types(component))
    return sorted(topics)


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


def run_single(scenario, bag, namespace="", checked=None):
    """All participants, the clock and the recorder in this process on a LocalBus.

    ``checked``: the result of :func:`check` when the caller already validated the scenario.
    """
    from hdd_sim_ros.lockstep.bus import LocalBus
    from hdd_sim_ros.lockstep.participant import ParticipantRuntime
    from hdd_sim_ros.recorder import SCHEMA, Recorder

    cfg, components = checked or check(scenario)
    bus = LocalBus(namespace)
    recorder = Recorder(bag, SCHEMA.parse(scn.section(scenario, RECORDER)))
    bus.taps.append(recorder.record)
    clock = LockstepClock(bus, cfg)
    try:
        runtimes = [ParticipantRuntime(component, bus) for component in components.values()]
        for runtime in runtimes:
            runtime.announce_ready()
        result = clock.run()
    finally:
        recorder.close()
    return result


def node_command(name, params_file, namespace, extra=()):
    """argv that starts node ``name`` as its own process."""
    ns = namespace or "/"
    clock_topic = f"{namespace.rstrip('/')}/clock" if namespace else "/clock"
    return [sys.executable, "-m", f"hdd_sim_ros.nodes.{name}", "--ros-args", "--params-file", str(params_file),
            "-r", f"__ns:={ns}", "-r", f"/clock:={clock_topic}", *extra]


def run_processes(scenario, bag, namespace, stop_grace_s=2.0, checked=None):
    """Every node in its own OS process; returns when the clock finishes or a node dies."""
    cfg, components = checked or check(scenario)
    bag = Path(bag)
    work = bag.parent / f".{bag.name}.launch"
    work.mkdir(parents=True, exist_ok=True)
    params_file = work / "params.yaml"
    scn.to_params_file(scenario, params_file)
    env = dict(os.environ)
    env.setdefault("ROS_DOMAIN_ID", str(os.getpid() % 200 + 10))
    env["PYTHONUNBUFFERED"] = "1"
    names = [RECORDER, *cfg.participants, CLOCK]
    procs = {}
    wall0 = time.monotonic()
    try:
        for name in names:
            extra = ()
            if name == RECORDER:
                expect = ",".join(expected_topics(components))
                extra = ("-p", f"bag_path:={bag}", "-p", f"expect_topics:=[{expect}]")
            elif name == CLOCK:
                extra = ("-p", f"observers:=[{RECORDER}]", "-p", f"result_path:={work / 'clock_result.yaml'}")
            procs[name] = subprocess.Popen(node_command(name, params_file, namespace, extra), env=env,
                                           stdin=subprocess.DEVNULL, start_new_session=True)
        failure = _watch(procs)
    finally:
        _stop_all(procs, stop_grace_s)
    wall = time.monotonic() - wall0
    status = _read_status(work / "clock_result.yaml") if (work / "clock_result.yaml").exists() else None
    code = procs[CLOCK].returncode
    if failure:
        return ClockResult(False, status["steps"] if status else 0, status["t_ns"] if status else 0, wall, failure, 6)
    if status is None:
        return ClockResult(False, 0, 0, wall, f"lockstep_clock exited with code {code} and no result", 6)
    return ClockResult(code == 0, status["steps"], status["t_ns"], wall, status.get("reason", ""), code)


CLOCK_WRAP_UP_S = 10.0  # the clock waits 1 s for stop answers, then flushes each publisher (<= 0.5 s)


def _watch(procs):
    """Wait for the clock; a node that exits before it is a failure named here.

    A node that exits with code 0 was told to stop by the clock (end of run, or the clock's
    own failure): the clock then has the reason, so it gets :data:`CLOCK_WRAP_UP_S` to finish
    before the early exit counts as the failure.
    """
    stopped_at = {}
    while True:
        if procs[CLOCK].poll() is not None:
            return ""
        now = time.monotonic()
        for name, proc in procs.items():
            if name == CLOCK or proc.poll() is None:
                continue
            if proc.returncode == 0 and now - stopped_at.setdefault(name, now) < CLOCK_WRAP_UP_S:
                continue
            return f"node {name} exited unexpectedly (exit code {proc.returncode}); run stopped"
        time.sleep(0.05)


def _stop_all(procs, grace_s):
    """Let nodes finish on their own briefly, then SIGINT, then SIGKILL; recorder last."""
    deadline = time.monotonic() + 1.0
    while time.monotonic() < deadline and any(p.poll() is None for n, p in procs.items() if n != RECORDER):
        time.sleep(0.05)
    order = [n for n in procs if n != RECORDER] + [RECORDER] if RECORDER in procs else list(procs)
    for name in order:
        proc = procs[name]
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
    deadline = time.monotonic() + grace_s
    for name in order:
        proc = procs[name]
        try:
            proc.wait(timeout=max(0.1, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def _read_status(path):
    import yaml
    return yaml.safe_load(Path(path).read_text())
