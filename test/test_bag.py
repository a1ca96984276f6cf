"""SplitBagWriter / reader: complete, ordered, crash-tolerant split bags."""
import logging
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore
import yaml

from hdd_sim_ros.bag import (
    METADATA_VERSION,
    BagPathError,
    BagReadError,
    BagTopicError,
    BagWriterError,
    SplitBagWriter,
    open_bag,
    read_messages,
    recover_note,
    topic_types,
)

ROOT = Path(__file__).resolve().parents[1]
TS = get_typestore(Stores.ROS2_JAZZY)
FLOAT = "std_msgs/msg/Float64"
INT = "std_msgs/msg/Int64"


def f64(value):
    return TS.serialize_cdr(TS.types[FLOAT](data=float(value)), FLOAT)


def i64(value):
    return TS.serialize_cdr(TS.types[INT](data=int(value)), INT)


def metadata(path):
    return yaml.safe_load((Path(path) / "metadata.yaml").read_text())[
        "rosbag2_bagfile_information"]


def write_two_topics(path, storage, n, split):
    """n messages on /a (value i at t = 10 i ns), every 2nd also on /b."""
    with SplitBagWriter(path, storage=storage, split_max_messages=split,
                        split_max_wall_s=None) as bag:
        bag.add_topic("/a", FLOAT)
        bag.add_topic("/b", INT)
        for i in range(n):
            bag.write("/a", 10 * i, f64(i))
            if i % 2 == 0:
                bag.write("/b", 10 * i, i64(i))
    return bag


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_multi_split_bag_is_read_completely_and_in_order_by_rosbags_and_by_us(tmp_path, storage):
    path = tmp_path / "run"
    bag = write_two_topics(path, storage, n=20, split=11)  # 30 messages -> 3 splits
    suffix = ".mcap" if storage == "mcap" else ".db3"
    assert bag.split_files == [f"run_{i}{suffix}" for i in range(3)]

    expected = []
    for i in range(20):
        expected.append(("/a", 10 * i, float(i)))
        if i % 2 == 0:
            expected.append(("/b", 10 * i, i))

    with Reader(path) as reader:
        got = [(c.topic, t, TS.deserialize_cdr(d, c.msgtype).data) for c, t, d in reader.messages()]
        assert reader.message_count == 30
    assert got == expected
    with AnyReader([path], default_typestore=TS) as reader:
        got = [(c.topic, t, reader.deserialize(d, c.msgtype).data)
               for c, t, d in reader.messages()]
    assert got == expected
    assert [(topic, t, msg.data) for topic, _, t, msg in read_messages(path)] == expected


def test_metadata_lists_every_split_with_right_counts_times_and_version(tmp_path):
    path = tmp_path / "run"
    write_two_topics(path, "mcap", n=20, split=9)
    info = metadata(path)
    assert info["version"] == METADATA_VERSION == 9
    assert info["storage_identifier"] == "mcap"
    assert info["relative_file_paths"] == [f"run_{i}.mcap" for i in range(4)]
    assert info["message_count"] == 30
    assert info["starting_time"]["nanoseconds_since_epoch"] == 0
    assert info["duration"]["nanoseconds"] == 190
    counts = {t["topic_metadata"]["name"]: t["message_count"]
              for t in info["topics_with_message_count"]}
    assert counts == {"/a": 20, "/b": 10}
    assert [f["message_count"] for f in info["files"]] == [9, 9, 9, 3]
    assert [f["path"] for f in info["files"]] == info["relative_file_paths"]
    hashes = {t["topic_metadata"]["type_description_hash"]
              for t in info["topics_with_message_count"]}
    assert all(h.startswith("RIHS01_") for h in hashes)
    assert topic_types(path) == {"/a": FLOAT, "/b": INT}
    assert sorted(p.name for p in path.iterdir()) == sorted(
        [*info["relative_file_paths"], "metadata.yaml"])


def test_bag_is_readable_while_writer_is_open_with_closed_splits_only(tmp_path):
    path = tmp_path / "live"
    bag = SplitBagWriter(path, split_max_messages=5, split_max_wall_s=None)
    assert list(read_messages(path)) == []  # valid, empty, from construction on
    bag.add_topic("/a", FLOAT)
    for i in range(12):
        bag.write("/a", i, f64(i))
    assert [m.data for *_, m in read_messages(path)] == [float(i) for i in range(10)]
    with Reader(path) as reader:
        assert reader.message_count == 10
    assert recover_note(path) is None  # the open split belongs to a live writer
    bag.close()
    assert [m.data for *_, m in read_messages(path)] == [float(i) for i in range(12)]


def test_topic_added_after_splits_were_closed_is_carried_by_later_splits(tmp_path):
    path = tmp_path / "late"
    with SplitBagWriter(path, split_max_messages=3, split_max_wall_s=None) as bag:
        bag.add_topic("/a", FLOAT)
        for i in range(6):
            bag.write("/a", i, f64(i))
        assert len(bag.split_files) == 2
        bag.add_topic("/late", INT)
        bag.write("/late", 6, i64(6))
        bag.write("/a", 7, f64(7))
    info = metadata(path)
    assert {t["topic_metadata"]["name"]: t["message_count"]
            for t in info["topics_with_message_count"]} == {"/a": 7, "/late": 1}
    assert [(topic, t) for topic, _, t, _ in read_messages(path)][-2:] == [("/late", 6), ("/a", 7)]


