"""Progress lines of a long run (DEVELOPERS.md: step, simulated time, ETA): the ETA comes
from the rate since the first step, so a slow start-up (model builds, DDS discovery) does
not inflate it. In-process bus, one participant that is slow on its first step only."""
import math
import time

import pytest

from hdd_sim_ros.lockstep.bus import LocalBus
from hdd_sim_ros.lockstep.clock import ClockConfig, LockstepClock
from hdd_sim_ros.lockstep.participant import ParticipantRuntime, Result


class _SlowStart:
    name, inputs, fields = "p", {}, ("step",)

    def compute(self, tick, inputs):
        time.sleep(0.3 if tick.step == 1 else 0.002)
        return Result((float(tick.step),))

    def commit(self):
        pass

    def outputs(self, t_ns):
        return []


@pytest.mark.slow
def test_eta_leaves_out_the_first_step():
    bus = LocalBus()
    runtime = ParticipantRuntime(_SlowStart(), bus)
    lines = []
    cfg = ClockConfig(("p",), 1000, 1000 * 100, progress_interval_s=0.05)
    clock = LockstepClock(bus, cfg, progress=lambda *a: lines.append(a))
    runtime.announce_ready()
    assert clock.run().ok
    first = lines[0]
    assert first[0] == 1 and math.isnan(first[4])        # only the start-up step: no rate yet
    step, t_ns, duration_ns, wall_s, eta_s = lines[1]
    # ~2 ms a step from here on: the ETA is the remaining steps at that rate, not the
    # start-up-weighted guess (wall_s * remaining / done would be several seconds)
    remaining = (duration_ns - t_ns) / 1000
    assert 0 < eta_s < remaining * 0.02
