"""Surface velocity of a rigidly rotating disk, seen in slider coordinates.

Geometry (``shared/reference/cml_rail_format.md`` conventions): slider x from the leading
edge (0) to the trailing edge (L), y across the width (0..W), +y toward the disk OD; the
slider centre (L/2, W/2) sits at radius R from the disk centre; the disk turns at
Omega = 2 pi rpm / 60.

Skew sign: CML Air's (issue 12; ``config/sliders/README.md`` has the picture). CML's
surface velocity, with (xi, eta) = (x - L/2, y - W/2), is

    U(x, y) = Omega (R cos theta + eta),
    V(x, y) = -Omega (R sin theta + xi),

so at the slider centre (U, V) = Omega R (cos theta, -sin theta): **a positive skew sends
the air toward -y, the ID side** (the air enters at the leading edge's OD corner). At zero
skew the slider x axis is the direction of disk motion at the slider centre and +y points
radially outward; the disk centre is at (L/2 - R sin theta, W/2 - R cos theta) in slider
coordinates.

This is a rigid rotation, ``v = v_centre + Omega z x (r - r_centre)``: with the point's
position from the disk centre R e_r + xi x_hat + eta y_hat, x_hat = cos(theta) e_t +
sin(theta) e_r, y_hat = -sin(theta) e_t + cos(theta) e_r (the slider axes turned by
-theta from (e_t, e_r)), its velocity Omega z x r projected on x_hat, y_hat gives the two
lines above. Speed grows toward the OD, and the leading edge sees a cross-track component
toward the OD even at zero skew (-Omega xi > 0 for x < L/2).
"""
from __future__ import annotations

import math

import numpy as np

from hdd_sim_ros.core.validate import require_positive


def disk_velocity(x_m, y_m, *, length_m: float, width_m: float, radius_m: float,
                  omega_rad_s: float, skew_rad: float = 0.0):
    """Disk surface velocity (U, V) in slider coordinates (m/s).

    Parameters
    ----------
    x_m, y_m : ndarray (broadcastable), point in slider coordinates (m)
    length_m, width_m : slider length L and width W (m)
    radius_m : radius R of the slider centre on the disk (m), > 0
    omega_rad_s : disk angular speed (rad/s), > 0
    skew_rad : skew angle (rad), CML's sign: > 0 sends the air toward -y (module docstring)

    Returns
    -------
    U, V : ndarrays of the broadcast shape (m/s)
    """
    require_positive("radius_m", radius_m)
    require_positive("omega_rad_s", omega_rad_s)
    xi = np.asarray(x_m, dtype=float) - 0.5 * length_m
    eta = np.asarray(y_m, dtype=float) - 0.5 * width_m
    U = omega_rad_s * (radius_m * math.cos(skew_rad) + eta)
    V = -omega_rad_s * (radius_m * math.sin(skew_rad) + xi)
    U, V = np.broadcast_arrays(U, V)
    return U.copy(), V.copy()


def uniform_velocity(x_m, y_m, *, speed_m_s: float, skew_rad: float = 0.0):
    """Uniform disk velocity (U, V) = speed (cos skew, -sin skew) everywhere (m/s), the
    skew sign of :func:`disk_velocity`.

    The idealisation of a very large radius; used by tests and 1-D studies.
    """
    shape = np.broadcast(np.asarray(x_m), np.asarray(y_m)).shape
    return (np.full(shape, speed_m_s * math.cos(skew_rad)),
            np.full(shape, -speed_m_s * math.sin(skew_rad)))


__all__ = ["disk_velocity", "uniform_velocity"]
