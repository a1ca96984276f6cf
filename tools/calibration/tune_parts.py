"""Tune the default HAA and base-plate parameters to the reference's Table 3.1.

    .venv/bin/python tools/calibration/tune_parts.py [base|casting|haa ...]

Targets (dissertation Table 3.1, section 3.3.1):

* base plate, pinned at its screw points: umbrella 1313, bending 2243, twisting 2595 Hz as
  the first three elastic modes;
* HAA fixed at the pivot: 1st bending 472, 2nd bending 1631, flexure 2489 Hz.

``base`` tunes the flat-plate ``BasePlateParams`` defaults; ``casting`` the default drive's
cast base (YAML section ``base``: bosses, 9 mm motor mount, edge walls), fitting the first
umbrella, bending and twisting modes with a penalty that keeps the next mode above the twist.

scipy.optimize.least_squares on the log-frequency errors of the first three modes, over a
few physically meaningful dimensions with realistic bounds (2.5-inch drive); prints the
parameters (the defaults in ``parts_base.py`` / ``parts_actuator.py`` are these, rounded)
and the frequencies and mode types they give.  Mode types as in
``test/test_part_frequencies.py``: base plate from the symmetry of ``uz`` about the
plate's centre lines; HAA from where the modal kinetic and strain energy sit.
"""
import dataclasses
import sys
from pathlib import Path

import numpy as np
import scipy.optimize as so
import scipy.sparse.linalg as spla

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from hdd_sim_ros.core.structure.parts_actuator import HAAParams, build_haa, dimple_unload_per_g  # noqa: E402
from hdd_sim_ros.core.structure.parts_base import BasePlateParams, build_base_plate  # noqa: E402
from hdd_sim_ros.units import STANDARD_GRAVITY_M_S2  # noqa: E402


def lowest_modes(K, M, count):
    """Lowest ``count`` (f_hz, vectors) of a supported (positive definite) part; sigma = 0."""
    w, v = spla.eigsh(K.tocsc(), count, M.tocsc(), sigma=0.0)
    o = np.argsort(w)
    return np.sqrt(w[o]) / (2 * np.pi), v[:, o]


# ------------------------------------------------------------------ base plate
def base_symmetry(p, c, v):
    """(count, 2) correlation of each mode's plate uz with its mirror image about the centre
    line x = x_c (column 0) and y = y_c (column 1): +1 symmetric, -1 antisymmetric."""
    uz = [i for i, d in enumerate(c.dof_names) if d.endswith(".uz") and d.startswith("p")]
    xy = c.coords[uz, :2]
    cx, cy = p.x_min_m + p.length_m / 2, p.y_min_m + p.width_m / 2
    key = {tuple(np.round(q, 9)): j for j, q in enumerate(xy)}
    out = np.zeros((v.shape[1], 2))
    for col, (fx, fy) in enumerate(((True, False), (False, True))):
        pairs = np.array([(j, key[m]) for j, (a, b) in enumerate(xy)
                          if (m := tuple(np.round([2 * cx - a if fx else a, 2 * cy - b if fy else b], 9))) in key])
        a, b = v[uz][pairs[:, 0]], v[uz][pairs[:, 1]]
        out[:, col] = np.sum(a * b, 0) / np.sqrt(np.sum(a * a, 0) * np.sum(b * b, 0))
    return out


def base_label(sym):
    """umbrella (symmetric about both centre lines), bending (antisymmetric about one),
    twisting (antisymmetric about both)."""
    n_anti = int(np.sum(np.asarray(sym) < 0))
    return ("umbrella", "bending", "twisting")[n_anti]


def base_params(x):
    t, e, d = x
    return BasePlateParams(thickness_m=t, screw_pair_half_spacing_m=e, screw_pair_inset_m=d)


# the default drive's cast base plate (config/drives/drive_2p5in.yaml, section base): fixed
# casting features, tuned floor thickness, wall height and screw positions
CASTING_FIXED = dict(boss_thickness_m=5.0e-3, boss_plate_radius_m=12.0e-3, spindle_mount_radius_m=9.0e-3,
                     wall_thickness_m=1.5e-3, x_min_m=-0.034)
CASTING_KEYS = ("thickness_m", "wall_height_m", "screw_pair_half_spacing_m", "screw_pair_inset_m")


def casting_params(x):
    return BasePlateParams(**CASTING_FIXED, **dict(zip(CASTING_KEYS, x)))


def casting_freqs(x, count=3):
    return base_freqs(x, count, casting_params)


def casting_fit(x):
    """Fit residual: the first umbrella, bending and twisting mode among the lowest five
    (log-frequency errors), plus a penalty keeping the next mode 3 % above the twisting one
    (walls stiffen the twist, so without it the second bending mode slips below)."""
    f, labels = casting_freqs(x, 5)
    first = {lab: f[labels.index(lab)] if lab in labels else 2 * f[-1] for lab in ("umbrella", "bending", "twisting")}
    res = [np.log(first[k] / t) for k, t in zip(("umbrella", "bending", "twisting"), (1313.0, 2243.0, 2595.0))]
    others = [g for g, lab in zip(f, labels) if g > first["bending"] and lab != "twisting"]
    nxt = others[0] if others else 2 * f[-1]
    return np.r_[res, 5 * max(0.0, np.log(1.03 * first["twisting"] / nxt))]


