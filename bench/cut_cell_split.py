#!/usr/bin/env python3
"""Benchmark: the local mesh's load error at a FIXED attitude split into its oblique-edge
(cut-cell) part and the rest, by refining only the cells an oblique rail edge crosses.

    .venv/bin/python bench/cut_cell_split.py [--slider FILE] [--attitude FH_NM PITCH_URAD ROLL_URAD]
        [--base 128] [--interiors 2] [--band-levels 3] [--scheme tvd]

The meshes are one nested family: the base (uniform cells on the rail-aligned stretch of
:func:`.local_flight.base_mesh`) and its uniform refinements (``--interiors`` of them: 128,
256, 512 cells per side for 3), so their sizes are a Richardson sequence. On each the
Reynolds equation is solved once at the attitude on the mesh itself, then with the
cells crossed by an oblique (neither x- nor y-aligned) rail edge halved 1, 2, ... times (a
band along those edges; the rest of the mesh unchanged). The band's steps in load show
the cut-cell error alone: they halve with each level where it is first order. Its limit
(the last step's geometric tail added) is the base's load with the oblique edges resolved,
and the sequence of those limits over the bases is the rest of the error (layers, axis-
aligned steps, limiter), extrapolated with its observed order (:func:`air_bearing.richardson`).

Measured (femto at 10.55 nm / 124 urad / -1.5 urad, the fixed attitude of
``config/sliders/README.md``, Accuracy; 128 / 256 / 512 cells: 4 / 20 / 167 s):

* the band's steps halve on every mesh: -2.14 / -1.19 / -0.59 % of the load on 128 cells
  (ratios 1.80, 2.02), -1.13 / -0.60 / -0.30 % on 256, -0.58 / -0.30 / -0.15 % on 512: the
  oblique cut cells carry a first-order error of +4.7 / +2.4 / +1.2 % of the load;
* the rest, -4.9 / -2.1 / -0.9 %, converges at order 1.24 to 14.711 mN, 0.1 % from the
  tensor uniform family's Richardson value at this attitude (14.725 mN, orders 2.1 / 1.4 on
  513 / 769 / 1025 nodes), an independent estimate;
* the uniform meshes' loads, -0.41 / +0.26 / +0.32 % of that, look converged from 256 on
  only because the two parts cancel (+2.4 - 2.1, +1.2 - 0.9 %).

So refining where the oblique edges cut (the geometry criterion, or a narrow refined patch
such as the pressure criterion's at a low ratio) removes the positive part and exposes the
negative one: a mesh's accuracy on such a design rests on where its levels fall.

With ``--scheme fromm`` (the tvd flux unlimited: the negative part is mostly the limiter's
clipping at the pressure maxima, README) and ``--band-levels 4``, measured 2026-12-25: the
uniform meshes give 15.313 / 14.982 mN on 128 / 256 (+4.0 / +1.8 %: the cut cells' error
alone), the band's steps halve (-0.346 / -0.198 / -0.098 / -0.049 mN on 128), and the
band limits are 14.573 / 14.649 mN, so what is left is -1.0 / -0.5 %, first order too.
With ``--cut-faces jump`` (the step's jump conditions on the cut faces) the uniform meshes
give 14.868 / 14.734 mN on 128 / 256 and the 512 mesh 14.707 (the preload is 14.710): the
cut cells' first-order part is gone; the band then moves the 128-cell load by -0.18 / -0.87 %
(1 / 2 levels), the level boundaries along the band's edges (measured 2026-12-25).
On the femto with its oblique edges squared off, a band of 1-3 levels along its
grid-aligned edges moves fromm's 128-cell load by +0.39 / +0.06 / -0.13 % (14.995 / 15.053
/ 15.004 / 14.975 mN; uniform 256 / 512: 15.009 / 15.009): the level boundaries along the
steps carry an error of that size, the likely source of that remainder.
"""
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")   # before numpy (bench/air_bearing.py)

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from dataclasses import dataclass  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from air_bearing import richardson  # noqa: E402
from hdd_sim_ros.core.airbearing.reynolds.cut_faces import CUT_FACES  # noqa: E402
from hdd_sim_ros.core.airbearing.reynolds.equation import solve_reynolds  # noqa: E402
from hdd_sim_ros.core.airbearing.reynolds.face_coefficients import face_coefficients  # noqa: E402
from hdd_sim_ros.core.airbearing.reynolds.face_integrals import rail_segments  # noqa: E402
from hdd_sim_ros.core.airbearing.reynolds.local_mesh import Locator, refine  # noqa: E402
from hdd_sim_ros.core.airbearing.steady.fly import load_case  # noqa: E402
from hdd_sim_ros.core.airbearing.steady.local_flight import (LocalForceBalance, base_mesh, local_setup,  # noqa: E402
                                                              velocity_field)

FEMTO = ROOT / "config" / "sliders" / "femto_multidepth.yaml"


@dataclass(frozen=True)
class BandSequence:
    """Loads (N) on one base: the base itself, then with the oblique-edge band halved 1..k times."""

    cells_per_side: int
    loads_n: list
    cells: list

    @property
    def limit_n(self) -> float:
        """The band's limit: the last load plus the geometric tail of a halving step."""
        if len(self.loads_n) < 3:
            return self.loads_n[-1]
        return self.loads_n[-1] + (self.loads_n[-1] - self.loads_n[-2])