def test_equal_timestamps_keep_write_order_and_splits_are_merged_by_time(tmp_path):
    path = tmp_path / "ties"
    stamps = [0, 0, 5, 5, 3, 3, 9, 9, 5, 5, 12]  # goes back in time across splits
    with SplitBagWriter(path, split_max_messages=4, split_max_wall_s=None) as bag:
        bag.add_topic("/a", FLOAT)
        bag.add_topic("/b", FLOAT)
        for i, t in enumerate(stamps):
            bag.write("/a" if i % 2 else "/b", t, f64(i))
    got = [(t, int(m.data)) for _, _, t, m in read_messages(path)]
    expected = sorted(((t, i) for i, t in enumerate(stamps)), key=lambda x: x[0])  # stable
    assert got == expected
    only_a = [int(m.data) for *_, m in read_messages(path, topics=["/a"])]
    assert only_a == [i for _, i in expected if i % 2]


def test_wall_time_limit_closes_the_split_on_the_next_write(tmp_path):
    path = tmp_path / "wall"
    bag = SplitBagWriter(path, split_max_messages=10_000, split_max_wall_s=0.05)
    bag.add_topic("/a", FLOAT)
    bag.write("/a", 0, f64(0))
    assert bag.split_files == []
    time.sleep(0.06)
    bag.write("/a", 1, f64(1))
    assert bag.split_files == ["wall_0.mcap"]
    assert len(list(read_messages(path))) == 2
    bag.close()


def test_flush_publishes_the_open_split_and_close_is_idempotent(tmp_path):
    path = tmp_path / "flush"
    bag = SplitBagWriter(path, split_max_messages=100, split_max_wall_s=None)
    bag.add_topic("/a", FLOAT)
    bag.write("/a", 0, f64(0))
    bag.flush()
    bag.flush()  # nothing open: no empty split
    assert bag.split_files == ["flush_0.mcap"]
    bag.write("/a", 1, f64(1))
    bag.close()
    bag.close()
    assert bag.closed and bag.split_files == ["flush_0.mcap", "flush_1.mcap"]
    assert not (path / ".in_progress").exists()
    with pytest.raises(BagWriterError, match="closed"):
        bag.write("/a", 2, f64(2))


def test_context_manager_keeps_messages_when_the_block_raises(tmp_path):
    path = tmp_path / "boom"
    with pytest.raises(RuntimeError):
        with SplitBagWriter(path) as bag:
            bag.add_topic("/a", FLOAT)
            bag.write("/a", 0, f64(0))
            raise RuntimeError("simulated failure")
    assert len(list(read_messages(path))) == 1


KILL_SCRIPT = textwrap.dedent("""
    import sys, time
    sys.path.insert(0, {root!r})
    from rosbags.typesys import Stores, get_typestore
    from hdd_sim_ros.bag import SplitBagWriter
    ts = get_typestore(Stores.ROS2_JAZZY)
    F = ts.types["std_msgs/msg/Float64"]
    bag = SplitBagWriter({path!r}, storage={storage!r}, split_max_messages={split},
                         split_max_wall_s=None)
    bag.add_topic("/a", "std_msgs/msg/Float64")
    i = 0
    while {n} < 0 or i < {n}:
        bag.write("/a", i, ts.serialize_cdr(F(data=float(i)), "std_msgs/msg/Float64"))
        i += 1
    print("written", flush=True)
    time.sleep(60)
""")


def start_writer(path, storage, split, n):
    script = KILL_SCRIPT.format(root=str(ROOT), path=str(path), storage=storage,
                                split=split, n=n)
    return subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)


def kill(proc):
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=10)  # reap it so its pid is dead, not a zombie
    assert proc.returncode == -signal.SIGKILL


@pytest.mark.slow
@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_sigkilled_writer_leaves_readable_bag_with_all_closed_splits(tmp_path, storage, caplog):
    path = tmp_path / "killed"
    proc = start_writer(path, storage, split=10, n=24)
    try:
        assert proc.stdout.readline().strip() == "written"
    finally:
        kill(proc)
    values = [m.data for *_, m in read_messages(path)]
    assert values == [float(i) for i in range(20)]  # 2 closed splits; the open one (4) lost
    note = recover_note(path)
    assert note is not None and "killed_2" in note
    with caplog.at_level(logging.WARNING, logger="hdd_sim_ros.bag.reader"):
        open_bag(path)
    assert any("killed_2" in r.getMessage() for r in caplog.records)
    with Reader(path) as reader:
        assert reader.message_count == 20
    with AnyReader([path], default_typestore=TS) as reader:
        assert sum(1 for _ in reader.messages()) == 20


