"""Shared plumbing of the thin node wrappers: argument help, ROS start-up, clean exit."""
import argparse
import faulthandler
import os
import signal
import sys
import time

import rclpy
from rclpy.experimental import EventsExecutor
from rclpy.signals import SignalHandlerOptions

from hdd_sim_ros.lockstep.ros_bus import RosBus

DDS_TRANSPORTS = "UDPv4"
"""Fast DDS transports of the project's nodes unless ``FASTDDS_BUILTIN_TRANSPORTS`` is set:
UDPv4 only, without shared memory. UDP runs on every interface, loopback between the
processes of one host and the network between hosts (multicast discovery as by default;
test/test_hosts.py runs one graph over three network namespaces on a bridge). On one host
it is as fast or faster per lockstep step than the default (shared memory + UDP;
bench/lockstep_overhead.py: ~1.0 vs ~1.0-2.1 ms median, steadier) and leaves no /dev/shm
segments behind when a node is killed; other ROS tools still connect over UDP."""

SHUTDOWN_WATCHDOG_S = 5.0
"""Longest a node's ROS teardown may take before the process is ended (exit code 1)."""


LAUNCHER_ENV = "HDD_SIM_LAUNCHER_PID"
"""Set by the launcher to its pid: its nodes stop (SIGTERM) when it dies, however it dies."""


def die_with_launcher(proc):
    """Ask the kernel for SIGTERM when the launcher dies (PR_SET_PDEATHSIG, Linux); if it is
    gone already, stop at once."""
    launcher = os.environ.get(LAUNCHER_ENV)
    if not launcher:
        return
    try:
        import ctypes
        ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGTERM))   # 1 = PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        return
    if os.getppid() != int(launcher):
        proc.stop = True


def parse_help(name, description, argv):
    """Answer --help without starting ROS; return argv for rclpy."""
    argv = list(sys.argv if argv is None else argv)
    ros_args = argv[argv.index("--ros-args"):] if "--ros-args" in argv else []
    own = argv[1:len(argv) - len(ros_args)] if ros_args else argv[1:]
    parser = argparse.ArgumentParser(
        prog=name, description=description,
        epilog="Parameters come from a scenario file: --ros-args --params-file config/scenarios/default_shock.yaml "
               "[-r __ns:=/my_run] [-p NAME:=VALUE]")
    parser.parse_args(own)
    return argv


class NodeProcess:
    """One rclpy node with its executor and bus; SIGINT/SIGTERM/SIGHUP set ``stop``."""

    def __init__(self, name, argv):
        os.environ.setdefault("FASTDDS_BUILTIN_TRANSPORTS", DDS_TRANSPORTS)
        rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
        self.stop = False
        signal.signal(signal.SIGINT, self._on_signal)
        signal.signal(signal.SIGTERM, self._on_signal)
        signal.signal(signal.SIGHUP, self._on_signal)
        die_with_launcher(self)
        faulthandler.register(signal.SIGUSR1)  # `kill -USR1 <pid>` prints every thread's stack (stuck node)
        from hdd_sim_ros.nodes.parameters import SchemaNode
        from hdd_sim_ros.schemas import node_schemas
        try:   # parameters declared from the node's schema (nodes/parameters.py), checked on every set
            self.node = SchemaNode(name, node_schemas()[name], argv)
        except ValueError as exc:   # a parameter file's value of the wrong type or out of range
            rclpy.try_shutdown()
            raise SystemExit(fail(name, exc)) from None
        self.executor = EventsExecutor()
        self.executor.add_node(self.node)
        try:
            self.bus = RosBus(self.node, self.executor)
        except ValueError as exc:   # a bad HDD_SIM_POLL_US
            raise SystemExit(f"{name}: {exc}") from None

    def _on_signal(self, signum, frame):
        self.stop = True

    def params(self):
        """The node's parameters that have a value (those without are the schema's to default)."""
        return {k: v.value for k, v in self.node.get_parameters_by_prefix("").items() if v.value is not None}

    def flush(self, timeout_s=0.5, beat=None):
        """Wait until peers acknowledged what we published (before the process exits);
        ``beat()`` between publishers (the clock's heartbeat)."""
        from rclpy.duration import Duration
        for pub in self.node.publishers:
            if beat is not None:
                beat()
            try:
                pub.wait_for_all_acked(Duration(seconds=timeout_s))
            except Exception:  # a publisher without reliable readers: nothing to wait for
                pass

    def shutdown(self):
        """Tear the node down; a teardown that hangs ends the process after
        :data:`SHUTDOWN_WATCHDOG_S` with exit code 1 and every thread's stack on stderr.

        Fast DDS 2.14 can busy-wait for ever in ``delete_participant`` (its ``set_listener``
        waits for an in-flight discovery callback; seen here when peers leave at the same
        moment, cf. eProsima/Fast-DDS#6513) with the GIL held, so only faulthandler's C
        watchdog thread can end it."""
        faulthandler.dump_traceback_later(SHUTDOWN_WATCHDOG_S, exit=True)
        self.executor.shutdown(timeout_sec=0.1)
        self.bus.close()
        self.node.destroy_node()
        rclpy.try_shutdown()
        faulthandler.cancel_dump_traceback_later()


