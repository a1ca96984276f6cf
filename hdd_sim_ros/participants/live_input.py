"""Live lab input for the shock generator: a ``sensor_msgs/Imu`` stream checked before use.

:class:`LiveInput` stands between the accelerometer topic and the shock participant. Every
sample is checked, and every rejection is reported on ``shock/diagnostics``
(diagnostic_msgs/DiagnosticArray; status name ``shock_generator``, ``hardware_id`` the topic,
``values`` saying what was wrong); a rejected sample is never used.

1. **One publisher per run.** The publisher of the first accepted sample is the run's
   input; a sample from any other publisher (told apart by its GID,
   :mod:`hdd_sim_ros.lockstep.sender_aware`) is rejected, and the second publisher is
   reported with its GID and node as soon as it is seen (graph or sample).
2. **A valid stamp** (``header.stamp.nanosec`` below 1e9: :func:`~hdd_sim_ros.core.shock.stamp_seconds`),
   a finite value within ``max_abs_g``, a stamp later than the previous accepted one
   and not far ahead of it (``live_max_ahead_s`` plus the wall time since it arrived): a
   bad sample is rejected without becoming the reference for the next ones.
3. **No silent interpolation over missing samples.** A gap wider than ``live_max_gap_s``
   (0: 1.5 times the stream's typical interval, so one dropped sample is seen) is
   reported when the sample after it arrives, and the run stops at the step that would
   need it unless ``live_allow_gaps`` (then it is interpolated over, reported).
4. **A silent input stops the run, named**: with no usable sample for ``live_timeout_s``
   while a step waits, the participant fails with :class:`LiveInputTimeout` naming the
   topic and what it saw (publishers, rejections). The scenario check makes sure the
   clock's ``step_timeout_s`` leaves room for it (:func:`check_step_timeout`).
"""
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from sensor_msgs.msg import Imu

from hdd_sim_ros.core import shock
from hdd_sim_ros.lockstep.protocol import stamp
from hdd_sim_ros.units import g_to_m_s2

DIAGNOSTICS_TOPIC = "shock/diagnostics"

STEP_TIMEOUT_MARGIN_S = 1.0
"""The clock's step timeout must exceed ``live_timeout_s`` by this much, so that a silent
input is named as such and not as a stalled step of every participant."""


class LiveInputTimeout(TimeoutError):
    """No usable live sample came for ``live_timeout_s`` while a step waited for one."""


def check_step_timeout(live_timeout_s, step_timeout_s):
    """ValueError (naming both fields) unless the step timeout leaves room for the live one."""
    if step_timeout_s < live_timeout_s + STEP_TIMEOUT_MARGIN_S:
        from hdd_sim_ros.scenario import ScenarioError
        raise ScenarioError(
            f"lockstep_clock.step_timeout_s = {step_timeout_s:g} must be at least shock_generator.live_timeout_s "
            f"= {live_timeout_s:g} + {STEP_TIMEOUT_MARGIN_S:g} s, so that a silent live input stops the run "
            "naming the input (raise step_timeout_s or lower live_timeout_s)")


