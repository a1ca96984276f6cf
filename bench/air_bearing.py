#!/usr/bin/env python3
"""Benchmark: grid convergence and time-to-accuracy of the steady flying attitude.

    .venv/bin/python bench/air_bearing.py [--grids 65 129 193 257] [--tfc3-grids 65 129 193]
        [--repeat 3] [--scheme tvd|fromm|power_law|exponential] [--family adaptive|uniform|snapped] [--profile]
    .venv/bin/python bench/air_bearing.py --scatter [femto_multidepth pico_island "tfc3 (CML)"]
        [--local 257,1,0.1,pressure+geometry] [--scatter-ratios 0.25 0.5 1 2 4]
        [--scatter-grids -32 -16 0 16 32] [--reference-fh-nm 10.5476]

Designs: the shipped femto (``config/sliders/femto_multidepth.yaml``, loaded with
``fly.load_case`` and flown with ``fly.fly_case``) and the CML case ``config/cml_cases/tfc3``.

Grid families (``--family``): each is one fixed mapping refined uniformly in the mapped
coordinate, so the FH sequence is a Richardson sequence:

* ``graded``: ``grid_options={"adapt": "pressure+geometry"}``, the ``graded`` preset
  (``solver.grid: adaptive``): graded toward the edges of steep pressure and of steep
  relative gap (issue 12: without the latter tfc3 does not converge);
* ``adaptive`` (default): ``grid_options={"adapt": "pressure"}`` of
  :func:`.attitude.solve_attitude`: a 33 x 33 flight picks the rail edges with steep
  pressure (reference eq. 7.12-7.14), the grid is graded geometrically toward them
  (:func:`.grid.graded_coords`, base 64 intervals: for n - 1 = 64 k every rail edge is a
  node; the coarse flight's time is part of each run's time);
* ``uniform``: uniform nodes with n - 1 = 64 k, edges on nodes by the same stretch;
* ``snapped``: the default uniform grid with the nearest lines moved onto the edges (not a
  fixed mapping: its FH sequence oscillates, kept for comparison).

For each grid: FH, pitch, roll, minimum gap, iterations and wall time (median of
``--repeat`` runs). Then the Richardson extrapolation from the three finest grids with the
observed order (ratio of successive differences; "not monotone" when they change sign),
and the time-to-0.5 %: the median time of the cheapest grid whose FH is within 0.5 % of
the extrapolated FH. Target: <= 3 s (CML Air on this machine: ~30 s at its adaptive
513 x 513 grid, ~3 s at 257 x 257, 1.5 % off).

``--compare`` (issue 12 part 5): per design, nodes, time and error to the converged FH for
the uniform family, the graded one (``graded``, the preset's adaptive grid) and the local
adaptive mesh (``solver.grid: local``, the accurate default; ``--local`` specs ``n,levels,ratio,criterion``:
finest level equivalent to n x n nodes, optionally ``,scheme[,cut_faces]``). The converged
FH is the Richardson extrapolation of the local mesh refined everywhere, flown with fromm and
the jump cut faces, from ``--ref-local`` (default 257 385 513: on the femto 10.5106 / 10.5028
/ 10.5006 nm, order 2.6, 10.4986 nm), where that family is monotone; otherwise the tensor
uniform family's from ``--ref-grids`` (default 385 513 641; empty: the graded family's from
``--grids`` as before; on the femto 10.5476 nm, its first-order cut cells extrapolated, README).
Measured 2026-12-25 (``--grids 129 193 --tfc3-grids 129 193 --island-grids 129 193 --repeat 1``,
337 s): femto 10.4986 nm, local 257 / 1 tvd +0.29 % in 1.03 s, fromm + jump -0.10 % in 0.99 s;
tfc3's local family is not monotone (7.074 / 7.094 / 7.080 nm), so its reference stays the
tensor family's 7.0851 nm (local 513 / 2 -0.19 %); pico_island 98.1265 nm (order 1.43; the
tensor family's 98.018, order 1.58, from below), local 257 / 3 +0.29 % in 0.68 s: on the femto the graded family is not in its
asymptotic range at 129-193 (its pitch 119 urad against the uniform family's 124.2, its
pitch moment at a fixed attitude moving toward the uniform family's, README). Nodes are
the unknowns of the final system (cells and edge ghosts for the local mesh).

``--scatter`` (how much a local-mesh result owes to its spec): one local spec per design
(``--local``, default the first of :data:`LOCAL_SPECS`) flown with its ratio scaled by
``--scatter-ratios`` and with the finest-level n moved by ``--scatter-grids``; FH, nodes and
time of each, and the spread of FH. A spec whose FH moves by more than its error budget
when the ratio or n changes a little is within 0.5 % by luck, not by convergence (README:
the femto's pressure criterion at 257 / 1 spans -0.9 % .. +0.5 % over ratios 0.1 .. 0.005).
``--scheme`` also sets the local rows' flux: with ``fromm`` (unlimited) the femto's 257 / 1
spreads by 1.69 % over the same variants (10.716-10.898 nm; tvd 1.6 %), so that scatter is
the oblique cut cells' and not the limiter's (README).

BLAS runs single-threaded (``OPENBLAS_NUM_THREADS=1`` unless set): on the 2 shared cores
the threaded level-1/2 calls of the coupled Newton's GMRES wait for a busy core (femto
graded 129 x 129 at load 3: 2.0 s threaded, 0.53 s single).
"""
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")   # before numpy (module docstring)

