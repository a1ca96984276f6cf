"""The live input's checks, called directly (no DDS): the core buffer's stream guards and the
shock participant's LiveInput (publishers, stamps, gaps, timeout), each rejection reported."""
import math

import pytest
from diagnostic_msgs.msg import DiagnosticStatus
from sensor_msgs.msg import Imu

from hdd_sim_ros.core.shock import LiveGapError, LiveSampleBuffer, stamp_seconds
from hdd_sim_ros.lockstep.clock import ClockConfig
from hdd_sim_ros.participants import live_input
from hdd_sim_ros.participants.shock_source import ShockParticipant
from hdd_sim_ros.scenario import ScenarioError

US = 1e-6
LAB = "01.0f.00.00.00.00.00.00.00.00.00.00.00.00.13.03"
INTRUDER = "01.0f.00.00.00.00.00.00.00.00.00.00.00.00.14.03"


# ------------------------------------------------------------------ core buffer

def _stream(buf, ks, t0=1000.0, value=lambda k: float(k)):
    for k in ks:
        assert buf.add(t0 + k * US, value(k)) is None


def test_far_ahead_stamp_is_rejected_and_later_samples_still_accepted():
    buf = LiveSampleBuffer(1e4, max_ahead_s=1.0)
    _stream(buf, range(10))
    reason = buf.add(2000.0, 5.0)
    assert reason is not None and "far ahead of the stream" in reason
    _stream(buf, range(10, 20))   # the stream goes on: nothing poisoned
    assert len(buf) == 20 and buf.acceleration_at(15 * US) == pytest.approx(15.0)


def test_a_first_sample_far_ahead_of_the_stream_is_dropped_and_the_stream_re_anchored():
    buf = LiveSampleBuffer(1e4, max_ahead_s=1.0)
    assert buf.add(2000.0, 77.0) is None            # nothing to compare the first one with
    _stream(buf, range(10))                          # the stream is 1000 s behind it
    assert buf.dropped_anchors == [2000.0] and len(buf) == 10
    assert buf.acceleration_at(0.0) == pytest.approx(0.0) and buf.acceleration_at(8 * US) == pytest.approx(8.0)


def test_far_ahead_allows_the_wall_time_the_stream_was_quiet():
    buf = LiveSampleBuffer(1e4, max_ahead_s=1.0)
    assert buf.add(1000.0, 0.0, received_s=50.0) is None
    assert buf.add(1003.0, 0.0, received_s=51.0) is not None     # 3 s of stamps in 1 s of wall
    assert buf.add(1003.0, 0.0, received_s=53.5) is None         # a real 3.5 s pause: accepted


@pytest.mark.parametrize("sec, nanosec, match", [
    (1000, 1_000_000_000, "nanosec = 1000000000 is not below 1e9"),
    (1000, 2_000_000_000, "nanosec = 2000000000"),
    (1000, -1, "nanosec = -1"),
    (1000.5, 0, "sec = 1000.5 is not an integer"),
])
def test_invalid_stamp_parts_are_named(sec, nanosec, match):
    with pytest.raises(ValueError, match=match):
        stamp_seconds(sec, nanosec)


def test_automatic_gap_limit_catches_one_missing_sample_and_refuses_to_interpolate():
    buf = LiveSampleBuffer(1e4, max_gap_s=0.0)
    _stream(buf, [k for k in range(30) if k != 20])
    assert buf.gaps_seen == 1
    gap = buf.gaps[0]
    # Source: the limit is AUTO_GAP_FACTOR (1.5) x the median interval (1 us)
    assert gap.limit_s == pytest.approx(1.5 * US) and gap.width_s == pytest.approx(2 * US)
    assert buf.acceleration_at(19 * US) == pytest.approx(19.0)   # at the sample before: fine
    with pytest.raises(LiveGapError, match="a gap of 2e-06 s"):
        buf.acceleration_at(20 * US)


def test_allowed_gap_is_recorded_and_interpolated_over():
    buf = LiveSampleBuffer(1e4, max_gap_s=5 * US, allow_gaps=True)
    _stream(buf, [0, 1, 2, 3, 10, 11])
    assert buf.gaps_seen == 1 and buf.gaps[0].width_s == pytest.approx(7 * US)
    # Source: linear interpolation between (3 us, 3) and (10 us, 10)
    assert buf.acceleration_at(6.5 * US) == pytest.approx(6.5)


def test_fixed_gap_limit_lets_narrower_intervals_pass():
    buf = LiveSampleBuffer(1e4, max_gap_s=5 * US)
    _stream(buf, [0, 1, 2, 6, 7])   # 4 us: under the limit
    assert buf.gaps_seen == 0 and buf.acceleration_at(4 * US) == pytest.approx(4.0)


@pytest.mark.parametrize("field, value", [("max_ahead_s", -1.0), ("max_gap_s", math.nan)])
def test_bad_stream_guard_parameters_are_named(field, value):
    with pytest.raises(ValueError, match=field):
        LiveSampleBuffer(1e4, **{field: value})


# ------------------------------------------------------------------ participant

class FakeBus:
    """What LiveInput uses of a bus: publish, subscribe (with sender), publishers, resolve."""

    def __init__(self, publishers=None):
        self.published = []
        self.graph = dict(publishers or {LAB: "/lab_accelerometer"})
        self.callback = None

    def publish(self, topic, msg):
        self.published.append((topic, msg))

    def subscribe(self, topic, msg_type, callback, external=False, with_sender=False):
        assert external and with_sender and msg_type is Imu
        self.callback = callback

    def publishers(self, topic):
        return dict(self.graph)

    def resolve(self, topic):
        return topic if topic.startswith("/") else f"/run/{topic}"

    def statuses(self):
        return [(s.level, {kv.key: kv.value for kv in s.values}.get("kind"), s.message)
                for topic, msg in self.published if topic == "shock/diagnostics" for s in msg.status]