class LiveInput:
    """The checked live stream; :meth:`acceleration_at` answers the participant's steps."""

    poll_s = 0.1
    """How often the node calls :meth:`poll` (graph check) and retries a waiting step."""

    def __init__(self, cfg, name):
        self.name = name
        self.cfg = cfg
        self.topic = cfg["live_topic"]
        self.buffer = shock.LiveSampleBuffer(
            g_to_m_s2(cfg["max_abs_g"]), max_ahead_s=cfg["live_max_ahead_s"],
            max_gap_s=cfg["live_max_gap_s"], allow_gaps=cfg["live_allow_gaps"])
        self.owner = None          # GID of the run's publisher (that of the first accepted sample)
        self.publishers = {}       # GID -> node of every publisher seen on the topic
        self._present = set()      # GIDs on the topic at the last look
        self.reported = set()      # GIDs already reported as extra publishers
        self.accepted = 0
        self.rejected = 0
        self.last_rejection = ""
        self.t_ns = 0              # simulation time of the current step (stamps the diagnostics)
        self._last_accepted_at = None
        self._waiting_since = None
        self._bus = None

    # --- wiring ---------------------------------------------------------------------
    def attach(self, bus, retry):
        """Subscribe to the live topic (with each sample's publisher) on ``bus``."""
        self._bus = bus
        self.topic = bus.resolve(self.cfg["live_topic"])

        def on_sample(msg, gid):
            self.on_sample(msg, gid, time.monotonic())
            retry()
        bus.subscribe(self.cfg["live_topic"], Imu, on_sample, external=True, with_sender=True)

    def report(self, level, message, **values):
        """One status on ``shock/diagnostics``."""
        status = DiagnosticStatus(level=level, name=self.name, message=message, hardware_id=self.topic,
                                  values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])
        msg = DiagnosticArray(status=[status])
        msg.header.stamp = stamp(self.t_ns)
        self._bus.publish(DIAGNOSTICS_TOPIC, msg)

    def _reject(self, reason, kind, **values):
        self.rejected += 1
        self.last_rejection = reason
        self.report(DiagnosticStatus.WARN, f"live sample rejected: {reason}", kind=kind, **values)

    def _node_of(self, gid):
        return self.publishers.get(gid, "(node not yet discovered)")

    # --- samples --------------------------------------------------------------------
    def on_sample(self, msg, gid, received_s):
        """Check one sample from publisher ``gid`` arrived at ``received_s`` (monotonic s)."""
        sec, nanosec = msg.header.stamp.sec, msg.header.stamp.nanosec
        where = dict(stamp_sec=sec, stamp_nanosec=nanosec, publisher_gid=gid)
        if self.owner is not None and gid != self.owner:
            if gid not in self.reported:
                self._refresh_graph()
                self._report_extra(gid)
            self._reject(f"from publisher {gid} (node {self._node_of(gid)}), not the run's live input "
                         f"{self.owner} (node {self._node_of(self.owner)}): one publisher per run",
                         "second_publisher", **where)
            return
        try:
            stamp_s = shock.stamp_seconds(sec, nanosec)
        except ValueError as exc:
            self._reject(str(exc), "invalid_stamp", **where)
            return
        value = getattr(msg.linear_acceleration, self.cfg["live_axis"])
        gaps, dropped = self.buffer.gaps_seen, len(self.buffer.dropped_anchors)
        reason = self.buffer.add(stamp_s, value, received_s)
        if reason is not None:
            self._reject(reason, "bad_sample", value_m_s2=value, **where)
            return
        if len(self.buffer.dropped_anchors) > dropped:
            bad = self.buffer.dropped_anchors[-1]
            self.accepted -= 1
            self._reject(f"the first sample's stamp {bad!r} s is {bad - stamp_s:.6g} s after the next one's "
                         f"({stamp_s!r} s), more than live_max_ahead_s: that first sample is dropped and the "
                         "stream starts again from this one", "bad_first_sample", **where)
        self.accepted += 1
        self._last_accepted_at = received_s
        if self.owner is None:
            self.owner = gid
            self._refresh_graph()
            self.report(DiagnosticStatus.OK, f"live input: publisher {gid} (node {self._node_of(gid)}) "
                        f"on {self.topic}", kind="publisher", publisher_gid=gid)
        if self.buffer.gaps_seen > gaps:
            gap = self.buffer.gaps[-1]
            allowed = self.cfg["live_allow_gaps"]
            then = ("interpolated over (live_allow_gaps)" if allowed else
                    "the run stops at the first step inside it (live_allow_gaps: true to interpolate over gaps)")
            self.report(DiagnosticStatus.WARN if allowed else DiagnosticStatus.ERROR,
                        f"live samples missing: {gap.describe()}; {then}", kind="gap", gap_s=gap.width_s,
                        from_stamp_s=repr(gap.from_stamp_s), to_stamp_s=repr(gap.to_stamp_s))

    # --- graph ----------------------------------------------------------------------
    def _refresh_graph(self):
        """Re-read the topic's publishers; report any that appeared (extra ones as errors) or left."""
        now = self._bus.publishers(self.topic)
        self.publishers.update(now)   # names are kept after a publisher leaves, for the reports
        for gid in sorted(now.keys() - self._present):
            if self.owner is not None and gid != self.owner:
                self._report_extra(gid)
        for gid in sorted(self._present - now.keys()):
            self.report(DiagnosticStatus.WARN, f"live input: publisher {gid} (node {self.publishers[gid]}) "
                        f"left {self.topic}", kind="publisher_gone", publisher_gid=gid)
        self._present = set(now)

    def _report_extra(self, gid):
        if gid in self.reported:
            return
        self.reported.add(gid)
        self.report(DiagnosticStatus.ERROR,
                    f"second publisher on {self.topic}: {gid} (node {self._node_of(gid)}); the run's live input "
                    f"is {self.owner} (node {self._node_of(self.owner)}): every sample of the second one is "
                    "rejected", kind="second_publisher", publisher_gid=gid, run_publisher_gid=self.owner)

    def poll(self):
        """Periodic: notice publishers appearing or leaving (reported at once)."""
        if self._bus is not None:
            self._refresh_graph()

    # --- steps ----------------------------------------------------------------------
    def acceleration_at(self, t_s, t_ns):
        """The base acceleration at ``t_s`` (m/s^2), or None while waiting for samples.

        Raises :class:`LiveInputTimeout` when no usable sample has come for
        ``live_timeout_s`` while waiting, and :class:`~hdd_sim_ros.core.shock.LiveGapError`
        (naming the topic) inside a gap that is not allowed."""
        self.t_ns = t_ns
        try:
            value = self.buffer.acceleration_at(t_s)
        except shock.LiveGapError as exc:
            raise shock.LiveGapError(f"live input {self.topic}: {exc}") from None
        now = time.monotonic()
        if value is not None:
            self._waiting_since = None
            return value
        if self._waiting_since is None:
            self._waiting_since = now
        since = max(self._waiting_since, self._last_accepted_at or 0.0)
        timeout = self.cfg["live_timeout_s"]
        if now - since > timeout:
            self._refresh_graph()
            present = sorted(self._present)
            newest = self.buffer.newest_time_s
            text = (f"live input {self.topic}: no usable sample for {timeout:g} s (live_timeout_s) while the step "
                    f"at t = {t_s:.9g} s waited; "
                    + ("no sample accepted yet" if newest is None else
                       f"the newest accepted sample is at t = {newest:.9g} s")
                    + f"; {self.accepted} accepted, {self.rejected} rejected"
                    + (f" (last: {self.last_rejection})" if self.rejected else "")
                    + "; publishers on the topic now: "
                    + (", ".join(f"{g} (node {self.publishers[g]})" for g in present) if present else "none"))
            self.report(DiagnosticStatus.ERROR, text, kind="timeout")
            raise LiveInputTimeout(text)
        return None
