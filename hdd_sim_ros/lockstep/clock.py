"""LockstepClock: owns simulated time and advances only when every participant is final.

One step (DESIGN.md, dissertation Fig. 2.16):

1. announce ``(step, iteration=0, t_ns, dt_ns)`` on ``lockstep/tick``;
2. wait for every participant's result for that (step, iteration) (its data message,
   which carries final/again) or an error report;
3. any ``error`` -> stop the run naming the participant; any ``again`` -> announce the next
   iteration of the same step (fixed-point iteration, the two-pass contact solve), up to
   ``max_iterations``; all ``final`` -> the step is done: move on (its ``/clock`` goes out
   right after the next tick, while the participants compute);
4. the next ``dt`` is the configured one, or the smallest ``dt_max_ns`` any participant
   asked for (e.g. a tenth near contact, dissertation section 2.5): the clock alone decides.

Waiting is bounded: at start for ``start_timeout_s`` (then an error naming who is missing),
during a step for ``step_timeout_s`` (then an error naming who stalled); the first step,
which also runs the participants' start-up, for the longer of the two.

The recorder (``recorder``, when set) is part of the handshake: it acknowledges the last step
it has written on every per-step topic (status ``recorded``); the clock starts step n+1 only
while that acknowledgement is at most ``record_window_steps`` behind step n (so a slow
recorder never falls further behind than the topics' history keeps, and a stalled one stops
the run naming it), and calls a run finished only once the recorder has acknowledged its
last step. A stop request (service, signal) ends the run at once, dropping the step in
progress. ``heartbeat(step, t_ns)`` is called while the clock waits and steps, so a
supervisor can tell a stalled clock from a slow run.
"""
import sys
import time
from dataclasses import dataclass

from rosgraph_msgs.msg import Clock

from hdd_sim_ros.lockstep import protocol as proto
from hdd_sim_ros.units import NS_PER_S


