"""A drive part read from reduced matrices an FE tool exported (ANSYS, Nastran, ...).

Any part section of a drive YAML (``hub``, ``housing``, ``base``, ``pivot.shaft``,
``pivot.sleeve``, ``haa``) may replace its parametric model by exported matrices::

    haa:
      exported: exports/haa.npz        # or exports/haa.yaml, a Matrix Market spec
      coords: exports/haa_coords.txt   # (n, 3) node position of every DOF, m (drive frame)
      interfaces:                      # DOF names of every interface the assembly ties
        pivot: [p.ux, p.uy, p.uz, p.rx, p.ry, p.rz]
        slider: [slider.ux, slider.uy, slider.uz, slider.rx, slider.ry, slider.rz]
        tab: [tab.uz]

The matrices use the formats of :mod:`hdd_sim_ros.core.structure.structural_model` (``.npz`` with
``M``, ``K``, optional ``C``, ``r``, ``dof_names``; or a Matrix Market spec). DOF names must
be ``"<node>.<kind>"`` (:mod:`.component`). ``coords`` may be left out when the ``.npz`` holds
a ``coords`` array. Relative paths are taken from the current working directory. The
matrices are used as they are: they are already reduced, so ``reduction.<part>`` does not
apply. Units SI (kg, N/m, N s/m; rad for rotations).
"""
from __future__ import annotations

from pathlib import Path
from typing import Mapping

import numpy as np
import scipy.sparse as sp
from hdd_sim_ros.core.config import read_yaml

from hdd_sim_ros.core.structure.structural_model import load_matrix_market, load_npz
from hdd_sim_ros.core.structure.component import Component

KEYS = ("exported", "coords", "interfaces")


def is_exported(section: Mapping) -> bool:
    """True if a part section names exported matrices instead of parametric values."""
    return "exported" in section


def _coords(section: Mapping, path: Path, n: int, where: str) -> np.ndarray:
    if "coords" in section:
        cpath = Path(section["coords"])
        if not cpath.is_file():
            raise ValueError(f"{where}.coords: file {str(cpath)!r} does not exist")
        coords = np.load(cpath) if cpath.suffix == ".npy" else np.loadtxt(cpath, ndmin=2)
    elif path.suffix == ".npz" and "coords" in np.load(path).files:
        coords = np.load(path)["coords"]
    else:
        raise ValueError(f"{where}.coords: missing; give a text or .npy file with the (n, 3) node position of "
                         f"every DOF in m, or a 'coords' array in the .npz")
    coords = np.asarray(coords, dtype=float)
    if coords.shape != (n, 3):
        raise ValueError(f"{where}.coords: shape {coords.shape}, expected ({n}, 3) to match the {n} DOFs")
    return coords


def load_exported_part(name: str, section: Mapping, where: str, rotating: bool) -> Component:
    """The :class:`~.component.Component` ``name`` from an exported-matrices part section.

    ``where`` is the section's dotted path (for messages); ``rotating`` the part's frame.
    """
    unknown = sorted(set(section) - set(KEYS))
    if unknown:
        raise ValueError(f"drive config {where}: unknown key(s) {', '.join(unknown)} next to 'exported'; "
                         f"valid: {', '.join(KEYS)}")
    path = Path(section["exported"])
    if path.suffix == ".npz":
        model = load_npz(path)
    else:
        try:
            spec = read_yaml(path, "Matrix Market spec")
        except ValueError as exc:
            raise ValueError(f"{where}.exported: {exc}") from None
        model = load_matrix_market(spec, path.parent)
    names = tuple(model.dof_names)
    ifaces = section.get("interfaces")
    if not isinstance(ifaces, Mapping) or not ifaces:
        raise ValueError(f"{where}.interfaces: missing; map every interface name the assembly ties "
                         f"to the list of its DOF names")
    index = {d: i for i, d in enumerate(names)}
    interfaces = {}
    for key, dofs in ifaces.items():
        missing = [d for d in dofs if d not in index]
        if missing:
            raise ValueError(f"{where}.interfaces.{key}: DOF(s) {', '.join(map(str, missing[:5]))} are not in "
                             f"{path.name}")
        interfaces[str(key)] = np.array([index[d] for d in dofs], dtype=int)
    C = model.C if model.C is not None else sp.csr_matrix(model.M.shape)
    try:
        return Component(name, model.M, C, model.K, names, _coords(section, path, len(names), where),
                         interfaces, rotating)
    except ValueError as exc:
        raise ValueError(f"{where}.exported: {exc}") from None
