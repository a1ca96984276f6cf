"""A run is ok only when its bag holds every step: the recorder's ledger, the clock's wait for
its acknowledgements, the launcher's count of the bag, the exact CDR of what is written."""
import dataclasses

import pytest
from rosbags.typesys import Stores, get_typestore

from conftest import SCENARIO, StandInParticipant
from hdd_sim_ros import launcher
from hdd_sim_ros import scenario as scn
from hdd_sim_ros.bag import SplitBagWriter
from hdd_sim_ros.bag.cdr import CdrSizer
from hdd_sim_ros.bag.completeness import StepLedger, check_bag, step_times_ns
from hdd_sim_ros.lockstep import protocol as proto
from hdd_sim_ros.lockstep.bus import LocalBus
from hdd_sim_ros.lockstep.clock import EXIT_BAG_INCOMPLETE, ClockConfig, LockstepClock

TS = get_typestore(Stores.ROS2_JAZZY)
SHORT = ["lockstep_clock.duration_ms=0.1"]   # 100 steps of 1 us


def test_step_times_expand_the_clock_segments():
    assert step_times_ns([(1000, 3), (100, 2)]) == [0, 1000, 2000, 3000, 3100, 3200]


def test_ledger_completes_a_step_once_every_topic_has_it():
    ledger = StepLedger({"/clock": 0, "/out": 0, "/tick": 1})
    ledger.note("/clock", 0)
    assert ledger.complete == -1          # /out has no initial state yet
    ledger.note("/out", 0)
    assert ledger.complete == 0
    ledger.note_tick(1, 1000)
    ledger.note("/tick", 1000)
    ledger.note("/out", 1000)
    assert ledger.complete == 0           # no /clock of step 1 yet
    ledger.note("/clock", 1000)
    assert ledger.complete == 1


def test_ledger_waits_for_a_missing_message_and_accepts_late_ticks():
    ledger = StepLedger({"/out": 0})
    ledger.note("/out", 0)
    ledger.note("/out", 2000)             # before its tick: pending
    assert ledger.complete == 0
    ledger.note_tick(2, 2000)
    ledger.note_tick(1, 1000)
    assert ledger.complete == 0           # step 1 missing on /out
    ledger.note("/out", 1000)
    assert ledger.complete == 2


def test_ledger_keeps_a_later_steps_time_that_an_abandoned_attempt_had():
    """Step 1 tried to end at 1000 ns and was halved to 125; step 8 (steps of 125 ns) ends at
    1000 ns. Forgetting step 1's abandoned time once step 1 is complete must not forget step 8's."""
    ledger = StepLedger({"/out": 0})
    ledger.note("/out", 0)
    ledger.note_tick(1, 1000)             # the abandoned attempt
    ledger.note_tick(1, 125)
    for step in range(2, 9):
        ledger.note_tick(step, 125 * step)   # step 8's tick names 1000 ns again
    for step in range(1, 8):
        ledger.note("/out", 125 * step)
    assert ledger.complete == 7
    ledger.note("/out", 1000)
    assert ledger.complete == 8


def _bag(path, steps, skip=()):
    """A bag with /clock and /out for steps 0..steps of 1 us, without the (topic, step) in ``skip``."""
    data = TS.serialize_cdr(TS.types["std_msgs/msg/Float64"](data=1.0), "std_msgs/msg/Float64")
    with SplitBagWriter(path, split_max_messages=7, split_max_wall_s=None) as bag:
        for topic in ("/clock", "/out"):
            bag.add_topic(topic, "std_msgs/msg/Float64")
        for k in range(steps + 1):
            for topic in ("/clock", "/out"):
                if (topic, k) not in skip:
                    bag.write(topic, 1000 * k, data)


def test_bag_check_passes_a_complete_bag(tmp_path):
    _bag(tmp_path / "bag", 20)
    result = check_bag(tmp_path / "bag", {"/clock": 0, "/out": 0}, [(1000, 20)])
    assert result.ok and result.complete == 20


@pytest.mark.parametrize("skip, gap, topics", [
    ({("/out", 7)}, 7, ("/out",)),
    ({("/out", 9), ("/clock", 9), ("/clock", 12)}, 9, ("/clock", "/out")),
    ({("/clock", 0)}, 0, ("/clock",)),
])
def test_bag_check_names_the_first_missing_step(tmp_path, skip, gap, topics):
    _bag(tmp_path / "bag", 20, skip)
    result = check_bag(tmp_path / "bag", {"/clock": 0, "/out": 0}, [(1000, 20)])
    assert not result.ok
    assert result.first_gap == (gap, 1000 * gap, topics)
    assert result.complete == gap - 1
    assert f"step {gap} " in result.describe()


