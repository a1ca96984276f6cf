"""ParticipantRuntime: runs one component in lockstep over a bus.

A *component* (see :mod:`hdd_sim_ros.participants`) knows physics, not messaging. It declares

* ``name``: participant name (the node name),
* ``inputs``: ``{participant: feedback}``; ``feedback=False`` means the value of the same
  iteration is needed (feed-forward, e.g. the shock acceleration), ``feedback=True`` the value
  from the previous iteration of the same step (e.g. the ramp force; ``None`` at iteration 0),
* ``fields``: the names of the values it publishes each iteration on
  ``lockstep/data/<name>`` (which is also its report to the clock),
* ``compute(tick, inputs) -> Result | None`` (``None``: not ready yet, e.g. waiting for live
  samples), ``commit()`` (the last trial is final) and ``outputs(t_ns) -> [(topic, msg)]``
  (user-facing messages for the committed state).

The runtime buffers inputs by (step, iteration), computes as soon as a tick's inputs are all
there, publishes the data (with the final/again status), commits when the next step's tick (or stop) arrives,
and turns any exception into an error report that names the participant.
"""
import logging
from dataclasses import dataclass

from hdd_sim_ros.lockstep import protocol as proto

LOG = logging.getLogger(__name__)


@dataclass(frozen=True)
class Result:
    """What a component's ``compute`` returns for one iteration."""

    values: tuple
    final: bool = True
    dt_max_ns: int = 0
    stop: bool = False
    cut: bool = False

    @property
    def status(self):
        """The lockstep data status (protocol): cut, stop, final or again."""
        return proto.CUT if self.cut else proto.STOP if self.stop else proto.FINAL if self.final else proto.AGAIN


class ParticipantRuntime:
    """Lockstep adapter between a component and a bus."""

    def __init__(self, component, bus):
        self.component = component
        self.bus = bus
        self.name = component.name
        self.tick = None
        self.done_tick = None
        self.started = False
        self.finished = False
        self.failed = False
        self.failure = ""   # the error text of a failure ("Type: message")
        self._inputs = {}
        bus.subscribe(proto.TICK_TOPIC, proto.Int64MultiArray, self._on_tick)
        for data_name in component.inputs:
            bus.subscribe(proto.DATA_PREFIX + data_name, proto.Float64MultiArray,
                          lambda msg, name=data_name: self._on_data(name, msg))
        if hasattr(component, "attach"):
            component.attach(bus, self.retry)

    # --- messaging --------------------------------------------------------------------
    def announce_ready(self):
        """Tell the clock this participant is wired up (repeated until the first tick)."""
        if not self.started:
            self._report(proto.Report(self.name, -1, 0, 0, proto.READY))

    def _report(self, report):
        self.bus.publish(proto.REPORT_TOPIC, proto.encode_report(report))

    def _publish_outputs(self, t_ns):
        self._publish(self.component.outputs(t_ns))

    def _publish(self, outputs):
        for topic, msg in outputs:
            self.bus.publish(topic, msg)

    def _on_tick(self, msg):
        if self.finished:
            return
        tick = proto.decode_tick(msg)
        try:
            if not self.started:
                self.started = True
                prepare = getattr(self.component, "prepare", None)
                if prepare is not None:   # set up the initial state (e.g. the steady flight)
                    prepare()
                self._publish_outputs(tick.t_ns - tick.dt_ns if tick.command == proto.CMD_STEP else tick.t_ns)
            previous = self.tick
            outputs = ()
            # a stop names the step after the last finished one: a step still in progress is dropped
            if previous is not None and tick.step != previous.step:
                self.component.commit()
                outputs = self.component.outputs(previous.t_ns)
                self._inputs = {k: v for k, v in self._inputs.items() if k[1] > previous.step}
            if tick.command == proto.CMD_STOP:
                self._publish(outputs)
                self.finished = True
                self._report(proto.Report(self.name, tick.step, tick.iteration, tick.t_ns, proto.STOPPED))
                return
            self.tick = tick
            # the lockstep data first (the clock waits for it), then the committed step's
            # outputs (built before the compute, so they show the committed state)
            self.retry()
            self._publish(outputs)
        except Exception as exc:  # any failure inside physics becomes a clean, named stop
            self._fail(tick, exc)

    def _on_data(self, name, msg):
        step, iteration, values = proto.decode_data(msg)
        self._inputs[(name, step, iteration)] = values
        if self.tick is not None and step == self.tick.step:
            self.retry()

    def retry(self):
        """Compute the current tick if all its inputs are there and it is not done yet."""
        tick = self.tick
        if tick is None or self.finished or self.done_tick == tick:
            return
        inputs = {}
        for name, feedback in self.component.inputs.items():
            if feedback:
                if tick.starts_attempt:
                    inputs[name] = None
                    continue
                key = (name, tick.step, tick.iteration - 1)
            else:
                key = (name, tick.step, tick.iteration)
            if key not in self._inputs:
                return
            inputs[name] = self._inputs[key]
        try:
            result = self.component.compute(tick, inputs)
        except Exception as exc:
            self._fail(tick, exc)
            return
        if result is None:
            return
        self.done_tick = tick
        self.bus.publish(proto.DATA_PREFIX + self.name,
                         proto.encode_data(tick, self.component.fields, result.values, result.final, result.dt_max_ns,
                                           result.status))

    def _fail(self, tick, exc):
        LOG.debug("participant %s failed", self.name, exc_info=True)
        self.failed = True
        self.finished = True
        self.failure = f"step {tick.step}: {type(exc).__name__}: {exc}"
        self._report(proto.Report(self.name, tick.step, tick.iteration, tick.t_ns, proto.ERROR,
                                  message=f"{type(exc).__name__}: {exc}"))
