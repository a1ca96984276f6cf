"""Every message of a real run deserializes with stock readers: rosbags' AnyReader and the
mcap + mcap-ros2-support decoder (issue 10: JointState failed with "CDR message size mismatch")."""
import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from conftest import ROOT, SCENARIO, cli_env

SHORT = ["--set", "lockstep_clock.duration_ms=0.05", "--set", "shock_generator.amplitude_g=1500",
         "--set", "bag_recorder.split_max_messages=150"]   # several splits


def _run(tmp_path, layout):
    bag = tmp_path / layout
    proc = subprocess.run([sys.executable, "-m", "hdd_sim_ros.cli.main", "run", SCENARIO, "--layout", layout,
                           "--bag", bag, "--json", *SHORT], cwd=ROOT, env=cli_env(), capture_output=True, text=True,
                          timeout=180, stdin=subprocess.DEVNULL)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return Path(json.loads(proc.stdout.strip().splitlines()[-1])["bag"])


def _counts(bag):
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert len(info["relative_file_paths"]) > 1
    return {t["topic_metadata"]["name"]: t["message_count"] for t in info["topics_with_message_count"]}


def _read_with_rosbags(bag):
    counts, positions = {}, []
    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        for conn, _t, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            counts[conn.topic] = counts.get(conn.topic, 0) + 1
            if conn.topic.endswith("/structure/displacement"):
                positions.append(list(msg.position))
    return counts, positions


def _read_with_mcap(bag):
    counts, positions = {}, []
    for path in sorted(bag.glob("*.mcap"), key=lambda p: int(p.stem.rsplit("_", 1)[1])):
        with open(path, "rb") as fh:
            reader = make_reader(fh, decoder_factories=[DecoderFactory()])
            for _schema, channel, _message, msg in reader.iter_decoded_messages(log_time_order=True):
                counts[channel.topic] = counts.get(channel.topic, 0) + 1
                if channel.topic.endswith("/structure/displacement"):
                    positions.append(list(msg.position))
    return counts, positions


def _check_both_readers(bag):
    expected = _counts(bag)
    assert any(name.endswith("/structure/displacement") for name in expected)
    counts_rb, pos_rb = _read_with_rosbags(bag)
    counts_mcap, pos_mcap = _read_with_mcap(bag)
    assert counts_rb == expected
    assert counts_mcap == expected
    assert pos_rb == pos_mcap and len(pos_rb) == 51   # steps 0..50


@pytest.mark.slow
def test_single_layout_bag_reads_with_stock_rosbags_and_mcap(tmp_path):
    _check_both_readers(_run(tmp_path, "single"))


@pytest.mark.slow
def test_processes_layout_bag_reads_with_stock_rosbags_and_mcap(tmp_path):
    _check_both_readers(_run(tmp_path, "processes"))
