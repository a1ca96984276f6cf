"""The linear air-bearing stand-in of a drive YAML (section ``air_bearing``).

A drive's ``air_bearing`` section either gives the 3x3 stiffness (and damping) of a steady
flight as numbers, or names a slider design (``slider: DESIGN.yaml``) whose steady flight
supplies them. This module joins the two physics, so it is the only place that flies a
slider for the structure:

1. :func:`resolve_air_bearing` flies the named design (the steady solver with the design's
   own settings) and returns the drive config with its stiffness and preload filled in;
   validating a drive YAML (:func:`hdd_sim_ros.core.structure.drive.load_drive_config`)
   never flies anything.
2. :func:`air_bearing_matrices` turns the 3x3 matrices into structural (n, n) stiffness and
   damping on the slider-disk gap coordinates.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import scipy.sparse as sp

from hdd_sim_ros.core.airbearing.steady.fly import fly_case, load_case

__all__ = ["resolve_air_bearing", "air_bearing_matrices"]


def resolve_air_bearing(config):
    """``config`` (a :class:`~hdd_sim_ros.core.structure.drive.DriveConfig`) with an
    ``air_bearing.slider`` design replaced by the numbers it stands for: the design flown by
    :func:`~hdd_sim_ros.core.airbearing.steady.fly.fly_case` with its own solver settings
    gives ``stiffness`` (its 3x3 total derivative, SI) and ``preload_n`` (its gram load),
    replacing any given. They land in ``config.raw`` too (the drive cache key follows the
    design's content); ``slider`` stays as the record of where they came from. A config with
    no design to fly is returned as it is. ValueError names the field."""
    ab = config.air_bearing
    if ab is None or not ab.slider:
        return config
    try:
        case = load_case(slider=str(ab.slider))
    except (ValueError, OSError) as exc:
        raise ValueError(f"drive config air_bearing.slider: {exc}") from None
    result = fly_case(case)
    if not result.converged:
        raise ValueError(f"drive config air_bearing.slider: {ab.slider} did not fly ({result.message})")
    stiffness = np.asarray(result.stiffness, float).tolist()
    preload = float(case.conditions.preload_n)
    raw = dict(config.raw)
    raw["air_bearing"] = {**raw["air_bearing"], "stiffness": stiffness, "preload_n": preload}
    stand_in = dataclasses.replace(ab, stiffness=stiffness, preload_n=preload)
    return dataclasses.replace(config, air_bearing=stand_in, raw=raw)


def air_bearing_matrices(T, stiffness, damping, slider_length_m: float):
    """Linear air-bearing stand-in: (K_ab, C_ab), (n, n) sparse, from the steady solution.

    T : (3, n) sparse or ndarray, rows giving the changes of (fh (m), pitch (rad), roll
        (rad)) from the DOFs (fh at the trailing-edge centre, the gap h = fh + pitch (L - x)
        - roll (y - W / 2) of :mod:`hdd_sim_ros.core.airbearing.design.geometry`);
    stiffness : (3, 3) d(F, M_pitch, M_roll)/d(fh, pitch, roll) of
        :func:`~hdd_sim_ros.core.airbearing.steady.attitude.solve_attitude` (F > 0 away from the
        disk, moments about the slider centre; N/m, N/rad, N m/m, N m/rad);
    damping : (3, 3) d(F, M_pitch, M_roll)/d(fh', pitch', roll') (same units times s),
        or None;
    slider_length_m : L.

    The generalized forces conjugate to (fh, pitch, roll) by virtual work of the pressure
    (``dW = int p dh dA``) are ``Q = (F, M_pitch + L F / 2, M_roll)``, so
    ``dQ/dq = R S`` with ``R = [[1, 0, 0], [L/2, 1, 0], [0, 0, 1]]`` and the structural load
    ``T^T dQ`` gives ``K_ab = -T^T R S T`` (generally unsymmetric) and likewise ``C_ab``.
    """
    T = sp.csr_matrix(T)
    R = np.array([[1.0, 0.0, 0.0], [0.5 * slider_length_m, 1.0, 0.0], [0.0, 0.0, 1.0]])
    out = []
    for S in (stiffness, damping):
        if S is None:
            out.append(sp.csr_matrix((T.shape[1], T.shape[1])))
            continue
        S = np.asarray(S, float)
        if S.shape != (3, 3) or not np.isfinite(S).all():
            raise ValueError(f"air-bearing matrix must be a finite (3, 3), got shape {S.shape}")
        out.append(sp.csr_matrix(-(T.T @ sp.csr_matrix(R @ S) @ T)))
    return out[0], out[1]
