"""Message buses the lockstep participants talk through.

A participant only ever calls ``bus.publish(topic, msg)`` and
``bus.subscribe(topic, msg_type, callback)``; which bus it gets decides the process
layout:

* :class:`LocalBus` (this module): every participant in one process, messages handed over
  by reference in publish order, like ROS 2 intra-process communication in a composed
  container. No DDS on the path, so a step costs microseconds.
* ``RosBus`` (:mod:`hdd_sim_ros.lockstep.ros_bus`): one rclpy node per participant, each in
  its own OS process, messages through DDS.

Both deliver the same message objects in the same causal order, so a scenario gives the
same numbers in either layout.
"""
from collections import defaultdict, deque


def resolve(namespace, topic):
    """Fully qualified topic name, as ROS resolves a relative name in ``namespace``."""
    if topic.startswith("/"):
        return topic
    namespace = namespace.rstrip("/")
    return f"{namespace}/{topic}" if namespace else f"/{topic}"


class LocalBus:
    """In-process publish/subscribe with synchronous, FIFO delivery.

    Messages published from inside a callback are queued and delivered after the current
    callback returns, so delivery order equals publish order and recursion stays flat.
    ``taps`` receive every message with its fully qualified topic (the recorder).
    """

    def __init__(self, namespace=""):
        self.namespace = namespace
        self._subscribers = defaultdict(list)
        self._queue = deque()
        self._dispatching = False
        self.taps = []

    def publish(self, topic, msg):
        self._queue.append((topic, msg))
        if self._dispatching:
            return
        self._dispatching = True
        try:
            while self._queue:
                name, message = self._queue.popleft()
                for tap in self.taps:
                    tap(resolve(self.namespace, name), message)
                for callback in self._subscribers.get(name, ()):
                    callback(message)
        finally:
            self._dispatching = False

    def subscribe(self, topic, msg_type, callback, external=False, with_sender=False):
        """``external`` streams (lab hardware) cannot reach an in-process bus; they are refused."""
        if external:
            raise ValueError(f"{topic}: live input from outside the run needs the 'processes' layout")
        self._subscribers[topic].append(callback)

    def resolve(self, topic):
        """Fully qualified name of ``topic`` in this bus's namespace."""
        return resolve(self.namespace, topic)

    def spin(self, timeout_s):
        """Nothing to wait for: delivery already happened inside ``publish``."""
        return None
