"""Tabulated base-acceleration histories: :class:`TabulatedProfile` (piecewise-linear) and
:func:`load_profile_csv` (a measured or designed history from a CSV file)."""
from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from hdd_sim_ros.core.shock.checks import readonly_vector, same_shape, start_time, time_array
from hdd_sim_ros.units import g_to_m_s2

__all__ = ["TabulatedProfile", "load_profile_csv", "ACCEL_UNITS"]

ACCEL_UNITS = ("m/s^2", "g")
"""Units of column 2 accepted by :func:`load_profile_csv`, case-insensitive."""


@dataclass(frozen=True, eq=False)
class TabulatedProfile:
    """Base acceleration given by samples, interpolated piecewise-linearly.

    The sample times are shifted by ``start_s``: sample i sits at simulation
    time ``start_s + times_s[i]``. Between samples the acceleration is the
    linear interpolation; before the first and after the last sample it is 0
    (at the first and last sample themselves it is the sample value).

    Parameters
    ----------
    times_s : array_like, shape (n,)
        Sample times in s, n >= 2, finite and strictly increasing.
    accel_m_s2 : array_like, shape (n,)
        Sample accelerations in m/s^2, finite.
    start_s : float, optional
        Shift in s added to every sample time (>= 0), default 0.
    max_abs_m_s2 : float, optional
        Largest plausible ``|acceleration|`` in m/s^2; None (default): no limit.

    Raises
    ------
    ValueError
        If the arrays are not 1-D, differ in length, hold fewer than 2
        samples or non-finite values, or the times are not strictly
        increasing (the message names the first offending index).

    Notes
    -----
    The stored arrays are read-only copies, so a profile is immutable.
    """

    times_s: np.ndarray
    accel_m_s2: np.ndarray
    start_s: float = 0.0

    def __post_init__(self):
        owner = type(self).__name__
        times = readonly_vector("times_s", self.times_s, owner)
        accel = readonly_vector("accel_m_s2", self.accel_m_s2, owner)
        if times.size != accel.size:
            raise ValueError(
                f"{owner}: times_s and accel_m_s2 must have the same length, "
                f"got {times.size} and {accel.size}"
            )
        if times.size < 2:
            raise ValueError(
                f"{owner}: need at least 2 samples to interpolate, got "
                f"{times.size}"
            )
        bad = np.flatnonzero(~np.isfinite(times))
        if bad.size:
            raise ValueError(
                f"{owner}: times_s[{bad[0]}] is not finite "
                f"({float(times[bad[0]])!r})"
            )
        bad = np.flatnonzero(~np.isfinite(accel))
        if bad.size:
            raise ValueError(
                f"{owner}: accel_m_s2[{bad[0]}] is not finite "
                f"({float(accel[bad[0]])!r})"
            )
        bad = np.flatnonzero(np.diff(times) <= 0.0)
        if bad.size:
            i = bad[0] + 1
            raise ValueError(
                f"{owner}: times_s must be strictly increasing, but "
                f"times_s[{i}] = {float(times[i])!r} <= times_s[{i - 1}] = "
                f"{float(times[i - 1])!r}"
            )
        object.__setattr__(self, "times_s", times)
        object.__setattr__(self, "accel_m_s2", accel)
        object.__setattr__(self, "start_s", start_time(self.start_s, owner))

    @property
    def end_s(self) -> float:
        """Mapped time of the last sample in s; the acceleration is 0 after."""
        return self.start_s + float(self.times_s[-1])

    def acceleration_m_s2(self, t_s):
        """Interpolated base acceleration in m/s^2.

        Parameters
        ----------
        t_s : float or ndarray
            Simulation time(s) in s, any shape, finite.

        Returns
        -------
        float or ndarray
            Acceleration in m/s^2, a float for a scalar ``t_s``, otherwise an
            ndarray of the shape of ``t_s``.
        """
        t, scalar = time_array(t_s, type(self).__name__)
        a = np.interp(t - self.start_s, self.times_s, self.accel_m_s2,
                      left=0.0, right=0.0)
        return same_shape(np.asarray(a, dtype=float), scalar)


# --------------------------------------------------------------------------
# CSV loader
# --------------------------------------------------------------------------

_COLUMN_NAMES = ("time", "acceleration")


def _split_cells(line: str) -> list[str]:
    if "," in line:
        return [cell.strip() for cell in line.split(",")]
    return line.split()


