"""Default HAA and base plate reproduce the component modes of the reference's Table 3.1.

Source: dissertation Table 3.1 (section 3.3.1), "Structure model frequencies":
HAA (fixed at the pivot) 1st bending 472 Hz, 2nd bending 1631 Hz, flexure 2489 Hz; base
plate umbrella 1313 Hz, bending 2243 Hz, twisting 2595 Hz. Tolerance 5 % (the parametric
parts are equivalent models of the reference's FE parts; defaults fitted by
``tools/calibration/tune_parts.py``; the default drive's cast base plate by its ``casting`` target).
Default meshes are used (no coarsening), sparse shift-invert
with sigma = 0 on the supported (positive definite) parts.

Mode types:
* base plate -- correlation of the plate's uz with its mirror image about the two centre
  lines: umbrella symmetric about both, bending antisymmetric about one, twisting
  antisymmetric about both (|correlation| > 0.9 required, the bosses break the symmetry
  slightly);
* HAA -- flexure: more than half of the kinetic energy in the slider and more than half of
  the strain energy in the flexure + dimple (strain energy of a region from K(2E) - K(E),
  exact because K is linear in the region's modulus); bending: out-of-plane (uz kinetic
  energy above in-plane), slider below half the kinetic energy, strain energy mostly in arm
  and load beam, rotation about the across-arm axis above the rotation about the arm axis.
"""
import dataclasses

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from hdd_sim_ros.core.structure.parts_actuator import HAAParams, build_haa
from hdd_sim_ros.core.structure.parts_base import BasePlateParams, build_base_plate

TABLE_3_1_HAA = {"1st bending": 472.0, "2nd bending": 1631.0, "flexure": 2489.0}
TABLE_3_1_BASE = {"umbrella": 1313.0, "bending": 2243.0, "twisting": 2595.0}
TOL = 0.05
_CACHE = {}


def _modes(K, M, count):
    w, v = spla.eigsh(K.tocsc(), count, M.tocsc(), sigma=0.0)
    o = np.argsort(w)
    return np.sqrt(w[o]) / (2 * np.pi), v[:, o]


def _drive_base_params():
    """The default drive's cast base plate (config/drives/drive_2p5in.yaml, section base)."""
    from pathlib import Path

    import yaml
    raw = yaml.safe_load((Path(__file__).resolve().parents[1] / "config/drives/drive_2p5in.yaml").read_text())
    return BasePlateParams(**(raw.get("base") or {}))


BASES = {"flat": BasePlateParams, "drive": _drive_base_params}


def _base(which="flat"):
    if ("base", which) not in _CACHE:
        p = BASES[which]()
        c = build_base_plate(p)
        f, v = _modes(c.K, c.M, 3)
        uz = [i for i, d in enumerate(c.dof_names) if d.endswith(".uz") and d.startswith("p")]
        xy = c.coords[uz, :2]
        cx, cy = p.x_min_m + p.length_m / 2, p.y_min_m + p.width_m / 2
        key = {tuple(np.round(q, 9)): j for j, q in enumerate(xy)}
        sym = np.zeros((3, 2))
        for col, (fx, fy) in enumerate(((True, False), (False, True))):
            pairs = []
            for j, (a, b) in enumerate(xy):
                m = tuple(np.round([2 * cx - a if fx else a, 2 * cy - b if fy else b], 9))
                if m in key:                  # nodes inside the rigid bosses are not DOFs
                    pairs.append((j, key[m]))
            pairs = np.array(pairs)
            assert len(pairs) > 0.9 * len(uz)
            a, b = v[uz][pairs[:, 0]], v[uz][pairs[:, 1]]
            sym[:, col] = np.sum(a * b, 0) / np.sqrt(np.sum(a * a, 0) * np.sum(b * b, 0))
        _CACHE[("base", which)] = (f, sym)
    return _CACHE[("base", which)]


def _haa_fixed(p):
    c = build_haa(p)
    keep = np.setdiff1d(np.arange(c.n), c.interfaces["pivot"])
    return c, keep, c.K[keep][:, keep], c.M[keep][:, keep]