def test_bag_check_counts_steps_the_bag_never_reached(tmp_path):
    _bag(tmp_path / "bag", 10)
    result = check_bag(tmp_path / "bag", {"/clock": 0, "/out": 0, "/absent": 1}, [(1000, 12)])
    assert result.first_gap[0] == 1 and result.first_gap[2] == ("/absent",)
    assert result.missing == {"/clock": 2, "/out": 2, "/absent": 12}


def test_recorded_cdr_has_its_exact_size_for_every_message_of_a_run():
    """Fast DDS's size estimate pads empty float64 sequences: JointState with an empty
    ``effort`` came out 4 bytes too long, which stock rosbags rejects (issue 10)."""
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import JointState

    from hdd_sim_ros.recorder import ros_type_name
    sizer = CdrSizer(TS)
    msgs = [JointState(name=["a", "bb"], position=[1.0, 2.0], velocity=[3.0, 4.0]), JointState(),
            proto.encode_data(proto.Tick(1, 0, 1000, 1000), ("x", "y"), (1.0, 2.0)),
            proto.encode_tick(proto.Tick(1, 0, 1000, 1000)),
            proto.encode_report(proto.Report("abc", 1, 0, 5, proto.READY, message="é"))]
    for msg in msgs:
        msgtype = ros_type_name(msg)
        raw = serialize_message(msg)
        exact = sizer.exact(raw, msg, msgtype)
        decoded = TS.deserialize_cdr(exact, msgtype)    # stock rosbags: raises on a size mismatch
        # rosbags' own encoding has the same size (alignment padding bytes may differ: Fast DDS
        # leaves them uninitialised, readers skip them)
        assert len(exact) == len(TS.serialize_cdr(decoded, msgtype))
    assert len(serialize_message(msgs[0])) - len(sizer.exact(serialize_message(msgs[0]), msgs[0],
                                                              "sensor_msgs/msg/JointState")) == 4


def _clock(recorded_up_to, steps=50, window=4):
    """A clock over a LocalBus with a recorder that acknowledges steps up to ``recorded_up_to``."""
    bus = LocalBus("/t")
    cfg = ClockConfig(("echo",), 1000, 1000 * steps, step_timeout_s=0.3, recorder="rec", record_window_steps=window,
                      progress_interval_s=100.0)
    clock = LockstepClock(bus, cfg)
    StandInParticipant(bus, "echo")

    def ack(msg):   # a tick of step n (or the stop after step n - 1): everything before is written
        step = min(recorded_up_to, int(msg.data[0]) - 1)
        bus.publish(proto.REPORT_TOPIC, proto.encode_report(proto.Report("rec", step, 0, 0, proto.RECORDED)))
    bus.subscribe(proto.TICK_TOPIC, proto.Int64MultiArray, ack)
    clock._ready.add("echo")
    return clock


def test_clock_stops_when_the_recorder_falls_a_window_behind_naming_it():
    result = _clock(recorded_up_to=10, window=4).run()
    assert not result.ok and result.exit_code == 4
    assert result.steps == 15 and "rec" in result.reason and "up to step 10" in result.reason


def test_clock_is_not_finished_until_the_recorder_acknowledged_the_last_step():
    result = _clock(recorded_up_to=48, steps=50, window=4).run()
    assert not result.ok and result.exit_code == EXIT_BAG_INCOMPLETE
    assert result.steps == 50 and "up to step 48 of 50" in result.reason
    assert _clock(recorded_up_to=10**9, steps=50).run().ok


def test_window_is_capped_by_the_history_depth():
    cfg = ClockConfig(("a",), 1, 1, max_iterations=200, record_window_steps=16)
    assert cfg.window_steps * (cfg.max_iterations + 2) <= proto.HISTORY_DEPTH
    assert dataclasses.replace(cfg, max_iterations=20).window_steps == 16


@pytest.mark.slow
def test_single_layout_run_has_every_step_in_its_bag(tmp_path):
    s = scn.apply_overrides(scn.load(SCENARIO), SHORT)
    result = launcher.run_single(s, tmp_path / "bag", "/complete")
    assert result.ok, result.reason
    assert result.steps == 100 and result.bag_steps == 100 and result.recorded_step == 100


@pytest.mark.slow
def test_a_message_lost_by_the_writer_fails_the_run_naming_the_step(tmp_path):
    """The recorder acknowledges structure/displacement of step 37 but does not write it: the
    launcher's own count of the bag must catch it."""
    s = scn.apply_overrides(scn.load(SCENARIO), SHORT + ["bag_recorder.drop_for_test=structure/displacement@37"])
    result = launcher.run_single(s, tmp_path / "bag", "/drop")
    assert not result.ok and result.exit_code == EXIT_BAG_INCOMPLETE
    assert "step 37 " in result.reason and "/drop/structure/displacement" in result.reason
    assert result.bag_steps == 36 and result.steps == 100