def _shock(bus=None, **params):
    participant = ShockParticipant({"shape": "live", **params})
    bus = bus or FakeBus()
    participant.attach(bus, retry=lambda: None)
    return participant, bus


def _imu(k, sec=1000, value=None, nanosec=None):
    msg = Imu()
    msg.header.stamp.sec = sec
    msg.header.stamp.nanosec = k * 1000 if nanosec is None else nanosec
    msg.linear_acceleration.z = float(k) if value is None else value
    return msg


def _send(bus, ks, gid=LAB, **kwargs):
    for k in ks:
        bus.callback(_imu(k, **kwargs), gid)


def test_live_topic_defaults_to_the_runs_namespace():
    participant, _ = _shock()
    assert participant.live.topic == "/run/accelerometer/imu"
    assert _shock(live_topic="/lab/imu")[0].live.topic == "/lab/imu"


def test_second_publishers_samples_are_rejected_and_it_is_reported_with_its_gid():
    participant, bus = _shock(bus=FakeBus({LAB: "/lab", INTRUDER: "/intruder"}))
    _send(bus, range(5))
    _send(bus, [5], gid=INTRUDER, value=5000.0)
    _send(bus, range(5, 10))
    assert participant.live.accepted == 10 and participant.live.rejected == 1
    statuses = bus.statuses()
    errors = [s for s in statuses if s[0] == DiagnosticStatus.ERROR]
    assert len(errors) == 1 and errors[0][1] == "second_publisher" and INTRUDER in errors[0][2]
    rejected = [s for s in statuses if s[2].startswith("live sample rejected")]
    assert len(rejected) == 1 and INTRUDER in rejected[0][2] and "one publisher per run" in rejected[0][2]
    assert participant.live.buffer.acceleration_at(5 * US) == pytest.approx(5.0)


def test_a_bad_first_sample_is_reported_and_the_stream_used_from_the_next():
    participant, bus = _shock()
    bus.callback(_imu(0, sec=2000, value=50.0), LAB)   # 1000 s ahead of what follows
    _send(bus, range(6))
    assert participant.live.accepted == 6 and participant.live.rejected == 1
    assert [s[1] for s in bus.statuses() if s[0] == DiagnosticStatus.WARN] == ["bad_first_sample"]
    assert participant.live.buffer.acceleration_at(4 * US) == pytest.approx(4.0)


def test_invalid_nanosec_is_reported_and_not_used():
    participant, bus = _shock()
    _send(bus, range(3))
    bus.callback(_imu(3, nanosec=2_000_000_000), LAB)
    _send(bus, range(3, 6))
    assert participant.live.accepted == 6
    assert [s[1] for s in bus.statuses() if s[0] == DiagnosticStatus.WARN] == ["invalid_stamp"]


def test_gap_is_reported_when_it_arrives_and_the_step_inside_it_fails():
    participant, bus = _shock()
    _send(bus, [k for k in range(40) if not 20 <= k < 25])
    assert [s[1] for s in bus.statuses() if s[0] == DiagnosticStatus.ERROR] == ["gap"]
    assert participant.live.acceleration_at(19 * US, 19_000) == pytest.approx(19.0)
    with pytest.raises(LiveGapError, match="live input /run/accelerometer/imu: live samples missing"):
        participant.live.acceleration_at(22 * US, 22_000)


def test_allowed_gap_is_reported_as_a_warning_and_interpolated():
    participant, bus = _shock(live_allow_gaps=True)
    _send(bus, [k for k in range(40) if not 20 <= k < 25])
    assert [s[1] for s in bus.statuses() if s[0] == DiagnosticStatus.WARN] == ["gap"]
    assert participant.live.acceleration_at(22 * US, 22_000) == pytest.approx(22.0)


def test_timeout_names_the_input_and_the_publishers_left(monkeypatch):
    clock = [100.0]
    monkeypatch.setattr(live_input.time, "monotonic", lambda: clock[0])
    participant, bus = _shock(live_timeout_s=1.0)
    _send(bus, range(10))
    bus.graph = {}
    participant.poll()
    assert [s[1] for s in bus.statuses()][-1] == "publisher_gone"
    assert participant.live.acceleration_at(12 * US, 12_000) is None
    clock[0] += 1.5
    with pytest.raises(live_input.LiveInputTimeout, match=r"/run/accelerometer/imu: no usable sample for 1 s.*now: none"):
        participant.live.acceleration_at(12 * US, 12_000)
    assert bus.statuses()[-1][:2] == (DiagnosticStatus.ERROR, "timeout")


def test_live_timeout_must_leave_room_in_the_clocks_step_timeout():
    participant, _ = _shock(live_timeout_s=5.0)
    cfg = ClockConfig(participants=("shock_generator",), dt_ns=1000, duration_ns=10_000, step_timeout_s=5.0)
    with pytest.raises(ScenarioError, match="lockstep_clock.step_timeout_s = 5 .*shock_generator.live_timeout_s = 5"):
        participant.check_clock(cfg)
    _shock(live_timeout_s=2.0)[0].check_clock(cfg)   # the defaults fit
