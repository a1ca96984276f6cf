"""RosBus: the lockstep bus over DDS, one rclpy node per participant process.

Waiting: within :func:`poll_window_s` of its last message in or out, a node polls its
executor (yielding the CPU between polls) instead of sleeping in it, as long as its
messages usually arrive within that window (running mean of its waits). On this project's
VMs a sleeping thread takes 50-100 us to wake, and a lockstep step is a chain of such
wake-ups (tick -> participants -> clock); polling the short gaps keeps the chain hot
(bench/lockstep_overhead.py: ~1.5 -> ~1.0 ms per step with four participants), while a node
whose waits are long (a participant idle while others compute) sleeps and leaves the CPU to
them. Results do not depend on it: it only changes when a node looks at what has arrived.
"""
import os
import time

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from hdd_sim_ros.lockstep.protocol import HISTORY_DEPTH

SENSOR_QOS = QoSProfile(depth=1000, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.BEST_EFFORT,
                        durability=DurabilityPolicy.VOLATILE)
"""External sensor streams (a lab accelerometer): matches reliable and best-effort publishers."""

LOCKSTEP_QOS = QoSProfile(
    depth=HISTORY_DEPTH,
    history=HistoryPolicy.KEEP_LAST,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
"""Reliable, latched history: a peer that matches late still gets everything since start."""

SENDER_POLL_S = 0.01
"""A sender-aware subscription also takes on this timer what arrived after its wake-up."""

GAP_SMOOTHING = 0.1
"""Weight of the newest wait in the running mean that decides whether polling pays."""

POLL_ENV = "HDD_SIM_POLL_US"
DEFAULT_POLL_US = 2000.0
"""Poll window after the last message (us); ``HDD_SIM_POLL_US=0`` always sleeps."""


def poll_window_s(environ=os.environ):
    """The poll window in s from ``HDD_SIM_POLL_US`` (default :data:`DEFAULT_POLL_US`)."""
    raw = environ.get(POLL_ENV, "").strip()
    if not raw:
        return DEFAULT_POLL_US * 1e-6
    try:
        value = float(raw)
    except ValueError:
        value = -1.0
    if not value >= 0 or value == float("inf"):
        raise ValueError(f"{POLL_ENV}={raw!r}: need a number of microseconds >= 0 "
                         f"(0 = never poll; default {DEFAULT_POLL_US:g})")
    return value * 1e-6


class RosBus:
    """Publish/subscribe through an rclpy node; ``spin`` runs its executor."""

    def __init__(self, node, executor, poll_s=None):
        self.node = node
        self.executor = executor
        self.namespace = node.get_namespace()
        self.poll_s = poll_window_s() if poll_s is None else float(poll_s)
        self._publishers = {}
        self._received = 0
        self._last_activity = 0.0
        self._gap_s = 0.0   # running mean of the wait from the last activity to a message
        self._closers = []

    def publishers(self, topic):
        """``{publisher GID text: node}`` of every publisher on ``topic``, as discovery sees it."""
        from hdd_sim_ros.lockstep.sender_aware import gid_text
        return {gid_text(info.endpoint_gid): f"{info.node_namespace.rstrip('/')}/{info.node_name}"
                for info in self.node.get_publishers_info_by_topic(topic)}

    def resolve(self, topic):
        """Fully qualified name of ``topic`` in this node's namespace."""
        return self.node.resolve_topic_name(topic)

    def close(self):
        """Release what is not the node's own (before the node is destroyed)."""
        for close in self._closers:
            close()
        self._closers = []

    def publish(self, topic, msg):
        pub = self._publishers.get(topic)
        if pub is None:
            pub = self._publishers[topic] = self.node.create_publisher(type(msg), topic, LOCKSTEP_QOS)
        pub.publish(msg)
        self._last_activity = time.perf_counter()

    def advertise(self, topic, msg_type):
        """Create the publisher ahead of time so peers discover it before the run starts."""
        if topic not in self._publishers:
            self._publishers[topic] = self.node.create_publisher(msg_type, topic, LOCKSTEP_QOS)

    def subscribe(self, topic, msg_type, callback, external=False, with_sender=False):
        """``external``: a stream from outside the run (lab hardware), subscribed best-effort;
        ``with_sender``: ``callback(msg, publisher_gid)`` (:mod:`.sender_aware`; the normal
        subscription only wakes the node, a timer takes what comes after it)."""
        if with_sender:
            from hdd_sim_ros.lockstep.sender_aware import SenderAwareReader
            reader = SenderAwareReader(self.node, msg_type, topic, SENSOR_QOS if external else LOCKSTEP_QOS)
            self._closers.append(reader.close)

            def deliver(_wake=None, tagged=callback):
                for msg, gid in reader.take_all():
                    tagged(msg, gid)
            self.node.create_timer(SENDER_POLL_S, deliver)
            callback, external = deliver, True

        def counted(msg):
            now = time.perf_counter()
            if self._last_activity:
                self._gap_s += GAP_SMOOTHING * (now - self._last_activity - self._gap_s)
            self._received += 1
            self._last_activity = now
            callback(msg)
        self.node.create_subscription(msg_type, topic, counted, SENSOR_QOS if external else LOCKSTEP_QOS)

    def spin(self, timeout_s):
        """Handle what has arrived, waiting up to ``timeout_s`` for something: by polling
        while within ``poll_s`` of the last activity if messages usually come that soon
        (module docstring), else asleep."""
        hot_until = self._last_activity + self.poll_s
        if self._gap_s < self.poll_s and time.perf_counter() < hot_until:
            received = self._received
            while True:
                self.executor.spin_once(timeout_sec=0)
                if self._received != received:
                    return
                if time.perf_counter() >= hot_until:
                    break
                os.sched_yield()
        self.executor.spin_once(timeout_sec=timeout_s)