FAILURE_ENV = "HDD_SIM_FAILURE_DIR"
"""Folder (set by the launcher) where a failing node leaves ``<name>.failure``: its own error
text, so the user reads it in the run's summary, not only "exited with code 1"."""


def leave_failure(name, message):
    """Write ``message`` (one line) to ``$HDD_SIM_FAILURE_DIR/<name>.failure`` if set."""
    folder = os.environ.get(FAILURE_ENV)
    if not folder:
        return
    try:
        with open(os.path.join(folder, f"{name}.failure"), "w") as fh:
            fh.write(" ".join(str(message).split()) + "\n")
    except OSError:
        pass


def fail(name, message, code=2):
    print(f"{name}: {message}", file=sys.stderr, flush=True)
    leave_failure(name, message)
    return code


FAILED_WAIT_S = 3.0
"""A participant that failed stays up this long at most, until the clock announces the stop:
the clock then has its error report, and the run ends with the participant's own reason
rather than the launcher's "node exited"."""


def _await_stop(proc):
    from hdd_sim_ros.lockstep import protocol as proto
    stopped = []
    proc.bus.subscribe(proto.TICK_TOPIC, proto.Int64MultiArray,
                       lambda msg: stopped.append(proto.decode_tick(msg).command == proto.CMD_STOP))
    deadline = time.monotonic() + FAILED_WAIT_S
    while not any(stopped) and not proc.stop and time.monotonic() < deadline:
        proc.bus.spin(0.05)


def run_participant(component_cls, argv=None):
    """main() of a lockstep participant node (shock generator, integrator, ramp monitor)."""
    from hdd_sim_ros.lockstep.participant import ParticipantRuntime
    from hdd_sim_ros.lockstep.protocol import DATA_PREFIX, REPORT_TOPIC
    name = component_cls.name
    argv = parse_help(name, (component_cls.__doc__ or "").strip(), argv)
    proc = NodeProcess(name, argv)
    try:
        try:
            component = component_cls(proc.params())
        except (ValueError, OSError) as exc:
            return fail(name, exc)
        from diagnostic_msgs.msg import DiagnosticStatus
        from std_msgs.msg import Float64MultiArray
        proc.bus.advertise(REPORT_TOPIC, DiagnosticStatus)
        proc.bus.advertise(DATA_PREFIX + name, Float64MultiArray)
        from hdd_sim_ros.participants import output_types
        for topic, msg_type in output_types(component):
            proc.bus.advertise(topic, msg_type)
        runtime = ParticipantRuntime(component, proc.bus)
        proc.node.create_timer(0.25, runtime.announce_ready)
        poll_s = getattr(component, "poll_s", 0.0)
        if poll_s:   # a component that waits on something outside the run (live input) polls
            proc.node.create_timer(poll_s, lambda: (component.poll(), runtime.retry()))
        runtime.announce_ready()
        while not runtime.finished and not proc.stop:
            proc.bus.spin(0.1)
        if runtime.failed:
            _await_stop(proc)
        proc.flush()
        if runtime.failed:
            leave_failure(name, runtime.failure)
            return 1
        return 0
    except Exception as exc:   # anything else: its text reaches the launcher, the traceback stderr
        leave_failure(name, f"{type(exc).__name__}: {exc}")
        raise
    finally:
        proc.shutdown()
