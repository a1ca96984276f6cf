"""Lockstep protocol: what travels between the clock and the participants.

Every message is a standard ROS 2 type, so lab tools can read the handshake with nothing
but the common interfaces:

``lockstep/tick`` (std_msgs/Int64MultiArray), clock -> participants
    ``data = [step, iteration, t_ns, dt_ns, command, first_iteration]``: compute step
    ``step`` (the state at time ``t_ns``, reached from ``t_ns - dt_ns``), iteration
    ``iteration`` of that step; ``first_iteration`` is where this attempt at the step began
    (0, or later after a cut: :attr:`Tick.starts_attempt`).
    ``command`` is :data:`CMD_STEP` or :data:`CMD_STOP`; a stop's ``step`` is the one after
    the last finished step, so a step that was still iterating is never committed.
``lockstep/data/<participant>`` (std_msgs/Float64MultiArray), participant -> peers and clock
    ``data = [step, iteration, t_ns, status, dt_max_ns, *values]``; ``layout.dim[0].label``
    lists the field names. This is both the participant's result for the iteration and its
    report to the clock: ``status`` 0 = final, 1 = again (iterate the step once more), 2 =
    stop (final, and end the run after this step), 3 = cut (the step cannot be taken at this
    dt: the clock retries it with half the step, iterations numbered on, ``first_iteration``
    of the tick marking the retry's start);
    ``dt_max_ns`` is the largest next step the participant accepts (0 = any).
``lockstep/report`` (diagnostic_msgs/DiagnosticStatus), participants -> clock
    the out-of-step reports: ``name`` = participant, ``level`` OK/ERROR, ``message`` =
    human text (the error), ``values`` = step, iteration, t_ns, status (``ready``,
    ``error``, ``stopped``, ``recorded``) and ``dt_max_ns``.
    ``recorded`` comes from the recorder: ``step`` is the last step whose messages on every
    per-step topic are written to the bag (:mod:`hdd_sim_ros.bag.completeness`). The clock
    runs at most ``record_window_steps`` steps ahead of it and calls a run finished only
    once it covers the last step.

A tick for step s+1 (or a stop) tells every participant that step s is final: that is when
it commits its state and publishes its user-facing outputs (JointState, WrenchStamped,
AccelStamped), stamped with simulation time.
"""
from dataclasses import dataclass
from functools import lru_cache

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from std_msgs.msg import Float64MultiArray, Int64MultiArray, MultiArrayDimension, MultiArrayLayout

from hdd_sim_ros.units import NS_PER_S

TICK_TOPIC = "lockstep/tick"
REPORT_TOPIC = "lockstep/report"
DATA_PREFIX = "lockstep/data/"

CMD_STEP = 0
CMD_STOP = 1

HISTORY_DEPTH = 1000
"""Messages per topic kept for a late or slow reader (publishers and subscribers of the run,
the recorder's included): with KEEP_LAST a reader more than this many messages behind loses
the oldest ones, so the clock never runs further ahead of the recorder than that allows."""

READY, FINAL, AGAIN, ERROR, STOPPED, RECORDED = "ready", "final", "again", "error", "stopped", "recorded"
STOP, CUT = "stop", "cut"
_DATA_STATUS = (FINAL, AGAIN, STOP, CUT)
"""Data status codes 0..3: final; again (iterate once more); stop (final, and the run ends
after this step: e.g. the interface failed); cut (this step cannot be taken at this dt: the
clock retries it with a smaller one)."""
_LEVEL = {READY: DiagnosticStatus.OK, FINAL: DiagnosticStatus.OK, AGAIN: DiagnosticStatus.WARN,
          STOP: DiagnosticStatus.OK, CUT: DiagnosticStatus.WARN,
          ERROR: DiagnosticStatus.ERROR, STOPPED: DiagnosticStatus.OK, RECORDED: DiagnosticStatus.OK}


@dataclass(frozen=True)
class Tick:
    """One clock announcement (see module docstring). Times in integer ns."""

    step: int
    iteration: int
    t_ns: int
    dt_ns: int
    command: int = CMD_STEP
    first_iteration: int = 0

    @property
    def starts_attempt(self) -> bool:
        """True on the first iteration of an attempt at the step: iteration 0, or the first
        after the clock cut dt and retries the step (feedback inputs are empty then, and a
        participant starts its step afresh from the committed state)."""
        return self.iteration == self.first_iteration


