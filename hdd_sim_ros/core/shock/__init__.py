"""hdd_sim_ros.core.shock: base-acceleration pulses that drive the op-shock simulation.

During an op-shock the drive's base plate is given a prescribed acceleration
history a(t); the structural model sees it as the inertia load ``-M a(t)`` in
eq. (3.1) of the reference dissertation (section 3.2). The dissertation models
the shock as a half-sine defined by its amplitude and pulse width, positive or
negative (eq. 3.3 relates the pulse width to the excitation frequency,
f = 1 / (2 T_pw)). This module provides that pulse and the other shapes used in
practice:

* :class:`HalfSine` -- ``A sin(pi (t - t0) / T)`` on ``[t0, t0 + T]``;
* :class:`Haversine` -- ``A sin^2(pi (t - t0) / T)`` on ``[t0, t0 + T]``;
* :class:`TabulatedProfile` -- a measured or designed history, interpolated
  piecewise-linearly (:func:`load_profile_csv` reads one from a CSV file);
* :class:`LiveSampleBuffer` -- samples streamed from a lab accelerometer,
  mapped onto simulation time as they arrive, with the stream's own checks: a stamp far
  ahead is rejected without becoming the reference, a gap wider than a limit is a
  :class:`LiveGap` and is not interpolated over unless allowed (:class:`LiveGapError`);
  :func:`stamp_seconds` checks a (sec, nanosec) stamp.

All quantities are SI: time in s, acceleration in m/s^2. Convert G at the edge
with :func:`hdd_sim_ros.units.g_to_m_s2`. The sign convention is the one of the
dissertation: a positive shock (A > 0) moves the disk towards the slider, a
negative shock (A < 0) moves it away.

Modules: :mod:`.pulses` (the analytic pulses and the :class:`Pulse` protocol),
:mod:`.profiles` (tabulated histories and their CSV reader), :mod:`.live` (streamed
samples), :mod:`.checks` (the input checks they share). Everything is importable from
here.

Using a pulse
-------------
Every pulse object is immutable and exposes the same two members (see
:class:`Pulse`):

``acceleration_m_s2(t_s)``
    The base acceleration at simulation time(s) ``t_s``. Vectorized: a float
    gives a float, an ndarray gives an ndarray of the same shape.
``end_s``
    The time after which the pulse is identically zero, so an integrator can
    stop evaluating it (or stop the run after the free-vibration tail).

>>> from hdd_sim_ros.units import g_to_m_s2
>>> shock = HalfSine(amplitude_m_s2=g_to_m_s2(400.0), pulse_width_s=2.0e-3,
...                  start_s=0.5e-3)
>>> round(shock.acceleration_m_s2(1.5e-3) / g_to_m_s2(1.0), 9)  # mid-pulse
400.0
>>> shock.acceleration_m_s2(3.0e-3)  # after the pulse
0.0
>>> shock.end_s
0.0025
"""

from hdd_sim_ros.core.shock.live import LiveGap, LiveGapError, LiveSampleBuffer, stamp_seconds
from hdd_sim_ros.core.shock.profiles import ACCEL_UNITS, TabulatedProfile, load_profile_csv
from hdd_sim_ros.core.shock.pulses import HalfSine, Haversine, Pulse

__all__ = [
    "Pulse",
    "HalfSine",
    "Haversine",
    "TabulatedProfile",
    "load_profile_csv",
    "ACCEL_UNITS",
    "LiveSampleBuffer",
    "LiveGap",
    "LiveGapError",
    "stamp_seconds",
]