def base_freqs(x, count=3, make=base_params):
    p = make(x)
    c = build_base_plate(p)
    f, v = lowest_modes(c.K, c.M, count)
    return f, [base_label(s) for s in base_symmetry(p, c, v)]


# ------------------------------------------------------------------ HAA
def haa_fixed(p):
    c = build_haa(p)
    keep = np.setdiff1d(np.arange(c.n), c.interfaces["pivot"])
    return c, keep, c.K[keep][:, keep], c.M[keep][:, keep]


def haa_energy(p, count):
    """Frequencies (Hz) and, per mode, the slider's share of the kinetic energy and the
    strain-energy shares of arm, load beam (with hinge), flexure and dimple.

    The strain energy of a region is q^T K_region q with K_region = dK/d(log E_region): K is
    linear in the region's Young's modulus (G = E / 2(1 + nu) follows), so building the part
    once more with that E doubled gives K_region = K(2E) - K(E) exactly."""
    c, keep, K, M = haa_fixed(p)
    f, v = lowest_modes(K, M, count)
    slider = np.array([c.dof_names[i].startswith("slider.") for i in keep])
    ke = v * (M @ v)
    out = {"f": f, "slider_ke": ke[slider].sum(0) / ke.sum(0)}
    se_tot = np.sum(v * (K @ v), 0)
    for region, change in (("arm", "arm_material"), ("load_beam", "load_beam_material"),
                           ("flexure", "flexure_material"), ("dimple", None)):
        if change is None:
            q = dataclasses.replace(p, dimple_stiffness_n_m=2 * p.dimple_stiffness_n_m)
        else:
            mat = getattr(p, change)
            q = dataclasses.replace(p, **{change: dataclasses.replace(mat, E_pa=2 * mat.E_pa)})
        dK = haa_fixed(q)[2] - K
        out[region] = np.sum(v * (dK @ v), 0) / se_tot
    return out


def haa_label(e, k):
    """flexure: slider holds > 50 % of the kinetic energy and flexure + dimple > 50 % of the
    strain energy; otherwise bending (out-of-plane) -- torsion/sway are not expected below
    the flexure mode and are checked separately."""
    if e["slider_ke"][k] > 0.5 and e["flexure"][k] + e["dimple"][k] > 0.5:
        return "flexure"
    return "bending"


HAA_KEYS = ("hinge_thickness_m", "arm_thickness_m", "flexure_width_m")


def haa_params(x):
    return HAAParams(**dict(zip(HAA_KEYS, x)))


def haa_freqs(x, count=3):
    e = haa_energy(haa_params(x), count)
    return e["f"], [haa_label(e, k) for k in range(count)]


TUNE = {  # name: (function, start, lower, upper, targets)
    "base": (base_freqs, [2.2e-3, 0.022, 0.004], [2e-3, 0.010, 0.0], [8e-3, 0.030, 0.015],
             [1313.0, 2243.0, 2595.0]),
    "casting": (casting_freqs, [2.0e-3, 3.0e-3, 0.020, 0.004], [1.5e-3, 1.0e-3, 0.010, 0.0],
                [3.0e-3, 8.0e-3, 0.030, 0.015], [1313.0, 2243.0, 2595.0]),
    # from a soft hinge on a stiff arm: started from a stiff hinge the fit lands on a second
    # solution (a 0.29 mm arm whose own bending is the 1st mode, lift-off below 100 G)
    "haa": (haa_freqs, [45e-6, 0.7e-3, 0.17e-3], [20e-6, 0.2e-3, 50e-6], [0.2e-3, 1e-3, 0.4e-3],
            [472.0, 1631.0, 2489.0]),
}


def tune(name):
    fn, x0, lo, hi, target = TUNE[name]
    scale = np.array(x0)
    resid = (lambda z: casting_fit(z * scale)) if name == "casting" else (lambda z: np.log(fn(z * scale)[0] / target))
    res = so.least_squares(resid, np.ones(len(x0)),
                           bounds=(np.array(lo) / scale, np.array(hi) / scale), diff_step=1e-2, max_nfev=60)
    x = res.x * scale
    f, labels = fn(x, 5)
    print(f"{name}: params {np.array2string(x, precision=6)}")
    for k, (got, lab) in enumerate(zip(f, labels)):
        want = f"target {target[k]:7.1f}  error {100 * (got / target[k] - 1):+6.2f} %" if k < 3 else ""
        print(f"   {got:8.1f} Hz  {lab:9s} {want}")
    if name == "haa":
        unload = dimple_unload_per_g(haa_params(x))
        print(f"   dimple unload {unload * 1e3:.4f} mN/G: G-lift-off {1.5e-3 * STANDARD_GRAVITY_M_S2 / unload:.0f} G at 1.5 gf")
    return x


if __name__ == "__main__":
    for name in sys.argv[1:] or list(TUNE):
        tune(name)