def oblique_segments(geometry) -> np.ndarray:
    """(E, 4) rail segments that are neither x- nor y-aligned (they cut cells at any n)."""
    seg = rail_segments(geometry)
    d = seg[:, 2:] - seg[:, :2]
    return seg[(np.abs(d[:, 0]) > 1e-12) & (np.abs(d[:, 1]) > 1e-12)]


def cells_on(mesh, segments) -> np.ndarray:
    """(nc,) bool: the finest cells of ``mesh`` that a segment passes through (sampled at a
    quarter of the smallest cell)."""
    x0, x1, y0, y1 = mesh.bounds_m()
    h = min(float((x1 - x0).min()), float((y1 - y0).min()))
    pts = [np.c_[sx + t * (ex - sx), sy + t * (ey - sy)] for sx, sy, ex, ey in segments
           for t in [np.linspace(0.0, 1.0, int(np.hypot(ex - sx, ey - sy) / (0.25 * h)) + 2)]]
    loc = Locator(mesh)
    hit = loc.find(*loc.units_of(*np.vstack(pts).T))
    out = np.zeros(mesh.n, bool)
    out[hit[hit >= 0]] = True
    return out & (mesh.level == mesh.level.max())


def pressure_load(case, mesh, theta, scheme, cut_faces="strip") -> float:
    """The pressure load (N) of the Reynolds solve at ``theta`` on ``mesh``."""
    c = case.conditions
    vel = velocity_field(c, mesh)
    st = local_setup(case.geometry, c, mesh, vel, float(theta[0]), scheme, cut_faces=cut_faces)
    sol = solve_reynolds(st, face_coefficients(st, *theta), None, tol=1e-10)
    if not sol.converged:
        raise RuntimeError(f"Reynolds solve did not converge on {mesh.n} cells")
    return float(LocalForceBalance(st, c, case.geometry, None, False, vel).loads(sol.P, theta)[0])


def band_sequence(case, mesh, theta, levels, scheme, cut_faces="strip") -> BandSequence:
    """The loads on ``mesh`` (uniform) and with its oblique-edge band halved 1..``levels`` times."""
    segs = oblique_segments(case.geometry)
    side = mesh.nx0 << int(mesh.level.max())
    loads, cells = [pressure_load(case, mesh, theta, scheme, cut_faces)], [mesh.n]
    for _ in range(levels):
        mesh = refine(mesh, cells_on(mesh, segs))
        loads.append(pressure_load(case, mesh, theta, scheme, cut_faces))
        cells.append(mesh.n)
    return BandSequence(side, loads, cells)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--slider", default=str(FEMTO))
    ap.add_argument("--attitude", nargs=3, type=float, default=(10.55, 124.0, -1.5),
                    metavar=("FH_NM", "PITCH_URAD", "ROLL_URAD"))
    ap.add_argument("--base", type=int, default=128, help="cells per side of the coarsest mesh")
    ap.add_argument("--interiors", type=int, default=2, help="meshes of the family: the base and its refinements")
    ap.add_argument("--band-levels", type=int, default=3)
    ap.add_argument("--scheme", default="tvd")
    ap.add_argument("--cut-faces", default="strip", choices=CUT_FACES,
                    help="flux on the faces the oblique edges cut (jump: reynolds/cut_faces.py)")
    a = ap.parse_args(argv)
    case = load_case(a.slider)
    theta = np.array([a.attitude[0] * 1e-9, a.attitude[1] * 1e-6, a.attitude[2] * 1e-6])
    if not len(oblique_segments(case.geometry)):
        print("no oblique rail edges: nothing to split")
        return
    seqs = []
    mesh = base_mesh(case.geometry, a.base, a.base)
    for k in range(a.interiors):
        if k:
            mesh = refine(mesh, np.ones(mesh.n, bool))
        t0 = time.perf_counter()
        s = band_sequence(case, mesh, theta, a.band_levels, a.scheme, a.cut_faces)
        seqs.append(s)
        steps = np.diff(s.loads_n)
        print(f"{s.cells_per_side:4d} cells: load {s.loads_n[0] * 1e3:.5f} mN; band 1..{a.band_levels}: "
              + " ".join(f"{v * 1e3:.5f}" for v in s.loads_n[1:])
              + " mN; steps " + " ".join(f"{100 * v / s.loads_n[0]:+.3f} %" for v in steps)
              + "; ratios " + " ".join(f"{steps[k] / steps[k + 1]:.2f}" for k in range(len(steps) - 1))
              + f"; limit {s.limit_n * 1e3:.5f} mN ({s.cells[-1]} cells, {time.perf_counter() - t0:.0f} s)",
              flush=True)
    ref = None
    if len(seqs) >= 3:
        ext, p = richardson([s.cells_per_side + 1 for s in seqs[-3:]], [s.limit_n for s in seqs[-3:]])
        print("rest of the error (band limits over the family): "
              + (f"extrapolated {ext * 1e3:.5f} mN, observed order {p:.2f}" if ext is not None else p))
        ref = ext
    for s in seqs:
        parts = [f"oblique cut cells {100 * (s.loads_n[0] - s.limit_n) / s.limit_n:+.2f} %"]
        if ref is not None:
            parts.append(f"rest {100 * (s.limit_n / ref - 1):+.2f} %, base load {100 * (s.loads_n[0] / ref - 1):+.2f} %"
                         " of the extrapolated load")
        print(f"{s.cells_per_side:4d} cells: " + ", ".join(parts))


if __name__ == "__main__":
    main()