def _is_number(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return False
    return True


def load_profile_csv(path, accel_unit: str = "m/s^2", start_s: float = 0.0,
                     max_abs_m_s2: float | None = None) -> TabulatedProfile:
    """Read a tabulated shock profile from a two-column text file.

    File format:

    * column 1 is time in s, column 2 is acceleration in ``accel_unit``;
    * cells are separated by commas or, on lines without a comma, by
      whitespace;
    * blank lines and lines whose first non-blank character is ``#`` are
      ignored;
    * the first remaining line is a header, and skipped, when none of its
      cells is a number (e.g. ``time_s, accel_g``); a line that mixes
      numbers and text is an error, not a header;
    * times are >= 0 (the profile's own origin; ``start_s`` shifts it) and strictly
      increasing;
    * with ``max_abs_m_s2``, no ``|acceleration|`` above it (a sensor overload or a unit
      mix-up).

    Parameters
    ----------
    path : str or os.PathLike
        File to read (UTF-8; a byte-order mark is tolerated).
    accel_unit : {"m/s^2", "g"}, optional
        Unit of column 2, case-insensitive; ``"g"`` is converted with
        :func:`hdd_sim_ros.units.g_to_m_s2`. Default ``"m/s^2"``.
    start_s : float, optional
        Shift in s added to every sample time (>= 0), default 0.
    max_abs_m_s2 : float, optional
        Largest plausible ``|acceleration|`` in m/s^2; None (default): no limit.

    Returns
    -------
    TabulatedProfile
        The samples, accelerations in m/s^2.

    Raises
    ------
    ValueError
        If ``accel_unit`` is unknown (the valid ones are listed), the file is
        missing or unreadable (the path is named), a cell is not a number
        (line and column named), a line does not have exactly 2 columns
        (line named), a value is not finite or out of range (line and column
        named), time is negative or not strictly increasing (line named), or
        fewer than 2 data rows remain.
    """
    unit = str(accel_unit).strip().lower()
    if unit not in ACCEL_UNITS:
        raise ValueError(
            f"load_profile_csv: unknown accel_unit {accel_unit!r}; valid "
            f"units are {', '.join(repr(u) for u in ACCEL_UNITS)}"
        )
    name = os.fspath(path)
    try:
        with open(name, encoding="utf-8-sig") as handle:
            lines = handle.read().splitlines()
    except FileNotFoundError:
        raise ValueError(
            f"shock profile file {name!r} does not exist") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(
            f"shock profile file {name!r} could not be read as UTF-8 text: "
            f"{exc}"
        ) from None

    times: list[float] = []
    accels: list[float] = []
    time_lines: list[int] = []
    header_allowed = True
    for number, raw in enumerate(lines, start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        cells = _split_cells(line)
        if header_allowed and not any(_is_number(c) for c in cells):
            header_allowed = False
            continue  # header line
        header_allowed = False
        where = f"{name!r} line {number}"
        if len(cells) != 2:
            raise ValueError(
                f"{where}: expected 2 columns (time in s, acceleration in "
                f"{unit}), found {len(cells)}: {raw.strip()!r}"
            )
        row = []
        for column, (cell, label) in enumerate(zip(cells, _COLUMN_NAMES),
                                               start=1):
            try:
                value = float(cell)
            except ValueError:
                raise ValueError(
                    f"{where}, column {column} ({label}): {cell!r} is not a "
                    "number"
                ) from None
            if not math.isfinite(value):
                raise ValueError(
                    f"{where}, column {column} ({label}): value {cell!r} is "
                    "not finite"
                )
            row.append(value)
        if row[0] < 0.0:
            raise ValueError(
                f"{where}, column 1 (time): {row[0]!r} s is negative; the profile's "
                "times start at 0 (shift the profile with start_ms)"
            )
        limit = None if max_abs_m_s2 is None else (max_abs_m_s2 / g_to_m_s2(1.0) if unit == "g" else max_abs_m_s2)
        if limit is not None and abs(row[1]) > limit:
            raise ValueError(
                f"{where}, column 2 (acceleration): |{row[1]!r}| {unit} is above the limit "
                f"{limit:g} {unit} (max_abs_g; a sensor overload or a unit mix-up?)"
            )
        if times and row[0] <= times[-1]:
            raise ValueError(
                f"{where}: time {row[0]!r} s is not greater than the time "
                f"{times[-1]!r} s on line {time_lines[-1]}; times must be "
                "strictly increasing"
            )
        times.append(row[0])
        accels.append(row[1])
        time_lines.append(number)

    if len(times) < 2:
        raise ValueError(
            f"shock profile file {name!r}: found {len(times)} data row(s), "
            "need at least 2 (time, acceleration) rows"
        )
    accel = np.asarray(accels, dtype=float)
    if unit == "g":
        accel = g_to_m_s2(accel)
    return TabulatedProfile(np.asarray(times), accel, start_s=start_s)
