"""Recorder logic: every lockstep and output message into a split rosbag2 bag, acknowledged.

Messages are serialized with rclpy's CDR serializer, cut to their exact CDR size
(:mod:`hdd_sim_ros.bag.cdr`: stock readers reject the serializer's padded buffers) and
stamped with the *simulation* time they belong to (protocol.message_time_ns), so a bag's
histories do not depend on wall-clock timing or process layout. Storage is handled by
:class:`hdd_sim_ros.bag.writer.SplitBagWriter` (bounded split files: readable at every moment).

The recorder is part of the lockstep handshake (same code in both layouts):

1. a :class:`~hdd_sim_ros.bag.completeness.StepLedger` learns which steps every per-step
   topic has written;
2. the recorder acknowledges the last such step on ``lockstep/report`` (status
   ``recorded``) every ``ack_every_steps`` steps, and at every new step once the clock has
   announced the stop (so the last step is acknowledged as soon as it is written);
3. the clock waits for those acknowledgements (:mod:`hdd_sim_ros.lockstep.clock`).

The recorder's own reports are not recorded, so a bag is the same in both layouts.
"""
from rclpy.serialization import serialize_message
from rosbags.typesys import Stores, get_typestore

from hdd_sim_ros.bag.cdr import CdrSizer
from hdd_sim_ros.bag.completeness import StepLedger
from hdd_sim_ros.bag.writer import SplitBagWriter
from hdd_sim_ros.lockstep import protocol as proto
from hdd_sim_ros.lockstep.bus import resolve
from hdd_sim_ros.lockstep.protocol import message_time_ns
from hdd_sim_ros.scenario import Field, Schema

NAME = "bag_recorder"

SCHEMA = Schema("bag_recorder", (
    Field("storage", "str", "mcap", choices=("mcap", "sqlite3")),
    Field("split_max_messages", "int", 100000, minimum=1),
    Field("split_max_wall_s", "float", 5.0, minimum=0.0, exclusive_minimum=True),
    Field("bag_path", "str", "", doc="bag folder to create (set by the launcher)"),
    Field("expect_topics", "list_str", [], doc="topics (relative to the namespace) to subscribe before ready"),
    Field("step_topics", "list_str", [], doc="per-step topics (relative) whose steps are acknowledged (launcher)"),
    Field("ack_every_steps", "int", 4, minimum=1, doc="steps between acknowledgements (launcher)"),
    Field("drop_for_test", "str", "", doc="fault injection for tests: 'TOPIC@STEP' is acknowledged but "
                                          "not written (the launcher's bag check must catch it)"),
))


def ros_type_name(msg):
    """'std_msgs/msg/Float64MultiArray' for a generated rclpy message object."""
    package = type(msg).__module__.split(".")[0]
    return f"{package}/msg/{type(msg).__name__}"


def first_step(topic):
    """First step of a per-step topic: 1 for the handshake (ticks, data), 0 for the rest
    (``/clock`` and the outputs start with the initial state)."""
    return 1 if topic == proto.TICK_TOPIC or topic.startswith(proto.DATA_PREFIX) else 0


def parse_drop(text):
    if not text:
        return None
    topic, sep, step = text.rpartition("@")
    try:
        return topic, int(step)
    except ValueError:
        raise ValueError(f"bag_recorder.drop_for_test: {text!r}; expected TOPIC@STEP, "
                         "e.g. structure/displacement@100") from None


class Recorder:
    """Writes (topic, message) pairs; ``record`` is the tap/subscription callback.

    ``namespace``: the run's namespace (resolves ``step_topics``); ``ack``: called with the
    last complete step to acknowledge (publishes the report); None: no acknowledgements.
    """

    def __init__(self, path, cfg, namespace="", ack=None):
        typestore = get_typestore(Stores.ROS2_JAZZY)
        self.writer = SplitBagWriter(path, storage=cfg["storage"], split_max_messages=cfg["split_max_messages"],
                                     split_max_wall_s=cfg["split_max_wall_s"], typestore=typestore)
        self._sizer = CdrSizer(typestore)
        self._types = {}
        self._topics = set()
        self.count = 0
        self.ledger = StepLedger({resolve(namespace, t): first_step(t) for t in cfg.get("step_topics", ())})
        self._tick_topic = resolve(namespace, proto.TICK_TOPIC)
        self._report_topic = resolve(namespace, proto.REPORT_TOPIC)
        self._ack = ack
        self._every = int(cfg.get("ack_every_steps", 4))
        self.acked = -1
        self.stopping = False   # the clock announced the stop: acknowledge every new step
        drop = parse_drop(cfg.get("drop_for_test", ""))
        self._drop = None if drop is None else (resolve(namespace, drop[0]), drop[1])

    def record(self, topic, msg):
        if topic == self._report_topic and msg.name == NAME:
            return   # our own acknowledgements and ready reports: not part of the run's record
        msgtype = self._types.get(type(msg))
        if msgtype is None:
            msgtype = self._types[type(msg)] = ros_type_name(msg)
        if topic not in self._topics:
            self.writer.add_topic(topic, msgtype)
            self._topics.add(topic)
        t_ns = message_time_ns(msg)
        if topic == self._tick_topic:
            tick = proto.decode_tick(msg)
            if tick.command == proto.CMD_STOP:
                self.stopping = True
            elif tick.starts_attempt:   # a retried step (cut dt) ends at its new time
                self.ledger.note_tick(tick.step, t_ns)
        if self._drop is None or self._drop != (topic, self.ledger.step_of(t_ns)):
            self.writer.write(topic, t_ns, self._sizer.exact(serialize_message(msg), msg, msgtype))
            self.count += 1
        if topic in self.ledger:
            self.ledger.note(topic, t_ns)
            self.acknowledge()

    def acknowledge(self, force=False):
        """Report the last complete step if it moved on by ``ack_every_steps`` (or at all,
        with ``force`` or once stopping)."""
        complete = self.ledger.complete
        if self._ack is None or complete <= self.acked:
            return
        if force or self.stopping or complete >= self.acked + self._every:
            self.acked = complete
            self._ack(complete)

    def close(self):
        self.writer.close()


def ack_report(step):
    """The recorder's acknowledgement of ``step`` (a ``lockstep/report``)."""
    return proto.encode_report(proto.Report(NAME, step, 0, 0, proto.RECORDED))
