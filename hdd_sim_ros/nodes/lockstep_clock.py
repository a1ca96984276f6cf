"""``ros2 run hdd_sim_ros lockstep_clock``: owns simulated time, publishes /clock, advances the
participants in lockstep; services lockstep/start, lockstep/pause, lockstep/advance and
lockstep/stop (std_srvs/Trigger) for lab tools."""
import os
import sys
import time

import yaml
from std_srvs.srv import Trigger

from hdd_sim_ros.lockstep.clock import LockstepClock, clock_config
from hdd_sim_ros.lockstep.protocol import TICK_TOPIC
from hdd_sim_ros.nodes._common import NodeProcess, fail, leave_failure, parse_help

NAME = "lockstep_clock"


def _services(node, clock, advance_steps):
    def handler(action):
        def callback(request, response):
            action()
            response.success = True
            response.message = f"step {clock.step}, t = {clock.t_ns * 1e-9:.9g} s"
            return response
        return callback

    def start():
        clock.paused, clock.budget = False, None

    def pause():
        clock.paused = True

    def advance():
        clock.paused, clock.budget = False, (clock.budget or 0) + advance_steps

    def stop():
        clock.stop_requested = True

    for name, action in (("start", start), ("pause", pause), ("advance", advance), ("stop", stop)):
        node.create_service(Trigger, f"lockstep/{name}", handler(action))


def _apply_live(clock, changed):
    """A live parameter set mid-run (checked by the schema already) takes effect at the next step."""
    import dataclasses
    live = {p.name: p.value for p in changed if p.name in ("real_time_factor", "progress_interval_s")}
    if live:
        clock.config = dataclasses.replace(clock.config, **live)


HEARTBEAT_INTERVAL_S = 0.25
"""How often the clock rewrites its heartbeat file (the launcher's watchdog reads its age)."""


def heartbeat(path, interval_s=HEARTBEAT_INTERVAL_S):
    """A ``beat(step, t_ns)`` that rewrites ``path`` with "step t_ns" at most every ``interval_s``."""
    if not path:
        return None
    last = [float("-inf")]

    def beat(step, t_ns):
        now = time.monotonic()
        if now - last[0] >= interval_s:
            last[0] = now
            try:
                with open(path, "w") as fh:
                    fh.write(f"{step} {t_ns}\n")
            except OSError:
                pass
    return beat


def write_result(path, result):
    """The clock's result as YAML (read by the launcher), written whole or not at all."""
    tmp = f"{path}.tmp"
    with open(tmp, "w") as fh:
        yaml.safe_dump({"ok": result.ok, "steps": result.steps, "t_ns": result.t_ns,
                        "wall_time_s": result.wall_time_s, "reason": result.reason, "exit_code": result.exit_code,
                        "recorded_step": result.recorded_step,
                        "segments": [list(s) for s in result.segments]}, fh)
    os.replace(tmp, path)


def main(args=None):
    argv = parse_help(NAME, __doc__, args)
    proc = NodeProcess(NAME, argv)
    try:
        try:
            config, params = clock_config(proc.params())
        except ValueError as exc:
            return fail(NAME, exc)
        from rosgraph_msgs.msg import Clock
        from std_msgs.msg import Int64MultiArray
        proc.bus.advertise("clock", Clock)  # the recorder waits until it sees every topic
        proc.bus.advertise(TICK_TOPIC, Int64MultiArray)
        clock = LockstepClock(proc.bus, config, heartbeat=heartbeat(params["heartbeat_path"]))
        clock.heartbeat(0, 0)
        clock.paused = not params["autostart"]
        proc.node.add_post_set_parameters_callback(lambda changed: _apply_live(clock, changed))
        _services(proc.node, clock, params["advance_steps"])
        original_spin = proc.bus.spin

        def spin(timeout_s):
            if proc.stop:
                clock.stop_requested = True
            original_spin(timeout_s)
        proc.bus.spin = spin
        result = clock.run()
        if params["result_path"]:   # before the flush: the recorder has acknowledged the run already
            write_result(params["result_path"], result)
        proc.flush(beat=lambda: clock.heartbeat(clock.step, clock.t_ns))
        if not result.ok:
            return fail(NAME, result.reason, result.exit_code)
        return 0
    except Exception as exc:   # its text reaches the launcher; the traceback goes to stderr
        leave_failure(NAME, f"{type(exc).__name__}: {exc}")
        raise
    finally:
        proc.shutdown()


if __name__ == "__main__":
    sys.exit(main())