def _haa():
    if "haa" not in _CACHE:
        p = HAAParams()
        c, keep, K, M = _haa_fixed(p)
        f, v = _modes(K, M, 3)
        names = [c.dof_names[i] for i in keep]
        kinds = np.array([n.rpartition(".")[2] for n in names])
        nodes = np.array([n.rpartition(".")[0] for n in names])
        ke = v * (M @ v)
        e = {"f": f, "slider_ke": ke[nodes == "slider"].sum(0) / ke.sum(0),
             "inplane_ke": ke[np.isin(kinds, ("ux", "uy"))].sum(0) / ke.sum(0),
             "uz_ke": ke[kinds == "uz"].sum(0) / ke.sum(0)}
        se = np.sum(v * (K @ v), 0)
        for region, field in (("arm", "arm_material"), ("load_beam", "load_beam_material"),
                              ("flexure", "flexure_material")):
            mat = getattr(p, field)
            dK = _haa_fixed(dataclasses.replace(p, **{field: dataclasses.replace(mat, E_pa=2 * mat.E_pa)}))[2] - K
            e[region] = np.sum(v * (dK @ v), 0) / se
        dK = _haa_fixed(dataclasses.replace(p, dimple_stiffness_n_m=2 * p.dimple_stiffness_n_m))[2] - K
        e["dimple"] = np.sum(v * (dK @ v), 0) / se
        # rotation about the arm axis (torsion) vs about the across-arm axis (bending), plate nodes
        es = np.r_[p.e_s, 0.0]
        en = np.cross([0.0, 0.0, 1.0], es)
        rx = {n: v[i] for i, (n, k) in enumerate(zip(nodes, kinds)) if k == "rx" and n != "slider"}
        ry = {n: v[i] for i, (n, k) in enumerate(zip(nodes, kinds)) if k == "ry" and n != "slider"}
        both = [n for n in rx if n in ry]
        R = np.array([[rx[n], ry[n]] for n in both])          # (nodes, 2, modes)
        e["torsion"] = np.sum((R[:, 0] * es[0] + R[:, 1] * es[1]) ** 2, 0)
        e["bending"] = np.sum((R[:, 0] * en[0] + R[:, 1] * en[1]) ** 2, 0)
        _CACHE["haa"] = e
    return _CACHE["haa"]


@pytest.mark.parametrize("which", list(BASES))
@pytest.mark.parametrize("k,mode", list(enumerate(TABLE_3_1_BASE)))
def test_base_plate_mode_frequency_matches_table_3_1(k, mode, which):
    """k-th elastic mode of the base plate (pinned at its six screws) within 5 % of Table 3.1:
    ``flat`` the ``BasePlateParams`` defaults, ``drive`` the default drive's cast base."""
    f, _ = _base(which)
    assert abs(f[k] / TABLE_3_1_BASE[mode] - 1) < TOL, f


@pytest.mark.parametrize("which", list(BASES))
@pytest.mark.parametrize("k,mode", list(enumerate(TABLE_3_1_BASE)))
def test_base_plate_mode_type_matches_table_3_1(k, mode, which):
    """Umbrella: symmetric about both centre lines; bending: antisymmetric about exactly one;
    twisting: antisymmetric about both (|mirror correlation| > 0.9)."""
    _, sym = _base(which)
    s = sym[k]
    assert np.all(np.abs(s) > 0.9), s
    assert int(np.sum(s < 0)) == {"umbrella": 0, "bending": 1, "twisting": 2}[mode], s


@pytest.mark.slow
@pytest.mark.parametrize("k,mode", list(enumerate(TABLE_3_1_HAA)))
def test_haa_mode_frequency_matches_table_3_1(k, mode):
    """k-th elastic mode of the default HAA, pivot fixed (models I and II), within 5 % of
    Table 3.1."""
    e = _haa()
    assert abs(e["f"][k] / TABLE_3_1_HAA[mode] - 1) < TOL, e["f"]


@pytest.mark.parametrize("k,mode", list(enumerate(TABLE_3_1_HAA)))
def test_haa_mode_type_matches_table_3_1(k, mode):
    """Bending: out-of-plane, arm + load beam carry > 80 % of the strain energy, slider < 50 %
    of the kinetic energy, rotation mostly about the across-arm axis. Flexure: slider > 50 %
    of the kinetic energy, flexure + dimple > 50 % of the strain energy."""
    e = _haa()
    if mode == "flexure":
        assert e["slider_ke"][k] > 0.5 and e["flexure"][k] + e["dimple"][k] > 0.5
    else:
        assert e["uz_ke"][k] > e["inplane_ke"][k]
        assert e["slider_ke"][k] < 0.5
        assert e["arm"][k] + e["load_beam"][k] > 0.8
        assert e["bending"][k] > e["torsion"][k]


def test_haa_strain_energy_regions_sum_to_one():
    """The strain-energy shares of arm, load beam (with hinge), flexure and dimple add up to
    1 (1e-6): the regions partition K, so the classification energy is complete."""
    e = _haa()
    total = e["arm"] + e["load_beam"] + e["flexure"] + e["dimple"]
    assert np.allclose(total, 1.0, atol=1e-6)