import argparse  # noqa: E402
import cProfile  # noqa: E402
import dataclasses  # noqa: E402
import math  # noqa: E402
import pstats  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hdd_sim_ros.core.airbearing.reynolds.cut_faces import CUT_FACES  # noqa: E402
from hdd_sim_ros.core.airbearing.reynolds.equation import SCHEMES  # noqa: E402
from hdd_sim_ros.core.airbearing.steady.fly import fly_case, load_case, solver_settings  # noqa: E402

FEMTO = ROOT / "config" / "sliders" / "femto_multidepth.yaml"
ISLAND = ROOT / "bench" / "designs" / "pico_island.yaml"
TFC3 = ROOT / "config" / "cml_cases" / "tfc3"


FAMILIES = {
    "graded": {"adapt": "pressure+geometry"},
    "adaptive": {"adapt": "pressure"},
    "uniform": {"features_x": ((0.0, 1.0),), "features_y": ((0.0, 1.0),)},
    "snapped": {},
}
"""grid_options of each family (a feature with phi = 1 grades nothing: uniform family)."""


def richardson(ns, values):
    """(extrapolated value, observed order) from the last three grids, or (None, reason)."""
    if len(values) < 3:
        return None, "need 3 grids"
    f0, f1, f2 = values[-3:]
    h = [1.0 / (n - 1) for n in ns[-3:]]
    d1, d2 = f1 - f0, f2 - f1
    if d1 * d2 <= 0:
        return None, "not monotone"
    r1, r2 = h[0] / h[1], h[1] / h[2]
    # observed order: solve d1/d2 = (r2^p (r1^p - 1)) / (r2^p - 1) for p (r1 = r2: closed form)
    if abs(r1 - r2) < 1e-9:
        p = math.log(abs(d1 / d2)) / math.log(r2)
    else:
        ps = np.linspace(0.05, 6.0, 6000)
        fun = r2**ps * (r1**ps - 1) / (r2**ps - 1) - abs(d1 / d2)
        k = np.flatnonzero(np.sign(fun[1:]) != np.sign(fun[:-1]))
        if not k.size:
            return None, "no observed order"
        p = float(ps[k[0]])
    if not p > 0:
        return None, "order <= 0"
    return f2 + d2 / (r2**p - 1), p


def study(name, case, grids, repeat, options):
    print(f"== {name}: grids {grids}, median of {repeat}, options {options}")
    rows = []
    for n in grids:
        times, r = [], None
        for _ in range(repeat):
            r = fly_case(case, tensor=True, grid=(n, n), **options)
            times.append(r.wall_time_s)
        t = float(np.median(times))
        rows.append((n, r, t))
        print(f"grid {n:4d}x{n:<4d} conv={r.converged!s:5} it={r.iterations:3d}  "
              f"FH {r.fh_m * 1e9:8.4f} nm  pitch {r.pitch_rad * 1e6:8.3f} urad  "
              f"roll {r.roll_rad * 1e6:8.4f} urad  min gap {r.min_gap_m * 1e9:7.4f} nm  "
              f"time {t:6.2f} s", flush=True)
        if not r.converged:
            print(f"   ({r.message})")
    ns = [n for n, _, _ in rows]
    names = (("FH", "fh_m", 1e9, "nm"), ("pitch", "pitch_rad", 1e6, "urad"),
             ("roll", "roll_rad", 1e6, "urad"))
    ext_fh = None
    for label, attr, scale, unit in names:
        ext, p = richardson(ns, [getattr(r, attr) for _, r, _ in rows])
        if ext is None:
            print(f"Richardson {label}: {p}")
        else:
            print(f"Richardson {label}: {ext * scale:.4f} {unit} (observed order {p:.2f})")
            if attr == "fh_m":
                ext_fh = ext
    if ext_fh is None:
        print("time-to-0.5 %: undefined (no extrapolated FH)")
        return rows
    ok = [(t, n) for n, r, t in rows if abs(r.fh_m / ext_fh - 1) <= 5e-3]
    if ok:
        t, n = min(ok)
        print(f"time to 0.5 %: {t:.2f} s on grid {n}x{n} (FH within 0.5 % of the extrapolated "
              f"{ext_fh * 1e9:.4f} nm; target <= 3 s)")
    else:
        print("time-to-0.5 %: no grid within 0.5 % of the extrapolated FH")
    return rows


