r"""Exact response of an undamped oscillator to a half-sine base acceleration.

This is the reference solution used to validate the Newmark time integrator
and to draw shock response spectra (SRS). A single-degree-of-freedom
oscillator of natural frequency ``f_n`` sits on a base that undergoes the
half-sine acceleration of :class:`hdd_sim_ros.core.shock.HalfSine`. Its
relative displacement ``z`` (mass minus base) obeys

.. math::

    \ddot z + \omega^2 z = -a(t), \qquad
    a(t) = A \sin(\Omega t) \ \text{on}\ [0, T],\ 0 \ \text{otherwise},

with :math:`\Omega = \pi / T`, :math:`\omega = 2 \pi f_n` and
:math:`z(0) = \dot z(0) = 0`. Write :math:`r = \Omega/\omega = 1/(2 f_n T)`.
Resonance (:math:`\Omega = \omega`) is at :math:`f_n T = 1/2`.

Units: s, Hz, m/s^2, m. The derivation of every formula is given in the
docstrings below; the results agree with the classical half-sine pulse
response of C. M. Harris and A. G. Piersol, *Harris' Shock and Vibration
Handbook*, 5th ed., McGraw-Hill, 2002, chapter 8.

Numerical form
--------------
The textbook expressions divide by :math:`\omega^2 - \Omega^2` and lose all
accuracy near resonance. Every formula here is rewritten with sum-to-product
identities into products of bounded factors and the normalized sinc,
``np.sinc(x) = sin(pi x)/(pi x)``, which is smooth through ``x = 0``. The same
expression is therefore exact at resonance (it reduces to the limit form) and
accurate to rounding error arbitrarily close to it.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "half_sine_relative_displacement",
    "half_sine_peak_relative_displacement",
    "half_sine_srs",
]


def _positive(name: str, value, owner: str) -> float:
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{owner}: {name} must be a real number, got "
                         f"{value!r}") from None
    if not math.isfinite(out) or out <= 0.0:
        raise ValueError(f"{owner}: {name} must be finite and > 0, got "
                         f"{out!r}")
    return out


def _finite(name: str, value, owner: str) -> float:
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{owner}: {name} must be a real number, got "
                         f"{value!r}") from None
    if not math.isfinite(out):
        raise ValueError(f"{owner}: {name} must be finite, got {out!r}")
    return out


def _forced_state(t: np.ndarray, omega: float, big_omega: float,
                  amplitude: float):
    r"""Displacement and velocity during the pulse, ``0 <= t <= T``.

    With :math:`\sigma = \omega + \Omega` and :math:`\delta = (\omega -
    \Omega)/2`,

    .. math::

        z  &= -\frac{A}{\sigma}\Big[\frac{\sin\omega t}{\omega}
               - \cos\frac{\sigma t}{2}\; t\,\mathrm{sinc}
               \frac{\delta t}{\pi}\Big], \\
        \dot z &= -\frac{A\Omega}{\sigma}\,\sin\frac{\sigma t}{2}\;
               t\,\mathrm{sinc}\frac{\delta t}{\pi},

    obtained from the textbook form (see
    :func:`half_sine_relative_displacement`) with
    :math:`\sin\Omega t - \sin\omega t = -2\cos(\sigma t/2)\sin(\delta t)`,
    :math:`\cos\Omega t - \cos\omega t = 2\sin(\sigma t/2)\sin(\delta t)` and
    :math:`2\sin(\delta t)/(\omega - \Omega) = t\,\mathrm{sinc}(\delta t/\pi)`.
    """
    sigma = omega + big_omega
    delta = 0.5 * (omega - big_omega)
    t_sinc = t * np.sinc(delta * t / np.pi)
    z = -amplitude / sigma * (np.sin(omega * t) / omega
                              - np.cos(0.5 * sigma * t) * t_sinc)
    v = -amplitude * big_omega / sigma * np.sin(0.5 * sigma * t) * t_sinc
    return z, v


def half_sine_relative_displacement(t_s, fn_hz: float, pulse_width_s: float,
                                    amplitude_m_s2: float) -> np.ndarray:
    r"""Exact relative-displacement history ``z(t)`` of the oscillator.

    Derivation
    ----------
    *During the pulse* (:math:`0 \le t \le T`): the particular solution of
    :math:`\ddot z + \omega^2 z = -A\sin\Omega t` is
    :math:`C\sin\Omega t` with :math:`C = -A/(\omega^2 - \Omega^2)`; adding
    :math:`B\sin\omega t` with :math:`B = -C\Omega/\omega` satisfies
    :math:`z(0) = \dot z(0) = 0`:

    .. math::

        z(t) = -\frac{A}{\omega^2 - \Omega^2}
               \Big(\sin\Omega t - \frac{\Omega}{\omega}\sin\omega t\Big).

    At resonance (:math:`\Omega = \omega`) l'Hopital in :math:`\Omega` gives
    :math:`z(t) = \frac{A}{2\omega^2}(\omega t\cos\omega t - \sin\omega t)`.
    Both are evaluated through the single, resonance-safe expression of
    ``_forced_state`` (module docstring, "Numerical form").

    *After the pulse* (:math:`t > T`): free vibration from the state at T,

    .. math::

        z(t) = z(T)\cos\omega(t - T) + \frac{\dot z(T)}{\omega}
               \sin\omega(t - T).

    Before the pulse (:math:`t < 0`) the oscillator is at rest, z = 0.

    Parameters
    ----------
    t_s : float or array_like
        Time(s) in s since the pulse start, any shape, finite.
    fn_hz : float
        Natural frequency f_n in Hz (> 0).
    pulse_width_s : float
        Half-sine duration T in s (> 0).
    amplitude_m_s2 : float
        Signed peak base acceleration A in m/s^2.

    Returns
    -------
    ndarray
        Relative displacement z in m, same shape as ``t_s`` (0-d for a scalar).
        For A > 0 the mass lags the base, so z starts negative.

    Raises
    ------
    ValueError
        If ``fn_hz`` or ``pulse_width_s`` is not finite and positive, or
        ``amplitude_m_s2`` or any time is not finite.
    """
    owner = "half_sine_relative_displacement"
    fn = _positive("fn_hz", fn_hz, owner)
    width = _positive("pulse_width_s", pulse_width_s, owner)
    amplitude = _finite("amplitude_m_s2", amplitude_m_s2, owner)
    try:
        t = np.asarray(t_s, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{owner}: t_s must be a float or an array of floats "
                         f"(s), got {t_s!r}") from None
    if not np.all(np.isfinite(t)):
        raise ValueError(f"{owner}: t_s must be finite")

    omega = 2.0 * np.pi * fn
    big_omega = np.pi / width
    z_pulse, _ = _forced_state(np.clip(t, 0.0, width), omega, big_omega,
                               amplitude)
    z_end, v_end = _forced_state(np.float64(width), omega, big_omega,
                                 amplitude)
    tau = np.maximum(t - width, 0.0)
    z_free = z_end * np.cos(omega * tau) + v_end / omega * np.sin(omega * tau)
    z = np.where(t <= width, z_pulse, z_free)
    return np.where(t < 0.0, 0.0, z)


def _peak_amplification(fn_t: float) -> float:
    r"""Maximax ``max_t |z| * omega^2 / |A|`` as a function of ``f_n T``.

    See :func:`half_sine_peak_relative_displacement` for the derivation; here
    :math:`x = f_n T` and :math:`r = 1/(2x)`.
    """
    x = fn_t
    r = 1.0 / (2.0 * x)
    # Pulse end, z(T) w^2/A = r sin(pi/r)/(1 - r^2) = -pi/(1+r) sinc((1-r)/r).
    candidates = [math.pi / (1.0 + r) * abs(np.sinc((1.0 - r) / r))]

    # Interior extrema, family 1: t_k = 2 pi k/(w + W), admissible for
    # k <= x + 1/2; value pi k/(1+r) |sinc(k (1-r)/(1+r))|, which equals
    # |sin(2 pi k r/(1+r))|/|1-r|. Its phase W t_k = 2 pi k/(2x+1) lies in
    # (0, pi], so the largest value is at an integer next to the k where the
    # phase is pi/2, k* = (2x+1)/4.
    k_max = math.floor(x + 0.5)
    k_star = (2.0 * x + 1.0) / 4.0
    for k in {math.floor(k_star), math.ceil(k_star)}:
        if 1 <= k <= k_max:
            candidates.append(math.pi * k / (1.0 + r)
                              * abs(np.sinc(k * (1.0 - r) / (1.0 + r))))

    # Family 2: t_k = 2 pi k/(w - W) (w > W), admissible for k <= x - 1/2;
    # value |sin(2 pi k r/(1-r))|/(1+r), phase 2 pi k/(2x-1) in (0, pi],
    # largest next to k** = (2x-1)/4. (Never above family 1; kept so the
    # maximum is taken over every stationary point.)
    k_max = math.floor(x - 0.5)
    k_star = (2.0 * x - 1.0) / 4.0
    for k in {math.floor(k_star), math.ceil(k_star)}:
        if 1 <= k <= k_max:
            candidates.append(abs(math.sin(2.0 * math.pi * k * r / (1.0 - r)))
                              / (1.0 + r))

    # Residual amplitude after the pulse:
    # 2 r |cos(pi/(2r))|/|1-r^2|
    #   = pi/(1+r) |sin(pi (1+r)/(4r))| |sinc((1-r)/(4r))|.
    candidates.append(math.pi / (1.0 + r)
                      * abs(math.sin(math.pi * (1.0 + r) / (4.0 * r)))
                      * abs(np.sinc((1.0 - r) / (4.0 * r))))
    return float(max(candidates))


def half_sine_peak_relative_displacement(fn_hz: float, pulse_width_s: float,
                                         amplitude_m_s2: float) -> float:
    r"""Closed-form maximax relative displacement ``max_{t >= 0} |z(t)|``.

    Derivation (undamped; Harris & Piersol, *Harris' Shock and Vibration
    Handbook*, 5th ed., 2002, ch. 8, half-sine pulse)
    -------------------------------------------------------------------
    The maximax is the larger of the primary (during-pulse) maximum and the
    residual (after-pulse) amplitude. Let :math:`r = \Omega/\omega`.

    *Primary maximum.* During the pulse

    .. math::

        z(t) = -\frac{A}{\omega^2 - \Omega^2}
               \Big(\sin\Omega t - r\sin\omega t\Big), \qquad
        \dot z(t) = -\frac{A\Omega}{\omega^2 - \Omega^2}
               (\cos\Omega t - \cos\omega t).

    :math:`\dot z = 0` where :math:`\omega t = \pm\Omega t + 2\pi k`:

    1. :math:`t_k = 2\pi k/(\omega + \Omega)`. There
       :math:`\sin\omega t_k = -\sin\Omega t_k`, so
       :math:`z(t_k) = -\frac{A}{\omega^2}\frac{\sin\Omega t_k}{1 - r}` with
       :math:`\Omega t_k = 2\pi k r/(1 + r)`:

       .. math:: |z(t_k)| = \frac{|A|}{\omega^2}
                 \frac{|\sin(2\pi k r/(1 + r))|}{|1 - r|}.

       :math:`t_k \le T` requires :math:`(2k - 1) r \le 1`, i.e.
       :math:`k \le f_n T + 1/2`. With
       :math:`\sin(2\pi k r/(1+r)) = \pm\sin(\pi k (1-r)/(1+r))` the value is
       :math:`\frac{|A|}{\omega^2}\frac{\pi k}{1+r}
       |\mathrm{sinc}(k(1-r)/(1+r))|`, finite through r = 1.
    2. :math:`t_k = 2\pi k/(\omega - \Omega)` (only for :math:`\omega >
       \Omega`): :math:`\sin\omega t_k = \sin\Omega t_k`, so
       :math:`|z(t_k)| = \frac{|A|}{\omega^2}
       \frac{|\sin(2\pi k r/(1 - r))|}{1 + r}`, admissible for
       :math:`k \le f_n T - 1/2`. These are the smaller extrema; they are
       included for completeness.

    The phases :math:`\Omega t_k` of both families lie in :math:`(0, \pi]`, so
    in each family the largest value is at an integer next to the k where the
    phase is :math:`\pi/2`. When no interior extremum is admissible
    (:math:`f_n T < 1/2`, r > 1) z is monotonic on the pulse and the primary
    maximum is the pulse-end value

    .. math::

        |z(T)| = \frac{|A|}{\omega^2}\frac{r|\sin(\pi/r)|}{|1 - r^2|}
               = \frac{|A|}{\omega^2}\frac{\pi}{1+r}
                 \Big|\mathrm{sinc}\frac{1-r}{r}\Big|,

    which is therefore always a candidate.

    *Residual amplitude.* With :math:`\Omega T = \pi`,
    :math:`z(T) = A r\sin(\omega T)/(\omega^2 - \Omega^2)` and
    :math:`\dot z(T) = A\Omega(1 + \cos\omega T)/(\omega^2 - \Omega^2)`; the
    free vibration has amplitude

    .. math::

        R = \sqrt{z(T)^2 + (\dot z(T)/\omega)^2}
          = \frac{|A|}{\omega^2}\frac{2r|\cos(\omega T/2)|}{|1 - r^2|}
          = \frac{|A|}{\omega^2}\frac{\pi}{1+r}
            \Big|\sin\frac{\pi(1+r)}{4r}\Big|
            \Big|\mathrm{sinc}\frac{1-r}{4r}\Big|,

    the last form from :math:`\cos(\omega T/2) = \cos(\omega T/2) -
    \cos(\Omega T/2)` and a sum-to-product identity.

    At resonance (r = 1) all three reduce to :math:`\pi|A|/(2\omega^2)`.
    Limits: for :math:`f_n T \to 0`, :math:`R\,\omega^2/|A| \to 4 f_n T`, the
    impulse response :math:`\Delta v/\omega` with :math:`\Delta v = 2AT/\pi`;
    for :math:`f_n T \to \infty` the amplification tends to 1 (quasi-static
    :math:`|A|/\omega^2`), approached as about :math:`1 + 1/(2 f_n T)`.

    Parameters
    ----------
    fn_hz : float
        Natural frequency f_n in Hz (> 0).
    pulse_width_s : float
        Half-sine duration T in s (> 0).
    amplitude_m_s2 : float
        Signed peak base acceleration A in m/s^2 (only ``|A|`` matters).

    Returns
    -------
    float
        ``max_{t >= 0} |z(t)|`` in m.

    Raises
    ------
    ValueError
        If ``fn_hz`` or ``pulse_width_s`` is not finite and positive, or
        ``amplitude_m_s2`` is not finite.
    """
    owner = "half_sine_peak_relative_displacement"
    fn = _positive("fn_hz", fn_hz, owner)
    width = _positive("pulse_width_s", pulse_width_s, owner)
    amplitude = _finite("amplitude_m_s2", amplitude_m_s2, owner)
    omega = 2.0 * math.pi * fn
    return _peak_amplification(fn * width) * abs(amplitude) / omega**2


def half_sine_srs(fn_times_t) -> np.ndarray:
    r"""Dimensionless undamped maximax half-sine shock response spectrum.

    Parameters
    ----------
    fn_times_t : float or array_like
        Products ``f_n T`` of natural frequency (Hz) and pulse width (s),
        any shape, each finite and > 0.

    Returns
    -------
    ndarray
        Amplification ``max_t |z| * omega^2 / |A|`` (dimensionless), the
        shape of ``fn_times_t``; see
        :func:`half_sine_peak_relative_displacement` for the closed form.
        ``omega^2 |z|`` is the pseudo-acceleration, so this is also the peak
        pseudo-acceleration in units of the pulse amplitude.

    Raises
    ------
    ValueError
        If any ``f_n T`` is not finite and positive.
    """
    try:
        x = np.asarray(fn_times_t, dtype=float)
    except (TypeError, ValueError):
        raise ValueError("half_sine_srs: fn_times_t must be a float or an "
                         f"array of floats, got {fn_times_t!r}") from None
    bad = ~(np.isfinite(x) & (x > 0.0))
    if np.any(bad):
        first = x[bad].flat[0]
        raise ValueError("half_sine_srs: every fn_times_t (f_n T) must be "
                         f"finite and > 0, got {first!r}")
    out = np.array([_peak_amplification(float(v)) for v in x.flat])
    return out.reshape(x.shape)
