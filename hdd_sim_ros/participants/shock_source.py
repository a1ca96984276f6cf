"""Shock generator participant: the base acceleration a(t_{n+1}) for every step.

Shapes by name (:data:`SHAPES`): ``half_sine`` and ``haversine`` (amplitude in G, pulse width
and start delay in ms; a negative amplitude is a negative shock), ``tabulated`` (a CSV of
time in s and acceleration in m/s^2 or G), and ``live``: samples of a lab accelerometer
arriving as ``sensor_msgs/Imu`` on the topic the scenario names.

Live samples (``linear_acceleration`` along ``live_axis``, times from ``header.stamp``) are
checked before use (finite, within ``live_max_abs_g``, timestamps strictly increasing);
rejected samples are reported on ``shock/diagnostics`` (diagnostic_msgs/DiagnosticArray) and
never used. The first accepted sample is simulation time 0; a step at time t waits until a
sample at or after t has arrived and uses the linear interpolation between the two
bracketing samples (core/shock.py, LiveSampleBuffer). With no new sample for
``live_timeout_s`` the run stops with an error naming this node.
"""
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import AccelStamped
from sensor_msgs.msg import Imu

from hdd_sim_ros.core import shock
from hdd_sim_ros.lockstep.participant import Result
from hdd_sim_ros.lockstep.protocol import stamp
from hdd_sim_ros.scenario import Field, Schema
from hdd_sim_ros.units import S_PER_MS, g_to_m_s2, ns_to_s

SHAPES = ("half_sine", "haversine", "tabulated", "live")

SCHEMA = Schema("shock_generator", (
    Field("shape", "str", "half_sine", choices=SHAPES),
    Field("amplitude_g", "float", 0.0, doc="peak acceleration in G, negative for a negative shock"),
    Field("pulse_width_ms", "float", 0.5, minimum=0.0, exclusive_minimum=True),
    Field("start_ms", "float", 0.0, minimum=0.0),
    Field("csv_path", "str", ""),
    Field("accel_unit", "str", "m/s^2", choices=shock.ACCEL_UNITS),
    Field("live_topic", "str", "/accelerometer/imu"),
    Field("live_axis", "str", "z", choices=("x", "y", "z")),
    Field("live_max_abs_g", "float", 5000.0, minimum=0.0, exclusive_minimum=True),
    Field("live_timeout_s", "float", 5.0, minimum=0.0, exclusive_minimum=True),
))


def make_pulse(cfg):
    """The pulse object for a checked ``shock_generator`` section (None for live input)."""
    start_s = cfg["start_ms"] * S_PER_MS
    if cfg["shape"] == "half_sine":
        return shock.HalfSine(g_to_m_s2(cfg["amplitude_g"]), cfg["pulse_width_ms"] * S_PER_MS, start_s)
    if cfg["shape"] == "haversine":
        return shock.Haversine(g_to_m_s2(cfg["amplitude_g"]), cfg["pulse_width_ms"] * S_PER_MS, start_s)
    if cfg["shape"] == "tabulated":
        if not cfg["csv_path"]:
            raise ValueError("shock_generator.csv_path: required when shape is 'tabulated'")
        return shock.load_profile_csv(cfg["csv_path"], accel_unit=cfg["accel_unit"], start_s=start_s)
    return None


class ShockParticipant:
    """Publishes ``lockstep/data/shock_generator`` = [a_m_s2] each iteration, AccelStamped on commit."""

    name = "shock_generator"
    inputs = {}
    fields = ("base_accel_z_m_s2",)

    def __init__(self, params):
        self.cfg = SCHEMA.parse(params)
        self.pulse = make_pulse(self.cfg)
        self.live = None
        if self.pulse is None:
            self.live = shock.LiveSampleBuffer(g_to_m_s2(self.cfg["live_max_abs_g"]))
        self._trial = 0.0
        self._committed = 0.0
        self._waiting_since = None
        self._bus = None

    def attach(self, bus, retry):
        """Subscribe to the live accelerometer topic (live shape only)."""
        self._bus = bus
        if self.live is not None:
            def on_imu(msg):
                t_s = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
                value = getattr(msg.linear_acceleration, self.cfg["live_axis"])
                reason = self.live.add(t_s, value)
                if reason is not None:
                    self._diagnose(reason)
                retry()
            bus.subscribe(self.cfg["live_topic"], Imu, on_imu, external=True)

    def _diagnose(self, reason):
        status = DiagnosticStatus(level=DiagnosticStatus.WARN, name=self.name,
                                  message=f"live sample rejected: {reason}")
        self._bus.publish("shock/diagnostics", DiagnosticArray(status=[status]))

    def compute(self, tick, inputs):
        t_s = ns_to_s(tick.t_ns)
        if self.live is None:
            value = float(self.pulse.acceleration_m_s2(t_s))
        else:
            value = self.live.acceleration_at(t_s)
            if value is None:
                now = time.monotonic()
                self._waiting_since = self._waiting_since or now
                if now - self._waiting_since > self.cfg["live_timeout_s"]:
                    raise TimeoutError(f"no live accelerometer sample on {self.cfg['live_topic']} "
                                       f"for {self.cfg['live_timeout_s']:g} s (needed t = {t_s:.6g} s)")
                return None
            self._waiting_since = None
        self._trial = value
        return Result((value,))

    def commit(self):
        self._committed = self._trial

    def outputs(self, t_ns):
        msg = AccelStamped()
        msg.header.stamp = stamp(t_ns)
        msg.header.frame_id = "base"
        msg.accel.linear.z = self._committed
        return [("shock/acceleration", msg)]