LOCAL_SPECS = {"femto_multidepth": ["257,1,0.02,pressure", "257,1,0.02,pressure,fromm,jump",
                                    "513,2,0.02,pressure+geometry"],
               "tfc3 (CML)": ["257,1,0.02,pressure+geometry", "513,2,0.02,pressure+geometry"],
               "pico_island": ["257,3,0.05,pressure", "513,4,0.05,pressure"]}
"""Default local-mesh settings of ``--compare`` per design."""
DESIGNS = {"femto_multidepth": lambda: load_case(slider=FEMTO), "tfc3 (CML)": lambda: load_case(cml_dir=TFC3),
           "pico_island": lambda: load_case(slider=ISLAND)}
"""Each design's case, loaded on use."""


def _nodes(r):
    local = getattr(r, "local_mesh", None)
    return local.nodes if local is not None else r.grid[0] * r.grid[1]


def _timed(case, repeat, **options):
    times, r = [], None
    for _ in range(repeat):
        r = fly_case(case, **options)
        times.append(r.wall_time_s)
    return r, float(np.median(times))


def _local_case(case, levels, ratio, criterion, cut_faces="strip"):
    """``case`` on the local mesh with these settings over its own solver settings."""
    return dataclasses.replace(case, solver={**solver_settings(case), "grid": "local", "levels": int(levels),
                                             "ratio": float(ratio), "criterion": criterion, "cut_faces": cut_faces})


def local_spec(spec, scheme, cut_faces):
    """(n, levels, ratio, criterion, scheme, cut_faces) of a spec ``n,levels,ratio,criterion``
    with optional ``,scheme[,cut_faces]`` (default: ``scheme``, ``cut_faces``)."""
    parts = spec.split(",")
    if not 4 <= len(parts) <= 6:
        raise SystemExit(f"--local {spec!r}: expected n,levels,ratio,criterion[,scheme[,cut_faces]]")
    n, levels, ratio, crit = parts[:4]
    scheme = parts[4] if len(parts) > 4 else scheme
    cut_faces = parts[5] if len(parts) > 5 else cut_faces
    if scheme not in SCHEMES or cut_faces not in CUT_FACES:
        raise SystemExit(f"--local {spec!r}: scheme one of {', '.join(SCHEMES)}, cut_faces one of {', '.join(CUT_FACES)}")
    return int(n), int(levels), float(ratio), crit, scheme, cut_faces


def local_reference(case, ns):
    """Richardson FH of the local mesh refined everywhere (one level over a uniform base,
    every cell flagged), fromm with the jump cut faces, on the finest-level ``ns``: the
    femto's converges monotonically at order ~2.6 (10.5106 / 10.5028 / 10.5006 nm on 257 /
    385 / 513), where the tensor families' oblique cut cells are first order (README)."""
    fhs = []
    for n in ns:
        r = fly_case(_local_case(case, 1, 1e-9, "pressure", "jump"), grid=(n, n), scheme="fromm")
        print(f"  reference mesh {n} (uniform {n - 1} cells, fromm, jump): FH {r.fh_m * 1e9:.4f} nm, "
              f"{r.wall_time_s:.1f} s", flush=True)
        fhs.append(r.fh_m)
    return richardson(list(ns), fhs)