@dataclass(frozen=True)
class ClockConfig:
    """Lockstep settings (see ``config/scenarios/*.yaml``, section ``lockstep_clock``)."""

    participants: tuple
    dt_ns: int
    duration_ns: int
    observers: tuple = ()
    max_iterations: int = 20
    start_timeout_s: float = 30.0
    step_timeout_s: float = 5.0
    real_time_factor: float = 0.0
    progress_interval_s: float = 2.0
    recorder: str = ""
    record_window_steps: int = 16
    min_dt_ns: int = 1

    @property
    def window_steps(self):
        """Steps the clock may run ahead of the recorder's acknowledgement: the configured
        window, capped so that a full window of steps at ``max_iterations`` fits in the
        topics' history (:data:`~hdd_sim_ros.lockstep.protocol.HISTORY_DEPTH`)."""
        return max(1, min(self.record_window_steps, proto.HISTORY_DEPTH // (self.max_iterations + 2) - 2))


@dataclass(frozen=True)
class ClockResult:
    """How a run ended: steps finished, simulated time reached (ns), wall time, why it stopped."""

    ok: bool
    steps: int
    t_ns: int
    wall_time_s: float
    reason: str = ""
    exit_code: int = 0
    recorded_step: int = -1
    """Last step the recorder acknowledged (-1: none, or no recorder)."""
    segments: tuple = ()
    """The steps' sizes, ``((dt_ns, count), ...)`` from t = 0 (bag.completeness.step_times_ns)."""
    bag_steps: int = -1
    """Last step the bag holds on every per-step topic (set by the launcher's check; -1: none)."""
    bag_note: str = ""
    """The launcher's bag check in one line."""

    @property
    def sim_time_s(self):
        return self.t_ns / NS_PER_S


class RunFailed(Exception):
    def __init__(self, reason, exit_code):
        super().__init__(reason)
        self.exit_code = exit_code


class StopRequested(Exception):
    """A stop was requested while the clock waited: the step in progress is dropped."""


EXIT_BAG_INCOMPLETE = 7
"""Exit code of a run whose bag lacks a step the clock finished."""

FAILED_RUN_ACK_WAIT_S = 2.0
"""After a failure the recorder may never complete the last step (a dead participant's
outputs never come): the clock waits at most this long for its acknowledgement."""


class LockstepClock:
    """The clock's logic over any bus; control flags are set by the node's services."""

    def __init__(self, bus, config, progress=None, heartbeat=None):
        self.bus = bus
        self.config = config
        self.progress = progress if progress is not None else _stderr_progress
        self.heartbeat = heartbeat if heartbeat is not None else _no_heartbeat
        self.recorded = -1
        self.segments = []
        self._recovering = False   # a halved step was taken: the next ones grow back (next_dt_ns)
        self.paused = False
        self.budget = None
        self.stop_requested = False
        self.stopped_by = None   # "stopped by NAME after step N" when a participant ended the run
        self._ready = set()
        self._reports = {}
        self._stopped = set()
        self.step = 0
        self.t_ns = 0
        self._clock_due = False   # a finished step whose /clock is not out yet
        bus.subscribe(proto.REPORT_TOPIC, proto.DiagnosticStatus, self._on_report)
        for name in config.participants:
            bus.subscribe(proto.DATA_PREFIX + name, proto.Float64MultiArray,
                          lambda msg, n=name: self._on_result(proto.data_report(n, msg)))

    def _on_result(self, report):
        self._reports[(report.name, report.step, report.iteration)] = report

    def _on_report(self, msg):
        report = proto.decode_report(msg)
        if report.status == proto.RECORDED:
            if report.name == self.config.recorder:
                self.recorded = max(self.recorded, report.step)
        elif report.status == proto.READY:
            self._ready.add(report.name)
        elif report.status == proto.STOPPED:
            self._stopped.add(report.name)
        else:
            self._reports[(report.name, report.step, report.iteration)] = report

    def _wait(self, done, timeout_s, interruptible=True):
        """Spin until ``done()`` (True) or ``timeout_s`` (False); a stop request raises
        :class:`StopRequested` unless not ``interruptible``."""
        deadline = time.monotonic() + timeout_s
        while not done():
            if interruptible and self.stop_requested:
                raise StopRequested()
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return False
            self.heartbeat(self.step, self.t_ns)
            self.bus.spin(min(remaining, 0.05))
        return True

    def _publish_clock(self):
        msg = Clock()
        msg.clock = proto.stamp(self.t_ns)
        self.bus.publish("clock", msg)

    def _announce(self, step, iteration, t_ns, dt_ns, command=proto.CMD_STEP, first_iteration=0):
        """Publish the /clock of the step just finished, then the tick.

        In that order: the tick makes the participants publish the finished step's outputs, so a
        clock killed between the two must not leave outputs newer than the bag's last /clock."""
        self._flush_clock()
        self.bus.publish(proto.TICK_TOPIC, proto.encode_tick(proto.Tick(step, iteration, t_ns, dt_ns, command, first_iteration)))

    def _flush_clock(self):
        if self._clock_due:
            self._clock_due = False
            self._publish_clock()

    def wait_ready(self):
        expected = set(self.config.participants) | set(self.config.observers)
        if not self._wait(lambda: expected <= self._ready, self.config.start_timeout_s):
            missing = ", ".join(sorted(expected - self._ready))
            raise RunFailed(f"start: no answer within {self.config.start_timeout_s:g} s from: {missing}", 3)

    def run(self):
        """Run the whole scenario; returns a :class:`ClockResult` (never raises on failure)."""
        wall0 = time.monotonic()
        ok, reason, code = True, "", 0
        try:
            self.wait_ready()
            self._publish_clock()
            self._loop(wall0)
            if self.stop_requested:   # between two steps
                raise StopRequested()
        except StopRequested:
            reason = self.stopped_by or f"stopped on request after step {self.step}"
        except RunFailed as failure:
            ok, reason, code = False, str(failure), failure.exit_code
        self._flush_clock()
        self._announce(self.step + 1, 0, self.t_ns, 0, proto.CMD_STOP)
        self._wait(lambda: set(self.config.participants) <= self._stopped | self._failed_names(), 1.0,
                   interruptible=False)
        recorder = self.config.recorder
        if recorder:
            healthy = ok and not reason
            wait_s = self.config.step_timeout_s if healthy else min(FAILED_RUN_ACK_WAIT_S, self.config.step_timeout_s)
            if recorder in reason:   # the recorder itself failed: nothing to wait for
                wait_s = 0.0
            done = self._wait(lambda: self.recorded >= self.step, wait_s, interruptible=False)
            if not done and ok:
                ok, code = False, EXIT_BAG_INCOMPLETE
                reason = (f"{recorder} acknowledged the bag up to step {self.recorded} of {self.step} "
                          f"within {wait_s:g} s: the bag may be incomplete" + (f" ({reason})" if reason else ""))
        return ClockResult(ok, self.step, self.t_ns, time.monotonic() - wall0, reason, code,
                           self.recorded, tuple(tuple(s) for s in self.segments))

    def _failed_names(self):
        return {name for (name, _, _), r in self._reports.items() if r.status == proto.ERROR}

    def _loop(self, wall0):
        cfg = self.config
        dt_ns = cfg.dt_ns
        last_progress = wall0
        origin = None   # (wall, sim time) after the first step: the ETA's rate leaves out start-up
        while self.t_ns < cfg.duration_ns and not self.stop_requested:
            if self.paused or self.budget == 0:
                self._flush_clock()
                self.heartbeat(self.step, self.t_ns)
                self.bus.spin(0.05)
                continue
            dt_ns = min(dt_ns, cfg.duration_ns - self.t_ns)
            dt_ns = self._advance(dt_ns)
            if self.budget:
                self.budget -= 1
            if self.config.real_time_factor > 0:   # live: a parameter set mid-run changes it
                self._flush_clock()
                lag = self.t_ns / NS_PER_S / self.config.real_time_factor - (time.monotonic() - wall0)
                if lag > 0:
                    self._wait(lambda: False, lag)   # paced: keep answering (and beating) meanwhile
            now = time.monotonic()
            if origin is None:
                origin = (now, self.t_ns)
            if now - last_progress >= self.config.progress_interval_s:
                last_progress = now
                done_ns = self.t_ns - origin[1]
                eta = (now - origin[0]) * (cfg.duration_ns - self.t_ns) / done_ns if done_ns > 0 \
                    else float("nan")
                self.progress(self.step, self.t_ns, cfg.duration_ns, now - wall0, eta)

    def _advance(self, dt_ns):
        """Run one step to convergence; returns the dt for the next step.

        An attempt that a participant cuts (status ``cut``: e.g. the film's solve failed) or
        that does not converge in ``max_iterations`` is retried from the committed state with
        half the step, iterations numbered on (the ticks' ``first_iteration`` marks the
        retry), down to ``min_dt_us``; below it the run stops naming who could not converge.
        The next step starts from the step size that converged (:func:`next_dt_ns`: it grows
        back by doubling after steps that needed no cut), so a stretch that needs small steps
        is not retried from the full dt at every step.
        A ``stop`` from any participant accepts the step and ends the run after it."""
        step = self.step + 1
        names = self.config.participants
        self._wait_for_recorder(step)
        first = 0
        halved = False
        while True:
            t_next = self.t_ns + dt_ns
            why = None
            for iteration in range(first, first + self.config.max_iterations):
                self._announce(step, iteration, t_next, dt_ns, first_iteration=first)
                keys = [(name, step, iteration) for name in names]

                def failed(keys=keys):   # an error ends the wait: the failed one's peers may wait on it
                    return [self._reports[k] for k in keys if k in self._reports
                            and self._reports[k].status == proto.ERROR]
                # the first step also runs every participant's start-up (``prepare``: the
                # steady flight, the drive model from its cache): it gets start_timeout_s if
                # that is longer
                limit = self.config.step_timeout_s
                if step == 1:
                    limit = max(limit, self.config.start_timeout_s)
                if not self._wait(lambda keys=keys: all(k in self._reports for k in keys) or failed(), limit):
                    stalled = ", ".join(k[0] for k in keys if k not in self._reports)
                    raise RunFailed(f"step {step} (t = {t_next / NS_PER_S:.9g} s): no report within "
                                    f"{limit:g} s from: {stalled}", 4)
                errors = failed()
                if errors:
                    text = "; ".join(f"{r.name}: {r.message}" for r in errors)
                    raise RunFailed(f"step {step} (t = {t_next / NS_PER_S:.9g} s): participant failed: {text}", 2)
                reports = [self._reports.pop(k) for k in keys]
                cut = [r.name for r in reports if r.status == proto.CUT]
                if cut:
                    why = f"cut by {', '.join(cut)}"
                    break
                stops = [r.name for r in reports if r.status == proto.STOP]
                if stops or all(r.status == proto.FINAL for r in reports):
                    self.step, self.t_ns = step, t_next
                    self._clock_due = True
                    add_step(self.segments, dt_ns)
                    if stops:
                        self.stopped_by = f"stopped by {', '.join(stops)} after step {step}"
                        self.stop_requested = True
                    requests = [r.dt_max_ns for r in reports if r.dt_max_ns > 0]
                    next_dt, self._recovering = next_dt_ns(self.config.dt_ns, dt_ns, halved, self._recovering,
                                                           requests)
                    return next_dt
            else:
                again = ", ".join(r.name for r in reports if r.status == proto.AGAIN)
                why = f"not converged after {self.config.max_iterations} iterations (still iterating: {again})"
            if dt_ns // 2 < self.config.min_dt_ns:
                raise RunFailed(f"step {step} (t = {self.t_ns / NS_PER_S:.9g} s + dt {dt_ns / 1e3:g} us): {why}, "
                                f"and dt is at its floor lockstep_clock.min_dt_us = {self.config.min_dt_ns / 1e3:g}; "
                                "raise max_iterations or lower min_dt_us", 5)
            dt_ns //= 2
            halved = True
            first = iteration + 1


    def _wait_for_recorder(self, step):
        """Step ``step`` may start once the recorder has acknowledged step - 1 - window."""
        recorder = self.config.recorder
        if not recorder:
            return
        behind = step - 1 - self.config.window_steps
        if self.recorded >= behind:
            return
        self._flush_clock()   # the recorder may be waiting for the last step's /clock
        if not self._wait(lambda: self.recorded >= behind, self.config.step_timeout_s):
            raise RunFailed(f"step {step}: no acknowledgement within {self.config.step_timeout_s:g} s from: "
                            f"{recorder} (bag written up to step {self.recorded}; the clock runs at most "
                            f"{self.config.window_steps} steps ahead of it)", 4)


def next_dt_ns(base_ns, taken_ns, halved, recovering, requests=()):
    """-> (size of the step after one of ``taken_ns``, still recovering).

    A step that had to be halved to converge starts a recovery: the next step is the size that
    converged, and each step of the recovery that converges without a cut doubles it, back to
    the base dt. Otherwise the next step is the base dt. Never above a participant's ``dt_max``
    request (the near-contact rule asks for its step and gets it back at once when it lifts)."""
    if halved:
        grown, recovering = taken_ns, True
    elif recovering:
        grown = 2 * taken_ns
        recovering = grown < base_ns
    else:
        grown = base_ns
    return min([base_ns, grown, *requests]), recovering


def add_step(segments, dt_ns):
    """Append one step of ``dt_ns`` to ``segments`` (a list of ``[dt_ns, count]``), in place."""
    if segments and segments[-1][0] == dt_ns:
        segments[-1][1] += 1
    else:
        segments.append([dt_ns, 1])


def _no_heartbeat(step, t_ns):
    pass


def _stderr_progress(step, t_ns, duration_ns, wall_s, eta_s):
    """One progress line; ``eta_s`` from the rate since the first step (nan: not known yet)."""
    frac = t_ns / duration_ns if duration_ns else 1.0
    eta = f"{eta_s:.1f} s" if eta_s == eta_s else "n/a (first step: start-up)"
    print(f"[lockstep_clock] step {step}  t = {t_ns / 1e6:.4f} ms of {duration_ns / 1e6:.4f} ms  "
          f"({100 * frac:.1f} %)  elapsed {wall_s:.1f} s  ETA {eta}", file=sys.stderr, flush=True)


def clock_schema():
    """Parameters of the ``lockstep_clock`` section."""
    from hdd_sim_ros.scenario import Field, Schema
    return Schema("lockstep_clock", (
        Field("participants", "list_str", doc="names of the nodes that advance in lockstep"),
        Field("dt_us", "float", 1.0, minimum=0.0, exclusive_minimum=True),
        Field("duration_ms", "float", minimum=0.0, exclusive_minimum=True, doc="simulated time in ms"),
        Field("max_iterations", "int", 20, minimum=1),
        Field("start_timeout_s", "float", 30.0, minimum=0.0, exclusive_minimum=True),
        Field("step_timeout_s", "float", 5.0, minimum=0.0, exclusive_minimum=True),
        Field("real_time_factor", "float", 0.0, minimum=0.0, doc="0 = as fast as possible", live=True),
        Field("progress_interval_s", "float", 2.0, minimum=0.0, exclusive_minimum=True, live=True,
              doc="seconds between progress lines"),
        Field("autostart", "bool", True, doc="false: wait for the lockstep/start service"),
        Field("advance_steps", "int", 1, minimum=1, doc="steps per lockstep/advance call"),
        Field("observers", "list_str", [], doc="nodes that must be ready before start (the recorder)"),
        Field("result_path", "str", "", doc="file the clock node writes its result to (launcher)"),
        Field("recorder", "str", "", doc="node whose bag acknowledgements the clock waits for (launcher)"),
        Field("record_window_steps", "int", 16, minimum=1,
              doc="steps the clock may run ahead of the recorder's acknowledgement"),
        Field("heartbeat_path", "str", "", doc="file the clock node touches while alive (launcher's watchdog)"),
        Field("min_dt_us", "float", 0.0, minimum=0.0,
              doc="floor of the step a cut or non-converged step is retried with (halving); 0 = dt_us / 1024"),
    ))


def clock_config(params):
    """(ClockConfig, checked parameters) from the ``lockstep_clock`` section."""
    from hdd_sim_ros.units import S_PER_MS, s_to_ns
    cfg = clock_schema().parse(params)
    observers = cfg["observers"]
    if not cfg["participants"]:
        from hdd_sim_ros.scenario import ScenarioError
        raise ScenarioError("lockstep_clock.participants: empty; list the nodes to run, e.g. [shock_generator]")
    return ClockConfig(tuple(cfg["participants"]), max(1, s_to_ns(cfg["dt_us"] * 1e-6)),
                       s_to_ns(cfg["duration_ms"] * S_PER_MS), tuple(observers), cfg["max_iterations"],
                       cfg["start_timeout_s"], cfg["step_timeout_s"], cfg["real_time_factor"],
                       cfg["progress_interval_s"], cfg["recorder"], cfg["record_window_steps"],
                       max(1, s_to_ns(cfg["min_dt_us"] * 1e-6)) if cfg["min_dt_us"] > 0
                       else max(1, s_to_ns(cfg["dt_us"] * 1e-6) // 1024)), cfg