@dataclass(frozen=True)
class Report:
    """A participant's answer to a tick."""

    name: str
    step: int
    iteration: int
    t_ns: int
    status: str
    dt_max_ns: int = 0
    message: str = ""


def encode_tick(tick):
    msg = Int64MultiArray()
    msg.data = [tick.step, tick.iteration, tick.t_ns, tick.dt_ns, tick.command, tick.first_iteration]
    return msg


_last_tick = [None, None]  # (message, Tick): every in-process participant decodes the same object


def decode_tick(msg):
    if msg is _last_tick[0]:
        return _last_tick[1]
    data = [int(x) for x in msg.data]
    tick = Tick(*data[:5], data[5] if len(data) > 5 else 0)
    _last_tick[:] = [msg, tick]
    return tick


def encode_report(report):
    msg = DiagnosticStatus()
    msg.name = report.name
    msg.level = _LEVEL[report.status]
    msg.message = report.message
    msg.values = [KeyValue(key="step", value=str(report.step)),
                  KeyValue(key="iteration", value=str(report.iteration)),
                  KeyValue(key="t_ns", value=str(report.t_ns)),
                  KeyValue(key="status", value=report.status),
                  KeyValue(key="dt_max_ns", value=str(report.dt_max_ns))]
    return msg


def decode_report(msg):
    values = {kv.key: kv.value for kv in msg.values}
    return Report(msg.name, int(values["step"]), int(values["iteration"]), int(values["t_ns"]), values["status"],
                  int(values["dt_max_ns"]), msg.message)


DATA_HEAD = "step,iteration,t_ns,status,dt_max_ns"


@lru_cache(maxsize=64)
def _data_layout(fields):
    """One shared (never mutated) layout per field list: building it per message is a third
    of the in-process step cost (bench/lockstep_overhead.py)."""
    size = 5 + len(fields)
    return MultiArrayLayout(dim=[MultiArrayDimension(label=",".join((DATA_HEAD, *fields)), size=size, stride=size)])


def encode_data(tick, fields, values, final=True, dt_max_ns=0, status=None):
    """Float64MultiArray ``[step, iteration, t_ns, status, dt_max_ns, *values]``, fields labelled;
    ``status`` (one of :data:`_DATA_STATUS`) overrides ``final``."""
    if len(values) != len(fields):
        raise ValueError(f"data has {len(values)} values for {len(fields)} fields {fields}")
    msg = Float64MultiArray()
    msg.layout = _data_layout(tuple(fields))
    code = _DATA_STATUS.index(status) if status is not None else (0 if final else 1)
    msg.data = [float(tick.step), float(tick.iteration), float(tick.t_ns), float(code), float(dt_max_ns),
                *map(float, values)]
    return msg


def decode_data(msg):
    """-> (step, iteration, values tuple)."""
    data = msg.data
    return int(data[0]), int(data[1]), tuple(data[5:])


def data_report(name, msg):
    """The :class:`Report` a data message carries (status final, again, stop or cut)."""
    data = msg.data
    return Report(name, int(data[0]), int(data[1]), int(data[2]), _DATA_STATUS[int(data[3])], int(data[4]))


def message_time_ns(msg):
    """Simulation time a lockstep or output message belongs to (the bag timestamp), in ns."""
    if hasattr(msg, "header"):
        return msg.header.stamp.sec * NS_PER_S + msg.header.stamp.nanosec
    if hasattr(msg, "clock"):
        return msg.clock.sec * NS_PER_S + msg.clock.nanosec
    if isinstance(msg, Int64MultiArray):
        return int(msg.data[2])
    if isinstance(msg, Float64MultiArray):
        return int(msg.data[2])
    if isinstance(msg, DiagnosticStatus):
        for kv in msg.values:
            if kv.key == "t_ns":
                return int(kv.value)
    return 0


def stamp(t_ns):
    """builtin_interfaces/Time for simulation time ``t_ns``."""
    return Time(sec=int(t_ns // NS_PER_S), nanosec=int(t_ns % NS_PER_S))