def compare(name, case, grids, repeat, specs, ref_grids=(), local_scheme="tvd", cut_faces="strip", ref_local=()):
    """Nodes, time and FH error of uniform, graded and local meshes (``local_scheme``,
    ``cut_faces`` unless a spec names its own) against the uniform family's extrapolated FH
    from ``ref_grids`` (none: the graded family's from ``grids``; both families tvd), or the
    local reference family's (:func:`local_reference`) from ``ref_local``."""
    print(f"== {name}: uniform vs graded vs local, median of {repeat}")
    rows = []
    graded, uniform = [], {}
    for fam, opts in (("graded", FAMILIES["graded"]), ("uniform", FAMILIES["uniform"])):
        for n in grids:
            r, t = _timed(case, repeat, tensor=True, grid=(n, n), scheme="tvd", grid_options=dict(opts))
            rows.append((fam, f"{n}x{n}", r, t))
            if fam == "graded":
                graded.append(r.fh_m)
            else:
                uniform[n] = r.fh_m
    for n in ref_grids:
        if n not in uniform:
            r, t = _timed(case, 1, tensor=True, grid=(n, n), scheme="tvd", grid_options=dict(FAMILIES["uniform"]))
            rows.append(("uniform", f"{n}x{n}", r, t))
            uniform[n] = r.fh_m
    for spec in specs:
        n, levels, ratio, crit, scheme, cut = local_spec(spec, local_scheme, cut_faces)
        r, t = _timed(_local_case(case, levels, ratio, crit, cut), repeat, grid=(n, n), scheme=scheme)
        rows.append(("local", f"{n},{levels},{ratio:g},{crit},{scheme},{cut}", r, t))
    ext, p = richardson(grids, graded)
    if ext is not None:
        print(f"graded family's Richardson FH {ext * 1e9:.4f} nm (order {p:.2f}, grids {grids})")
    ref = ext if ext is not None else graded[-1]
    what = f"graded Richardson, order {p:.2f}" if ext is not None else f"finest graded grid ({p})"
    if ref_grids:
        uext, up = richardson(list(ref_grids), [uniform[n] for n in ref_grids])
        if uext is not None:
            ref, what = uext, f"uniform Richardson from {list(ref_grids)}, order {up:.2f}"
        else:
            print(f"uniform Richardson from {list(ref_grids)}: {up}; falling back to the graded family")
    if ref_local:
        lext, lp = local_reference(case, ref_local)
        if lext is not None:
            print(f"(tensor reference: {ref * 1e9:.4f} nm, {what})")
            ref, what = lext, f"local fromm + jump refined everywhere, Richardson from {list(ref_local)}, order {lp:.2f}"
        else:
            print(f"local reference from {list(ref_local)}: {lp}; keeping {what}")
    print(f"converged FH {ref * 1e9:.4f} nm ({what})")
    print(f"{'family':8s} {'grid':22s} {'nodes':>7s} {'time s':>7s} {'FH nm':>9s} {'error %':>8s}")
    for fam, grid, r, t in rows:
        print(f"{fam:8s} {grid:22s} {_nodes(r):7d} {t:7.2f} {r.fh_m * 1e9:9.4f} "
              f"{100 * (r.fh_m / ref - 1):+8.3f}{'' if r.converged else '  (not converged)'}", flush=True)
    for fam in ("uniform", "graded", "local"):
        ok = [(t, grid, _nodes(r)) for f, grid, r, t in rows
              if f == fam and r.converged and abs(r.fh_m / ref - 1) <= 5e-3]
        if ok:
            t, grid, nodes = min(ok)
            print(f"time to 0.5 % ({fam}): {t:.2f} s ({grid}, {nodes} nodes)")
        else:
            print(f"time to 0.5 % ({fam}): none of its meshes within 0.5 %")
    return rows


