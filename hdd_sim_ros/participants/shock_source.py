"""Shock generator participant: the base acceleration a(t_{n+1}) for every step.

Shapes by name (:data:`SHAPES`): ``half_sine`` and ``haversine`` (amplitude in G, pulse width
and start delay in ms; a negative amplitude is a negative shock), ``tabulated`` (a CSV of
time in s and acceleration in m/s^2 or G), and ``live``: samples of a lab accelerometer
arriving as ``sensor_msgs/Imu`` on the topic the scenario names (``live_topic``, relative
to the run's namespace unless it starts with ``/``).

Live samples (``linear_acceleration`` along ``live_axis``, times from ``header.stamp``) are
checked before use by :class:`~hdd_sim_ros.participants.live_input.LiveInput` (one
publisher, valid stamps, finite values within ``max_abs_g``, stamps increasing and
not far ahead, no gap wider than ``live_max_gap_s`` unless ``live_allow_gaps``); every
rejection is reported on ``shock/diagnostics`` (diagnostic_msgs/DiagnosticArray) and no
rejected sample is used. The first accepted sample is simulation time 0; a step at time t
waits until a sample at or after t has arrived and uses the linear interpolation between
the two bracketing samples (core/shock/live.py, LiveSampleBuffer). With no usable sample
for ``live_timeout_s`` the run stops, naming the input.
"""
from geometry_msgs.msg import AccelStamped

from hdd_sim_ros.core import shock
from hdd_sim_ros.lockstep.participant import Result
from hdd_sim_ros.participants.live_input import LiveInput, check_step_timeout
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
    Field("live_topic", "str", "accelerometer/imu", doc="relative names are under the run's namespace"),
    Field("live_axis", "str", "z", choices=("x", "y", "z")),
    Field("max_abs_g", "float", 5000.0, minimum=0.0, exclusive_minimum=True,
          doc="largest plausible |acceleration| of a tabulated or live input; beyond it the file is "
              "refused or the sample rejected (sensor overload or unit mix-up)"),
    Field("live_timeout_s", "float", 2.0, minimum=0.0, exclusive_minimum=True,
          doc="no usable sample for this long while a step waits stops the run"),
    Field("live_max_ahead_s", "float", 1.0, minimum=0.0, exclusive_minimum=True,
          doc="a stamp further ahead of the previous one (plus the wall time between them) is rejected"),
    Field("live_max_gap_s", "float", 0.0, minimum=0.0,
          doc="widest interval between samples that is not a gap; 0 = 1.5 x the stream's typical interval"),
    Field("live_allow_gaps", "bool", False, doc="interpolate over gaps (reported) instead of stopping the run"),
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
        return shock.load_profile_csv(cfg["csv_path"], accel_unit=cfg["accel_unit"], start_s=start_s,
                                      max_abs_m_s2=g_to_m_s2(cfg["max_abs_g"]))
    return None


class ShockParticipant:
    """Publishes ``lockstep/data/shock_generator`` = [a_m_s2] each iteration, AccelStamped on commit."""

    name = "shock_generator"
    inputs = {}
    fields = ("base_accel_z_m_s2",)

    def __init__(self, params):
        self.cfg = SCHEMA.parse(params)
        self.pulse = make_pulse(self.cfg)
        self.live = LiveInput(self.cfg, self.name) if self.pulse is None else None
        self.poll_s = self.live.poll_s if self.live is not None else 0.0
        self._trial = 0.0
        self._committed = 0.0

    def attach(self, bus, retry):
        """Subscribe to the live accelerometer topic (live shape only)."""
        if self.live is not None:
            self.live.attach(bus, retry)

    def poll(self):
        """Called every ``poll_s`` by the node (live shape): the live topic's publishers."""
        self.live.poll()

    def check_clock(self, clock_cfg):
        """Scenario rule between this section and the clock's (launcher.check)."""
        if self.live is not None:
            check_step_timeout(self.cfg["live_timeout_s"], clock_cfg.step_timeout_s)

    def compute(self, tick, inputs):
        t_s = ns_to_s(tick.t_ns)
        if self.live is None:
            value = float(self.pulse.acceleration_m_s2(t_s))
        else:
            value = self.live.acceleration_at(t_s, tick.t_ns)
            if value is None:
                return None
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
