"""``ros2 run hdd_sim_ros bag_recorder``: records every topic of the run's namespace and its
/clock to a rosbag2 bag (split MCAP files, readable at every moment) and acknowledges to the
clock the steps it has written (``lockstep/report``, status ``recorded``); SIGINT/SIGTERM/SIGHUP
close it once what is in flight has been written."""
import importlib
import sys
import time

from hdd_sim_ros.lockstep.protocol import READY, REPORT_TOPIC, Report, encode_report
from hdd_sim_ros.lockstep.ros_bus import LOCKSTEP_QOS
from hdd_sim_ros.nodes._common import NodeProcess, fail, leave_failure, parse_help
from hdd_sim_ros.scenario import ScenarioError

NAME = "bag_recorder"
IGNORED = ("/rosout", "/parameter_events")

ACK_TIMER_S = 0.02
"""A step completed between strides is acknowledged within this long (the clock may be
waiting for it: a paused run, the last steps)."""

DRAIN_IDLE_S = 0.1
"""On stop: write what arrives until nothing has come for this long ..."""

DRAIN_MAX_S = 3.0
"""... or for at most this long."""


def message_class(type_name):
    package, _, name = type_name.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), name)


def drain(proc, recorder, idle_s=DRAIN_IDLE_S, max_s=DRAIN_MAX_S):
    """Handle what is still in flight: spin until ``idle_s`` passes with nothing new written."""
    deadline = time.monotonic() + max_s
    while time.monotonic() < deadline:
        before = recorder.count
        proc.executor.spin_once(timeout_sec=idle_s)
        if recorder.count == before:
            return


def main(args=None):
    argv = parse_help(NAME, __doc__, args)
    proc = NodeProcess(NAME, argv)
    recorder = None
    try:
        from hdd_sim_ros.recorder import SCHEMA, Recorder, ack_report
        namespace = proc.node.get_namespace().rstrip("/")
        try:
            cfg = SCHEMA.parse(proc.params())
            if not cfg["bag_path"]:
                raise ScenarioError("bag_recorder.bag_path: required (-p bag_path:=bags/my_run)")
            recorder = Recorder(cfg["bag_path"], cfg, namespace,
                                ack=lambda step: proc.bus.publish(REPORT_TOPIC, ack_report(step)))
        except ValueError as exc:
            return fail(NAME, exc)
        clock_topic = proc.node.resolve_topic_name("/clock")
        subscribed = set()

        def discover():
            for topic, types in proc.node.get_topic_names_and_types():
                if topic in subscribed or topic in IGNORED or topic.endswith(IGNORED):
                    continue
                if not (topic == clock_topic or (namespace and topic.startswith(namespace + "/")) or not namespace):
                    continue
                subscribed.add(topic)
                proc.node.create_subscription(message_class(types[0]), topic,
                                              lambda msg, t=topic: recorder.record(t, msg), LOCKSTEP_QOS)

        expected = {proc.node.resolve_topic_name(t) for t in cfg["expect_topics"]}

        def ready():
            """Ready once every expected topic is subscribed, so nothing is missed from step 0."""
            if expected <= subscribed:
                proc.bus.publish(REPORT_TOPIC, encode_report(Report(NAME, -1, 0, 0, READY)))

        proc.node.create_timer(0.1, discover)
        discover()
        proc.node.create_timer(0.25, ready)
        proc.node.create_timer(ACK_TIMER_S, lambda: recorder.acknowledge(force=True))
        while not proc.stop:
            proc.executor.spin_once(timeout_sec=0.1)
        drain(proc, recorder)
        return 0
    except Exception as exc:   # its text reaches the launcher; the traceback goes to stderr
        leave_failure(NAME, f"{type(exc).__name__}: {exc}")
        raise
    finally:
        if recorder is not None:
            recorder.close()
        proc.shutdown()


if __name__ == "__main__":
    sys.exit(main())
