"""Per-step completeness of a recorded run: what the recorder acknowledges, what the launcher counts.

A *per-step topic* gets at least one message for every step of the run: ``/clock`` and
the participants' outputs from step 0 (the initial state) on, ``lockstep/tick`` and
``lockstep/data/<participant>`` from step 1 on. Every such message is stamped in the bag
with the simulation time of the step it belongs to (:func:`hdd_sim_ros.lockstep.protocol.message_time_ns`),
so "step k is in the bag" means "every per-step topic has a message stamped t_k".

1. The recorder feeds a :class:`StepLedger` with what it has written; ``ledger.complete`` is
   the last step k such that every per-step topic has a message for every step up to k.
   That is what it acknowledges to the clock (``lockstep/report``, status ``recorded``).
2. The clock reports its step times compactly as ``segments``: ``[(dt_ns, count), ...]``
   from t = 0 (:func:`step_times_ns` expands them).
3. After the run, :func:`check_bag` counts the bag itself (timestamps only, nothing
   deserialised) against the clock's steps and names the first gap.

No rclpy here.
"""
from collections import deque
from dataclasses import dataclass, field



def step_times_ns(segments):
    """[t_0 = 0, t_1, ..., t_N] in ns from the clock's ``segments`` ``[(dt_ns, count), ...]``."""
    times = [0]
    t = 0
    for dt_ns, count in segments:
        for _ in range(int(count)):
            t += int(dt_ns)
            times.append(t)
    return times


class StepLedger:
    """Which steps the recorder has written on every per-step topic.

    Parameters
    ----------
    step_topics : dict
        Fully qualified per-step topic -> its first step (0 or 1, see module docstring).

    The time of each step is learnt from the ticks (:meth:`note_tick`); a message whose time
    is not known yet waits until its tick is noted. Messages of one topic may come in any
    order; a step counts once every per-step topic has it.
    """

    def __init__(self, step_topics):
        self.first = dict(step_topics)
        self._done = {topic: first - 1 for topic, first in self.first.items()}
        self._ahead = {topic: set() for topic in self.first}
        self._step_of = {0: 0}          # t_ns -> step, for the steps not yet complete
        self._times = deque([(0, 0)])   # (t_ns, step) in step order, to forget old steps
        self._pending = {}              # t_ns -> topics written before the time's tick
        self.complete = min(self._done.values()) if self._done else -1

    def __contains__(self, topic):
        return topic in self.first

    def step_of(self, t_ns):
        """The step at simulation time ``t_ns`` if its tick was noted (and it is recent), else None."""
        return self._step_of.get(t_ns)

    def note_tick(self, step, t_ns):
        """Step ``step`` ends at ``t_ns`` (from the first tick of an attempt at it). A step the
        clock retried with a smaller dt ends at its new time; the abandoned time may be a later
        step's, so the newest tick names the step of a time."""
        if self._step_of.get(t_ns) == step:
            return
        self._step_of[t_ns] = step
        self._times.append((t_ns, step))
        for topic in self._pending.pop(t_ns, ()):
            self._mark(topic, step)
        self._update()

    def note(self, topic, t_ns):
        """A message of per-step ``topic`` stamped ``t_ns`` is written."""
        step = self._step_of.get(t_ns)
        if step is None:
            self._pending.setdefault(t_ns, []).append(topic)
            return
        self._mark(topic, step)
        self._update()

    def _mark(self, topic, step):
        done = self._done[topic]
        if step == done + 1:
            ahead = self._ahead[topic]
            done += 1
            while done + 1 in ahead:
                done += 1
                ahead.discard(done)
            self._done[topic] = done
        elif step > done + 1:
            self._ahead[topic].add(step)

    def _update(self):
        complete = min(self._done.values()) if self._done else -1
        if complete != self.complete:
            self.complete = complete
            times = self._times
            while len(times) > 1 and times[0][1] < complete:   # keep the complete step's own time
                t_ns, step = times.popleft()
                if self._step_of.get(t_ns) == step:   # an abandoned attempt's time may be a later step's now
                    del self._step_of[t_ns]


@dataclass(frozen=True)
class BagCheck:
    """What the bag holds against the clock's steps.

    ``complete``: last step k such that every per-step topic has every step up to k
    (-1: not even the initial state); ``steps``: the clock's step count; ``missing``:
    per-step topic -> number of the clock's steps it lacks; ``first_gap``: (step, t_ns,
    topics lacking it) of the first missing step, or None.
    """

    complete: int
    steps: int
    missing: dict = field(default_factory=dict)
    first_gap: tuple = None

    @property
    def ok(self):
        return self.first_gap is None

    def describe(self):
        """One line for the user."""
        if self.ok:
            return f"bag complete: steps 0..{self.steps} on every per-step topic"
        step, t_ns, topics = self.first_gap
        lost = ", ".join(f"{topic} ({n})" for topic, n in sorted(self.missing.items()) if n)
        return (f"bag incomplete: step {step} (t = {t_ns * 1e-9:.9g} s) missing on {', '.join(topics)}; "
                f"complete up to step {self.complete} of {self.steps}; steps missing per topic: {lost}")


def check_bag(bag_path, step_topics, segments):
    """Count the bag's messages per per-step topic against the clock's steps.

    Parameters
    ----------
    bag_path : str or os.PathLike
        Bag folder.
    step_topics : dict
        Fully qualified per-step topic -> first step (0 or 1).
    segments : sequence of (dt_ns, count)
        The clock's steps (:func:`step_times_ns`).

    Returns
    -------
    BagCheck

    Raises
    ------
    hdd_sim_ros.bag.reader.BagReadError
        The bag is missing or unreadable.
    """
    from hdd_sim_ros.bag.reader import open_bag
    times = step_times_ns(segments)
    steps = len(times) - 1
    with open_bag(bag_path) as bag:
        present = {topic: set() for topic in step_topics}
        wanted = [topic for topic in step_topics if topic in bag.topics]
        for topic, t_ns in bag.timestamps(wanted):
            present[topic].add(t_ns)
    missing, first_missing = {}, {}
    for topic, first in step_topics.items():
        have = present[topic]
        lacking = [k for k in range(first, steps + 1) if times[k] not in have]
        missing[topic] = len(lacking)
        first_missing[topic] = lacking[0] if lacking else steps + 1
    gap = min(first_missing.values(), default=steps + 1)
    if gap > steps:
        return BagCheck(steps, steps, missing)
    topics = sorted(topic for topic, k in first_missing.items() if k == gap)
    return BagCheck(gap - 1, steps, missing, (gap, times[gap], tuple(topics)))