@pytest.mark.slow
def test_writer_killed_at_a_random_moment_leaves_a_valid_prefix(tmp_path):
    path = tmp_path / "random"
    proc = start_writer(path, "mcap", split=7, n=-1)  # writes until killed
    try:
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:
            meta = path / "metadata.yaml"
            if meta.exists() and len(metadata(path)["relative_file_paths"]) >= 3:
                break
            time.sleep(0.005)
    finally:
        kill(proc)
    values = [m.data for *_, m in read_messages(path)]
    assert len(values) >= 21 and len(values) % 7 == 0
    assert values == [float(i) for i in range(len(values))]
    with AnyReader([path], default_typestore=TS) as reader:
        assert sum(1 for _ in reader.messages()) == len(values)


def test_path_that_is_a_non_empty_folder_is_refused(tmp_path):
    (tmp_path / "old").mkdir()
    (tmp_path / "old" / "x").write_text("keep me")
    with pytest.raises(BagPathError, match="not empty") as err:
        SplitBagWriter(tmp_path / "old")
    assert str(tmp_path / "old") in str(err.value)


def test_path_that_is_a_file_is_refused(tmp_path):
    (tmp_path / "f").write_text("")
    with pytest.raises(BagPathError, match="is a file"):
        SplitBagWriter(tmp_path / "f")


def test_path_below_a_file_is_refused_naming_it(tmp_path):
    (tmp_path / "f").write_text("")
    with pytest.raises(BagPathError, match="writable folder") as err:
        SplitBagWriter(tmp_path / "f" / "sub" / "bag")
    assert str(tmp_path / "f") in str(err.value)


@pytest.mark.skipif(os.geteuid() == 0, reason="root bypasses folder permissions")
def test_path_in_unwritable_folder_is_refused(tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o500)
    with pytest.raises(BagPathError, match="not writable"):
        SplitBagWriter(locked / "bag")


def test_empty_existing_folder_is_accepted(tmp_path):
    (tmp_path / "empty").mkdir()
    with SplitBagWriter(tmp_path / "empty") as bag:
        bag.add_topic("/a", FLOAT)
    assert topic_types(tmp_path / "empty") == {"/a": FLOAT}


def test_unknown_storage_is_refused_listing_the_supported_ones(tmp_path):
    with pytest.raises(BagWriterError, match=r"\['mcap', 'sqlite3'\]"):
        SplitBagWriter(tmp_path / "bag", storage="rosbag1")
    assert not (tmp_path / "bag").exists()


def test_topic_errors_name_the_topic_and_the_fix(tmp_path):
    with SplitBagWriter(tmp_path / "bag") as bag:
        with pytest.raises(BagTopicError, match="'/nope'.*add_topic"):
            bag.write("/nope", 0, f64(0))
        with pytest.raises(BagTopicError, match="pkg_msgs/msg/Missing"):
            bag.add_topic("/x", "pkg_msgs/msg/Missing")
        bag.add_topic("/a", FLOAT)
        bag.add_topic("/a", FLOAT)  # same registration again: no-op
        with pytest.raises(BagTopicError, match="registered already"):
            bag.add_topic("/a", INT)
        with pytest.raises(BagWriterError, match="integer"):
            bag.write("/a", 0.5, f64(0))
        with pytest.raises(BagWriterError, match="2\\*\\*63"):
            bag.write("/a", -1, f64(0))


def test_read_errors_name_the_path(tmp_path):
    with pytest.raises(BagReadError, match="no bag") as err:
        open_bag(tmp_path / "missing")
    assert str(tmp_path / "missing") in str(err.value)
    (tmp_path / "plain").mkdir()
    with pytest.raises(BagReadError, match="not a rosbag2 bag folder"):
        read_messages(tmp_path / "plain")
    write_two_topics(tmp_path / "ok", "mcap", n=2, split=10)
    with pytest.raises(BagReadError, match="no topic"):
        read_messages(tmp_path / "ok", topics=["/zzz"])
    (tmp_path / "ok" / "ok_0.mcap").unlink()
    with pytest.raises(BagReadError, match="missing"):
        open_bag(tmp_path / "ok")


def test_messages_with_trailing_bytes_as_rclpy_writes_them_are_read(tmp_path):
    # rclpy.serialization.serialize_message (Fast DDS) returns e.g. a JointState
    # 8 bytes longer than its CDR; rosbags alone rejects that as a size mismatch.
    msgtype = "sensor_msgs/msg/JointState"
    msg = TS.types[msgtype](
        header=TS.types["std_msgs/msg/Header"](
            stamp=TS.types["builtin_interfaces/msg/Time"](sec=1, nanosec=0), frame_id=""),
        name=["a"], position=np.array([1.5e-6]), velocity=np.zeros(0), effort=np.zeros(0))
    with SplitBagWriter(tmp_path / "tail") as bag:
        bag.add_topic("/js", msgtype)
        bag.write("/js", 1, bytes(TS.serialize_cdr(msg, msgtype)) + bytes(8))
    [(_, _, _, got)] = list(read_messages(tmp_path / "tail"))
    assert got.name == ["a"] and list(got.position) == [1.5e-6]
