"""The clock's step size after a cut: a stretch that needs small steps starts each step from
the size that converged and grows back by doubling (lockstep/clock.py, next_dt_ns), instead of
retrying every step from the full dt (a near-contact crush took ~26 exchanges per step)."""
from conftest import StandInParticipant
from hdd_sim_ros.lockstep.bus import LocalBus
from hdd_sim_ros.lockstep.clock import ClockConfig, LockstepClock, next_dt_ns
from hdd_sim_ros.bag.completeness import step_times_ns


def _run(limit_ns=125, t0_ns=10_000, t1_ns=20_000, duration_ns=40_000):
    bus = LocalBus("/t")
    clock = LockstepClock(bus, ClockConfig(("stiff",), 1000, duration_ns, step_timeout_s=1.0,
                                           progress_interval_s=100.0))
    # cuts any attempt longer than limit_ns whose end lies in [t0_ns, t1_ns)
    stiff = StandInParticipant(bus, "stiff", cut=lambda tick: t0_ns <= tick.t_ns < t1_ns and tick.dt_ns > limit_ns)
    clock._ready.add("stiff")
    result = clock.run()
    assert result.ok, result.reason
    return result, stiff


def test_steps_after_a_cut_start_from_the_size_that_converged_and_double_back():
    result, stiff = _run()
    times = step_times_ns(result.segments)
    sizes = [b - a for a, b in zip(times, times[1:])]
    inside = [d for t, d in zip(times[1:], sizes) if 10_000 < t < 20_000]
    assert set(inside) == {125}                      # the whole stiff stretch at the size that works
    after = [d for t, d in zip(times[1:], sizes) if t >= 20_000]
    assert after[:4] == [250, 500, 1000, 1000]       # doubling back to the base dt once it lifts
    assert times[-1] == 40_000
    # attempts: one halving series (1000, 500, 250, 125) into the stretch, then one failed
    # doubling per step inside it, never the full dt again
    steps = len(sizes)
    assert stiff.attempts <= 2 * steps + 4, (stiff.attempts, steps)


def test_next_dt_rule():
    assert next_dt_ns(1000, 1000, False, False) == (1000, False)
    assert next_dt_ns(1000, 125, True, False) == (125, True)       # converged after halving: keep it
    assert next_dt_ns(1000, 125, False, True) == (250, True)       # converged at once: double
    assert next_dt_ns(1000, 500, False, True) == (1000, False)     # back at the base
    assert next_dt_ns(1000, 100, False, False, [100]) == (100, False)   # a dt_max request: as asked
    assert next_dt_ns(1000, 100, False, False) == (1000, False)    # ... and back at once when it lifts


def test_each_finished_steps_clock_goes_out_before_the_next_tick():
    """The next tick makes the participants publish the finished step's outputs; a clock killed
    between its two publishes must leave no output newer than the bag's last /clock (CI saw an
    output at 106 us over a last /clock of 105 us when the tick went first)."""
    from hdd_sim_ros.lockstep import protocol as proto
    bus = LocalBus("/t")
    clock = LockstepClock(bus, ClockConfig(("stiff",), 1000, 5000, step_timeout_s=1.0, progress_interval_s=100.0))
    StandInParticipant(bus, "stiff")
    clock._ready.add("stiff")
    seen = []   # ("clock", t_ns) and ("tick", step, t_ns, dt_ns) in publish order

    def tap(topic, msg):
        if topic.endswith("/clock"):
            seen.append(("clock", msg.clock.sec * 10**9 + msg.clock.nanosec))
        elif topic.endswith(proto.TICK_TOPIC):
            tick = proto.decode_tick(msg)
            seen.append(("tick", tick.step, tick.t_ns, tick.dt_ns))

    bus.taps.append(tap)
    assert clock.run().ok
    last_clock_ns = None
    for event in seen:
        if event[0] == "clock":
            last_clock_ns = event[1]
        else:   # a tick for the step ending at t_ns starts from t_ns - dt_ns: that step's /clock is out
            _, step, t_ns, dt_ns = event
            assert last_clock_ns == t_ns - dt_ns, (event, last_clock_ns)
