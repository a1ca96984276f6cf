"""Static stiffness of the disk support (model II) of the default drive under a 400 G z load.

Static response u = K^-1 (-M r a), a = 400 G (the shock of the reference's Fig. 3.3,
section 3.3.1), on the default drive ``config/drives/drive_2p5in.yaml``.

Why the support cannot be arbitrarily stiff: the base plate's own first mode is the umbrella
mode at f1 = 1313 Hz (Table 3.1).  By modal expansion of the static compliance at the spindle
mount, 1/k_s = sum_i phi_i(s)^2 / omega_i^2 >= phi_1(s)^2 / omega_1^2 (mass-normalised
modes), so k_s <= omega_1^2 / phi_1(s)^2 whatever the geometry: with the spindle near the
umbrella antinode a base plate of ~45 g that has its umbrella mode at 1313 Hz is limited to
k_s ~ 1e6-2e6 N/m (a support stiffness >= 1e7 N/m would need the spindle near a nodal line of
that mode).  The same mode sets the base plate's quasi-static deflection under its own
inertia, of order a / omega_1^2 = 58 um at 400 G.
"""
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse.linalg as spla
import yaml

from hdd_sim_ros.core.structure.drive import build_drive, build_part, load_drive_config

DRIVE = Path(__file__).resolve().parents[1] / "config" / "drives" / "drive_2p5in.yaml"
G = 9.80665
A = 400 * G                      # Fig. 3.3 of the reference: 400 G
F1_UMBRELLA_HZ = 1313.0          # Table 3.1
_CACHE = {}


def _config():
    if "cfg" not in _CACHE:
        _CACHE["cfg"] = load_drive_config(yaml.safe_load(DRIVE.read_text()))
    return _CACHE["cfg"]


def _static(model):
    key = ("static", model)
    if key not in _CACHE:
        dm = build_drive(_config(), model, parts_cache=_CACHE.setdefault("parts", {}))
        m = dm.model
        u = spla.spsolve(m.K.tocsc(), -(m.M @ m.r) * A)
        _CACHE[key] = (dm, u)
    return _CACHE[key]


def _base():
    if "base" not in _CACHE:
        c = build_part(_config(), "base", reduce=False)
        e = np.zeros(c.n)
        e[c.index("spindle.uz")] = 1.0
        ks = 1.0 / spla.spsolve(c.K.tocsc(), e)[c.index("spindle.uz")]
        w, v = spla.eigsh(c.K.tocsc(), 1, c.M.tocsc(), sigma=0.0)
        phi = v[c.index("spindle.uz"), 0] / np.sqrt(v[:, 0] @ (c.M @ v[:, 0]))
        _CACHE["base"] = (ks, float(w[0]), float(phi))
    return _CACHE["base"]


def test_base_spindle_stiffness_below_umbrella_mode_bound():
    """k_s <= omega_1^2 / phi_1(s)^2 (modal expansion, exact; 1e-9 relative slack) and the
    first mode is Table 3.1's umbrella within 5 %."""
    ks, w1, phi = _base()
    assert abs(np.sqrt(w1) / (2 * np.pi) / F1_UMBRELLA_HZ - 1) < 0.05
    assert ks <= w1 / phi**2 * (1 + 1e-9)


def test_cast_base_spindle_stiffness_at_least_1e6():
    """The cast base of the default drive (bosses, 9 mm motor mount, edge walls) holds the
    spindle with k_s >= 1.0e6 N/m -- more than the 7.3e5 N/m of the earlier flat 2 mm plate
    and close to the umbrella-mode bound above (1.7e6 N/m for this part)."""
    ks, _, _ = _base()
    assert ks >= 1.0e6


@pytest.mark.slow
def test_thrust_bearing_compression_matches_closed_form():
    """Hub minus housing axial displacement at the thrust plate = (rotating mass) a / k_axial
    (the thrust bearing carries the whole rotating part; 2 %)."""
    dm, u = _static("disk_support")
    s = dm.system
    gap = s.dof_row("hub", "thrust.uz") @ u - s.dof_row("housing", "thrust.uz") @ u
    rotating = sum(float(p.influence(2) @ (p.M @ p.influence(2))) for p in (s.parts["hub"], s.parts["disk"]))
    k = _config().fdb_thrust.k_axial_n_m
    assert gap == pytest.approx(-rotating * A / k, rel=0.02)


@pytest.mark.slow
def test_model_ii_static_disk_deflection_within_factor_4_of_model_i():
    """Disk w at the slider, model II / model I, between 1 + (a/omega_1^2)/|w_I| and 4: the base
    plate adds at least about its own umbrella-mode quasi-static deflection a/omega_1^2
    (58 um, Table 3.1's 1313 Hz) -- 0.8 of it allowed for the spindle lying off the antinode
    -- and the cast base keeps the total below 4x model I (was 4.3x with the flat plate)."""
    _, uI = _static("disk")
    dmII, uII = _static("disk_support")
    dmI = _static("disk")[0]
    wI = (dmI.disk_at_slider_rows() @ uI)[0]
    wII = (dmII.disk_at_slider_rows() @ uII)[0]
    base_qs = A / (2 * np.pi * F1_UMBRELLA_HZ) ** 2
    assert wI < 0 and wII < 0
    assert 1 + 0.8 * base_qs / abs(wI) < wII / wI < 4.0
