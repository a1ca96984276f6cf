"""Surface velocity of a rigidly rotating disk, seen in slider coordinates.

Geometry (``shared/reference/cml_rail_format.md`` conventions): slider x from the leading
edge (0) to the trailing edge (L), y across the width (0..W), +y toward the disk OD; the
slider centre (L/2, W/2) sits at radius R from the disk centre; the disk turns at
Omega = 2 pi rpm / 60.

At zero skew the slider x axis is the direction of disk motion at the slider centre and
+y points radially outward. The skew angle theta rotates the slider axes so that the
disk velocity at the slider centre is, in slider coordinates,

    (U, V)(centre) = Omega R (cos theta, sin theta),

i.e. **positive skew makes the air enter with a component toward +y (the OD side)**.
(Assumption: the CML format note does not fix this sign; an importer that finds the
opposite convention negates the skew once, at the boundary.)

A rigid rotation has the velocity field ``v = v_centre + Omega z x (r - r_centre)``; with
(xi, eta) = (x - L/2, y - W/2) this gives exactly

    U(x, y) = Omega (R cos theta + eta),
    V(x, y) = Omega (R sin theta - xi),

so the speed grows toward the OD and the leading edge sees a cross-track component
toward the OD even at zero skew. Derivation: the point's position from the disk centre is
R e_r + xi x_hat + eta y_hat with x_hat = cos(theta) e_t - sin(theta) e_r,
y_hat = sin(theta) e_t + cos(theta) e_r; its velocity Omega z x r projected on x_hat, y_hat.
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
    skew_rad : skew angle (rad); see the module docstring for its sign

    Returns
    -------
    U, V : ndarrays of the broadcast shape (m/s)
    """
    require_positive("radius_m", radius_m)
    require_positive("omega_rad_s", omega_rad_s)
    xi = np.asarray(x_m, dtype=float) - 0.5 * length_m
    eta = np.asarray(y_m, dtype=float) - 0.5 * width_m
    U = omega_rad_s * (radius_m * math.cos(skew_rad) + eta)
    V = omega_rad_s * (radius_m * math.sin(skew_rad) - xi)
    U, V = np.broadcast_arrays(U, V)
    return U.copy(), V.copy()


def uniform_velocity(x_m, y_m, *, speed_m_s: float, skew_rad: float = 0.0):
    """Uniform disk velocity (U, V) = speed (cos skew, sin skew) everywhere (m/s).

    The idealisation of a very large radius; used by tests and 1-D studies.
    """
    shape = np.broadcast(np.asarray(x_m), np.asarray(y_m)).shape
    return (np.full(shape, speed_m_s * math.cos(skew_rad)),
            np.full(shape, speed_m_s * math.sin(skew_rad)))


__all__ = ["disk_velocity", "uniform_velocity"]
