"""The launcher blames a node only for a real early exit, not for finishing before the clock.

The CI run of 2026-12-13 failed with "shock_generator exited unexpectedly (exit code 0)": the
run had finished; the participants answered the clock's stop and exited while the clock was
still flushing its publishers to a busy recorder.
"""
import time

import pytest

from hdd_sim_ros import launcher


class FakeProc:
    """Popen stand-in that exits with ``code`` ``after_s`` seconds from creation."""

    def __init__(self, after_s, code=0):
        self.deadline = time.monotonic() + after_s
        self.code = code
        self.returncode = None

    def poll(self):
        if self.returncode is None and time.monotonic() >= self.deadline:
            self.returncode = self.code
        return self.returncode


@pytest.mark.slow
def test_participant_that_stops_before_the_clock_is_not_a_failure():
    procs = {"shock_generator": FakeProc(0.0), launcher.CLOCK: FakeProc(1.0)}
    assert launcher._watch(procs) == ""


def test_participant_that_dies_is_named_at_once():
    procs = {"structural_integrator": FakeProc(0.0, code=-9), launcher.CLOCK: FakeProc(60.0)}
    t0 = time.monotonic()
    reason = launcher._watch(procs)
    assert "structural_integrator exited unexpectedly (killed by SIGKILL)" in reason
    assert time.monotonic() - t0 < 1.0


def test_clean_exit_without_the_clock_finishing_is_named_after_the_wrap_up(monkeypatch):
    monkeypatch.setattr(launcher, "CLOCK_WRAP_UP_S", 0.3)
    procs = {"ramp_contact_monitor": FakeProc(0.0), launcher.CLOCK: FakeProc(60.0)}
    assert "ramp_contact_monitor exited unexpectedly (exit code 0)" in launcher._watch(procs)


def test_clock_without_heartbeat_is_named_stalled(tmp_path, monkeypatch):
    """A clock that stops beating (hung, or SIGSTOP before the state check sees it) stops the run."""
    monkeypatch.setattr(launcher, "CLOCK_WATCHDOG_S", 0.3)
    beat = tmp_path / "beat"
    beat.write_text("12 12000\n")
    procs = {"shock_generator": FakeProc(60.0), launcher.CLOCK: FakeProc(60.0)}
    t0 = time.monotonic()
    reason = launcher._watch(procs, heartbeat=beat)
    assert "lockstep_clock stalled: no heartbeat for" in reason
    assert time.monotonic() - t0 < 2.0


def test_stopped_process_is_named_after_the_grace(monkeypatch):
    import signal
    import subprocess
    monkeypatch.setattr(launcher, "STOPPED_GRACE_S", 0.2)
    sleeper = subprocess.Popen(["sleep", "60"])
    try:
        sleeper.send_signal(signal.SIGSTOP)
        procs = {"ramp_contact_monitor": sleeper, launcher.CLOCK: FakeProc(60.0)}
        assert "ramp_contact_monitor stalled: process stopped (SIGSTOP)" in launcher._watch(procs)
    finally:
        sleeper.kill()
        sleeper.wait()