def scatter(name, case, spec, ratio_factors, grid_offsets, reference_fh_m=None, scheme="tvd", cut_faces="strip"):
    """FH of one local-mesh ``spec`` (:func:`local_spec`) with its ratio scaled by each
    of ``ratio_factors`` and its n moved by each of ``grid_offsets`` (one flight each), and
    the spread of FH over them (module docstring)."""
    n, levels, ratio, crit, scheme, cut = local_spec(spec, scheme, cut_faces)
    runs = sorted({(n, ratio * f) for f in ratio_factors} | {(n + dn, ratio) for dn in grid_offsets})
    print(f"== {name}: scatter of local {spec} over ratio x {list(ratio_factors)} and n + {list(grid_offsets)}")
    print(f"{'n':>5s} {'ratio':>8s} {'nodes':>7s} {'time s':>7s} {'FH nm':>9s} {'vs spec %':>9s}"
          + ("" if reference_fh_m is None else f" {'error %':>8s}"))
    rows = []
    for nk, rk in runs:
        if not 0 < rk < 1:
            continue
        r = fly_case(_local_case(case, levels, rk, crit, cut), grid=(nk, nk), scheme=scheme)
        rows.append((nk, rk, r))
    base = next((r.fh_m for nk, rk, r in rows if nk == n and rk == ratio), rows[0][2].fh_m)
    for nk, rk, r in rows:
        extra = "" if reference_fh_m is None else f" {100 * (r.fh_m / reference_fh_m - 1):+8.3f}"
        print(f"{nk:5d} {rk:8.4g} {r.local_mesh.nodes:7d} {r.wall_time_s:7.2f} {r.fh_m * 1e9:9.4f} "
              f"{100 * (r.fh_m / base - 1):+9.3f}{extra}{'' if r.converged else '  (not converged)'}", flush=True)
    fh = np.array([r.fh_m for _, _, r in rows])
    print(f"FH spread over the {fh.size} variants: {1e9 * (fh.max() - fh.min()):.4f} nm "
          f"({100 * (fh.max() - fh.min()) / base:.2f} % of the spec's {base * 1e9:.4f} nm)")
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--grids", type=int, nargs="*", default=[65, 129, 193, 257])
    ap.add_argument("--tfc3-grids", type=int, nargs="*", default=[65, 129, 193])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--scheme", default="tvd", choices=list(SCHEMES),
                    help="Reynolds face flux of the grid study, of --compare's local rows and of --scatter")
    ap.add_argument("--cut-faces", default="strip", choices=list(CUT_FACES),
                    help="flux on the faces oblique rail edges cut, for --compare's local rows and --scatter")
    ap.add_argument("--ref-local", type=int, nargs="*", default=[257, 385, 513],
                    help="--compare's converged FH from the local mesh refined everywhere (fromm, jump) on "
                         "these finest-level n, in place of --ref-grids' tensor family where that family is "
                         "monotone (none: the tensor family's)")
    ap.add_argument("--family", default="adaptive", choices=list(FAMILIES))
    ap.add_argument("--profile", action="store_true", help="cProfile the femto on the finest grid")
    ap.add_argument("--compare", action="store_true",
                    help="uniform vs graded vs local mesh: nodes, time, error to the converged FH")
    ap.add_argument("--island-grids", type=int, nargs="*", default=[129, 193, 257],
                    help="graded/uniform grids of the small-feature design (bench/designs/pico_island.yaml)")
    ap.add_argument("--ref-grids", type=int, nargs="*", default=[385, 513, 641],
                    help="uniform grids whose Richardson FH is --compare's converged FH (none: graded --grids)")
    ap.add_argument("--local", nargs="+", default=None,
                    help="local-mesh specs n,levels,ratio,criterion for --compare (default per design)")
    ap.add_argument("--scatter", nargs="*", default=None, choices=list(DESIGNS),
                    help="FH of each named design's local spec over nearby ratios and n (module docstring; "
                         "no name: the femto)")
    ap.add_argument("--scatter-ratios", type=float, nargs="+", default=[0.25, 0.5, 1.0, 2.0, 4.0],
                    help="factors on the spec's ratio for --scatter")
    ap.add_argument("--scatter-grids", type=int, nargs="+", default=[-32, -16, 0, 16, 32],
                    help="offsets of the finest-level n for --scatter")
    ap.add_argument("--reference-fh-nm", type=float, default=None,
                    help="converged FH for --scatter's error column (e.g. --compare's uniform Richardson value)")
    args = ap.parse_args()
    t = time.perf_counter()
    if args.scatter is not None:
        ref = None if args.reference_fh_nm is None else args.reference_fh_nm * 1e-9
        for name in args.scatter or ["femto_multidepth"]:
            scatter(name, DESIGNS[name](), (args.local or LOCAL_SPECS[name])[0], args.scatter_ratios,
                    args.scatter_grids, ref, args.scheme, args.cut_faces)
        print(f"total {time.perf_counter() - t:.1f} s")
        return
    if args.compare:
        for name, grids in (("femto_multidepth", args.grids), ("tfc3 (CML)", args.tfc3_grids),
                            ("pico_island", args.island_grids)):
            if grids:
                compare(name, DESIGNS[name](), grids, args.repeat, args.local or LOCAL_SPECS[name], args.ref_grids,
                        args.scheme, args.cut_faces, args.ref_local)
        print(f"total {time.perf_counter() - t:.1f} s")
        return
    for name, grids in (("femto_multidepth", args.grids), ("tfc3 (CML)", args.tfc3_grids)):
        if not grids:
            continue
        study(name, DESIGNS[name](), grids, args.repeat,
              {"scheme": args.scheme, "grid_options": dict(FAMILIES[args.family])})
    print(f"total {time.perf_counter() - t:.1f} s")
    if args.profile:
        case = load_case(slider=FEMTO)
        pr = cProfile.Profile()
        pr.enable()
        fly_case(case, tensor=True, grid=(args.grids[-1],) * 2, scheme=args.scheme,
                 grid_options=dict(FAMILIES[args.family]))
        pr.disable()
        pstats.Stats(pr).sort_stats("tottime").print_stats(15)


if __name__ == "__main__":
    main()
